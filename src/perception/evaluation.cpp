#include "apple/perception/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace apple::perception {
namespace {

ErrorStats stats_of(std::vector<double> values) {
  ErrorStats s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  auto at = [&values](double q) {
    return values[static_cast<std::size_t>(std::round(q * static_cast<double>(values.size() - 1)))];
  };
  s.median = at(0.5);
  s.p95 = at(0.95);
  s.max = values.back();
  return s;
}

// Distance of `p` from the axis line of a cylinder.
double across_axis(const Cylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - c.base;
  return (d - c.axis * c.axis.dot(d)).norm();
}

}  // namespace

std::uint64_t scene_seed(std::uint64_t seed, int index) {
  // splitmix64 of (seed, index): neighbouring seeds give unrelated scenes.
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(index) + 1;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

SceneEval evaluate_scene(const Scene& scene, const DetectionResult& result,
                         const DetectionEvalConfig& config, std::vector<double>* center_errors,
                         std::vector<double>* axis_errors_deg, std::vector<double>* radius_errors,
                         std::vector<double>* height_errors) {
  SceneEval eval{.seed = scene.seed, .status = result.status};
  std::vector<bool> required(scene.objects.size(), false), matched(scene.objects.size(), false);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const auto& o = scene.objects[k];
    required[k] = o.kind == ObjectKind::kUprightCylinder && !o.touches_border &&
                  o.visible_pixels >= config.min_visible_pixels &&
                  static_cast<double>(o.visible_pixels) >=
                      config.min_visible_fraction * static_cast<double>(o.silhouette_pixels);
    eval.required += required[k] ? 1 : 0;
  }
  for (const auto& det : result.cylinders) {
    // The nearest upright cylinder across its axis.
    std::size_t nearest = scene.objects.size();
    double nearest_distance = 1e9;
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
      const auto& o = scene.objects[k];
      if (o.kind != ObjectKind::kUprightCylinder) continue;
      const double d = across_axis(o.cylinder, det.center);
      if (d < nearest_distance) {
        nearest_distance = d;
        nearest = k;
      }
    }
    if (nearest == scene.objects.size()) {
      ++eval.false_positives;
      continue;
    }
    const auto& truth = scene.objects[nearest];
    if (!required[nearest]) {
      // Seen in part: whatever the detector makes of it is neither right nor wrong.
      if (nearest_distance <= truth.cylinder.radius + config.match_distance) {
        ++eval.ignored;
      } else {
        ++eval.false_positives;
      }
      continue;
    }
    if (nearest_distance > config.match_distance || matched[nearest]) {
      ++eval.false_positives;
      continue;
    }
    matched[nearest] = true;
    ++eval.true_positives;
    if (center_errors) center_errors->push_back((det.center - truth.center()).norm());
    if (axis_errors_deg) {
      const double c = std::min(1.0, std::abs(det.axis.dot(truth.cylinder.axis)));
      axis_errors_deg->push_back(std::acos(c) * 180.0 / std::numbers::pi);
    }
    if (radius_errors) radius_errors->push_back(std::abs(det.radius - truth.cylinder.radius));
    if (height_errors) height_errors->push_back(std::abs(det.height - truth.cylinder.height));
  }
  return eval;
}

DetectionEvalResult evaluate_detection(const DetectionEvalConfig& config) {
  DetectionEvalResult out;
  out.scenes = config.scenes;
  std::vector<double> center, axis, radius, height;
  DetectorWorkspace workspace;
  for (int i = 0; i < config.scenes; ++i) {
    const Scene scene = generate_scene(config.scene, scene_seed(config.seed, i));
    DetectorConfig detector = config.detector;
    detector.h_pallet = scene.pallet_top;
    const DetectionResult result = detect_objects(scene.cloud, scene.T_world_camera, detector, workspace);
    const SceneEval eval = evaluate_scene(scene, result, config, &center, &axis, &radius, &height);
    out.required += eval.required;
    out.true_positives += eval.true_positives;
    out.false_positives += eval.false_positives;
    out.ignored += eval.ignored;
    out.no_plane_scenes += result.status == DetectionStatus::kNoPlane ? 1 : 0;
    out.per_scene.push_back(eval);
  }
  out.recall = out.required == 0 ? 1.0 : static_cast<double>(out.true_positives) / static_cast<double>(out.required);
  const std::size_t claimed = out.true_positives + out.false_positives;
  out.precision = claimed == 0 ? 1.0 : static_cast<double>(out.true_positives) / static_cast<double>(claimed);
  out.center_error_m = stats_of(center);
  out.axis_error_deg = stats_of(axis);
  out.radius_error_m = stats_of(radius);
  out.height_error_m = stats_of(height);
  return out;
}

}  // namespace apple::perception
