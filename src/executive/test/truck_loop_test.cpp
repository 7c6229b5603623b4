// TruckLoop on fake drivers: the skill ticked at the control period, the truck read at every
// driver period (the odometry follows it), the lidar asked at its rate, a fork frame given on the
// tick after the request only, driver faults reported with what failed, and nothing commanded
// after the skill ended.

#include "apple/executive/truck_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "apple/nav/ndt_map.hpp"
#include "apple/nav/truck_localizer.hpp"

namespace apple::executive {
namespace {

// A truck that drives straight at the commanded speed (no ramp), its stamp one period per step.
class FakeTruck final : public interfaces::TruckDriver {
 public:
  [[nodiscard]] interfaces::TruckInfo info() const override { return {.period_s = 0.002}; }
  interfaces::TruckStatus command(const interfaces::DriveCommand& command) override {
    if (!std::isfinite(command.speed_m_s)) return interfaces::TruckStatus::kNotFinite;
    ++commands;
    speed_m_s = command.speed_m_s;
    return interfaces::TruckStatus::kOk;
  }
  interfaces::TruckStatus command_forks(double height_m) override {
    fork_command_m = height_m;
    return interfaces::TruckStatus::kOk;
  }
  interfaces::TruckStatus read(interfaces::TruckState& state) override {
    ++reads;
    state = {.stamp_s = stamp_s, .drive_wheel_angle_rad = wheel_rad, .steering_rad = 0.0, .speed_m_s = speed_m_s, .fork_height_m = 0.1,
             .fork_load_kg = 0.0};
    return interfaces::TruckStatus::kOk;
  }
  void step() {
    stamp_s += info().period_s;
    wheel_rad += speed_m_s * info().period_s / info().geometry.drive_wheel_radius_m;
  }

  double stamp_s = 0.0, wheel_rad = 0.0, speed_m_s = 0.0, fork_command_m = -1.0;
  int reads = 0, commands = 0;
};

// Never has a scan: the localization runs on the odometry alone.
class FakeLidar final : public interfaces::Lidar {
 public:
  [[nodiscard]] interfaces::LidarInfo info() const override { return {.rate_hz = 10.0}; }
  interfaces::LidarStatus capture(interfaces::LidarScan&) override {
    ++captures;
    return interfaces::LidarStatus::kNotReady;
  }
  int captures = 0;
};

class FakeCamera final : public interfaces::DepthCamera {
 public:
  [[nodiscard]] interfaces::DepthCameraInfo info() const override { return {}; }
  interfaces::DepthCameraStatus capture(interfaces::DepthFrame& frame) override {
    ++captures;
    frame.stamp_s = static_cast<double>(captures);
    return interfaces::DepthCameraStatus::kOk;
  }
  int captures = 0;
};

// Drives at a fixed speed, asks for a fork frame on chosen ticks and records what it saw; ends
// after `ticks` ticks.
class ScriptedSkill final : public skills::TruckSkill {
 public:
  [[nodiscard]] const char* name() const override { return "scripted"; }
  [[nodiscard]] const skills::TruckSkillOutput& tick(const skills::TruckSkillInput& input) override {
    stamps.push_back(input.now_s);
    frames.push_back(input.fork_frame != nullptr);
    odometry_x.push_back(input.odometry.x_m);
    const int k = static_cast<int>(stamps.size()) - 1;
    out_.status = k >= ticks ? skills::SkillStatus::kSucceeded : skills::SkillStatus::kRunning;
    out_.drive = {speed_m_s, 0.0};
    out_.request_fork_frame = k == 3 || k == 10;
    out_.fork_height_m = k == 5 ? std::optional<double>(0.4) : std::nullopt;
    return out_;
  }
  [[nodiscard]] const char* phase_name() const override { return "scripted"; }
  [[nodiscard]] const std::string& event() const override { return event_; }

  int ticks = 100;
  double speed_m_s = 0.5;
  std::vector<double> stamps;
  std::vector<bool> frames;
  std::vector<double> odometry_x;

