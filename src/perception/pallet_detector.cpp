#include "apple/perception/pallet_detector.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "apple/core/statistics.hpp"

namespace apple::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

int bin_of(double u, double u0, double bin, int bins) {
  return std::clamp(static_cast<int>((u - u0) / bin), 0, bins - 1);
}

// One iteratively reweighted least-squares step for the line n . q = d through the band points:
// Tukey's biweight w = (1 - (e/t)^2)^2 for residuals |e| < t (each point's threshold), then the
// weighted 2 x 2 covariance's smallest eigenvector. A fixed-threshold inlier count is flat in the
// yaw of a thick slab; the biweight is not, so a face seen at long range does not tilt towards
// the side face.
bool reweighted_line_step(const PalletDetectorWorkspace& ws, Eigen::Vector2d& normal, double& offset) {
  double wsum = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  for (const std::uint32_t i : ws.band) {
    const Eigen::Vector2d q(ws.fu[i], ws.fv[i]);
    const double r = (normal.dot(q) - offset) / ws.fthr[i];
    if (std::abs(r) >= 1.0) continue;
    const double w = (1.0 - r * r) * (1.0 - r * r);
    wsum += w;
    sum += w * q;
    outer += w * q * q.transpose();
  }
  if (wsum < 3.0) return false;
  const Eigen::Vector2d mean = sum / wsum;
  const Eigen::Matrix2d cov = outer / wsum - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector2d fitted = eig.eigenvectors().col(0);
  normal = fitted.dot(normal) < 0.0 ? Eigen::Vector2d(-fitted) : fitted;  // keep the orientation
  offset = normal.dot(mean);
  return true;
}

// pallet_faces into `faces`, reusing its capacity.
void assign_faces(std::span<const catalog::PalletGeometry> pallets, std::vector<PalletFaceModel>& faces) {
  faces.clear();
  for (const catalog::PalletGeometry& p : pallets) {
    faces.push_back(face_model(p, true));
    faces.push_back(face_model(p, false));
  }
}

}  // namespace

std::string_view to_string(PalletStatus status) {
  switch (status) {
    case PalletStatus::kFound: return "found";
    case PalletStatus::kEmptyCloud: return "empty_cloud";
    case PalletStatus::kNoFloor: return "no_floor";
    case PalletStatus::kNoFace: return "no_face";
    case PalletStatus::kSizeMismatch: return "size_mismatch";
    case PalletStatus::kNoPockets: return "no_pockets";
  }
  return "unknown";
}

PalletFaceModel face_model(const catalog::PalletGeometry& g, bool long_side) {
  const Eigen::Vector3d& blocks = long_side ? g.block_x_m : g.block_y_m;
  PalletFaceModel m{.pallet = g.name, .long_side = long_side, .width = long_side ? g.length_m : g.width_m,
                    .depth = long_side ? g.width_m : g.length_m, .height = g.height_m};
  m.pocket_width = 0.5 * (m.width - blocks[0] - blocks[1] - blocks[2]);
  m.pocket_offset = 0.5 * blocks[1] + 0.5 * m.pocket_width;
  // A bottom board running along the face closes the pocket from below; a transverse board
  // running along it (they run the other way) closes it at the top of the blocks, otherwise the
  // deck does.
  const bool bottom_board_along_face = long_side == g.bottom_boards_along_x;
  m.pocket_bottom = bottom_board_along_face ? g.board_m : 0.0;
  m.pocket_top = bottom_board_along_face ? g.height_m - g.board_m : g.height_m - 2.0 * g.board_m;
  return m;
}

std::vector<PalletFaceModel> pallet_faces(std::span<const catalog::PalletGeometry> pallets) {
  std::vector<PalletFaceModel> faces;
  assign_faces(pallets, faces);
  return faces;
}

std::string face_name(const PalletFaceModel& face) {
  return face.pallet + (face.long_side ? " long side" : " short side");
}

