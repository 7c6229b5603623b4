#include "apple/perception/detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "apple/perception/evaluation.hpp"
#include "apple/perception/synthetic.hpp"

namespace apple::perception {
namespace {

Box pallet_box(double top, double yaw = 0.3) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, 0.5 * top);
  return {.T_frame_box = T, .half_extents = Eigen::Vector3d(0.6, 0.4, 0.5 * top)};
}

SceneObject upright(double x, double y, double top, double r, double h) {
  SceneObject o{.kind = ObjectKind::kUprightCylinder};
  o.cylinder = {.base = Eigen::Vector3d(x, y, top), .axis = Eigen::Vector3d::UnitZ(), .radius = r, .height = h};
  return o;
}

SceneObject lying(double x, double y, double top, double r, double length, double yaw) {
  SceneObject o{.kind = ObjectKind::kLyingCylinder};
  const Eigen::Vector3d axis(std::cos(yaw), std::sin(yaw), 0.0);
  o.cylinder = {.base = Eigen::Vector3d(x, y, top + r) - 0.5 * length * axis, .axis = axis, .radius = r, .height = length};
  return o;
}

SceneObject box(double x, double y, double top, Eigen::Vector3d size, double yaw) {
  SceneObject o{.kind = ObjectKind::kBox};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, top + 0.5 * size.z());
  o.box = {.T_frame_box = T, .half_extents = 0.5 * size};
  return o;
}

// The detection whose centre is nearest `object`'s, and that distance (nullptr when none).
const DetectedCylinder* nearest_detection(const DetectionResult& result, const SceneObject& object, double& distance) {
  const DetectedCylinder* nearest = nullptr;
  distance = std::numeric_limits<double>::infinity();
  for (const auto& c : result.cylinders) {
    if ((c.center - object.center()).norm() < distance) {
      distance = (c.center - object.center()).norm();
      nearest = &c;
    }
  }
  return nearest;
}

// A camera `above` m over (0, 0, top), tilted by `tilt` rad towards +x.
Eigen::Isometry3d camera_over(double top, double above, double tilt) {
  const Eigen::Vector3d target(0, 0, top);
  return look_at(target + Eigen::Vector3d(-std::tan(tilt) * above, 0.0, above), target, 0.4);
}

TEST(Detector, FindsWhatTheGeneratorPlacedOn50Scenes) {
  DetectionEvalConfig config{.scenes = 50, .seed = 11};
  const DetectionEvalResult r = evaluate_detection(config);
  for (const auto& s : r.per_scene) {
    SCOPED_TRACE(::testing::Message() << "scene seed " << s.seed);
    EXPECT_EQ(s.false_positives, 0u);
    EXPECT_NE(s.status, DetectionStatus::kNoPlane);
  }
  EXPECT_GT(r.required, 100u);
  EXPECT_GE(r.recall, 0.98);
  EXPECT_GE(r.precision, 0.99);
  EXPECT_LE(r.center_error_m.median, 0.005);
  EXPECT_LE(r.axis_error_deg.median, 2.0);
  EXPECT_LE(r.radius_error_m.median, 0.003);
}

// Rows of one kind of goods, touching or a few centimetres apart, some places empty: the clusters
// of touching goods are split, and the deck, mostly hidden, is still found level.
TEST(Detector, FindsDenselyPackedGoodsOn20Scenes) {
  DetectionEvalConfig config{.scenes = 20, .seed = 5};
  config.scene.layout = SceneLayout::kDense;
  config.min_visible_fraction = 1.0 / 3.0;
  const DetectionEvalResult r = evaluate_detection(config);
  EXPECT_EQ(r.no_plane_scenes, 0u);
  EXPECT_GT(r.required, 300u);
  EXPECT_GE(r.recall, 0.75);
  EXPECT_GE(r.precision, 0.99);
  EXPECT_LE(r.center_error_m.p95, 0.004);
  EXPECT_LE(r.radius_error_m.p95, 0.002);
  // Without the split, most of them stay merged in clusters that are not one cylinder.
  config.detector.split.enabled = false;
  EXPECT_LT(evaluate_detection(config).recall, r.recall - 0.1);
}

