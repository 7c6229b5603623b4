#pragma once
// The lattice's cost to go where nothing is in the way: for every state within a window round a
// goal state, the cost of the cheapest chain of primitives to it inside the window, without
// obstacles; capped by what a chain leaving the window must cost, it is a lower bound on the cost
// of any path, so the lattice planner's heuristic near its goal (docs/nav.md,
// "Lattice planner"). It depends on the primitive set only, not on the map: build it once (about
// 0.4 s for the default set and a 10 m window) and share it among the planners of every grid.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <vector>

#include "apple/nav/lattice.hpp"

namespace apple::nav {

class FreeSpaceCosts {
 public:
  /// Tables by Dijkstra backwards from each goal heading over the window. A set that maps onto
  /// itself under the grid's 8 symmetries (a generated one) needs only its base headings' tables;
  /// a goal of another heading reads its base heading's table at the state mapped by the inverse
  /// symmetry. Holds `set` by reference: it must outlive this. Throws std::invalid_argument for a
  /// window not >= 0.
  explicit FreeSpaceCosts(const PrimitiveSet& set, double window_m = 10.0);

  /// The costs to one goal heading, as the planner's inner loop reads them.
  class ToGoal {
   public:
    /// A lower bound on the cost from the state `dx`, `dy` lattice cells from the goal (state minus
    /// goal) with heading `heading` to the goal, without obstacles: the table's cost, which counts
    /// only chains inside the window, capped by the least any chain leaving the window costs (out
    /// past its edge and back to the goal at its centre); 0 outside the window.
    [[nodiscard]] double cost(int dx, int dy, int heading) const {
      const GridVector d = to_table_.apply({dx, dy});
      const int window = costs_->window_;
      const int chebyshev = std::max(std::abs(d.x), std::abs(d.y));
      if (chebyshev > window) return 0.0;
      // Leaving the window means reaching Chebyshev distance window + 1, at least
      // (window + 1 - chebyshev) cells away, and coming back (window + 1) cells; cost >= length.
      const double leaving = (2.0 * (window + 1) - chebyshev) * costs_->resolution_m_;
      return std::min((*table_)[costs_->index(d.x, d.y, heading_to_table_[static_cast<std::size_t>(heading)])], leaving);
    }

   private:
    friend class FreeSpaceCosts;
    const FreeSpaceCosts* costs_ = nullptr;
    const std::vector<double>* table_ = nullptr;
    GridSymmetry to_table_;               // from goal-relative states to the table's
    std::vector<int> heading_to_table_;   // (headings)
  };
  [[nodiscard]] ToGoal to_goal(int goal_heading) const;

  /// The set these costs were built for.
  [[nodiscard]] const PrimitiveSet& set() const { return *set_; }
  /// Whether the set maps onto itself, so that the base headings' tables serve every goal.
  [[nodiscard]] bool symmetric() const { return symmetric_; }

 private:
  [[nodiscard]] std::size_t index(int dx, int dy, int heading) const {
    const auto side = static_cast<std::size_t>(2 * window_ + 1);
    return (static_cast<std::size_t>(dy + window_) * side + static_cast<std::size_t>(dx + window_)) * static_cast<std::size_t>(headings_) +
           static_cast<std::size_t>(heading);
  }
  [[nodiscard]] std::vector<double> table_to(int goal_heading) const;

  const PrimitiveSet* set_;
  int window_ = 0;  // lattice points each side of the goal
  double resolution_m_ = 0.2;
  int headings_ = 16;
  bool symmetric_ = false;
  std::map<int, std::vector<double>> tables_;  // by goal heading: base headings only when symmetric
};

}  // namespace apple::nav
