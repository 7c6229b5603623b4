#include "apple/perception/detector.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "apple/core/se3.hpp"
#include "apple/core/statistics.hpp"

namespace apple::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Plane frame: z along the normal, x along world x projected into the plane, origin at `point`.
Eigen::Isometry3d plane_frame(const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX() - normal * normal.x();
  if (ex.norm() < 1e-6) ex = Eigen::Vector3d::UnitY() - normal * normal.y();
  ex.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = ex;
  T.linear().col(1) = normal.cross(ex);
  T.linear().col(2) = normal;
  T.translation() = point;
  return T;
}

// Least-squares plane (normal up) of the accumulated first and second moments.
struct Moments {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  std::size_t count = 0;
  void add(const Eigen::Vector3d& p) {
    sum += p;
    outer += p * p.transpose();
    ++count;
  }
  [[nodiscard]] Eigen::Vector3d mean() const { return sum / static_cast<double>(count); }
  [[nodiscard]] Eigen::Matrix3d covariance() const {
    const Eigen::Vector3d m = mean();
    return outer / static_cast<double>(count) - m * m.transpose();
  }
};

}  // namespace

std::string_view to_string(DetectionStatus status) {
  switch (status) {
    case DetectionStatus::kFound: return "found";
    case DetectionStatus::kNothingFound: return "nothing_found";
    case DetectionStatus::kNoPlane: return "no_plane";
    case DetectionStatus::kEmptyCloud: return "empty_cloud";
  }
  return "unknown";
}

std::string_view to_string(PlaneStatus status) {
  switch (status) {
    case PlaneStatus::kFound: return "found";
    case PlaneStatus::kNoHypothesis: return "no_hypothesis";
    case PlaneStatus::kTooFewLeft: return "too_few_left";
    case PlaneStatus::kAttemptsUsed: return "attempts_used";
  }
  return "unknown";
}

std::string_view to_string(ClusterVerdict verdict) {
  switch (verdict) {
    case ClusterVerdict::kCylinder: return "cylinder";
    case ClusterVerdict::kTilted: return "tilted";
    case ClusterVerdict::kTooWide: return "too_wide";
    case ClusterVerdict::kNotRound: return "not_round";
    case ClusterVerdict::kTooLow: return "too_low";
  }
  return "unknown";
}

HorizontalPlaneSearch support_plane_search(const DetectorConfig& config) {
  return {.height = config.h_pallet,
          .tolerance = config.e_pallet,
          .max_tilt = config.alpha,
          .threshold = config.plane_threshold,
          .refit_fraction = config.plane_refit_fraction,
          .iterations = config.ransac_iterations,
          .sample_window_px = config.sample_window_px,
          .score_points = config.ransac_score_points,
          .max_attempts = config.max_plane_attempts,
          .min_remaining_fraction = config.min_remaining_fraction,
          .min_inliers = config.min_plane_inliers,
          .seed = config.seed};
}

DetectorConfig detector_config_from(const ConfigNode& node) {
  DetectorConfig config;
  read_config(node, config);
  return config;
}

