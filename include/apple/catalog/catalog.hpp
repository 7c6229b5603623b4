#pragma once
// catalog: the one source of world facts. Pallets (EUR, half: dimensions, block layout and so fork
// pockets), goods (bottles, cans), the truck (footprint with and without a load, forks, mast), the
// gripper (finger geometry, the spheres along its open fingers) and the arm's named links and
// capsule groups, loaded from a data file next to the robot's URDF (models/apple/catalog.yaml). The
// simulator builds its world from it, perception checks pallets against it and the skills keep the
// arm off what it describes, so a number is written once. The catalogue knows names, not models:
// robot::capsules_on_links turns a group's link names into capsule indices of a robot::Model.

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "apple/core/config.hpp"
#include "apple/core/fields.hpp"

namespace apple::catalog {

/// A block pallet: a top deck on three transverse boards on 3 x 3 blocks on three bottom boards, all
/// boards `board_m` thick. Pallet frame: x along `length_m`, y along `width_m`, z up, origin at the
/// centre of the footprint on the floor.
struct PalletGeometry {
  std::string name;                    // the catalogue key: "eur", "eur_half"
  double length_m = 0.0;               // along x
  double width_m = 0.0;                // along y
  double height_m = 0.0;               // floor to the top of the deck
  double board_m = 0.0;                // board thickness (bottom boards, transverse boards, deck)
  Eigen::Vector3d block_x_m = Eigen::Vector3d::Zero();  // block sizes along x (outer, middle, outer)
  Eigen::Vector3d block_y_m = Eigen::Vector3d::Zero();  // block sizes along y
  bool bottom_boards_along_x = true;   // else along y; the transverse boards run the other way
  double mass_kg = 0.0;
};

/// An upright cylindrical good (a bottle or a can).
struct GoodsGeometry {
  std::string name;  // "bottle", "can"
  double radius_m = 0.0;
  double height_m = 0.0;
  double mass_kg = 0.0;
};

/// The truck's outline in its base frame (x from the fixed axle towards the steer wheel, the forks
/// pointing backwards): the rectangle x_min..x_max, |y| <= half_width.
struct Footprint {
  double x_min_m = 0.0;
  double x_max_m = 0.0;
  double half_width_m = 0.0;
};

/// Where the fork camera sits (truck base frame): it looks backwards along the forks (-x), pitched
/// down by pitch_down_rad, so that it sees a pallet's front from the approach to the last
/// decimetres of the insertion.
struct ForkCameraMount {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double pitch_down_rad = 0.0;
};

struct TruckGeometry {
  double wheelbase_m = 0.0;             // steer wheel to the fixed axle
  double drive_wheel_diameter_m = 0.0;
  Footprint footprint;                  // without a load
  Footprint footprint_loaded;           // with a pallet on the forks
  double mast_front_x_m = 0.0;          // the mast's load backrest face: the arm stays at x below it
  double fork_top_z_m = 0.0;            // top of the forks carrying a pallet (where a scenario starts them)
  double fork_lowest_z_m = 0.0;         // top of the fully lowered forks
  double fork_highest_z_m = 0.0;        // top of the fully raised forks
  double fork_lift_speed_m_s = 0.0;     // lifting and lowering
  double fork_center_y_m = 0.0;         // each fork's centre line at ±this
  double fork_width_m = 0.0;
  double fork_thickness_m = 0.0;
  double fork_length_m = 0.0;           // from the load backrest backwards
  double load_center_x_m = 0.0;         // where the centre of a pallet on the forks sits
  ForkCameraMount fork_camera;          // the depth camera between the forks, at the backrest
};

/// The Velvet Fingers 2 in the palm frame (x forward, y across the fingers, z along the finger
/// width): a finger is a straight line from its pivot (pivot_x, ±pivot_y) of finger_length;
/// gripper::FingerGeometry's functions (finger_geometry.hpp) answer where a held cylinder sits and
/// what the closing fingers sweep.
struct FingerGeometry {
  double pivot_x_m = 0.0;         // pivots in front of the palm origin
  double pivot_y_m = 0.0;         // half the distance between the pivots
  double finger_length_m = 0.0;   // pivot to fingertip
  double phalanx_length_m = 0.0;  // proximal phalanx
  double pad_offset_m = 0.0;      // pad surface inside the finger line
  double back_offset_m = 0.0;     // back of the finger outside the line
  double palm_front_m = 0.0;      // the palm body ends here
};

/// Spheres along the fully open fingers (straight out along the palm's ±y from the pivots): the
/// fingers move, so they are not link capsules of the URDF. `per_finger` spheres every `step_m` back
/// from `tip_inset_m` short of the fingertip, `forward_m` in front of the pivot line.
struct OpenFingerSpheres {
  int per_finger = 0;
  double radius_m = 0.0;
  double step_m = 0.0;
  double tip_inset_m = 0.0;
  double forward_m = 0.0;
};

struct GripperGeometry {
  std::string palm_link;     // the URDF link whose frame is the palm (x approach, z vertical)
  FingerGeometry fingers;
  OpenFingerSpheres open_finger_spheres;
};

/// A named list of links whose collision capsules act together ("guarded": the links that can reach
/// the goods and the truck).
struct CapsuleGroup {
  std::string name;
  std::vector<std::string> links;
};

struct ArmGeometry {
  std::string base_link;      // the arm's base on the truck
  std::string shoulder_link;  // reach is measured from here
  std::string wrist_link;
  std::vector<CapsuleGroup> capsule_groups;
};

struct Catalog {
  std::vector<PalletGeometry> pallets;
  std::vector<GoodsGeometry> goods;
  TruckGeometry truck;
  GripperGeometry gripper;
  ArmGeometry arm;

