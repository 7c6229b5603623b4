#pragma once
// Where the truck stands to pick a storage pallet's goods. From one stand the arm reaches a band
// of the pallet only (reach_map.hpp), so the truck moves along the pallet's sides: stands are truck
// poses beside a side, heading along it with the pallet on the right (the arm's side), the robot's
// outline clear of the pallet's edge; each covers the goods the reach map reaches from there.
// choose_stands picks stands that cover every good any stand can reach, greedily by the number of
// goods still to cover (ties: the side it is on, then the margin to the reach's limits), and orders
// them side by side along each side, so that moving between stands on a side is a straight drive.

#include <Eigen/Core>

#include <functional>
#include <span>
#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/core/pose2.hpp"
#include "apple/skills/reach_map.hpp"

namespace apple::skills {

struct StandConfig {
  double step_m = 0.02;            // candidate stands along a side this far apart
  double clearance_m = 0.2;        // the robot's outline from the pallet's edge, at the nearest
                                   // (a planner snapping its start to a 0.2 m lattice must still
                                   // find the truck free there)
  double standoff_range_m = 0.3;   // and up to this much farther out,
  double standoff_step_m = 0.05;   // in these steps
  double overhang_m = 1.0;         // candidates this far past the pallet's corners along a side
  double reach_margin_m = 0.03;    // a good counts as covered when reachable by this margin (the
                                   // stand's and the detection's errors)
};

struct Stand {
  Pose2 pose{};              // the truck's (map frame, the frame of the pallet and goods)
  int side = 0;              // 0: the pallet's +y side, 1: -y, 2: +x, 3: -x (pallet frame)
  std::vector<int> goods;    // indices of the goods it covers (each good at one stand)
};

struct StandPlan {
  std::vector<Stand> stands;     // in driving order: side by side, along each side
  std::vector<int> unreachable;  // goods no candidate stand covers
};

/// The stands for picking `goods` (their axes' positions, map frame) from the pallet at `pallet`
/// (centre and yaw, map frame) of `geometry`, with `reach` (for the goods' kind and the pallet's top),
/// the robot standing out `right_extent_m` to its right (the arm side; the truck's own half width
/// when the arm is folded inside it). `stand_free(pose)` may veto stands (a planner's footprint
/// test: a wall, another pallet). Throws std::invalid_argument for a step not > 0 or a negative
/// range or clearance.
[[nodiscard]] StandPlan choose_stands(const Pose2& pallet, const catalog::PalletGeometry& geometry, std::span<const Eigen::Vector2d> goods,
                                      const ReachMap& reach, double right_extent_m, const StandConfig& config = {},
                                      const std::function<bool(const Pose2&)>& stand_free = {});

/// The goods of `goods` that `reach` reaches with `margin_m` from `stand` (indices).
[[nodiscard]] std::vector<int> covered_goods(const Pose2& stand, std::span<const Eigen::Vector2d> goods, const ReachMap& reach, double margin_m);

}  // namespace apple::skills