std::size_t transform_to_world(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                               DetectorWorkspace& ws) {
  const Eigen::Matrix3d R = T_world_camera.linear();
  if (!T_world_camera.matrix().allFinite() || !is_rotation(R, 1e-4)) {
    throw std::invalid_argument(fmt::format(
        "T_world_camera: the linear part is not a rotation (det {:.6f}, |R^T R - I| {:.2e})",
        R.determinant(), (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff()));
  }
  const std::size_t n = cloud.size();
  ws.x.resize(n);
  ws.y.resize(n);
  ws.z.resize(n);
  ws.valid.clear();
  ws.valid.reserve(n);
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f t = T_world_camera.translation().cast<float>();
  for (std::size_t i = 0; i < n; ++i) {
    const float px = cloud.x[i], py = cloud.y[i], pz = cloud.z[i];
    if (!(std::isfinite(px) && std::isfinite(py) && std::isfinite(pz))) {
      ws.x[i] = ws.y[i] = ws.z[i] = kNaN;
      continue;
    }
    ws.x[i] = Rf(0, 0) * px + Rf(0, 1) * py + Rf(0, 2) * pz + t.x();
    ws.y[i] = Rf(1, 0) * px + Rf(1, 1) * py + Rf(1, 2) * pz + t.y();
    ws.z[i] = Rf(2, 0) * px + Rf(2, 1) * py + Rf(2, 2) * pz + t.z();
    ws.valid.push_back(static_cast<std::uint32_t>(i));
  }
  return n - ws.valid.size();
}

PlaneStatus find_support_plane(const PointCloud& layout, const HorizontalPlaneSearch& search,
                               DetectorWorkspace& ws, SupportPlane& result) {
  std::mt19937_64 rng(search.seed);
  const double cos_alpha = std::cos(search.max_tilt);
  const auto thr = static_cast<float>(search.threshold);
  auto point = [&ws](std::uint32_t i) {
    return Eigen::Vector3d(ws.x[i], ws.y[i], ws.z[i]);
  };
  ws.active.assign(ws.valid.begin(), ws.valid.end());
  const double original = static_cast<double>(ws.valid.size());
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  bool found = false;
  PlaneStatus status = PlaneStatus::kAttemptsUsed;

  for (int attempt = 1; attempt <= search.max_attempts && !found; ++attempt) {
    result.attempts = attempt;
    const std::size_t m = ws.active.size();
    if (m < 3 || static_cast<double>(m) < search.min_remaining_fraction * original) {
      status = PlaneStatus::kTooFewLeft;
      break;
    }
    // Hypotheses start from points at the expected height: with the deck mostly hidden under a
    // dense layer of goods, a random first point lies on it too rarely.
    ws.plane_candidates.clear();
    for (const std::uint32_t i : ws.active) {
      if (std::abs(ws.z[i] - search.height) <= search.tolerance) ws.plane_candidates.push_back(i);
    }
    if (ws.plane_candidates.empty()) {
      status = PlaneStatus::kNoHypothesis;
      break;
    }
    std::uniform_int_distribution<std::size_t> pick_candidate(0, ws.plane_candidates.size() - 1);
    std::uniform_int_distribution<std::size_t> pick(0, m - 1);
    const std::size_t score_count =
        std::min<std::size_t>(static_cast<std::size_t>(search.score_points), m);
    // Scoring subset: the same points for every hypothesis of this attempt.
    ws.scratch.resize(3 * score_count);
    for (std::size_t s = 0; s < score_count; ++s) {
      const std::uint32_t i = ws.active[pick(rng)];
      ws.scratch[3 * s] = ws.x[i];
      ws.scratch[3 * s + 1] = ws.y[i];
      ws.scratch[3 * s + 2] = ws.z[i];
    }
    const auto W = static_cast<int>(layout.width), H = static_cast<int>(layout.height);
    std::uniform_int_distribution<int> near(-search.sample_window_px, search.sample_window_px);
    auto pick_near = [&](std::uint32_t i0, std::uint32_t& i) {
      const int r = static_cast<int>(i0) / W + near(rng), c = static_cast<int>(i0) % W + near(rng);
      if (r < 0 || c < 0 || r >= H || c >= W) return false;
      i = static_cast<std::uint32_t>(r * W + c);
      return std::isfinite(ws.x[i]) && std::abs(ws.z[i] - search.height) <= search.tolerance;
    };
    int best_score = -1;
    Eigen::Vector3d best_normal = Eigen::Vector3d::UnitZ();
    double best_offset = 0.0;
    for (int it = 0; it < search.iterations; ++it) {
      // On a depth image the second and third points come from the first one's neighbourhood
      // (NAPSAC-style), so a plane that fills a small part of the view is still sampled often.
      const std::uint32_t i0 = ws.plane_candidates[pick_candidate(rng)];
      std::uint32_t i1 = 0, i2 = 0;
      if (layout.organized) {
        if (!pick_near(i0, i1) || !pick_near(i0, i2)) continue;
      } else {
        i1 = ws.plane_candidates[pick_candidate(rng)];
        i2 = ws.plane_candidates[pick_candidate(rng)];
      }
      const Eigen::Vector3d p0 = point(i0), p1 = point(i1), p2 = point(i2);
      Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
      const double norm = n.norm();
      if (norm < 1e-9) continue;
      n /= norm;
      if (n.z() < 0.0) n = -n;
      if (n.z() < cos_alpha) continue;  // Algorithm 1's n.z >= cos(alpha), checked before scoring
      const double height = (p0.z() + p1.z() + p2.z()) / 3.0;
      if (std::abs(height - search.height) > search.tolerance) continue;
      const double d = n.dot(p0);
      int score = 0;
      for (std::size_t s = 0; s < score_count; ++s) {
        const double e = n.x() * ws.scratch[3 * s] + n.y() * ws.scratch[3 * s + 1] +
                         n.z() * ws.scratch[3 * s + 2] - d;
        score += std::abs(e) < search.threshold ? 1 : 0;
      }
      if (score > best_score) {
        best_score = score;
        best_normal = n;
        best_offset = d;
      }
    }
    if (best_score < 3) {
      status = PlaneStatus::kNoHypothesis;
      break;
    }
    // Least-squares refits on the inliers (a strided subset is plenty for 3 DoF), each on the last
    // estimate's: three within the threshold (a tilted hypothesis turns onto the deck), then two
    // within refit_fraction of it. With goods packed densely little of the deck is seen, and the
    // lowest centimetre of every wall facing the camera, within the threshold, tilted a single
    // refit by up to 7 deg.
    const std::size_t stride = std::max<std::size_t>(1, m / 20000);
    normal = best_normal;
    offset = best_offset;
    centroid = Eigen::Vector3d(0, 0, best_offset / best_normal.z());
    const double tight = search.refit_fraction * search.threshold;
    for (const double band : {search.threshold, search.threshold, search.threshold, tight, tight}) {
      Moments moments;
      for (std::size_t a = 0; a < m; a += stride) {
        const Eigen::Vector3d p = point(ws.active[a]);
        if (std::abs(normal.dot(p) - offset) < band) moments.add(p);
      }
      if (moments.count < 3) break;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(moments.covariance());
      Eigen::Vector3d n = eig.eigenvectors().col(0);
      if (n.z() < 0.0) n = -n;
      centroid = moments.mean();
      normal = n;
      offset = n.dot(centroid);
    }
    std::size_t inliers = 0;
    const Eigen::Vector3f nf = normal.cast<float>();
    const auto df = static_cast<float>(offset);
    for (const std::uint32_t i : ws.active) {
      inliers += std::abs(nf.x() * ws.x[i] + nf.y() * ws.y[i] + nf.z() * ws.z[i] - df) < thr ? 1 : 0;
    }
    const bool acceptable = normal.z() >= cos_alpha &&
                            std::abs(centroid.z() - search.height) <= search.tolerance &&
                            inliers >= search.min_inliers;
    if (acceptable) {
      found = true;
      result.inliers = inliers;
      break;
    }
    // A wrong plane: remove its inliers and search again (Algorithm 1's loop).
    std::erase_if(ws.active, [&](std::uint32_t i) {
      return std::abs(nf.x() * ws.x[i] + nf.y() * ws.y[i] + nf.z() * ws.z[i] - df) < thr;
    });
  }
  if (!found) return status;

  result.plane = Plane{.normal = normal, .offset = offset};
  result.T_world_plane = plane_frame(normal, centroid - normal * (normal.dot(centroid) - offset));

  // Heights above the plane for every valid point, and the hull candidates of the inliers: on a
  // depth image the inliers of one pixel row lie on one line of the plane, so only each row's
  // (and column's) first and last inlier can be hull vertices.
  const std::size_t n_points = ws.x.size();
  ws.height.resize(n_points);
  const Eigen::Vector3f nf = normal.cast<float>();
  const auto df = static_cast<float>(offset);
  const Eigen::Isometry3d T_plane_world = result.T_world_plane.inverse();
  ws.hull_candidates.clear();
  auto to_plane = [&](std::uint32_t i) {
    const Eigen::Vector3d q = T_plane_world * point(i);
    return Vec2(q.x(), q.y());
  };
  if (layout.organized) {
    const std::uint32_t W = layout.width;
    constexpr auto kNone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> col_first(W, kNone), col_last(W, kNone);
    std::uint32_t row = kNone, row_first = kNone, row_last = kNone;
    auto flush_row = [&] {
      if (row_first == kNone) return;
      ws.hull_candidates.push_back(to_plane(row_first));
      if (row_last != row_first) ws.hull_candidates.push_back(to_plane(row_last));
    };
    for (const std::uint32_t i : ws.valid) {
      const float h = nf.x() * ws.x[i] + nf.y() * ws.y[i] + nf.z() * ws.z[i] - df;
      ws.height[i] = h;
      if (std::abs(h) >= thr) continue;
      const std::uint32_t r = i / W, c = i % W;
      if (r != row) {
        flush_row();
        row = r;
        row_first = i;
      }
      row_last = i;
      if (col_first[c] == kNone) col_first[c] = i;
      col_last[c] = i;
    }
    flush_row();
    for (std::uint32_t c = 0; c < W; ++c) {
      if (col_first[c] == kNone) continue;
      ws.hull_candidates.push_back(to_plane(col_first[c]));
      ws.hull_candidates.push_back(to_plane(col_last[c]));
    }
  } else {
    for (const std::uint32_t i : ws.valid) {
      const float h = nf.x() * ws.x[i] + nf.y() * ws.y[i] + nf.z() * ws.z[i] - df;
      ws.height[i] = h;
      if (std::abs(h) < thr) ws.hull_candidates.push_back(to_plane(i));
    }
  }
  result.box = min_area_rectangle(ws.hull_candidates);
  return PlaneStatus::kFound;
}

namespace {

// Whether a pixel of the cluster lies on the image border (two pixels in): the object may be cut
// off. With `cylinder`, only the cluster's pixels within its circle (a cylinder split out of it).
bool touches_border(std::span<const std::uint32_t> indices, const PointCloud& cloud, const DetectedCylinder* cylinder,
                    const SupportPlane& plane, const DetectorWorkspace& ws) {
  const Eigen::Isometry3d T_plane_world = plane.T_world_plane.inverse();
  const Eigen::Vector2d center = cylinder ? Eigen::Vector2d((T_plane_world * cylinder->center).head<2>()) : Eigen::Vector2d::Zero();
  for (const std::uint32_t i : indices) {
    const std::uint32_t r = i / cloud.width, col = i % cloud.width;
    if (r > 1 && col > 1 && r + 2 < cloud.height && col + 2 < cloud.width) continue;
    if (cylinder == nullptr) return true;
    const Eigen::Vector2d q = (T_plane_world * Eigen::Vector3d(ws.x[i], ws.y[i], ws.z[i])).head<2>();
    if ((q - center).norm() <= cylinder->radius + 0.01) return true;
  }
  return false;
}

}  // namespace

ClusterVerdict analyze_cluster(std::span<const std::uint32_t> indices, const SupportPlane& plane,
                               const DetectorConfig& config, DetectorWorkspace& ws,
                               DetectedCylinder& out) {
  // Maximum-likelihood Gaussian of the cluster (divides by N), reported as Algorithm 1 does.
  Moments moments;
  for (const std::uint32_t i : indices) moments.add(Eigen::Vector3d(ws.x[i], ws.y[i], ws.z[i]));
  out.points = indices.size();
  out.mean = moments.mean();
  out.covariance = moments.covariance();
  const Eigen::Vector3d& n = plane.plane.normal;
  // Points in the plane frame: (u, v) across the axis, h along it; the top disc (within top_band
  // of the top) apart from the wall below it.
  const Eigen::Isometry3d T_plane_world = plane.T_world_plane.inverse();
  // The fits need a few thousand points at most; a near object brings tens of thousands.
  const std::size_t stride =
      std::max<std::size_t>(1, (indices.size() + config.max_fit_points - 1) / config.max_fit_points);
  ws.scratch.clear();
  for (std::size_t k = 0; k < indices.size(); k += stride) ws.scratch.push_back(ws.height[indices[k]]);
  const double top = quantile_in_place(ws.scratch, 0.98);
  if (top < config.min_height) return ClusterVerdict::kTooLow;
  ws.wall.clear();
  ws.top.clear();
  Moments wall_moments;
  // The fits need a few thousand points at most; a near object brings tens of thousands.
  for (std::size_t k = 0; k < indices.size(); k += stride) {
    const std::uint32_t i = indices[k];
    const Eigen::Vector3d p(ws.x[i], ws.y[i], ws.z[i]);
    const Eigen::Vector3d q = T_plane_world * p;
    if (q.z() < top - config.top_band) {
      ws.wall.emplace_back(q.x(), q.y());
      wall_moments.add(p);
    } else {
      ws.top.emplace_back(q.x(), q.y());
    }
  }

  // Main-axis test. The paper tests the largest eigenvector q1 of the cluster with a signed q1.z,
  // which misses axes pointing down; and a one-sided view (the top disc plus the near half of the
  // wall) tilts q1 towards the camera. So q1 comes from the wall points alone, and it is tested
  // only where it means something: on an elongated wall (lambda1 >= elongation * lambda2), a q1
  // between alpha_axis and 90 deg - alpha_axis from the normal is a leaning object. A horizontal
  // q1 is a squat upright cylinder or a lying one; the circle test tells them apart.
  out.pca_axis = n;
  if (wall_moments.count >= config.min_wall_points) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> wall_eig;
    wall_eig.computeDirect(wall_moments.covariance());
    const Eigen::Vector3d lambda = wall_eig.eigenvalues();  // ascending
    Eigen::Vector3d q1 = wall_eig.eigenvectors().col(2);
    if (q1.dot(n) < 0.0) q1 = -q1;  // either direction
    out.pca_axis = q1;
    const bool elongated = lambda(2) >= config.elongation * lambda(1);
    const double c = q1.dot(n);
    if (elongated && c < std::cos(config.alpha_axis) && c > std::sin(config.alpha_axis)) {
      return ClusterVerdict::kTilted;
    }
  }

  const bool have_wall = ws.wall.size() >= config.min_wall_points;
  Circle2 circle;
  if (have_wall) {
    // Wall points lie on the circle; top-disc points must lie inside it.
    Circle2 initial = fit_circle_algebraic(ws.wall);
    if (!(initial.radius > 0.0) || initial.radius > 4.0 * config.r_max) {
      initial = {.center = Vec2::Zero(), .radius = 0.0};
      for (const Vec2& p : ws.wall) initial.center += p;
      initial.center /= static_cast<double>(ws.wall.size());
      initial.radius = config.r_max;
    }
    circle = fit_circle_geometric(ws.wall, ws.top, initial);
    out.circle_rms = circle.rms_error;
    out.radius = circle.radius;
    const CircleSupport support = circle_support(ws.wall, circle);
    out.visible_arc_rad = support.arc_rad;
    out.center_sigma_m = support.center_sigma_m;
    if (circle.rms_error > config.max_circle_rms) return ClusterVerdict::kNotRound;
  } else {
    // Only the top is seen (a camera straight above): it must be a disc. Its centroid is the
    // centre, its outermost points give the radius, and its convex hull must fill the circle (a
    // box top fills at most 2/pi of its circumcircle, a lying cylinder's crest far less).
    if (ws.top.size() < config.min_wall_points) return ClusterVerdict::kNotRound;
    Vec2 mean = Vec2::Zero();
    for (const Vec2& p : ws.top) mean += p;
    mean /= static_cast<double>(ws.top.size());
    ws.scratch.clear();
    for (const Vec2& p : ws.top) ws.scratch.push_back((p - mean).norm());
    circle = {.center = mean, .radius = quantile_in_place(ws.scratch, 0.99)};
    const auto hull = convex_hull(ws.top);
    double area = 0.0;
    for (std::size_t k = 0; k < hull.size(); ++k) {
      const Vec2& p = hull[k];
      const Vec2& q = hull[(k + 1) % hull.size()];
      area += 0.5 * (p.x() * q.y() - p.y() * q.x());
    }
    out.radius = circle.radius;
    // The whole disc is seen: the centroid of n points spread over it.
    out.visible_arc_rad = 2.0 * std::numbers::pi;
    out.center_sigma_m = 0.5 * circle.radius / std::sqrt(static_cast<double>(ws.top.size()));
    if (area < config.min_disc_fill * std::numbers::pi * circle.radius * circle.radius) {
      return ClusterVerdict::kNotRound;
    }
  }
  if (circle.radius > config.r_max || circle.radius < config.r_min) return ClusterVerdict::kTooWide;

  // Top height: the median of the inner top disc, free of the rim's lower points.
  ws.scratch.clear();
  for (std::size_t k = 0; k < indices.size(); k += stride) {
    const std::uint32_t i = indices[k];
    const Eigen::Vector3d q = T_plane_world * Eigen::Vector3d(ws.x[i], ws.y[i], ws.z[i]);
    if (q.z() >= top - config.top_band &&
        (Vec2(q.x(), q.y()) - circle.center).norm() < 0.8 * circle.radius) {
      ws.scratch.push_back(q.z());
    }
  }
  const double height = ws.scratch.size() >= 10 ? quantile_in_place(ws.scratch, 0.5) : top;
  out.height = height;
  out.axis = n;
  out.center = plane.T_world_plane * Eigen::Vector3d(circle.center.x(), circle.center.y(), 0.5 * height);
  return ClusterVerdict::kCylinder;
}

