#pragma once
// ArmDriver: the seam between apple and an arm of dof() joints (the KUKA LBR iiwa 14 through FRI on the truck,
// sim::World in simulation). Commands are joint positions or joint velocities, sent at the driver's
// period (up to 1 kHz, like FRI); the state comes back at the same rate.
//
// Contract (checked for every implementation by apple/testing/arm_driver_contract.hpp):
// - `command` validates before it applies: a command of the wrong size, with a NaN, with a position
//   outside [lower, upper] or a velocity above the velocity limit returns a non-kOk status and leaves
//   the previous command in force (the real FRI would stop; we keep holding the last good command).
// - A position command is held: after the controller has settled, |q - q_cmd| is small.
// - A velocity command moves each joint in the commanded direction; zero velocity holds the position
//   reached. Velocity commands are integrated into a position reference clamped to the limits.
// - `read` returns a monotonically non-decreasing stamp and the positions, velocities and measured
//   joint torques of the last tick.

#include <cstdint>

#include "apple/core/joint_vector.hpp"

namespace apple::interfaces {

enum class ArmCommandMode : std::uint8_t { kPosition, kVelocity };

struct ArmCommand {
  ArmCommandMode mode = ArmCommandMode::kPosition;
  JointVector q;   // (dof) rad, target joint positions (kPosition)
  JointVector qd;  // (dof) rad/s, target joint velocities (kVelocity)
};

struct ArmState {
  double stamp_s = 0.0;  // s, on the driver's clock
  JointVector q;         // (dof) rad
  JointVector qd;        // (dof) rad/s
  JointVector tau;       // (dof) N m, joint torques the controller applied (measured on hardware)
};

enum class [[nodiscard]] ArmStatus : std::uint8_t {
  kOk,
  kWrongSize,         ///< q or qd does not have dof() entries
  kNotFinite,         ///< a NaN or infinite value
  kPositionLimit,     ///< a position command outside the joint limits
  kVelocityLimit,     ///< a velocity command above the joint velocity limit
  kNotConnected,      ///< no link to the arm (hardware only)
};

[[nodiscard]] constexpr const char* to_string(ArmStatus status) {
  switch (status) {
    case ArmStatus::kOk: return "ok";
    case ArmStatus::kWrongSize: return "wrong_size";
    case ArmStatus::kNotFinite: return "not_finite";
    case ArmStatus::kPositionLimit: return "position_limit";
    case ArmStatus::kVelocityLimit: return "velocity_limit";
    case ArmStatus::kNotConnected: return "not_connected";
  }
  return "unknown";
}

class ArmDriver {
 public:
  virtual ~ArmDriver() = default;

  [[nodiscard]] virtual int dof() const = 0;
  /// s, the control period at which commands are consumed (0.001 for FRI at 1 kHz).
  [[nodiscard]] virtual double period_s() const = 0;
  [[nodiscard]] virtual JointVector lower_limits() const = 0;     // (dof) rad
  [[nodiscard]] virtual JointVector upper_limits() const = 0;     // (dof) rad
  [[nodiscard]] virtual JointVector velocity_limits() const = 0;  // (dof) rad/s, positive

  /// Replaces the command in force from the next tick on; see the contract above.
  virtual ArmStatus command(const ArmCommand& command) = 0;
  /// The state of the last tick.
  virtual ArmStatus read(ArmState& state) = 0;
};

}  // namespace apple::interfaces
