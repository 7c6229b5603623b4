#include "apple/nav/mpc_tracker.hpp"

#include <fmt/core.h>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include "apple/hqp/solver.hpp"
#include "apple/hqp/stack.hpp"

namespace apple::nav {
namespace {

constexpr int kStates = 5;  // (e_s, e_y, e_theta, phi, v)
constexpr int kInputs = 2;  // (a, omega)
using State = Eigen::Matrix<double, kStates, 1>;
using StateMatrix = Eigen::Matrix<double, kStates, kStates>;

void validate(const MpcConfig& c) {
  auto require = [](bool ok, const char* field, double value, const char* wanted) {
    if (!ok) throw std::invalid_argument(fmt::format("MpcConfig.{} = {}: must be {}", field, value, wanted));
  };
  require(c.steps >= 2 && c.steps <= 100, "steps", c.steps, "in [2, 100]");
  require(std::isfinite(c.step_s) && c.step_s > 0.0, "step_s", c.step_s, "> 0");
  for (const auto& [name, value] : {std::pair{"lateral_scale_m", c.lateral_scale_m}, {"heading_scale_rad", c.heading_scale_rad},
                                    {"along_scale_m", c.along_scale_m}, {"speed_scale_m_s", c.speed_scale_m_s},
                                    {"acceleration_scale_m_s2", c.acceleration_scale_m_s2},
                                    {"steering_rate_scale_rad_s", c.steering_rate_scale_rad_s}, {"max_steering_rad", c.max_steering_rad},
                                    {"speed_margin_m_s", c.speed_margin_m_s}, {"off_path_m", c.off_path_m}, {"goal_tolerance_m", c.goal_tolerance_m},
                                    {"cusp_tolerance_m", c.cusp_tolerance_m}, {"stopped_m_s", c.stopped_m_s},
                                    {"steer_in_place_tolerance_rad", c.steer_in_place_tolerance_rad}}) {
    require(std::isfinite(value) && value > 0.0, name, value, "> 0");
  }
}

bool finite(const Pose2& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad); }

}  // namespace

const char* to_string(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTracking: return "tracking";
    case TrackStatus::kArrived: return "arrived";
    case TrackStatus::kEndMissed: return "end missed";
    case TrackStatus::kOffPath: return "off path";
    case TrackStatus::kNoPath: return "no path";
    case TrackStatus::kNotFinite: return "not finite";
    case TrackStatus::kSolverFailed: return "solver failed";
  }
  return "unknown";
}

struct MpcTracker::Impl {
  Impl(const interfaces::TricycleGeometry& g, const interfaces::TricycleLimits& l, const MpcConfig& c)
      : geometry(g), limits(l), config(c), workspace(kInputs * c.steps, 6 * c.steps, 2),
        gamma(static_cast<std::size_t>(c.steps + 1), Eigen::MatrixXd::Zero(kStates, kInputs * c.steps)),
        free(static_cast<std::size_t>(c.steps + 1), State::Zero()),
        reference(static_cast<std::size_t>(c.steps + 1)) {
    const int n = kInputs * c.steps;
    stack.n = n;
    stack.levels.resize(2);
    // Level 0, the limits: steering angle and speed at every predicted step (general rows), the
    // inputs' bounds (bound rows).
    hqp::Level& hard = stack.levels[0];
    hard.A = Eigen::MatrixXd::Zero(2 * c.steps, n);
    hard.lb = Eigen::VectorXd::Zero(2 * c.steps);
    hard.ub = Eigen::VectorXd::Zero(2 * c.steps);
    hard.bound_variable = Eigen::VectorXi(n);
    hard.bound_lb = Eigen::VectorXd(n);
    hard.bound_ub = Eigen::VectorXd(n);
    for (int k = 0; k < c.steps; ++k) {
      hard.bound_variable[kInputs * k] = kInputs * k;
      hard.bound_lb[kInputs * k] = -l.max_acceleration_m_s2;
      hard.bound_ub[kInputs * k] = l.max_acceleration_m_s2;
      hard.bound_variable[kInputs * k + 1] = kInputs * k + 1;
      hard.bound_lb[kInputs * k + 1] = -l.max_steering_rate_rad_s;
      hard.bound_ub[kInputs * k + 1] = l.max_steering_rate_rad_s;
    }
    // Level 1, the objective: four errors per predicted step, two input deviations per step.
    hqp::Level& track = stack.levels[1];
    track.A = Eigen::MatrixXd::Zero(6 * c.steps, n);
    track.lb = Eigen::VectorXd::Zero(6 * c.steps);
    track.ub = Eigen::VectorXd::Zero(6 * c.steps);
    track.bound_variable = Eigen::VectorXi(0);
    track.bound_lb = Eigen::VectorXd(0);
    track.bound_ub = Eigen::VectorXd(0);
    stack.x_ref = Eigen::VectorXd::Zero(n);
  }

