#pragma once
// sim::World: the MuJoCo world of a Scenario, stepped headless, behind the same driver interfaces a
// real robot adapter implements (interfaces::ArmDriver, interfaces::GripperDriver, interfaces::DepthCamera,
// interfaces::Lidar, interfaces::TruckDriver). Model, workspace, free function in MuJoCo's own terms: the mjModel is built
// once from the scenario, the mjData is the workspace, `step()` advances the controllers and the
// physics by one timestep. Nothing is global: the random generator of the sensor noise is seeded from
// Scenario::seed, so a World is deterministic for a given scenario.
//
// Frames: "world" is the hall frame (z up, floor at z = 0); "base" is the truck's truck_base, the root
// of robot::Model (robot::forward_kinematics poses equal MuJoCo's body poses in that frame).

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "apple/interfaces/gripper_driver.hpp"
#include "apple/interfaces/lidar.hpp"
#include "apple/interfaces/depth_camera.hpp"
#include "apple/interfaces/arm_driver.hpp"
#include "apple/interfaces/truck_driver.hpp"
#include "apple/sim/scenario.hpp"

struct mjModel_;
struct mjData_;

namespace apple::sim {

/// The scenario's MJCF scene text (the robot pieces are <include>d by file name, see world.cpp).
/// Throws std::invalid_argument naming the good for a GoodsShape that is not positive or is not
/// taller than its diameter (the capsule-and-foot collision model needs both).
[[nodiscard]] std::string scene_mjcf(const Scenario& scenario);

/// Tunable constants of the gripper's motor and belt model (docs/simulation.md, "Belt model").
struct GripperModelConfig {
  double opening_torque_per_mA = 0.004;     // N m of tendon force per mA of the opening motor
  double opening_stall_current_mA = 2000.0; // current the supply gives at standstill
  double opening_no_load_speed = 6.0;       // rad/s of the tendon at which back-EMF leaves no current
  double opening_friction_mA = 40.0;        // current that only overcomes the gear friction
  double position_kp_mA_per_rad = 4000.0;   // firmware position loop (kPosition)
  double position_kd_mA_s_per_rad = 150.0;
  double belt_force_per_mA = 0.05;          // N of belt pull per mA
  double belt_friction_mA = 60.0;           // current of a freely running belt
  double belt_mu = 0.9;                     // rubber belt on glass or aluminium, ASSUMED
  double belt_stiffness_N_per_m = 20000.0;  // stick-slip bristle stiffness
  double belt_damping_N_s_per_m = 100.0;    // stick-slip bristle damping
};

/// Joint-level arm controller: computed torque τ = M (q̈* + Kp e + Kd ė) + bias, clamped to the
/// effort limits. Kp = ω², Kd = 2ζω.
struct ArmControllerConfig {
  double bandwidth_rad_s = 2.0 * 3.141592653589793 * 8.0;  // ω
  double damping_ratio = 1.0;                              // ζ
};

/// Sleeping of free bodies (goods, the half pallet), used when Scenario::sleep is set
/// (docs/simulation.md, "Sleeping"). A free body whose speed stays below the thresholds for
/// `rest_time_s`, and whose contacts are all with static bodies, the truck or other such bodies, is
/// frozen: its pose is held and its geoms leave collision detection. It wakes when a geom of the
/// robot or of a moving free body comes within `wake_margin_m` of its geoms' bounding spheres, when
/// the truck moves, or when set_free_body_pose places it.
struct SleepConfig {
  double linear_speed_m_s = 0.002;    // at rest below this (centre of mass)
  double angular_speed_rad_s = 0.05;  // and below this
  double rest_time_s = 0.3;           // for this long
  double wake_margin_m = 0.05;        // bounding-sphere gap below which a mover wakes a sleeper
};

/// The truck plant (docs/simulation.md, "Truck"): the drive's ramps, the errors between what the
/// encoders report and how the truck really moves, and the servo that moves the body in MuJoCo.
/// Values marked ASSUMED were not published; `ideal()` turns every error off.
struct TruckModelConfig {
  double wheel_radius_error = 0.004;          // ASSUMED: true rolling radius / nominal - 1 (tyre wear, load)
  double steering_offset_rad = 0.004;         // ASSUMED: encoder reading - true angle (calibration)
  double slip_onset_m_s2 = 0.6;               // ASSUMED: tangential acceleration above which the wheel slips
  double slip_per_m_s2 = 0.04;                // ASSUMED: slip ratio per m/s2 above the onset
  double understeer_rad_per_m_s2 = 0.004;     // ASSUMED: lateral slip angle per m/s2 of centripetal acceleration, empty
  double understeer_per_load_kg = 0.01;       // ASSUMED: relative growth of that angle per kg on the forks
  double wheel_encoder_counts_per_rev = 4096; // ASSUMED: quantisation of the drive wheel encoder
  double steering_encoder_step_rad = 0.0005;  // ASSUMED: quantisation of the steering encoder
  double servo_bandwidth_hz = 5.0;            // the body's pose servo onto the planar joints
  double max_traction_force_N = 4000.0;       // ASSUMED: beyond it the wheels slide (the truck is blocked)
  double max_traction_torque_N_m = 4000.0;    // ASSUMED
  double lift_bandwidth_hz = 10.0;            // the fork lift's servo
  double lift_accel_m_s2 = 0.5;               // ASSUMED: the lift valve's ramp into and out of the lift speed

