// apple detect CLOUD.pcd: Algorithm 1 on one depth cloud.
// apple detect-pallet CLOUD.pcd: a pallet front seen from the truck (which of the catalogue's
// pallets and which side, pose, fork pockets).
// apple eval detect: the detector's accuracy on generated scenes with ground truth.

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "apple/catalog/catalog.hpp"
#include "apple/core/config.hpp"
#include "apple/core/data_root.hpp"
#include "apple/core/se3.hpp"
#include "apple/perception/detector.hpp"
#include "apple/perception/evaluation.hpp"
#include "apple/perception/pallet_detector.hpp"
#include "apple/perception/pcd_io.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace apple::cli {
namespace {

nlohmann::json to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json to_json(const perception::ErrorStats& s) {
  return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}, {"n", s.n}};
}

nlohmann::json detection_json(const perception::DetectionResult& r) {
  nlohmann::json out{{"status", perception::to_string(r.status)},
                     {"plane_status", perception::to_string(r.plane_status)},
                     {"valid_points", r.valid_points},
                     {"invalid_points", r.invalid_points},
                     {"cropped_points", r.cropped_points}};
  if (r.plane_status == perception::PlaneStatus::kFound) {
    const auto& p = r.plane;
    const Eigen::Vector3d box_center =
        p.T_world_plane * Eigen::Vector3d(p.box.center.x(), p.box.center.y(), 0.0);
    const Eigen::Vector3d box_u = p.T_world_plane.linear() * Eigen::Vector3d(p.box.axis_u.x(), p.box.axis_u.y(), 0.0);
    out["plane"] = {{"normal", to_json(p.plane.normal)},
                    {"offset_m", p.plane.offset},
                    {"inliers", p.inliers},
                    {"attempts", p.attempts},
                    {"box", {{"center", to_json(box_center)},
                             {"axis_u", to_json(box_u)},
                             {"size_m", {2.0 * p.box.half_extents.x(), 2.0 * p.box.half_extents.y()}}}}};
  }
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& c : r.cylinders) {
    nlohmann::json cov = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) cov.push_back({c.covariance(i, 0), c.covariance(i, 1), c.covariance(i, 2)});
    objects.push_back({{"center", to_json(c.center)}, {"axis", to_json(c.axis)},
                       {"radius_m", c.radius}, {"height_m", c.height}, {"points", c.points},
                       {"mean", to_json(c.mean)}, {"covariance", cov},
                       {"pca_axis", to_json(c.pca_axis)}, {"circle_rms_m", c.circle_rms},
                       {"touches_border", c.touches_border}});
  }
  out["objects"] = objects;
  nlohmann::json rejected = nlohmann::json::array();
  for (const auto& c : r.rejected) {
    rejected.push_back({{"verdict", perception::to_string(c.verdict)}, {"mean", to_json(c.mean)},
                        {"points", c.points}});
  }
  out["rejected"] = rejected;
  return out;
}

}  // namespace

void add_detect_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("detect", "Detect upright cylinders on a pallet in a PCD cloud (Algorithm 1)");
  auto* cloud_path = cmd->add_option("cloud", "PCD file (organized or not)")->required()->check(CLI::ExistingFile);
  auto* config_path = cmd->add_option("--config", "YAML file with DetectorConfig keys")->check(CLI::ExistingFile);
  auto* pose = cmd->add_option("--T-world-camera", "Camera pose \"x y z qx qy qz qw\"; without it "
                                                   "the cloud is taken to be in the world frame (z up)");
  auto* json = cmd->add_flag("--json")->description("Print one JSON object instead of text");
  cmd->callback([&exit_code, cloud_path, config_path, pose, json] {
    perception::DetectorConfig config;
    if (config_path->count() > 0) {
      config = perception::detector_config_from(ConfigNode::load_file(config_path->as<std::string>()));
    }
    const Eigen::Isometry3d T_world_camera = pose->count() > 0
                                                 ? parse_pose_xyz_quat(pose->as<std::string>())
                                                 : Eigen::Isometry3d::Identity();
    const auto cloud = perception::read_pcd(cloud_path->as<std::string>());
    const auto result = perception::detect_objects(cloud, T_world_camera, config);
    if (json->count() > 0) {
      fmt::print("{}\n", detection_json(result).dump(2));
    } else {
      fmt::print("{}: {} of {} points valid, plane {}", cloud_path->as<std::string>(),
                 result.valid_points, cloud.size(), perception::to_string(result.plane_status));
      if (result.plane_status == perception::PlaneStatus::kFound) {
        fmt::print(" at {:.3f} m ({} inliers)", result.plane.plane.offset, result.plane.inliers);
      }
      fmt::print(", {} object(s)\n", result.cylinders.size());
      for (const auto& c : result.cylinders) {
        fmt::print("  cylinder at ({:.3f}, {:.3f}, {:.3f}) m, radius {:.1f} mm, height {:.1f} mm, {} points{}\n",
                   c.center.x(), c.center.y(), c.center.z(), 1e3 * c.radius, 1e3 * c.height, c.points,
                   c.touches_border ? " (at the image border)" : "");
      }
    }
    exit_code = result.status == perception::DetectionStatus::kFound ? kExitOk : kExitNotFound;
  });
}

