#pragma once
// A task is a definition plus dynamics (Kanoun 2011; Escande 2014; section III-D of the paper).
//
// Definition: at joint positions q, a task function e(q) (m rows), its Jacobian J = de/dq
// (m x dof), and per row the allowed set [e_lower, e_upper] of e: an equality has
// e_lower == e_upper, a one-sided inequality one infinite end, a double-sided one neither.
// Dynamics: how fast e may return to its allowed set. With gain λ the controller asks for
//   J q̇ >= -λ (e - e_lower)   and   J q̇ <= -λ (e - e_upper),
// so an equality follows ė* = -λ (e - e*), and an inequality leaves e free inside its set and
// pulls it back exponentially outside. A finite `max_rate` caps how fast a violated row is pulled
// back (a velocity-saturated form); it never restricts motion inside the set.
//
// Tasks are typed classes (task_library.hpp); the controller stacks them by priority. A task's row
// count is fixed for its lifetime, so stacks keep their size from tick to tick and the tick
// allocates nothing.

#include <Eigen/Core>

#include <limits>
#include <utility>
#include <string>

#include "apple/robot/kinematics.hpp"

namespace apple::control {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct TaskDynamics {
  double gain = 1.0;       // λ, 1/s
  double max_rate = kInf;  // cap of the pull-back rate of a violated row, task units per second
};

/// What a task reads: the model, the kinematics at q (forward_kinematics already done), and q.
struct TaskContext {
  const robot::Model& model;
  const robot::KinematicsData& data;
  const JointVector& q;
};

/// Where a task writes its rows; views into the controller's preallocated buffers.
struct TaskRows {
  Eigen::Ref<Eigen::VectorXd> e;        // (m) task value
  Eigen::Ref<Eigen::MatrixXd> J;        // (m x dof) de/dq, zeroed before evaluate()
  Eigen::Ref<Eigen::VectorXd> e_lower;  // (m) allowed set, -kInf for none
  Eigen::Ref<Eigen::VectorXd> e_upper;  // (m) allowed set, +kInf for none
};

class Task {
 public:
  virtual ~Task() = default;
  /// Number of rows m, constant over the task's life.
  [[nodiscard]] virtual int rows() const = 0;
  /// Fills every row of `out`. Must not allocate.
  virtual void evaluate(const TaskContext& context, TaskRows& out) const = 0;
  /// Throws std::invalid_argument naming the mismatch when the task cannot work on `model` (a
  /// posture of another size). The controller calls it when the task is added.
  virtual void check_model(const robot::Model& /*model*/) const {}
  /// A short human-readable name for logs and stack dumps ("palm inside shell").
  [[nodiscard]] virtual std::string name() const = 0;
};

/// Bounds on the joint velocities themselves (joint limits, velocity limits): cheaper for the
/// solver than general rows, since each row touches one variable.
class JointVelocityBounds {
 public:
  virtual ~JointVelocityBounds() = default;
  /// Writes, for each of the dof joints, the allowed velocity interval [lower, upper] (rad/s) at q
  /// for a control period `dt` (s). Must not allocate and must give lower <= upper.
  virtual void evaluate(const TaskContext& context, double dt, Eigen::Ref<Eigen::VectorXd> lower,
                        Eigen::Ref<Eigen::VectorXd> upper) const = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

/// Lower and upper bounds of J q̇ that realise `dynamics` for a row with value e and allowed set
/// [e_lower, e_upper] (see the header comment).
[[nodiscard]] std::pair<double, double> velocity_bounds(double e, double e_lower, double e_upper,
                                                        const TaskDynamics& dynamics);

}  // namespace apple::control
