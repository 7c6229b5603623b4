#pragma once
// Pallet detection for the truck: from one depth cloud of a pallet front (a forward-looking camera
// or lidar on the truck), which of the known pallets (the catalogue's, catalog::PalletGeometry) and
// which of its sides it sees, its pose (x, y, yaw) on the floor and its two fork pockets.
//
//   cloud (sensor frame) --T_world_camera--> world points (z up)
//     -> floor: the horizontal-plane RANSAC of detector.hpp (find_support_plane) at z = 0; heights
//        above it
//     -> band: points between band_min and band_max above the floor (below the lowest known deck)
//     -> face: seeded, bounded RANSAC for a vertical plane (two points and the floor normal) that
//        faces the sensor, least-squares refined in the floor plane; its longest contiguous run of
//        points along the face is the face extent
//     -> size check: the extent must be as wide as a known pallet face (pallet_faces)
//     -> pockets: a 1D occupancy profile along the face at pocket height (pocket_band): blocks are
//        in the plane, pockets are gaps (no return, or points set back behind the face); exactly
//        two gaps of the model's pocket width at the model's positions, and the deck underside at
//        the model's pocket height, or the face is rejected
// A rejected face's inliers are removed and the search repeats (max_face_attempts), so a wall or a
// box in the band does not hide the pallet. `detect_pallet` is the one-call helper; the stages
// are public for tests and tuning. See docs/perception.md ("Pallet detection") for the math and
// the measured accuracy.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/core/fields.hpp"
#include "apple/core/geometry.hpp"
#include "apple/core/point_cloud.hpp"
#include "apple/perception/detector.hpp"

namespace apple::perception {

/// What a pallet face looks like from the front, in face coordinates: u along the face (0 at the
/// centre), h above the floor. A pallet's long side spans its x (length_m) and faces along its y.
struct PalletFaceModel {
  std::string pallet;         // the catalogue name of the pallet ("eur", "eur_half")
  bool long_side = true;      // the face spans the pallet's length (else its width)
  double width = 0.0;         // m, face width
  double depth = 0.0;         // m, how far the pallet extends behind the face
  double height = 0.0;        // m
  double pocket_width = 0.0;  // m, each of the two pockets
  double pocket_offset = 0.0; // m, |u| of each pocket centre
  double pocket_bottom = 0.0, pocket_top = 0.0;  // m above the floor
};

/// The face of `pallet` whose normal is the pallet's y axis (`long_side`: the face spans x) or its
/// x axis. A EUR pallet's long side: 1.2 m wide, 0.8 m deep, pockets 382.5 mm at 22-122 mm.
[[nodiscard]] PalletFaceModel face_model(const catalog::PalletGeometry& pallet, bool long_side);
/// Every pallet's two faces, in the order of `pallets`, each pallet's long side first: face 2k is
/// pallets[k]'s long side, 2k + 1 its short side.
[[nodiscard]] std::vector<PalletFaceModel> pallet_faces(std::span<const catalog::PalletGeometry> pallets);
/// "eur long side", "eur_half short side".
[[nodiscard]] std::string face_name(const PalletFaceModel& face);

/// The detector's tuning. Which pallets it knows is not tuning: detect_pallet takes them (the
/// catalogue's).
struct PalletDetectorConfig {
  // Floor: floor_search turns these into the HorizontalPlaneSearch of detector.hpp for a plane at
  // height 0 of the world frame.
  double floor_tolerance = 0.08;   // m, accepted |floor height| in the world frame (a pallet top
                                   // at 0.13 m must not pass)
  double floor_alpha = 0.1745;     // rad, largest floor-normal angle from world z
  double floor_threshold = 0.02;   // m
  std::size_t min_floor_inliers = 1000;

  // Band and face.
  double band_min = 0.025;         // m above the floor; lower points are floor noise
  double max_range = 5.0;          // m from the sensor; farther band points are ignored (the
                                   // far floor's depth noise reaches into the band)
  double band_max = 0.15;          // m; higher points are the load (set back from the face by
                                   // a few cm: it would bias the face) or the background
  // Face inlier distance t(r) = face_threshold + face_threshold_per_m2 * r^2 at range r: 3 sigma
  // of the structured-light model with quantization (set the r^2 term to 0 for a lidar). Blocks
  // seen through a pocket are >= 0.3 m behind the face.
  double face_threshold = 0.02;           // m
  double face_threshold_per_m2 = 0.0065;  // 1/m
  double max_view_angle = 0.785;   // rad (45 deg), largest angle between the face normal and the
                                   // line of sight: the side face of a pallet yawed by <= 30 deg
                                   // is not taken for its front
  int ransac_iterations = 300;     // hypotheses per attempt (MSAC scored)
  int refit_iterations = 5;        // Tukey-reweighted least-squares refits of the best one
  int ransac_score_points = 800;   // random band points that score each hypothesis
  int sample_window_px = 60;       // organized clouds: the 2nd sample within this many columns
  int max_face_attempts = 8;       // face searches, each removing the last rejected face's inliers
  std::size_t min_face_inliers = 150;
  std::uint64_t seed = 1;

