#pragma once
// A camera on the truck sees the truck's own forks: their top faces are at pallet-pocket height,
// right in the pallet detector's band, and near the camera they hold tens of thousands of points
// that pass for small vertical faces. mask_forks removes them (sets them NaN) before detection.

#include <Eigen/Geometry>

#include <cstddef>

#include "apple/catalog/catalog.hpp"
#include "apple/core/point_cloud.hpp"

namespace apple::perception {

/// Sets NaN every point of `cloud` (camera frame; T_base_camera its pose in the truck base frame)
/// inside one of the two forks of `truck` (catalog::TruckGeometry: from the backrest fork_length
/// backwards, fork_width wide at +-fork_center_y, fork_thickness below their top at
/// `fork_height_m`), each grown by `margin_m` (the camera's noise). Returns how many it removed.
std::size_t mask_forks(PointCloud& cloud, const Eigen::Isometry3d& T_base_camera, const catalog::TruckGeometry& truck,
                       double fork_height_m, double margin_m = 0.03);

}  // namespace apple::perception