DetectionResult detect_objects(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                               const DetectorConfig& config, DetectorWorkspace& ws) {
  cloud.validate();
  DetectionResult result;
  result.invalid_points = transform_to_world(cloud, T_world_camera, ws);
  result.valid_points = ws.valid.size();
  if (ws.valid.empty()) {
    result.status = DetectionStatus::kEmptyCloud;
    return result;
  }
  result.plane_status = find_support_plane(cloud, support_plane_search(config), ws, result.plane);
  if (result.plane_status != PlaneStatus::kFound) {
    result.status = DetectionStatus::kNoPlane;
    return result;
  }
  // Crop: inside the pallet box, between crop_min_height and d_eps above the plane.
  const Eigen::Isometry3d T_plane_world = result.plane.T_world_plane.inverse();
  const Eigen::Matrix<float, 2, 3> P = T_plane_world.linear().topRows<2>().cast<float>();
  const Eigen::Vector2f p0 = T_plane_world.translation().head<2>().cast<float>();
  const Rectangle2& box = result.plane.box;
  const Eigen::Vector2f c = box.center.cast<float>();
  const Eigen::Vector2f u = box.axis_u.cast<float>();
  const Eigen::Vector2f v = box.axis_v().cast<float>();
  const auto hu = static_cast<float>(box.half_extents.x() + config.box_margin);
  const auto hv = static_cast<float>(box.half_extents.y() + config.box_margin);
  const auto h_lo = static_cast<float>(config.crop_min_height);
  const auto h_hi = static_cast<float>(config.d_eps);
  ws.crop.clear();
  for (const std::uint32_t i : ws.valid) {
    const float h = ws.height[i];
    if (!(h > h_lo && h < h_hi)) continue;
    const Eigen::Vector2f q = P * Eigen::Vector3f(ws.x[i], ws.y[i], ws.z[i]) + p0 - c;
    if (std::abs(q.dot(u)) <= hu && std::abs(q.dot(v)) <= hv) ws.crop.push_back(i);
  }
  result.cropped_points = ws.crop.size();

  if (cloud.organized) {
    cluster_organized(ws.x, ws.y, ws.z, cloud.width, cloud.height, ws.crop, config.cluster,
                      ws.cluster, ws.clusters);
  } else {
    cluster_voxel(ws.x, ws.y, ws.z, ws.crop, config.cluster, ws.cluster, ws.clusters);
  }
  for (std::size_t k = 0; k < ws.clusters.size(); ++k) {
    const auto indices = ws.clusters.cluster(k);
    DetectedCylinder cylinder;
    const ClusterVerdict verdict = analyze_cluster(indices, result.plane, config, ws, cylinder);
    // Touching goods: a cluster that holds two or more cylinders is split, even where one circle
    // happens to fit it (two partly seen bottles can pass for one wide one).
    const std::size_t first = result.cylinders.size();
    const bool splittable = verdict == ClusterVerdict::kCylinder || verdict == ClusterVerdict::kNotRound || verdict == ClusterVerdict::kTooWide;
    const std::size_t split = config.split.enabled && splittable ? split_cluster(indices, result.plane, config, ws, result.cylinders) : 0;
    // One top disc that disagrees with a wall circle that fits its points loosely: the cluster
    // holds another object's wall (seen in the gap over this one's top); the disc is this
    // object's alone. A wall circle that fits within trusted_wall_rms_m stays: the disc was cut
    // (a taller neighbour hides part of the top), and its outline there is no rim.
    const bool disagree = split == 1 && verdict == ClusterVerdict::kCylinder &&
                          (result.cylinders[first].center - cylinder.center).norm() > config.split.disagreement_m &&
                          cylinder.circle_rms > config.split.trusted_wall_rms_m;
    if (split >= 2 || (split == 1 && (verdict != ClusterVerdict::kCylinder || disagree))) {
      ++result.split_clusters;
      for (std::size_t s = first; s < result.cylinders.size(); ++s) {
        result.cylinders[s].touches_border = cloud.organized && touches_border(indices, cloud, &result.cylinders[s], result.plane, ws);
      }
      continue;
    }
    result.cylinders.resize(first);
    if (verdict == ClusterVerdict::kCylinder) {
      cylinder.touches_border = cloud.organized && touches_border(indices, cloud, nullptr, result.plane, ws);
      result.cylinders.push_back(cylinder);
      continue;
    }
    result.rejected.push_back({.verdict = verdict, .mean = cylinder.mean, .points = indices.size(), .radius = cylinder.radius});
  }
  result.status = result.cylinders.empty() ? DetectionStatus::kNothingFound : DetectionStatus::kFound;
  return result;
}

DetectionResult detect_objects(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                               const DetectorConfig& config) {
  DetectorWorkspace workspace;
  return detect_objects(cloud, T_world_camera, config, workspace);
}

}  // namespace apple::perception
