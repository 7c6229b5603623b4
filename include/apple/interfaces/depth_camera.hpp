#pragma once
// DepthCamera: the seam between apple and a depth camera (the palm's structured-light sensor, or
// sim::World's rendered one). A frame is an organized PointCloud in the camera's optical frame
// (z forward, x right, y down; m) plus the camera pose in the robot base frame at capture time.
//
// Contract (apple/testing/depth_camera_contract.hpp):
// - the cloud is organized, info().width x info().height, NaN where there is no measurement;
// - every finite point has info().min_range_m <= z <= info().max_range_m and projects back to its
//   own pixel through the pinhole intrinsics within one pixel;
// - T_base_camera is a rigid transform (orthonormal rotation);
// - consecutive frames have non-decreasing stamps.

#include <Eigen/Geometry>

#include <cstdint>

#include "apple/core/point_cloud.hpp"

namespace apple::interfaces {

struct DepthCameraInfo {
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  double fx = 0.0, fy = 0.0;  // px, focal lengths
  double cx = 0.0, cy = 0.0;  // px, principal point (pixel centres at integer + 0.5 convention: u = fx x/z + cx)
  double min_range_m = 0.3;
  double max_range_m = 5.0;
};

struct DepthFrame {
  double stamp_s = 0.0;
  PointCloud cloud;  // organized, in the camera optical frame
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();  // robot base (truck_base) <- camera
};

enum class [[nodiscard]] DepthCameraStatus : std::uint8_t {
  kOk,
  kNotReady,  ///< no frame available yet
  kFailed,    ///< the device or the renderer failed; the frame is unchanged
};

[[nodiscard]] constexpr const char* to_string(DepthCameraStatus status) {
  switch (status) {
    case DepthCameraStatus::kOk: return "ok";
    case DepthCameraStatus::kNotReady: return "not_ready";
    case DepthCameraStatus::kFailed: return "failed";
  }
  return "unknown";
}

class DepthCamera {
 public:
  virtual ~DepthCamera() = default;
  [[nodiscard]] virtual DepthCameraInfo info() const = 0;
  /// Fills `frame` (reusing its storage) with the newest frame.
  virtual DepthCameraStatus capture(DepthFrame& frame) = 0;
};

}  // namespace apple::interfaces
