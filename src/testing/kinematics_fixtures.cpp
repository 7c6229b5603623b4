#include "apple/testing/kinematics_fixtures.hpp"

#include "apple/core/se3.hpp"

namespace apple::testing {

JointVector random_configuration(const robot::Model& model, std::mt19937& rng, double inset) {
  JointVector q(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    std::uniform_real_distribution<double> within(model.limits(j).lower + inset, model.limits(j).upper - inset);
    q[j] = within(rng);
  }
  return q;
}

namespace {

/// Calls `column(j, plus, minus)` with the kinematics at q ± h along joint j, for every joint.
template <typename Column>
void central_differences(const robot::Model& model, const JointVector& q, double h, Column column) {
  robot::KinematicsData plus(model), minus(model);
  for (int j = 0; j < model.dof(); ++j) {
    JointVector qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    robot::forward_kinematics(model, qp, plus);
    robot::forward_kinematics(model, qm, minus);
    column(j, plus, minus);
  }
}

}  // namespace

robot::Jacobian finite_difference_frame_jacobian(const robot::Model& model, const JointVector& q, int link, double h) {
  robot::Jacobian J = robot::Jacobian::Zero(6, model.dof());
  const auto i = static_cast<std::size_t>(link);
  central_differences(model, q, h, [&](int j, const robot::KinematicsData& plus, const robot::KinematicsData& minus) {
    const Eigen::Isometry3d& Tp = plus.T_root_link[i];
    const Eigen::Isometry3d& Tm = minus.T_root_link[i];
    J.col(j).head<3>() = (Tp.translation() - Tm.translation()) / (2 * h);
    J.col(j).tail<3>() = rotation_log(Tp.linear() * Tm.linear().transpose()) / (2 * h);
  });
  return J;
}

robot::Jacobian finite_difference_point_jacobian(const robot::Model& model, const JointVector& q, int link,
                                                 const Eigen::Vector3d& p_link, double h) {
  robot::Jacobian J = robot::Jacobian::Zero(6, model.dof());
  const auto i = static_cast<std::size_t>(link);
  central_differences(model, q, h, [&](int j, const robot::KinematicsData& plus, const robot::KinematicsData& minus) {
    J.col(j).head<3>() = (plus.T_root_link[i] * p_link - minus.T_root_link[i] * p_link) / (2 * h);
  });
  return J;
}

}  // namespace apple::testing
