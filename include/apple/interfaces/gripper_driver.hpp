#pragma once
// GripperDriver: the seam between apple and the Velvet Fingers 2 (its 1 kHz firmware on the robot,
// sim::World in simulation). One opening motor closes both fingers (current or position set-point);
// four conveyor belts on the pads take velocity set-points.
//
// Conventions: opening angle 0 = fully open, increasing while closing, about 1.57 rad fully closed.
// Belt index: kLeftProximal, kLeftDistal, kRightProximal, kRightDistal. A positive belt velocity pulls
// an object towards the palm; belt positions integrate the belt surface travel.
//
// Contract (apple/testing/gripper_driver_contract.hpp):
// - `command` rejects NaN set-points (kNotFinite) and currents above the caps (kCurrentAboveCap),
//   keeping the previous command in force.
// - A current set-point closes the empty gripper until it is fully closed; a zero current with a
//   position set-point of 0 opens it.
// - A belt velocity set-point of v mm/s changes the belt position by about v mm per second when
//   nothing blocks the belt.
// - `read` returns a non-decreasing stamp; currents are >= 0 magnitudes in mA.

#include <array>
#include <cstdint>

namespace apple::interfaces {

inline constexpr int kBeltCount = 4;
enum BeltIndex : int { kLeftProximal = 0, kLeftDistal = 1, kRightProximal = 2, kRightDistal = 3 };

enum class OpeningMode : std::uint8_t {
  kCurrent,   ///< the motor current is regulated to `opening_current_mA` (closing torque)
  kPosition,  ///< the firmware's position loop tracks `opening_rad`, its current capped at
              ///< `opening_current_mA`
};

struct GripperCommand {
  OpeningMode mode = OpeningMode::kCurrent;
  double opening_current_mA = 0.0;  // mA, >= 0: set-point (kCurrent) or cap (kPosition)
  double opening_rad = 0.0;         // rad, position set-point (kPosition)
  std::array<double, kBeltCount> belt_velocity_mm_s{};  // mm/s, positive pulls in
};

struct GripperState {
  double stamp_s = 0.0;            // s
  double opening_rad = 0.0;        // rad, mean of the two proximal phalanx angles
  std::array<double, 2> proximal_rad{};  // rad, left, right proximal phalanx (encoders)
  std::array<double, 2> distal_rad{};    // rad, left, right distal phalanx relative to the proximal
  double opening_current_mA = 0.0;       // mA
  std::array<double, kBeltCount> belt_position_mm{};  // mm
  std::array<double, kBeltCount> belt_current_mA{};   // mA
};

struct GripperLimits {
  double opening_current_cap_mA = 1500.0;  // UT of the opening motor
  double belt_current_cap_mA = 500.0;
  double opening_max_rad = 1.57;
};

enum class [[nodiscard]] GripperStatus : std::uint8_t {
  kOk,
  kNotFinite,         ///< a NaN or infinite set-point
  kCurrentAboveCap,   ///< a current set-point above the cap, or negative
  kNotConnected,      ///< no link to the gripper (hardware only)
};

[[nodiscard]] constexpr const char* to_string(GripperStatus status) {
  switch (status) {
    case GripperStatus::kOk: return "ok";
    case GripperStatus::kNotFinite: return "not_finite";
    case GripperStatus::kCurrentAboveCap: return "current_above_cap";
    case GripperStatus::kNotConnected: return "not_connected";
  }
  return "unknown";
}

class GripperDriver {
 public:
  virtual ~GripperDriver() = default;
  [[nodiscard]] virtual GripperLimits limits() const = 0;
  virtual GripperStatus command(const GripperCommand& command) = 0;
  virtual GripperStatus read(GripperState& state) = 0;
};

}  // namespace apple::interfaces
