#pragma once
// GraspExecutor: the grasp routine of the Velvet Fingers 2 (section III-E of the paper and the
// authors' "smart grasp"). A pure tick function: time and the gripper state in, a GripperCommand
// out; no clock, thread or driver inside, so scripted sensor traces test every transition.
//
//   idle ─grasp()─► closing ──LT or stall──► pull_in ──done──► holding ──release()──► releasing ─► idle
//                     │  angle >= nothing_inside            │ MT: stop closing,       │ angle >= nothing_inside
//                     ▼                                     │ below band: close again ▼
//                   failed(nothing_inside)                  ▼                        failed(slipped)
//   any state: opening current >= UT ─► failed(over_current), with zero current and belts stopped.
//   open(θ) from idle, holding or failed ─► opening (to θ: fully open by default, or a clutter
//   grasp's pre-shape, which passes the neighbours) ─► idle.
//
// Currents are in mA; the thresholds satisfy contact (LT) < stop closing (MT) < protect (UT).

#include <cstdint>

#include "apple/core/fields.hpp"
#include "apple/interfaces/gripper_driver.hpp"

namespace apple::gripper {

/// Defaults are the authors' smart-grasp sequence (shared/FACTS.md) with currents calibrated on the
/// simulated Velvet Fingers 2 (docs/simulation.md: its motor draws its set-point only when blocked,
/// and the distal phalanges wrap above about 440 mA). The demo's own set-points (contact 20, final
/// 35) are in firmware units nobody published.
struct GraspExecutorConfig {
  // Closing at low current until fingertip contact.
  double closing_current_mA = 300.0;      // current cap of the closing move
  double contact_threshold_mA = 250.0;    // LT: a blocked finger draws the cap, a free one far less
  double contact_blanking_s = 0.1;        // LT is ignored this long after closing starts (inrush)
  double stall_delta_rad = 0.01;          // angle change below this over `stall_samples` samples...
  int stall_samples = 3;                  // ...of `stall_period_s` each means the fingers stopped
  double stall_period_s = 0.2;
  double nothing_inside_rad = 1.5;        // closed this far: nothing between the fingers
  // Pull-in: belts inwards while the gripper keeps closing compliantly.
  double pull_in_current_mA = 700.0;      // closing current while pulling in (wraps the distal)
  double stop_closing_threshold_mA = 900.0;    // MT: above it the closing stops (position held)...
  double resume_closing_threshold_mA = 600.0;  // ...below it the closing resumes (the band of Fig. 5)
  double belt_speed_mm_s = 60.0;
  double max_belt_travel_mm = 90.0;
  double belt_stall_mm_s = 5.0;           // belts slower than this for `stall_period_s`: stalled
  double wrapped_rad = 0.2;               // both distal phalanges beyond this: enveloping grasp
  // Holding.
  double holding_current_mA = 1200.0;     // final current: keeps a 0.85 kg bottle at full arm speed
  double deflected_rad = 0.02;            // success needs a phalanx deflected beyond this
  // Protection and time-outs.
  double protect_threshold_mA = 1450.0;   // UT, below the motor's 1500 mA cap
  double opening_current_mA = 400.0;      // current cap of the opening (position) moves
  double open_rad = 0.05;                 // considered open below this
  double closing_timeout_s = 4.0;
  double pull_in_timeout_s = 3.0;
  double opening_timeout_s = 3.0;
};

/// The cross-field rules are the ones GraspExecutor's constructor enforces, so a configuration that
/// reads also constructs.
template <typename V>
void visit_fields(V& v, GraspExecutorConfig& c) {
  v.field("closing_current_mA", c.closing_current_mA, "mA, current cap of the closing move", Positive{});
  v.field("contact_threshold_mA", c.contact_threshold_mA, "mA, LT: fingertip contact (a blocked finger draws the cap)",
          Positive{});
  v.field("contact_blanking_s", c.contact_blanking_s, "s, LT is ignored this long after closing starts (inrush)",
          NonNegative{});
  v.field("stall_delta_rad", c.stall_delta_rad, "rad, angle change below this over stall_samples samples: stopped",
          Positive{});
  v.field("stall_samples", c.stall_samples, "samples of stall_period_s each", AtLeast{1});
  v.field("stall_period_s", c.stall_period_s, "s, stall sample period", Positive{});
  v.field("nothing_inside_rad", c.nothing_inside_rad, "rad, closed this far: nothing between the fingers", Positive{});
  v.field("pull_in_current_mA", c.pull_in_current_mA, "mA, closing current while pulling in", Positive{});
  v.field("stop_closing_threshold_mA", c.stop_closing_threshold_mA, "mA, MT: above it the closing stops (position held)",
          Positive{});
  v.field("resume_closing_threshold_mA", c.resume_closing_threshold_mA, "mA, below it the closing resumes",
          NonNegative{});
  v.field("belt_speed_mm_s", c.belt_speed_mm_s, "mm/s, belt speed of the pull-in", Positive{});
  v.field("max_belt_travel_mm", c.max_belt_travel_mm, "mm, longest pull-in", Positive{});
  v.field("belt_stall_mm_s", c.belt_stall_mm_s, "mm/s, belts slower than this for stall_period_s: stalled", Positive{});
  v.field("wrapped_rad", c.wrapped_rad, "rad, both distal phalanges beyond this: enveloping grasp", NonNegative{});
  v.field("holding_current_mA", c.holding_current_mA, "mA, final holding current", Positive{});
  v.field("deflected_rad", c.deflected_rad, "rad, success needs a phalanx deflected beyond this", NonNegative{});
  v.field("protect_threshold_mA", c.protect_threshold_mA, "mA, UT: opening current at or above it fails the grasp",
          Positive{});
  v.field("opening_current_mA", c.opening_current_mA, "mA, current cap of the opening (position) moves", Positive{});
  v.field("open_rad", c.open_rad, "rad, considered open below this", NonNegative{});
  v.field("closing_timeout_s", c.closing_timeout_s, "s", Positive{});
  v.field("pull_in_timeout_s", c.pull_in_timeout_s, "s", Positive{});
  v.field("opening_timeout_s", c.opening_timeout_s, "s", Positive{});
  v.check(c.contact_threshold_mA < c.stop_closing_threshold_mA, "contact_threshold_mA (LT) < stop_closing_threshold_mA (MT)");
  v.check(c.stop_closing_threshold_mA < c.protect_threshold_mA, "stop_closing_threshold_mA (MT) < protect_threshold_mA (UT)");
  v.check(c.resume_closing_threshold_mA < c.stop_closing_threshold_mA,
          "resume_closing_threshold_mA < stop_closing_threshold_mA (MT)");
  v.check(c.closing_current_mA < c.protect_threshold_mA && c.pull_in_current_mA < c.protect_threshold_mA &&
              c.holding_current_mA < c.protect_threshold_mA && c.opening_current_mA < c.protect_threshold_mA,
          "every commanded current (closing, pull_in, holding, opening) < protect_threshold_mA (UT)");
  v.check(c.open_rad < c.nothing_inside_rad, "open_rad < nothing_inside_rad");
}

enum class GraspPhase : std::uint8_t { kIdle, kOpening, kClosing, kPullIn, kHolding, kReleasing, kFailed };
enum class GraspFailure : std::uint8_t { kNone, kNothingInside, kTimeout, kOverCurrent, kSlipped, kBadState };

[[nodiscard]] const char* to_string(GraspPhase phase);
[[nodiscard]] const char* to_string(GraspFailure failure);

struct GraspTick {
  interfaces::GripperCommand command;
  GraspPhase phase = GraspPhase::kIdle;
  GraspFailure failure = GraspFailure::kNone;
  bool contact = false;       // LT was crossed in this grasp
  bool enveloping = false;    // pull-in ended with both distal phalanges wrapped
  double belt_travel_mm = 0.0;
};

/// The fingers driven to `opening_rad` (default fully open) by the firmware's position loop, its
/// current capped at `config.opening_current_mA`: the executor's opening and releasing command, and
/// what a caller holds while the executor is idle (it relaxes the motor there), so the fingers do not
/// swing closed: fully open, or at the pre-shape of a clutter grasp.
[[nodiscard]] interfaces::GripperCommand open_command(const GraspExecutorConfig& config, double opening_rad = 0.0);

class GraspExecutor {
 public:
  /// Throws std::invalid_argument naming the first threshold out of order (LT < MT < UT, ...).
  explicit GraspExecutor(const GraspExecutorConfig& config = {});

