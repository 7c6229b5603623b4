// The reach map against the skill's own target test, and the stand choice on seeded storage
// layouts: every good is covered at one stand that reaches it, a good is called unreachable only
// when no stand along any side reaches it, and on small layouts the greedy choice needs no more
// stands than an exhaustive search over the same candidates.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "apple/perception/detector.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/robot/model.hpp"
#include "apple/skills/pick_place_config.hpp"
#include "apple/skills/stands.hpp"
#include "apple/skills/targets.hpp"

namespace apple::skills {
namespace {

const catalog::Catalog kCatalog = catalog::load_catalog(std::string(APPLE_SOURCE_ROOT) + "/models/apple/catalog.yaml");
const PickPlaceConfig kSkill;

Eigen::Vector3d shoulder() {
  const robot::Model model = robot::Model::from_urdf_file(std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf");
  robot::KinematicsData kinematics(model);
  robot::forward_kinematics(model, JointVector::Zero(model.dof()), kinematics);
  return kinematics.T_root_link[static_cast<std::size_t>(model.link_index(kCatalog.arm.shoulder_link))].translation();
}

const catalog::GoodsGeometry& bottle() { return kCatalog.goods_type("bottle"); }
const double kDeckTop = kCatalog.pallet("eur").height_m;

const ReachMap& bottle_map() {
  static const ReachMap map(shoulder(), bottle(), kDeckTop, kSkill.interval, kCatalog.gripper.fingers, kSkill.target);
  return map;
}

// The skill's test on one good at `p` (base frame), its reach window open: the wrist's distance.
double direct_reach(const Eigen::Vector2d& p) {
  TargetConfig open = kSkill.target;
  open.min_wrist_reach_m = 0.0;
  open.max_wrist_reach_m = 1e9;
  perception::DetectedCylinder good;
  good.radius = bottle().radius_m;
  good.height = bottle().height_m;
  good.center = Eigen::Vector3d(p.x(), p.y(), kDeckTop + 0.5 * bottle().height_m);
  const std::vector<Candidate> ranked = rank_targets(std::span(&good, 1), shoulder(), {}, kSkill.interval, kCatalog.gripper.fingers, open);
  return ranked.front().reason == Reason::kNone ? ranked.front().wrist_reach_m : std::nan("");
}

TEST(ReachMap, AgreesWithTheSkillsOwnTestBetweenItsCells) {
  const ReachMap& map = bottle_map();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> x(map.config().min_m.x(), map.config().max_m.x());
  std::uniform_real_distribution<double> y(map.config().min_m.y(), map.config().max_m.y());
  int reachable = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p(x(rng), y(rng));
    const double direct = direct_reach(p);
    const double mapped = map.wrist_reach_m(p);
    ASSERT_EQ(std::isnan(direct), std::isnan(mapped)) << p.transpose();
    // A cell is 2 cm wide; the wrist's distance changes by at most the distance moved (plus the
    // approach direction's 1 deg sampling).
    if (!std::isnan(direct)) {
      EXPECT_NEAR(mapped, direct, 0.02 * std::numbers::sqrt2 + 0.01) << p.transpose();
    }
    reachable += map.reachable(p) ? 1 : 0;
  }
  EXPECT_GT(reachable, 100);
  EXPECT_TRUE(std::isnan(map.wrist_reach_m({10.0, 0.0})));
  std::printf("reachable with 3 cm of margin: %.2f m^2 of the %.1f m^2 mapped\n", map.reachable_area_m2(0.03),
              (map.config().max_m - map.config().min_m).prod());
}

// A EUR pallet of bottles on a grid at a random pose.
struct Layout {
  Pose2 pallet;
  std::vector<Eigen::Vector2d> goods;
};
Layout random_layout(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Layout layout{.pallet = {10.0 * unit(rng), 10.0 * unit(rng), 2.0 * std::numbers::pi * unit(rng)}, .goods = {}};
  const int rows = 2 + static_cast<int>(4 * unit(rng)), columns = 3 + static_cast<int>(5 * unit(rng));
  const double pitch = 0.07 + 0.1 * unit(rng);
  const double c = std::cos(layout.pallet.theta_rad), s = std::sin(layout.pallet.theta_rad);
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < columns; ++k) {
      const double u = std::clamp((k - 0.5 * (columns - 1)) * pitch, -0.55, 0.55), v = std::clamp((r - 0.5 * (rows - 1)) * pitch, -0.35, 0.35);
      layout.goods.emplace_back(layout.pallet.x_m + c * u - s * v, layout.pallet.y_m + s * u + c * v);
    }
  }
  return layout;
}

// Whether any stand beside the pallet (along a side, the pallet on the right, the outline clear of
// it), sampled every centimetre, reaches `good` with `margin_m`.
bool some_stand_reaches(const Pose2& pallet, const Eigen::Vector2d& good, double right_extent_m, const StandConfig& config, double margin_m) {
  for (const Eigen::Vector2d& n : {Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1), Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0)}) {
    const Eigen::Vector2d t(n.y(), -n.x());
    const double across = n.y() != 0.0 ? 0.4 : 0.6, along = n.y() != 0.0 ? 0.6 : 0.4;
    const double nearest = across + right_extent_m + config.clearance_m;
    for (double out = nearest; out <= nearest + config.standoff_range_m + 1e-9; out += 0.01) {
      for (double u = -along - config.overhang_m; u <= along + config.overhang_m + 1e-9; u += 0.01) {
        const Eigen::Vector2d p = out * n + u * t;
        const Pose2 stand = compose(pallet, {p.x(), p.y(), std::atan2(t.y(), t.x())});
        if (!covered_goods(stand, std::span(&good, 1), bottle_map(), margin_m).empty()) return true;
      }
    }
  }
  return false;
}

