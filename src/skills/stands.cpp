#include "apple/skills/stands.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace apple::skills {
namespace {

struct Candidate {
  Stand stand;
  double along_m = 0.0;   // position along its side
  std::vector<int> goods;  // every good it covers
};

Eigen::Vector2d in_base(const Pose2& stand, const Eigen::Vector2d& p_map) {
  const Pose2 p = relative_pose(stand, {p_map.x(), p_map.y(), 0.0});
  return {p.x_m, p.y_m};
}

}  // namespace

std::vector<int> covered_goods(const Pose2& stand, std::span<const Eigen::Vector2d> goods, const ReachMap& reach, double margin_m) {
  std::vector<int> covered;
  for (std::size_t i = 0; i < goods.size(); ++i) {
    if (reach.reachable(in_base(stand, goods[i]), margin_m)) covered.push_back(static_cast<int>(i));
  }
  return covered;
}

StandPlan choose_stands(const Pose2& pallet, const catalog::PalletGeometry& geometry, std::span<const Eigen::Vector2d> goods,
                        const ReachMap& reach, double right_extent_m, const StandConfig& config,
                        const std::function<bool(const Pose2&)>& stand_free) {
  if (!(config.step_m > 0.0) || !(config.standoff_step_m > 0.0) || config.standoff_range_m < 0.0 || config.clearance_m < 0.0 ||
      config.overhang_m < 0.0) {
    throw std::invalid_argument(fmt::format("choose_stands: step {} m, standoff step {} m, range {} m, clearance {} m, overhang {} m: "
                                            "expected steps > 0 and the rest >= 0",
                                            config.step_m, config.standoff_step_m, config.standoff_range_m, config.clearance_m,
                                            config.overhang_m));
  }
  // The candidates: for each side, its outward normal n and the truck's heading t along it (the
  // truck's left is n, so the pallet is on its right), at each standoff and along-side position.
  const double hx = 0.5 * geometry.length_m, hy = 0.5 * geometry.width_m;
  const std::array<Eigen::Vector2d, 4> normals = {Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1), Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0)};
  const double c = std::cos(pallet.theta_rad), s = std::sin(pallet.theta_rad);
  const auto to_map = [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y()); };
  std::vector<Candidate> candidates;
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d n = normals[static_cast<std::size_t>(side)];
    const Eigen::Vector2d t(n.y(), -n.x());
    const double across = side < 2 ? hy : hx, along = side < 2 ? hx : hy;
    const Eigen::Vector2d heading = to_map(t);
    for (double extra = 0.0; extra <= config.standoff_range_m + 1e-9; extra += config.standoff_step_m) {
      const double standoff = across + right_extent_m + config.clearance_m + extra;
      for (double u = -along - config.overhang_m; u <= along + config.overhang_m + 1e-9; u += config.step_m) {
        const Eigen::Vector2d p = Eigen::Vector2d(pallet.x_m, pallet.y_m) + to_map(standoff * n + u * t);
        Candidate candidate{.stand = {.pose = {p.x(), p.y(), std::atan2(heading.y(), heading.x())}, .side = side, .goods = {}}, .along_m = u,
                            .goods = {}};
        if (stand_free && !stand_free(candidate.stand.pose)) continue;
        candidate.goods = covered_goods(candidate.stand.pose, goods, reach, config.reach_margin_m);
        if (!candidate.goods.empty()) candidates.push_back(std::move(candidate));
      }
    }
  }

  // Greedy cover: the candidate with the most goods still to cover; on a tie the side of the last
  // stand (no drive round the pallet), then the larger least margin of the goods it adds.
  StandPlan plan;
  std::vector<char> covered(goods.size(), 0);
  std::vector<std::pair<Candidate*, std::vector<int>>> chosen;
  int last_side = -1;
  for (;;) {
    Candidate* best = nullptr;
    std::vector<int> best_new;
    double best_margin = -1.0;
    for (Candidate& candidate : candidates) {
      std::vector<int> fresh;
      for (const int g : candidate.goods) {
        if (covered[static_cast<std::size_t>(g)] == 0) fresh.push_back(g);
      }
      if (fresh.empty()) continue;
      double margin = 1e9;
      for (const int g : fresh) margin = std::min(margin, reach.margin_m(in_base(candidate.stand.pose, goods[static_cast<std::size_t>(g)])));
      const bool more = best == nullptr || fresh.size() > best_new.size();
      const bool same_count = best != nullptr && fresh.size() == best_new.size();
      const bool better_side = same_count && candidate.stand.side == last_side && best->stand.side != last_side;
      const bool same_side = same_count && (candidate.stand.side == last_side) == (best->stand.side == last_side);
      if (more || better_side || (same_side && margin > best_margin)) {
        best = &candidate;
        best_new = std::move(fresh);
        best_margin = margin;
      }
    }
    if (best == nullptr) break;
    for (const int g : best_new) covered[static_cast<std::size_t>(g)] = 1;
    last_side = best->stand.side;
    chosen.emplace_back(best, std::move(best_new));
  }
  // Driving order: the sides in the order they were first chosen, along each side in its heading.
  std::vector<int> side_order;
  for (const auto& [candidate, fresh] : chosen) {
    if (std::find(side_order.begin(), side_order.end(), candidate->stand.side) == side_order.end()) side_order.push_back(candidate->stand.side);
  }
  std::stable_sort(chosen.begin(), chosen.end(), [&](const auto& a, const auto& b) {
    const auto rank = [&](int side) { return std::find(side_order.begin(), side_order.end(), side) - side_order.begin(); };
    if (a.first->stand.side != b.first->stand.side) return rank(a.first->stand.side) < rank(b.first->stand.side);
    return a.first->along_m < b.first->along_m;
  });
  for (auto& [candidate, fresh] : chosen) {
    Stand stand = candidate->stand;
    std::sort(fresh.begin(), fresh.end());
    stand.goods = std::move(fresh);
    plan.stands.push_back(std::move(stand));
  }
  for (std::size_t g = 0; g < goods.size(); ++g) {
    if (covered[g] == 0) plan.unreachable.push_back(static_cast<int>(g));
  }
  return plan;
}

}  // namespace apple::skills
