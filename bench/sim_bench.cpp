// apple bench sim: the physics step of scenarios/dense_storage.yaml (real-time factor = timestep / time per
// step; impl "apple" with the goods asleep as they are at rest, impl "no_sleep" solving every
// contact of the 24 bottles), one palm depth frame (offscreen render + noise, and the mj_ray
// reference), one lidar scan.

#include <benchmark/benchmark.h>
#include <fmt/core.h>
#include <mujoco/mujoco.h>

#include <cmath>

#include <string>
#include <vector>

#include "apple/sim/world.hpp"
#include "bench_report.hpp"

namespace apple::bench {
namespace {

std::shared_ptr<sim::World> dense_storage_world(bool sleep) {
  const std::string root = APPLE_SOURCE_ROOT;
  sim::Scenario scenario = sim::load_scenario_file(root + "/scenarios/dense_storage.yaml", root);
  scenario.sleep = sleep;
  auto world = std::make_shared<sim::World>(scenario);
  world->step_for(1.0);  // goods settled (and asleep, with sleeping)
  return world;
}

}  // namespace

void add_sim_cases() {
  auto world = dense_storage_world(true);
  auto awake = dense_storage_world(false);
  const std::string physics_case = fmt::format("physics_step_{}ms", std::lround(1e3 * world->timestep_s()));
  add_case(physics_case, "apple", [world](benchmark::State& state) {
    for (auto _ : state) world->step();
  });
  add_case(physics_case, "no_sleep", [awake](benchmark::State& state) {
    for (auto _ : state) awake->step();
  });
  add_case("palm_depth_frame", "apple", [world](benchmark::State& state) {
    interfaces::DepthFrame frame;
    for (auto _ : state) {
      const interfaces::DepthCameraStatus status = world->palm_camera().capture(frame);
      if (status != interfaces::DepthCameraStatus::kOk) {
        state.SkipWithError(fmt::format("palm camera capture: {}", interfaces::to_string(status)).c_str());
        break;
      }
      benchmark::DoNotOptimize(frame.cloud.x.data());
    }
  });
  // The reference: the same 640 x 480 depth image by one mj_ray per pixel (no noise).
  add_case("palm_depth_frame", "mj_ray", [world](benchmark::State& state) {
    const mjModel* m = world->model();
    const int cam = mj_name2id(m, mjOBJ_CAMERA, "palm_camera");
    const mjtNum* p = world->data()->cam_xpos + 3 * cam;
    const mjtNum* R = world->data()->cam_xmat + 9 * cam;
    const double fy = 240.0 / std::tan(0.5 * m->cam_fovy[cam] * 3.14159265358979323846 / 180.0);
    std::vector<float> depth(640 * 480);
    constexpr mjtByte kVisible[mjNGROUP] = {1, 1, 1, 0, 0, 0};  // visual groups (3: goods' collision geoms)
    for (auto _ : state) {
      for (int row = 0; row < 480; ++row) {
        for (int col = 0; col < 640; ++col) {
          const mjtNum c[3] = {(col + 0.5 - 320.0) / fy, -(row + 0.5 - 240.0) / fy, -1.0};
          const mjtNum dir[3] = {R[0] * c[0] + R[1] * c[1] + R[2] * c[2], R[3] * c[0] + R[4] * c[1] + R[5] * c[2],
                                 R[6] * c[0] + R[7] * c[1] + R[8] * c[2]};
          int geom = -1;
          depth[static_cast<std::size_t>(row * 640 + col)] =
              static_cast<float>(mj_ray(m, world->data(), p, dir, kVisible, 1, m->cam_bodyid[cam], &geom));
        }
      }
      benchmark::DoNotOptimize(depth.data());
    }
  });
  add_case("lidar_scan_32x360", "apple", [world](benchmark::State& state) {
    interfaces::LidarScan scan;
    for (auto _ : state) {
      const interfaces::LidarStatus status = world->lidar().capture(scan);
      if (status != interfaces::LidarStatus::kOk) {
        state.SkipWithError(fmt::format("lidar capture: {}", interfaces::to_string(status)).c_str());
        break;
      }
      benchmark::DoNotOptimize(scan.range_m.data());
    }
  });
}

}  // namespace apple::bench
