// Every transition of the grasp routine, driven by scripted sensor traces at 1 kHz.

#include "apple/gripper/grasp_executor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

namespace apple::gripper {
namespace {

constexpr double kDt = 0.001;

/// Runs the executor from `start_s` for `seconds`, with the state given by `trace(t, command)`;
/// returns the time reached.
double run(GraspExecutor& executor, double start_s, double seconds,
           const std::function<interfaces::GripperState(double, const interfaces::GripperCommand&)>& trace) {
  double t = start_s;
  interfaces::GripperCommand last;
  for (; t < start_s + seconds; t += kDt) {
    interfaces::GripperState state = trace(t, last);
    state.stamp_s = t;
    last = executor.tick(t, state).command;
  }
  return t;
}

interfaces::GripperState at(double opening, double current = 0.0, double distal = 0.0, double belts = 0.0) {
  interfaces::GripperState s;
  s.opening_rad = opening;
  s.proximal_rad = {opening, opening};
  s.distal_rad = {distal, distal};
  s.opening_current_mA = current;
  s.belt_position_mm.fill(belts);
  return s;
}

/// A gripper closing at 1 rad/s onto an object that blocks the fingers at `blocked_rad`; there the
/// current rises to what is commanded, the distal phalanges wrap with the belts' travel, and the
/// belts stall after `belt_free_mm`.
struct ObjectTrace {
  double blocked_rad = 0.9;
  double belt_free_mm = 40.0;
  double wrap_per_mm = 0.004;
  double angle = 0.05;
  double belts = 0.0;
  double last_t = -1.0;
  interfaces::GripperState operator()(double t, const interfaces::GripperCommand& command) {
    const double dt = last_t < 0 ? 0.0 : t - last_t;
    last_t = t;
    const bool closing = command.mode == interfaces::OpeningMode::kCurrent ? command.opening_current_mA > 0
                                                               : command.opening_rad > angle + 1e-3;
    if (closing) angle = std::min(blocked_rad, angle + 1.0 * dt);
    const bool blocked = angle >= blocked_rad;
    if (belts < belt_free_mm) belts += command.belt_velocity_mm_s[0] * dt;
    const double current = blocked ? command.opening_current_mA : 0.3 * command.opening_current_mA;
    return at(angle, current, blocked ? belts * wrap_per_mm : 0.0, belts);
  }
};

TEST(GraspExecutor, ConfigThresholdsMustBeOrdered) {
  EXPECT_THROW(GraspExecutor({.contact_threshold_mA = 500.0, .stop_closing_threshold_mA = 400.0}), std::invalid_argument);
  GraspExecutorConfig config;
  config.protect_threshold_mA = 300.0;
  EXPECT_THROW(GraspExecutor{config}, std::invalid_argument);
}

TEST(GraspExecutor, ClosesOnContactPullsInAndHolds) {
  GraspExecutor executor;
  ObjectTrace object;
  executor.grasp();
  double t = run(executor, 0.0, 0.5, object);
  EXPECT_EQ(executor.phase(), GraspPhase::kClosing);
  t = run(executor, t, 1.0, object);  // reaches the object at 0.9 rad: LT
  EXPECT_EQ(executor.phase(), GraspPhase::kPullIn);
  GraspTick last = executor.tick(t, object(t, {}));
  EXPECT_TRUE(last.contact);
  EXPECT_GT(last.command.belt_velocity_mm_s[0], 0.0);
  t = run(executor, t, 2.0, object);  // the belts stall after 40 mm: done
  last = executor.tick(t, object(t, {}));
  EXPECT_EQ(last.phase, GraspPhase::kHolding);
  EXPECT_EQ(last.command.mode, interfaces::OpeningMode::kCurrent);
  EXPECT_DOUBLE_EQ(last.command.opening_current_mA, executor.config().holding_current_mA);
  EXPECT_DOUBLE_EQ(last.command.belt_velocity_mm_s[2], 0.0);
  EXPECT_NEAR(last.belt_travel_mm, 40.0, 1.0);
}

TEST(GraspExecutor, PullInEndsWhenBothDistalPhalangesWrap) {
  GraspExecutor executor;
  ObjectTrace object{.belt_free_mm = 200.0, .wrap_per_mm = 0.01};  // wraps past 0.2 rad after 20 mm
  executor.grasp();
  const double t = run(executor, 0.0, 3.0, object);
  const GraspTick& last = executor.tick(t, object(t, {}));
  EXPECT_EQ(last.phase, GraspPhase::kHolding);
  EXPECT_TRUE(last.enveloping);
  EXPECT_LT(last.belt_travel_mm, 30.0);
}

TEST(GraspExecutor, AFingertipGraspIsNotEndedByAWrapBeforeItsMinimumPullIn) {
  // The distal phalanges read as wrapped after 20 mm: a grasp asking for 50 mm pulls on to 50 mm.
  ObjectTrace quick{.belt_free_mm = 200.0, .wrap_per_mm = 0.01};
  GraspExecutor plain;
  plain.grasp();
  double t = run(plain, 0.0, 3.0, quick);
  EXPECT_LT(plain.tick(t, quick(t, {})).belt_travel_mm, 30.0);
  ObjectTrace trace{.belt_free_mm = 200.0, .wrap_per_mm = 0.01};
  GraspExecutor fingertip;
  fingertip.grasp(50.0);
  t = run(fingertip, 0.0, 4.0, std::ref(trace));
  const GraspTick& last = fingertip.tick(t, trace(t, {}));
  EXPECT_EQ(last.phase, GraspPhase::kHolding);
  EXPECT_TRUE(last.enveloping);
  EXPECT_GE(last.belt_travel_mm, 50.0);
  EXPECT_LT(last.belt_travel_mm, 55.0);
}

TEST(GraspExecutor, PullInStopsAtMaximumBeltTravel) {
  GraspExecutor executor;
  ObjectTrace object{.belt_free_mm = 500.0, .wrap_per_mm = 0.001};  // never wraps, never stalls
  executor.grasp();
  const double t = run(executor, 0.0, 4.0, object);
  const GraspTick& last = executor.tick(t, object(t, {}));
  EXPECT_EQ(last.phase, GraspPhase::kHolding);
  EXPECT_NEAR(last.belt_travel_mm, executor.config().max_belt_travel_mm, 1.0);
}

TEST(GraspExecutor, StopsClosingAtMidThresholdAndResumesBelowTheBand) {
  GraspExecutor executor;
  ObjectTrace object;
  executor.grasp();
  const double t = run(executor, 0.0, 1.0, object);
  ASSERT_EQ(executor.phase(), GraspPhase::kPullIn);
  GraspTick tick = executor.tick(t, at(0.9, 950.0, 0.05, 5.0));  // above MT: hold the position
  EXPECT_EQ(tick.command.mode, interfaces::OpeningMode::kPosition);
  EXPECT_NEAR(tick.command.opening_rad, 0.9, 1e-12);
  tick = executor.tick(t + kDt, at(0.9, 700.0, 0.05, 5.1));  // inside the band: still held
  EXPECT_EQ(tick.command.mode, interfaces::OpeningMode::kPosition);
  tick = executor.tick(t + 2 * kDt, at(0.9, 500.0, 0.05, 5.2));  // below the band: close again
  EXPECT_EQ(tick.command.mode, interfaces::OpeningMode::kCurrent);
  EXPECT_DOUBLE_EQ(tick.command.opening_current_mA, executor.config().pull_in_current_mA);
}

TEST(GraspExecutor, NothingInsideWhenTheFingersCloseFully) {
  GraspExecutor executor;
  ObjectTrace empty{.blocked_rad = 1.57};
  executor.grasp();
  const double t = run(executor, 0.0, 3.0, empty);
  const GraspTick& last = executor.tick(t, empty(t, {}));
  EXPECT_EQ(last.phase, GraspPhase::kFailed);
  EXPECT_EQ(last.failure, GraspFailure::kNothingInside);
  EXPECT_DOUBLE_EQ(last.command.opening_current_mA, 0.0);
}

TEST(GraspExecutor, InrushCurrentIsNotContact) {
  GraspExecutor executor;
  ObjectTrace object;
  executor.grasp();
  // The motor draws its full current for the first 50 ms of the move, then runs free.
  (void)run(executor, 0.0, 0.3, [&](double t, const interfaces::GripperCommand& command) {
    interfaces::GripperState s = object(t, command);
    if (t < 0.05) s.opening_current_mA = command.opening_current_mA;
    return s;
  });
  EXPECT_EQ(executor.phase(), GraspPhase::kClosing);
}

TEST(GraspExecutor, StallWithoutCurrentRiseCountsAsContact) {
  GraspExecutor executor;
  executor.grasp();
  // The fingers stop at 0.8 rad but the current stays below LT (a soft object).
  const auto soft = [](double, const interfaces::GripperCommand&) { return at(0.8, 50.0); };
  (void)run(executor, 0.0, 0.55, soft);
  EXPECT_EQ(executor.phase(), GraspPhase::kClosing);  // three quiet 200 ms samples take 0.6 s
  (void)run(executor, 0.55, 0.1, soft);
  EXPECT_EQ(executor.phase(), GraspPhase::kPullIn);
}

TEST(GraspExecutor, NoDeflectionAfterPullInMeansNothingInside) {
  GraspExecutor executor;
  ObjectTrace rigid{.belt_free_mm = 10.0, .wrap_per_mm = 0.0};
  executor.grasp();
  const double t = run(executor, 0.0, 3.0, rigid);
  const GraspTick& last = executor.tick(t, rigid(t, {}));
  EXPECT_EQ(last.failure, GraspFailure::kNothingInside);
}

TEST(GraspExecutor, OverCurrentAlwaysLeadsToTheSafeState) {
  for (double when : {0.1, 1.2, 2.5}) {  // while closing, pulling in and holding
    GraspExecutor executor;
    ObjectTrace object;
    executor.grasp();
    double t = run(executor, 0.0, when, object);
    const GraspPhase before = executor.phase();
    interfaces::GripperState spike = object(t, {});
    spike.opening_current_mA = 1500.0;
    const GraspTick& tick = executor.tick(t, spike);
    EXPECT_EQ(tick.phase, GraspPhase::kFailed) << "from " << to_string(before);
    EXPECT_EQ(tick.failure, GraspFailure::kOverCurrent);
    EXPECT_EQ(tick.command.mode, interfaces::OpeningMode::kCurrent);
    EXPECT_DOUBLE_EQ(tick.command.opening_current_mA, 0.0);
    for (double v : tick.command.belt_velocity_mm_s) EXPECT_DOUBLE_EQ(v, 0.0);
    // It stays safe until someone asks to open.
    t = run(executor, t, 0.5, object);
    EXPECT_EQ(executor.phase(), GraspPhase::kFailed);
  }
}

TEST(GraspExecutor, SlipWhileHoldingIsReported) {
  GraspExecutor executor;
  ObjectTrace object;
  executor.grasp();
  const double t = run(executor, 0.0, 3.0, object);
  ASSERT_EQ(executor.phase(), GraspPhase::kHolding);
  const GraspTick& tick = executor.tick(t, at(1.56, 1200.0));
  EXPECT_EQ(tick.failure, GraspFailure::kSlipped);
}

TEST(GraspExecutor, ReleaseOpensAndReturnsToIdle) {
  GraspExecutor executor;
  ObjectTrace object;
  executor.grasp();
  double t = run(executor, 0.0, 3.0, object);
  ASSERT_EQ(executor.phase(), GraspPhase::kHolding);
  executor.release();
  double angle = object.angle;
  t = run(executor, t, 2.0, [&](double, const interfaces::GripperCommand& command) {
    if (command.mode == interfaces::OpeningMode::kPosition && command.opening_rad < angle) angle = std::max(0.0, angle - 0.002);
    return at(angle, 100.0);
  });
  EXPECT_EQ(executor.phase(), GraspPhase::kIdle);
}

TEST(GraspExecutor, OpensToAPreShapeAndReleasesFullyOpen) {
  // After a failed clutter grasp the hand opens only to its pre-shape (which passes the
  // neighbours); a release always opens fully.
  GraspExecutor executor;
  ObjectTrace object;
  executor.grasp();
  double t = run(executor, 0.0, 3.0, std::ref(object));  // by reference: the trace's angle is read below
  ASSERT_EQ(executor.phase(), GraspPhase::kHolding);
  double angle = object.angle;
  const auto opening = [&](double, const interfaces::GripperCommand& command) {
    if (command.mode == interfaces::OpeningMode::kPosition && command.opening_rad < angle) angle = std::max(command.opening_rad, angle - 0.002);
    return at(angle, 100.0);
  };
  executor.open(0.6);
  t = run(executor, t, 2.0, opening);
  EXPECT_EQ(executor.phase(), GraspPhase::kIdle);
  EXPECT_NEAR(angle, 0.6 + executor.config().open_rad, 0.003) << "stopped where the pre-shape is within open_rad";
  EXPECT_DOUBLE_EQ(open_command(executor.config(), 0.6).opening_rad, 0.6);

  executor.grasp();
  object.angle = angle;
  t = run(executor, t, 3.0, std::ref(object));
  ASSERT_EQ(executor.phase(), GraspPhase::kHolding);
  angle = object.angle;
  executor.release();
  t = run(executor, t, 3.0, opening);
  EXPECT_EQ(executor.phase(), GraspPhase::kIdle);
  EXPECT_LT(angle, executor.config().open_rad);
}

TEST(GraspExecutor, TimesOutWhenTheFingersNeverStop) {
  GraspExecutor executor;
  executor.grasp();
  double angle = 0.0;
  // The angle keeps creeping (a sensor fault): no stall, no contact, no end.
  (void)run(executor, 0.0, 5.0, [&](double, const interfaces::GripperCommand&) {
    angle += 0.0001;
    return at(std::fmod(angle, 1.0), 10.0);
  });
  EXPECT_EQ(executor.phase(), GraspPhase::kFailed);
}

TEST(GraspExecutor, NanStateFailsSafely) {
  GraspExecutor executor;
  executor.grasp();
  const GraspTick& tick = executor.tick(0.0, at(NAN));
  EXPECT_EQ(tick.failure, GraspFailure::kBadState);
  EXPECT_DOUBLE_EQ(tick.command.opening_current_mA, 0.0);
}

TEST(GraspExecutor, OpenFromFailedRecovers) {
  GraspExecutor executor;
  executor.grasp();
  (void)executor.tick(0.0, at(NAN));
  executor.open();
  (void)executor.tick(0.001, at(0.5));
  EXPECT_EQ(executor.phase(), GraspPhase::kOpening);
  (void)executor.tick(0.002, at(0.01));
  EXPECT_EQ(executor.phase(), GraspPhase::kIdle);
}

TEST(GraspExecutorConfig, WrittenConfigReadsBackExactly) {
  GraspExecutorConfig changed;
  changed.contact_threshold_mA = 240.5;
  changed.stall_samples = 5;
  changed.pull_in_current_mA = 650.0;
  changed.resume_closing_threshold_mA = 550.25;
  changed.wrapped_rad = 0.15;
  changed.opening_timeout_s = 2.5;
  const std::string text = write_config(changed);
  ASSERT_NE(text, write_config(GraspExecutorConfig{})) << "the changes must show";
  GraspExecutorConfig read;
  read_config(ConfigNode::parse(text, "written.yaml"), read);
  EXPECT_EQ(read.contact_threshold_mA, changed.contact_threshold_mA);
  EXPECT_EQ(read.stall_samples, changed.stall_samples);
  EXPECT_EQ(read.pull_in_current_mA, changed.pull_in_current_mA);
  EXPECT_EQ(read.resume_closing_threshold_mA, changed.resume_closing_threshold_mA);
  EXPECT_EQ(read.wrapped_rad, changed.wrapped_rad);
  EXPECT_EQ(read.opening_timeout_s, changed.opening_timeout_s);
  EXPECT_EQ(write_config(read), text) << "every other field too";
  EXPECT_NO_THROW(GraspExecutor{read});
}

std::string config_error(const std::string& yaml) {
  GraspExecutorConfig config;
  try {
    read_config(ConfigNode::parse(yaml, "gripper.yaml"), config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

TEST(GraspExecutorConfig, RejectionsNameFileAndKey) {
  // MT at or above UT: the threshold order LT < MT < UT is broken.
  const std::string order = config_error("stop_closing_threshold_mA: 1500\n");
  EXPECT_NE(order.find("gripper.yaml"), std::string::npos) << order;
  EXPECT_NE(order.find("stop_closing_threshold_mA (MT) < protect_threshold_mA (UT)"), std::string::npos) << order;

  const std::string resume = config_error("resume_closing_threshold_mA: 950\n");
  EXPECT_NE(resume.find("resume_closing_threshold_mA < stop_closing_threshold_mA"), std::string::npos) << resume;

  const std::string range = config_error("closing_timeout_s: 4\nstall_samples: 0\n");
  EXPECT_NE(range.find("gripper.yaml:2"), std::string::npos) << range;
  EXPECT_NE(range.find("'stall_samples'"), std::string::npos) << range;
}

}  // namespace
}  // namespace apple::gripper
