#include "apple/nav/lattice_planner.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "apple/nav/distance_transform.hpp"

namespace apple::nav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The octile distance of an 8-connected grid exceeds the Euclidean one by up to this factor
// (at 22.5 degrees): the 2D heuristic is divided by it to stay below the free-space path length.
constexpr double kOctileOverEuclidean = 1.0824;
constexpr int kClockEvery = 256;  // expansions between two looks at the clock

struct HeapEntry {
  double key;
  int state;
  bool operator>(const HeapEntry& other) const { return key > other.key; }
};

}  // namespace

struct LatticePlanner::Search {
  Search(const PrimitiveSet& set_, const CollisionGrid& grid_, const PlannerConfig& config_, std::shared_ptr<const FreeSpaceCosts> costs_);

  const PrimitiveSet& set;
  const CollisionGrid& grid;
  PlannerConfig config;
  int k = 1;         // collision cells per lattice cell
  int headings = 16;
  int lattice_width = 0;   // lattice points along x: 0 .. width / k
  int lattice_height = 0;
  std::vector<std::vector<CellRun>> standing;  // (headings) the footprint's cells at a state
  std::vector<int> reach_cells;                // (primitives) farthest swept cell from the start, cells
  std::vector<double> clearance_cells;         // (cells) distance to the nearest blocked cell's centre
  std::vector<std::uint64_t> blocked_bits;     // (height x words_per_row) the grid, a bit per cell
  int words_per_row = 0;
  std::shared_ptr<const FreeSpaceCosts> costs;
  FreeSpaceCosts::ToGoal to_goal;              // the current goal's free-space costs

  // Per plan.
  std::vector<double> g;
  std::vector<int> parent;          // state
  std::vector<int> parent_primitive;
  std::vector<std::uint32_t> g_stamp;       // g is valid when == plan_id
  std::vector<std::uint32_t> closed_stamp;  // closed in the current round when == round_id
  std::vector<std::uint32_t> incons_stamp;  // in the current round's INCONS list when == round_id
  std::vector<int> incons_list;
  std::vector<double> heuristic_2d;  // (lattice points) lower bound on the distance to the goal
  std::vector<HeapEntry> heap;
  std::uint32_t plan_id = 0;
  std::uint32_t round_id = 0;

  [[nodiscard]] int index(int x, int y, int h) const { return (y * lattice_width + x) * headings + h; }
  [[nodiscard]] LatticeState state_of(int i) const {
    return {.x = (i / headings) % lattice_width, .y = i / headings / lattice_width, .heading = i % headings};
  }
  [[nodiscard]] bool in_lattice(int x, int y) const { return x >= 0 && y >= 0 && x < lattice_width && y < lattice_height; }

  [[nodiscard]] bool cells_free(const std::vector<CellRun>& runs, int x, int y) const {
    const int cx = x * k;
    const int cy = y * k;
    for (const CellRun& run : runs) {
      const int row = cy + run.dy;
      if (row < 0 || row >= grid.height) return false;
      const int begin = cx + run.dx_begin;
      const int end = cx + run.dx_end;
      if (begin < 0 || end > grid.width) return false;
      // The run's bits in the row's 64-cell words: a run of the truck's size spans one or two.
      const std::uint64_t* words = blocked_bits.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(words_per_row);
      const int first = begin >> 6;
      const int last = (end - 1) >> 6;
      for (int w = first; w <= last; ++w) {
        std::uint64_t mask = ~std::uint64_t{0};
        if (w == first) mask &= ~std::uint64_t{0} << (begin & 63);
        if (w == last) mask &= ~std::uint64_t{0} >> (63 - ((end - 1) & 63));
        if ((words[w] & mask) != 0) return false;
      }
    }
    return true;
  }

  /// Whether primitive p from lattice point (x, y) sweeps only free cells.
  [[nodiscard]] bool primitive_free(int p, int x, int y) const {
    const int cx = x * k;
    const int cy = y * k;
    if (cx < grid.width && cy < grid.height &&
        clearance_cells[static_cast<std::size_t>(cx) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(cy)] >
            reach_cells[static_cast<std::size_t>(p)] + 1.0) {
      return true;  // nothing blocked within reach of any swept cell
    }
    return cells_free(set.primitives[static_cast<std::size_t>(p)].swept[static_cast<std::size_t>(config.footprint)], x, y);
  }

