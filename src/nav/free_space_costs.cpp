#include "apple/nav/free_space_costs.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace apple::nav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct HeapEntry {
  double key;
  std::size_t state;
  bool operator>(const HeapEntry& other) const { return key > other.key; }
};

/// Every primitive's image under each symmetry is a primitive of the same cost.
bool maps_onto_itself(const PrimitiveSet& set) {
  const int headings = set.config.headings;
  std::map<std::tuple<int, int, int, int, bool>, double> by_motion;
  for (const MotionPrimitive& m : set.primitives) by_motion[{m.start_heading, m.end_heading, m.dx, m.dy, m.reverse}] = m.cost;
  for (int h = 0; h < headings; ++h) {
    const GridSymmetry symmetry = base_heading_of(h, headings).symmetry;
    for (const MotionPrimitive& m : set.primitives) {
      const GridVector d = symmetry.apply({m.dx, m.dy});
      const auto image = by_motion.find({symmetry.apply_to_heading(m.start_heading, headings),
                                         symmetry.apply_to_heading(m.end_heading, headings), d.x, d.y, m.reverse});
      if (image == by_motion.end() || std::abs(image->second - m.cost) > 1e-9 * m.cost) return false;
    }
  }
  return true;
}

}  // namespace

FreeSpaceCosts::FreeSpaceCosts(const PrimitiveSet& set, double window_m)
    : set_(&set), resolution_m_(set.config.resolution_m), headings_(set.config.headings) {
  if (!(window_m >= 0.0) || !std::isfinite(window_m)) {
    throw std::invalid_argument(fmt::format("FreeSpaceCosts: the window must be finite and >= 0, got {} m", window_m));
  }
  window_ = static_cast<int>(std::ceil(window_m / set.config.resolution_m));
  symmetric_ = maps_onto_itself(set);
  for (int h = 0; h < headings_; ++h) {
    if (!symmetric_ || base_heading_of(h, headings_).base == h) tables_.emplace(h, table_to(h));
  }
}

std::vector<double> FreeSpaceCosts::table_to(int goal_heading) const {
  // Backward Dijkstra from (0, 0, goal_heading) over the window, no obstacles.
  std::vector<std::vector<int>> ending(static_cast<std::size_t>(headings_));
  for (std::size_t p = 0; p < set_->primitives.size(); ++p) {
    ending[static_cast<std::size_t>(set_->primitives[p].end_heading)].push_back(static_cast<int>(p));
  }
  const int side = 2 * window_ + 1;
  std::vector<double> cost(static_cast<std::size_t>(side) * static_cast<std::size_t>(side) * static_cast<std::size_t>(headings_), kInf);
  std::vector<HeapEntry> open{{0.0, index(0, 0, goal_heading)}};
  cost[index(0, 0, goal_heading)] = 0.0;
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), std::greater<>());
    const HeapEntry e = open.back();
    open.pop_back();
    if (e.key > cost[e.state]) continue;
    const auto h = static_cast<int>(e.state % static_cast<std::size_t>(headings_));
    const auto cell = static_cast<int>(e.state / static_cast<std::size_t>(headings_));
    const int dx = cell % side - window_;
    const int dy = cell / side - window_;
    for (const int p : ending[static_cast<std::size_t>(h)]) {
      const MotionPrimitive& m = set_->primitives[static_cast<std::size_t>(p)];
      const int px = dx - m.dx;
      const int py = dy - m.dy;
      if (std::abs(px) > window_ || std::abs(py) > window_) continue;
      const std::size_t i = index(px, py, m.start_heading);
      const double c = e.key + m.cost;
      if (c < cost[i]) {
        cost[i] = c;
        open.push_back({c, i});
        std::push_heap(open.begin(), open.end(), std::greater<>());
      }
    }
  }
  return cost;
}

FreeSpaceCosts::ToGoal FreeSpaceCosts::to_goal(int goal_heading) const {
  ToGoal view;
  view.costs_ = this;
  if (symmetric_) {
    const BaseHeading b = base_heading_of(goal_heading, headings_);
    view.table_ = &tables_.at(b.base);
    view.to_table_ = b.symmetry.inverse();
  } else {
    view.table_ = &tables_.at(goal_heading);
  }
  for (int h = 0; h < headings_; ++h) view.heading_to_table_.push_back(view.to_table_.apply_to_heading(h, headings_));
  return view;
}

}  // namespace apple::nav
