#include "apple/control/arm_controller.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace apple::control {

ArmController::ArmController(const robot::Model& model, ArmControllerConfig config)
    : model_(model), config_(config), data_(model) {
  if (!(config_.period > 0.0)) throw std::invalid_argument("ArmController: period must be positive");
  result_.qdot = JointVector::Zero(model_.dof());
}

TaskId ArmController::add(std::unique_ptr<Task> task, int level, TaskDynamics dynamics) {
  if (!task) throw std::invalid_argument("ArmController::add: null task");
  task->check_model(model_);
  entries_.push_back({.id = next_id_, .level = level, .task = std::move(task), .bounds = nullptr,
                      .dynamics = dynamics});
  layout_dirty_ = true;
  return {next_id_++};
}

TaskId ArmController::add(std::unique_ptr<JointVelocityBounds> bounds, int level) {
  if (!bounds) throw std::invalid_argument("ArmController::add: null bounds");
  entries_.push_back({.id = next_id_, .level = level, .task = nullptr, .bounds = std::move(bounds), .dynamics = {}});
  layout_dirty_ = true;
  return {next_id_++};
}

ArmController::Entry& ArmController::entry(TaskId id) {
  return const_cast<Entry&>(static_cast<const ArmController&>(*this).entry(id));
}

const ArmController::Entry& ArmController::entry(TaskId id) const {
  for (const auto& e : entries_) {
    if (e.id == id.value) return e;
  }
  throw std::out_of_range("ArmController: no task with id " + std::to_string(id.value));
}

void ArmController::remove(TaskId id) {
  const auto& doomed = entry(id);
  entries_.erase(std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return &e == &doomed; }));
  layout_dirty_ = true;
}

void ArmController::set_level(TaskId id, int level) {
  entry(id).level = level;
  layout_dirty_ = true;
}

void ArmController::set_dynamics(TaskId id, TaskDynamics dynamics) { entry(id).dynamics = dynamics; }

void ArmController::clear() {
  entries_.clear();
  layout_dirty_ = true;
}

void ArmController::load(TaskStack stack) {
  clear();
  for (StackEntry& e : std::move(stack).release()) {
    if (e.task) {
      add(std::move(e.task), e.level, e.dynamics);
    } else {
      add(std::move(e.bounds), e.level);
    }
  }
}

std::string ArmController::name(TaskId id) const {
  const auto& e = entry(id);
  return e.task ? e.task->name() : e.bounds->name();
}

void ArmController::lay_out() {
  std::map<int, int> compacted;  // user level -> stack level
  for (const auto& e : entries_) compacted.emplace(e.level, 0);
  int index = 0;
  for (auto& [level, stack_level] : compacted) stack_level = index++;

  const int dof = model_.dof();
  const int levels = index;
  std::vector<int> general(static_cast<std::size_t>(levels), 0), bound(static_cast<std::size_t>(levels), 0);
  for (auto& e : entries_) {
    e.stack_level = compacted.at(e.level);
    auto& count = e.task ? general[static_cast<std::size_t>(e.stack_level)] : bound[static_cast<std::size_t>(e.stack_level)];
    e.offset = count;
    count += e.task ? e.task->rows() : dof;
  }

  stack_.n = dof;
  stack_.x_ref.resize(0);
  stack_.levels.assign(static_cast<std::size_t>(levels), {});
  e_.assign(static_cast<std::size_t>(levels), {});
  e_lower_.assign(static_cast<std::size_t>(levels), {});
  e_upper_.assign(static_cast<std::size_t>(levels), {});
  int max_rows = 1;
  for (std::size_t p = 0; p < static_cast<std::size_t>(levels); ++p) {
    auto& level = stack_.levels[p];
    level.A.setZero(general[p], dof);
    level.lb.setZero(general[p]);
    level.ub.setZero(general[p]);
    level.bound_variable.resize(bound[p]);
    for (int r = 0; r < bound[p]; ++r) level.bound_variable[r] = r % dof;
    level.bound_lb.setZero(bound[p]);
    level.bound_ub.setZero(bound[p]);
    e_[p].setZero(general[p]);
    e_lower_[p].setZero(general[p]);
    e_upper_[p].setZero(general[p]);
    max_rows = std::max(max_rows, general[p] + bound[p]);
  }
  workspace_ = std::make_unique<hqp::HqpWorkspace>(std::max(dof, 1), max_rows, std::max(levels, 1));
  result_.level_violation.assign(static_cast<std::size_t>(levels), 0.0);
  layout_dirty_ = false;
}