void add_detect_pallet_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("detect-pallet", "Find the front of one of the catalogue's pallets in a PCD cloud from the truck");
  auto* cloud_path = cmd->add_option("cloud", "PCD file (organized or not)")->required()->check(CLI::ExistingFile);
  auto* pose = cmd->add_option("--T-world-camera", "Sensor pose \"x y z qx qy qz qw\" (world z up, floor at "
                                                   "z = 0); without it the cloud is taken to be in the world frame");
  auto* catalog_path = cmd->add_option("--catalog", "Catalogue of the known pallets (default: models/apple/catalog.yaml "
                                                    "of the data root, see data_root)")
                           ->check(CLI::ExistingFile);
  auto* json = cmd->add_flag("--json")->description("Print one JSON object instead of text");
  cmd->callback([&exit_code, cloud_path, pose, catalog_path, json] {
    const std::filesystem::path catalog_file = catalog_path->count() > 0
                                                   ? std::filesystem::path(catalog_path->as<std::string>())
                                                   : data_root() / "models" / "apple" / "catalog.yaml";
    const catalog::Catalog catalog = catalog::load_catalog(catalog_file);
    const Eigen::Isometry3d T_world_camera = pose->count() > 0
                                                 ? parse_pose_xyz_quat(pose->as<std::string>())
                                                 : Eigen::Isometry3d::Identity();
    const auto cloud = perception::read_pcd(cloud_path->as<std::string>());
    const auto r = perception::detect_pallet(cloud, T_world_camera, catalog.pallets);
    const bool found = r.status == perception::PalletStatus::kFound;
    if (json->count() > 0) {
      nlohmann::json out{{"status", perception::to_string(r.status)}, {"valid_points", r.valid_points},
                         {"invalid_points", r.invalid_points}, {"band_points", r.band_points},
                         {"face_attempts", r.face_attempts}};
      if (r.status != perception::PalletStatus::kEmptyCloud && r.status != perception::PalletStatus::kNoFloor) {
        out["floor"] = {{"normal", to_json(r.floor.normal)}, {"offset_m", r.floor.offset}};
      }
      if (found) {
        out["pallet"] = r.model.pallet;
        out["side"] = r.model.long_side ? "long" : "short";
        out["pose"] = {{"x", r.pose.x}, {"y", r.pose.y}, {"yaw", r.pose.yaw}};
        out["center_xy"] = {r.center_xy.x(), r.center_xy.y()};
        out["face_width_m"] = r.face_width;
        out["pocket_top_m"] = r.pocket_top;
        out["face_inliers"] = r.face_inliers;
        nlohmann::json pockets = nlohmann::json::array();
        for (const auto& p : r.pockets) pockets.push_back({{"center", to_json(p.center)}, {"width_m", p.width}});
        out["pockets"] = pockets;
      }
      nlohmann::json rejected = nlohmann::json::array();
      for (const auto& f : r.rejected) {
        rejected.push_back({{"reason", perception::to_string(f.reason)}, {"width_m", f.width},
                            {"inliers", f.inliers}, {"pockets", f.pockets}});
      }
      out["rejected"] = rejected;
      fmt::print("{}\n", out.dump(2));
    } else {
      fmt::print("{}: {} of {} points valid, {}", cloud_path->as<std::string>(), r.valid_points, cloud.size(),
                 perception::to_string(r.status));
      if (found) {
        fmt::print(": {} at ({:.3f}, {:.3f}) m, yaw {:.2f} deg, face {:.3f} m wide, centre ({:.3f}, {:.3f}) m\n",
                   perception::face_name(r.model), r.pose.x, r.pose.y, r.pose.yaw * 180.0 / std::numbers::pi, r.face_width,
                   r.center_xy.x(), r.center_xy.y());
        for (const auto& p : r.pockets) {
          fmt::print("  pocket at ({:.3f}, {:.3f}, {:.3f}) m, {:.0f} mm wide\n", p.center.x(), p.center.y(),
                     p.center.z(), 1e3 * p.width);
        }
      } else {
        fmt::print(" ({} face(s) rejected)\n", r.rejected.size());
      }
    }
    exit_code = found ? kExitOk : kExitNotFound;
  });
}

