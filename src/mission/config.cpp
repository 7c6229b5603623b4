#include "apple/mission/config.hpp"

#include <fmt/core.h>

namespace apple::mission {
namespace {

void read(const ConfigNode& node, std::string_view key, double& value) { value = node.get_or<double>(key, value); }
void read(const ConfigNode& node, std::string_view key, int& value) { value = node.get_or<int>(key, value); }

void read_positive(const ConfigNode& node, std::string_view key, double& value) {
  read(node, key, value);
  if (!(value > 0.0)) node[key].fail(fmt::format("expected a positive value, got {}", value));
}

template <int N>
void read_vector(const ConfigNode& node, std::string_view key, Eigen::Matrix<double, N, 1>& value) {
  auto child = node.find(key);
  if (!child) return;
  const auto v = child->as<std::vector<double>>();
  if (static_cast<int>(v.size()) != N) child->fail(fmt::format("expected {} numbers, got {}", N, v.size()));
  for (int i = 0; i < N; ++i) value[i] = v[static_cast<std::size_t>(i)];
}

void read_motion(const ConfigNode& n, MotionConfig& m) {
  n.expect_only({"control_period_s", "q_sensing", "sensing_gain", "sensing_max_rate", "sensing_tolerance_rad",
                 "settle_speed_rad_s", "interval_gain", "interval_max_rate", "inside_hold_s", "move_gain", "move_max_rate",
                 "near_goods_gain", "near_goods_max_rate",
                 "move_tolerance_m", "lift_height_m", "transfer_clearance_m", "place_gain", "place_max_rate",
                 "retreat_back_m", "retreat_up_m", "posture_gain", "approach_timeout_s", "move_timeout_s"});
  read_positive(n, "control_period_s", m.control_period_s);
  if (auto q = n.find("q_sensing")) {
    const auto v = q->as<std::vector<double>>();
    if (v.size() != 7) q->fail(fmt::format("expected 7 joint positions, got {}", v.size()));
    for (int j = 0; j < 7; ++j) m.q_sensing[j] = v[static_cast<std::size_t>(j)];
  }
  for (auto [key, value] : {std::pair{"sensing_gain", &m.sensing_gain}, {"sensing_max_rate", &m.sensing_max_rate},
                            {"sensing_tolerance_rad", &m.sensing_tolerance_rad}, {"settle_speed_rad_s", &m.settle_speed_rad_s},
                            {"interval_gain", &m.interval_gain}, {"interval_max_rate", &m.interval_max_rate},
                            {"move_gain", &m.move_gain}, {"move_max_rate", &m.move_max_rate},
                            {"near_goods_gain", &m.near_goods_gain}, {"near_goods_max_rate", &m.near_goods_max_rate},
                            {"move_tolerance_m", &m.move_tolerance_m}, {"place_gain", &m.place_gain},
                            {"place_max_rate", &m.place_max_rate}, {"posture_gain", &m.posture_gain},
                            {"approach_timeout_s", &m.approach_timeout_s}, {"move_timeout_s", &m.move_timeout_s}}) {
    read_positive(n, key, *value);
  }
  for (auto [key, value] : {std::pair{"inside_hold_s", &m.inside_hold_s}, {"lift_height_m", &m.lift_height_m},
                            {"transfer_clearance_m", &m.transfer_clearance_m}, {"retreat_back_m", &m.retreat_back_m},
                            {"retreat_up_m", &m.retreat_up_m}}) {
    read(n, key, *value);
  }
}

void read_safety(const ConfigNode& n, SafetyConfig& s) {
  n.expect_only({"joint_limit_margin_rad", "velocity_scale", "floor_z_m", "floor_margin_m", "truck_front_x_m",
                 "truck_margin_m", "goods_margin_m", "finger_margin_m", "obstacle_gain", "placed_radius_m", "placed_height_m"});
  for (auto [key, value] : {std::pair{"joint_limit_margin_rad", &s.joint_limit_margin_rad}, {"floor_z_m", &s.floor_z_m},
                            {"floor_margin_m", &s.floor_margin_m}, {"truck_front_x_m", &s.truck_front_x_m},
                            {"truck_margin_m", &s.truck_margin_m}, {"goods_margin_m", &s.goods_margin_m},
                            {"finger_margin_m", &s.finger_margin_m}}) {
    read(n, key, *value);
  }
  read_positive(n, "velocity_scale", s.velocity_scale);
  if (s.velocity_scale > 1.0) n["velocity_scale"].fail(fmt::format("expected a value in (0, 1], got {}", s.velocity_scale));
  read_positive(n, "obstacle_gain", s.obstacle_gain);
  read_positive(n, "placed_radius_m", s.placed_radius_m);
  read_positive(n, "placed_height_m", s.placed_height_m);
}

void read_target(const ConfigNode& n, TargetConfig& t) {
  n.expect_only({"neighbour_radius_m", "finger_clearance_rad", "sector_half_angle_rad", "max_facing_angle_rad",
                 "max_wrist_reach_m", "min_wrist_reach_m", "wrist_behind_palm_m", "sweep_clearance_m", "same_object_m",
                 "pre_grasp_distance_m", "grasp_above_low_plane_m", "pre_grasp_clearance_m", "waypoint_tolerance_m"});
  for (auto [key, value] : {std::pair{"neighbour_radius_m", &t.neighbour_radius_m}, {"finger_clearance_rad", &t.finger_clearance_rad},
                            {"sector_half_angle_rad", &t.sector_half_angle_rad}, {"max_facing_angle_rad", &t.max_facing_angle_rad},
                            {"max_wrist_reach_m", &t.max_wrist_reach_m}, {"min_wrist_reach_m", &t.min_wrist_reach_m},
                            {"wrist_behind_palm_m", &t.wrist_behind_palm_m}, {"sweep_clearance_m", &t.sweep_clearance_m},
                            {"same_object_m", &t.same_object_m},
                            {"pre_grasp_distance_m", &t.pre_grasp_distance_m}, {"grasp_above_low_plane_m", &t.grasp_above_low_plane_m},
                            {"pre_grasp_clearance_m", &t.pre_grasp_clearance_m},
                            {"waypoint_tolerance_m", &t.waypoint_tolerance_m}}) {
    read_positive(n, key, *value);
  }
}

void read_pattern(const ConfigNode& n, LayerPattern& p) {
  n.expect_only({"top_center_in_base", "grid_center_offset", "rows", "columns", "pitch_x_m", "pitch_y_m"});
  read_vector<3>(n, "top_center_in_base", p.top_center_in_base);
  read_vector<2>(n, "grid_center_offset", p.grid_center_offset);
  read(n, "rows", p.rows);
  read(n, "columns", p.columns);
  if (p.rows < 1 || p.columns < 1) n.fail(fmt::format("expected rows and columns >= 1, got {} x {}", p.rows, p.columns));
  read_positive(n, "pitch_x_m", p.pitch_x_m);
  read_positive(n, "pitch_y_m", p.pitch_y_m);
}

void read_finger(const ConfigNode& n, gripper::FingerGeometry& f) {
  n.expect_only({"pivot_x_m", "pivot_y_m", "finger_length_m", "phalanx_length_m", "pad_offset_m", "back_offset_m", "palm_front_m"});
  for (auto [key, value] : {std::pair{"pivot_x_m", &f.pivot_x_m}, {"pivot_y_m", &f.pivot_y_m}, {"finger_length_m", &f.finger_length_m},
                            {"phalanx_length_m", &f.phalanx_length_m}, {"pad_offset_m", &f.pad_offset_m},
                            {"back_offset_m", &f.back_offset_m}, {"palm_front_m", &f.palm_front_m}}) {
    read_positive(n, key, *value);
  }
}

void read_gripper(const ConfigNode& n, gripper::GraspExecutorConfig& g) {
  n.expect_only({"closing_current_mA", "contact_threshold_mA", "contact_blanking_s", "stall_delta_rad", "stall_samples",
                 "stall_period_s",
                 "nothing_inside_rad", "pull_in_current_mA", "stop_closing_threshold_mA", "resume_closing_threshold_mA",
                 "belt_speed_mm_s", "max_belt_travel_mm", "belt_stall_mm_s", "wrapped_rad", "holding_current_mA",
                 "deflected_rad", "protect_threshold_mA", "opening_current_mA", "open_rad", "closing_timeout_s",
                 "pull_in_timeout_s", "opening_timeout_s"});
  for (auto [key, value] :
       {std::pair{"closing_current_mA", &g.closing_current_mA}, {"contact_threshold_mA", &g.contact_threshold_mA},
        {"contact_blanking_s", &g.contact_blanking_s}, {"stall_delta_rad", &g.stall_delta_rad}, {"stall_period_s", &g.stall_period_s},
        {"nothing_inside_rad", &g.nothing_inside_rad}, {"pull_in_current_mA", &g.pull_in_current_mA},
        {"stop_closing_threshold_mA", &g.stop_closing_threshold_mA}, {"resume_closing_threshold_mA", &g.resume_closing_threshold_mA},
        {"belt_speed_mm_s", &g.belt_speed_mm_s}, {"max_belt_travel_mm", &g.max_belt_travel_mm},
        {"belt_stall_mm_s", &g.belt_stall_mm_s}, {"wrapped_rad", &g.wrapped_rad}, {"holding_current_mA", &g.holding_current_mA},
        {"deflected_rad", &g.deflected_rad}, {"protect_threshold_mA", &g.protect_threshold_mA},
        {"opening_current_mA", &g.opening_current_mA}, {"open_rad", &g.open_rad}, {"closing_timeout_s", &g.closing_timeout_s},
        {"pull_in_timeout_s", &g.pull_in_timeout_s}, {"opening_timeout_s", &g.opening_timeout_s}}) {
    read(n, key, *value);
  }
  read(n, "stall_samples", g.stall_samples);
}

}  // namespace

MissionConfig mission_config_from(const ConfigNode& node) {
  node.expect_only({"picks", "max_consecutive_failures", "max_attempts_per_object", "motion", "safety", "target", "pattern",
                    "detector", "gripper", "finger"});
  MissionConfig config;
  read(node, "picks", config.picks);
  read(node, "max_consecutive_failures", config.max_consecutive_failures);
  read(node, "max_attempts_per_object", config.max_attempts_per_object);
  if (config.picks < 0) node["picks"].fail(fmt::format("expected picks >= 0, got {}", config.picks));
  if (config.max_consecutive_failures < 1 || config.max_attempts_per_object < 1) {
    node.fail("expected max_consecutive_failures and max_attempts_per_object >= 1");
  }
  if (auto n = node.find("motion")) read_motion(*n, config.motion);
  if (auto n = node.find("safety")) read_safety(*n, config.safety);
  if (auto n = node.find("target")) read_target(*n, config.target);
  if (auto n = node.find("pattern")) read_pattern(*n, config.pattern);
  if (auto n = node.find("detector")) config.detector = perception::detector_config_from(*n);
  if (auto n = node.find("gripper")) read_gripper(*n, config.gripper);
  if (auto n = node.find("finger")) read_finger(*n, config.finger);
  return config;
}

}  // namespace apple::mission
