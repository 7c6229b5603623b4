#include "apple/control/task_stack.hpp"

#include <iterator>
#include <stdexcept>

namespace apple::control {

void TaskStack::add(std::unique_ptr<Task> task, int level, TaskDynamics dynamics) {
  if (!task) throw std::invalid_argument("TaskStack::add: null task");
  entries_.push_back({.level = level, .task = std::move(task), .bounds = nullptr, .dynamics = dynamics});
}

void TaskStack::add(std::unique_ptr<JointVelocityBounds> bounds, int level) {
  if (!bounds) throw std::invalid_argument("TaskStack::add: null bounds");
  entries_.push_back({.level = level, .task = nullptr, .bounds = std::move(bounds), .dynamics = {}});
}

void TaskStack::append(TaskStack&& other) {
  entries_.insert(entries_.end(), std::make_move_iterator(other.entries_.begin()), std::make_move_iterator(other.entries_.end()));
  other.entries_.clear();
}

}  // namespace apple::control
