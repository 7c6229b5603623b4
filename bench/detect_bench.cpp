// apple bench detect: one full 640 x 480 palm-camera frame through Algorithm 1, apple's pipeline
// against the same pipeline built from PCL components (detect_pcl_baseline.cpp, when built with
// APPLE_WITH_PCL).

#include <benchmark/benchmark.h>

#include "apple/perception/detector.hpp"
#include "apple/perception/synthetic.hpp"
#include "bench_report.hpp"

namespace apple::bench {

#ifdef APPLE_WITH_PCL
void add_detect_pcl_cases(const perception::Scene& scene, const perception::DetectorConfig& config);
#endif

namespace {

// A typical view: 8 cylinders and two distractors, camera about 1 m above the pallet.
perception::Scene bench_scene() {
  perception::SceneConfig config;
  config.min_cylinders = 8;
  config.max_cylinders = 8;
  config.min_camera_above = 0.9;
  config.max_camera_above = 1.0;
  return perception::generate_scene(config, 7);
}

}  // namespace

void add_detect_cases() {
  const perception::Scene scene = bench_scene();
  perception::DetectorConfig config;
  config.h_pallet = scene.pallet_top;
  add_case("frame_640x480", "apple", [scene, config](benchmark::State& state) {
    perception::DetectorWorkspace workspace;
    std::size_t found = 0;
    for (auto _ : state) {
      const auto result = perception::detect_objects(scene.cloud, scene.T_world_camera, config, workspace);
      found += result.cylinders.size();
      benchmark::DoNotOptimize(found);
    }
  });
#ifdef APPLE_WITH_PCL
  add_detect_pcl_cases(scene, config);
#endif
}

}  // namespace apple::bench
