#pragma once
// MissionConfig: every number of the pick-and-place mission (docs/mission.md), a plain aggregate
// with defaults for the APPLE truck in the simulator; `mission_config_from` reads the same keys from
// YAML, every key optional.

#include <Eigen/Core>

#include "apple/core/config.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/gripper/finger_geometry.hpp"
#include "apple/gripper/grasp_executor.hpp"
#include "apple/perception/detector.hpp"
#include "apple/robot/model.hpp"

namespace apple::mission {

/// Which object to pick (target.hpp).
struct TargetConfig {
  double neighbour_radius_m = 0.2;      // neighbours closer than this (axis to axis) constrain the approach
  double finger_clearance_rad = 1.45;   // approach directions at least this far from every neighbour's
                                        // direction: the open fingers stand out sideways, so on a grid
                                        // only an edge facing the arm, approached square to it (83 deg)
  double sector_half_angle_rad = 0.1;   // half width of the truncated interval around the approach
  double max_facing_angle_rad = 1.45;   // approach at most this far from the direction to the shoulder
  double max_wrist_reach_m = 0.78;      // shoulder (iiwa_link_2) to wrist (iiwa_link_6), < 0.42 + 0.40
  double min_wrist_reach_m = 0.43;     // the iiwa folds to at most 2.04 rad at joint 4 (0.05 rad margin): 0.43 m
  double wrist_behind_palm_m = 0.19;    // flange 0.126 + gripper 0.065 behind the palm origin
  double sweep_clearance_m = 0.01;      // the closing fingers pass the neighbours by at least this
  double same_object_m = 0.03;          // detections closer than this are the same object
  double pre_grasp_distance_m = 0.05;   // pre-grasp point this far outside the interval's outer radius
  double grasp_above_low_plane_m = 0.02;  // and this far above the interval's lower plane: grasped low, a
                                          // pushed bottle tips less (apple eval grasp 79 % vs 67 % at mid-height)
  double pre_grasp_clearance_m = 0.02;  // gripper body from the target on the way to the pre-grasp point
  double waypoint_tolerance_m = 0.03;   // the pre-grasp point counts as reached within this
};

/// The layer pattern on the truck's half pallet: a rows x columns grid in the truck base frame,
/// filled farthest from the arm first so the gripper never reaches over a placed bottle.
struct LayerPattern {
  Eigen::Vector3d top_center_in_base{0.75, 0.0, 0.1425};  // m: half pallet deck top (sim: forks 0.0125 + 0.13)
  // m, grid centre from the deck centre: towards the mast and away from the arm, so the slots
  // nearest the arm are still reached with the palm upside down (docs/mission.md, "Rehearsal").
  Eigen::Vector2d grid_center_offset{0.08, 0.1};
  int rows = 2;                                             // along the truck y axis
  int columns = 3;                                          // along the truck x axis
  double pitch_x_m = 0.22;
  double pitch_y_m = 0.26;
};

/// Level-0 safety shapes of the truck that do not come from perception.
struct SafetyConfig {
  double joint_limit_margin_rad = 0.05;
  double velocity_scale = 0.9;            // of the iiwa's joint velocity limits
  double floor_z_m = 0.144;               // capsules stay above this plane (storage deck, half pallet)
  double floor_margin_m = 0.01;
  double truck_front_x_m = 1.14;          // the mast's load backrest face; capsules stay at x below it
  double truck_margin_m = 0.03;
  double goods_margin_m = 0.015;          // arm capsules from neighbouring and placed goods
  double finger_margin_m = 0.008;         // open-finger spheres from the neighbouring goods' boxes
  double obstacle_gain = 20.0;            // 1/s
  double placed_radius_m = 0.04;          // capsule radius of a placed bottle (0.033 + tolerance)
  double placed_height_m = 0.25;
};

/// Gains and tolerances of the motion phases.
struct MotionConfig {
  double control_period_s = 0.002;        // 500 Hz
  robot::JointVector q_sensing = (robot::JointVector(7) << -0.6, -1.2, 0.0, -0.8, 0.0, 1.9, 0.0).finished();
  /// Level-2 posture of the other phases: an elbow-up configuration reaching the storage pallet's
  /// near rows with the palm level (the nominal of src/control/test/grasp_closed_loop_test.cpp).
  robot::JointVector q_work = (robot::JointVector(7) << -0.375, 1.12, -2.42, -1.17, -1.49, 1.83, -1.36).finished();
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

struct MissionConfig {
  int picks = 6;
  int max_consecutive_failures = 4;       // failed attempts in a row before the mission stops
  int max_attempts_per_object = 2;        // then the object is skipped with its last failure
  MotionConfig motion;
  SafetyConfig safety;
  TargetConfig target;
  LayerPattern pattern;
  perception::DetectorConfig detector;
  /// Sector set per target. The clearance is 0.095 m rather than the demo's 0.07: the palm then stops
  /// about 0.187 m from a bottle's axis, where the fully open fingers (whose pads face forward 0.135 m
  /// in front of the palm) pass 0.019 m in front of the bottle and of its neighbours in the same row
  /// (docs/mission.md, "Finger clearance"); the pull-in draws the bottle to the palm afterwards.
  grasp::CylinderIntervalConfig interval{.clearance = 0.095, .sector = std::nullopt};
  /// The grasp interval is entered aiming 0.018 m inside it, near the shell's middle.
  grasp::Aim aim{.inside = 0.018, .inside_angle = 0.01};
  grasp::Aim place_aim;
  /// The library defaults (calibrated on the simulated Velvet Fingers 2, LT with inrush blanking).
  gripper::GraspExecutorConfig gripper;
  gripper::FingerGeometry finger;
};

/// Reads a MissionConfig; every key is optional (defaults above). Keys: picks,
/// max_consecutive_failures, max_attempts_per_object, and maps motion, safety, target, pattern,
/// detector (perception::detector_config_from), gripper (GraspExecutorConfig member names), finger
/// (gripper::FingerGeometry member names) with the
/// member names above. Unknown keys throw ConfigError naming file, line and key.
[[nodiscard]] MissionConfig mission_config_from(const ConfigNode& node);

}  // namespace apple::mission
