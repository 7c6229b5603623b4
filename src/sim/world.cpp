#include "apple/sim/world.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "apple/sim/warehouse.hpp"
#include "world_internal.hpp"

namespace apple::sim {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open file", path.string()));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void add_vfs_file(mjVFS& vfs, const std::string& name, const std::string& text) {
  if (mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(text.size())) != 0) {
    throw std::runtime_error(fmt::format("MuJoCo VFS: cannot add '{}'", name));
  }
  const int index = mj_findFileVFS(&vfs, name.c_str());
  std::memcpy(vfs.filedata[index], text.data(), text.size());
}

int require_id(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(fmt::format("MuJoCo model: no {} named '{}'", mju_type2Str(type), name));
  return id;
}

constexpr std::array<const char*, kArmDof> kArmJoints = {"iiwa_joint_1", "iiwa_joint_2", "iiwa_joint_3", "iiwa_joint_4",
                                                  "iiwa_joint_5", "iiwa_joint_6", "iiwa_joint_7"};
constexpr std::array<const char*, interfaces::kBeltCount> kPads = {"vf2_pad_left_proximal", "vf2_pad_left_distal",
                                                                "vf2_pad_right_proximal", "vf2_pad_right_distal"};

bool finite(const JointVector& v) { return v.allFinite(); }

// Velocity of the point p_world fixed on `body` (MuJoCo's cvel is [ω; v] at the subtree centre of
// mass of the body's root).
Eigen::Vector3d point_velocity(const mjModel* m, const mjData* d, int body, const Eigen::Vector3d& p_world) {
  const mjtNum* cvel = d->cvel + 6 * body;
  const mjtNum* c = d->subtree_com + 3 * m->body_rootid[body];
  const Eigen::Vector3d w(cvel[0], cvel[1], cvel[2]);
  const Eigen::Vector3d v(cvel[3], cvel[4], cvel[5]);
  return v + w.cross(p_world - Eigen::Vector3d(c[0], c[1], c[2]));
}

void add_wrench(const mjData* d, mjtNum* xfrc, int body, const Eigen::Vector3d& f, const Eigen::Vector3d& p_world) {
  const mjtNum* com = d->xipos + 3 * body;
  const Eigen::Vector3d torque = (p_world - Eigen::Vector3d(com[0], com[1], com[2])).cross(f);
  for (int i = 0; i < 3; ++i) {
    xfrc[6 * body + i] += f[i];
    xfrc[6 * body + 3 + i] += torque[i];
  }
}

}  // namespace

Eigen::Isometry3d pose_from(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = mat[3 * r + c];
    T.translation()[r] = pos[r];
  }
  return T;
}

void PoseHistory::push(double time_s, const Eigen::Isometry3d& T_world_base) {
  times_[next_] = time_s;
  poses_[next_] = T_world_base;
  next_ = (next_ + 1) % times_.size();
  size_ = std::min(size_ + 1, times_.size());
}

Eigen::Isometry3d PoseHistory::at(double time_s) const {
  assert(size_ > 0);
  const std::size_t n = times_.size();
  std::size_t newer = (next_ + n - 1) % n;  // walk back from the newest record
  for (std::size_t k = 1; k < size_; ++k) {
    const std::size_t older = (newer + n - 1) % n;
    if (times_[older] <= time_s) {
      const double u = std::clamp((time_s - times_[older]) / (times_[newer] - times_[older]), 0.0, 1.0);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = (1.0 - u) * poses_[older].translation() + u * poses_[newer].translation();
      T.linear() = Eigen::Quaterniond(poses_[older].linear()).slerp(u, Eigen::Quaterniond(poses_[newer].linear())).toRotationMatrix();
      return T;
    }
    newer = older;
  }
  return poses_[newer];
}

Eigen::Isometry3d World::Impl::T_world_base() const {
  return pose_from(d->xpos + 3 * truck_body, d->xmat + 9 * truck_body);
}
Eigen::Isometry3d World::Impl::T_world_site(int site) const {
  return pose_from(d->site_xpos + 3 * site, d->site_xmat + 9 * site);
}
OffscreenRenderer& World::Impl::ensure_renderer() {
  if (!renderer) renderer = std::make_unique<OffscreenRenderer>(m);
  return *renderer;
}

