#include "apple/perception/fork_mask.hpp"

#include <cmath>
#include <limits>

namespace apple::perception {

std::size_t mask_forks(PointCloud& cloud, const Eigen::Isometry3d& T_base_camera, const catalog::TruckGeometry& truck,
                       double fork_height_m, double margin_m) {
  const double x_min = truck.mast_front_x_m - truck.fork_length_m - margin_m, x_max = truck.mast_front_x_m + margin_m;
  const double z_min = fork_height_m - truck.fork_thickness_m - margin_m, z_max = fork_height_m + margin_m;
  const double half_width = 0.5 * truck.fork_width_m + margin_m;
  const Eigen::Matrix3f R = T_base_camera.rotation().cast<float>();
  const Eigen::Vector3f t = T_base_camera.translation().cast<float>();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  std::size_t removed = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_finite(i)) continue;
    const Eigen::Vector3f p = R * cloud.point(i) + t;
    const bool along = p.x() >= x_min && p.x() <= x_max && p.z() >= z_min && p.z() <= z_max;
    if (!along || std::abs(std::abs(p.y()) - truck.fork_center_y_m) > half_width) continue;
    cloud.x[i] = cloud.y[i] = cloud.z[i] = kNaN;
    ++removed;
  }
  return removed;
}

}  // namespace apple::perception