  void index_grid();
  void compute_heuristic_2d(int goal_x, int goal_y);
  [[nodiscard]] double heuristic(int state, const LatticeState& goal) const;
};

LatticePlanner::Search::Search(const PrimitiveSet& set_, const CollisionGrid& grid_, const PlannerConfig& config_,
                               std::shared_ptr<const FreeSpaceCosts> costs_)
    : set(set_), grid(grid_), config(config_), costs(std::move(costs_)) {
  const double cell = set.collision_cell_m();
  if (std::abs(grid.cell_m - cell) > 1e-9 * cell) {
    throw std::invalid_argument(fmt::format("LatticePlanner: the grid's cells are {} m, the primitive set's collision cells {} m", grid.cell_m, cell));
  }
  if (grid.width < 1 || grid.height < 1 || grid.blocked.size() != static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height)) {
    throw std::invalid_argument(fmt::format("LatticePlanner: a grid of {} x {} cells holds {} values", grid.width, grid.height, grid.blocked.size()));
  }
  if (config.footprint < 0 || config.footprint >= static_cast<int>(set.footprints.size())) {
    throw std::invalid_argument(fmt::format("LatticePlanner: footprint {} of a set with {}", config.footprint, set.footprints.size()));
  }
  if (!(config.initial_epsilon >= 1.0) || !(config.epsilon_step > 0.0) || !(config.time_budget_s > 0.0) || config.max_expansions < 1) {
    throw std::invalid_argument(fmt::format(
        "PlannerConfig: expected initial_epsilon >= 1, epsilon_step > 0, time_budget_s > 0, max_expansions >= 1; got {}, {}, {}, {}",
        config.initial_epsilon, config.epsilon_step, config.time_budget_s, config.max_expansions));
  }
  if (costs != nullptr && &costs->set() != &set) throw std::invalid_argument("LatticePlanner: the free-space costs are of another primitive set");
  k = set.config.collision_cells_per_lattice_cell;
  headings = set.config.headings;
  lattice_width = grid.width / k + 1;
  lattice_height = grid.height / k + 1;
  const Footprint& footprint = set.footprints[static_cast<std::size_t>(config.footprint)];
  for (int h = 0; h < headings; ++h) {
    standing.push_back(swept_cells({PrimitiveSample{.theta_rad = heading_angle_rad(h, headings)}}, footprint, cell));
  }
  for (const MotionPrimitive& m : set.primitives) {
    int reach = 0;
    for (const CellRun& run : m.swept[static_cast<std::size_t>(config.footprint)]) {
      // Cell centres relative to the start corner, in cells.
      const double y = std::abs(run.dy + 0.5);
      const double x = std::max(std::abs(run.dx_begin + 0.5), std::abs(run.dx_end - 0.5));
      reach = std::max(reach, static_cast<int>(std::ceil(std::hypot(x, y))));
    }
    reach_cells.push_back(reach);
  }
  const std::size_t states = static_cast<std::size_t>(lattice_width) * static_cast<std::size_t>(lattice_height) * static_cast<std::size_t>(headings);
  g.assign(states, kInf);
  parent.assign(states, -1);
  parent_primitive.assign(states, -1);
  g_stamp.assign(states, 0);
  closed_stamp.assign(states, 0);
  incons_stamp.assign(states, 0);
  index_grid();
  if (costs == nullptr) costs = std::make_shared<const FreeSpaceCosts>(set);
}

/// The grid's bits and clearance, after it was built or changed.
void LatticePlanner::Search::index_grid() {
  words_per_row = (grid.width + 63) / 64;
  blocked_bits.assign(static_cast<std::size_t>(words_per_row) * static_cast<std::size_t>(grid.height), 0);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      if (grid.blocked[static_cast<std::size_t>(x) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(y)] != 0) {
        blocked_bits[static_cast<std::size_t>(y) * static_cast<std::size_t>(words_per_row) + static_cast<std::size_t>(x >> 6)] |=
            std::uint64_t{1} << (x & 63);
      }
    }
  }
  std::vector<double> squared;
  squared_distance_transform(grid.blocked, grid.width, grid.height, squared);
  clearance_cells.resize(squared.size());
  for (std::size_t i = 0; i < squared.size(); ++i) clearance_cells[i] = std::sqrt(squared[i]);
  // Cells near the grid's border: what lies beyond counts as blocked.
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const double border = std::min({x + 0.5, y + 0.5, grid.width - x - 0.5, grid.height - y - 0.5});
      double& c = clearance_cells[static_cast<std::size_t>(x) + static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(y)];
      c = std::min(c, border);
    }
  }
}