World::World(const Scenario& scenario, const WorldConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.scenario = scenario;
  w.config = config;
  w.mjcf = scene_mjcf(scenario);
  w.rng.reseed(scenario.seed);

  mjVFS vfs;
  mj_defaultVFS(&vfs);
  add_vfs_file(vfs, "apple_iiwa14_vf2.xml", read_text(scenario.mjcf_body));
  add_vfs_file(vfs, "apple_iiwa14_vf2_actuation.xml", read_text(scenario.mjcf_actuation));
  add_vfs_file(vfs, "scene.xml", w.mjcf);
  std::array<char, 1024> error{};
  w.m = mj_loadXML("scene.xml", &vfs, error.data(), static_cast<int>(error.size()));
  mj_deleteVFS(&vfs);
  if (w.m == nullptr) throw std::runtime_error(fmt::format("MuJoCo cannot compile the scenario '{}': {}", scenario.name, error.data()));
  w.d = mj_makeData(w.m);

  const robot::Model robot_model = robot::Model::from_urdf_file(scenario.urdf);
  w.lower = robot_model.lower_limits();
  w.upper = robot_model.upper_limits();
  w.velocity_limit = robot_model.velocity_limits();
  for (int j = 0; j < kArmDof; ++j) {
    const int joint = require_id(w.m, mjOBJ_JOINT, kArmJoints[static_cast<std::size_t>(j)]);
    w.arm_qpos[static_cast<std::size_t>(j)] = w.m->jnt_qposadr[joint];
    w.arm_dof[static_cast<std::size_t>(j)] = w.m->jnt_dofadr[joint];
    w.arm_actuator[static_cast<std::size_t>(j)] = require_id(w.m, mjOBJ_ACTUATOR, kArmJoints[static_cast<std::size_t>(j)]);
  }
  const std::array<const char*, 2> proximal = {"vf2_left_proximal", "vf2_right_proximal"};
  const std::array<const char*, 2> distal = {"vf2_left_distal", "vf2_right_distal"};
  for (std::size_t i = 0; i < 2; ++i) {
    const int p = require_id(w.m, mjOBJ_JOINT, proximal[i]);
    w.proximal_qpos[i] = w.m->jnt_qposadr[p];
    w.proximal_dof[i] = w.m->jnt_dofadr[p];
    w.distal_qpos[i] = w.m->jnt_qposadr[require_id(w.m, mjOBJ_JOINT, distal[i])];
  }
  w.closing_tendon = require_id(w.m, mjOBJ_TENDON, "vf2_closing");
  w.closing_actuator = require_id(w.m, mjOBJ_ACTUATOR, "vf2_closing");
  for (std::size_t b = 0; b < interfaces::kBeltCount; ++b) {
    w.pad_geom[b] = require_id(w.m, mjOBJ_GEOM, kPads[b]);
    w.pad_body[b] = w.m->geom_bodyid[w.pad_geom[b]];
    w.bristle_m[b].setZero();
  }
  w.truck_body = require_id(w.m, mjOBJ_BODY, "truck_base");
  w.palm_camera_site = require_id(w.m, mjOBJ_SITE, "palm_camera");
  w.palm_camera_cam = require_id(w.m, mjOBJ_CAMERA, "palm_camera");
  w.fork_camera_site = require_id(w.m, mjOBJ_SITE, "fork_camera");
  w.fork_camera_cam = require_id(w.m, mjOBJ_CAMERA, "fork_camera");
  w.scene_cam = require_id(w.m, mjOBJ_CAMERA, "scene");
  w.overview_cam = require_id(w.m, mjOBJ_CAMERA, "overview");
  w.lidar_site = require_id(w.m, mjOBJ_SITE, "lidar");
  w.setup_truck();
  for (const PersonSpec& person : scenario.people) {
    w.person_mocap.push_back(w.m->body_mocapid[require_id(w.m, mjOBJ_BODY, person.name.c_str())]);
  }

  for (int j = 0; j < kArmDof; ++j) {
    w.d->qpos[w.arm_qpos[static_cast<std::size_t>(j)]] = scenario.initial_q[j];
  }
  for (std::size_t i = 0; i < 2; ++i) w.d->qpos[w.proximal_qpos[i]] = scenario.initial_opening_rad;
  w.q_ref = scenario.initial_q;
  w.qd_ref = JointVector::Zero(kArmDof);
  w.arm_command.mode = interfaces::ArmCommandMode::kPosition;
  w.arm_command.q = scenario.initial_q;
  w.arm_command.qd = JointVector::Zero(kArmDof);
  w.gripper_command.mode = interfaces::OpeningMode::kPosition;
  w.gripper_command.opening_rad = scenario.initial_opening_rad;
  w.gripper_command.opening_current_mA = 300.0;
  w.base_history = PoseHistory(static_cast<std::size_t>(std::ceil(0.12 / scenario.timestep_s)) + 2);
  w.accel_nv.assign(static_cast<std::size_t>(w.m->nv), 0.0);
  w.force_nv.assign(static_cast<std::size_t>(w.m->nv), 0.0);
  mj_forward(w.m, w.d);
  if (scenario.sleep) w.setup_sleep();
}

