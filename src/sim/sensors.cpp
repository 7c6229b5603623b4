// The depth cameras (the palm's and the fork camera: rendered, with structured-light noise) and the
// lidar (ray cast).

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "world_internal.hpp"

namespace apple::sim {

SimDepthCamera::SimDepthCamera(World::Impl& world, int camera, int site) : world_(world), camera_(camera), site_(site) {
  const double fovy = world.m->cam_fovy[camera] * std::numbers::pi / 180.0;
  info_.width = 640;
  info_.height = 480;
  info_.fy = 0.5 * info_.height / std::tan(0.5 * fovy);
  info_.fx = info_.fy;
  info_.cx = 0.5 * info_.width;
  info_.cy = 0.5 * info_.height;
  info_.min_range_m = 0.3;
  info_.max_range_m = 5.0;
  depth_m_.resize(static_cast<std::size_t>(info_.width) * info_.height);
  for (std::uint32_t col = 0; col < info_.width; ++col) {
    x_per_z_.push_back(static_cast<float>((static_cast<double>(col) + 0.5 - info_.cx) / info_.fx));
  }
  for (std::uint32_t row = 0; row < info_.height; ++row) {
    y_per_z_.push_back(static_cast<float>((static_cast<double>(row) + 0.5 - info_.cy) / info_.fy));
  }
  world_.ensure_renderer();
}

// Structured-light model (Kinect/Xtion class): sigma_z = s z², quantization step q z², missing
// pixels on depth discontinuities (the projector's shadow) and at random; nothing beyond the range.
// Allocation-free after the first frame: the depth buffer and the per-pixel ray factors are
// members, the cloud is reused when it has the right shape.
interfaces::DepthCameraStatus SimDepthCamera::capture(interfaces::DepthFrame& frame) {
  const std::size_t w = info_.width, h = info_.height;
  try {
    world_.renderer->render(world_.m, world_.d, camera_, static_cast<int>(w), static_cast<int>(h),
                            depth_m_, {});
  } catch (const std::runtime_error&) {
    return interfaces::DepthCameraStatus::kFailed;
  }
  const DepthNoiseSpec& noise = world_.scenario.palm_camera_noise;
  auto& cloud = frame.cloud;
  if (cloud.width != w || cloud.height != h || cloud.x.size() != w * h || !cloud.organized) {
    cloud = PointCloud::make_organized(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  }
  NoiseRng& rng = world_.rng;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  constexpr float kEdgeJump_m = 0.05F;
  const auto min_range = static_cast<float>(info_.min_range_m), max_range = static_cast<float>(info_.max_range_m);
  const auto sigma = static_cast<float>(noise.sigma_at_1m_m), quantum = static_cast<float>(noise.quantization_at_1m_m);
  const auto edge_dropout = static_cast<float>(noise.edge_dropout), random_dropout = static_cast<float>(noise.random_dropout);
  const auto jump = [](float a, float b) { return std::abs(a - b) > kEdgeJump_m; };
  for (std::size_t row = 0; row < h; ++row) {
    const float* depth_row = depth_m_.data() + row * w;
    const float* above = row > 0 ? depth_row - w : nullptr;
    const float* below = row + 1 < h ? depth_row + w : nullptr;
    const float y_per_z = y_per_z_[row];
    for (std::size_t col = 0; col < w; ++col) {
      const std::size_t i = row * w + col;
      float z = depth_row[col];
      bool missing = !(z >= min_range && z <= max_range);
      if (!missing && noise.enabled) {
        const bool edge = (col > 0 && jump(depth_row[col - 1], z)) || (col + 1 < w && jump(depth_row[col + 1], z)) ||
                          (above != nullptr && jump(above[col], z)) || (below != nullptr && jump(below[col], z));
        const float u = rng.uniform();
        if ((edge && u < edge_dropout) || u < random_dropout) {
          missing = true;
        } else {
          const float z2 = z * z;
          z += sigma * z2 * rng.gauss();
          const float step = quantum * z2;
          if (step > 0.0F) z = std::round(z / step) * step;
        }
      }
      if (missing) {
        cloud.x[i] = cloud.y[i] = cloud.z[i] = kNaN;
        continue;
      }
      cloud.x[i] = x_per_z_[col] * z;
      cloud.y[i] = y_per_z * z;
      cloud.z[i] = z;
    }
  }
  frame.stamp_s = world_.d->time;
  frame.T_base_camera = world_.T_world_base().inverse() * world_.T_world_site(site_);
  return interfaces::DepthCameraStatus::kOk;
}

namespace {

constexpr std::uint32_t kLidarAzimuthSteps = 360;

// mj_ray's arguments of the scan: the visible groups, the truck's own body excluded, one bin per
// azimuth step; the scan is instantaneous, so every ray leaves from the prepared origin.
// How far apart a sweep's columns may leave from: 1.5 m/s for 0.1 s, and the mast 1.7 m from the
// axle turning at 0.5 rad/s.
constexpr double kSweepTravel_m = 0.3;

RayCasterConfig lidar_caster_config(const World::Impl& world) {
  RayCasterConfig config{.body_exclude = world.truck_body, .azimuth_bins = static_cast<int>(kLidarAzimuthSteps),
                         .origin_travel_m = kSweepTravel_m};
  std::copy_n(kVisibleGroups, mjNGROUP, config.geomgroup.begin());
  return config;
}

}  // namespace

SimLidar::SimLidar(World::Impl& world)
    : world_(world), caster_(world.m, lidar_caster_config(world)), T_base_lidar_(world.T_world_base().inverse() * world.T_world_site(world.lidar_site)) {
  // HDL-32E class: 32 beams from +10 to -30 degrees, 1 degree azimuth steps, 10 Hz.
  info_.beams = 32;
  info_.azimuth_steps = kLidarAzimuthSteps;
  info_.rate_hz = 10.0;
  info_.min_range_m = 0.5;
  info_.max_range_m = 80.0;
  for (std::uint32_t b = 0; b < info_.beams; ++b) {
    info_.elevation_rad.push_back((10.0 - 40.0 * b / (info_.beams - 1)) * std::numbers::pi / 180.0);
  }
  for (std::uint32_t b = 0; b < info_.beams; ++b) {
    const double el = info_.elevation_rad[b];
    for (std::uint32_t a = 0; a < info_.azimuth_steps; ++a) {
      const double az = 2.0 * std::numbers::pi * a / info_.azimuth_steps;
      directions_lidar_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  }
}

// Per beam and azimuth step, what mj_ray returns (LidarRayCaster: one binning pre-pass per scan,
// then each ray tests only the geoms of its azimuth bin); the truck's own body is excluded. Column
// c is fired from where the truck was at its time in the sweep (PoseHistory), into the world as it
// is now (people and goods do not move within the sweep); a truck placed by the caller mid-sweep
// fires the whole scan from where it is. Ranges get Gaussian noise.
interfaces::LidarStatus SimLidar::capture(interfaces::LidarScan& scan) {
  const LidarModelConfig& cfg = world_.config.lidar;
  const bool history = cfg.motion_distortion && !world_.base_history.empty();
  const double stamp_s = history ? world_.base_history.newest_time_s() : world_.d->time;
  const Eigen::Isometry3d T_world_end = world_.T_world_base() * T_base_lidar_;
  scan.beams = info_.beams;
  scan.azimuth_steps = info_.azimuth_steps;
  scan.sweep_s = history ? 1.0 / info_.rate_hz : 0.0;
  scan.range_m.resize(directions_lidar_.size());
  caster_.prepare(world_.d, T_world_end.translation(), T_world_end.linear());
  const std::uint32_t steps = info_.azimuth_steps;
  for (std::uint32_t c = 0; c < steps; ++c) {
    Eigen::Isometry3d T_world_lidar = T_world_end;
    if (history) {
      const double t_c = stamp_s - scan.sweep_s * (1.0 - static_cast<double>(c + 1) / steps);
      T_world_lidar = world_.base_history.at(t_c) * T_base_lidar_;
      if ((T_world_lidar.translation() - T_world_end.translation()).norm() > kSweepTravel_m) {
        T_world_lidar = T_world_end;
      }
    }
    const Eigen::Vector3d p = T_world_lidar.translation();
    for (std::uint32_t b = 0; b < info_.beams; ++b) {
      const std::size_t i = static_cast<std::size_t>(b) * steps + c;
      const double t = caster_.cast(p, T_world_lidar.linear() * directions_lidar_[i]).distance;
      const double range = t >= 0.0 ? t + cfg.range_noise_m * world_.rng.gauss() : t;
      scan.range_m[i] = (range >= info_.min_range_m && range <= info_.max_range_m) ? static_cast<float>(range)
                                                                                  : std::numeric_limits<float>::quiet_NaN();
    }
  }
  scan.stamp_s = stamp_s;
  scan.T_base_lidar = T_base_lidar_;
  return interfaces::LidarStatus::kOk;
}

}  // namespace apple::sim