void LatticePlanner::Search::compute_heuristic_2d(int goal_x, int goal_y) {
  // Dijkstra over the lattice points whose four touching cells are free (the reference point lies
  // inside the footprint, so a collision-free path keeps it there), 8-connected.
  const std::size_t points = static_cast<std::size_t>(lattice_width) * static_cast<std::size_t>(lattice_height);
  heuristic_2d.assign(points, kInf);
  auto passable = [&](int x, int y) {
    const int cx = x * k;
    const int cy = y * k;
    return !grid.is_blocked(cx, cy) && !grid.is_blocked(cx - 1, cy) && !grid.is_blocked(cx, cy - 1) && !grid.is_blocked(cx - 1, cy - 1);
  };
  const double res = set.config.resolution_m;
  std::vector<HeapEntry> open{{0.0, goal_y * lattice_width + goal_x}};
  heuristic_2d[static_cast<std::size_t>(goal_y * lattice_width + goal_x)] = 0.0;
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), std::greater<>());
    const HeapEntry e = open.back();
    open.pop_back();
    if (e.key > heuristic_2d[static_cast<std::size_t>(e.state)]) continue;
    const int x = e.state % lattice_width;
    const int y = e.state / lattice_width;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !in_lattice(x + dx, y + dy) || !passable(x + dx, y + dy)) continue;
        const double c = e.key + (dx != 0 && dy != 0 ? std::sqrt(2.0) : 1.0) * res;
        const std::size_t i = static_cast<std::size_t>((y + dy) * lattice_width + x + dx);
        if (c < heuristic_2d[i]) {
          heuristic_2d[i] = c;
          open.push_back({c, static_cast<int>(i)});
          std::push_heap(open.begin(), open.end(), std::greater<>());
        }
      }
    }
  }
  for (double& h : heuristic_2d) h /= kOctileOverEuclidean;
}

double LatticePlanner::Search::heuristic(int state, const LatticeState& goal) const {
  const LatticeState s = state_of(state);
  return std::max(heuristic_2d[static_cast<std::size_t>(s.y * lattice_width + s.x)], to_goal.cost(s.x - goal.x, s.y - goal.y, s.heading));
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFound: return "found";
    case PlanStatus::kNotFinite: return "not_finite";
    case PlanStatus::kOutOfGrid: return "out_of_grid";
    case PlanStatus::kStartBlocked: return "start_blocked";
    case PlanStatus::kGoalBlocked: return "goal_blocked";
    case PlanStatus::kUnreachable: return "unreachable";
    case PlanStatus::kBudgetSpent: return "budget_spent";
  }
  return "unknown";
}

LatticePlanner::LatticePlanner(const PrimitiveSet& set, const CollisionGrid& grid, const PlannerConfig& config,
                               std::shared_ptr<const FreeSpaceCosts> costs)
    : search_(std::make_unique<Search>(set, grid, config, std::move(costs))) {}
LatticePlanner::~LatticePlanner() = default;
LatticePlanner::LatticePlanner(LatticePlanner&&) noexcept = default;
LatticePlanner& LatticePlanner::operator=(LatticePlanner&&) noexcept = default;

LatticeState LatticePlanner::snap(const Pose2& pose) const {
  const Search& s = *search_;
  const double res = s.set.config.resolution_m;
  return {.x = static_cast<int>(std::lround((pose.x_m - s.grid.origin_m.x()) / res)),
          .y = static_cast<int>(std::lround((pose.y_m - s.grid.origin_m.y()) / res)),
          .heading = nearest_heading(pose.theta_rad, s.headings)};
}

Pose2 LatticePlanner::pose_of(const LatticeState& state) const {
  const Search& s = *search_;
  const double res = s.set.config.resolution_m;
  return {.x_m = s.grid.origin_m.x() + state.x * res, .y_m = s.grid.origin_m.y() + state.y * res,
          .theta_rad = heading_angle_rad(state.heading, s.headings)};
}

bool LatticePlanner::is_blocked(const LatticeState& state) const {
  const Search& s = *search_;
  return !s.in_lattice(state.x, state.y) || !s.cells_free(s.standing[static_cast<std::size_t>(state.heading)], state.x, state.y);
}