HorizontalPlaneSearch floor_search(const PalletDetectorConfig& config) {
  return {.height = 0.0,
          .tolerance = config.floor_tolerance,
          .max_tilt = config.floor_alpha,
          .threshold = config.floor_threshold,
          .min_remaining_fraction = 0.05,
          .min_inliers = config.min_floor_inliers,
          .seed = config.seed};
}

bool find_vertical_face(const PointCloud& layout, const Eigen::Vector2d& sensor_xy,
                        const PalletDetectorConfig& config, std::uint64_t seed,
                        PalletDetectorWorkspace& ws, FaceLine& face) {
  const std::size_t m = ws.band.size();
  if (m < std::max<std::size_t>(config.min_face_inliers, 3)) return false;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, m - 1);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(config.ransac_score_points), m);
  ws.score.resize(3 * k);
  for (std::size_t s = 0; s < k; ++s) {
    const std::uint32_t i = ws.band[pick(rng)];
    ws.score[3 * s] = ws.fu[i];
    ws.score[3 * s + 1] = ws.fv[i];
    ws.score[3 * s + 2] = ws.fthr[i];
  }
  const auto W = static_cast<int>(layout.width), H = static_cast<int>(layout.height);
  std::uniform_int_distribution<int> near_col(-config.sample_window_px, config.sample_window_px);
  std::uniform_int_distribution<int> near_row(-std::max(1, config.sample_window_px / 4),
                                              std::max(1, config.sample_window_px / 4));
  const double cos_view = std::cos(config.max_view_angle);
  double best_cost = kInf;
  Eigen::Vector2d best_normal = Eigen::Vector2d::UnitX();
  double best_offset = 0.0;
  for (int it = 0; it < config.ransac_iterations; ++it) {
    const std::uint32_t i0 = ws.band[pick(rng)];
    std::uint32_t i1 = 0;
    if (layout.organized) {
      const int r = static_cast<int>(i0) / W + near_row(rng), c = static_cast<int>(i0) % W + near_col(rng);
      if (r < 0 || c < 0 || r >= H || c >= W) continue;
      i1 = static_cast<std::uint32_t>(r * W + c);
      if (ws.in_band[i1] == 0) continue;
    } else {
      i1 = ws.band[pick(rng)];
    }
    const Eigen::Vector2d q0(ws.fu[i0], ws.fv[i0]), q1(ws.fu[i1], ws.fv[i1]);
    const Eigen::Vector2d dq = q1 - q0;
    const double length = dq.norm();
    if (length < 0.03) continue;
    Eigen::Vector2d n(-dq.y() / length, dq.x() / length);
    const Eigen::Vector2d los = q0 - sensor_xy;
    if (n.dot(los) < 0.0) n = -n;  // away from the sensor
    if (n.dot(los) < cos_view * los.norm()) continue;  // seen too obliquely: a side face
    const double d = n.dot(q0);
    // MSAC: truncated quadratic cost, lower is better.
    double cost = 0.0;
    for (std::size_t s = 0; s < k; ++s) {
      const double r = (n.x() * ws.score[3 * s] + n.y() * ws.score[3 * s + 1] - d) / ws.score[3 * s + 2];
      cost += std::min(r * r, 1.0);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_normal = n;
      best_offset = d;
    }
  }
  if (!(best_cost < static_cast<double>(k) - 3.0)) return false;  // fewer than 3 inliers

  Eigen::Vector2d n = best_normal;
  double d = best_offset;
  auto collect = [&] {
    ws.inliers.clear();
    for (const std::uint32_t i : ws.band) {
      if (std::abs(n.x() * ws.fu[i] + n.y() * ws.fv[i] - d) < ws.fthr[i]) ws.inliers.push_back(i);
    }
  };
  for (int round = 0; round < config.refit_iterations; ++round) {
    if (!reweighted_line_step(ws, n, d)) return false;
  }
  collect();
  const Eigen::Vector2d t(-n.y(), n.x());
  ws.inlier_u.resize(ws.inliers.size());
  for (std::size_t a = 0; a < ws.inliers.size(); ++a) {
    const std::uint32_t i = ws.inliers[a];
    ws.inlier_u[a] = static_cast<float>(t.x() * ws.fu[i] + t.y() * ws.fv[i]);
  }
  face = {.normal = n, .offset = d, .inliers = ws.inliers.size()};
  return face.inliers >= config.min_face_inliers;
}

