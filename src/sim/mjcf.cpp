// The scenario's MJCF scene. The robot's body tree and actuation come from models/ by <include>
// (the files are placed in MuJoCo's virtual file system under their base names by world.cpp); the
// truck, pallets, goods and hall are generated here from the Scenario.

#include <fmt/core.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "apple/sim/warehouse.hpp"
#include "apple/sim/world.hpp"

namespace apple::sim {
namespace {

void box(std::string& out, std::string_view klass, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
         double yaw = 0.0, std::string_view name = {}) {
  out += fmt::format("      <geom {}class=\"{}\" type=\"box\" pos=\"{:.6f} {:.6f} {:.6f}\" size=\"{:.6f} {:.6f} {:.6f}\" euler=\"0 0 {:.9f}\"/>\n",
                     name.empty() ? std::string() : fmt::format("name=\"{}\" ", name), klass, centre.x(), centre.y(),
                     centre.z(), half.x(), half.y(), half.z(), yaw);
}

// Pallet geoms in the pallet body frame (origin at the floor centre of the footprint): the top deck
// and three stringers along x, leaving fork pockets.
void pallet_geoms(std::string& out, const catalog::PalletGeometry& pallet) {
  const Eigen::Vector3d size(pallet.length_m, pallet.width_m, pallet.height_m);
  const double deck = pallet.board_m;
  box(out, "apple_pallet", {0, 0, size.z() - 0.5 * deck}, {0.5 * size.x(), 0.5 * size.y(), 0.5 * deck});
  const double leg = size.z() - deck;
  for (double y : {-0.5 * size.y() + 0.05, 0.0, 0.5 * size.y() - 0.05}) {
    box(out, "apple_pallet", {0, y, 0.5 * leg}, {0.5 * size.x(), 0.05, 0.5 * leg});
  }
}

}  // namespace

std::string scene_mjcf(const Scenario& s) {
  std::string out;
  out += fmt::format("<mujoco model=\"apple_{}\">\n", s.name);
  out += "  <compiler angle=\"radian\" eulerseq=\"XYZ\"/>\n";
  out += fmt::format(
      "  <option timestep=\"{}\" integrator=\"Euler\" cone=\"pyramidal\" impratio=\"1\">\n"
      "    <flag multiccd=\"enable\" warmstart=\"enable\"/>\n  </option>\n",
      s.timestep_s);
  // Buffers sized from the scene: MuJoCo 2.2.2 allocates dense njmax x njmax constraint matrices
  // and clears them on every mj_resetData, so a generous fixed njmax costs ~50 ms per World. The
  // default scenario uses at most 120 contacts, 483 rows and 135k stack entries with all goods awake.
  const std::size_t contacts = 60 + 8 * s.goods.size();
  const std::size_t rows = 4 * contacts + 100;  // pyramidal cone, condim 3: 4 rows per contact
  out += fmt::format("  <size nconmax=\"{}\" njmax=\"{}\" nstack=\"{}\"/>\n", contacts, rows, 50000 + 300 * rows);
  // extent scales the clipping planes: zfar = 6 extents covers the hall from the overview camera.
  out += fmt::format("  <statistic extent=\"{:.1f}\" center=\"0 0 1\"/>\n", std::max(10.0, 0.25 * s.hall_size_m.maxCoeff()));
  out += "  <visual><global offwidth=\"1280\" offheight=\"960\"/><map znear=\"0.005\" zfar=\"6\"/>"
         "<quality shadowsize=\"0\" offsamples=\"0\"/></visual>\n";
  out += "  <include file=\"apple_iiwa14_vf2_actuation.xml\"/>\n";
  out += R"(  <default>
    <default class="apple_static"><geom contype="1" conaffinity="1" rgba="0.6 0.6 0.62 1" group="0"/></default>
    <default class="apple_truck"><geom contype="4" conaffinity="1" rgba="0.8 0.1 0.1 1" group="0"/></default>
    <default class="apple_truck_visual"><geom contype="0" conaffinity="0" rgba="0.15 0.15 0.15 1" group="0"/></default>
    <default class="apple_pallet"><geom contype="1" conaffinity="1" friction="0.6 0.005 0.0001" rgba="0.76 0.6 0.42 1" group="0"/></default>
    <default class="apple_load"><geom contype="1" conaffinity="1" rgba="0.55 0.45 0.3 1" group="0"/></default>
    <default class="apple_person"><geom contype="0" conaffinity="0" group="0"/></default>
    <default class="apple_goods"><geom contype="1" conaffinity="1" condim="3" friction="0.6 0.005 0.0001" group="3" rgba="0.5 0.5 0.5 0.3"/></default>
    <default class="apple_goods_visual"><geom type="cylinder" contype="0" conaffinity="0" group="0"/></default>
  </default>
)";
  out += "  <worldbody>\n";
  out += "    <light directional=\"true\" pos=\"0 0 6\" dir=\"0.3 0.2 -1\" castshadow=\"false\"/>\n";
  const double hx = 0.5 * s.hall_size_m.x(), hy = 0.5 * s.hall_size_m.y(), wh = s.wall_height_m;
  out += fmt::format("    <geom name=\"floor\" class=\"apple_static\" type=\"plane\" size=\"{} {} 2\" rgba=\"0.45 0.45 0.42 1\"/>\n", hx, hy);
  // Hall: every wall, pillar and rack is a static body of its own, so MuJoCo's broad phase (body
  // bounding boxes) never pairs the goods or the robot with hall geoms that are metres away.
  const auto hall_body = [&](const std::string& name) { out += fmt::format("    <body name=\"{}\">\n", name); };
  const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 4> walls = {{
      {{hx + 0.1, 0, 0.5 * wh}, {0.1, hy + 0.2, 0.5 * wh}},
      {{-hx - 0.1, 0, 0.5 * wh}, {0.1, hy + 0.2, 0.5 * wh}},
      {{0, hy + 0.1, 0.5 * wh}, {hx, 0.1, 0.5 * wh}},
      {{0, -hy - 0.1, 0.5 * wh}, {hx, 0.1, 0.5 * wh}},
  }};
  for (std::size_t i = 0; i < walls.size(); ++i) {
    hall_body(fmt::format("hall_wall_{}", i));
    box(out, "apple_static", walls[i].first, walls[i].second);
    out += "    </body>\n";
  }
  for (std::size_t i = 0; i < s.pillars.size(); ++i) {
    const Eigen::Vector2d& p = s.pillars[i];
    hall_body(fmt::format("hall_pillar_{}", i));
    box(out, "apple_static", {p.x(), p.y(), 0.5 * wh}, {0.2, 0.2, 0.5 * wh});
    out += "    </body>\n";
  }
  for (std::size_t i = 0; i < s.racks.size(); ++i) {
    const RackSpec& rack = s.racks[i];
    hall_body(fmt::format("hall_rack_{}", i));
    const double c = std::cos(rack.pose.theta_rad), sn = std::sin(rack.pose.theta_rad);
    const auto at = [&](double x, double y, double z) {
      return Eigen::Vector3d(rack.pose.x_m + c * x - sn * y, rack.pose.y_m + sn * x + c * y, z);
    };
    const Eigen::Vector3d half = 0.5 * rack.size_m;
    for (double ux : {-half.x() + 0.05, half.x() - 0.05}) {
      for (double uy : {-half.y() + 0.05, half.y() - 0.05}) {
        box(out, "apple_static", at(ux, uy, half.z()), {0.05, 0.05, half.z()}, rack.pose.theta_rad);
      }
    }
    for (int level = 0; level < rack.levels; ++level) {
      const double z = 0.1 + level * rack.size_m.z() / rack.levels;
      box(out, "apple_static", at(0, 0, z), {half.x(), half.y(), 0.03}, rack.pose.theta_rad);
    }
    // Stored EUR pallets, their long side across the rack, each under its wrapped load.
    if (!rack.stored_load_m.empty()) {
      const catalog::PalletGeometry& eur = s.catalog.pallet("eur");
      for (int level = 0; level < rack.levels; ++level) {
        const double shelf_top = 0.13 + level * rack.size_m.z() / rack.levels;
        for (int slot = 0; slot < rack.slots; ++slot) {
          const double load = rack.stored_load_m[static_cast<std::size_t>(level * rack.slots + slot)];
          if (load <= 0.0) continue;
          const double x = (slot + 0.5) * rack.size_m.x() / rack.slots - half.x();
          box(out, "apple_pallet", at(x, 0, shelf_top + 0.5 * eur.height_m), {0.5 * eur.width_m, 0.5 * eur.length_m, 0.5 * eur.height_m},
              rack.pose.theta_rad);
          box(out, "apple_load", at(x, 0, shelf_top + eur.height_m + 0.5 * load), {0.5 * eur.width_m - 0.02, 0.5 * eur.length_m - 0.02, 0.5 * load},
              rack.pose.theta_rad);
        }
      }
    }
    out += "    </body>\n";
  }

