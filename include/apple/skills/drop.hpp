#pragma once
// DropSkill: the reverse of docking, at a target: the forks lowered until the pallet stands on the
// floor, then the truck driven straight forwards out of it (on the odometry: the pallet is where
// the truck stands). Ends kSucceeded with the forks out, kFailed with a reason.

#include <cstdint>
#include <string>

#include "apple/catalog/catalog.hpp"
#include "apple/skills/line_drive.hpp"
#include "apple/skills/truck_skill.hpp"

namespace apple::skills {

struct DropConfig {
  double drive_out_m = 1.6;          // forwards after lowering: the fork tips out of the pallet
  LineDriveConfig line{.line = {.speed_m_s = 0.3}};
  double fork_tolerance_m = 0.005;   // the forks count as down within this,
  double fork_margin_s = 2.0;        // and must get there this long after the lift speed would
  double settle_s = 0.5;             // standing with the forks down before driving out
};

class DropSkill final : public TruckSkill {
 public:
  /// `truck` (the catalogue's forks) must outlive the skill.
  DropSkill(const interfaces::TricycleGeometry& geometry, const catalog::TruckGeometry& truck, const DropConfig& config = {});

  void start();
  /// Whether the truck is driving out of the lowered pallet now.
  [[nodiscard]] bool driving_out() const { return phase_ == Phase::kDrivingOut; }

  [[nodiscard]] const char* name() const override { return "drop"; }
  [[nodiscard]] const TruckSkillOutput& tick(const TruckSkillInput& input) override;
  [[nodiscard]] const char* phase_name() const override;
  [[nodiscard]] const std::string& event() const override { return event_; }

 private:
  enum class Phase : std::uint8_t { kIdle, kLowering, kDrivingOut, kDone };
  void set_phase(Phase phase, std::string event);

  const catalog::TruckGeometry& truck_;
  DropConfig config_;
  LineDriveSkill line_;
  Phase phase_ = Phase::kIdle;
  bool succeeded_ = false;
  double deadline_s_ = -1.0;
  double settle_until_s_ = -1.0;
  TruckSkillOutput out_;
  std::string event_;
};

}  // namespace apple::skills