  // Face extent and pockets.
  double bin = 0.01;               // m, bin width of the profiles along the face
  double max_gap = 0.04;           // m, a gap in the face's point profile that ends a segment
  double width_tolerance = 0.06;   // m, |measured - model| face width
  double pocket_band_min = 0.04, pocket_band_max = 0.075;  // m above the floor: inside every
                                   // known pocket (lowest top 86 mm, highest bottom 22 mm), above
                                   // the bottom board's top face seen through a pocket
  double block_fill = 0.25;        // a bin at pocket height is a block when it holds at least this
                                   // share of the 90th-percentile bin count ...
  double min_block_share = 0.5;    // ... and at least this share of its points are in the face
                                   // (the rest are set back: seen through a pocket)
  double max_setback = 1.3;        // m, behind the face: points farther back are the background
  double min_block_width = 0.05;   // m, narrower "blocks" are stray points in a pocket
  double min_pocket_width = 0.08;  // m, narrower gaps inside a block are dropouts
  double pocket_top_bias = 0.0;    // m, subtracted from the measured deck underside, plus
  double pocket_top_bias_per_m = 0.0018;  // this times the range: the lowest deck row seen lies
                                   // about a pixel above the edge (edge pixels drop out), ~1.8 mm
                                   // per m for a 575 px camera; it tells the 86 from the 100 mm
                                   // pockets (half pallet vs EUR short side) at 3-4 m
  double pocket_tolerance = 0.04;  // m, |measured - model| pocket width and centre position
  double pocket_top_tolerance = 0.025;  // m, |measured - model| deck underside above a pocket
};

template <typename V>
void visit_fields(V& v, PalletDetectorConfig& c) {
  v.field("floor_tolerance", c.floor_tolerance, "m, accepted |floor height| in the world frame", Range{0.0, 10.0});
  v.field("floor_alpha", c.floor_alpha, "rad, largest floor-normal angle from world z", Range{0.0, 1.5});
  v.field("floor_threshold", c.floor_threshold, "m, inlier distance of the floor plane", Range{1e-4, 1.0});
  v.field("min_floor_inliers", c.min_floor_inliers, "points, fewest inliers of an accepted floor", Range{3, 1e8});
  v.field("band_min", c.band_min, "m above the floor; lower points are floor noise", NonNegative{});
  v.field("max_range", c.max_range, "m from the sensor; farther band points are ignored", Positive{});
  v.field("band_max", c.band_max, "m above the floor; higher points are the load or the background", Positive{});
  v.field("face_threshold", c.face_threshold, "m, face inlier distance at range 0", Positive{});
  v.field("face_threshold_per_m2", c.face_threshold_per_m2, "1/m, face inlier distance growth with range squared (0 for a lidar)",
          NonNegative{});
  v.field("max_view_angle", c.max_view_angle, "rad, largest angle between the face normal and the line of sight", Positive{},
          Range{0.0, std::numbers::pi / 2});
  v.field("ransac_iterations", c.ransac_iterations, "face hypotheses per attempt (MSAC scored)", AtLeast{1});
  v.field("refit_iterations", c.refit_iterations, "Tukey-reweighted least-squares refits of the best hypothesis", AtLeast{0});
  v.field("ransac_score_points", c.ransac_score_points, "random band points that score each hypothesis", AtLeast{1});
  v.field("sample_window_px", c.sample_window_px, "pixels, organized clouds: the 2nd sample within this many columns",
          AtLeast{1});
  v.field("max_face_attempts", c.max_face_attempts, "face searches, each removing the last rejected face's inliers",
          AtLeast{1});
  v.field("min_face_inliers", c.min_face_inliers, "points, fewest inliers of a face", AtLeast{3});
  v.field("seed", c.seed, "random generator of the floor and face searches; same seed, same result");
  v.field("bin", c.bin, "m, bin width of the profiles along the face", Positive{});
  v.field("max_gap", c.max_gap, "m, a gap in the face's point profile that ends a segment", NonNegative{});
  v.field("width_tolerance", c.width_tolerance, "m, |measured - model| face width", Positive{});
  v.field("pocket_band_min", c.pocket_band_min, "m above the floor, lower edge of the pocket band", NonNegative{});
  v.field("pocket_band_max", c.pocket_band_max, "m above the floor, upper edge of the pocket band", Positive{});
  v.field("block_fill", c.block_fill, "share of the 90th-percentile bin count that makes a bin a block", Range{0.0, 1.0});
  v.field("min_block_share", c.min_block_share, "share of a block bin's points in the face plane", Range{0.0, 1.0});
  v.field("max_setback", c.max_setback, "m behind the face; points farther back are the background", Positive{});
  v.field("min_block_width", c.min_block_width, "m, narrower blocks are stray points in a pocket", NonNegative{});
  v.field("min_pocket_width", c.min_pocket_width, "m, narrower gaps inside a block are dropouts", NonNegative{});
  v.field("pocket_top_bias", c.pocket_top_bias, "m, subtracted from the measured deck underside", Range{-1.0, 1.0});
  v.field("pocket_top_bias_per_m", c.pocket_top_bias_per_m, "m per m of range, also subtracted from the deck underside",
          Range{-1.0, 1.0});
  v.field("pocket_tolerance", c.pocket_tolerance, "m, |measured - model| pocket width and centre position", Positive{});
  v.field("pocket_top_tolerance", c.pocket_top_tolerance, "m, |measured - model| deck underside above a pocket", Positive{});
  v.check(c.band_min < c.band_max, "band_min < band_max");
  v.check(c.pocket_band_min < c.pocket_band_max, "pocket_band_min < pocket_band_max");
}

/// The floor search of `config`: a plane at height 0 of the world frame within floor_tolerance,
/// floor_alpha of horizontal, inlier distance floor_threshold, min_floor_inliers, seeded by `seed`;
/// the RANSAC mechanics are HorizontalPlaneSearch's defaults, and the retry loop stops only when
/// fewer than 5 % of the points are left (a floor can be a small part of the view).
[[nodiscard]] HorizontalPlaneSearch floor_search(const PalletDetectorConfig& config);

enum class [[nodiscard]] PalletStatus : std::uint8_t {
  kFound,
  kEmptyCloud,     ///< no finite point
  kNoFloor,        ///< no plane within floor_alpha of horizontal at |z| <= floor_tolerance
  kNoFace,         ///< no vertical plane with min_face_inliers points in the band faces the sensor
  kSizeMismatch,   ///< vertical faces found, none as wide as a known pallet face (a wall, a box)
  kNoPockets,      ///< a face of pallet width, but not two fork pockets of the known layout
};
[[nodiscard]] std::string_view to_string(PalletStatus status);

/// Pose on the floor in the world frame: position (m) and yaw (rad, of the x axis about world z).
struct FloorPose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

struct PalletPocket {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world, m: on the face plane, mid-width,
                                                     // mid-height of the model's opening
  double width = 0.0;                                // m, measured
};

/// A vertical face that was rejected, for diagnostics.
struct RejectedFace {
  PalletStatus reason = PalletStatus::kSizeMismatch;  // kSizeMismatch or kNoPockets
  double width = 0.0;                                 // m, extent along the face
  std::size_t inliers = 0;
  int pockets = 0;                                    // gaps found at pocket height
};

struct PalletDetection {
  PalletStatus status = PalletStatus::kEmptyCloud;
  PalletFaceModel model;        // the face found (model.pallet, model.long_side); valid when kFound
  // The face frame: origin at the centre of the front face's bottom edge on the floor, x along
  // the face normal into the pallet (the fork direction), z up. Valid when kFound.
  FloorPose pose;
  Eigen::Vector2d center_xy = Eigen::Vector2d::Zero();  // world, m: pallet centre on the floor
  double face_width = 0.0;      // m, measured extent along the face
  double pocket_top = 0.0;      // m, measured deck underside above the pockets
  std::array<PalletPocket, 2> pockets{};  // ordered by the face frame's y (right to left as the
                                          // sensor sees them)
  std::size_t face_inliers = 0;
  int face_attempts = 0;
  Plane floor;                  // world, normal up; valid unless kEmptyCloud / kNoFloor
  Plane face;                   // world, vertical, normal into the pallet; valid when kFound
  std::vector<RejectedFace> rejected;
  std::size_t valid_points = 0, invalid_points = 0, band_points = 0;
};

/// Everything a frame writes, kept between frames.
struct PalletDetectorWorkspace {
  DetectorWorkspace points;              // world points, heights above the floor (detector.hpp)
  std::vector<std::uint32_t> band;       // indices of points in the band, still in the search
  std::vector<float> fu, fv, fh;         // (cloud size) floor-frame x, y and height of band points
  std::vector<float> fthr;               // (cloud size) their face-inlier threshold, m
  std::vector<std::uint8_t> in_band;     // (cloud size) 1 for points in `band`
  std::vector<float> score;              // (3 x ransac_score_points) floor-frame x, y, threshold
  std::vector<std::uint32_t> inliers;    // current face's inliers
  std::vector<float> inlier_u;           // their coordinate along the face
  std::vector<int> counts;               // per bin of the whole face line: inliers
  std::vector<int> band_counts, behind_counts;  // per bin of the face segment, at pocket height:
                                                // in the face plane, set back behind it
  std::vector<float> band_lo, band_hi;   // per bin: extreme u of the in-plane pocket-band points
  std::vector<float> deck_low;           // per bin: lowest face point above the pocket band
  std::vector<std::uint8_t> block;       // per bin: 1 block, 0 gap
  std::vector<double> scratch;
  std::vector<PalletFaceModel> faces;    // pallet_faces of the known pallets
};

/// A vertical plane as a line in the floor frame (the frame of the floor's SupportPlane): unit
/// normal n pointing away from the sensor, offset d, n . q = d for floor-frame points q.
struct FaceLine {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double offset = 0.0;  // m
  std::size_t inliers = 0;
};
/// Stage 3: the vertical face of the band points still in workspace.band (floor-frame coordinates
/// in workspace.fu/fv/fh), seen from `sensor_xy` (floor frame). Two-point RANSAC (organized
/// clouds: the second point within sample_window_px columns of the first), hypotheses whose normal
/// is more than max_view_angle from the line of sight skipped, MSAC cost (sum of min(e^2/t^2, 1)),
/// then refit_iterations Tukey-biweighted least-squares refits. Fills workspace.inliers and
/// inlier_u. Returns false when no hypothesis reached min_face_inliers.
[[nodiscard]] bool find_vertical_face(const PointCloud& layout, const Eigen::Vector2d& sensor_xy,
                                      const PalletDetectorConfig& config, std::uint64_t seed,
                                      PalletDetectorWorkspace& workspace, FaceLine& face);

/// Measured layout of one face: extent along the face (u, m, in the face line's coordinates
/// u = t . q with t = (-n.y, n.x)), gaps at pocket height, deck underside.
struct FaceProfile {
  double u_min = 0.0, u_max = 0.0;  // m
  int gaps = 0;                     // gaps at pocket height of at least min_pocket_width, inside
  std::array<double, 2> pocket_u{}; // m, centres of the two widest inner gaps (ascending u)
  std::array<double, 2> pocket_width{};  // m
  double pocket_top = 0.0;          // m, deck underside above the pockets (bias-corrected)
  [[nodiscard]] double width() const { return u_max - u_min; }
  [[nodiscard]] double center() const { return 0.5 * (u_min + u_max); }
};
/// Stage 4: fills `profile` from the face's inliers (workspace.inliers / inlier_u, set by
/// find_vertical_face) and the band points set back behind it, each binned where its line of sight
/// from `sensor_xy` crosses the face. Returns false when the face has no contiguous segment.
[[nodiscard]] bool measure_face(const FaceLine& line, const Eigen::Vector2d& sensor_xy,
                                const PalletDetectorConfig& config, PalletDetectorWorkspace& workspace,
                                FaceProfile& profile);

/// Stage 5: the best-matching face of `faces` (pallet_faces) for a measured profile: kFound and
/// `model` set, or kSizeMismatch (no face of that width) / kNoPockets (none with its pockets).
/// On a tie the earlier face wins.
[[nodiscard]] PalletStatus classify_face(const FaceProfile& profile, std::span<const PalletFaceModel> faces,
                                         const PalletDetectorConfig& config, PalletFaceModel& model);

/// The whole pipeline: which face of which of `pallets` (the catalogue's: catalog.pallets) the
/// sensor sees, and where. `cloud` in the sensor frame (organized or not); T_world_camera maps it
/// into a world frame with z up and the floor near z = 0. Throws std::invalid_argument for no
/// pallets, a pose that is not a rigid transform or a cloud whose fields disagree.
[[nodiscard]] PalletDetection detect_pallet(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                                            std::span<const catalog::PalletGeometry> pallets,
                                            const PalletDetectorConfig& config,
                                            PalletDetectorWorkspace& workspace);
[[nodiscard]] PalletDetection detect_pallet(const PointCloud& cloud, const Eigen::Isometry3d& T_world_camera,
                                            std::span<const catalog::PalletGeometry> pallets,
                                            const PalletDetectorConfig& config = {});

}  // namespace apple::perception