void LatticePlanner::grid_changed() {
  search_->index_grid();
}

PlannedPath LatticePlanner::plan(const Pose2& start_pose, const Pose2& goal_pose) {
  const auto began = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count(); };
  Search& s = *search_;
  PlannedPath path;
  auto finish = [&](PlanStatus status) {
    path.status = status;
    path.seconds = elapsed();
    return path;
  };
  for (const Pose2& p : {start_pose, goal_pose}) {
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.theta_rad)) return finish(PlanStatus::kNotFinite);
  }
  // Poses far outside the grid would overflow the snapped indices.
  for (const Pose2& p : {start_pose, goal_pose}) {
    const double reach = 4.0 * (s.grid.width + s.grid.height) * s.grid.cell_m;
    if (std::abs(p.x_m - s.grid.origin_m.x()) > reach || std::abs(p.y_m - s.grid.origin_m.y()) > reach) return finish(PlanStatus::kOutOfGrid);
  }
  path.start = snap(start_pose);
  path.goal = snap(goal_pose);
  if (!s.in_lattice(path.start.x, path.start.y) || !s.in_lattice(path.goal.x, path.goal.y)) return finish(PlanStatus::kOutOfGrid);
  if (is_blocked(path.start)) return finish(PlanStatus::kStartBlocked);
  if (is_blocked(path.goal)) return finish(PlanStatus::kGoalBlocked);

  s.to_goal = s.costs->to_goal(path.goal.heading);
  s.compute_heuristic_2d(path.goal.x, path.goal.y);
  ++s.plan_id;
  const int start = s.index(path.start.x, path.start.y, path.start.heading);
  const int goal = s.index(path.goal.x, path.goal.y, path.goal.heading);
  auto g_of = [&](int i) { return s.g_stamp[static_cast<std::size_t>(i)] == s.plan_id ? s.g[static_cast<std::size_t>(i)] : kInf; };
  s.g[static_cast<std::size_t>(start)] = 0.0;
  s.g_stamp[static_cast<std::size_t>(start)] = s.plan_id;
  s.parent[static_cast<std::size_t>(start)] = -1;

  double epsilon = s.config.initial_epsilon;
  s.heap.clear();
  s.incons_list.clear();
  ++s.round_id;
  auto push = [&](int i) {
    s.heap.push_back({g_of(i) + epsilon * s.heuristic(i, path.goal), i});
    std::push_heap(s.heap.begin(), s.heap.end(), std::greater<>());
  };
  push(start);
  bool found = false;
  bool out_of_budget = false;
  double proven_epsilon = kInf;
  while (true) {
    // One round of ARA*: weighted A* until the goal's g is no larger than the smallest key.
    while (!s.heap.empty()) {
      const HeapEntry top = s.heap.front();
      if (g_of(goal) <= top.key) break;
      std::pop_heap(s.heap.begin(), s.heap.end(), std::greater<>());
      s.heap.pop_back();
      const auto ti = static_cast<std::size_t>(top.state);
      if (s.closed_stamp[ti] == s.round_id) continue;  // a stale duplicate
      const double g_top = g_of(top.state);
      if (top.key > g_top + epsilon * s.heuristic(top.state, path.goal) + 1e-9) continue;  // stale key
      s.closed_stamp[ti] = s.round_id;
      if (++path.expansions % kClockEvery == 0 && elapsed() > s.config.time_budget_s) {
        out_of_budget = true;
        break;
      }
      if (path.expansions >= s.config.max_expansions) {
        out_of_budget = true;
        break;
      }
      const LatticeState st = s.state_of(top.state);
      const int begin = s.set.heading_begin[static_cast<std::size_t>(st.heading)];
      const int end = s.set.heading_begin[static_cast<std::size_t>(st.heading) + 1];
      for (int p = begin; p < end; ++p) {
        const MotionPrimitive& m = s.set.primitives[static_cast<std::size_t>(p)];
        const int nx = st.x + m.dx;
        const int ny = st.y + m.dy;
        if (!s.in_lattice(nx, ny)) continue;
        const int next = s.index(nx, ny, m.end_heading);
        const double g_next = g_top + m.cost;
        if (g_next >= g_of(next)) continue;
        if (!s.primitive_free(p, st.x, st.y)) continue;
        const auto ni = static_cast<std::size_t>(next);
        s.g[ni] = g_next;
        s.g_stamp[ni] = s.plan_id;
        s.parent[ni] = top.state;
        s.parent_primitive[ni] = p;
        if (s.closed_stamp[ni] != s.round_id) {
          push(next);
        } else if (s.incons_stamp[ni] != s.round_id) {
          s.incons_stamp[ni] = s.round_id;
          s.incons_list.push_back(next);
        }
      }
    }
    if (!out_of_budget) proven_epsilon = epsilon;  // a completed round: g(goal) <= epsilon * optimum
    if (g_of(goal) < kInf) {
      if (!found) {
        path.first_path_seconds = elapsed();
        path.first_path_expansions = path.expansions;
      }
      found = true;
      // Also g(goal) over the smallest g + h still open or inconsistent, a lower bound on the
      // optimum (Likhachev et al., ARA*, NIPS 2003).
      double lower = g_of(goal);
      for (const HeapEntry& e : s.heap) {
        if (s.closed_stamp[static_cast<std::size_t>(e.state)] != s.round_id) lower = std::min(lower, g_of(e.state) + s.heuristic(e.state, path.goal));
      }
      for (const int i : s.incons_list) lower = std::min(lower, g_of(i) + s.heuristic(i, path.goal));
      path.epsilon = std::min(proven_epsilon, lower > 0.0 ? g_of(goal) / lower : 1.0);
    }
    if (out_of_budget || epsilon <= 1.0 || (found && path.epsilon <= 1.0 + 1e-12) || (!found && s.heap.empty())) break;
    if (elapsed() > s.config.time_budget_s) break;
    // Next round: a smaller epsilon, OPEN and INCONS merged, CLOSED emptied.
    epsilon = std::max(1.0, epsilon - s.config.epsilon_step);
    std::vector<int> reopen;
    for (const HeapEntry& e : s.heap) {
      if (s.closed_stamp[static_cast<std::size_t>(e.state)] != s.round_id) reopen.push_back(e.state);
    }
    reopen.insert(reopen.end(), s.incons_list.begin(), s.incons_list.end());
    s.incons_list.clear();
    s.heap.clear();
    ++s.round_id;
    std::sort(reopen.begin(), reopen.end());
    reopen.erase(std::unique(reopen.begin(), reopen.end()), reopen.end());
    for (const int i : reopen) push(i);
  }
  if (!found) return finish(out_of_budget ? PlanStatus::kBudgetSpent : PlanStatus::kUnreachable);
  // The chain of states from the goal back to the start.
  for (int i = goal; i != -1; i = s.parent[static_cast<std::size_t>(i)]) {
    path.states.push_back(s.state_of(i));
    if (i != start) path.primitives.push_back(s.parent_primitive[static_cast<std::size_t>(i)]);
    if (i == start) break;
  }
  std::reverse(path.states.begin(), path.states.end());
  std::reverse(path.primitives.begin(), path.primitives.end());
  // The chain's own cost: at most g(goal), as a state's g only falls after its parent was set.
  for (std::size_t j = 0; j < path.primitives.size(); ++j) {
    const MotionPrimitive& m = s.set.primitives[static_cast<std::size_t>(path.primitives[j])];
    path.cost += m.cost;
    path.length_m += m.length_m;
    if (j > 0 && m.reverse != s.set.primitives[static_cast<std::size_t>(path.primitives[j - 1])].reverse) ++path.reversals;
  }
  return finish(PlanStatus::kFound);
}

std::vector<PathPoint> path_points(const PlannedPath& path, const PrimitiveSet& set, const CollisionGrid& grid) {
  std::vector<PathPoint> points;
  const double res = set.config.resolution_m;
  for (std::size_t j = 0; j < path.primitives.size(); ++j) {
    const MotionPrimitive& m = set.primitives[static_cast<std::size_t>(path.primitives[j])];
    const LatticeState& from = path.states[j];
    const double x0 = grid.origin_m.x() + from.x * res;
    const double y0 = grid.origin_m.y() + from.y * res;
    for (std::size_t k = j == 0 ? 0 : 1; k < m.samples.size(); ++k) {
      const PrimitiveSample& sample = m.samples[k];
      points.push_back({.pose = {.x_m = x0 + sample.x_m, .y_m = y0 + sample.y_m, .theta_rad = sample.theta_rad},
                        .steering_rad = sample.steering_rad,
                        .reverse = m.reverse});
    }
  }
  return points;
}

}  // namespace apple::nav
