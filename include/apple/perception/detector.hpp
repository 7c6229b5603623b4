#pragma once
// Object detection on a pallet from one depth cloud: the paper's Algorithm 1, done right.
//
//   cloud (camera frame) --T_world_camera--> world points (z up)
//     -> support plane: seeded, bounded RANSAC for a plane within `alpha` of horizontal at
//        h_pallet +- e_pallet, least-squares refined; a wrong plane's inliers are removed and the
//        search retried until fewer than `min_remaining_fraction` of the points are left
//     -> pallet box: minimum-area rectangle of the inliers in the plane (rotating calipers)
//     -> crop: points inside the box between crop_min_height and d_eps above the plane
//     -> Euclidean clusters (pixel grid for organized clouds, voxel grid otherwise)
//     -> per cluster: ML Gaussian and eigen-decomposition; an elongated cluster (lambda1 well
//        above lambda2) must have its main axis q1 within `alpha_axis` of the plane normal, in
//        either direction; then a circle fit of the points projected along the normal gives
//        centre and radius, accepted when round and no wider than r_max.
// `detect_objects` is the one-call helper; the stages are public for tests and tuning.
// See docs/perception.md for the math and the measured accuracy.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "apple/core/config.hpp"
#include "apple/core/fields.hpp"
#include "apple/core/geometry.hpp"
#include "apple/core/point_cloud.hpp"
#include "apple/perception/cluster_split.hpp"
#include "apple/perception/clustering.hpp"
#include "apple/perception/geometry2d.hpp"

namespace apple::perception {

/// The parameters of find_support_plane: a horizontal plane (the normal within `max_tilt` of world
/// z) at world height `height` +- `tolerance`, by seeded, bounded RANSAC with a retry loop. The
/// object detector builds one from its DetectorConfig (the pallet top, support_plane_search); the
/// pallet detector from its PalletDetectorConfig (the floor at height 0).
struct HorizontalPlaneSearch {
  double height = 0.0;             // m, expected height of the plane in the world frame (z)
  double tolerance = 0.05;         // m, accepted |plane height - height|
  double max_tilt = 0.1745;        // rad (10 deg), largest angle of the plane normal from world z
  double threshold = 0.012;        // m, inlier distance of the plane
  double refit_fraction = 0.35;    // the last two least-squares refits take points within this share of it
  int iterations = 200;            // hypotheses per attempt
  int sample_window_px = 40;       // organized clouds: 2nd and 3rd sample within this many pixels
  int score_points = 1000;         // random points that score each hypothesis
  int max_attempts = 5;            // plane searches, each removing the last one's inliers
  double min_remaining_fraction = 0.2;  // stop when fewer of the valid points are left
  std::size_t min_inliers = 2000;  // points, fewest inliers of an accepted plane
  std::uint64_t seed = 1;          // RANSAC's random generator; same seed, same result
};

struct DetectorConfig {
  // Support plane (Algorithm 1: h_pallet, e_pallet, alpha): support_plane_search turns these into
  // the HorizontalPlaneSearch of find_support_plane.
  double h_pallet = 0.144;        // m, expected height of the pallet top in the world frame (z)
  double e_pallet = 0.05;         // m, accepted |plane height - h_pallet|
  double alpha = 0.1745;          // rad (10 deg), largest angle of the plane normal from world z
  double plane_threshold = 0.012; // m, inlier distance of the plane
  double plane_refit_fraction = 0.35;  // the plane's last two refits: points within this share of the threshold
  int ransac_iterations = 200;    // hypotheses per attempt
  int sample_window_px = 40;      // organized clouds: 2nd and 3rd sample within this many pixels
  int ransac_score_points = 3000; // random points that score each hypothesis (1000 scored a plane through walls 6 deg tilted
                                  // above one with 5 times its deck points in a dense layer)
  int max_plane_attempts = 5;     // plane searches, each removing the last one's inliers
  double min_remaining_fraction = 0.2;  // stop when fewer of the valid points are left
  std::size_t min_plane_inliers = 2000;
  std::uint64_t seed = 1;         // RANSAC's random generator; same seed, same result

