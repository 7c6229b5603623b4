#include "apple/nav/lattice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>

#include "apple/core/pose2.hpp"

namespace apple::nav {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// With a footprint that is not mirror-symmetric (an arm standing out to the right), whose swept
/// cells a reflection of the lattice must not mirror.
Footprint one_sided_footprint() {
  Footprint f = unloaded_footprint();
  f.name = "one-sided";
  f.parts.push_back({.x_min_m = 0.0, .x_max_m = 0.55, .y_min_m = -0.7, .y_max_m = -0.2});
  return f;
}

const PrimitiveSet& coarse_set() {
  static const PrimitiveSet set = generate_primitives({}, {}, {}, {unloaded_footprint(), loaded_footprint(), one_sided_footprint()});
  return set;
}

const PrimitiveSet& fine_set() {
  static const PrimitiveSet set = generate_primitives(fine_lattice_config(), {}, {}, {unloaded_footprint()});
  return set;
}

bool contains(const std::vector<CellRun>& runs, int x, int y) {
  return std::any_of(runs.begin(), runs.end(), [&](const CellRun& r) { return r.dy == y && x >= r.dx_begin && x < r.dx_end; });
}

TEST(LatticeHeadings, AreTheGridDirectionsInOrder) {
  for (const int headings : {8, 16}) {
    double previous = -1.0;
    for (int h = 0; h < headings; ++h) {
      const double angle = heading_angle_rad(h, headings);
      EXPECT_GT(angle, previous) << headings << " headings, index " << h;
      EXPECT_LT(angle, kTwoPi);
      previous = angle;
      EXPECT_EQ(nearest_heading(angle, headings), h);
      EXPECT_EQ(nearest_heading(angle + kTwoPi, headings), h);
      EXPECT_EQ(nearest_heading(angle + 0.05, headings), h);
    }
  }
  EXPECT_EQ(heading_vector(1, 16).x, 2);
  EXPECT_EQ(heading_vector(1, 16).y, 1);
  EXPECT_EQ(heading_vector(5, 16).x, -1);
  EXPECT_EQ(heading_vector(5, 16).y, 2);
}

/// Every property a primitive must have, for one set.
void expect_valid_primitives(const PrimitiveSet& set) {
  const LatticeConfig& config = set.config;
  const double res = config.resolution_m;
  ASSERT_EQ(set.heading_begin.size(), static_cast<std::size_t>(config.headings) + 1);
  for (int h = 0; h < config.headings; ++h) {
    EXPECT_LT(set.heading_begin[h], set.heading_begin[h + 1]) << "heading " << h << " has no primitive";
  }
  for (std::size_t i = 0; i < set.primitives.size(); ++i) {
    const MotionPrimitive& p = set.primitives[i];
    SCOPED_TRACE(testing::Message() << "primitive " << i << ": heading " << p.start_heading << " -> " << p.end_heading << ", ("
                                    << p.dx << ", " << p.dy << ")" << (p.reverse ? " reverse" : ""));
    ASSERT_GE(p.samples.size(), 2u);
    EXPECT_GE(static_cast<int>(i), set.heading_begin[p.start_heading]);
    EXPECT_LT(static_cast<int>(i), set.heading_begin[p.start_heading + 1]);
    // Starts at its state, ends on the lattice at its end state, wheel straight at both.
    const PrimitiveSample& first = p.samples.front();
    const PrimitiveSample& last = p.samples.back();
    EXPECT_NEAR(first.x_m, 0.0, 1e-12);
    EXPECT_NEAR(first.y_m, 0.0, 1e-12);
    EXPECT_NEAR(first.theta_rad, heading_angle_rad(p.start_heading, config.headings), 1e-9);
    EXPECT_NEAR(last.x_m, p.dx * res, 1e-8);
    EXPECT_NEAR(last.y_m, p.dy * res, 1e-8);
    EXPECT_NEAR(wrap_angle(last.theta_rad - heading_angle_rad(p.end_heading, config.headings)), 0.0, 1e-8);
    EXPECT_NEAR(first.steering_rad, 0.0, 1e-9);
    EXPECT_NEAR(last.steering_rad, 0.0, 1e-9);
    EXPECT_NEAR(last.s_m, p.length_m, 1e-12);
    EXPECT_GE(p.cost, p.length_m * (p.reverse ? config.reverse_cost_factor : 1.0) - 1e-12);
    EXPECT_GE(p.length_m, std::hypot(p.dx, p.dy) * res - 1e-9);
    // Feasible: within the steering limit, drivable at the design speed within the steering rate
    // and centripetal limits, and its own top speed keeps them too. Measured on the samples.
    EXPECT_GE(p.max_speed_m_s, std::min(config.design_speed_m_s, set.limits.max_reverse_speed_m_s));
    double phi_max = 0.0;
    for (std::size_t k = 0; k + 1 < p.samples.size(); ++k) {
      const PrimitiveSample& a = p.samples[k];
      const PrimitiveSample& b = p.samples[k + 1];
      const double ds = b.s_m - a.s_m;
      ASSERT_GT(ds, 0.0);
      EXPECT_LE(ds, config.sample_spacing_m + 1e-12);
      phi_max = std::max(phi_max, std::abs(b.steering_rad));
      // Steering rate at the top speed: |dphi/ds| v <= rate (a chord of the sampled angle).
      EXPECT_LE(std::abs(b.steering_rad - a.steering_rad) / ds * p.max_speed_m_s, set.limits.max_steering_rate_rad_s * 1.01);
      // Centripetal acceleration v^2 tan(phi) / L at the top speed.
      EXPECT_LE(p.max_speed_m_s * p.max_speed_m_s * std::abs(std::tan(b.steering_rad)) / set.geometry.wheelbase_m,
                set.limits.max_centripetal_m_s2 * 1.001);
      // The tricycle's kinematics between the samples: the heading turns by the integral of
      // tan(phi) / L (trapezoid), and the position moves along the mean heading, the way driven.
      // Backwards, the same steering turns the other way.
      const double direction = p.reverse ? -1.0 : 1.0;
      const double turn = direction * 0.5 * (std::tan(a.steering_rad) + std::tan(b.steering_rad)) / set.geometry.wheelbase_m * ds;
      EXPECT_NEAR(b.theta_rad - a.theta_rad, turn, 2e-4);
      // The mean heading's error: ds dtheta^2 / 8 for a heading linear in s, plus ds^2 dkappa / 8
      // where the curvature changes by dkappa over the step (twice that allowed).
      const double mean = 0.5 * (a.theta_rad + b.theta_rad);
      const double dtheta = b.theta_rad - a.theta_rad;
      const double dkappa = (std::tan(b.steering_rad) - std::tan(a.steering_rad)) / set.geometry.wheelbase_m;
      const double tolerance = ds * (dtheta * dtheta + std::abs(dkappa) * ds) / 4.0 + 1e-9;
      EXPECT_NEAR(b.x_m - a.x_m, direction * ds * std::cos(mean), tolerance);
      EXPECT_NEAR(b.y_m - a.y_m, direction * ds * std::sin(mean), tolerance);
    }
    EXPECT_LE(phi_max, config.max_steering_rad + 1e-9);
    EXPECT_NEAR(phi_max, p.max_abs_steering_rad, 0.02);
    ASSERT_EQ(p.swept.size(), set.footprints.size());
  }
}

TEST(Lattice, EveryPrimitiveIsFeasibleAndEndsOnTheLattice) { expect_valid_primitives(coarse_set()); }

TEST(Lattice, TheFineDockingSetIsFeasibleAndEndsOnItsLattice) {
  EXPECT_DOUBLE_EQ(fine_set().config.resolution_m, 0.1);
  expect_valid_primitives(fine_set());
}

TEST(Lattice, AnEightHeadingSetIsFeasibleAndEndsOnItsLattice) {
  expect_valid_primitives(generate_primitives({.headings = 8, .max_heading_change = 2}, {}, {}, {loaded_footprint()}));
}

TEST(Lattice, EachHeadingHasStraightTurningAndReverseMotions) {
  const PrimitiveSet& set = coarse_set();
  for (int h = 0; h < set.config.headings; ++h) {
    std::set<std::tuple<int, bool>> changes;  // (heading change, reverse)
    int straight_forward = 0;
    for (int i = set.heading_begin[h]; i < set.heading_begin[h + 1]; ++i) {
      const MotionPrimitive& p = set.primitives[i];
      int change = ((p.end_heading - p.start_heading) % 16 + 16) % 16;
      if (change > 8) change -= 16;
      changes.insert({change, p.reverse});
      const GridVector u = heading_vector(h, 16);
      if (!p.reverse && change == 0 && p.dx * u.y == p.dy * u.x) ++straight_forward;
    }
    EXPECT_EQ(straight_forward, 3) << "heading " << h;
    for (int change = -4; change <= 4; ++change) {
      EXPECT_TRUE(changes.count({change, false})) << "heading " << h << ": no forward change " << change;
      EXPECT_TRUE(changes.count({change, true})) << "heading " << h << ": no reverse change " << change;
    }
  }
}

TEST(Lattice, TheSetIsSymmetricUnderTheGridsQuarterTurn) {
  // Rotating a heading-h primitive by 90 degrees gives a heading h+4 primitive of the same length.
  const PrimitiveSet& set = coarse_set();
  for (const MotionPrimitive& p : set.primitives) {
    const int h = (p.start_heading + 4) % 16;
    bool found = false;
    for (int i = set.heading_begin[h]; i < set.heading_begin[h + 1] && !found; ++i) {
      const MotionPrimitive& q = set.primitives[i];
      found = q.dx == -p.dy && q.dy == p.dx && q.reverse == p.reverse && q.end_heading == (p.end_heading + 4) % 16 &&
              std::abs(q.length_m - p.length_m) < 1e-12;
    }
    EXPECT_TRUE(found) << "heading " << p.start_heading << " (" << p.dx << ", " << p.dy << ") has no rotated image";
  }
}

TEST(Lattice, SweptCellsCoverTheFootprintAlongTheMotion) {
  // Points drawn inside each footprint rectangle at poses interpolated anywhere along the path fall
  // in swept cells (the check is conservative), and no swept cell lies farther from the path than
  // the footprint reaches.
  const PrimitiveSet& set = coarse_set();
  const double cell = set.collision_cell_m();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t i = 0; i < set.primitives.size(); i += 7) {
    const MotionPrimitive& p = set.primitives[i];
    for (std::size_t f = 0; f < set.footprints.size(); ++f) {
      const Footprint& footprint = set.footprints[f];
      for (int trial = 0; trial < 300; ++trial) {
        const double t = unit(rng) * static_cast<double>(p.samples.size() - 1);
        const auto k = std::min(static_cast<std::size_t>(t), p.samples.size() - 2);
        const double w = t - static_cast<double>(k);
        const PrimitiveSample& a = p.samples[k];
        const PrimitiveSample& b = p.samples[k + 1];
        const double x = a.x_m + w * (b.x_m - a.x_m);
        const double y = a.y_m + w * (b.y_m - a.y_m);
        const double theta = a.theta_rad + w * (b.theta_rad - a.theta_rad);
        const Rectangle& r = footprint.parts[static_cast<std::size_t>(trial) % footprint.parts.size()];
        const double bx = r.x_min_m + unit(rng) * (r.x_max_m - r.x_min_m);
        const double by = r.y_min_m + unit(rng) * (r.y_max_m - r.y_min_m);
        const double px = x + std::cos(theta) * bx - std::sin(theta) * by;
        const double py = y + std::sin(theta) * bx + std::cos(theta) * by;
        EXPECT_TRUE(contains(p.swept[f], static_cast<int>(std::floor(px / cell)), static_cast<int>(std::floor(py / cell))))
            << "primitive " << i << ", footprint " << footprint.name << ": point (" << px << ", " << py << ") not swept";
      }
      const double reach = footprint_radius_m(footprint) + 2.0 * cell;
      for (const CellRun& run : p.swept[f]) {
        for (int cx = run.dx_begin; cx < run.dx_end; ++cx) {
          const double x = (cx + 0.5) * cell;
          const double y = (run.dy + 0.5) * cell;
          double nearest = 1e9;
          for (const PrimitiveSample& s : p.samples) nearest = std::min(nearest, std::hypot(x - s.x_m, y - s.y_m));
          EXPECT_LE(nearest, reach) << "primitive " << i << ": cell (" << cx << ", " << run.dy << ") is out of the footprint's reach";
        }
      }
    }
  }
}