TEST(Detector, TheSupportPlaneUnderADenseLayerIsLevel) {
  SceneConfig scene;
  scene.layout = SceneLayout::kDense;
  for (int i = 0; i < 20; ++i) {
    const Scene s = generate_scene(scene, scene_seed(5, i));
    SCOPED_TRACE(::testing::Message() << "scene seed " << s.seed);
    DetectorConfig config;
    config.h_pallet = s.pallet_top;
    const DetectionResult result = detect_objects(s.cloud, s.T_world_camera, config);
    ASSERT_EQ(result.plane_status, PlaneStatus::kFound);
    EXPECT_LT(std::acos(result.plane.plane.normal.z()), 0.5 * std::numbers::pi / 180.0);
    EXPECT_NEAR(result.plane.plane.offset / result.plane.plane.normal.z(), s.pallet_top, 0.003);
  }
}

// Three touching in a row and three in a triangle (one of them 4 mm taller), seen from above and
// at a tilt: each found where it stands, split out of the two clusters they form.
TEST(Detector, SplitsTouchingCylinders) {
  const double top = 0.3, r = 0.033, h = 0.2;
  std::vector<SceneObject> objects{upright(-0.1, 0.0, top, r, h), upright(-0.1 + 2 * r, 0.0, top, r, h),
                                   upright(-0.1 + 4 * r, 0.0, top, r, h),
                                   upright(0.0, 0.15, top, r, h), upright(2 * r, 0.15, top, r, h),
                                   upright(r, 0.15 + std::sqrt(3.0) * r, top, r, h + 0.004)};
  for (const double tilt : {0.0, 0.3}) {
    SCOPED_TRACE(::testing::Message() << "tilt " << tilt);
    const auto T = camera_over(top, 0.9, tilt);
    const PointCloud cloud = render_scene({}, T, pallet_box(top, 0.0), objects, 7);
    const DetectionResult result = detect_objects(cloud, T, {.h_pallet = top});
    ASSERT_EQ(result.status, DetectionStatus::kFound);
    EXPECT_GE(result.split_clusters, 2u);
    ASSERT_EQ(result.cylinders.size(), objects.size());
    for (const auto& object : objects) {
      double best = 0.0;
      const DetectedCylinder* nearest = nearest_detection(result, object, best);
      ASSERT_NE(nearest, nullptr);
      EXPECT_LT(best, 0.003);
      EXPECT_NEAR(nearest->radius, r, 0.002);
      EXPECT_NEAR(nearest->height, object.cylinder.height, 0.004);
      EXPECT_TRUE(nearest->split);
    }
  }
}

TEST(Detector, StrongTiltAndAFarCamera) {
  for (const double tilt : {0.0, 0.35, 0.6}) {
    SCOPED_TRACE(::testing::Message() << "tilt " << tilt);
    const double top = 0.6;
    std::vector<SceneObject> objects{upright(0.0, 0.0, top, 0.033, 0.25), upright(0.15, 0.1, top, 0.045, 0.1),
                                     upright(-0.1, -0.15, top, 0.025, 0.3)};
    const auto T = camera_over(top, 1.2, tilt);
    const PointCloud cloud = render_scene({}, T, pallet_box(top), objects, 3);
    const auto result = detect_objects(cloud, T, {.h_pallet = top});
    ASSERT_EQ(result.status, DetectionStatus::kFound);
    ASSERT_EQ(result.cylinders.size(), 3u);
    for (const auto& object : objects) {
      double best = 0.0;
      const DetectedCylinder* nearest = nearest_detection(result, object, best);
      ASSERT_NE(nearest, nullptr);
      EXPECT_NEAR(nearest->radius, object.cylinder.radius, 0.003);
      EXPECT_NEAR(nearest->height, object.cylinder.height, 0.01);
      EXPECT_GT(nearest->axis.z(), std::cos(0.02));
      EXPECT_LT(best, 0.006);
    }
  }
}

