// The truck plant (docs/simulation.md, "Truck"): the CitiTruck's drive and lift controllers and the
// errors between its encoders and its real motion. Per physics step:
// 1. the drive ramps its state towards the command (nav::limit_command): that state is what the
//    encoders measure, and the drive wheel turns so that its encoder shows it;
// 2. the wheel's real motion differs: its rolling radius is off by wheel_radius_error, it slips
//    when accelerating hard, the steering encoder is off by steering_offset_rad, and the truck
//    understeers in turns, more with a load on the forks;
// 3. that real motion moves a target pose (exact arcs of the tricycle), and a servo on the planar
//    joints pulls the body onto it within the traction limits: blocked by a wall the truck stops,
//    its target held where it is, and the wheel spins on.
// The forks follow their command, ramped within the lift's speed and acceleration, through a stiff
// servo with integral action, so they hold their height under a load, which the lift reports like
// a pressure sensor would.

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "apple/nav/tricycle.hpp"
#include "world_internal.hpp"

namespace apple::sim {
namespace {

constexpr double kGravity_m_s2 = 9.81;

int joint_id(const mjModel* m, const char* name) {
  const int id = mj_name2id(m, mjOBJ_JOINT, name);
  if (id < 0) throw std::runtime_error(fmt::format("MuJoCo model: no joint named '{}'", name));
  return id;
}

double quantised(double value, double step) { return step > 0.0 ? step * std::round(value / step) : value; }

// One step of a set-point moving to `goal` within `max_rate` and `max_accel`: it ramps up, cruises,
// and brakes so as to stop on the goal. A lift that stopped dead at its target would jolt its load.
void ramp_towards(double goal, double max_rate, double max_accel, double dt, double& value, double& rate) {
  const double error = goal - value;
  const double stopping_rate = std::sqrt(2.0 * max_accel * std::abs(error));
  const double wanted = std::copysign(std::min(max_rate, stopping_rate), error);
  rate += std::clamp(wanted - rate, -max_accel * dt, max_accel * dt);
  const double step = rate * dt;
  if (step * error >= 0.0 && std::abs(step) >= std::abs(error)) {  // arrives within this step, at most 2 a dt fast
    value = goal;
    rate = 0.0;
    return;
  }
  value += step;
}

}  // namespace

void World::Impl::setup_truck() {
  const std::array<const char*, 3> base = {"truck_x", "truck_y", "truck_yaw"};
  for (std::size_t i = 0; i < base.size(); ++i) {
    const int joint = joint_id(m, base[i]);
    truck.base_qpos[i] = m->jnt_qposadr[joint];
    truck.base_dof[i] = m->jnt_dofadr[joint];
  }
  const int lift = joint_id(m, "truck_fork_lift");
  truck.lift_qpos = m->jnt_qposadr[lift];
  truck.lift_dof = m->jnt_dofadr[lift];
  truck.welds = {m->body_weldid[truck_body], m->body_weldid[m->jnt_bodyid[lift]]};
  truck.start = scenario.truck;
  truck.target = scenario.truck;

  const catalog::TruckGeometry& geometry = scenario.catalog.truck;
  truck.info.period_s = m->opt.timestep;
  truck.info.geometry = {.wheelbase_m = geometry.wheelbase_m, .drive_wheel_radius_m = 0.5 * geometry.drive_wheel_diameter_m};
  truck.info.forks = {.lowest_m = geometry.fork_lowest_z_m, .highest_m = geometry.fork_highest_z_m,
                      .speed_m_s = geometry.fork_lift_speed_m_s};
  truck.fork_command_m = geometry.fork_top_z_m;
  truck.fork_target_m = geometry.fork_top_z_m;
}

bool World::Impl::part_of_truck(int body) const {
  const int weld = m->body_weldid[body];
  return weld == truck.welds[0] || weld == truck.welds[1];
}

bool World::Impl::truck_moving() const {
  return truck.drive.speed_m_s != 0.0 || truck.command.speed_m_s != 0.0 || truck.fork_target_m != truck.fork_command_m;
}

void World::Impl::control_truck() {
  const TruckModelConfig& cfg = config.truck;
  const interfaces::TricycleGeometry& geometry = truck.info.geometry;
  const double dt = m->opt.timestep;

  // 1. The drive's ramps, and the wheel turning as its encoder is to show.
  const interfaces::DriveCommand before = truck.drive;
  truck.drive = nav::limit_command(truck.drive, truck.command, dt, geometry, truck.info.limits);
  const double acceleration_m_s2 = (truck.drive.speed_m_s - before.speed_m_s) / dt;
  const double wheel_rate_rad_s = truck.drive.speed_m_s / (std::cos(truck.drive.steering_rad) * geometry.drive_wheel_radius_m);
  truck.wheel_angle_rad += wheel_rate_rad_s * dt;

  // 2. How the wheel really moves the truck.
  const double slip = cfg.slip_per_m_s2 * std::max(0.0, std::abs(acceleration_m_s2) - cfg.slip_onset_m_s2);
  const bool speeding_up = acceleration_m_s2 * truck.drive.speed_m_s > 0.0;  // the wheel spins ahead; braking, it lags
  const double ground_speed_m_s = wheel_rate_rad_s * geometry.drive_wheel_radius_m * (1.0 + cfg.wheel_radius_error) *
                                  (speeding_up ? 1.0 - slip : 1.0 + slip);
  double steering_rad = truck.drive.steering_rad - cfg.steering_offset_rad;
  const double speed_m_s = ground_speed_m_s * std::cos(steering_rad);
  const double centripetal_m_s2 = speed_m_s * speed_m_s * std::abs(std::tan(steering_rad)) / geometry.wheelbase_m;
  const double understeer_rad = cfg.understeer_rad_per_m_s2 * (1.0 + cfg.understeer_per_load_kg * truck.load_kg) * centripetal_m_s2;
  steering_rad = std::copysign(std::max(0.0, std::abs(steering_rad) - understeer_rad), steering_rad);
  truck.target = nav::advance(truck.target, nav::arc_step(ground_speed_m_s * dt, steering_rad, geometry));

  // 3. The servo onto the planar joints, and the lift's. Accelerations through the mass matrix, as
  // for the arm, so the gains do not depend on the truck's mass or what it carries.
  const double speed_along_m_s = ground_speed_m_s * std::cos(steering_rad);
  const double turn_rate_rad_s = ground_speed_m_s * std::sin(steering_rad) / geometry.wheelbase_m;
  const std::array<double, 3> target = {truck.target.x_m, truck.target.y_m, truck.target.theta_rad};
  const std::array<double, 3> start = {truck.start.x_m, truck.start.y_m, truck.start.theta_rad};
  const std::array<double, 3> target_velocity = {speed_along_m_s * std::cos(truck.target.theta_rad),
                                                 speed_along_m_s * std::sin(truck.target.theta_rad), turn_rate_rad_s};
  const double wn = 2.0 * std::numbers::pi * cfg.servo_bandwidth_hz;
  std::fill(accel_nv.begin(), accel_nv.end(), 0.0);
  for (std::size_t i = 0; i < 3; ++i) {
    const double position = start[i] + d->qpos[truck.base_qpos[i]];
    accel_nv[static_cast<std::size_t>(truck.base_dof[i])] =
        wn * wn * (target[i] - position) + 2.0 * wn * (target_velocity[i] - d->qvel[truck.base_dof[i]]);
  }
  const interfaces::ForkRange& forks = truck.info.forks;
  const double lift_wn = 2.0 * std::numbers::pi * cfg.lift_bandwidth_hz;
  const double fork_rate_before_m_s = truck.fork_rate_m_s;
  ramp_towards(truck.fork_command_m, forks.speed_m_s, cfg.lift_accel_m_s2, dt, truck.fork_target_m, truck.fork_rate_m_s);
  const double fork_error_m = truck.fork_target_m - (scenario.catalog.truck.fork_top_z_m + d->qpos[truck.lift_qpos]);
  truck.lift_integral_m_s += fork_error_m * dt;
  // The set-point's acceleration fed forward, and a triple pole at -lift_wn: proportional 3 wn^2,
  // derivative 3 wn, integral wn^3.
  accel_nv[static_cast<std::size_t>(truck.lift_dof)] =
      (truck.fork_rate_m_s - fork_rate_before_m_s) / dt + 3.0 * lift_wn * lift_wn * fork_error_m +
      3.0 * lift_wn * (truck.fork_rate_m_s - d->qvel[truck.lift_dof]) + lift_wn * lift_wn * lift_wn * truck.lift_integral_m_s;
  mj_mulM(m, d, force_nv.data(), accel_nv.data());

  std::array<double, 3> force{};
  for (std::size_t i = 0; i < 3; ++i) {
    const int dof = truck.base_dof[i];
    force[i] = force_nv[static_cast<std::size_t>(dof)] + d->qfrc_bias[dof];
  }
  // Beyond the traction limits the three forces shrink together: clamped one by one, a turn's
  // torque was cut while the sideways force that goes with it (the centre of mass is 1.3 m ahead
  // of the axle) was not, and a truck turning sharply from standing slid sideways.
  const double planar_N = std::hypot(force[0], force[1]);
  const double scale = std::min({1.0, cfg.max_traction_force_N / std::max(planar_N, 1e-12),
                                 cfg.max_traction_torque_N_m / std::max(std::abs(force[2]), 1e-12)});
  const bool blocked = scale < 1.0;
  for (double& f : force) f *= scale;
  if (blocked) {  // the wheels slide: the target stays with the truck instead of running away
    truck.target = {start[0] + d->qpos[truck.base_qpos[0]], start[1] + d->qpos[truck.base_qpos[1]],
                    start[2] + d->qpos[truck.base_qpos[2]]};
  }
  for (std::size_t i = 0; i < 3; ++i) d->qfrc_applied[truck.base_dof[i]] = force[i];
  d->qfrc_applied[truck.lift_dof] = force_nv[static_cast<std::size_t>(truck.lift_dof)] + d->qfrc_bias[truck.lift_dof];
  // The load presses the forks down through the contacts (the last step's constraint force).
  truck.load_kg = std::max(0.0, -d->qfrc_constraint[truck.lift_dof]) / kGravity_m_s2;
}

// ---------------------------------------------------------------------------------------------
// Driver.

interfaces::TruckInfo SimTruckDriver::info() const { return world_.truck.info; }

interfaces::TruckStatus SimTruckDriver::command(const interfaces::DriveCommand& command) {
  if (!std::isfinite(command.speed_m_s) || !std::isfinite(command.steering_rad)) return interfaces::TruckStatus::kNotFinite;
  const interfaces::TricycleLimits& limits = world_.truck.info.limits;
  if (command.speed_m_s > limits.max_forward_speed_m_s || command.speed_m_s < -limits.max_reverse_speed_m_s) {
    return interfaces::TruckStatus::kSpeedLimit;
  }
  if (std::abs(command.steering_rad) > limits.max_steering_rad) return interfaces::TruckStatus::kSteeringLimit;
  world_.truck.command = command;
  return interfaces::TruckStatus::kOk;
}

interfaces::TruckStatus SimTruckDriver::command_forks(double height_m) {
  if (!std::isfinite(height_m)) return interfaces::TruckStatus::kNotFinite;
  const interfaces::ForkRange& forks = world_.truck.info.forks;
  if (height_m < forks.lowest_m || height_m > forks.highest_m) return interfaces::TruckStatus::kForkRange;
  world_.truck.fork_command_m = height_m;
  return interfaces::TruckStatus::kOk;
}

interfaces::TruckStatus SimTruckDriver::read(interfaces::TruckState& state) {
  const TruckPlant& truck = world_.truck;
  const TruckModelConfig& cfg = world_.config.truck;
  const double count_rad = cfg.wheel_encoder_counts_per_rev > 0.0 ? 2.0 * std::numbers::pi / cfg.wheel_encoder_counts_per_rev : 0.0;
  state.stamp_s = world_.d->time;
  state.drive_wheel_angle_rad = quantised(truck.wheel_angle_rad, count_rad);
  state.steering_rad = quantised(truck.drive.steering_rad, cfg.steering_encoder_step_rad);
  state.speed_m_s = truck.drive.speed_m_s;
  state.fork_height_m = world_.scenario.catalog.truck.fork_top_z_m + world_.d->qpos[truck.lift_qpos];
  state.fork_load_kg = truck.load_kg;
  return interfaces::TruckStatus::kOk;
}

}  // namespace apple::sim