  /// Encoders that tell the truth: no slip, scale error, offset or quantisation.
  [[nodiscard]] static TruckModelConfig ideal() {
    return {.wheel_radius_error = 0.0, .steering_offset_rad = 0.0, .slip_per_m_s2 = 0.0, .understeer_rad_per_m_s2 = 0.0,
            .wheel_encoder_counts_per_rev = 0.0, .steering_encoder_step_rad = 0.0};
  }
};

/// The simulated lidar's errors (docs/simulation.md, "Lidar").
struct LidarModelConfig {
  double range_noise_m = 0.02;    // Gaussian along the beam: the HDL-32E's < 2 cm accuracy (1 sigma)
  bool motion_distortion = true;  // each column fired from where the truck was when it fired
};

struct WorldConfig {
  GripperModelConfig gripper;
  ArmControllerConfig arm;
  SleepConfig sleep;
  TruckModelConfig truck;
  LidarModelConfig lidar;
};

class World {
 public:
  /// Builds the MuJoCo model of `scenario`. Throws std::runtime_error with MuJoCo's message when the
  /// model does not compile (a bug of the generator or of a models/ file, never of a loaded Scenario).
  explicit World(const Scenario& scenario, const WorldConfig& config = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// One physics step of Scenario::timestep_s: arm controller, gripper motor and belt model, mj_step.
  void step();
  /// Steps until time() has advanced by `seconds` (rounded to whole steps).
  void step_for(double seconds);
  [[nodiscard]] double time_s() const;
  [[nodiscard]] double timestep_s() const;

  [[nodiscard]] interfaces::ArmDriver& arm();
  [[nodiscard]] interfaces::GripperDriver& gripper();
  /// The palm depth camera, created on first use (opens the EGL context; throws std::runtime_error
  /// when no offscreen OpenGL is available).
  [[nodiscard]] interfaces::DepthCamera& palm_camera();
  /// The fork camera (catalog::ForkCameraMount: at the backrest between the forks, looking
  /// backwards), the palm camera's model and noise (Scenario::palm_camera_noise); created on first
  /// use, like the palm camera. Its frames' T_base_camera is fixed.
  [[nodiscard]] interfaces::DepthCamera& fork_camera();
  [[nodiscard]] interfaces::Lidar& lidar();
  [[nodiscard]] interfaces::TruckDriver& truck();

  /// Where a scene picture looks from: beside the truck's start at its forks and the goods
  /// (camera "scene"), or down at the whole hall (camera "overview").
  enum class View : std::uint8_t { kTruck, kHall };
  /// An RGB image (width x height x 3, row 0 at the top) from a fixed camera.
  [[nodiscard]] std::vector<unsigned char> render_scene_rgb(int width, int height, View view = View::kTruck);

  [[nodiscard]] int body_id(std::string_view name) const;  // throws std::invalid_argument if unknown
  [[nodiscard]] Eigen::Isometry3d T_world_body(std::string_view name) const;
  [[nodiscard]] Eigen::Isometry3d T_world_site(std::string_view name) const;
  [[nodiscard]] Eigen::Isometry3d T_world_base() const;
  /// Places free body `name` (a good or the half pallet) at T_world_body with zero velocity (and
  /// wakes it; it then counts as moving for one step, so it wakes sleeping neighbours).
  void set_free_body_pose(std::string_view name, const Eigen::Isometry3d& T_world_body);
  /// Whether free body `name` is asleep (always false when Scenario::sleep is off). Throws
  /// std::invalid_argument if `name` is not a free body.
  [[nodiscard]] bool asleep(std::string_view name) const;
  /// Number of free bodies asleep now.
  [[nodiscard]] int asleep_count() const;

  [[nodiscard]] const Scenario& scenario() const;
  [[nodiscard]] const std::string& mjcf() const;
  [[nodiscard]] const mjModel_* model() const;
  [[nodiscard]] mjData_* data();
  [[nodiscard]] const mjData_* data() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace apple::sim
