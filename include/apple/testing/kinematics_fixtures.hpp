#pragma once
// Kinematics fixtures for tests of any robot::Model: seeded random configurations within the
// limits, and the central-difference Jacobians the analytic ones are checked against.

#include <Eigen/Core>

#include <random>

#include "apple/robot/kinematics.hpp"

namespace apple::testing {

/// Each joint uniform in [lower + inset, upper - inset] of its limits.
[[nodiscard]] JointVector random_configuration(const robot::Model& model, std::mt19937& rng, double inset = 0.0);

/// Central differences of forward kinematics at q, one joint at a time with step h: the frame
/// Jacobian [v; ω] (6 x dof) of link `link`'s origin, the rotation part from the log of the relative
/// rotation.
[[nodiscard]] robot::Jacobian finite_difference_frame_jacobian(const robot::Model& model, const JointVector& q, int link, double h);

/// The same for the point `p_link` fixed on `link` (3 x dof, in the first three rows of a Jacobian;
/// the rotation rows are zero).
[[nodiscard]] robot::Jacobian finite_difference_point_jacobian(const robot::Model& model, const JointVector& q, int link,
                                                               const Eigen::Vector3d& p_link, double h);

}  // namespace apple::testing
