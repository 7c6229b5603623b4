#pragma once
// Text of the skills' progress events. Internal to src/skills.

#include <fmt/core.h>

#include <Eigen/Core>

#include <string>

namespace apple::skills::detail {

/// "(0.750, -1.100, 0.269)": a point in m.
inline std::string point_text(const Eigen::Vector3d& p) { return fmt::format("({:.3f}, {:.3f}, {:.3f})", p.x(), p.y(), p.z()); }

}  // namespace apple::skills::detail
