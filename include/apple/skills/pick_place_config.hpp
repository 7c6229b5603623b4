#pragma once
// PickPlaceConfig: every tunable number of the pick-and-place skill (docs/pick_place.md), a plain
// aggregate with defaults for the APPLE arm in the simulator. Each struct lists its fields once
// (visit_fields), which reads it from YAML (read_config: every key optional, unknown keys rejected),
// writes the effective configuration into a run's output folder (write_config) and documents it
// (document_config, `apple config --doc`). Facts of the world (pallets, goods, the truck, the
// gripper's geometry, capsule groups) are not here: they come from the catalogue.

#include <Eigen/Core>

#include <string>

#include "apple/core/fields.hpp"
#include "apple/core/joint_vector.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/gripper/grasp_executor.hpp"
#include "apple/perception/detector.hpp"

namespace apple::skills {

/// Which object to pick (targets.hpp).
struct TargetConfig {
  double neighbour_radius_m = 0.2;      // neighbours closer than this (axis to axis) constrain the approach
  double finger_clearance_rad = 1.45;   // approach directions at least this far from every neighbour's
                                        // direction: the open fingers stand out sideways, so on a grid
                                        // only an edge facing the arm, approached square to it (83 deg)
  double sector_half_angle_rad = 0.1;   // half width of the truncated interval around the approach
  double max_facing_angle_rad = 1.45;   // approach at most this far from the direction to the shoulder
  double max_wrist_reach_m = 0.78;      // shoulder (iiwa_link_2) to wrist (iiwa_link_6), < 0.42 + 0.40
  double min_wrist_reach_m = 0.43;      // the iiwa folds to at most 2.04 rad at joint 4 (0.05 rad margin): 0.43 m
  double wrist_behind_palm_m = 0.19;    // flange 0.126 + gripper 0.065 behind the palm origin
  double sweep_clearance_m = 0.01;      // the closing fingers pass the neighbours by at least this
  double same_object_m = 0.03;          // detections closer than this are the same object
  double pre_grasp_distance_m = 0.05;   // pre-grasp point this far outside the interval's outer radius
  double grasp_above_low_plane_m = 0.02;  // and this far above the interval's lower plane: grasped low, a
                                          // pushed bottle tips less (apple eval grasp 79 % vs 67 % at mid-height)
  double pre_grasp_clearance_m = 0.02;  // gripper body from the target on the way to the pre-grasp point
  double waypoint_tolerance_m = 0.03;   // the pre-grasp point counts as reached within this
  double pre_shaped_waypoint_tolerance_m = 0.004;  // for a pre-shaped hand: its fingers come in straight from there
  // The pre-shaped hand, where the open one is blocked (targets.hpp): the fingers partly closed on
  // the approach so they enter the gaps beside the target.
  bool pre_shape = true;                // false: the fully open hand only (the ablation of apple eval grasp)
  double pre_shape_margin_m = 0.004;    // the pre-shaped pads clear the target by this at the shell's inner radius
  double pre_shaped_clearance_m = 0.005;  // the pre-shaped fingers pass the neighbours by this (every check)
  double pre_shaped_shell_width_m = 0.01; // m, the palm's radial band for a pre-shaped grasp (the pre-shape is made for its inner radius)
  double pre_shaped_approach_half_angle_rad = 0.02;  // the palm's approach axis round the normal to the axis: the
                                        // fingertips, 0.15 m out, swing 3 mm for 0.02 rad
  double pre_shaped_max_facing_angle_rad = 0.75;  // a pre-shaped approach at most this far round from the shoulder's
                                        // direction: its pre-grasp point lies 0.35 m out, and the arm did not reach
                                        // those 45-55 deg round (apple eval grasp --scene dense: 5 of 5) while it
                                        // reached those 15-37 deg round
};

/// The layer pattern on the pallet on the forks: a rows x columns grid in the truck base frame,
/// filled farthest from the arm first so the gripper never reaches over a placed bottle.
struct LayerPattern {
  std::string pallet = "eur_half";  // the catalogue's pallet on the forks: its deck is the layer's surface
  // m, grid centre from the pallet's centre: towards the mast and away from the arm, so the slots
  // nearest the arm are still reached with the palm upside down (docs/pick_place.md, "Rehearsal").
  Eigen::Vector2d grid_center_offset{0.08, 0.1};
  int rows = 2;        // along the truck y axis
  int columns = 3;     // along the truck x axis
  double pitch_x_m = 0.22;
  double pitch_y_m = 0.26;
};

/// Level-0 safety margins.
struct SafetyConfig {
  std::string storage_pallet = "eur";     // the catalogue's pallet the goods stand on (on the floor)
  double joint_limit_margin_rad = 0.05;
  double velocity_scale = 0.9;            // of the arm's joint velocity limits
  double deck_margin_m = 0.01;            // capsules above the higher of the two decks
  double mast_margin_m = 0.03;            // capsules off the mast's load backrest
  double goods_margin_m = 0.015;          // arm capsules from neighbouring and placed goods
  double finger_margin_m = 0.008;         // open-finger spheres from the neighbouring goods
  double pre_shaped_finger_margin_m = 0.0;  // pre-shaped finger spheres (as thick as the fingers) from the
                                            // neighbours' capsules: the target choice left them pre_shaped_clearance_m
  double obstacle_gain = 20.0;            // 1/s
  double goods_inflation_m = 0.005;       // a detected good's capsule against the arm and the held object: its radius plus this
  double neighbour_inflation_m = 0.003;   // a neighbour's capsule against the open fingers' spheres
  double placed_inflation_m = 0.007;      // a placed good's capsule: its detected radius plus this
  double lying_goods_radius_m = 0.125;    // a knocked-over good: a sphere this big round its points (half a bottle)
};

/// Gains and tolerances of the motion phases. q_sensing and q_work have the arm's dof() entries
/// (the defaults are the iiwa's 7).
struct MotionConfig {
  double control_period_s = 0.002;        // 500 Hz
  JointVector q_sensing = (JointVector(7) << -0.6, -1.2, 0.0, -0.8, 0.0, 1.9, 0.0).finished();
  /// Level-3 posture of the other phases: an elbow-up configuration reaching the storage pallet's
  /// near rows with the palm level (the nominal of testing::grasp_scene).
  JointVector q_work = (JointVector(7) << -0.375, 1.12, -2.42, -1.17, -1.49, 1.83, -1.36).finished();
  double sensing_gain = 5.0;              // 1/s, posture to the sensing pose
  double sensing_max_rate = 1.8;          // rad/s (the velocity limits cap it per joint)
  double sensing_tolerance_rad = 0.02;
  double settle_speed_rad_s = 0.05;       // the camera captures once every joint is slower
  double interval_gain = 3.0;
  double interval_max_rate = 0.5;         // m/s (or rad/s) of the grasp interval rows
  double inside_hold_s = 0.03;            // the palm stays inside this long before the grasp
  double move_gain = 5.0;                 // transfer, retreat: point position gain
  double move_max_rate = 0.8;             // m/s per axis
  double near_goods_gain = 3.0;           // pre-grasp and lift, among the storage goods: gentler (faster
  double near_goods_max_rate = 0.6;       // knocks more bottles over; apple eval grasp 67 % vs 57 %)
  double move_tolerance_m = 0.02;
  double lift_height_m = 0.27;            // the held bottle's base clears the neighbours' tops (0.25 m)
  double transfer_clearance_m = 0.30;     // held bottle base above the deck during transfer
  double place_gain = 5.0;
  double place_max_rate = 0.4;
  double retreat_back_m = 0.10;           // along -approach
  double retreat_up_m = 0.15;             // the palm then clears the tops of the goods it grasped among
  double posture_gain = 0.5;
  double approach_timeout_s = 4.0;
  double move_timeout_s = 4.0;
};

struct PickPlaceConfig {
  int picks = 6;
  int max_consecutive_failures = 4;       // failed attempts in a row before the skill stops
  int max_attempts_per_object = 2;        // then the object is skipped with its last failure
  MotionConfig motion;
  SafetyConfig safety;
  TargetConfig target;
  LayerPattern pattern;
  perception::DetectorConfig detector;
  /// Sector set per target. The clearance is 0.095 m rather than the demo's 0.07: the palm then stops
  /// about 0.187 m from a bottle's axis, where the fully open fingers (whose pads face forward 0.135 m
  /// in front of the palm) pass 0.019 m in front of the bottle and of its neighbours in the same row
  /// (docs/pick_place.md, "Finger clearance"); the pull-in draws the bottle to the palm afterwards.
  grasp::CylinderIntervalConfig interval{.clearance = 0.095};
  /// The grasp interval is entered aiming 0.018 m inside it, near the shell's middle.
  grasp::Aim aim{.inside = 0.018, .inside_angle = 0.01};
  grasp::Aim place_aim;
  /// The library defaults (calibrated on the simulated Velvet Fingers 2, LT with inrush blanking).
  gripper::GraspExecutorConfig gripper;
};

template <typename V>
void visit_fields(V& v, TargetConfig& t) {
  v.field("neighbour_radius_m", t.neighbour_radius_m, "m, neighbours closer than this constrain the approach", Positive{});
  v.field("finger_clearance_rad", t.finger_clearance_rad, "rad, approach directions this far from every neighbour's", Positive{});
  v.field("sector_half_angle_rad", t.sector_half_angle_rad, "rad, half width of the truncated interval", Positive{});
  v.field("max_facing_angle_rad", t.max_facing_angle_rad, "rad, approach at most this far from the shoulder's direction", Positive{});
  v.field("max_wrist_reach_m", t.max_wrist_reach_m, "m, shoulder to wrist", Positive{});
  v.field("min_wrist_reach_m", t.min_wrist_reach_m, "m, shoulder to wrist", Positive{});
  v.field("wrist_behind_palm_m", t.wrist_behind_palm_m, "m, the wrist point behind the palm origin", Positive{});
  v.field("sweep_clearance_m", t.sweep_clearance_m, "m, the closing fingers pass the neighbours by this", Positive{});
  v.field("same_object_m", t.same_object_m, "m, detections closer than this are the same object", Positive{});
  v.field("pre_grasp_distance_m", t.pre_grasp_distance_m, "m, pre-grasp point outside the outer radius", Positive{});
  v.field("grasp_above_low_plane_m", t.grasp_above_low_plane_m, "m, pre-grasp point above the lower plane", Positive{});
  v.field("pre_grasp_clearance_m", t.pre_grasp_clearance_m, "m, gripper body from the target on the way", Positive{});
  v.field("waypoint_tolerance_m", t.waypoint_tolerance_m, "m, the pre-grasp point is reached within this", Positive{});
  v.field("pre_shaped_waypoint_tolerance_m", t.pre_shaped_waypoint_tolerance_m, "m, the same for a pre-shaped hand", Positive{});
  v.field("pre_shape", t.pre_shape, "pre-shape the hand where the open fingers are blocked; false: the fully open hand only");
  v.field("pre_shape_margin_m", t.pre_shape_margin_m, "m, the pre-shaped pads clear the target by this", Positive{});
  v.field("pre_shaped_clearance_m", t.pre_shaped_clearance_m, "m, the pre-shaped fingers pass the neighbours by this", Positive{});
  v.field("pre_shaped_shell_width_m", t.pre_shaped_shell_width_m, "m, radial band of the palm for a pre-shaped grasp", Positive{});
  v.field("pre_shaped_approach_half_angle_rad", t.pre_shaped_approach_half_angle_rad,
          "rad, approach axis round the normal to the axis for a pre-shaped grasp", Positive{}, Range{0.0, 0.5});
  v.field("pre_shaped_max_facing_angle_rad", t.pre_shaped_max_facing_angle_rad,
          "rad, a pre-shaped approach at most this far round from the shoulder's direction", Positive{}, Range{0.0, M_PI});
  v.check(t.min_wrist_reach_m < t.max_wrist_reach_m, "min_wrist_reach_m < max_wrist_reach_m");
}

template <typename V>
void visit_fields(V& v, LayerPattern& p) {
  v.field("pallet", p.pallet, "the catalogue's pallet on the forks");
  v.field("grid_center_offset", p.grid_center_offset, "m, grid centre from the pallet's centre (x, y)");
  v.field("rows", p.rows, "along the truck y axis", AtLeast{1});
  v.field("columns", p.columns, "along the truck x axis", AtLeast{1});
  v.field("pitch_x_m", p.pitch_x_m, "m", Positive{});
  v.field("pitch_y_m", p.pitch_y_m, "m", Positive{});
}

template <typename V>
void visit_fields(V& v, SafetyConfig& s) {
  v.field("storage_pallet", s.storage_pallet, "the catalogue's pallet the goods stand on");
  v.field("joint_limit_margin_rad", s.joint_limit_margin_rad, "rad", NonNegative{});
  v.field("velocity_scale", s.velocity_scale, "of the joint velocity limits", Range{0.01, 1.0});
  v.field("deck_margin_m", s.deck_margin_m, "m, capsules above the decks", NonNegative{});
  v.field("mast_margin_m", s.mast_margin_m, "m, capsules off the mast", NonNegative{});
  v.field("goods_margin_m", s.goods_margin_m, "m, capsules off the goods", NonNegative{});
  v.field("finger_margin_m", s.finger_margin_m, "m, open-finger spheres off the neighbours", NonNegative{});
  v.field("pre_shaped_finger_margin_m", s.pre_shaped_finger_margin_m, "m, pre-shaped finger spheres off the neighbours", NonNegative{});
  v.field("obstacle_gain", s.obstacle_gain, "1/s", Positive{});
  v.field("goods_inflation_m", s.goods_inflation_m, "m, a detected good's (or the held object's) capsule radius over its detected one",
          NonNegative{});
  v.field("neighbour_inflation_m", s.neighbour_inflation_m, "m, a neighbour's capsule radius against the open fingers", NonNegative{});
  v.field("placed_inflation_m", s.placed_inflation_m, "m, a placed good's capsule radius over its detected one", NonNegative{});
  v.field("lying_goods_radius_m", s.lying_goods_radius_m, "m, obstacle sphere round a knocked-over good", Positive{});
}

template <typename V>
void visit_fields(V& v, MotionConfig& m) {
  v.field("control_period_s", m.control_period_s, "s", Positive{});
  v.field("q_sensing", m.q_sensing, "rad, the sensing pose (dof values)");
  v.field("q_work", m.q_work, "rad, the working posture (dof values)");
  v.field("sensing_gain", m.sensing_gain, "1/s", Positive{});
  v.field("sensing_max_rate", m.sensing_max_rate, "rad/s", Positive{});
  v.field("sensing_tolerance_rad", m.sensing_tolerance_rad, "rad", Positive{});
  v.field("settle_speed_rad_s", m.settle_speed_rad_s, "rad/s, the camera captures below this", Positive{});
  v.field("interval_gain", m.interval_gain, "1/s", Positive{});
  v.field("interval_max_rate", m.interval_max_rate, "m/s", Positive{});
  v.field("inside_hold_s", m.inside_hold_s, "s, inside the interval before the grasp", NonNegative{});
  v.field("move_gain", m.move_gain, "1/s", Positive{});
  v.field("move_max_rate", m.move_max_rate, "m/s", Positive{});
  v.field("near_goods_gain", m.near_goods_gain, "1/s", Positive{});
  v.field("near_goods_max_rate", m.near_goods_max_rate, "m/s", Positive{});
  v.field("move_tolerance_m", m.move_tolerance_m, "m", Positive{});
  v.field("lift_height_m", m.lift_height_m, "m", NonNegative{});
  v.field("transfer_clearance_m", m.transfer_clearance_m, "m, held object base above the deck", NonNegative{});
  v.field("place_gain", m.place_gain, "1/s", Positive{});
  v.field("place_max_rate", m.place_max_rate, "m/s", Positive{});
  v.field("retreat_back_m", m.retreat_back_m, "m", NonNegative{});
  v.field("retreat_up_m", m.retreat_up_m, "m", NonNegative{});
  v.field("posture_gain", m.posture_gain, "1/s", Positive{});
  v.field("approach_timeout_s", m.approach_timeout_s, "s", Positive{});
  v.field("move_timeout_s", m.move_timeout_s, "s", Positive{});
  v.check(m.q_sensing.size() > 0 && m.q_work.size() == m.q_sensing.size(), "q_sensing and q_work of the same, non-zero size");
}

template <typename V>
void visit_fields(V& v, PickPlaceConfig& c) {
  v.field("picks", c.picks, "objects to place", AtLeast{0});
  v.field("max_consecutive_failures", c.max_consecutive_failures, "failed attempts in a row before the skill stops", AtLeast{1});
  v.field("max_attempts_per_object", c.max_attempts_per_object, "then the object is skipped", AtLeast{1});
  v.field("motion", c.motion, "motion phases");
  v.field("safety", c.safety, "level-0 margins");
  v.field("target", c.target, "target choice");
  v.field("pattern", c.pattern, "layer pattern");
  v.field("detector", c.detector, "object detection (perception::DetectorConfig)");
  v.field("interval", c.interval, "grasp interval (grasp::CylinderIntervalConfig)");
  v.field("aim", c.aim, "how far inside the grasp interval the controller aims");
  v.field("place_aim", c.place_aim, "how far inside the placement interval");
  v.field("gripper", c.gripper, "grasp routine (gripper::GraspExecutorConfig)");
}

}  // namespace apple::skills
