#pragma once
// Synthetic palm-camera views with ground truth, for tests and `apple eval detect`: a pallet seen
// from 0.5 to 1.2 m above, with upright cylinders (the goods), distractor boxes and lying cylinders,
// rendered by casting one ray per pixel against analytic primitives, then degraded by a
// structured-light noise model. Deterministic for a given seed.
//
// World frame: z up, the floor at z = 0. Camera frame: optical (x right, y down, z forward); the
// cloud's z is the depth of each pixel.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "apple/core/geometry.hpp"
#include "apple/core/point_cloud.hpp"

namespace apple::perception {

struct CameraIntrinsics {
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  double fx = 575.0, fy = 575.0;  // px: 58.2 x 45.3 deg field of view at 640 x 480
  double cx = 319.5, cy = 239.5;  // px
};

/// Structured-light depth noise: sigma = depth_noise * z^2, partly shared by 8 x 8 pixel blocks,
/// then disparity quantization
/// (z = f b / d with d rounded to `disparity_step` px), then dropped pixels at depth edges and at
/// random.
struct DepthNoise {
  double depth_noise = 2.0e-3;     // 1/m: sigma_z = depth_noise * z^2 (2 mm at 1 m; Kinect v1
                                   // measures 1.4e-3, the Structure sensor about 3e-3)
  double focal_baseline = 43.0;    // px * m (575 px x 75 mm)
  double correlated = 0.5;         // share of the noise variance common to an 8 x 8 pixel block
                                   // (the speckle pattern's window: it does not average away)
  double disparity_step = 0.125;   // px; 0 disables quantization
  double edge_jump = 0.02;         // relative depth step to a neighbour that marks an edge
  double edge_dropout = 0.7;       // probability of dropping an edge pixel
  double random_dropout = 0.002;   // probability of dropping any pixel
  double max_range = 4.0;          // m
};

/// How the goods stand on the pallet.
enum class SceneLayout : std::uint8_t {
  kScattered,  ///< upright cylinders, boxes and lying cylinders apart, at least min_gap between them
  kDense,      ///< one layer of one kind of goods in rows: touching or a few centimetres apart
};

struct SceneConfig {
  SceneLayout layout = SceneLayout::kScattered;
  CameraIntrinsics camera{};
  DepthNoise noise{};
  int min_cylinders = 0, max_cylinders = 12;
  double min_radius = 0.025, max_radius = 0.045;     // m
  double min_height = 0.10, max_height = 0.30;       // m
  int max_boxes = 2;                                 // distractor boxes, 0..max
  int max_lying_cylinders = 2;                       // distractors, 0..max
  double min_pallet_top = 0.10, max_pallet_top = 1.0;  // m above the floor
  double min_camera_above = 0.5, max_camera_above = 1.2;  // m above the pallet top
  double max_tilt = 0.45;                            // rad, optical axis from straight down
  double min_gap = 0.03;                             // m between object footprints
  double half_pallet_probability = 0.5;              // EUR half pallet 0.8 x 0.6, else 1.2 x 0.8
  // kDense: goods of one radius and height (a layer of one kind) in rows along the pallet's sides,
  // each step along a row and between rows 2 r plus a gap drawn from [min_dense_gap,
  // max_dense_gap] (0: touching), every other row shifted by a random part of a step, each place
  // left empty with missing_probability, heights within +-dense_height_jitter of the layer's.
  double min_dense_gap = 0.0, max_dense_gap = 0.03;  // m
  double missing_probability = 0.15;
  double dense_height_jitter = 0.003;                // m
};

enum class ObjectKind { kUprightCylinder, kLyingCylinder, kBox };

struct SceneObject {
  ObjectKind kind = ObjectKind::kUprightCylinder;
  Cylinder cylinder{};  // world; for cylinders
  Box box{};            // world; for boxes
  std::size_t visible_pixels = 0;     // pixels where this object is the first hit (before noise)
  std::size_t silhouette_pixels = 0;  // pixels whose ray hits it at all
  bool touches_border = false;        // its silhouette reaches the image border

  /// The centre the detector reports: on the axis at mid-height (cylinders) or the box centre.
  [[nodiscard]] Eigen::Vector3d center() const;
};

struct Scene {
  std::uint64_t seed = 0;
  PointCloud cloud;                      // camera frame, organized width x height
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  Box pallet;                            // world; the pallet (with its support) from the floor up
  double pallet_top = 0.0;               // m, world z of the pallet's top face
  std::vector<SceneObject> objects;
};

[[nodiscard]] Scene generate_scene(const SceneConfig& config, std::uint64_t seed);

/// Renders `objects` on `pallet` from T_world_camera (no random placement); fills the pixel counts
/// of `objects`. For tests that need a specific arrangement. `seed` drives the noise only.
[[nodiscard]] PointCloud render_scene(const SceneConfig& config, const Eigen::Isometry3d& T_world_camera,
                                      const Box& pallet, std::vector<SceneObject>& objects,
                                      std::uint64_t seed);

/// T_world_camera of a camera at `position` looking at `target`, rotated by `roll` about its axis.
[[nodiscard]] Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                        double roll);

}  // namespace apple::perception
