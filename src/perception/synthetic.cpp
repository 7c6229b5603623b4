#include "apple/perception/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>

namespace apple::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // camera-frame z component 1, so t is the depth
};

// Slab test against an axis-aligned box of half sizes `h` centred at the origin; nearest t > 0.
double hit_aabb(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h) {
  double t0 = -kInf, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d(a)) < 1e-12) {
      if (std::abs(o(a)) > h(a)) return kInf;
      continue;
    }
    double ta = (-h(a) - o(a)) / d(a), tb = (h(a) - o(a)) / d(a);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || t1 <= 0.0) return kInf;
  return t0 > 0.0 ? t0 : kInf;
}

// A cylinder along local z from 0 to height, radius r; nearest t > 0 (side or caps).
double hit_local_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double height) {
  double best = kInf;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-14) {
    const double b = 2.0 * (o.x() * d.x() + o.y() * d.y());
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double s = std::sqrt(disc);
      for (const double t : {(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)}) {
        const double zt = o.z() + t * d.z();
        if (t > 0.0 && zt >= 0.0 && zt <= height) {
          best = std::min(best, t);
          break;
        }
      }
    }
  }
  if (std::abs(d.z()) > 1e-12) {
    for (const double zc : {0.0, height}) {
      const double t = (zc - o.z()) / d.z();
      if (t <= 0.0 || t >= best) continue;
      const double px = o.x() + t * d.x(), py = o.y() + t * d.y();
      if (px * px + py * py <= r * r) best = t;
    }
  }
  return best;
}

// A primitive prepared for ray casting: its pose inverse and a bounding sphere.
struct Shape {
  enum class Type { kCylinder, kBox } type;
  Eigen::Isometry3d T_local_world;
  Eigen::Vector3d half_extents;  // box
  double radius = 0, height = 0; // cylinder
  Eigen::Vector3d sphere_center;
  double sphere_radius = 0;

  double hit(const Ray& ray) const {
    const Eigen::Vector3d oc = ray.origin - sphere_center;
    const double b = oc.dot(ray.direction);
    const double c = oc.squaredNorm() - sphere_radius * sphere_radius;
    if (b * b - ray.direction.squaredNorm() * c < 0.0) return kInf;  // misses the bounding sphere
    const Eigen::Vector3d o = T_local_world * ray.origin;
    const Eigen::Vector3d d = T_local_world.linear() * ray.direction;
    return type == Type::kBox ? hit_aabb(o, d, half_extents) : hit_local_cylinder(o, d, radius, height);
  }
};

Shape shape_of_box(const Box& box) {
  return {.type = Shape::Type::kBox, .T_local_world = box.T_frame_box.inverse(),
          .half_extents = box.half_extents, .sphere_center = box.T_frame_box.translation(),
          .sphere_radius = box.half_extents.norm()};
}

Shape shape_of_cylinder(const Cylinder& cyl) {
  Eigen::Isometry3d T_world_local = Eigen::Isometry3d::Identity();
  T_world_local.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), cyl.axis)
                               .toRotationMatrix();
  T_world_local.translation() = cyl.base;
  return {.type = Shape::Type::kCylinder, .T_local_world = T_world_local.inverse(),
          .half_extents = Eigen::Vector3d::Zero(), .radius = cyl.radius, .height = cyl.height,
          .sphere_center = cyl.base + 0.5 * cyl.height * cyl.axis,
          .sphere_radius = std::hypot(cyl.radius, 0.5 * cyl.height)};
}

Eigen::Isometry3d yawed(const Eigen::Vector3d& center, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = center;
  return T;
}

}  // namespace

Eigen::Vector3d SceneObject::center() const {
  if (kind == ObjectKind::kBox) return box.T_frame_box.translation();
  return cylinder.base + 0.5 * cylinder.height * cylinder.axis;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target, double roll) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = position;
  return T;
}

