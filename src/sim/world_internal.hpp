#pragma once
// World::Impl, shared by world.cpp (physics, arm and gripper) and sensors.cpp (camera, lidar).

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <cmath>
#include <cstdint>

#include "apple/sim/world.hpp"
#include "ray_caster.hpp"
#include "render_internal.hpp"

namespace apple::sim {

/// The sensor-noise generator: xoshiro256+ (Blackman and Vigna), seeded through splitmix64. Four
/// times cheaper than std::mt19937_64 with std::normal_distribution per depth pixel, and fully
/// specified here, so a seed gives the same noise with any standard library.
class NoiseRng {
 public:
  explicit NoiseRng(std::uint64_t seed = 1) { reseed(seed); }
  void reseed(std::uint64_t seed) {
    for (auto& word : s_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31U);
    }
    has_spare_ = false;
  }
  std::uint64_t next() {
    const std::uint64_t result = s_[0] + s_[3];
    const std::uint64_t t = s_[1] << 17U;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 45U) | (s_[3] >> 19U);
    return result;
  }
  /// Uniform in [0, 1), 24 bits.
  float uniform() { return static_cast<float>(next() >> 40U) * 0x1.0p-24F; }
  /// Standard normal (Marsaglia's polar method, both values of a pair used).
  float gauss() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    float u = 0.0F, v = 0.0F, s = 0.0F;
    do {
      u = 2.0F * uniform() - 1.0F;
      v = 2.0F * uniform() - 1.0F;
      s = u * u + v * v;
    } while (s >= 1.0F || s == 0.0F);
    const float factor = std::sqrt(-2.0F * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

 private:
  std::array<std::uint64_t, 4> s_{};
  float spare_ = 0.0F;
  bool has_spare_ = false;
};

struct PadContact {
  int object_body = -1;       // free body touching the pad, -1 for none
  double normal_force_N = 0;  // sum over the contacts with that body
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  // normal-force weighted contact point
  Eigen::Vector3d n_world = Eigen::Vector3d::UnitZ(); // unit, from the pad into the object
};

// A free body that may sleep (docs/simulation.md, "Sleeping").
struct Sleeper {
  int body = -1;
  int qpos = 0, dof = 0;             // addresses of its free joint
  std::vector<int> geoms;            // its collidable geoms
  std::vector<int> contype, conaffinity;  // their collision bits while awake
  int rest_steps = 0;                // consecutive steps below the speed thresholds
  bool asleep = false;
  bool moved = false;                // placed by set_free_body_pose: a mover for one step
  std::array<mjtNum, 7> qpos_frozen{};
};

class SimArmDriver final : public interfaces::ArmDriver {
 public:
  explicit SimArmDriver(World::Impl& world) : world_(world) {}
  [[nodiscard]] int dof() const override { return kArmDof; }
  [[nodiscard]] double period_s() const override;
  [[nodiscard]] JointVector lower_limits() const override;
  [[nodiscard]] JointVector upper_limits() const override;
  [[nodiscard]] JointVector velocity_limits() const override;
  interfaces::ArmStatus command(const interfaces::ArmCommand& command) override;
  interfaces::ArmStatus read(interfaces::ArmState& state) override;

 private:
  World::Impl& world_;
};

class SimGripperDriver final : public interfaces::GripperDriver {
 public:
  explicit SimGripperDriver(World::Impl& world) : world_(world) {}
  [[nodiscard]] interfaces::GripperLimits limits() const override { return {}; }
  interfaces::GripperStatus command(const interfaces::GripperCommand& command) override;
  interfaces::GripperStatus read(interfaces::GripperState& state) override;

 private:
  World::Impl& world_;
};

/// A rendered depth camera: the MuJoCo camera `camera` for the image, the site `site` (its optical
/// frame) for the pose; the palm camera and the fork camera share the structured-light model.
class SimDepthCamera final : public interfaces::DepthCamera {
 public:
  SimDepthCamera(World::Impl& world, int camera, int site);
  [[nodiscard]] interfaces::DepthCameraInfo info() const override { return info_; }
  interfaces::DepthCameraStatus capture(interfaces::DepthFrame& frame) override;

 private:
  World::Impl& world_;
  int camera_ = -1, site_ = -1;
  interfaces::DepthCameraInfo info_;
  std::vector<float> depth_m_;       // (height x width) rendered depth, m
  std::vector<float> x_per_z_, y_per_z_;  // (width), (height): pixel centre ray x/z and y/z
};

/// The truck base's poses over the last lidar sweep, one per physics step (a ring), for the
/// columns fired while it moved.
class PoseHistory {
 public:
  explicit PoseHistory(std::size_t capacity = 64) : times_(capacity), poses_(capacity) {}
  void push(double time_s, const Eigen::Isometry3d& T_world_base);
  /// The pose at `time_s`, interpolated between the recorded steps (linear in position, slerp in
  /// rotation); the oldest or newest recorded pose outside their span. Needs !empty().
  [[nodiscard]] Eigen::Isometry3d at(double time_s) const;
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] double newest_time_s() const { return times_[(next_ + times_.size() - 1) % times_.size()]; }

 private:
  std::vector<double> times_;
  std::vector<Eigen::Isometry3d> poses_;
  std::size_t next_ = 0, size_ = 0;
};