const ArmTickResult& ArmController::tick(const JointVector& q) {
  if (layout_dirty_) lay_out();
  robot::forward_kinematics(model_, q, data_);
  const TaskContext context{model_, data_, q};

  for (auto& e : entries_) {
    const auto p = static_cast<std::size_t>(e.stack_level);
    auto& level = stack_.levels[p];
    if (e.bounds) {
      e.bounds->evaluate(context, config_.period, level.bound_lb.segment(e.offset, model_.dof()),
                         level.bound_ub.segment(e.offset, model_.dof()));
      continue;
    }
    const int m = e.task->rows();
    auto J = level.A.middleRows(e.offset, m);
    J.setZero();
    TaskRows rows{e_[p].segment(e.offset, m), J, e_lower_[p].segment(e.offset, m), e_upper_[p].segment(e.offset, m)};
    e.task->evaluate(context, rows);
    for (int r = e.offset; r < e.offset + m; ++r) {
      const auto [lower, upper] = velocity_bounds(e_[p][r], e_lower_[p][r], e_upper_[p][r], e.dynamics);
      level.lb[r] = lower;
      level.ub[r] = upper;
    }
  }

  const hqp::HqpResult& solved = hqp::solve(stack_, *workspace_, config_.solve);
  result_.iterations = solved.iterations;
  result_.bad_task = {};
  if (solved.status == hqp::HqpStatus::kBadInput) {
    result_.status = TickStatus::kBadTask;
    result_.bad_task = find_bad_task(solved.bad);
    result_.qdot.setZero();
    return result_;
  }
  result_.status = solved.status == hqp::HqpStatus::kSolved ? TickStatus::kOk : TickStatus::kMaxIterations;
  for (int j = 0; j < model_.dof(); ++j) result_.qdot[j] = solved.x[static_cast<std::size_t>(j)];
  for (std::size_t p = 0; p < result_.level_violation.size(); ++p) result_.level_violation[p] = solved.violation[p];
  return result_;
}

hqp::StackFile ArmController::stack_file() const {
  if (layout_dirty_) throw std::logic_error("ArmController::stack_file: the tasks changed since the last tick; tick first");
  hqp::StackFile file{.stack = stack_, .variable_names = {}, .level_names = {}, .row_names = {}};
  for (int j = 0; j < model_.dof(); ++j) file.variable_names.push_back(model_.joint_name(j));
  file.level_names.resize(stack_.levels.size());
  file.row_names.resize(stack_.levels.size());
  for (std::size_t p = 0; p < stack_.levels.size(); ++p) {
    file.row_names[p].resize(static_cast<std::size_t>(stack_.levels[p].rows()));
  }
  for (const auto& e : entries_) {
    const auto p = static_cast<std::size_t>(e.stack_level);
    file.level_names[p] = "priority " + std::to_string(e.level);
    const int general_rows = stack_.levels[p].general_rows();
    const int first = e.task ? e.offset : general_rows + e.offset;
    const int rows = e.task ? e.task->rows() : model_.dof();
    for (int r = 0; r < rows; ++r) {
      file.row_names[p][static_cast<std::size_t>(first + r)] = name(TaskId{e.id}) + "[" + std::to_string(r) + "]";
    }
  }
  return file;
}

TaskId ArmController::find_bad_task(const hqp::BadInput& bad) const {
  if (bad.level < 0) return {};
  const int general_rows = stack_.levels[static_cast<std::size_t>(bad.level)].general_rows();
  for (const auto& e : entries_) {
    if (e.stack_level != bad.level) continue;
    const bool is_general = bad.row < general_rows;
    const int row = is_general ? bad.row : bad.row - general_rows;
    const int rows = e.task ? e.task->rows() : model_.dof();
    if (is_general == static_cast<bool>(e.task) && row >= e.offset && row < e.offset + rows) return {e.id};
  }
  return {};
}

}  // namespace apple::control
