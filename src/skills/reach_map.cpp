#include "apple/skills/reach_map.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "apple/perception/detector.hpp"
#include "apple/skills/targets.hpp"

namespace apple::skills {

ReachMap::ReachMap(const Eigen::Vector3d& p_shoulder, const catalog::GoodsGeometry& goods, double support_z_m,
                   const grasp::CylinderIntervalConfig& interval, const catalog::FingerGeometry& fingers, const TargetConfig& target,
                   const ReachMapConfig& config)
    : config_(config), target_(target) {
  if (!(config.cell_m > 0.0) || !(config.max_m.x() > config.min_m.x()) || !(config.max_m.y() > config.min_m.y())) {
    throw std::invalid_argument(fmt::format("ReachMap: cell {} m over ({}, {}) to ({}, {}): expected a cell > 0 and a non-empty extent",
                                            config.cell_m, config.min_m.x(), config.min_m.y(), config.max_m.x(), config.max_m.y()));
  }
  width_ = static_cast<int>(std::ceil((config.max_m.x() - config.min_m.x()) / config.cell_m));
  height_ = static_cast<int>(std::ceil((config.max_m.y() - config.min_m.y()) / config.cell_m));
  reach_m_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), std::numeric_limits<float>::quiet_NaN());
  // The skill's own test on the good alone at every cell centre, with a reach window wide open so
  // that it reports the wrist's distance wherever it would grasp at all.
  TargetConfig open = target;
  open.min_wrist_reach_m = 0.0;
  open.max_wrist_reach_m = std::numeric_limits<double>::infinity();
  std::array<perception::DetectedCylinder, 1> good{};
  good[0].radius = goods.radius_m;
  good[0].height = goods.height_m;
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      const Eigen::Vector2d p = config.min_m + config.cell_m * Eigen::Vector2d(col + 0.5, row + 0.5);
      good[0].center = Eigen::Vector3d(p.x(), p.y(), support_z_m + 0.5 * goods.height_m);
      const std::vector<Candidate> ranked = rank_targets(good, p_shoulder, {}, interval, fingers, open);
      if (ranked.front().reason != Reason::kNone) continue;
      reach_m_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(col)] =
          static_cast<float>(ranked.front().wrist_reach_m);
    }
  }
}

double ReachMap::wrist_reach_m(const Eigen::Vector2d& p_base) const {
  const Eigen::Vector2d cell = (p_base - config_.min_m) / config_.cell_m;
  if (!(cell.x() >= 0.0 && cell.y() >= 0.0 && cell.x() < width_ && cell.y() < height_)) return std::numeric_limits<double>::quiet_NaN();
  return reach_m_[static_cast<std::size_t>(cell.y()) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(cell.x())];
}

double ReachMap::margin_m(const Eigen::Vector2d& p_base) const {
  const double reach = wrist_reach_m(p_base);
  return std::min(reach - target_.min_wrist_reach_m, target_.max_wrist_reach_m - reach);
}

bool ReachMap::reachable(const Eigen::Vector2d& p_base, double margin_m) const { return this->margin_m(p_base) >= margin_m; }

double ReachMap::reachable_area_m2(double margin_m) const {
  int cells = 0;
  for (const float reach : reach_m_) {
    cells += reach >= target_.min_wrist_reach_m + margin_m && reach <= target_.max_wrist_reach_m - margin_m ? 1 : 0;
  }
  return cells * config_.cell_m * config_.cell_m;
}

}  // namespace apple::skills