  interfaces::TricycleGeometry geometry;
  interfaces::TricycleLimits limits;
  MpcConfig config;
  std::optional<TimedPath> path;
  int segment = 0;
  double progress_m = 0.0;
  int steered_segment = -1;  // the last segment whose start was steered to standing
  std::optional<Pose2> segment_entry;  // where the truck stood when the current segment began
  hqp::Stack stack;
  hqp::HqpWorkspace workspace;
  std::vector<Eigen::MatrixXd> gamma;  // (N + 1) of (5 x 2N): the states' sensitivity to the inputs
  std::vector<State> free;             // (N + 1) the states with all inputs zero
  std::vector<ReferenceState> reference;

  // The arc length of the point of the current segment nearest to the pose, within 2 m of the
  // progress so far (a path that passes itself is followed in order).
  [[nodiscard]] double project(const Pose2& pose) const {
    return path->offset_of(pose, progress_m, 2.0, &path->segments()[static_cast<std::size_t>(segment)]).s_m;
  }

  TrackCommand stop(TrackStatus status, const interfaces::DriveCommand& measured) const {
    TrackCommand out;
    out.status = status;
    out.drive = {.speed_m_s = 0.0, .steering_rad = std::isfinite(measured.steering_rad) ? measured.steering_rad : 0.0};
    out.progress_m = progress_m;
    out.segment = segment;
    return out;
  }
};

MpcTracker::MpcTracker(const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits, const MpcConfig& config) {
  validate(config);
  validate(config.profile);
  impl_ = std::make_unique<Impl>(geometry, limits, config);
}

MpcTracker::~MpcTracker() = default;
MpcTracker::MpcTracker(MpcTracker&&) noexcept = default;
MpcTracker& MpcTracker::operator=(MpcTracker&&) noexcept = default;

void MpcTracker::set_path(std::span<const PathPoint> path) {
  impl_->path.emplace(path, impl_->geometry, impl_->limits, impl_->config.profile);
  impl_->segment = 0;
  impl_->progress_m = 0.0;
  impl_->steered_segment = -1;
  impl_->segment_entry.reset();
  impl_->workspace.reset_warm_start();
}

const hqp::Stack& MpcTracker::stack() const { return impl_->stack; }

const TimedPath& MpcTracker::path() const {
  static const TimedPath empty;
  return impl_->path ? *impl_->path : empty;
}

