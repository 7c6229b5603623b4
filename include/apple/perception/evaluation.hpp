#pragma once
// Accuracy of the detector against the synthetic generator's ground truth (`apple eval detect`).
//
// Per scene the detector gets the true pallet top as h_pallet. A ground-truth upright cylinder is
// *required* when it is fully inside the image, at least `min_visible_fraction` of its silhouette is
// visible and it covers at least `min_visible_pixels`; the others may be found or not.
// A detection whose centre is within `match_distance` (across the axis) of a required cylinder is a
// true positive (a second one on the same cylinder is a false positive); near an optional
// cylinder it is ignored; anything else (boxes, lying cylinders, nothing) is a false positive.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "apple/perception/detector.hpp"
#include "apple/perception/synthetic.hpp"

namespace apple::perception {

struct DetectionEvalConfig {
  int scenes = 100;
  std::uint64_t seed = 1;
  SceneConfig scene{};
  DetectorConfig detector{};
  double match_distance = 0.02;       // m
  double min_visible_fraction = 0.6;
  std::size_t min_visible_pixels = 300;
};

struct ErrorStats {
  double median = 0.0, p95 = 0.0, max = 0.0;
  std::size_t n = 0;
};

/// The outcome of one scene, for tests that look at individual failures.
struct SceneEval {
  std::uint64_t seed = 0;
  DetectionStatus status = DetectionStatus::kEmptyCloud;
  std::size_t required = 0, true_positives = 0, false_positives = 0, ignored = 0;
};

struct DetectionEvalResult {
  int scenes = 0;
  std::size_t required = 0, true_positives = 0, false_positives = 0, ignored = 0;
  std::size_t no_plane_scenes = 0;
  double recall = 1.0, precision = 1.0;
  ErrorStats center_error_m, axis_error_deg, radius_error_m, height_error_m;
  std::vector<SceneEval> per_scene;
};

/// The seed of scene `index` of an evaluation with seed `seed` (scenes are independent).
[[nodiscard]] std::uint64_t scene_seed(std::uint64_t seed, int index);

/// Matches `result` against `scene` and appends the errors of the true positives.
[[nodiscard]] SceneEval evaluate_scene(const Scene& scene, const DetectionResult& result,
                                       const DetectionEvalConfig& config,
                                       std::vector<double>* center_errors = nullptr,
                                       std::vector<double>* axis_errors_deg = nullptr,
                                       std::vector<double>* radius_errors = nullptr,
                                       std::vector<double>* height_errors = nullptr);

[[nodiscard]] DetectionEvalResult evaluate_detection(const DetectionEvalConfig& config);

}  // namespace apple::perception
