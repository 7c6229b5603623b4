#pragma once
// World::Impl, shared by world.cpp (physics, arm and gripper) and sensors.cpp (camera, lidar).

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <random>

#include "apple/sim/world.hpp"
#include "render_internal.hpp"

namespace apple::sim {

struct PadContact {
  int object_body = -1;       // free body touching the pad, -1 for none
  double normal_force_N = 0;  // sum over the contacts with that body
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  // normal-force weighted contact point
  Eigen::Vector3d n_world = Eigen::Vector3d::UnitZ(); // unit, from the pad into the object
};

class SimArmDriver final : public robot::ArmDriver {
 public:
  explicit SimArmDriver(World::Impl& world) : world_(world) {}
  [[nodiscard]] int dof() const override { return robot::kMaxDof; }
  [[nodiscard]] double period_s() const override;
  [[nodiscard]] robot::JointVector lower_limits() const override;
  [[nodiscard]] robot::JointVector upper_limits() const override;
  [[nodiscard]] robot::JointVector velocity_limits() const override;
  robot::ArmStatus command(const robot::ArmCommand& command) override;
  robot::ArmStatus read(robot::ArmState& state) override;

 private:
  World::Impl& world_;
};

class SimGripperDriver final : public gripper::GripperDriver {
 public:
  explicit SimGripperDriver(World::Impl& world) : world_(world) {}
  [[nodiscard]] gripper::GripperLimits limits() const override { return {}; }
  gripper::GripperStatus command(const gripper::GripperCommand& command) override;
  gripper::GripperStatus read(gripper::GripperState& state) override;

 private:
  World::Impl& world_;
};

class SimPalmCamera final : public perception::DepthCamera {
 public:
  explicit SimPalmCamera(World::Impl& world);
  [[nodiscard]] perception::DepthCameraInfo info() const override { return info_; }
  perception::DepthCameraStatus capture(perception::DepthFrame& frame) override;

 private:
  World::Impl& world_;
  perception::DepthCameraInfo info_;
  std::vector<float> depth_m_;
};

class SimLidar final : public localization::Lidar {
 public:
  explicit SimLidar(World::Impl& world);
  [[nodiscard]] localization::LidarInfo info() const override { return info_; }
  localization::LidarStatus capture(localization::LidarScan& scan) override;

 private:
  World::Impl& world_;
  localization::LidarInfo info_;
  std::vector<Eigen::Vector3d> directions_lidar_;  // (beams x azimuth_steps) unit rays in the lidar frame
};

struct World::Impl {
  Scenario scenario;
  WorldConfig config;
  std::string mjcf;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::mt19937_64 rng;

  // Arm.
  std::array<int, 7> arm_qpos{}, arm_dof{}, arm_actuator{};
  robot::JointVector lower, upper, velocity_limit;
  robot::ArmCommand arm_command;
  double arm_command_time_s = 0.0;
  robot::JointVector q_ref, qd_ref;
  std::vector<mjtNum> accel_nv, force_nv;  // (nv) scratch of the computed-torque product

  // Gripper.
  std::array<int, 2> proximal_qpos{}, distal_qpos{}, proximal_dof{};
  int closing_tendon = -1, closing_actuator = -1;
  std::array<int, gripper::kBeltCount> pad_geom{}, pad_body{};
  gripper::GripperCommand gripper_command;
  double opening_current_mA = 0.0;
  std::array<double, gripper::kBeltCount> belt_position_mm{}, belt_current_mA{};
  std::array<Eigen::Vector3d, gripper::kBeltCount> bristle_m{};  // stick-slip anchor displacement
  std::array<PadContact, gripper::kBeltCount> pad_contact{};

  int truck_body = -1, palm_camera_site = -1, palm_camera_cam = -1, scene_cam = -1, lidar_site = -1;

  SimArmDriver arm_driver{*this};
  SimGripperDriver gripper_driver{*this};
  std::unique_ptr<OffscreenRenderer> renderer;
  std::unique_ptr<SimPalmCamera> palm_camera;
  std::unique_ptr<SimLidar> lidar;

  [[nodiscard]] Eigen::Isometry3d T_world_base() const;
  [[nodiscard]] Eigen::Isometry3d T_world_site(int site) const;
  OffscreenRenderer& ensure_renderer();
  void control_arm();
  void control_gripper();
  void update_pad_contacts();
};

[[nodiscard]] Eigen::Isometry3d pose_from(const mjtNum* pos, const mjtNum* mat);

}  // namespace apple::sim