TrackCommand MpcTracker::command(const Pose2& pose, const interfaces::DriveCommand& measured, double period_s) {
  Impl& m = *impl_;
  if (!m.path) return m.stop(TrackStatus::kNoPath, measured);
  if (!finite(pose) || !std::isfinite(measured.speed_m_s) || !std::isfinite(measured.steering_rad) || !(period_s > 0.0)) {
    return m.stop(TrackStatus::kNotFinite, measured);
  }
  const MpcConfig& c = m.config;
  const TimedPath& path = *m.path;
  const std::vector<TimedPoint>& pts = path.points();

  // Progress, and the next segment once the cusp is reached and the truck stands.
  m.progress_m = std::max(m.progress_m, m.project(pose));
  const auto last_segment = static_cast<int>(path.segments().size()) - 1;
  while (m.segment < last_segment) {
    const TimedPath::Segment& seg = path.segments()[static_cast<std::size_t>(m.segment)];
    const double to_cusp = pts[static_cast<std::size_t>(seg.last)].s_m - m.progress_m;
    if (to_cusp > c.cusp_tolerance_m || std::abs(measured.speed_m_s) > c.stopped_m_s) break;
    ++m.segment;
    m.segment_entry.reset();
    m.progress_m = pts[static_cast<std::size_t>(seg.last)].s_m;
    m.progress_m = std::max(m.progress_m, m.project(pose));
  }
  if (!m.segment_entry) m.segment_entry = pose;
  const TimedPath::Segment& seg = path.segments()[static_cast<std::size_t>(m.segment)];
  const double direction = seg.reverse ? -1.0 : 1.0;
  // At the segment's first point, standing: steer to the segment's first steering angle first,
  // once per segment (re-engaged, it would fight the tracker's own corrections while it creeps
  // off the start). "At the first point" is where the truck stood when the segment began, not
  // the progress: a path that turns back past its start (a short forward piece, then reverse)
  // projects the standing truck some way into the segment, and a localization update of a
  // millimetre then ended the steering there and the truck backed off on a straight wheel.
  const TimedPoint& entry = pts[static_cast<std::size_t>(seg.first + 1)];
  if (m.steered_segment < m.segment && std::abs(measured.steering_rad - entry.point.steering_rad) <= c.steer_in_place_tolerance_rad) {
    m.steered_segment = m.segment;
  }
  const double from_entry_m = std::hypot(pose.x_m - m.segment_entry->x_m, pose.y_m - m.segment_entry->y_m);
  if (m.steered_segment < m.segment && from_entry_m <= c.cusp_tolerance_m) {
    TrackCommand steer = m.stop(TrackStatus::kTracking, measured);
    steer.drive.steering_rad = entry.point.steering_rad;
    steer.steering_in_place = true;
    return steer;
  }
  // The horizon's reference: from the progress's time, held at the segment's end (a cusp or the goal).
  const double t0 = path.time_at(m.progress_m);
  const double t_end = pts[static_cast<std::size_t>(seg.last)].t_s;
  for (int k = 0; k <= c.steps; ++k) {
    const double t = t0 + k * c.step_s;
    ReferenceState r = path.at_time(std::min(t, t_end));
    if (t >= t_end) {
      r.speed_m_s = 0.0;
      r.acceleration_m_s2 = 0.0;
      r.steering_rate_rad_s = 0.0;
    }
    m.reference[static_cast<std::size_t>(k)] = r;
  }

  // The errors now, in the frame of the reference pose.
  const ReferenceState& r0 = m.reference.front();
  const double cr = std::cos(r0.pose.theta_rad);
  const double sr = std::sin(r0.pose.theta_rad);
  const double dx = pose.x_m - r0.pose.x_m;
  const double dy = pose.y_m - r0.pose.y_m;
  TrackCommand out;
  out.progress_m = m.progress_m;
  out.segment = m.segment;
  out.along_error_m = direction * (cr * dx + sr * dy);
  out.lateral_error_m = -sr * dx + cr * dy;
  out.heading_error_rad = wrap_angle(pose.theta_rad - r0.pose.theta_rad);
  // A stop that still reports where the truck is.
  auto stop_here = [&](TrackStatus status) {
    out.status = status;
    out.drive = m.stop(status, measured).drive;
    return out;
  };
  if (std::abs(out.lateral_error_m) > c.off_path_m) return stop_here(TrackStatus::kOffPath);
  const double to_goal = std::hypot(pose.x_m - pts.back().point.pose.x_m, pose.y_m - pts.back().point.pose.y_m);
  if (m.segment == last_segment && path.length_m() - m.progress_m <= c.goal_tolerance_m && std::abs(measured.speed_m_s) <= c.stopped_m_s) {
    // At the end and standing: there, or beside it (the reference is held at the end, so the
    // truck would wait for ever).
    return stop_here(to_goal <= c.goal_tolerance_m ? TrackStatus::kArrived : TrackStatus::kEndMissed);
  }

  // The condensed prediction z_k = gamma_k u + free_k. The motion is linearised about a nominal
  // the truck can follow: the measured steering angle and speed moving towards the reference's
  // at the steering rate and acceleration limits (about the reference itself, a truck that
  // still has to steer at a cusp would be predicted to turn as soon as it rolls):
  //   e_s' = d (v - v_r),  e_y' = vn e_theta,  phi' = omega,  v' = a,
  //   e_theta' = (v tan(phin) + vn (1 + tan^2 phin) (phi - phin) - v_r tan(phi_r)) / L.
  const double dt = c.step_s;
  const double L = m.geometry.wheelbase_m;
  State z0;
  z0 << out.along_error_m, out.lateral_error_m, out.heading_error_rad, measured.steering_rad, measured.speed_m_s;
  m.gamma[0].setZero();
  m.free[0] = z0;
  for (int k = 0; k < c.steps; ++k) {
    const ReferenceState& r = m.reference[static_cast<std::size_t>(k)];
    const double steer_reach = m.limits.max_steering_rate_rad_s * k * dt;
    const double speed_reach = m.limits.max_acceleration_m_s2 * k * dt;
    const double phi_n = measured.steering_rad + std::clamp(r.steering_rad - measured.steering_rad, -steer_reach, steer_reach);
    const double v_n = measured.speed_m_s + std::clamp(r.speed_m_s - measured.speed_m_s, -speed_reach, speed_reach);
    const double tan_n = std::tan(phi_n);
    const double b1 = v_n * (1.0 + tan_n * tan_n) / L;
    const double b2 = tan_n / L;
    StateMatrix A = StateMatrix::Identity();
    A(0, 4) = dt * direction;
    A(1, 2) = dt * v_n;
    A(2, 3) = dt * b1;
    A(2, 4) = dt * b2;
    State offset;
    offset << -dt * direction * r.speed_m_s, 0.0, -dt * (b1 * phi_n + r.speed_m_s * std::tan(r.steering_rad) / L), 0.0, 0.0;
    m.gamma[static_cast<std::size_t>(k + 1)].noalias() = A * m.gamma[static_cast<std::size_t>(k)];
    m.gamma[static_cast<std::size_t>(k + 1)](4, kInputs * k) += dt;      // v' = a
    m.gamma[static_cast<std::size_t>(k + 1)](3, kInputs * k + 1) += dt;  // phi' = omega
    m.free[static_cast<std::size_t>(k + 1)] = A * m.free[static_cast<std::size_t>(k)] + offset;
  }

  // The stack's rows, written in place.
  hqp::Level& hard = m.stack.levels[0];
  hqp::Level& track = m.stack.levels[1];
  const double v_min = -m.limits.max_reverse_speed_m_s;
  const double v_max = m.limits.max_forward_speed_m_s;
  const double along_speed = direction * measured.speed_m_s;  // positive when moving the segment's way
  for (int k = 1; k <= c.steps; ++k) {
    const Eigen::MatrixXd& g = m.gamma[static_cast<std::size_t>(k)];
    const State& f = m.free[static_cast<std::size_t>(k)];
    const ReferenceState& r = m.reference[static_cast<std::size_t>(k)];
    const int row = 2 * (k - 1);
    hard.A.row(row) = g.row(3);
    hard.lb[row] = -c.max_steering_rad - f[3];
    hard.ub[row] = c.max_steering_rad - f[3];
    // The speed within the profile's plus the margin, in the segment's direction; where the truck
    // is faster, what braking at the limit reaches by then.
    const double braked = m.limits.max_acceleration_m_s2 * k * dt;
    const double fastest = std::max(std::abs(r.speed_m_s) + c.speed_margin_m_s, along_speed - braked);
    const double against = std::max(c.speed_margin_m_s, -along_speed - braked);
    const double lowest = std::max(v_min, direction > 0.0 ? -against : -fastest);
    const double highest = std::min(v_max, direction > 0.0 ? fastest : against);
    hard.A.row(row + 1) = g.row(4);
    hard.lb[row + 1] = lowest - f[4];
    hard.ub[row + 1] = highest - f[4];
    // Errors against what is tolerable: e_y, e_theta, e_s, v - v_r (each row: a z = -f / scale).
    const int t = 4 * (k - 1);
    const double scales[4] = {c.lateral_scale_m, c.heading_scale_rad, c.along_scale_m, c.speed_scale_m_s};
    const int states[4] = {1, 2, 0, 4};
    const double targets[4] = {0.0, 0.0, 0.0, r.speed_m_s};
    for (int q = 0; q < 4; ++q) {
      track.A.row(t + q) = g.row(states[q]) / scales[q];
      track.lb[t + q] = track.ub[t + q] = (targets[q] - f[states[q]]) / scales[q];
    }
  }
  const int input_rows = 4 * c.steps;
  for (int k = 0; k < c.steps; ++k) {
    const ReferenceState& r = m.reference[static_cast<std::size_t>(k)];
    const double reference_inputs[2] = {r.acceleration_m_s2, r.steering_rate_rad_s};
    const double scales[2] = {c.acceleration_scale_m_s2, c.steering_rate_scale_rad_s};
    for (int q = 0; q < 2; ++q) {
      const int row = input_rows + kInputs * k + q;
      track.A(row, kInputs * k + q) = 1.0 / scales[q];
      track.lb[row] = track.ub[row] = reference_inputs[q] / scales[q];
      m.stack.x_ref[kInputs * k + q] = std::clamp(reference_inputs[q], hard.bound_lb[kInputs * k + q], hard.bound_ub[kInputs * k + q]);
    }
  }

  const auto began = std::chrono::steady_clock::now();
  const hqp::HqpResult& result = hqp::solve(m.stack, m.workspace, {.warm_start = c.warm_start});
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  out.solver_iterations = result.iterations;
  if (result.status != hqp::HqpStatus::kSolved) return stop_here(TrackStatus::kSolverFailed);
  const double a0 = result.x[0];
  const double omega0 = result.x[1];
  out.status = TrackStatus::kTracking;
  out.drive.speed_m_s = std::clamp(measured.speed_m_s + a0 * period_s, v_min, v_max);
  out.drive.steering_rad = std::clamp(measured.steering_rad + omega0 * period_s, -m.limits.max_steering_rad, m.limits.max_steering_rad);
  return out;
}

}  // namespace apple::nav