bool measure_face(const FaceLine& line, const Eigen::Vector2d& sensor_xy, const PalletDetectorConfig& config,
                  PalletDetectorWorkspace& ws, FaceProfile& profile) {
  if (ws.inliers.empty()) return false;
  const auto [lo_it, hi_it] = std::minmax_element(ws.inlier_u.begin(), ws.inlier_u.end());
  const double u0 = *lo_it, bin = config.bin;
  const int bins = static_cast<int>((*hi_it - u0) / bin) + 1;
  ws.counts.assign(static_cast<std::size_t>(bins), 0);
  for (const float u : ws.inlier_u) ++ws.counts[static_cast<std::size_t>(bin_of(u, u0, bin, bins))];

  // Longest run of occupied bins (>= 2 points), bridging gaps up to max_gap.
  const int bridge = static_cast<int>(std::ceil(config.max_gap / bin));
  int best_b0 = -1, best_b1 = -1, b0 = -1, last = -1;
  for (int b = 0; b < bins; ++b) {
    if (ws.counts[static_cast<std::size_t>(b)] < 2) continue;
    if (b0 < 0 || b - last > bridge) b0 = b;
    last = b;
    if (last - b0 > best_b1 - best_b0) best_b0 = b0, best_b1 = last;
  }
  if (best_b0 < 0) return false;

  // Extent, and the pocket-height profile of the segment: points in the face plane, their extreme
  // u per bin, and the lowest face point above the pocket band per bin (the deck underside).
  const int nb = best_b1 - best_b0 + 1;
  const auto unb = static_cast<std::size_t>(nb);
  constexpr float kFloatInf = std::numeric_limits<float>::infinity();
  ws.band_counts.assign(unb, 0);
  ws.behind_counts.assign(unb, 0);
  ws.band_lo.assign(unb, kFloatInf);
  ws.band_hi.assign(unb, -kFloatInf);
  ws.deck_low.assign(unb, kFloatInf);
  const auto band_lo = static_cast<float>(config.pocket_band_min), band_hi = static_cast<float>(config.pocket_band_max);
  double u_min = kInf, u_max = -kInf;
  for (std::size_t a = 0; a < ws.inliers.size(); ++a) {
    const float u = ws.inlier_u[a];
    const int b = bin_of(u, u0, bin, bins);
    if (b < best_b0 || b > best_b1) continue;
    u_min = std::min<double>(u_min, u);
    u_max = std::max<double>(u_max, u);
    const float h = ws.fh[ws.inliers[a]];
    const auto s = static_cast<std::size_t>(b - best_b0);
    if (h > band_hi) ws.deck_low[s] = std::min(ws.deck_low[s], h);
    if (h < band_lo || h > band_hi) continue;
    ++ws.band_counts[s];
    ws.band_lo[s] = std::min(ws.band_lo[s], u);
    ws.band_hi[s] = std::max(ws.band_hi[s], u);
  }
  // Points at pocket height set back behind the face: what is seen through a pocket.
  const Eigen::Vector2d n = line.normal, t(-n.y(), n.x());
  for (const std::uint32_t i : ws.band) {
    const float h = ws.fh[i];
    if (h < band_lo || h > band_hi) continue;
    const double behind = n.x() * ws.fu[i] + n.y() * ws.fv[i] - line.offset;
    if (behind < ws.fthr[i] || behind > config.max_setback) continue;
    // Where its line of sight crosses the face (an orthogonal projection would put what is seen
    // obliquely through a pocket behind a block).
    const Eigen::Vector2d q(ws.fu[i], ws.fv[i]);
    const double lambda = (line.offset - n.dot(sensor_xy)) / n.dot(q - sensor_xy);
    const int b = bin_of(t.dot(sensor_xy + lambda * (q - sensor_xy)), u0, bin, bins);
    if (b >= best_b0 && b <= best_b1) ++ws.behind_counts[static_cast<std::size_t>(b - best_b0)];
  }
  profile = FaceProfile{.u_min = u_min, .u_max = u_max};

  // Blocks: bins with at least block_fill of the 90th-percentile count at pocket height, most of
  // whose points are in the face plane; then block runs narrower than min_block_width are stray
  // points in a pocket, and gaps narrower than min_pocket_width are dropouts on a block.
  ws.scratch.assign(ws.band_counts.begin(), ws.band_counts.end());
  const double fill = std::max(1.0, config.block_fill * quantile_in_place(ws.scratch, 0.9));
  ws.block.resize(unb);
  for (std::size_t s = 0; s < unb; ++s) {
    const double in_plane = ws.band_counts[s];
    ws.block[s] = in_plane >= fill && in_plane >= config.min_block_share * (in_plane + ws.behind_counts[s]) ? 1 : 0;
  }
  auto drop_short_runs = [&](std::uint8_t state, double min_width) {
    for (std::size_t s = 0; s < unb;) {
      std::size_t e = s;
      while (e < unb && ws.block[e] == ws.block[s]) ++e;
      const bool inner = s > 0 && e < unb;
      if (ws.block[s] == state && inner && static_cast<double>(e - s) * bin < min_width) {
        std::fill(ws.block.begin() + static_cast<std::ptrdiff_t>(s), ws.block.begin() + static_cast<std::ptrdiff_t>(e),
                  static_cast<std::uint8_t>(1 - state));
      }
      s = e;
    }
  };
  drop_short_runs(0, config.bin * 1.5);  // single-bin dropouts first: they split blocks
  drop_short_runs(1, config.min_block_width);

  // Gaps between the first and the last block (a segment end without a block at pocket height
  // is not a pallet's outer block, so its end gap does not count).
  struct Gap {
    std::size_t s0, s1;  // bins [s0, s1)
    double lo, hi;       // m, edges: the blocks' facing sides
  };
  std::array<Gap, 2> widest{Gap{0, 0, 0, 0}, Gap{0, 0, 0, 0}};
  int gaps = 0;
  std::size_t first = 0, end = unb;
  while (first < unb && ws.block[first] == 0) ++first;
  while (end > first && ws.block[end - 1] == 0) --end;
  for (std::size_t s = first; s < end;) {
    if (ws.block[s] != 0) {
      ++s;
      continue;
    }
    std::size_t e = s;
    while (e < end && ws.block[e] == 0) ++e;
    const Gap g{s, e, ws.band_hi[s - 1], ws.band_lo[e]};
    s = e;
    const double w = g.hi - g.lo;
    if (!(w >= config.min_pocket_width)) continue;
    ++gaps;
    if (w > widest[0].hi - widest[0].lo) {
      widest[1] = widest[0];
      widest[0] = g;
    } else if (w > widest[1].hi - widest[1].lo) {
      widest[1] = g;
    }
  }
  profile.gaps = gaps;
  if (gaps < 2) return true;
  if (widest[1].lo < widest[0].lo) std::swap(widest[0], widest[1]);
  for (std::size_t k = 0; k < 2; ++k) {
    profile.pocket_u[k] = 0.5 * (widest[k].lo + widest[k].hi);
    profile.pocket_width[k] = widest[k].hi - widest[k].lo;
  }
  // Deck underside: the median over the inner pocket bins of each bin's lowest face point above
  // the pocket band.
  ws.scratch.clear();
  for (const Gap& g : widest) {
    const std::size_t margin = (g.s1 - g.s0) / 5;
    for (std::size_t s = g.s0 + margin; s + margin < g.s1; ++s) {
      if (ws.deck_low[s] < kFloatInf) ws.scratch.push_back(ws.deck_low[s]);
    }
  }
  const Eigen::Vector2d face_center = line.offset * n + profile.center() * t;
  const double bias = config.pocket_top_bias + config.pocket_top_bias_per_m * (face_center - sensor_xy).norm();
  profile.pocket_top = ws.scratch.size() >= 3 ? quantile_in_place(ws.scratch, 0.5) - bias : 0.0;
  return true;
}

