#pragma once
// The truck's motion planner (docs/nav.md, "Lattice planner"): ARA* over the state lattice of a
// PrimitiveSet (lattice.hpp) on a collision grid aligned with it. A path is a chain of primitives
// whose swept cells are all free. The heuristic is the larger of two lower bounds on the cost to
// go: the free-space lattice cost (a table, by Dijkstra from the goal over the lattice without
// obstacles, within a window around the goal) and the obstacle-aware 2D distance (Dijkstra over
// the collision grid's free cells from the goal). ARA* starts with the heuristic inflated by
// epsilon (the authors' 3.0, lowered by 0.2 per round) and improves the path while the time
// budget lasts; the result says which epsilon it is within of the optimum.

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

#include "apple/core/pose2.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/free_space_costs.hpp"
#include "apple/nav/lattice.hpp"

namespace apple::nav {

struct LatticeState {
  int x = 0;        // lattice grid point
  int y = 0;
  int heading = 0;  // index into the set's headings
  friend bool operator==(const LatticeState&, const LatticeState&) = default;
};

struct PlannerConfig {
  int footprint = 0;               // index into the set's footprints (0: unloaded)
  double time_budget_s = 0.05;     // ARA* improves the path until this is spent
  double initial_epsilon = 3.0;    // heuristic inflation of the first round (the authors' ARA*)
  double epsilon_step = 0.2;       // lowered by this after each round, down to 1 (optimal)
  int max_expansions = 2000000;    // a bound on the work whatever the clock says
};

enum class [[nodiscard]] PlanStatus : std::uint8_t {
  kFound,          ///< a path; PlannedPath::epsilon says how close to optimal
  kNotFinite,      ///< a NaN or infinite start or goal
  kOutOfGrid,      ///< the start or the goal is off the collision grid
  kStartBlocked,   ///< the truck's footprint at the start overlaps a blocked cell
  kGoalBlocked,    ///< ... at the goal
  kUnreachable,    ///< the search ran out of states: no chain of primitives reaches the goal
  kBudgetSpent,    ///< the time budget or max_expansions ended the first round before any path
};

[[nodiscard]] const char* to_string(PlanStatus status);

struct PlannedPath {
  PlanStatus status = PlanStatus::kUnreachable;
  LatticeState start;                 // the lattice states the poses were snapped to
  LatticeState goal;
  std::vector<LatticeState> states;   // start ... goal (empty unless kFound)
  std::vector<int> primitives;        // (states - 1) index into the set's primitives
  double cost = 0.0;                  // sum of the primitives' costs
  double length_m = 0.0;
  int reversals = 0;                  // changes between forward and reverse driving
  double epsilon = 0.0;               // cost <= epsilon * optimal cost (1: optimal)
  int expansions = 0;                 // over all rounds
  double seconds = 0.0;               // wall time of plan()
  double first_path_seconds = 0.0;    // when the first round found a path (its epsilon: initial_epsilon)
  int first_path_expansions = 0;
};

/// The map-frame poses along `path` (the primitives' samples, each after the first primitive
/// without its repeated first sample), with their steering angle and direction of travel.
struct PathPoint {
  Pose2 pose;
  double steering_rad = 0.0;
  bool reverse = false;
};
[[nodiscard]] std::vector<PathPoint> path_points(const PlannedPath& path, const PrimitiveSet& set, const CollisionGrid& grid);

/// Plans on one collision grid. Model / workspace: the set and the grid are held by reference
/// and must outlive the planner; plan() reuses the search's buffers.
class LatticePlanner {
 public:
  /// `costs`: the free-space cost tables of `set` (free_space_costs.hpp), shared by the planners
  /// of several grids (a shared_ptr because they outlive any one planner); null builds them here
  /// with the default 10 m window (0.4 s). Throws std::invalid_argument if the grid's cell is not
  /// the set's collision cell, the costs are of another set, the footprint index is out of range
  /// or the configuration is out of range.
  LatticePlanner(const PrimitiveSet& set, const CollisionGrid& grid, const PlannerConfig& config = {},
                 std::shared_ptr<const FreeSpaceCosts> costs = nullptr);
  ~LatticePlanner();
  LatticePlanner(LatticePlanner&&) noexcept;
  LatticePlanner& operator=(LatticePlanner&&) noexcept;

  /// The lattice state nearest to `pose` (map frame); may lie outside the grid.
  [[nodiscard]] LatticeState snap(const Pose2& pose) const;
  /// The map-frame pose of a lattice state.
  [[nodiscard]] Pose2 pose_of(const LatticeState& state) const;
  /// Whether the footprint at `state` overlaps a blocked cell (or leaves the grid).
  [[nodiscard]] bool is_blocked(const LatticeState& state) const;

  /// A path from the lattice state nearest to `start` to the one nearest to `goal`.
  [[nodiscard]] PlannedPath plan(const Pose2& start, const Pose2& goal);

  /// The grid changed in place (a person or a pallet in the way): cached heuristics are dropped.
  void grid_changed();

  struct Search;

 private:
  std::unique_ptr<Search> search_;
};

}  // namespace apple::nav
