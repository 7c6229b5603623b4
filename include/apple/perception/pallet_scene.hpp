#pragma once
// Synthetic views of a pallet front from the truck, with ground truth, for the pallet detector's
// tests: a block pallet (a catalog::PalletGeometry: deck, transverse boards, 3 x 3 blocks, bottom
// boards) on the floor 1.5-4 m ahead showing the side it is asked for, yawed, offset sideways,
// optionally loaded, with floor clutter and a wall behind it; or a distractor alone (a wall, a
// pallet-sized box, an empty floor). Rendered with synthetic.hpp's ray caster and structured-light
// noise model.
//
// World frame: the truck's camera stands at (0, 0, camera height) looking along +x; z up, the
// floor at z = 0. Deterministic for a given seed.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/perception/pallet_detector.hpp"
#include "apple/perception/synthetic.hpp"

namespace apple::perception {

struct PalletSceneConfig {
  CameraIntrinsics camera{};
  DepthNoise noise{.max_range = 8.0};  // the floor and the wall reach past the palm camera's 4 m
  double min_distance = 1.5, max_distance = 4.0;  // m, camera to the face along x
  double max_yaw = 0.5236;                        // rad (30 deg), face normal from +x
  double max_lateral = 0.3;                       // m, face centre off the x axis
  double min_camera_height = 0.3, max_camera_height = 1.0;  // m
  double max_aim_error = 0.15;   // m, the camera aims this far (at most) beside the face centre
  double max_roll = 0.03;        // rad, about the optical axis (a truck on an uneven floor)
  double load_probability = 0.5; // a box on the deck, set back 0-50 mm from the face
  int max_clutter = 3;           // boxes on the floor, away from the pallet and the line of sight
  double wall_probability = 0.4; // a wall 0.5-2 m behind the pallet
};

/// What a scene without a pallet shows (generate_distractor_scene).
enum class PalletDistractor : std::uint8_t {
  kWall,        ///< only a wall 1.5-4 m ahead (must not be taken for a pallet)
  kBox,         ///< only a box on the floor as wide as a pallet face, 0.13-0.8 m high
  kEmptyFloor,  ///< nothing but the floor (and the clutter)
};

struct PalletScene {
  std::uint64_t seed = 0;
  PointCloud cloud;  // camera frame, organized
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  bool has_pallet = false;
  // Ground truth when has_pallet (the same conventions as PalletDetection):
  PalletFaceModel face;                                 // the side drawn (face.pallet, face.long_side)
  FloorPose pose;                                       // face bottom-centre, yaw of the inward normal
  Eigen::Vector2d center_xy = Eigen::Vector2d::Zero();  // pallet centre
  std::array<Eigen::Vector3d, 2> pocket_centers{};      // ascending face-frame y
  std::size_t face_pixels = 0;  // pixels that see the pallet (before noise)
};

/// A view of `pallet`'s long side (`long_side`) or short side, with a load, floor clutter and a
/// wall behind it at random (config's probabilities).
[[nodiscard]] PalletScene generate_pallet_scene(const PalletSceneConfig& config, const catalog::PalletGeometry& pallet,
                                                bool long_side, std::uint64_t seed);

/// A view without a pallet. A kBox is as wide as one of the faces of `pallets` (each distinct face
/// width equally likely), so it passes the detector's size check and must fail its pocket check.
/// Throws std::invalid_argument for a kBox and no pallets.
[[nodiscard]] PalletScene generate_distractor_scene(const PalletSceneConfig& config, PalletDistractor content,
                                                    std::span<const catalog::PalletGeometry> pallets,
                                                    std::uint64_t seed);

/// The parts of `pallet` with pose T_world_pallet (the pallet frame of catalog::PalletGeometry) as
/// boxes.
[[nodiscard]] std::vector<Box> pallet_boxes(const catalog::PalletGeometry& pallet, const Eigen::Isometry3d& T_world_pallet);

}  // namespace apple::perception