World::~World() {
  if (impl_) {
    impl_->palm_camera.reset();
    impl_->fork_camera.reset();
    impl_->renderer.reset();
    mj_deleteData(impl_->d);
    mj_deleteModel(impl_->m);
  }
}

void World::step() {
  Impl& w = *impl_;
  w.move_people();
  mj_step1(w.m, w.d);  // positions and velocities: mass matrix, bias forces, contacts of this state
  w.base_history.push(w.d->time, w.T_world_base());
  w.control_arm();
  w.control_gripper();
  w.control_truck();
  mj_step2(w.m, w.d);
  w.update_pad_contacts();
  w.update_sleep();
}

void World::step_for(double seconds) {
  const auto steps = static_cast<long>(std::llround(seconds / impl_->m->opt.timestep));
  for (long i = 0; i < steps; ++i) step();
}

double World::time_s() const { return impl_->d->time; }
double World::timestep_s() const { return impl_->m->opt.timestep; }
interfaces::ArmDriver& World::arm() { return impl_->arm_driver; }
interfaces::GripperDriver& World::gripper() { return impl_->gripper_driver; }
interfaces::TruckDriver& World::truck() { return impl_->truck_driver; }
interfaces::DepthCamera& World::palm_camera() {
  if (!impl_->palm_camera) impl_->palm_camera = std::make_unique<SimDepthCamera>(*impl_, impl_->palm_camera_cam, impl_->palm_camera_site);
  return *impl_->palm_camera;
}
interfaces::DepthCamera& World::fork_camera() {
  if (!impl_->fork_camera) impl_->fork_camera = std::make_unique<SimDepthCamera>(*impl_, impl_->fork_camera_cam, impl_->fork_camera_site);
  return *impl_->fork_camera;
}
interfaces::Lidar& World::lidar() {
  if (!impl_->lidar) impl_->lidar = std::make_unique<SimLidar>(*impl_);
  return *impl_->lidar;
}

std::vector<unsigned char> World::render_scene_rgb(int width, int height, View view) {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(3 * width * height));
  const int camera = view == View::kTruck ? impl_->scene_cam : impl_->overview_cam;
  impl_->ensure_renderer().render(impl_->m, impl_->d, camera, width, height, {}, rgb);
  return rgb;
}

int World::body_id(std::string_view name) const {
  const int id = mj_name2id(impl_->m, mjOBJ_BODY, std::string(name).c_str());
  if (id < 0) throw std::invalid_argument(fmt::format("sim::World: no body named '{}'", name));
  return id;
}
Eigen::Isometry3d World::T_world_body(std::string_view name) const {
  const int id = body_id(name);
  return pose_from(impl_->d->xpos + 3 * id, impl_->d->xmat + 9 * id);
}
Eigen::Isometry3d World::T_world_site(std::string_view name) const {
  const int id = mj_name2id(impl_->m, mjOBJ_SITE, std::string(name).c_str());
  if (id < 0) throw std::invalid_argument(fmt::format("sim::World: no site named '{}'", name));
  return impl_->T_world_site(id);
}
Eigen::Isometry3d World::T_world_base() const { return impl_->T_world_base(); }

void World::set_free_body_pose(std::string_view name, const Eigen::Isometry3d& T_world_body) {
  const mjModel* m = impl_->m;
  mjData* d = impl_->d;
  const int id = body_id(name);
  const int joint = m->body_jntadr[id];
  if (m->body_jntnum[id] != 1 || m->jnt_type[joint] != mjJNT_FREE) {
    throw std::invalid_argument(fmt::format("sim::World: body '{}' is not a free body", name));
  }
  if (!impl_->sleeper_of_body.empty() && impl_->sleeper_of_body[static_cast<std::size_t>(id)] >= 0) {
    Sleeper& s = impl_->sleepers[static_cast<std::size_t>(impl_->sleeper_of_body[static_cast<std::size_t>(id)])];
    impl_->wake(s);
    s.moved = true;
  }
  mjtNum* qpos = d->qpos + m->jnt_qposadr[joint];
  const Eigen::Quaterniond q(T_world_body.linear());
  for (int i = 0; i < 3; ++i) qpos[i] = T_world_body.translation()[i];
  qpos[3] = q.w();
  qpos[4] = q.x();
  qpos[5] = q.y();
  qpos[6] = q.z();
  mju_zero(d->qvel + m->jnt_dofadr[joint], 6);
  mj_forward(m, d);
}