TEST(Detector, RejectsLyingCylindersAndBoxes) {
  const double top = 0.3;
  std::vector<SceneObject> objects{lying(0.0, 0.0, top, 0.04, 0.25, 0.3), lying(0.15, 0.15, top, 0.03, 0.1, 1.2),
                                   box(-0.15, 0.1, top, {0.08, 0.08, 0.2}, 0.5), box(0.1, -0.17, top, {0.2, 0.1, 0.06}, -0.4),
                                   box(-0.12, -0.14, top, {0.09, 0.12, 0.12}, 0.0)};
  for (const double tilt : {0.0, 0.4}) {
    SCOPED_TRACE(::testing::Message() << "tilt " << tilt);
    const auto T = camera_over(top, 0.9, tilt);
    const PointCloud cloud = render_scene({}, T, pallet_box(top), objects, 4);
    const auto result = detect_objects(cloud, T, {.h_pallet = top});
    EXPECT_EQ(result.status, DetectionStatus::kNothingFound);
    EXPECT_TRUE(result.cylinders.empty());
    EXPECT_GE(result.rejected.size(), 4u);
  }
}

TEST(Detector, NoObjectsMeansAPlaneAndNothingFound) {
  const double top = 0.8;
  std::vector<SceneObject> none;
  const auto T = camera_over(top, 0.7, 0.2);
  const PointCloud cloud = render_scene({}, T, pallet_box(top), none, 5);
  const auto result = detect_objects(cloud, T, {.h_pallet = top});
  EXPECT_EQ(result.status, DetectionStatus::kNothingFound);
  ASSERT_EQ(result.plane_status, PlaneStatus::kFound);
  EXPECT_NEAR(result.plane.plane.offset, top, 0.005);
  EXPECT_GT(result.plane.plane.normal.z(), std::cos(0.01));
}

TEST(Detector, AcceptsMainAxesThatPointDown) {
  // Wall points of tall upright cylinders; Eigen returns either sign of an eigenvector. Every one
  // must pass, and some of them must have come out pointing down.
  int pointing_down = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.0005);
    const double r = 0.025 + 0.02 * u(rng), h = 0.2 + 0.1 * u(rng);
    const Eigen::Vector2d c(u(rng), u(rng));
    DetectorWorkspace ws;
    std::vector<std::uint32_t> indices;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 800; ++i) {
      const double a = std::numbers::pi * u(rng), z = 0.02 + (h - 0.02) * u(rng);
      points.emplace_back(c.x() + (r + noise(rng)) * std::cos(a), c.y() + (r + noise(rng)) * std::sin(a), z);
    }
    for (int i = 0; i < 200; ++i) {
      const double a = 2 * std::numbers::pi * u(rng), rho = r * std::sqrt(u(rng));
      points.emplace_back(c.x() + rho * std::cos(a), c.y() + rho * std::sin(a), h + noise(rng));
    }
    std::vector<Eigen::Vector3d> wall;
    for (const auto& p : points) {
      ws.x.push_back(static_cast<float>(p.x()));
      ws.y.push_back(static_cast<float>(p.y()));
      ws.z.push_back(static_cast<float>(p.z()));
      ws.height.push_back(static_cast<float>(p.z()));
      indices.push_back(static_cast<std::uint32_t>(indices.size()));
      if (p.z() < h - 0.015) wall.push_back(p);
    }
    for (const auto& p : wall) mean += p / static_cast<double>(wall.size());
    for (const auto& p : wall) cov += (p - mean) * (p - mean).transpose() / static_cast<double>(wall.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    pointing_down += eig.eigenvectors().col(2).z() < 0.0 ? 1 : 0;
    SupportPlane plane;  // z = 0, identity frame
    DetectedCylinder cylinder;
    EXPECT_EQ(analyze_cluster(indices, plane, {}, ws, cylinder), ClusterVerdict::kCylinder);
    EXPECT_GT(cylinder.pca_axis.z(), 0.9);
    EXPECT_NEAR(cylinder.radius, r, 0.002);
    EXPECT_NEAR((cylinder.center.head<2>() - c).norm(), 0.0, 0.002);
  }
  EXPECT_GT(pointing_down, 0);
}