  /// Requests; each takes effect at the next tick. grasp() is ignored unless idle. open(θ) opens to
  /// θ (rad, >= 0; 0 fully open), done within open_rad of it; release() always opens fully.
  /// `min_pull_in_mm`: the wrapped distal phalanges end the pull-in only after this much belt travel.
  /// A fingertip grasp needs it: the distal phalanges, pressed at their tips, read as wrapped long
  /// before the belts have drawn the object in.
  void grasp(double min_pull_in_mm = 0.0);
  void release();
  void open(double opening_rad = 0.0);

  /// One step at time `now_s` (s, non-decreasing) with the latest gripper state.
  [[nodiscard]] const GraspTick& tick(double now_s, const interfaces::GripperState& state);

  [[nodiscard]] GraspPhase phase() const { return out_.phase; }
  [[nodiscard]] const GraspExecutorConfig& config() const { return config_; }

 private:
  enum class Request : std::uint8_t { kNone, kGrasp, kRelease, kOpen };

  void enter(GraspPhase phase, double now_s, const interfaces::GripperState& state);
  void fail(GraspFailure failure);
  [[nodiscard]] bool angle_stalled(double now_s, const interfaces::GripperState& state);
  [[nodiscard]] double mean_belt_position(const interfaces::GripperState& state) const;

  GraspExecutorConfig config_;
  Request request_ = Request::kNone;
  double open_to_rad_ = 0.0;  // where the opening ends
  double min_pull_in_mm_ = 0.0;  // belt travel before a wrap ends the pull-in
  GraspTick out_;
  double phase_start_s_ = 0.0;
  // Stall detection: the angle at the last sample and how many quiet samples in a row.
  double stall_sample_s_ = 0.0;
  double stall_sample_rad_ = 0.0;
  int quiet_samples_ = 0;
  // Pull-in bookkeeping.
  double belt_start_mm_ = 0.0;
  double belt_check_s_ = 0.0;
  double belt_check_mm_ = 0.0;
  bool closing_stopped_ = false;
  double held_angle_rad_ = 0.0;
};

}  // namespace apple::gripper
