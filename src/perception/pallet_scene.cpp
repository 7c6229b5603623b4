#include "apple/perception/pallet_scene.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace apple::perception {
namespace {

Eigen::Isometry3d yawed(const Eigen::Vector3d& center, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = center;
  return T;
}

// A box standing on z = z0 with its footprint centred at `xy`.
Box floor_box(const Eigen::Vector2d& xy, double yaw, const Eigen::Vector3d& size, double z0 = 0.0) {
  return {.T_frame_box = yawed(Eigen::Vector3d(xy.x(), xy.y(), z0 + 0.5 * size.z()), yaw),
          .half_extents = 0.5 * size};
}

// True when the world point projects inside the image (in front of the camera).
bool in_view(const CameraIntrinsics& cam, const Eigen::Isometry3d& T_camera_world, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = T_camera_world * p;
  if (c.z() <= 0.1) return false;
  const double u = cam.fx * c.x() / c.z() + cam.cx, v = cam.fy * c.y() / c.z() + cam.cy;
  return u >= 2.0 && v >= 2.0 && u <= cam.width - 3.0 && v <= cam.height - 3.0;
}

}  // namespace

std::vector<Box> pallet_boxes(const catalog::PalletGeometry& g, const Eigen::Isometry3d& T_world_pallet) {
  const double L = g.length_m, W = g.width_m, h = g.height_m, b = g.board_m, hb = g.height_m - 3.0 * g.board_m;
  const Eigen::Vector3d& bx = g.block_x_m;
  const Eigen::Vector3d& by = g.block_y_m;
  const Eigen::Vector3d xs(-0.5 * L + 0.5 * bx[0], 0.0, 0.5 * L - 0.5 * bx[2]);  // block centres
  const Eigen::Vector3d ys(-0.5 * W + 0.5 * by[0], 0.0, 0.5 * W - 0.5 * by[2]);
  std::vector<Box> boxes;
  auto add = [&](double x, double y, double z_center, double sx, double sy, double sz) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(x, y, z_center);
    boxes.push_back({.T_frame_box = T_world_pallet * T, .half_extents = Eigen::Vector3d(0.5 * sx, 0.5 * sy, 0.5 * sz)});
  };
  add(0.0, 0.0, h - 0.5 * b, L, W, b);  // deck
  for (Eigen::Index k = 0; k < 3; ++k) {
    // Transverse boards on the blocks, bottom boards under them, running the other way.
    if (g.bottom_boards_along_x) {
      add(xs[k], 0.0, h - 1.5 * b, bx[k], W, b);
      add(0.0, ys[k], 0.5 * b, L, by[k], b);
    } else {
      add(0.0, ys[k], h - 1.5 * b, L, by[k], b);
      add(xs[k], 0.0, 0.5 * b, bx[k], W, b);
    }
    for (Eigen::Index j = 0; j < 3; ++j) add(xs[k], ys[j], b + 0.5 * hb, bx[k], by[j], hb);
  }
  return boxes;
}