bool World::asleep(std::string_view name) const {
  const int id = body_id(name);
  const int joint = impl_->m->body_jntadr[id];
  if (impl_->m->body_jntnum[id] != 1 || impl_->m->jnt_type[joint] != mjJNT_FREE) {
    throw std::invalid_argument(fmt::format("sim::World: body '{}' is not a free body", name));
  }
  if (impl_->sleeper_of_body.empty()) return false;
  const int s = impl_->sleeper_of_body[static_cast<std::size_t>(id)];
  return s >= 0 && impl_->sleepers[static_cast<std::size_t>(s)].asleep;
}

int World::asleep_count() const {
  return static_cast<int>(std::count_if(impl_->sleepers.begin(), impl_->sleepers.end(), [](const Sleeper& s) { return s.asleep; }));
}

const Scenario& World::scenario() const { return impl_->scenario; }
const std::string& World::mjcf() const { return impl_->mjcf; }
const mjModel* World::model() const { return impl_->m; }
mjData* World::data() { return impl_->d; }
const mjData* World::data() const { return impl_->d; }

// People walk their paths: the mocap pose of time t + dt, where this step's physics ends.
void World::Impl::move_people() {
  for (std::size_t i = 0; i < person_mocap.size(); ++i) {
    const Pose2 pose = person_pose(scenario.people[i], d->time + m->opt.timestep);
    const int mocap = person_mocap[i];
    d->mocap_pos[3 * mocap] = pose.x_m;
    d->mocap_pos[3 * mocap + 1] = pose.y_m;
    d->mocap_pos[3 * mocap + 2] = 0.0;
    d->mocap_quat[4 * mocap] = std::cos(0.5 * pose.theta_rad);
    d->mocap_quat[4 * mocap + 1] = 0.0;
    d->mocap_quat[4 * mocap + 2] = 0.0;
    d->mocap_quat[4 * mocap + 3] = std::sin(0.5 * pose.theta_rad);
  }
}

// ---------------------------------------------------------------------------------------------
// Arm: computed torque on the 7 joints, torques clamped to the effort limits (the actuators'
// ctrlrange). M q̈* comes from mj_mulM on a vector that is zero outside the arm's dofs.

void World::Impl::control_arm() {
  const double dt = m->opt.timestep;
  if (arm_command.mode == interfaces::ArmCommandMode::kVelocity) {
    for (int j = 0; j < kArmDof; ++j) {
      q_ref[j] += arm_command.qd[j] * dt;
      qd_ref[j] = arm_command.qd[j];
      if (q_ref[j] <= lower[j] || q_ref[j] >= upper[j]) {
        q_ref[j] = std::clamp(q_ref[j], lower[j], upper[j]);
        qd_ref[j] = 0.0;
      }
    }
  }
  const double wn = config.arm.bandwidth_rad_s;
  const double kp = wn * wn, kd = 2.0 * config.arm.damping_ratio * wn;
  std::fill(accel_nv.begin(), accel_nv.end(), 0.0);
  for (std::size_t j = 0; j < static_cast<std::size_t>(kArmDof); ++j) {
    const int dof = arm_dof[j];
    const int jj = static_cast<int>(j);
    accel_nv[static_cast<std::size_t>(dof)] = kp * (q_ref[jj] - d->qpos[arm_qpos[j]]) + kd * (qd_ref[jj] - d->qvel[dof]);
  }
  mj_mulM(m, d, force_nv.data(), accel_nv.data());
  for (std::size_t j = 0; j < static_cast<std::size_t>(kArmDof); ++j) {
    const int dof = arm_dof[j];
    const int actuator = arm_actuator[j];
    // Bias (Coriolis, gravity) and the joint damping the drives compensate.
    const double tau = force_nv[static_cast<std::size_t>(dof)] + d->qfrc_bias[dof] - d->qfrc_passive[dof];
    d->ctrl[actuator] = std::clamp(tau, m->actuator_ctrlrange[2 * actuator], m->actuator_ctrlrange[2 * actuator + 1]);
  }
}

