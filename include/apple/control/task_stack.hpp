#pragma once
// TaskStack: a controller stack as a value. Recipes (a pick phase, a test scene, the tasks of a
// grasp interval) return one; ArmController::load runs it. A recipe is then a plain function that
// a skill, its rehearsal and an evaluation share, with no controller inside it.

#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "apple/control/task.hpp"

namespace apple::control {

/// One row block of a stack: a general task with its dynamics, or joint velocity bounds, at a
/// priority level (0 highest; gaps are fine).
struct StackEntry {
  int level = 0;
  std::unique_ptr<Task> task;                  // exactly one of task and bounds
  std::unique_ptr<JointVelocityBounds> bounds;
  TaskDynamics dynamics;                       // of `task`
};

class TaskStack {
 public:
  /// Throws std::invalid_argument for a null task or bounds.
  void add(std::unique_ptr<Task> task, int level, TaskDynamics dynamics = {});
  void add(std::unique_ptr<JointVelocityBounds> bounds, int level);
  /// Moves every entry of `other` to the end of this stack.
  void append(TaskStack&& other);

  [[nodiscard]] std::span<const StackEntry> entries() const { return entries_; }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] bool empty() const { return entries_.empty(); }
  /// The entries, moved out (ArmController::load).
  [[nodiscard]] std::vector<StackEntry> release() && { return std::move(entries_); }

 private:
  std::vector<StackEntry> entries_;
};

}  // namespace apple::control