namespace {

enum class Content : std::uint8_t { kPallet, kWall, kBox, kEmptyFloor };

// Both generators: `pallet` and `long_side` are for kPallet, `box_widths` (ascending, distinct)
// for kBox.
PalletScene generate(const PalletSceneConfig& config, Content content, const catalog::PalletGeometry* pallet,
                     bool long_side, std::span<const double> box_widths, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  PalletScene scene;
  scene.seed = seed;

  const double camera_height = uniform(config.min_camera_height, config.max_camera_height);
  const double distance = uniform(config.min_distance, config.max_distance);
  const double lateral = uniform(-config.max_lateral, config.max_lateral);
  const double yaw = uniform(-config.max_yaw, config.max_yaw);
  const Eigen::Vector2d F(distance, lateral);                    // face bottom-centre
  const Eigen::Vector2d inward(std::cos(yaw), std::sin(yaw));     // into the pallet
  const Eigen::Vector2d along(-std::sin(yaw), std::cos(yaw));     // face-frame y
  std::vector<SceneObject> objects;
  auto add = [&objects](const Box& box) {
    SceneObject o{.kind = ObjectKind::kBox};
    o.box = box;
    objects.push_back(o);
  };

  double footprint_radius = 0.0;  // of whatever stands at F, for placing the clutter
  Eigen::Vector2d footprint_center = F;
  double top = 0.2;               // m, height of the thing at F, for framing it
  double half_width = 0.6;        // m, of the thing at F
  const std::size_t first_pallet_part = objects.size();
  std::size_t pallet_parts = 0;
  switch (content) {
    case Content::kPallet: {
      assert(pallet != nullptr);
      const catalog::PalletGeometry& g = *pallet;
      scene.has_pallet = true;
      scene.face = face_model(g, long_side);
      const Eigen::Vector2d C = F + 0.5 * scene.face.depth * inward;
      // The seen face's inward normal is the pallet's y axis (long side) or its x axis.
      const double pallet_yaw = long_side ? yaw - 0.5 * std::numbers::pi : yaw;
      for (const Box& b : pallet_boxes(g, yawed(Eigen::Vector3d(C.x(), C.y(), 0.0), pallet_yaw))) add(b);
      pallet_parts = objects.size() - first_pallet_part;
      scene.pose = {.x = F.x(), .y = F.y(), .yaw = yaw};
      scene.center_xy = C;
      const double h_mid = 0.5 * (scene.face.pocket_bottom + scene.face.pocket_top);
      for (std::size_t k = 0; k < 2; ++k) {
        const double u = (k == 0 ? -1.0 : 1.0) * scene.face.pocket_offset;
        const Eigen::Vector2d p = F + u * along;
        scene.pocket_centers[k] = Eigen::Vector3d(p.x(), p.y(), h_mid);
      }
      footprint_center = C;
      footprint_radius = 0.5 * std::hypot(scene.face.width, scene.face.depth);
      half_width = 0.5 * scene.face.width;
      top = g.height_m;
      if (uniform(0.0, 1.0) < config.load_probability) {
        const double su = uniform(0.5, 1.0) * scene.face.width, sn = uniform(0.5, 1.0) * scene.face.depth;
        const double setback = uniform(0.0, 0.05);
        const double uc = uniform(-0.5, 0.5) * (scene.face.width - su);
        const Eigen::Vector2d xy = F + (setback + 0.5 * sn) * inward + uc * along;
        add(floor_box(xy, yaw, Eigen::Vector3d(sn, su, uniform(0.2, 0.8)), g.height_m));
      }
      if (uniform(0.0, 1.0) < config.wall_probability) {
        const double behind = scene.face.depth + uniform(0.5, 2.0);
        const double wall_yaw = yaw + uniform(-0.3, 0.3);
        add(floor_box(F + (behind + 0.05) * inward, wall_yaw, Eigen::Vector3d(0.1, 14.0, 2.5)));
      }
      break;
    }
    case Content::kWall:
      add(floor_box(F + 0.05 * inward, yaw, Eigen::Vector3d(0.1, 14.0, 2.5)));
      footprint_radius = 7.0;
      top = 0.3;
      break;
    case Content::kBox: {
      assert(!box_widths.empty());
      const double w = box_widths[std::uniform_int_distribution<std::size_t>(0, box_widths.size() - 1)(rng)];
      const double depth = uniform(0.6, 1.2);
      top = uniform(0.13, 0.8);
      footprint_center = F + 0.5 * depth * inward;
      add(floor_box(footprint_center, yaw, Eigen::Vector3d(depth, w, top)));
      footprint_radius = 0.5 * std::hypot(w, depth);
      half_width = 0.5 * w;
      break;
    }
    case Content::kEmptyFloor:
      break;
  }

  // Camera: at the origin, aimed at the face (a little beside its centre), slightly rolled; the
  // aim error shrinks until the whole face front is in view.
  const Eigen::Vector3d position(0.0, 0.0, camera_height);
  const double roll = uniform(-config.max_roll, config.max_roll);
  double aim = uniform(-config.max_aim_error, config.max_aim_error);
  const double aim_height = uniform(0.0, 0.5 * top);
  for (int attempt = 0; attempt < 8; ++attempt, aim *= 0.5) {
    const Eigen::Vector2d target = F + aim * along;
    scene.T_world_camera = look_at(position, Eigen::Vector3d(target.x(), target.y(), aim_height), roll);
    if (content == Content::kWall || content == Content::kEmptyFloor) break;
    const Eigen::Isometry3d T_camera_world = scene.T_world_camera.inverse();
    bool visible = true;
    for (const double s : {-1.0, 1.0}) {
      const Eigen::Vector2d end = F + s * half_width * along;
      for (const double z : {0.0, top}) {
        visible = visible && in_view(config.camera, T_camera_world, Eigen::Vector3d(end.x(), end.y(), z));
      }
    }
    if (visible) break;
  }

  // Floor clutter: boxes away from the pallet and off the line of sight to it.
  const int clutter = std::uniform_int_distribution<int>(0, std::max(0, config.max_clutter))(rng);
  for (int c = 0; c < clutter; ++c) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const Eigen::Vector3d size(uniform(0.1, 0.4), uniform(0.1, 0.4), uniform(0.1, 0.5));
      const Eigen::Vector2d xy(uniform(1.0, 6.0), uniform(-3.0, 3.0));
      const double r = 0.5 * size.head<2>().norm();
      if ((xy - footprint_center).norm() < footprint_radius + r + 0.4) continue;
      // Off every line of sight from the camera to the face.
      bool occludes = false;
      for (int k = 0; k <= 10 && !occludes; ++k) {
        const Eigen::Vector2d seg = F + (0.2 * k - 1.0) * (half_width + 0.1) * along;
        const double s = std::clamp(xy.dot(seg) / seg.squaredNorm(), 0.0, 1.0);
        occludes = (xy - s * seg).norm() < r + 0.2;
      }
      if (occludes) continue;
      add(floor_box(xy, uniform(-3.2, 3.2), size));
      break;
    }
  }

  const Box nothing{.T_frame_box = yawed(Eigen::Vector3d(0.0, 0.0, -100.0), 0.0), .half_extents = Eigen::Vector3d::Zero()};
  scene.cloud = render_scene(SceneConfig{.camera = config.camera, .noise = config.noise}, scene.T_world_camera,
                             nothing, objects, seed);
  for (std::size_t k = 0; k < pallet_parts; ++k) scene.face_pixels += objects[first_pallet_part + k].visible_pixels;
  return scene;
}

}  // namespace

PalletScene generate_pallet_scene(const PalletSceneConfig& config, const catalog::PalletGeometry& pallet,
                                  bool long_side, std::uint64_t seed) {
  return generate(config, Content::kPallet, &pallet, long_side, {}, seed);
}

PalletScene generate_distractor_scene(const PalletSceneConfig& config, PalletDistractor content,
                                      std::span<const catalog::PalletGeometry> pallets, std::uint64_t seed) {
  switch (content) {
    case PalletDistractor::kWall: return generate(config, Content::kWall, nullptr, false, {}, seed);
    case PalletDistractor::kEmptyFloor: return generate(config, Content::kEmptyFloor, nullptr, false, {}, seed);
    case PalletDistractor::kBox: break;
  }
  std::vector<double> widths;
  for (const PalletFaceModel& f : pallet_faces(pallets)) widths.push_back(f.width);
  std::sort(widths.begin(), widths.end());
  widths.erase(std::unique(widths.begin(), widths.end()), widths.end());
  if (widths.empty()) {
    throw std::invalid_argument("generate_distractor_scene: a kBox needs the pallets whose face widths it takes (got none)");
  }
  return generate(config, Content::kBox, nullptr, false, widths, seed);
}

}  // namespace apple::perception