// ---------------------------------------------------------------------------------------------
// Gripper: opening-motor current model, then the belt model on each pad (docs/simulation.md).

void World::Impl::control_gripper() {
  const GripperModelConfig& g = config.gripper;
  const double dt = m->opt.timestep;
  // Opening motor. The tendon velocity is the motor speed (rad/s of tendon length).
  const double omega = d->ten_velocity[closing_tendon];
  const double available_mA = std::max(0.0, g.opening_stall_current_mA * (1.0 - std::abs(omega) / g.opening_no_load_speed));
  const double opening = 0.5 * (d->qpos[proximal_qpos[0]] + d->qpos[proximal_qpos[1]]);
  const double opening_rate = 0.5 * (d->qvel[proximal_dof[0]] + d->qvel[proximal_dof[1]]);
  double current_mA = 0.0;  // signed: positive closes
  if (gripper_command.mode == interfaces::OpeningMode::kCurrent) {
    current_mA = gripper_command.opening_current_mA;
  } else {
    current_mA = g.position_kp_mA_per_rad * (gripper_command.opening_rad - opening) - g.position_kd_mA_s_per_rad * opening_rate;
    current_mA = std::clamp(current_mA, -gripper_command.opening_current_mA, gripper_command.opening_current_mA);
  }
  current_mA = std::clamp(current_mA, -available_mA, available_mA);
  opening_current_mA = std::abs(current_mA);
  const double effective_mA = std::copysign(std::max(0.0, std::abs(current_mA) - g.opening_friction_mA), current_mA);
  d->ctrl[closing_actuator] = g.opening_torque_per_mA * effective_mA;

  // Belts: stick-slip bristle force between the pad's belt surface and the touching object.
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  const double belt_max_N = g.belt_force_per_mA * (500.0 - g.belt_friction_mA);
  for (std::size_t b = 0; b < interfaces::kBeltCount; ++b) {
    const double v_cmd = 1e-3 * gripper_command.belt_velocity_mm_s[b];
    const PadContact& contact = pad_contact[b];
    if (contact.object_body < 0 || contact.normal_force_N <= 0.0) {
      bristle_m[b].setZero();
      belt_position_mm[b] += 1e3 * v_cmd * dt;
      belt_current_mA[b] = v_cmd != 0.0 ? g.belt_friction_mA : 0.0;
      continue;
    }
    const Eigen::Vector3d& n = contact.n_world;
    const Eigen::Vector3d& p = contact.p_world;
    const mjtNum* R = d->xmat + 9 * pad_body[b];
    Eigen::Vector3d e_belt = -Eigen::Vector3d(R[0], R[3], R[6]);  // along the phalanx, towards the palm
    e_belt -= e_belt.dot(n) * n;
    e_belt.normalize();
    const Eigen::Vector3d v_pad = point_velocity(m, d, pad_body[b], p);
    const Eigen::Vector3d v_object = point_velocity(m, d, contact.object_body, p);
    // The object's velocity relative to the belt surface; a pull-in belt surface moves along e_belt.
    Eigen::Vector3d v_rel = v_object - (v_pad + v_cmd * e_belt);
    v_rel -= v_rel.dot(n) * n;
    bristle_m[b] += v_rel * dt;
    bristle_m[b] -= bristle_m[b].dot(n) * n;
    Eigen::Vector3d f = -g.belt_stiffness_N_per_m * bristle_m[b] - g.belt_damping_N_s_per_m * v_rel;
    const double cap = g.belt_mu * contact.normal_force_N;
    if (f.norm() > cap) {
      f *= cap / f.norm();
      bristle_m[b] = -f / g.belt_stiffness_N_per_m;
    }
    // The belt motor supplies the component along the belt; a driven belt stalls beyond its current
    // cap. A belt at zero set-point is held by its (non-backdrivable) gear train.
    double along = f.dot(e_belt);
    bool stalled = false;
    if (v_cmd != 0.0 && std::abs(along) > belt_max_N) {
      f -= (along - std::copysign(belt_max_N, along)) * e_belt;
      along = std::copysign(belt_max_N, along);
      stalled = true;
    }
    const double v_belt = stalled ? 0.0 : v_cmd;
    belt_position_mm[b] += 1e3 * v_belt * dt;
    belt_current_mA[b] = std::min(500.0, (v_belt != 0.0 ? g.belt_friction_mA : 0.0) + std::abs(along) / g.belt_force_per_mA);
    add_wrench(d, d->xfrc_applied, contact.object_body, f, p);
    add_wrench(d, d->xfrc_applied, pad_body[b], -f, p);
  }
}

