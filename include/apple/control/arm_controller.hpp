#pragma once
// ArmController: the reactive motion generator of the paper (section III-D). Each tick it takes
// the arm's joint positions, evaluates the active tasks, stacks them by priority into an
// hqp::Stack and solves it for the joint velocities to command.
//
// Tasks can be added, removed and re-prioritised between ticks; the stack is re-laid out on the
// next tick (that tick allocates). A tick with an unchanged task set allocates nothing.

#include <memory>
#include <string>
#include <vector>

#include "apple/control/task.hpp"
#include "apple/control/task_stack.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/hqp/stack_io.hpp"

namespace apple::control {

struct ArmControllerConfig {
  double period = 0.001;        // s, control period: the dt of the joint velocity bounds
  hqp::SolveOptions solve = {};  // passed to hqp::solve every tick
};

/// Handle of a task in the controller; stable while the task is in it.
struct TaskId {
  int value = -1;
  friend bool operator==(TaskId, TaskId) = default;
};

enum class TickStatus {
  kOk,             // solved; lower levels may still be infeasible, see level_violation
  kMaxIterations,  // the solver ran out of iterations: qdot is its last iterate
  kBadTask,        // a task produced NaN or an invalid set; qdot is zero and bad_task names it
};

struct ArmTickResult {
  TickStatus status = TickStatus::kOk;
  JointVector qdot;              // (dof) rad/s to command
  std::vector<double> level_violation;  // (levels) 2-norm of each level's violation, as solved
  int iterations = 0;
  TaskId bad_task;                      // with kBadTask
};

class ArmController {
 public:
  explicit ArmController(const robot::Model& model, ArmControllerConfig config = {});

  /// Adds a task at priority `level` (0 is the highest; gaps are fine, levels are compacted).
  /// Throws std::invalid_argument for a task that cannot work on the model (Task::check_model).
  TaskId add(std::unique_ptr<Task> task, int level, TaskDynamics dynamics = {});
  TaskId add(std::unique_ptr<JointVelocityBounds> bounds, int level);
  /// Throws std::out_of_range for an unknown id.
  void remove(TaskId id);
  void set_level(TaskId id, int level);
  void set_dynamics(TaskId id, TaskDynamics dynamics);
  /// The task behind `id`, to change its target between ticks (set_target, set_obstacle...).
  template <typename T>
  [[nodiscard]] T& get(TaskId id) {
    return dynamic_cast<T&>(*entry(id).task);
  }
  void clear();
  /// Replaces every task with the entries of `stack` (a recipe's value).
  void load(TaskStack stack);

  /// One control tick at joint positions q (dof). Uses and updates `data`'s kinematics.
  [[nodiscard]] const ArmTickResult& tick(const JointVector& q);

  /// The stack of the last tick (for `apple hqp solve` dumps and tests).
  [[nodiscard]] const hqp::Stack& stack() const { return stack_; }
  [[nodiscard]] const robot::KinematicsData& kinematics() const { return data_; }
  [[nodiscard]] int levels() const { return static_cast<int>(stack_.levels.size()); }
  /// The last tick's stack with its variables named after the joints, its levels by their user
  /// priority and every row by its task ("point inside cylinder[0]"), for hqp::write_stack_file:
  /// a misbehaving tick replays offline with `apple hqp solve FILE`. Allocates. Throws
  /// std::logic_error when the tasks changed since the last tick (there is no such stack yet).
  [[nodiscard]] hqp::StackFile stack_file() const;
  /// Name of a task, for messages.
  [[nodiscard]] std::string name(TaskId id) const;

 private:
  struct Entry {
    int id = -1;
    int level = 0;
    std::unique_ptr<Task> task;                  // one of task, bounds
    std::unique_ptr<JointVelocityBounds> bounds;
    TaskDynamics dynamics;
    int stack_level = -1;  // compacted level in stack_
    int offset = 0;        // first general row, or first bound row, in that level
  };
  Entry& entry(TaskId id);
  const Entry& entry(TaskId id) const;
  void lay_out();
  TaskId find_bad_task(const hqp::BadInput& bad) const;

  const robot::Model& model_;
  ArmControllerConfig config_;
  robot::KinematicsData data_;
  std::vector<Entry> entries_;
  int next_id_ = 0;
  bool layout_dirty_ = true;

  hqp::Stack stack_;
  std::vector<Eigen::VectorXd> e_, e_lower_, e_upper_;  // per stack level, general rows
  std::unique_ptr<hqp::HqpWorkspace> workspace_;
  ArmTickResult result_;
};

}  // namespace apple::control