TEST(Stands, CoverEveryReachableGoodOnceAndNameTheRest) {
  const catalog::PalletGeometry& eur = kCatalog.pallet("eur");
  const StandConfig config;
  std::mt19937_64 rng(7);
  int unreachable = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Layout layout = random_layout(rng);
    // The arm folded for driving (0.7 m to the right), or something wide that keeps the truck off.
    const double right_extent = trial % 2 == 0 ? 0.7 : 1.15;
    const StandPlan plan = choose_stands(layout.pallet, eur, layout.goods, bottle_map(), right_extent, config);
    std::vector<int> times(layout.goods.size(), 0);
    for (const Stand& stand : plan.stands) {
      EXPECT_FALSE(stand.goods.empty());
      for (const int g : stand.goods) {
        ++times[static_cast<std::size_t>(g)];
        const Eigen::Vector2d& good = layout.goods[static_cast<std::size_t>(g)];
        EXPECT_FALSE(covered_goods(stand.pose, std::span(&good, 1), bottle_map(), config.reach_margin_m).empty()) << "trial " << trial;
      }
      // The pallet on the truck's right, the outline clear of its nearest corner.
      const Pose2 pallet_in_base = relative_pose(stand.pose, layout.pallet);
      EXPECT_LT(pallet_in_base.y_m, -(right_extent + config.clearance_m + 0.4 - 1e-9)) << "trial " << trial;
    }
    for (const int g : plan.unreachable) {
      EXPECT_EQ(times[static_cast<std::size_t>(g)], 0);
      // Sampled finer than the choice (and 5 mm more margin, for that sampling): nothing reaches it.
      EXPECT_FALSE(some_stand_reaches(layout.pallet, layout.goods[static_cast<std::size_t>(g)], right_extent, config, config.reach_margin_m + 0.005))
          << "trial " << trial << ", good " << g;
    }
    int covered = 0;
    for (const int t : times) {
      EXPECT_LE(t, 1);
      covered += t;
    }
    EXPECT_EQ(covered + static_cast<int>(plan.unreachable.size()), static_cast<int>(layout.goods.size()));
    unreachable += static_cast<int>(plan.unreachable.size());
    std::printf("trial %d (outline %.2f m to the right): %zu goods, %zu stands, %zu unreachable\n", trial, right_extent, layout.goods.size(),
                plan.stands.size(), plan.unreachable.size());
  }
  EXPECT_GT(unreachable, 0) << "the wider outline leaves some goods in the middle out of reach";
}

TEST(Stands, TheGreedyChoiceIsAsFewAsAnExhaustiveSearch) {
  const catalog::PalletGeometry& eur = kCatalog.pallet("eur");
  StandConfig config;
  config.standoff_range_m = 0.0;  // one standoff: the candidates are the positions along the side
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    // One row of bottles along the pallet's +y edge.
    const Pose2 pallet{0.0, 0.0, 0.0};
    std::vector<Eigen::Vector2d> goods;
    const int count = 4 + static_cast<int>(5 * unit(rng));
    for (int k = 0; k < count; ++k) goods.emplace_back(-0.55 + 1.1 * k / (count - 1), 0.33);
    const StandPlan plan = choose_stands(pallet, eur, goods, bottle_map(), 0.7, config);
    ASSERT_TRUE(plan.unreachable.empty());
    // The same candidates, by their definition: along each side, the pallet on the right, every
    // 2 cm (the pallet stands at the origin, unturned).
    std::vector<std::vector<int>> candidates;
    for (const Eigen::Vector2d& n : {Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1), Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0)}) {
      const Eigen::Vector2d t(n.y(), -n.x());
      const double across = n.y() != 0.0 ? 0.4 : 0.6, along = n.y() != 0.0 ? 0.6 : 0.4;
      for (double u = -along - config.overhang_m; u <= along + config.overhang_m + 1e-9; u += config.step_m) {
        const Eigen::Vector2d p = (across + 0.7 + config.clearance_m) * n + u * t;
        std::vector<int> c = covered_goods({p.x(), p.y(), std::atan2(t.y(), t.x())}, goods, bottle_map(), config.reach_margin_m);
        if (!c.empty()) candidates.push_back(std::move(c));
      }
    }
    const auto covers_all = [&](std::initializer_list<std::size_t> picked) {
      std::vector<char> hit(goods.size(), 0);
      for (const std::size_t i : picked) for (const int g : candidates[i]) hit[static_cast<std::size_t>(g)] = 1;
      return std::all_of(hit.begin(), hit.end(), [](char h) { return h != 0; });
    };
    std::size_t best = 4;
    for (std::size_t i = 0; i < candidates.size() && best > 1; ++i) {
      if (covers_all({i})) best = 1;
      for (std::size_t j = i + 1; j < candidates.size() && best > 2; ++j) {
        if (covers_all({i, j})) best = 2;
        for (std::size_t k = j + 1; k < candidates.size() && best > 3; ++k) {
          if (covers_all({i, j, k})) best = 3;
        }
      }
    }
    ASSERT_LE(best, 3U) << "trial " << trial;
    EXPECT_EQ(plan.stands.size(), best) << "trial " << trial << ", " << count << " goods";
  }
}

TEST(Stands, BadConfigurationIsRejected) {
  StandConfig config;
  config.step_m = 0.0;
  const std::vector<Eigen::Vector2d> goods = {{0.0, 0.0}};
  EXPECT_THROW((void)choose_stands({}, kCatalog.pallet("eur"), goods, bottle_map(), 0.7, config), std::invalid_argument);
  EXPECT_THROW(ReachMap(shoulder(), bottle(), kDeckTop, kSkill.interval, kCatalog.gripper.fingers, kSkill.target, {.cell_m = 0.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace apple::skills
