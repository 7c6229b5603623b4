#pragma once
// Deterministic stacks of the shapes of the arm controller, shared by tests, bench/ and docs.
// Rows are Jacobian-like (entries of order 1, velocities in rad/s and m/s); the same seed always
// gives the same stack.

#include <cstdint>

#include "apple/hqp/stack.hpp"

namespace apple::testing {

/// n = 7. Level 0: 7 double-sided joint velocity bounds; level 1: 3 equalities (position);
/// level 2: 3 equalities (orientation); level 3: 7 equalities (posture).
[[nodiscard]] hqp::Stack make_stack_a(std::uint32_t seed = 1);

/// stack_a with 2 one-sided inequality rows added to level 1 (after its 3 equalities).
[[nodiscard]] hqp::Stack make_stack_b(std::uint32_t seed = 1);

/// n = 7. Level 0: 7 joint bounds and 10 distance inequalities (a x >= b); level 1: a grasp
/// interval of 6 rows (2 double-sided plane rows, 1 equality, 2 cone inequalities, 1 shell
/// double-sided row); level 2: 7 posture equalities.
[[nodiscard]] hqp::Stack make_grasp_like_stack(std::uint32_t seed = 1);

}  // namespace apple::testing