TEST(Detector, BadInput) {
  // Empty and all-missing clouds.
  EXPECT_EQ(detect_objects(PointCloud{}, Eigen::Isometry3d::Identity()).status, DetectionStatus::kEmptyCloud);
  EXPECT_EQ(detect_objects(PointCloud::make_organized(8, 6), Eigen::Isometry3d::Identity()).status,
            DetectionStatus::kEmptyCloud);
  // A pose that is not a rotation.
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.5;
  EXPECT_THROW((void)detect_objects(PointCloud::make_unorganized(3), scaled), std::invalid_argument);
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)detect_objects(PointCloud::make_unorganized(3), nan_pose), std::invalid_argument);
  // Fields that disagree.
  PointCloud broken = PointCloud::make_unorganized(3);
  broken.y.pop_back();
  EXPECT_THROW((void)detect_objects(broken, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

TEST(Detector, SkipsAndCountsNonFinitePoints) {
  Scene scene = generate_scene({}, 21);
  std::size_t poisoned = 0;
  const std::size_t before = scene.cloud.size() - count_finite(scene.cloud);
  for (std::size_t i = 0; i < scene.cloud.size(); i += 97) {
    if (!scene.cloud.is_finite(i)) continue;
    scene.cloud.z[i] = (i % 2 == 0) ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
    ++poisoned;
  }
  const auto result = detect_objects(scene.cloud, scene.T_world_camera, {.h_pallet = scene.pallet_top});
  EXPECT_EQ(result.invalid_points, before + poisoned);
  EXPECT_NE(result.status, DetectionStatus::kNoPlane);
}

TEST(Detector, NoPlaneAtTheWrongHeightOrInNoise) {
  const Scene scene = generate_scene({}, 22);
  const auto wrong = detect_objects(scene.cloud, scene.T_world_camera, {.h_pallet = scene.pallet_top + 1.5});
  EXPECT_EQ(wrong.status, DetectionStatus::kNoPlane);
  EXPECT_NE(wrong.plane_status, PlaneStatus::kFound);

  // Uniform noise in a cube: no plane has min_plane_inliers; each attempt removes what it found
  // until fewer than 20 % are left or the attempts run out, never an endless loop.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  PointCloud noise = PointCloud::make_unorganized(20000);
  for (std::size_t i = 0; i < noise.size(); ++i) noise.set_point(i, {u(rng), u(rng), u(rng)});
  const auto result = detect_objects(noise, Eigen::Isometry3d::Identity(), {.h_pallet = 0.0, .e_pallet = 1.0});
  EXPECT_EQ(result.status, DetectionStatus::kNoPlane);
  EXPECT_LE(result.plane.attempts, DetectorConfig{}.max_plane_attempts);
}

TEST(Detector, RetriesUntilTooFewPointsRemain) {
  // Planes at the right height, but never enough inliers: attempts remove them one by one.
  const Scene scene = generate_scene({}, 23);
  DetectorConfig config{.h_pallet = scene.pallet_top, .max_plane_attempts = 100, .min_plane_inliers = 100000000};
  const auto result = detect_objects(scene.cloud, scene.T_world_camera, config);
  EXPECT_EQ(result.status, DetectionStatus::kNoPlane);
  EXPECT_TRUE(result.plane_status == PlaneStatus::kTooFewLeft || result.plane_status == PlaneStatus::kNoHypothesis);
  EXPECT_GE(result.plane.attempts, 2);
}

TEST(Detector, SameSeedSameResultAndUnorganizedAgrees) {
  const Scene scene = generate_scene({.min_cylinders = 5}, 24);
  const DetectorConfig config{.h_pallet = scene.pallet_top};
  const auto a = detect_objects(scene.cloud, scene.T_world_camera, config);
  const auto b = detect_objects(scene.cloud, scene.T_world_camera, config);
  ASSERT_EQ(a.cylinders.size(), b.cylinders.size());
  for (std::size_t k = 0; k < a.cylinders.size(); ++k) EXPECT_EQ(a.cylinders[k].center, b.cylinders[k].center);

  // The same points without the pixel grid go through the voxel clustering.
  PointCloud flat;
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) {
    if (scene.cloud.is_finite(i)) flat.push_back(scene.cloud.point(i));
  }
  const auto c = detect_objects(flat, scene.T_world_camera, config);
  ASSERT_EQ(a.status, DetectionStatus::kFound);
  std::size_t interior_a = 0, matched = 0;
  for (const auto& ca : a.cylinders) {
    if (ca.touches_border) continue;
    ++interior_a;
    for (const auto& cc : c.cylinders) matched += (cc.center - ca.center).norm() < 0.005 ? 1 : 0;
  }
  EXPECT_EQ(matched, interior_a);
}

TEST(DetectorConfig, ReadsYamlAndRejectsUnknownKeys) {
  const auto config = detector_config_from(ConfigNode::parse("h_pallet: 0.5\nr_max: 0.06\ncluster:\n  tolerance: 0.02\n", "test.yaml"));
  EXPECT_DOUBLE_EQ(config.h_pallet, 0.5);
  EXPECT_DOUBLE_EQ(config.r_max, 0.06);
  EXPECT_DOUBLE_EQ(config.cluster.tolerance, 0.02);
  EXPECT_DOUBLE_EQ(config.e_pallet, DetectorConfig{}.e_pallet);
  EXPECT_THROW((void)detector_config_from(ConfigNode::parse("h_palet: 0.5\n", "test.yaml")), ConfigError);
  EXPECT_THROW((void)detector_config_from(ConfigNode::parse("alpha: 3.0\n", "test.yaml")), ConfigError);
}

std::string config_error(const std::string& yaml) {
  try {
    (void)detector_config_from(ConfigNode::parse(yaml, "detector.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

TEST(DetectorConfig, WrittenConfigReadsBackExactly) {
  DetectorConfig changed;
  changed.h_pallet = 0.1301;
  changed.alpha = 0.2;
  changed.ransac_iterations = 321;
  changed.min_plane_inliers = 1234;
  changed.seed = 987654321;
  changed.d_eps = 0.3;
  changed.cluster.tolerance = 0.0123;
  changed.cluster.max_points = 54321;
  changed.max_fit_points = 2500;
  changed.min_disc_fill = 0.7;
  const std::string text = write_config(changed);
  ASSERT_NE(text, write_config(DetectorConfig{})) << "the changes must show";
  DetectorConfig read;
  read_config(ConfigNode::parse(text, "written.yaml"), read);
  EXPECT_EQ(read.h_pallet, changed.h_pallet);
  EXPECT_EQ(read.alpha, changed.alpha);
  EXPECT_EQ(read.ransac_iterations, changed.ransac_iterations);
  EXPECT_EQ(read.min_plane_inliers, changed.min_plane_inliers);
  EXPECT_EQ(read.seed, changed.seed);
  EXPECT_EQ(read.d_eps, changed.d_eps);
  EXPECT_EQ(read.cluster.tolerance, changed.cluster.tolerance);
  EXPECT_EQ(read.cluster.max_points, changed.cluster.max_points);
  EXPECT_EQ(read.max_fit_points, changed.max_fit_points);
  EXPECT_EQ(read.min_disc_fill, changed.min_disc_fill);
  EXPECT_EQ(write_config(read), text) << "every other field too";
}

TEST(DetectorConfig, RejectionsNameFileAndKey) {
  const std::string range = config_error("cluster:\n  pixel_window: 11\n");
  EXPECT_NE(range.find("detector.yaml:2"), std::string::npos) << range;
  EXPECT_NE(range.find("'cluster.pixel_window'"), std::string::npos) << range;
  EXPECT_NE(range.find("got 11"), std::string::npos) << range;

  const std::string cross = config_error("crop_min_height: 0.2\nd_eps: 0.2\n");
  EXPECT_NE(cross.find("detector.yaml"), std::string::npos) << cross;
  EXPECT_NE(cross.find("crop_min_height < d_eps"), std::string::npos) << cross;
}

}  // namespace
}  // namespace apple::perception