TEST(Lattice, SweptCellsOfAStandingFootprintAreItsRectangleGrownByLessThanACell) {
  const std::vector<PrimitiveSample> standing{{.s_m = 0.0}};
  const std::vector<CellRun> runs = swept_cells(standing, unloaded_footprint(), 0.1);
  // x in [-0.2, 1.9], y in [-0.3, 0.3]: cells -2..18 by -3..2, plus at most one ring for the margin.
  int cells = 0;
  for (const CellRun& r : runs) cells += r.dx_end - r.dx_begin;
  EXPECT_GE(cells, 21 * 6);
  EXPECT_LE(cells, 23 * 8);
  EXPECT_TRUE(contains(runs, -2, -3));
  EXPECT_TRUE(contains(runs, 18, 2));
}

TEST(Lattice, BadConfigurationsAreRefusedNamingTheField) {
  auto message = [](const LatticeConfig& config) {
    try {
      (void)generate_primitives(config, {}, {}, {unloaded_footprint()});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message({.headings = 12}).find("headings"), std::string::npos);
  EXPECT_NE(message({.resolution_m = -0.2}).find("resolution_m"), std::string::npos);
  EXPECT_NE(message({.design_speed_m_s = std::nan("")}).find("design_speed_m_s"), std::string::npos);
  EXPECT_NE(message({.max_heading_change = 5}).find("max_heading_change"), std::string::npos);
  EXPECT_THROW((void)generate_primitives({}, {}, {}, {}), std::invalid_argument);
  EXPECT_THROW((void)generate_primitives({}, {}, {}, {Footprint{.name = "flat", .parts = {{0.0, 1.0, 0.2, 0.2}}}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace apple::nav