void add_eval_detect_command(CLI::App& eval, int& exit_code) {
  auto* cmd = eval.add_subcommand("detect", "Detector accuracy on generated scenes with ground truth");
  auto* scenes = cmd->add_option("--scenes", "Number of scenes")->default_val(500)->check(CLI::Range(1, 1000000));
  auto* seed = cmd->add_option("--seed", "Seed of the scene generator")->default_val(1);
  auto* family = cmd->add_option("--scene", "Scene family: scattered (goods apart, distractors) or dense (rows of one kind, "
                                            "touching or 0-3 cm apart; a bottle counts from a third of it visible)")
                     ->default_val("scattered")
                     ->check(CLI::IsMember({"scattered", "dense"}));
  auto* config_path = cmd->add_option("--config", "YAML file with DetectorConfig keys")->check(CLI::ExistingFile);
  auto* json = cmd->add_flag("--json")->description("Print one JSON object instead of text");
  cmd->callback([&exit_code, scenes, seed, family, config_path, json] {
    perception::DetectionEvalConfig config{.scenes = scenes->as<int>(), .seed = seed->as<std::uint64_t>()};
    if (family->as<std::string>() == "dense") {
      config.scene.layout = perception::SceneLayout::kDense;
      config.min_visible_fraction = 1.0 / 3.0;
    }
    if (config_path->count() > 0) {
      config.detector = perception::detector_config_from(ConfigNode::load_file(config_path->as<std::string>()));
    }
    const auto start = std::chrono::steady_clock::now();
    const auto r = perception::evaluate_detection(config);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool goals = r.recall >= 0.99 && r.precision >= 0.99 && r.center_error_m.median <= 0.005 &&
                       r.axis_error_deg.median <= 2.0 && r.radius_error_m.median <= 0.003;
    if (json->count() > 0) {
      nlohmann::json out{{"scenes", r.scenes}, {"seed", config.seed}, {"family", family->as<std::string>()}, {"required", r.required},
                         {"true_positives", r.true_positives}, {"false_positives", r.false_positives},
                         {"ignored", r.ignored}, {"no_plane_scenes", r.no_plane_scenes},
                         {"recall", r.recall}, {"precision", r.precision},
                         {"center_error_m", to_json(r.center_error_m)},
                         {"axis_error_deg", to_json(r.axis_error_deg)},
                         {"radius_error_m", to_json(r.radius_error_m)},
                         {"height_error_m", to_json(r.height_error_m)},
                         {"goals_met", goals}, {"seconds", seconds}};
      fmt::print("{}\n", out.dump(2));
    } else {
      fmt::print("{} scenes (seed {}): recall {:.4f} ({}/{}), precision {:.4f} ({} false positives)\n",
                 r.scenes, config.seed, r.recall, r.true_positives, r.required, r.precision, r.false_positives);
      fmt::print("  error      median     p95\n");
      fmt::print("  centre   {:7.2f} mm {:7.2f} mm\n", 1e3 * r.center_error_m.median, 1e3 * r.center_error_m.p95);
      fmt::print("  axis     {:7.3f} deg{:7.3f} deg\n", r.axis_error_deg.median, r.axis_error_deg.p95);
      fmt::print("  radius   {:7.2f} mm {:7.2f} mm\n", 1e3 * r.radius_error_m.median, 1e3 * r.radius_error_m.p95);
      fmt::print("  height   {:7.2f} mm {:7.2f} mm\n", 1e3 * r.height_error_m.median, 1e3 * r.height_error_m.p95);
      fmt::print("  goals {}\n", goals ? "met" : "NOT met");
    }
    exit_code = goals ? kExitOk : kExitNotFound;
  });
}

}  // namespace apple::cli