PalletStatus classify_face(const FaceProfile& profile, std::span<const PalletFaceModel> faces,
                           const PalletDetectorConfig& config, PalletFaceModel& model) {
  PalletStatus status = PalletStatus::kSizeMismatch;
  double best = kInf;
  for (const PalletFaceModel& f : faces) {
    const double dw = profile.width() - f.width;
    if (std::abs(dw) > config.width_tolerance) continue;
    if (status == PalletStatus::kSizeMismatch) status = PalletStatus::kNoPockets;
    if (profile.gaps != 2) continue;
    const double dt = profile.pocket_top - f.pocket_top;
    if (std::abs(dt) > config.pocket_top_tolerance) continue;
    double cost = (dw / config.width_tolerance) * (dw / config.width_tolerance) +
                  (dt / config.pocket_top_tolerance) * (dt / config.pocket_top_tolerance);
    bool fits = true;
    for (std::size_t k = 0; k < 2; ++k) {
      const double dp = profile.pocket_width[k] - f.pocket_width;
      const double du = (profile.pocket_u[k] - profile.center()) - (k == 0 ? -f.pocket_offset : f.pocket_offset);
      fits = fits && std::abs(dp) <= config.pocket_tolerance && std::abs(du) <= config.pocket_tolerance;
      cost += (dp * dp + du * du) / (config.pocket_tolerance * config.pocket_tolerance);
    }
    if (fits && cost < best) {
      best = cost;
      model = f;
      status = PalletStatus::kFound;
    }
  }
  return status;
}

