#include "apple/gripper/grasp_executor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace apple::gripper {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("GraspExecutorConfig: ") + what);
}

bool finite(const interfaces::GripperState& s) {
  bool ok = std::isfinite(s.opening_rad) && std::isfinite(s.opening_current_mA) && std::isfinite(s.stamp_s);
  for (double v : s.distal_rad) ok = ok && std::isfinite(v);
  for (double v : s.belt_position_mm) ok = ok && std::isfinite(v);
  return ok;
}

interfaces::GripperCommand relaxed() {
  return {.mode = interfaces::OpeningMode::kCurrent, .opening_current_mA = 0.0, .opening_rad = 0.0, .belt_velocity_mm_s = {}};
}

}  // namespace

interfaces::GripperCommand open_command(const GraspExecutorConfig& config, double opening_rad) {
  return {.mode = interfaces::OpeningMode::kPosition, .opening_current_mA = config.opening_current_mA, .opening_rad = opening_rad,
          .belt_velocity_mm_s = {}};
}

const char* to_string(GraspPhase phase) {
  switch (phase) {
    case GraspPhase::kIdle: return "idle";
    case GraspPhase::kOpening: return "opening";
    case GraspPhase::kClosing: return "closing";
    case GraspPhase::kPullIn: return "pull_in";
    case GraspPhase::kHolding: return "holding";
    case GraspPhase::kReleasing: return "releasing";
    case GraspPhase::kFailed: return "failed";
  }
  return "unknown";
}

const char* to_string(GraspFailure failure) {
  switch (failure) {
    case GraspFailure::kNone: return "none";
    case GraspFailure::kNothingInside: return "nothing_inside";
    case GraspFailure::kTimeout: return "timeout";
    case GraspFailure::kOverCurrent: return "over_current";
    case GraspFailure::kSlipped: return "slipped";
    case GraspFailure::kBadState: return "bad_state";
  }
  return "unknown";
}

GraspExecutor::GraspExecutor(const GraspExecutorConfig& config) : config_(config) {
  const auto& c = config_;
  require(c.contact_threshold_mA > 0.0, "contact_threshold_mA (LT) must be positive");
  require(c.contact_threshold_mA < c.stop_closing_threshold_mA, "LT must be below MT (stop_closing_threshold_mA)");
  require(c.stop_closing_threshold_mA < c.protect_threshold_mA, "MT must be below UT (protect_threshold_mA)");
  require(c.resume_closing_threshold_mA < c.stop_closing_threshold_mA, "resume_closing_threshold_mA must be below MT");
  require(c.closing_current_mA < c.protect_threshold_mA && c.holding_current_mA < c.protect_threshold_mA &&
              c.pull_in_current_mA < c.protect_threshold_mA && c.opening_current_mA < c.protect_threshold_mA,
          "every commanded current must be below UT");
  require(c.contact_blanking_s >= 0.0, "contact_blanking_s must not be negative");
  require(c.stall_samples >= 1 && c.stall_period_s > 0.0, "stall detection needs stall_samples >= 1 and stall_period_s > 0");
  require(c.nothing_inside_rad > c.open_rad, "nothing_inside_rad must exceed open_rad");
  out_.command = relaxed();
}

void GraspExecutor::grasp(double min_pull_in_mm) {
  request_ = Request::kGrasp;
  min_pull_in_mm_ = std::max(min_pull_in_mm, 0.0);
}
void GraspExecutor::release() {
  request_ = Request::kRelease;
  open_to_rad_ = 0.0;
}
void GraspExecutor::open(double opening_rad) {
  request_ = Request::kOpen;
  open_to_rad_ = std::max(opening_rad, 0.0);
}

void GraspExecutor::fail(GraspFailure failure) {
  out_.phase = GraspPhase::kFailed;
  out_.failure = failure;
  out_.command = relaxed();  // the safe state: no closing torque, belts stopped
}

double GraspExecutor::mean_belt_position(const interfaces::GripperState& state) const {
  double sum = 0.0;
  for (double p : state.belt_position_mm) sum += p;
  return sum / interfaces::kBeltCount;
}

void GraspExecutor::enter(GraspPhase phase, double now_s, const interfaces::GripperState& state) {
  out_.phase = phase;
  phase_start_s_ = now_s;
  if (phase == GraspPhase::kClosing) {
    out_.failure = GraspFailure::kNone;
    out_.contact = false;
    out_.enveloping = false;
    out_.belt_travel_mm = 0.0;
    stall_sample_s_ = now_s;
    stall_sample_rad_ = state.opening_rad;
    quiet_samples_ = 0;
  } else if (phase == GraspPhase::kPullIn) {
    belt_start_mm_ = belt_check_mm_ = mean_belt_position(state);
    belt_check_s_ = now_s;
    closing_stopped_ = false;
  } else if (phase == GraspPhase::kOpening || phase == GraspPhase::kIdle) {
    out_.failure = GraspFailure::kNone;
  }
}

bool GraspExecutor::angle_stalled(double now_s, const interfaces::GripperState& state) {
  if (now_s - stall_sample_s_ < config_.stall_period_s) return false;
  quiet_samples_ = std::abs(state.opening_rad - stall_sample_rad_) < config_.stall_delta_rad ? quiet_samples_ + 1 : 0;
  stall_sample_s_ = now_s;
  stall_sample_rad_ = state.opening_rad;
  return quiet_samples_ >= config_.stall_samples;
}