PointCloud render_scene(const SceneConfig& config, const Eigen::Isometry3d& T_world_camera,
                        const Box& pallet, std::vector<SceneObject>& objects, std::uint64_t seed) {
  const CameraIntrinsics& cam = config.camera;
  const DepthNoise& noise = config.noise;
  std::vector<Shape> shapes;
  shapes.push_back(shape_of_box(pallet));
  for (const auto& object : objects) {
    shapes.push_back(object.kind == ObjectKind::kBox ? shape_of_box(object.box)
                                                     : shape_of_cylinder(object.cylinder));
  }
  for (auto& object : objects) object.visible_pixels = object.silhouette_pixels = 0, object.touches_border = false;

  const std::size_t W = cam.width, H = cam.height;
  std::vector<double> depth(W * H, kInf);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  for (std::size_t row = 0; row < H; ++row) {
    for (std::size_t col = 0; col < W; ++col) {
      const Eigen::Vector3d d_camera((static_cast<double>(col) - cam.cx) / cam.fx,
                                     (static_cast<double>(row) - cam.cy) / cam.fy, 1.0);
      const Ray ray{origin, R * d_camera};
      double best = kInf;
      int best_shape = -1;
      if (ray.direction.z() < 0.0) best = -origin.z() / ray.direction.z();  // the floor
      for (std::size_t s = 0; s < shapes.size(); ++s) {
        const double t = shapes[s].hit(ray);
        if (t == kInf) continue;
        if (s > 0) {
          auto& object = objects[s - 1];
          ++object.silhouette_pixels;
          if (row == 0 || col == 0 || row + 1 == H || col + 1 == W) object.touches_border = true;
        }
        if (t < best) {
          best = t;
          best_shape = static_cast<int>(s);
        }
      }
      if (best_shape > 0) ++objects[static_cast<std::size_t>(best_shape - 1)].visible_pixels;
      depth[row * W + col] = best;
    }
  }

  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  constexpr std::size_t kBlock = 8;
  const std::size_t block_cols = (W + kBlock - 1) / kBlock;
  std::vector<double> block_noise(block_cols * ((H + kBlock - 1) / kBlock));
  for (double& b : block_noise) b = gauss(rng);
  const double shared = std::sqrt(std::clamp(noise.correlated, 0.0, 1.0));
  const double own = std::sqrt(1.0 - shared * shared);
  PointCloud cloud = PointCloud::make_organized(cam.width, cam.height);
  for (std::size_t row = 0; row < H; ++row) {
    for (std::size_t col = 0; col < W; ++col) {
      const std::size_t i = row * W + col;
      double z = depth[i];
      if (!(z < noise.max_range)) continue;
      // Depth edges: the projector pattern breaks up, pixels drop out.
      bool edge = false;
      for (const auto& [dr, dc] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        const auto r = static_cast<std::ptrdiff_t>(row) + dr, c = static_cast<std::ptrdiff_t>(col) + dc;
        if (r < 0 || c < 0 || r >= static_cast<std::ptrdiff_t>(H) || c >= static_cast<std::ptrdiff_t>(W)) continue;
        const double zn = depth[static_cast<std::size_t>(r) * W + static_cast<std::size_t>(c)];
        if (!(std::abs(zn - z) < noise.edge_jump * z)) edge = true;
      }
      if (edge && uniform(rng) < noise.edge_dropout) continue;
      if (uniform(rng) < noise.random_dropout) continue;
      const double unit = shared * block_noise[(row / kBlock) * block_cols + col / kBlock] + own * gauss(rng);
      z += unit * noise.depth_noise * z * z;
      if (noise.disparity_step > 0.0 && z > 0.0) {
        const double disparity = noise.focal_baseline / z;
        const double quantized = std::round(disparity / noise.disparity_step) * noise.disparity_step;
        if (quantized <= 0.0) continue;
        z = noise.focal_baseline / quantized;
      }
      cloud.x[i] = static_cast<float>((static_cast<double>(col) - cam.cx) / cam.fx * z);
      cloud.y[i] = static_cast<float>((static_cast<double>(row) - cam.cy) / cam.fy * z);
      cloud.z[i] = static_cast<float>(z);
    }
  }
  return cloud;
}