  // Crop: the paper's (d, d + d_eps) above the plane.
  double crop_min_height = 0.015; // m, above the plane; below this is the pallet itself
  double d_eps = 0.40;            // m, tallest object
  double box_margin = 0.01;       // m, the pallet box grown by this on every side

  ClusterConfig cluster{};

  // Cylinder test.
  double alpha_axis = 0.52;       // rad (30 deg), largest main-axis angle from the plane normal
  double elongation = 3.0;        // lambda1 / lambda2 above which q1 is a main axis to test
  double r_max = 0.05;            // m, widest graspable cylinder
  double r_min = 0.01;            // m
  double min_height = 0.03;       // m, lowest object top above the plane
  double max_circle_rms = 0.004;  // m, RMS distance of the wall points from the fitted circle
  double top_band = 0.015;        // m, points this close to the top count as the top disc
  std::size_t min_wall_points = 20;  // fewer wall points: the radius comes from the top disc
  std::size_t max_fit_points = 3000;  // per cluster; larger clusters are evenly subsampled
  double min_disc_fill = 0.8;     // top-only view: hull area / circle area of a disc (box: <= 0.64)

  // Touching goods: a cluster that could hold more than one cylinder, split into the cylinders it holds.
  SplitConfig split{};
};

template <typename V>
void visit_fields(V& v, DetectorConfig& c) {
  v.field("h_pallet", c.h_pallet, "m, expected height of the pallet top in the world frame (z)", Range{-10.0, 10.0});
  v.field("e_pallet", c.e_pallet, "m, accepted |plane height - h_pallet|", Range{0.0, 10.0});
  v.field("alpha", c.alpha, "rad, largest angle of the plane normal from world z", Range{0.0, 1.5});
  v.field("plane_threshold", c.plane_threshold, "m, inlier distance of the plane", Range{1e-4, 1.0});
  v.field("plane_refit_fraction", c.plane_refit_fraction, "the plane's last two least-squares refits take the points within this share of the threshold",
          Range{0.05, 1.0});
  v.field("ransac_iterations", c.ransac_iterations, "plane hypotheses per attempt", Range{1, 100000});
  v.field("sample_window_px", c.sample_window_px, "pixels, organized clouds: 2nd and 3rd sample within this window",
          Range{2, 10000});
  v.field("ransac_score_points", c.ransac_score_points, "random points that score each hypothesis", Range{10, 1e7});
  v.field("max_plane_attempts", c.max_plane_attempts, "plane searches, each removing the last one's inliers", Range{1, 100});
  v.field("min_remaining_fraction", c.min_remaining_fraction, "of the valid points; the search stops when fewer are left",
          Range{0.0, 1.0});
  v.field("min_plane_inliers", c.min_plane_inliers, "points, fewest inliers of an accepted plane", Range{3, 1e8});
  // The upper bound is the int range of the former hand-written reader.
  v.field("seed", c.seed, "RANSAC's random generator; same seed, same result", Range{0, 2147483647.0});
  v.field("crop_min_height", c.crop_min_height, "m above the plane; below this is the pallet itself", Range{0.0, 10.0});
  v.field("d_eps", c.d_eps, "m above the plane, tallest object", Range{0.0, 10.0});
  v.field("box_margin", c.box_margin, "m, the pallet box grown by this on every side", Range{-1.0, 1.0});
  v.field("cluster", c.cluster, "Euclidean clustering of the cropped points");
  v.field("alpha_axis", c.alpha_axis, "rad, largest main-axis angle from the plane normal", Range{0.0, 1.5});
  v.field("elongation", c.elongation, "lambda1 / lambda2 above which q1 is a main axis to test", Range{1.0, 1e6});
  v.field("r_max", c.r_max, "m, widest graspable cylinder", Range{0.0, 10.0});
  v.field("r_min", c.r_min, "m, narrowest graspable cylinder", Range{0.0, 10.0});
  v.field("min_height", c.min_height, "m, lowest object top above the plane", Range{0.0, 10.0});
  v.field("max_circle_rms", c.max_circle_rms, "m, RMS distance of the wall points from the fitted circle", Range{0.0, 1.0});
  v.field("top_band", c.top_band, "m, points this close to the top count as the top disc", Range{0.0, 1.0});
  v.field("min_wall_points", c.min_wall_points, "points; with fewer wall points the radius comes from the top disc",
          Range{3, 1e6});
  v.field("max_fit_points", c.max_fit_points, "points per cluster; larger clusters are evenly subsampled", Range{50, 1e8});
  v.field("min_disc_fill", c.min_disc_fill, "top-only view: hull area / circle area of a disc (a box: <= 0.64)",
          Range{0.0, 1.0});
  v.field("split", c.split, "touching goods: clusters that are not one cylinder split into the cylinders they hold");
  v.check(c.crop_min_height < c.d_eps, "crop_min_height < d_eps");
  v.check(c.r_min <= c.r_max, "r_min <= r_max");
}

/// The support-plane search of Algorithm 1: the pallet top at h_pallet +- e_pallet, the normal within
/// alpha of world z, and the RANSAC and retry settings of `config`.
[[nodiscard]] HorizontalPlaneSearch support_plane_search(const DetectorConfig& config);

/// `node` read onto the defaults above (read_config: every key optional; unknown keys, non-finite or
/// out-of-range values and broken cross-field rules throw ConfigError naming file, line and key).
[[nodiscard]] DetectorConfig detector_config_from(const ConfigNode& node);

enum class [[nodiscard]] DetectionStatus {
  kFound,         ///< at least one upright cylinder
  kNothingFound,  ///< a plane, but no cluster passed the cylinder test
  kNoPlane,       ///< no plane within alpha of horizontal at h_pallet +- e_pallet
  kEmptyCloud,    ///< no finite point at all
};
[[nodiscard]] std::string_view to_string(DetectionStatus status);

enum class [[nodiscard]] PlaneStatus {
  kFound,
  kNoHypothesis,   ///< no sampled plane met the angle and height constraints
  kTooFewLeft,     ///< wrong planes removed until fewer than min_remaining_fraction remained
  kAttemptsUsed,   ///< max_attempts planes found, none acceptable
};
[[nodiscard]] std::string_view to_string(PlaneStatus status);

/// A found horizontal plane (the pallet top, or the floor) in the world frame and its extent.
struct SupportPlane {
  Plane plane;                    // world; normal points up (n.z > 0)
  Eigen::Isometry3d T_world_plane = Eigen::Isometry3d::Identity();  // z = normal, on the plane
  Rectangle2 box;                 // min-area rectangle of the inliers, in T_world_plane's x-y
  std::size_t inliers = 0;
  int attempts = 0;               // plane searches used
};

/// Why a cluster is or is not an upright cylinder.
enum class [[nodiscard]] ClusterVerdict {
  kCylinder,
  kTilted,    ///< elongated, and the main axis is not within alpha_axis of the plane normal
  kTooWide,   ///< fitted radius above r_max (or below r_min)
  kNotRound,  ///< wall points too far from the best circle (boxes, lying cylinders)
  kTooLow,    ///< top below min_height
};
[[nodiscard]] std::string_view to_string(ClusterVerdict verdict);

struct DetectedCylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world, m, on the axis at mid-height
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // world, unit, up: the support plane normal
  double radius = 0.0;   // m, circle fit
  double height = 0.0;   // m, from the plane to the top
  std::size_t points = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        // ML Gaussian of the cluster, world, m
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m^2
  Eigen::Vector3d pca_axis = Eigen::Vector3d::UnitZ();   // q1 (elongated) or the eigenvector
                                                         // nearest the normal; pointing up
  double circle_rms = 0.0;  // m
  double visible_arc_rad = 0.0;  // of the wall, seen (2 pi: all round, or a top-only view)
  double center_sigma_m = 0.0;   // the centre's standard error from the circle fit (worst direction)
  bool split = false;            // split out of a cluster of touching goods
  bool touches_border = false;  // a pixel on the image border: the object may be cut off