PalletDetection detect_pallet(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                              std::span<const catalog::PalletGeometry> pallets, const PalletDetectorConfig& config,
                              PalletDetectorWorkspace& ws) {
  if (pallets.empty()) throw std::invalid_argument("detect_pallet: no known pallets (expected at least one, got 0)");
  cloud.validate();
  assign_faces(pallets, ws.faces);
  PalletDetection r;
  r.invalid_points = transform_to_world(cloud, T_world_camera, ws.points);
  r.valid_points = ws.points.valid.size();
  if (ws.points.valid.empty()) {
    r.status = PalletStatus::kEmptyCloud;
    return r;
  }
  SupportPlane floor;
  if (find_support_plane(cloud, floor_search(config), ws.points, floor) != PlaneStatus::kFound) {
    r.status = PalletStatus::kNoFloor;
    return r;
  }
  r.floor = floor.plane;

  // Band points in the floor frame (x, y in the floor, z = height above it).
  const Eigen::Isometry3d T_floor_world = floor.T_world_plane.inverse();
  const Eigen::Matrix<float, 2, 3> P = T_floor_world.linear().topRows<2>().cast<float>();
  const Eigen::Vector2f p0 = T_floor_world.translation().head<2>().cast<float>();
  const std::size_t n = cloud.size();
  ws.fu.resize(n);
  ws.fv.resize(n);
  ws.fh.resize(n);
  ws.fthr.resize(n);
  const Eigen::Vector3f sensor = T_world_camera.translation().cast<float>();
  const auto thr0 = static_cast<float>(config.face_threshold);
  const auto thr2 = static_cast<float>(config.face_threshold_per_m2);
  const auto max_range2 = static_cast<float>(config.max_range * config.max_range);
  ws.in_band.assign(n, 0);
  ws.band.clear();
  const auto h_lo = static_cast<float>(config.band_min), h_hi = static_cast<float>(config.band_max);
  for (const std::uint32_t i : ws.points.valid) {
    const float h = ws.points.height[i];
    if (!(h >= h_lo && h <= h_hi)) continue;
    const float range2 = (Eigen::Vector3f(ws.points.x[i], ws.points.y[i], ws.points.z[i]) - sensor).squaredNorm();
    if (range2 > max_range2) continue;
    const Eigen::Vector2f q = P * Eigen::Vector3f(ws.points.x[i], ws.points.y[i], ws.points.z[i]) + p0;
    ws.fu[i] = q.x();
    ws.fv[i] = q.y();
    ws.fh[i] = h;
    ws.fthr[i] = thr0 + thr2 * range2;
    ws.in_band[i] = 1;
    ws.band.push_back(i);
  }
  r.band_points = ws.band.size();
  const Eigen::Vector2d sensor_xy = (T_floor_world * T_world_camera.translation()).head<2>();

  PalletStatus status = PalletStatus::kNoFace;
  for (int attempt = 1; attempt <= config.max_face_attempts; ++attempt) {
    FaceLine line;
    if (!find_vertical_face(cloud, sensor_xy, config, config.seed + static_cast<std::uint64_t>(attempt), ws, line)) {
      break;
    }
    r.face_attempts = attempt;
    FaceProfile profile;
    PalletFaceModel model;
    const PalletStatus verdict =
        measure_face(line, sensor_xy, config, ws, profile) ? classify_face(profile, ws.faces, config, model)
                                                           : PalletStatus::kSizeMismatch;
    if (verdict == PalletStatus::kFound) {
      const Eigen::Vector2d& nf = line.normal;
      const Eigen::Vector2d tf(-nf.y(), nf.x());
      auto to_world = [&](const Eigen::Vector2d& q, double h) {
        return floor.T_world_plane * Eigen::Vector3d(q.x(), q.y(), h);
      };
      const Eigen::Vector2d origin = line.offset * nf + profile.center() * tf;
      const Eigen::Vector3d origin_world = to_world(origin, 0.0);
      const Eigen::Vector3d normal_world = floor.T_world_plane.linear() * Eigen::Vector3d(nf.x(), nf.y(), 0.0);
      r.status = PalletStatus::kFound;
      r.model = model;
      r.pose = {.x = origin_world.x(), .y = origin_world.y(), .yaw = std::atan2(normal_world.y(), normal_world.x())};
      r.center_xy = to_world(origin + 0.5 * model.depth * nf, 0.0).head<2>();
      r.face_width = profile.width();
      r.pocket_top = profile.pocket_top;
      for (std::size_t k = 0; k < 2; ++k) {
        r.pockets[k] = {.center = to_world(line.offset * nf + profile.pocket_u[k] * tf,
                                           0.5 * (model.pocket_bottom + model.pocket_top)),
                        .width = profile.pocket_width[k]};
      }
      r.face_inliers = line.inliers;
      r.face = Plane::through(origin_world, normal_world);
      return r;
    }
    r.rejected.push_back({.reason = verdict, .width = profile.width(), .inliers = line.inliers,
                          .pockets = profile.gaps});
    status = std::max(status, verdict);  // the furthest stage reached: no face < size < pockets
    // A wrong face: drop its inliers and search again.
    for (const std::uint32_t i : ws.inliers) ws.in_band[i] = 0;
    std::erase_if(ws.band, [&ws](std::uint32_t i) { return ws.in_band[i] == 0; });
  }
  r.status = status;
  return r;
}

PalletDetection detect_pallet(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                              std::span<const catalog::PalletGeometry> pallets, const PalletDetectorConfig& config) {
  PalletDetectorWorkspace workspace;
  return detect_pallet(cloud, T_world_camera, pallets, config, workspace);
}

}  // namespace apple::perception
