#pragma once
// JointVector: joint positions, velocities or torques of any robot apple drives, sized by the model at
// run time within a fixed capacity, so a tick that copies or returns one never touches the heap.

#include <Eigen/Core>

namespace apple {

/// Most actuated joints a model may have: a 7-DoF arm on a 3-DoF base with room to spare. Every
/// per-joint buffer is sized by the model's own dof() within this capacity.
inline constexpr int kMaxDof = 12;

/// (dof x 1) rad or m, rad/s or m/s, N m or N; never heap-allocated.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;

}  // namespace apple