void World::Impl::update_pad_contacts() {
  for (auto& c : pad_contact) c = PadContact{};
  std::array<Eigen::Vector3d, interfaces::kBeltCount> weighted_p{}, weighted_n{};
  for (auto& v : weighted_p) v.setZero();
  for (auto& v : weighted_n) v.setZero();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& con = d->contact[i];
    for (std::size_t b = 0; b < interfaces::kBeltCount; ++b) {
      const bool first = con.geom1 == pad_geom[b];
      if (!first && con.geom2 != pad_geom[b]) continue;
      const int other = m->geom_bodyid[first ? con.geom2 : con.geom1];
      if (m->body_jntnum[other] != 1 || m->jnt_type[m->body_jntadr[other]] != mjJNT_FREE) continue;
      PadContact& pc = pad_contact[b];
      if (pc.object_body >= 0 && pc.object_body != other) continue;  // one object per pad
      mjtNum force[6];
      mj_contactForce(m, d, i, force);
      if (force[0] <= 0.0) continue;
      pc.object_body = other;
      pc.normal_force_N += force[0];
      const Eigen::Vector3d normal(con.frame[0], con.frame[1], con.frame[2]);  // geom1 -> geom2
      weighted_p[b] += force[0] * Eigen::Vector3d(con.pos[0], con.pos[1], con.pos[2]);
      weighted_n[b] += force[0] * (first ? normal : -normal);
    }
  }
  for (std::size_t b = 0; b < interfaces::kBeltCount; ++b) {
    PadContact& pc = pad_contact[b];
    if (pc.normal_force_N <= 0.0) continue;
    pc.p_world = weighted_p[b] / pc.normal_force_N;
    pc.n_world = weighted_n[b].normalized();
  }
}

// ---------------------------------------------------------------------------------------------
// Sleeping (docs/simulation.md): free bodies at rest on static supports are frozen and leave
// collision detection until a mover comes near. The bookkeeping runs after mj_step2, on the contacts
// and positions of this step's mj_step1 and the velocities mj_step2 produced.

namespace {

bool is_free_body(const mjModel* m, int body) {
  return m->body_jntnum[body] == 1 && m->jnt_type[m->body_jntadr[body]] == mjJNT_FREE;
}

bool collidable(const mjModel* m, int geom) { return (m->geom_contype[geom] | m->geom_conaffinity[geom]) != 0; }

}  // namespace

// A body that is no mover for the sleep bookkeeping: the world, static bodies (hall, storage
// pallets) and the truck, which wakes everything when it drives or lifts. Only static bodies hold
// sleepers up: what rests on the truck stays awake, so that the lift feels its load.
bool World::Impl::is_static_or_truck(int body) const { return m->body_weldid[body] == 0 || part_of_truck(body); }

void World::Impl::setup_sleep() {
  sleeper_of_body.assign(static_cast<std::size_t>(m->nbody), -1);
  for (int b = 1; b < m->nbody; ++b) {
    if (!is_free_body(m, b)) continue;
    Sleeper s;
    s.body = b;
    s.qpos = m->jnt_qposadr[m->body_jntadr[b]];
    s.dof = m->jnt_dofadr[m->body_jntadr[b]];
    for (int g = m->body_geomadr[b]; g < m->body_geomadr[b] + m->body_geomnum[b]; ++g) {
      if (!collidable(m, g)) continue;
      s.geoms.push_back(g);
      s.contype.push_back(m->geom_contype[g]);
      s.conaffinity.push_back(m->geom_conaffinity[g]);
    }
    sleeper_of_body[static_cast<std::size_t>(b)] = static_cast<int>(sleepers.size());
    sleepers.push_back(std::move(s));
  }
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    if (collidable(m, g) && !is_static_or_truck(b) && sleeper_of_body[static_cast<std::size_t>(b)] < 0) robot_geoms.push_back(g);
  }
  mover_geoms.reserve(static_cast<std::size_t>(m->ngeom));
  candidate.assign(sleepers.size(), 0);
}