  /// Throw std::invalid_argument naming `name` and the known ones when there is none.
  [[nodiscard]] const PalletGeometry& pallet(std::string_view name) const;
  [[nodiscard]] const GoodsGeometry& goods_type(std::string_view name) const;
  [[nodiscard]] const CapsuleGroup& capsule_group(std::string_view name) const;
  /// Height (truck base frame) of the top deck of `pallet` resting on the lowered forks.
  [[nodiscard]] double deck_top_on_forks(const PalletGeometry& pallet) const;
};

/// Reads a catalogue; throws ConfigError naming the file, line and key for a missing section, an
/// unknown key or a value out of range.
[[nodiscard]] Catalog catalog_from(const ConfigNode& node);
[[nodiscard]] Catalog load_catalog(const std::filesystem::path& file);

template <typename V>
void visit_fields(V& v, PalletGeometry& p) {
  v.field("length", p.length_m, "m, along the pallet's x", Positive{});
  v.field("width", p.width_m, "m, along y", Positive{});
  v.field("height", p.height_m, "m, floor to the top of the deck", Positive{});
  v.field("board", p.board_m, "m, board thickness", Positive{});
  v.field("block_x", p.block_x_m, "m, block sizes along x: outer, middle, outer", Positive{});
  v.field("block_y", p.block_y_m, "m, block sizes along y", Positive{});
  v.field("bottom_boards_along_x", p.bottom_boards_along_x, "the bottom boards run along x (else along y)");
  v.field("mass", p.mass_kg, "kg", Positive{});
  v.check(p.block_x_m.sum() < p.length_m && p.block_y_m.sum() < p.width_m,
          "blocks that leave fork pockets (their sizes sum to less than the length and the width)");
}

template <typename V>
void visit_fields(V& v, GoodsGeometry& g) {
  v.field("radius", g.radius_m, "m", Positive{});
  v.field("height", g.height_m, "m", Positive{});
  v.field("mass", g.mass_kg, "kg", Positive{});
  v.check(g.height_m > 2.0 * g.radius_m, "goods taller than wide (the simulator's capsule-and-foot model needs it)");
}

template <typename V>
void visit_fields(V& v, Footprint& f) {
  v.field("x_min", f.x_min_m, "m, base frame");
  v.field("x_max", f.x_max_m, "m");
  v.field("half_width", f.half_width_m, "m", Positive{});
  v.check(f.x_min_m < f.x_max_m, "x_min < x_max");
}

template <typename V>
void visit_fields(V& v, ForkCameraMount& c) {
  v.field("x", c.x_m, "m, base frame");
  v.field("y", c.y_m, "m");
  v.field("z", c.z_m, "m above the floor", Positive{});
  v.field("pitch_down", c.pitch_down_rad, "rad, below the horizontal, looking along -x", Range{-1.0, 1.5});
}

template <typename V>
void visit_fields(V& v, TruckGeometry& t) {
  v.field("wheelbase", t.wheelbase_m, "m, steer wheel to the fixed axle", Positive{});
  v.field("drive_wheel_diameter", t.drive_wheel_diameter_m, "m", Positive{});
  v.field("footprint", t.footprint, "without a load");
  v.field("footprint_loaded", t.footprint_loaded, "with a pallet on the forks");
  v.field("mast_front_x", t.mast_front_x_m, "m, the mast's load backrest face");
  v.field("fork_top_z", t.fork_top_z_m, "m, top of the forks carrying a pallet", Positive{});
  v.field("fork_lowest_z", t.fork_lowest_z_m, "m, top of the fully lowered forks", Positive{});
  v.field("fork_highest_z", t.fork_highest_z_m, "m, top of the fully raised forks", Positive{});
  v.field("fork_lift_speed", t.fork_lift_speed_m_s, "m/s, lifting and lowering", Positive{});
  v.field("fork_center_y", t.fork_center_y_m, "m, each fork's centre line at ±this", Positive{});
  v.field("fork_width", t.fork_width_m, "m", Positive{});
  v.field("fork_thickness", t.fork_thickness_m, "m", Positive{});
  v.field("fork_length", t.fork_length_m, "m, from the load backrest backwards", Positive{});
  v.field("load_center_x", t.load_center_x_m, "m, centre of a pallet on the forks");
  v.field("fork_camera", t.fork_camera, "the depth camera between the forks, looking backwards");
  v.check(t.fork_lowest_z_m <= t.fork_top_z_m && t.fork_top_z_m <= t.fork_highest_z_m,
          "fork_lowest_z <= fork_top_z <= fork_highest_z");
}

template <typename V>
void visit_fields(V& v, FingerGeometry& f) {
  v.field("pivot_x", f.pivot_x_m, "m, pivots in front of the palm origin", Positive{});
  v.field("pivot_y", f.pivot_y_m, "m, half the distance between the pivots", Positive{});
  v.field("finger_length", f.finger_length_m, "m, pivot to fingertip", Positive{});
  v.field("phalanx_length", f.phalanx_length_m, "m, proximal phalanx", Positive{});
  v.field("pad_offset", f.pad_offset_m, "m, pad surface inside the finger line", Positive{});
  v.field("back_offset", f.back_offset_m, "m, finger back outside the line", Positive{});
  v.field("palm_front", f.palm_front_m, "m, the palm body ends here", Positive{});
  v.check(f.phalanx_length_m < f.finger_length_m, "phalanx_length < finger_length");
}

template <typename V>
void visit_fields(V& v, OpenFingerSpheres& s) {
  v.field("per_finger", s.per_finger, "spheres per finger", AtLeast{1});
  v.field("radius", s.radius_m, "m", Positive{});
  v.field("step", s.step_m, "m between sphere centres", Positive{});
  v.field("tip_inset", s.tip_inset_m, "m, the outermost centre short of the fingertip", NonNegative{});
  v.field("forward", s.forward_m, "m, centres in front of the pivot line");
}

template <typename V>
void visit_fields(V& v, GripperGeometry& g) {
  v.field("palm_link", g.palm_link, "URDF link of the palm frame");
  v.field("fingers", g.fingers, "finger geometry in the palm frame");
  v.field("open_finger_spheres", g.open_finger_spheres, "obstacle spheres along the open fingers");
}

}  // namespace apple::catalog