  // The CitiTruck, a dynamic body on planar joints driven by the truck plant (truck.cpp, docs/
  // simulation.md "Truck"), so that a pallet on its forks is carried by contact and friction. The
  // body starts at the scenario's pose; the slide axes are given in its frame so that they are the
  // hall's x and y. Base frame at the fixed (fork-wheel) axle, x towards the steer wheel, forks
  // pointing backwards. The geoms clear the floor by 2 cm: only the (visual) wheels would touch it.
  const double c_truck = std::cos(s.truck.theta_rad), s_truck = std::sin(s.truck.theta_rad);
  out += fmt::format("    <body name=\"truck_base\" pos=\"{:.6f} {:.6f} 0\" euler=\"0 0 {:.9f}\">\n", s.truck.x_m, s.truck.y_m,
                     s.truck.theta_rad);
  out += fmt::format("      <joint name=\"truck_x\" type=\"slide\" axis=\"{:.12f} {:.12f} 0\"/>\n", c_truck, -s_truck);
  out += fmt::format("      <joint name=\"truck_y\" type=\"slide\" axis=\"{:.12f} {:.12f} 0\"/>\n", s_truck, c_truck);
  out += "      <joint name=\"truck_yaw\" type=\"hinge\" axis=\"0 0 1\"/>\n";
  // ASSUMED: 900 kg with the battery, its centre of mass over the drive unit.
  out += "      <inertial pos=\"1.3 0 0.5\" mass=\"900\" diaginertia=\"135 255 174\"/>\n";
  constexpr double kClearance = 0.02;
  box(out, "apple_truck", {1.55, 0.0, 0.5 * (1.2 + kClearance)}, {0.35, 0.3, 0.5 * (1.2 - kClearance)});  // drive unit and battery
  const catalog::TruckGeometry& truck_geometry = s.catalog.truck;
  box(out, "apple_truck", {truck_geometry.mast_front_x_m + 0.03, 0.0, 0.5 * (1.5 + kClearance)},
      {0.03, 0.3, 0.5 * (1.5 - kClearance)});  // mast / load backrest
  // The arm's mount (ASSUMED): a column beside the pallet's footprint and a bracket over to the arm's
  // base (FACTS.md: (0.114, -0.265, 0.595)), high enough for a loaded pallet to pass under it when
  // the truck drives out of a lowered pallet.
  box(out, "apple_truck", {0.114, -0.40, 0.5 * (0.595 + kClearance)}, {0.07, 0.05, 0.5 * (0.595 - kClearance)});
  box(out, "apple_truck", {0.114, -0.29, 0.56}, {0.07, 0.11, 0.035});
  const double wheel_radius = 0.5 * truck_geometry.drive_wheel_diameter_m;
  out += fmt::format("      <geom class=\"apple_truck_visual\" type=\"cylinder\" pos=\"{:.6f} 0 {:.6f}\" euler=\"1.5707963 0 0\" size=\"{:.6f} 0.03\"/>\n",
                     truck_geometry.wheelbase_m, wheel_radius, wheel_radius);
  // The lift: forks and their carriage on a vertical slide, at the carrying height when the joint
  // is at 0 (so the half pallet of the scenario starts resting on them).
  out += "      <body name=\"truck_forks\">\n";
  out += "        <joint name=\"truck_fork_lift\" type=\"slide\" axis=\"0 0 1\"/>\n";
  out += fmt::format("        <inertial pos=\"{:.6f} 0 {:.6f}\" mass=\"40\" diaginertia=\"1 6 6\"/>\n",  // ASSUMED
                     truck_geometry.mast_front_x_m - 0.5 * truck_geometry.fork_length_m, truck_geometry.fork_top_z_m);
  for (const double side : {1.0, -1.0}) {  // forks, from the backrest backwards
    box(out, "apple_truck",
        {truck_geometry.mast_front_x_m - 0.5 * truck_geometry.fork_length_m, side * truck_geometry.fork_center_y_m,
         truck_geometry.fork_top_z_m - 0.5 * truck_geometry.fork_thickness_m},
        {0.5 * truck_geometry.fork_length_m, 0.5 * truck_geometry.fork_width_m, 0.5 * truck_geometry.fork_thickness_m});
  }
  out += "      </body>\n";
  out += "      <include file=\"apple_iiwa14_vf2.xml\"/>\n";
  out += "      <site name=\"lidar\" pos=\"1.7 0 1.9\"/>\n";
  // The fork camera looks along -x pitched down: its optical frame (z forward, x right, y down) is
  // the site; the MuJoCo camera (looking along its -z, y up) is the site turned by pi about x.
  const catalog::ForkCameraMount& fork_camera = truck_geometry.fork_camera;
  const Eigen::Matrix3d R_base_optical =
      (Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(fork_camera.pitch_down_rad, Eigen::Vector3d::UnitY()))
          .toRotationMatrix() *
      (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  const auto xyaxes = [](const Eigen::Matrix3d& R) {
    return fmt::format("{:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}", R(0, 0), R(1, 0), R(2, 0), R(0, 1), R(1, 1), R(2, 1));
  };
  const Eigen::Matrix3d R_base_mujoco = R_base_optical * Eigen::Vector3d(1, -1, -1).asDiagonal();
  out += fmt::format("      <site name=\"fork_camera\" pos=\"{:.6f} {:.6f} {:.6f}\" xyaxes=\"{}\"/>\n", fork_camera.x_m, fork_camera.y_m,
                     fork_camera.z_m, xyaxes(R_base_optical));
  out += fmt::format("      <camera name=\"fork_camera\" pos=\"{:.6f} {:.6f} {:.6f}\" xyaxes=\"{}\" fovy=\"45\"/>\n", fork_camera.x_m,
                     fork_camera.y_m, fork_camera.z_m, xyaxes(R_base_mujoco));
  out += "    </body>\n";

  if (s.half_pallet_on_forks || s.half_pallet_on_floor) {
    const catalog::PalletGeometry& half = s.catalog.pallet("eur_half");
    Pose2 pose = s.half_pallet_on_floor.value_or(Pose2{});
    double z = 0.0;
    if (s.half_pallet_on_forks) {
      const double px = s.catalog.truck.load_center_x_m;
      pose = {s.truck.x_m + std::cos(s.truck.theta_rad) * px, s.truck.y_m + std::sin(s.truck.theta_rad) * px, s.truck.theta_rad};
      z = s.catalog.deck_top_on_forks(half) - half.height_m;  // the deck's underside on the forks
    }
    out += fmt::format("    <body name=\"half_pallet\" pos=\"{:.6f} {:.6f} {:.6f}\" euler=\"0 0 {:.9f}\">\n      <freejoint/>\n",
                       pose.x_m, pose.y_m, z, pose.theta_rad);
    out += fmt::format("      <inertial pos=\"0 0 0.08\" mass=\"{}\" diaginertia=\"0.3 0.5 0.75\"/>\n", half.mass_kg);
    pallet_geoms(out, half);
    out += "    </body>\n";
  }
  for (const PalletSpec& pallet : s.pallets) {
    out += fmt::format("    <body name=\"{}\" pos=\"{:.6f} {:.6f} 0\" euler=\"0 0 {:.9f}\">\n", pallet.name,
                       pallet.pose.x_m, pallet.pose.y_m, pallet.pose.theta_rad);
    pallet_geoms(out, pallet.geometry);
    if (pallet.load_height_m > 0.0) {
      box(out, "apple_load", {0, 0, pallet.geometry.height_m + 0.5 * pallet.load_height_m},
          {0.5 * pallet.geometry.length_m - 0.02, 0.5 * pallet.geometry.width_m - 0.02, 0.5 * pallet.load_height_m});
    }
    out += "    </body>\n";
  }
  // People: kinematic walkers (mocap bodies moved by World::step along their paths), seen by the
  // sensors, touched by nothing. Legs, torso, head; the vest a band round the torso.
  for (const PersonSpec& person : s.people) {
    const Pose2 start = person_pose(person, 0.0);
    out += fmt::format("    <body name=\"{}\" mocap=\"true\" pos=\"{:.6f} {:.6f} 0\" euler=\"0 0 {:.9f}\">\n", person.name, start.x_m,
                       start.y_m, start.theta_rad);
    out += "      <geom class=\"apple_person\" type=\"capsule\" fromto=\"0 0 0.12 0 0 0.85\" size=\"0.12\" rgba=\"0.2 0.2 0.35 1\"/>\n";
    out += "      <geom class=\"apple_person\" type=\"capsule\" fromto=\"0 0 0.95 0 0 1.4\" size=\"0.17\" rgba=\"0.3 0.3 0.3 1\"/>\n";
    out += "      <geom class=\"apple_person\" type=\"sphere\" pos=\"0 0 1.64\" size=\"0.11\" rgba=\"0.85 0.7 0.55 1\"/>\n";
    if (person.vest) {
      out += "      <geom class=\"apple_person\" type=\"cylinder\" fromto=\"0 0 1.0 0 0 1.4\" size=\"0.18\" rgba=\"1 0.85 0 1\"/>\n";
    }
    out += "    </body>\n";
  }
  // Goods: the visual cylinder (rendered, ray cast) and a collision model MuJoCo 2.2.2 handles with
  // analytic colliders (docs/simulation.md, "Goods collision model"): a capsule for the wall and a
  // thin square foot inscribed in the bottom disc that the good stands on. The capsule's lowest point
  // is kFootClearance above the foot's bottom, so a standing good touches its support only by the foot.
  constexpr double kFootHalfHeight = 0.004, kFootClearance = 0.001;
  for (const GoodsSpec& g : s.goods) {
    const catalog::GoodsGeometry& shape = g.shape;
    const double r = shape.radius_m, h = shape.height_m, m = shape.mass_kg;
    if (!(r > 0.0 && h > 2.0 * r && m > 0.0)) {
      throw std::invalid_argument(fmt::format("scene_mjcf: good '{}' ({}) has radius {} m, height {} m, mass {} kg: expected positive, "
                                              "height above the diameter", g.name, g.where, r, h, m));
    }
    const char* rgba = shape.name == "bottle" ? "0.25 0.15 0.05 1" : "0.75 0.78 0.8 1";
    out += fmt::format("    <body name=\"{}\" pos=\"{:.6f} {:.6f} {:.6f}\">\n      <freejoint/>\n", g.name,
                       g.p_world_bottom.x(), g.p_world_bottom.y(), g.p_world_bottom.z() + 0.5 * h + 1e-4);
    // Solid cylinder of the good's mass and size.
    const double i_xx = m * (3.0 * r * r + h * h) / 12.0, i_zz = 0.5 * m * r * r;
    out += fmt::format("      <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"{:.9g} {:.9g} {:.9g}\"/>\n", m, i_xx, i_xx, i_zz);
    out += fmt::format("      <geom class=\"apple_goods_visual\" size=\"{} {}\" rgba=\"{}\"/>\n", r, 0.5 * h, rgba);
    out += fmt::format("      <geom class=\"apple_goods\" type=\"capsule\" fromto=\"0 0 {:.6f} 0 0 {:.6f}\" size=\"{}\"/>\n",
                       -0.5 * h + r + kFootClearance, 0.5 * h - r, r);
    const double a = r / std::numbers::sqrt2;
    out += fmt::format("      <geom class=\"apple_goods\" type=\"box\" pos=\"0 0 {:.6f}\" size=\"{:.6f} {:.6f} {}\"/>\n    </body>\n",
                       -0.5 * h + kFootHalfHeight, a, a, kFootHalfHeight);
  }
  // The fixed camera of the scene pictures (`apple sim`, `apple run`): beside the truck on the
  // storage side, looking at the half pallet on the forks and the goods in front of the arm.
  // MuJoCo cameras look along their -z with y up: x = forward x up, y = x x forward.
  const Eigen::Matrix3d R_truck = Eigen::AngleAxisd(s.truck.theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d truck(s.truck.x_m, s.truck.y_m, 0.0);
  const Eigen::Vector3d eye = truck + R_truck * Eigen::Vector3d(-0.9, -2.5, 2.1);
  const Eigen::Vector3d forward = (truck + R_truck * Eigen::Vector3d(0.75, -0.55, 0.2) - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  out += fmt::format("    <camera name=\"scene\" pos=\"{:.3f} {:.3f} {:.3f}\" xyaxes=\"{:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f}\" fovy=\"50\"/>\n",
                     eye.x(), eye.y(), eye.z(), right.x(), right.y(), right.z(), up.x(), up.y(), up.z());
  // The hall from above (`apple sim`'s overview.png): fovy 40 degrees, high enough for the whole
  // hall in a 4:3 picture with 5 % to spare.
  const double tan_half = std::tan(20.0 * std::numbers::pi / 180.0);
  const double height = 1.05 * std::max(hx / (tan_half * 4.0 / 3.0), hy / tan_half);
  out += fmt::format("    <camera name=\"overview\" pos=\"0 0 {:.3f}\" xyaxes=\"1 0 0 0 1 0\" fovy=\"40\"/>\n", height);
  out += "  </worldbody>\n</mujoco>\n";
  return out;
}

}  // namespace apple::sim