  /// The detected object as a cylinder standing on its base (base at the bottom, axis up).
  [[nodiscard]] Cylinder cylinder() const { return {.base = center - 0.5 * height * axis, .axis = axis, .radius = radius, .height = height}; }
};

struct RejectedCluster {
  ClusterVerdict verdict = ClusterVerdict::kTilted;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t points = 0;
  double radius = 0.0;  // m, of the circle fit when it was reached
};

struct DetectionResult {
  DetectionStatus status = DetectionStatus::kEmptyCloud;
  PlaneStatus plane_status = PlaneStatus::kNoHypothesis;
  SupportPlane plane;  // valid when plane_status == kFound
  std::vector<DetectedCylinder> cylinders;
  std::vector<RejectedCluster> rejected;
  std::size_t valid_points = 0;    // finite points
  std::size_t invalid_points = 0;  // NaN or infinite, skipped
  std::size_t cropped_points = 0;
  std::size_t split_clusters = 0;  // clusters of touching goods split into cylinders
};

/// Everything a frame writes, kept between frames so a steady stream allocates nothing new.
struct DetectorWorkspace {
  std::vector<float> x, y, z;         // (cloud size) world points, NaN where invalid
  std::vector<std::uint32_t> valid;   // indices of finite points
  std::vector<std::uint32_t> active;  // points still in the plane search
  std::vector<std::uint32_t> plane_candidates;  // of those, at the expected height: a hypothesis' samples
  std::vector<float> height;          // (cloud size) signed distance above the support plane
  std::vector<std::uint32_t> crop;    // indices of cropped points
  std::vector<Vec2> hull_candidates;
  ClusterWorkspace cluster;
  Clusters clusters;
  std::vector<double> scratch;
  std::vector<Vec2> wall, top;
  // split_cluster's: the cluster in the plane frame, which points are wall, the local-top grid,
  // the tops' cells (labels, distances, queues) and a disc's inner cells.
  std::vector<Eigen::Vector3d> plane_points;
  std::vector<std::uint8_t> point_flags;
  std::vector<float> cell_top;
  std::vector<int> top_grid, cell_distance, cell_queue, cell_steps, cell_member, cell_seen;
  std::vector<int> core_pool, core_level;
  std::vector<CorePart> core_parts, core_deeper;
  std::vector<Vec2> disc_interior;
};