Scene generate_scene(const SceneConfig& config, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto integer = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };

  Scene scene;
  scene.seed = seed;
  const bool half = uniform(0.0, 1.0) < config.half_pallet_probability;
  const Eigen::Vector2d size = half ? Eigen::Vector2d(0.8, 0.6) : Eigen::Vector2d(1.2, 0.8);
  scene.pallet_top = uniform(config.min_pallet_top, config.max_pallet_top);
  const double pallet_yaw = uniform(-std::numbers::pi, std::numbers::pi);
  const Eigen::Vector3d pallet_center(uniform(-0.5, 0.5), uniform(-0.5, 0.5), 0.5 * scene.pallet_top);
  scene.pallet = {.T_frame_box = yawed(pallet_center, pallet_yaw),
                  .half_extents = Eigen::Vector3d(0.5 * size.x(), 0.5 * size.y(), 0.5 * scene.pallet_top)};
  const Eigen::Isometry3d& T_world_pallet = scene.pallet.T_frame_box;

  // Camera: above a target point of the pallet top, tilted, at a random roll.
  const double above = uniform(config.min_camera_above, config.max_camera_above);
  const Eigen::Vector2d target_xy(uniform(-0.5, 0.5) * (size.x() - 0.3), uniform(-0.5, 0.5) * (size.y() - 0.3));
  const Eigen::Vector3d target = T_world_pallet * Eigen::Vector3d(target_xy.x(), target_xy.y(), 0.5 * scene.pallet_top);
  const double tilt = uniform(0.0, config.max_tilt);
  const double azimuth = uniform(-std::numbers::pi, std::numbers::pi);
  const Eigen::Vector3d position =
      target + Eigen::Vector3d(std::cos(azimuth) * std::tan(tilt) * above,
                               std::sin(azimuth) * std::tan(tilt) * above, above);
  scene.T_world_camera = look_at(position, target, uniform(-std::numbers::pi, std::numbers::pi));

  // Objects on the pallet near the target, so that most of them are in view.
  const double place_radius = 0.35 * above;
  struct Footprint {
    Eigen::Vector2d center;
    double radius;
  };
  std::vector<Footprint> footprints;
  auto place = [&](double footprint_radius) -> std::optional<Eigen::Vector2d> {
    for (int attempt = 0; attempt < 60; ++attempt) {
      const double rho = place_radius * std::sqrt(uniform(0.0, 1.0));
      const double phi = uniform(-std::numbers::pi, std::numbers::pi);
      const Eigen::Vector2d p = target_xy + rho * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      if (std::abs(p.x()) + footprint_radius > 0.5 * size.x() ||
          std::abs(p.y()) + footprint_radius > 0.5 * size.y()) continue;
      bool free = true;
      for (const auto& f : footprints) {
        free = free && (f.center - p).norm() >= f.radius + footprint_radius + config.min_gap;
      }
      if (!free) continue;
      footprints.push_back({p, footprint_radius});
      return p;
    }
    return std::nullopt;
  };
  auto on_pallet = [&](const Eigen::Vector2d& p, double z_above) {
    return T_world_pallet * Eigen::Vector3d(p.x(), p.y(), 0.5 * scene.pallet_top + z_above);
  };
  if (config.layout == SceneLayout::kDense) {
    // Rows of one kind of goods round the camera's target, clipped to the deck.
    const double r = uniform(config.min_radius, config.max_radius);
    const double h = uniform(config.min_height, config.max_height);
    const double extent = place_radius + 2.0 * r;
    auto gap = [&] { return uniform(config.min_dense_gap, config.max_dense_gap); };
    int row = 0;
    for (double y = target_xy.y() - extent; y <= target_xy.y() + extent; y += 2.0 * r + gap(), ++row) {
      const double shift = row % 2 == 0 ? 0.0 : uniform(0.0, 1.0) * (2.0 * r);
      for (double x = target_xy.x() - extent + shift; x <= target_xy.x() + extent; x += 2.0 * r + gap()) {
        const Eigen::Vector2d p(x, y);
        if (std::abs(p.x()) + r > 0.5 * size.x() || std::abs(p.y()) + r > 0.5 * size.y()) continue;
        if (uniform(0.0, 1.0) < config.missing_probability) continue;
        SceneObject object{.kind = ObjectKind::kUprightCylinder};
        object.cylinder = {.base = on_pallet(p, 0.0), .axis = Eigen::Vector3d::UnitZ(), .radius = r,
                           .height = h + uniform(-config.dense_height_jitter, config.dense_height_jitter)};
        scene.objects.push_back(object);
      }
    }
    scene.cloud = render_scene(config, scene.T_world_camera, scene.pallet, scene.objects, seed);
    return scene;
  }
  const int cylinders = integer(config.min_cylinders, config.max_cylinders);
  const int boxes = integer(0, config.max_boxes);
  const int lying = integer(0, config.max_lying_cylinders);
  for (int k = 0; k < boxes; ++k) {
    const Eigen::Vector3d half_extents(0.5 * uniform(0.08, 0.2), 0.5 * uniform(0.08, 0.2), 0.5 * uniform(0.05, 0.25));
    if (auto p = place(half_extents.head<2>().norm())) {
      SceneObject object{.kind = ObjectKind::kBox};
      object.box = {.T_frame_box = yawed(on_pallet(*p, half_extents.z()), uniform(-3.2, 3.2)),
                    .half_extents = half_extents};
      scene.objects.push_back(object);
    }
  }
  for (int k = 0; k < lying; ++k) {
    const double r = uniform(config.min_radius, config.max_radius);
    const double length = uniform(0.10, 0.30);
    if (auto p = place(std::hypot(0.5 * length, r))) {
      const double yaw = uniform(-3.2, 3.2);
      const Eigen::Vector3d axis(std::cos(yaw), std::sin(yaw), 0.0);
      SceneObject object{.kind = ObjectKind::kLyingCylinder};
      object.cylinder = {.base = on_pallet(*p, r) - 0.5 * length * axis, .axis = axis,
                         .radius = r, .height = length};
      scene.objects.push_back(object);
    }
  }
  for (int k = 0; k < cylinders; ++k) {
    const double r = uniform(config.min_radius, config.max_radius);
    const double h = uniform(config.min_height, config.max_height);
    if (auto p = place(r)) {
      SceneObject object{.kind = ObjectKind::kUprightCylinder};
      object.cylinder = {.base = on_pallet(*p, 0.0), .axis = Eigen::Vector3d::UnitZ(), .radius = r, .height = h};
      scene.objects.push_back(object);
    }
  }
  scene.cloud = render_scene(config, scene.T_world_camera, scene.pallet, scene.objects, seed);
  return scene;
}

}  // namespace apple::perception
