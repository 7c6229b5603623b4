// The pick recipes' geometry for a pre-shaped hand: the finger spheres follow the fingers at any
// opening, and a pre-shaped target's interval and pre-grasp point are the hand shape's.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "apple/catalog/catalog.hpp"
#include "apple/robot/model.hpp"
#include "apple/skills/pick_recipes.hpp"

namespace apple::skills {
namespace {

const std::string kRoot = APPLE_SOURCE_ROOT;
const catalog::Catalog kCatalog = catalog::load_catalog(kRoot + "/models/apple/catalog.yaml");

TEST(FingerSpheres, FullyOpenAreTheCataloguesAndPreShapedLieInsideTheFingers) {
  const robot::Model model = robot::Model::from_urdf_file(kRoot + "/models/apple/apple_iiwa14.urdf");
  const PickPlaceConfig config;
  const PickGeometry g = resolve_pick_geometry(model, kCatalog, config);
  const std::vector<control::LinkSphere> open = finger_spheres(g, 0.0);
  ASSERT_EQ(open.size(), g.open_fingers.size());
  for (std::size_t i = 0; i < open.size(); ++i) EXPECT_TRUE(open[i].center_link.isApprox(g.open_fingers[i].center_link));

  const catalog::FingerGeometry& f = g.fingers;
  for (const double theta : {0.8, 1.2, 1.4}) {
    const std::vector<control::LinkSphere> spheres = finger_spheres(g, theta);
    ASSERT_EQ(spheres.size(), open.size());
    for (const control::LinkSphere& s : spheres) {
      EXPECT_EQ(s.link, g.palm.link);
      EXPECT_DOUBLE_EQ(s.center_link.z(), 0.0);
      const double side = s.center_link.y() >= 0.0 ? 1.0 : -1.0;
      const Eigen::Vector2d d = s.center_link.head<2>() - Eigen::Vector2d(f.pivot_x_m, side * f.pivot_y_m);
      const Eigen::Vector2d u(std::sin(theta), side * std::cos(theta)), n(std::cos(theta), -side * std::sin(theta));
      // On the body's mid-line (between the pad and the back surfaces), within the finger's length,
      // as thick as the body.
      EXPECT_NEAR(d.dot(n), 0.5 * (f.pad_offset_m - f.back_offset_m), 1e-12);
      EXPECT_GT(d.dot(u), 0.0);
      EXPECT_LT(d.dot(u), f.finger_length_m);
      EXPECT_DOUBLE_EQ(s.radius, 0.5 * (f.pad_offset_m + f.back_offset_m));
    }
  }
}

TEST(MakePickTarget, APreShapedHandBringsItsOwnBandConeAndPreGraspPoint) {
  const PickPlaceConfig config;
  const Cylinder object{.base = Eigen::Vector3d(0.75, -1.1, 0.144), .axis = Eigen::Vector3d::UnitZ(), .radius = 0.033, .height = 0.25};
  const Eigen::Vector3d approach(0.0, 1.0, 0.0);
  const grasp::Sector sector{.direction = approach, .half_angle = 0.03};
  const HandShape hand{.pre_shape_rad = 1.25, .palm_inner_m = 0.24, .palm_outer_m = 0.25, .approach_half_angle_rad = 0.02,
                       .pre_grasp_palm_m = 0.36, .fingertip = true};
  const PickTarget t = make_pick_target(object, object.base, approach, sector, hand, false, config);
  EXPECT_NEAR(t.interval.inner_radius, 0.24, 1e-12);
  EXPECT_NEAR(t.interval.outer_radius, 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(t.interval.approach_half_angle, 0.02);
  EXPECT_NEAR((t.pre_grasp - object.base).head<2>().dot(approach.head<2>()), 0.36, 1e-12);
  EXPECT_DOUBLE_EQ(t.hand.pre_shape_rad, 1.25);

  // The open hand keeps the configuration's shell.
  const PickTarget open = make_pick_target(object, object.base, approach, sector, {}, false, config);
  const double inner = config.interval.sigma_factor * std::sqrt(0.5) * object.radius + config.interval.clearance;
  EXPECT_NEAR(open.interval.inner_radius, inner, 1e-12);
  EXPECT_NEAR((open.pre_grasp - object.base).head<2>().dot(approach.head<2>()),
              inner + config.interval.shell_width + config.target.pre_grasp_distance_m, 1e-12);
}

}  // namespace
}  // namespace apple::skills