const GraspTick& GraspExecutor::tick(double now_s, const interfaces::GripperState& state) {
  const auto& c = config_;
  const Request request = std::exchange(request_, Request::kNone);
  const GraspPhase phase = out_.phase;

  if (!finite(state) || !std::isfinite(now_s)) {
    fail(GraspFailure::kBadState);
    return out_;
  }
  if (phase != GraspPhase::kIdle && phase != GraspPhase::kFailed && state.opening_current_mA >= c.protect_threshold_mA) {
    fail(GraspFailure::kOverCurrent);
    return out_;
  }

  if (request == Request::kGrasp && phase == GraspPhase::kIdle) enter(GraspPhase::kClosing, now_s, state);
  if (request == Request::kRelease &&
      (phase == GraspPhase::kHolding || phase == GraspPhase::kPullIn || phase == GraspPhase::kClosing)) {
    enter(GraspPhase::kReleasing, now_s, state);
  }
  if (request == Request::kOpen &&
      (phase == GraspPhase::kIdle || phase == GraspPhase::kHolding || phase == GraspPhase::kFailed)) {
    enter(GraspPhase::kOpening, now_s, state);
  }

  const double elapsed = now_s - phase_start_s_;
  interfaces::GripperCommand& command = out_.command;
  switch (out_.phase) {
    case GraspPhase::kIdle:
    case GraspPhase::kFailed:
      command = relaxed();
      break;

    case GraspPhase::kOpening:
    case GraspPhase::kReleasing:
      command = open_command(c, open_to_rad_);
      if (state.opening_rad < open_to_rad_ + c.open_rad) {
        enter(GraspPhase::kIdle, now_s, state);
      } else if (elapsed > c.opening_timeout_s) {
        fail(GraspFailure::kTimeout);
      }
      break;

    case GraspPhase::kClosing: {
      command = {.mode = interfaces::OpeningMode::kPosition, .opening_current_mA = c.closing_current_mA,
                 .opening_rad = interfaces::GripperLimits{}.opening_max_rad, .belt_velocity_mm_s = {}};
      const bool contact = elapsed >= c.contact_blanking_s && state.opening_current_mA >= c.contact_threshold_mA;
      const bool stalled = angle_stalled(now_s, state);
      if (contact || stalled) {
        if (state.opening_rad >= c.nothing_inside_rad) {
          fail(GraspFailure::kNothingInside);
        } else {
          out_.contact = true;
          enter(GraspPhase::kPullIn, now_s, state);
        }
      } else if (elapsed > c.closing_timeout_s) {
        fail(GraspFailure::kTimeout);
      }
      break;
    }

    case GraspPhase::kPullIn: {
      // Keep closing compliantly; stop at MT and resume below the band (Fig. 5 of the paper).
      if (!closing_stopped_ && state.opening_current_mA >= c.stop_closing_threshold_mA) {
        closing_stopped_ = true;
        held_angle_rad_ = state.opening_rad;
      } else if (closing_stopped_ && state.opening_current_mA < c.resume_closing_threshold_mA) {
        closing_stopped_ = false;
      }
      command = closing_stopped_
                    ? interfaces::GripperCommand{.mode = interfaces::OpeningMode::kPosition, .opening_current_mA = c.stop_closing_threshold_mA,
                                     .opening_rad = held_angle_rad_, .belt_velocity_mm_s = {}}
                    : interfaces::GripperCommand{.mode = interfaces::OpeningMode::kCurrent, .opening_current_mA = c.pull_in_current_mA,
                                     .opening_rad = 0.0, .belt_velocity_mm_s = {}};
      command.belt_velocity_mm_s.fill(c.belt_speed_mm_s);

      const double belt_mm = mean_belt_position(state);
      out_.belt_travel_mm = belt_mm - belt_start_mm_;
      bool belts_stalled = false;
      if (now_s - belt_check_s_ >= c.stall_period_s) {
        belts_stalled = (belt_mm - belt_check_mm_) / (now_s - belt_check_s_) < c.belt_stall_mm_s;
        belt_check_s_ = now_s;
        belt_check_mm_ = belt_mm;
      }
      const bool wrapped =
          out_.belt_travel_mm >= min_pull_in_mm_ && state.distal_rad[0] > c.wrapped_rad && state.distal_rad[1] > c.wrapped_rad;
      if (state.opening_rad >= c.nothing_inside_rad) {
        fail(GraspFailure::kSlipped);
      } else if (wrapped || belts_stalled || out_.belt_travel_mm >= c.max_belt_travel_mm || elapsed > c.pull_in_timeout_s) {
        out_.enveloping = wrapped;
        const double deflection = std::max(std::abs(state.distal_rad[0]), std::abs(state.distal_rad[1]));
        if (deflection > c.deflected_rad) {
          enter(GraspPhase::kHolding, now_s, state);
          command = {.mode = interfaces::OpeningMode::kCurrent, .opening_current_mA = c.holding_current_mA, .opening_rad = 0.0,
                     .belt_velocity_mm_s = {}};
        } else {
          fail(GraspFailure::kNothingInside);
        }
      }
      break;
    }

    case GraspPhase::kHolding:
      command = {.mode = interfaces::OpeningMode::kCurrent, .opening_current_mA = c.holding_current_mA, .opening_rad = 0.0,
                 .belt_velocity_mm_s = {}};
      if (state.opening_rad >= c.nothing_inside_rad) fail(GraspFailure::kSlipped);
      break;
  }
  return out_;
}

}  // namespace apple::gripper