/// Stage 1: maps `cloud` through T_world_camera into workspace.x/y/z and lists the finite points in
/// workspace.valid. Returns the number of skipped (NaN or infinite) points. Throws
/// std::invalid_argument when T_world_camera's linear part is not a rotation or has non-finite
/// entries.
std::size_t transform_to_world(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                               DetectorWorkspace& workspace);

/// Stage 2: the horizontal plane `search` asks for among the points in workspace.valid, and its
/// min-area box. Fills `plane` and workspace.height (every valid point's signed height above it)
/// when kFound.
PlaneStatus find_support_plane(const PointCloud& layout, const HorizontalPlaneSearch& search,
                               DetectorWorkspace& workspace, SupportPlane& plane);

/// Stage 5: the cylinder test and fit of one cluster (`indices` into workspace.x/y/z).
ClusterVerdict analyze_cluster(std::span<const std::uint32_t> indices, const SupportPlane& plane,
                               const DetectorConfig& config, DetectorWorkspace& workspace,
                               DetectedCylinder& cylinder);

/// Stage 5b (cluster_split.hpp): a cluster analyze_cluster did not reject as tilted or too low,
/// split into the upright cylinders whose top discs it holds; they are appended to `cylinders`
/// (split = true). Returns how many. Deterministic.
std::size_t split_cluster(std::span<const std::uint32_t> indices, const SupportPlane& plane, const DetectorConfig& config,
                          DetectorWorkspace& workspace, std::vector<DetectedCylinder>& cylinders);

/// The whole pipeline. `cloud` in the camera frame (organized or not); T_world_camera maps it into
/// a world frame with z up (identity when the cloud already is in the world frame). Throws
/// std::invalid_argument for a pose that is not a rigid transform or a cloud whose fields disagree.
[[nodiscard]] DetectionResult detect_objects(const PointCloud& cloud,
                                             const Eigen::Isometry3d& T_world_camera,
                                             const DetectorConfig& config,
                                             DetectorWorkspace& workspace);

/// Convenience overload with a fresh workspace.
[[nodiscard]] DetectionResult detect_objects(const PointCloud& cloud,
                                             const Eigen::Isometry3d& T_world_camera,
                                             const DetectorConfig& config = {});

}  // namespace apple::perception