class SimLidar final : public interfaces::Lidar {
 public:
  explicit SimLidar(World::Impl& world);
  [[nodiscard]] interfaces::LidarInfo info() const override { return info_; }
  interfaces::LidarStatus capture(interfaces::LidarScan& scan) override;

 private:
  World::Impl& world_;
  interfaces::LidarInfo info_;
  std::vector<Eigen::Vector3d> directions_lidar_;  // (beams x azimuth_steps) unit rays in the lidar frame
  LidarRayCaster caster_;                          // mj_ray's answers, binned per scan
  Eigen::Isometry3d T_base_lidar_ = Eigen::Isometry3d::Identity();
};

class SimTruckDriver final : public interfaces::TruckDriver {
 public:
  explicit SimTruckDriver(World::Impl& world) : world_(world) {}
  [[nodiscard]] interfaces::TruckInfo info() const override;
  interfaces::TruckStatus command(const interfaces::DriveCommand& command) override;
  interfaces::TruckStatus command_forks(double height_m) override;
  interfaces::TruckStatus read(interfaces::TruckState& state) override;

 private:
  World::Impl& world_;
};

// The truck plant's state (truck.cpp, docs/simulation.md "Truck").
struct TruckPlant {
  std::array<int, 3> base_qpos{}, base_dof{};  // truck_x, truck_y, truck_yaw
  int lift_qpos = 0, lift_dof = 0;
  std::array<int, 2> welds{};                  // weld ids of the base and of the forks
  Pose2 start;                                 // the scenario's pose, where the joints are 0
  interfaces::TruckInfo info;
  interfaces::DriveCommand command;            // in force
  interfaces::DriveCommand drive;              // after the drive's ramps: what the encoders measure
  double wheel_angle_rad = 0.0;                // the drive wheel's true accumulated rotation
  Pose2 target;                                // where the wheels have really taken the truck: the servo's goal
  double fork_command_m = 0.0;
  double fork_target_m = 0.0;                  // ramped towards the command within the lift's speed and ramp
  double fork_rate_m_s = 0.0;                  // the set-point's rate
  double lift_integral_m_s = 0.0;
  double load_kg = 0.0;
};

struct World::Impl {
  Scenario scenario;
  WorldConfig config;
  std::string mjcf;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  NoiseRng rng;

  // Arm.
  std::array<int, 7> arm_qpos{}, arm_dof{}, arm_actuator{};
  JointVector lower, upper, velocity_limit;
  interfaces::ArmCommand arm_command;
  double arm_command_time_s = 0.0;
  JointVector q_ref, qd_ref;
  std::vector<mjtNum> accel_nv, force_nv;  // (nv) scratch of the computed-torque product

  // Gripper.
  std::array<int, 2> proximal_qpos{}, distal_qpos{}, proximal_dof{};
  int closing_tendon = -1, closing_actuator = -1;
  std::array<int, interfaces::kBeltCount> pad_geom{}, pad_body{};
  interfaces::GripperCommand gripper_command;
  double opening_current_mA = 0.0;
  std::array<double, interfaces::kBeltCount> belt_position_mm{}, belt_current_mA{};
  std::array<Eigen::Vector3d, interfaces::kBeltCount> bristle_m{};  // stick-slip anchor displacement
  std::array<PadContact, interfaces::kBeltCount> pad_contact{};

  // Sleeping.
  std::vector<Sleeper> sleepers;
  std::vector<int> sleeper_of_body;  // (nbody) index into sleepers or -1
  std::vector<int> robot_geoms;      // collidable geoms of the jointed (non-free) bodies: always movers
  std::vector<int> mover_geoms;      // scratch: the robot's and the moving free bodies' geoms
  std::vector<char> candidate;       // scratch (sleepers): may fall asleep this step

  int truck_body = -1, palm_camera_site = -1, palm_camera_cam = -1, fork_camera_site = -1, fork_camera_cam = -1, scene_cam = -1, overview_cam = -1, lidar_site = -1;

  SimArmDriver arm_driver{*this};
  SimGripperDriver gripper_driver{*this};
  TruckPlant truck;
  SimTruckDriver truck_driver{*this};
  std::vector<int> person_mocap;  // (people) mocap index of each scenario person
  std::unique_ptr<OffscreenRenderer> renderer;
  std::unique_ptr<SimDepthCamera> palm_camera, fork_camera;
  std::unique_ptr<SimLidar> lidar;
  PoseHistory base_history;  // of the last ~0.13 s (64 steps of 2 ms)

  [[nodiscard]] Eigen::Isometry3d T_world_base() const;
  [[nodiscard]] Eigen::Isometry3d T_world_site(int site) const;
  OffscreenRenderer& ensure_renderer();
  void control_arm();
  void control_gripper();
  void setup_truck();
  void move_people();
  void control_truck();
  [[nodiscard]] bool truck_moving() const;
  [[nodiscard]] bool part_of_truck(int body) const;
  [[nodiscard]] bool is_static_or_truck(int body) const;
  void update_pad_contacts();
  void setup_sleep();
  void update_sleep();
  void wake(Sleeper& s);
  void wake_all();
};

[[nodiscard]] Eigen::Isometry3d pose_from(const mjtNum* pos, const mjtNum* mat);

}  // namespace apple::sim