 private:
  skills::TruckSkillOutput out_;
  std::string event_;
};

struct Rig {
  FakeTruck truck;
  FakeLidar lidar;
  FakeCamera camera;
  nav::NdtMap map{nav::NdtMapConfig{}};
  nav::TruckLocalizer localizer{map, interfaces::TricycleGeometry{}, {}, 1};
  runtime::JobRunner jobs{runtime::JobMode::kDeterministic};
  TruckLoop loop{{.truck = truck, .lidar = lidar, .fork_camera = &camera}, localizer, jobs, [this] { truck.step(); }};
};

TEST(TruckLoop, TicksTheSkillAtTheControlPeriodAndReadsTheTruckEveryDriverPeriod) {
  Rig rig;
  ASSERT_EQ(rig.loop.start({1.0, 2.0, 0.0}, 0.0, 0.0), LoopStatus::kRunning);
  ScriptedSkill skill;
  EXPECT_EQ(rig.loop.run(skill, 10.0), LoopStatus::kSkillEnded);
  ASSERT_EQ(skill.stamps.size(), 101U);
  for (std::size_t k = 1; k < skill.stamps.size(); ++k) EXPECT_NEAR(skill.stamps[k] - skill.stamps[k - 1], 0.02, 1e-9) << "tick " << k;
  // 100 control periods of 10 driver periods each, and the start's read.
  EXPECT_EQ(rig.truck.reads, 1001);
  EXPECT_EQ(rig.truck.commands, 100) << "no command after the skill ended";
  // 2 s at 10 Hz: the lidar asked 20 times (never ready).
  EXPECT_EQ(rig.lidar.captures, 20);
  // The odometry followed the truck: 0.5 m/s for 2 s, from its own origin.
  EXPECT_NEAR(skill.odometry_x.back(), 1.0, 1e-6);
  EXPECT_NEAR(rig.loop.estimate().x_m, 2.0, 1e-6) << "the estimate: the start moved on by the odometry";
  EXPECT_EQ(rig.truck.fork_command_m, 0.4);
}

TEST(TruckLoop, GivesAForkFrameOnTheTickAfterTheRequestOnly) {
  Rig rig;
  ASSERT_EQ(rig.loop.start({}, 0.0, 0.0), LoopStatus::kRunning);
  ScriptedSkill skill;
  skill.ticks = 20;
  EXPECT_EQ(rig.loop.run(skill, 10.0), LoopStatus::kSkillEnded);
  for (std::size_t k = 0; k < skill.frames.size(); ++k) EXPECT_EQ(skill.frames[k], k == 4 || k == 11) << "tick " << k;
  EXPECT_EQ(rig.camera.captures, 2);
}

TEST(TruckLoop, ACommandTheDriverRejectsIsADriverFaultNamingIt) {
  Rig rig;
  ASSERT_EQ(rig.loop.start({}, 0.0, 0.0), LoopStatus::kRunning);
  ScriptedSkill skill;
  skill.speed_m_s = std::nan("");
  EXPECT_EQ(rig.loop.step(skill), LoopStatus::kDriverFault);
  EXPECT_NE(rig.loop.error().find("truck command"), std::string::npos) << rig.loop.error();
  EXPECT_NE(rig.loop.error().find("not_finite"), std::string::npos) << rig.loop.error();
}

TEST(TruckLoop, AControlPeriodShorterThanTheDriversIsRefused) {
  FakeTruck truck;
  FakeLidar lidar;
  nav::NdtMap map{nav::NdtMapConfig{}};
  nav::TruckLocalizer localizer{map, interfaces::TricycleGeometry{}, {}, 1};
  runtime::JobRunner jobs{runtime::JobMode::kDeterministic};
  EXPECT_THROW(TruckLoop({.truck = truck, .lidar = lidar}, localizer, jobs, [] {}, {.control_period_s = 0.001}), std::invalid_argument);
}

TEST(TruckLoop, AFrameAskedForWithoutAForkCameraIsADriverFault) {
  FakeTruck truck;
  FakeLidar lidar;
  nav::NdtMap map{nav::NdtMapConfig{}};
  nav::TruckLocalizer localizer{map, interfaces::TricycleGeometry{}, {}, 1};
  runtime::JobRunner jobs{runtime::JobMode::kDeterministic};
  TruckLoop loop({.truck = truck, .lidar = lidar}, localizer, jobs, [&truck] { truck.step(); });
  ASSERT_EQ(loop.start({}, 0.0, 0.0), LoopStatus::kRunning);
  ScriptedSkill skill;
  LoopStatus status = LoopStatus::kRunning;
  for (int k = 0; k < 6 && status == LoopStatus::kRunning; ++k) status = loop.step(skill);
  EXPECT_EQ(status, LoopStatus::kDriverFault);
  EXPECT_NE(loop.error().find("no fork camera"), std::string::npos) << loop.error();
}

}  // namespace
}  // namespace apple::executive
