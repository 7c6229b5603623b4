#pragma once
// Where the arm reaches goods from where the truck stands: a grid over the truck base frame's floor
// plane that holds, for a good of one kind standing on a support of one height, how far the wrist
// would be from the shoulder when the pick skill grasps it there (its own test, rank_targets of
// targets.hpp, on the good alone: approached from the side facing the shoulder, the wrist behind the
// palm at the grasp interval's centre). A good is reachable where that distance lies within the
// skill's wrist reach (0.43 to 0.78 m), with a margin for the stand's and the detection's errors.
// It is the skill's own geometric test, not a kinematic rehearsal: a good it calls reachable can
// still be refused by the rehearsal (joint limits, the arm's own links).

#include <Eigen/Core>

#include <vector>

#include "apple/catalog/catalog.hpp"
#include "apple/grasp/interval.hpp"
#include "apple/skills/pick_place_config.hpp"

namespace apple::skills {

struct ReachMapConfig {
  double cell_m = 0.02;
  Eigen::Vector2d min_m{-1.2, -1.6};  // base frame: the arm is mounted to the right of the truck
  Eigen::Vector2d max_m{1.8, 1.0};
};

class ReachMap {
 public:
  /// The map for `goods` standing on a support at `support_z_m` (base frame), the arm's shoulder at
  /// `p_shoulder` (base frame), with the skill's interval, fingers and target test. Throws
  /// std::invalid_argument for a cell not > 0 or an empty extent.
  ReachMap(const Eigen::Vector3d& p_shoulder, const catalog::GoodsGeometry& goods, double support_z_m, const grasp::CylinderIntervalConfig& interval,
           const catalog::FingerGeometry& fingers, const TargetConfig& target, const ReachMapConfig& config = {});

  /// The wrist's distance from the shoulder for a good at `p_base` (its axis, base frame, m), or NaN
  /// outside the map or where the skill would not grasp it for another reason than reach.
  [[nodiscard]] double wrist_reach_m(const Eigen::Vector2d& p_base) const;
  /// How far inside the wrist reach's window a good at `p_base` is: the smaller distance of its
  /// wrist reach from either end (negative outside the window, NaN where wrist_reach_m is).
  [[nodiscard]] double margin_m(const Eigen::Vector2d& p_base) const;
  /// Whether a good at `p_base` is within the wrist reach by at least `margin_m` at both ends.
  [[nodiscard]] bool reachable(const Eigen::Vector2d& p_base, double margin_m = 0.0) const;
  /// The area of the map's cells that are reachable with `margin_m` (m^2).
  [[nodiscard]] double reachable_area_m2(double margin_m = 0.0) const;

  [[nodiscard]] const ReachMapConfig& config() const { return config_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

 private:
  ReachMapConfig config_;
  TargetConfig target_;
  int width_ = 0, height_ = 0;
  std::vector<float> reach_m_;  // (height x width), NaN where the skill would not grasp
};

}  // namespace apple::skills
