#include "apple/core/point_cloud.hpp"

#include <fmt/core.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace apple {

PointCloud PointCloud::make_organized(std::uint32_t width, std::uint32_t height) {
  PointCloud cloud;
  cloud.width = width;
  cloud.height = height;
  cloud.organized = true;
  const std::size_t n = std::size_t{width} * height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.x.assign(n, nan);
  cloud.y.assign(n, nan);
  cloud.z.assign(n, nan);
  return cloud;
}

PointCloud PointCloud::make_unorganized(std::size_t count) {
  if (count > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument(fmt::format("PointCloud: {} points exceed the 32-bit width", count));
  }
  PointCloud cloud;
  cloud.width = static_cast<std::uint32_t>(count);
  cloud.height = 1;
  cloud.x.assign(count, 0.0f);
  cloud.y.assign(count, 0.0f);
  cloud.z.assign(count, 0.0f);
  return cloud;
}

bool PointCloud::is_finite(std::size_t i) const {
  return std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i]);
}

void PointCloud::push_back(const Eigen::Vector3f& p) {
  x.push_back(p.x());
  y.push_back(p.y());
  z.push_back(p.z());
  ++width;
}

void PointCloud::validate() const {
  const std::size_t n = std::size_t{width} * height;
  auto check = [n](const char* name, std::size_t length, bool optional) {
    if (length == n || (optional && length == 0)) return;
    throw std::invalid_argument(fmt::format("PointCloud: field '{}' has {} values, expected {}{}",
                                            name, length, n, optional ? " or 0" : ""));
  };
  check("x", x.size(), false);
  check("y", y.size(), false);
  check("z", z.size(), false);
  check("rgb", rgb.size(), true);
  check("intensity", intensity.size(), true);
  const bool with_normals = !normal_x.empty();
  check("normal_x", normal_x.size(), true);
  check("normal_y", normal_y.size(), !with_normals);
  check("normal_z", normal_z.size(), !with_normals);
  if (!with_normals && (!normal_y.empty() || !normal_z.empty())) {
    throw std::invalid_argument("PointCloud: normal_y or normal_z given without normal_x");
  }
}

std::size_t count_finite(const PointCloud& cloud) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) count += cloud.is_finite(i) ? 1 : 0;
  return count;
}

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T_to_from) {
  PointCloud out = cloud;
  const Eigen::Matrix3f R = T_to_from.linear().cast<float>();
  const Eigen::Vector3f t = T_to_from.translation().cast<float>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    out.set_point(i, R * cloud.point(i) + t);
    if (cloud.has_normals()) {
      const Eigen::Vector3f n = R * Eigen::Vector3f(cloud.normal_x[i], cloud.normal_y[i],
                                                    cloud.normal_z[i]);
      out.normal_x[i] = n.x();
      out.normal_y[i] = n.y();
      out.normal_z[i] = n.z();
    }
  }
  return out;
}

}  // namespace apple