void World::Impl::wake(Sleeper& s) {
  s.rest_steps = 0;
  if (!s.asleep) return;
  s.asleep = false;
  for (std::size_t i = 0; i < s.geoms.size(); ++i) {
    m->geom_contype[s.geoms[i]] = s.contype[i];
    m->geom_conaffinity[s.geoms[i]] = s.conaffinity[i];
  }
}

void World::Impl::wake_all() {
  for (Sleeper& s : sleepers) wake(s);
}

void World::Impl::update_sleep() {
  if (sleepers.empty()) return;
  const SleepConfig& cfg = config.sleep;
  // The truck drives or lifts: whatever it carries or passes wakes.
  if (truck_moving()) wake_all();
  // Sleepers keep their pose (mj_step2 let gravity act on them without support).
  for (Sleeper& s : sleepers) {
    if (!s.asleep) continue;
    std::copy(s.qpos_frozen.begin(), s.qpos_frozen.end(), d->qpos + s.qpos);
    mju_zero(d->qvel + s.dof, 6);
  }
  // Movers: the robot's geoms and those of the free bodies not at rest.
  mover_geoms.assign(robot_geoms.begin(), robot_geoms.end());
  const auto steps_to_rest = static_cast<int>(std::ceil(cfg.rest_time_s / m->opt.timestep - 1e-9));
  for (Sleeper& s : sleepers) {
    if (s.asleep) continue;
    const mjtNum* v = d->qvel + s.dof;  // linear (world), angular (body)
    const bool at_rest = mju_norm3(v) < cfg.linear_speed_m_s && mju_norm3(v + 3) < cfg.angular_speed_rad_s;
    s.rest_steps = at_rest && !s.moved ? s.rest_steps + 1 : 0;
    if (!at_rest || s.moved) mover_geoms.insert(mover_geoms.end(), s.geoms.begin(), s.geoms.end());
    s.moved = false;
  }
  // A mover's bounding sphere within the margin of a sleeper's wakes it.
  for (Sleeper& s : sleepers) {
    if (!s.asleep) continue;
    bool near = false;
    for (int g : s.geoms) {
      for (int w : mover_geoms) {
        const mjtNum reach = m->geom_rbound[g] + m->geom_rbound[w] + cfg.wake_margin_m;
        mjtNum delta[3];
        mju_sub3(delta, d->geom_xpos + 3 * g, d->geom_xpos + 3 * w);
        if (mju_dot3(delta, delta) < reach * reach) {
          near = true;
          break;
        }
      }
      if (near) break;
    }
    if (near) wake(s);
  }
  // Candidates: at rest long enough, and every contact with a static body, a sleeper or another
  // candidate (an island at rest falls asleep together; one touching the robot or the truck does not).
  bool any = false;
  for (std::size_t i = 0; i < sleepers.size(); ++i) {
    candidate[i] = static_cast<char>(!sleepers[i].asleep && sleepers[i].rest_steps >= steps_to_rest);
    any = any || candidate[i] != 0;
  }
  if (!any) return;
  for (bool changed = true; changed;) {
    changed = false;
    for (int c = 0; c < d->ncon; ++c) {
      const std::array<int, 2> body = {m->geom_bodyid[d->contact[c].geom1], m->geom_bodyid[d->contact[c].geom2]};
      for (std::size_t k = 0; k < 2; ++k) {
        const int self = sleeper_of_body[static_cast<std::size_t>(body[k])];
        if (self < 0 || candidate[static_cast<std::size_t>(self)] == 0) continue;
        const int other_body = body[1 - k];
        const int other = sleeper_of_body[static_cast<std::size_t>(other_body)];
        const bool fine = m->body_weldid[other_body] == 0 ||
                          (other >= 0 && (candidate[static_cast<std::size_t>(other)] != 0 || sleepers[static_cast<std::size_t>(other)].asleep));
        if (!fine) {
          candidate[static_cast<std::size_t>(self)] = 0;
          changed = true;
        }
      }
    }
  }
  for (std::size_t i = 0; i < sleepers.size(); ++i) {
    if (candidate[i] == 0) continue;
    Sleeper& s = sleepers[i];
    s.asleep = true;
    std::copy_n(d->qpos + s.qpos, 7, s.qpos_frozen.begin());
    mju_zero(d->qvel + s.dof, 6);
    for (int g : s.geoms) {
      m->geom_contype[g] = 0;
      m->geom_conaffinity[g] = 0;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Drivers.

double SimArmDriver::period_s() const { return world_.m->opt.timestep; }
JointVector SimArmDriver::lower_limits() const { return world_.lower; }
JointVector SimArmDriver::upper_limits() const { return world_.upper; }
JointVector SimArmDriver::velocity_limits() const { return world_.velocity_limit; }

interfaces::ArmStatus SimArmDriver::command(const interfaces::ArmCommand& command) {
  if (command.mode == interfaces::ArmCommandMode::kPosition) {
    if (command.q.size() != kArmDof) return interfaces::ArmStatus::kWrongSize;
    if (!finite(command.q)) return interfaces::ArmStatus::kNotFinite;
    for (int j = 0; j < kArmDof; ++j) {
      if (command.q[j] < world_.lower[j] || command.q[j] > world_.upper[j]) return interfaces::ArmStatus::kPositionLimit;
    }
    // Reference velocity: the commanded positions' rate since the last command, within the limits.
    const double now = world_.d->time;
    const double elapsed = now - world_.arm_command_time_s;
    if (world_.arm_command.mode == interfaces::ArmCommandMode::kPosition && elapsed > 0.5 * world_.m->opt.timestep &&
        elapsed < 0.1) {
      world_.qd_ref = ((command.q - world_.arm_command.q) / elapsed).cwiseMax(-world_.velocity_limit).cwiseMin(world_.velocity_limit);
    } else {
      world_.qd_ref.setZero();
    }
    world_.q_ref = command.q;
    world_.arm_command.mode = interfaces::ArmCommandMode::kPosition;
    world_.arm_command.q = command.q;
    world_.arm_command_time_s = now;
    return interfaces::ArmStatus::kOk;
  }
  if (command.qd.size() != kArmDof) return interfaces::ArmStatus::kWrongSize;
  if (!finite(command.qd)) return interfaces::ArmStatus::kNotFinite;
  for (int j = 0; j < kArmDof; ++j) {
    if (std::abs(command.qd[j]) > world_.velocity_limit[j] * (1.0 + 1e-9)) return interfaces::ArmStatus::kVelocityLimit;
  }
  // Integration starts from the reference in force (the last position command or velocity target).
  world_.arm_command.mode = interfaces::ArmCommandMode::kVelocity;
  world_.arm_command.qd = command.qd;
  world_.arm_command_time_s = world_.d->time;
  return interfaces::ArmStatus::kOk;
}

interfaces::ArmStatus SimArmDriver::read(interfaces::ArmState& state) {
  state.stamp_s = world_.d->time;
  state.q.resize(kArmDof);
  state.qd.resize(kArmDof);
  state.tau.resize(kArmDof);
  for (std::size_t j = 0; j < static_cast<std::size_t>(kArmDof); ++j) {
    const int jj = static_cast<int>(j);
    state.q[jj] = world_.d->qpos[world_.arm_qpos[j]];
    state.qd[jj] = world_.d->qvel[world_.arm_dof[j]];
    state.tau[jj] = world_.d->actuator_force[world_.arm_actuator[j]];
  }
  return interfaces::ArmStatus::kOk;
}

interfaces::GripperStatus SimGripperDriver::command(const interfaces::GripperCommand& command) {
  const interfaces::GripperLimits caps = limits();
  bool is_finite = std::isfinite(command.opening_current_mA) && std::isfinite(command.opening_rad);
  for (double v : command.belt_velocity_mm_s) is_finite = is_finite && std::isfinite(v);
  if (!is_finite) return interfaces::GripperStatus::kNotFinite;
  if (command.opening_current_mA < 0.0 || command.opening_current_mA > caps.opening_current_cap_mA) {
    return interfaces::GripperStatus::kCurrentAboveCap;
  }
  world_.gripper_command = command;
  return interfaces::GripperStatus::kOk;
}

interfaces::GripperStatus SimGripperDriver::read(interfaces::GripperState& state) {
  const mjData* d = world_.d;
  state.stamp_s = d->time;
  for (std::size_t i = 0; i < 2; ++i) {
    state.proximal_rad[i] = d->qpos[world_.proximal_qpos[i]];
    state.distal_rad[i] = d->qpos[world_.distal_qpos[i]];
  }
  state.opening_rad = 0.5 * (state.proximal_rad[0] + state.proximal_rad[1]);
  state.opening_current_mA = world_.opening_current_mA;
  state.belt_position_mm = world_.belt_position_mm;
  state.belt_current_mA = world_.belt_current_mA;
  return interfaces::GripperStatus::kOk;
}

}  // namespace apple::sim
