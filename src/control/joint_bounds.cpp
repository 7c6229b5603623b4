// JointPositionLimits and JointVelocityLimits.

#include <algorithm>

#include "apple/control/task_library.hpp"

namespace apple::control {

void JointPositionLimits::evaluate(const TaskContext& context, double dt, Eigen::Ref<Eigen::VectorXd> lower,
                                   Eigen::Ref<Eigen::VectorXd> upper) const {
  for (int j = 0; j < context.model.dof(); ++j) {
    const robot::JointLimits& limits = context.model.limits(j);
    const double q = context.q[j];
    // Exponential approach to the margin, and never a step that crosses the limit itself.
    double low = std::max(-gain_ * (q - (limits.lower + margin_)), (limits.lower - q) / dt);
    double high = std::min(-gain_ * (q - (limits.upper - margin_)), (limits.upper - q) / dt);
    low = std::clamp(low, -limits.velocity, limits.velocity);
    high = std::clamp(high, -limits.velocity, limits.velocity);
    if (low > high) low = high = 0.5 * (low + high);  // margins wider than the range
    lower[j] = low;
    upper[j] = high;
  }
}

void JointVelocityLimits::evaluate(const TaskContext& context, double, Eigen::Ref<Eigen::VectorXd> lower,
                                   Eigen::Ref<Eigen::VectorXd> upper) const {
  for (int j = 0; j < context.model.dof(); ++j) {
    upper[j] = scale_ * context.model.limits(j).velocity;
    lower[j] = -upper[j];
  }
}

}  // namespace apple::control
