// ObstacleDistance and CapsuleSeparation: distances between robot primitives and obstacles.

#include <stdexcept>
#include <type_traits>
#include <utility>

#include "apple/control/task_library.hpp"
#include "apple/core/distance.hpp"

namespace apple::control {
namespace {

/// A robot capsule in the root frame and the link that carries it.
std::pair<Capsule, int> place_capsule(const TaskContext& context, const RobotCapsule& capsule) {
  if (const auto* model = std::get_if<ModelCapsule>(&capsule)) {
    return {robot::capsule_in_root(context.model, context.data, model->index),
            context.model.capsules()[static_cast<std::size_t>(model->index)].link};
  }
  const auto& on_link = std::get<robot::LinkCapsule>(capsule);
  const Eigen::Isometry3d& T = context.data.T_root_link[static_cast<std::size_t>(on_link.link)];
  return {Capsule{.a = T * on_link.a_link, .b = T * on_link.b_link, .radius = on_link.radius}, on_link.link};
}

/// The robot primitive in the root frame, as a core geometry type, and the link that carries it.
struct PlacedPrimitive {
  std::variant<Point, Sphere, Capsule> shape;
  int link = -1;
};

PlacedPrimitive place(const TaskContext& context, const RobotPrimitive& primitive) {
  return std::visit(
      [&](const auto& p) -> PlacedPrimitive {
        using T = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<T, LinkPoint>) {
          return {Point{context.data.T_root_link[static_cast<std::size_t>(p.link)] * p.p_link}, p.link};
        } else if constexpr (std::is_same_v<T, LinkSphere>) {
          return {Sphere{.center = context.data.T_root_link[static_cast<std::size_t>(p.link)] * p.center_link,
                         .radius = p.radius},
                  p.link};
        } else {
          const auto [capsule, link] = place_capsule(context, p);
          return {capsule, link};
        }
      },
      primitive);
}

/// True when core/distance.hpp has distance(A, B) for these types.
template <typename A, typename B>
constexpr bool kSupported = requires(const A& a, const B& b) { distance(a, b); };

template <typename A>
constexpr bool supported_against(const Obstacle& obstacle) {
  return std::visit([](const auto& b) { return kSupported<A, std::decay_t<decltype(b)>>; }, obstacle);
}

bool pair_supported(const RobotPrimitive& robot, const Obstacle& obstacle) {
  if (std::holds_alternative<LinkPoint>(robot)) return supported_against<Point>(obstacle);
  if (std::holds_alternative<LinkSphere>(robot)) return supported_against<Sphere>(obstacle);
  return supported_against<Capsule>(obstacle);
}

}  // namespace

ObstacleDistance::ObstacleDistance(RobotPrimitive robot, Obstacle obstacle, double min_distance)
    : robot_(robot), obstacle_(obstacle), min_distance_(min_distance) {
  if (!pair_supported(robot_, obstacle_)) {
    throw std::invalid_argument("ObstacleDistance: no distance between robot primitive " +
                                std::to_string(robot_.index()) + " and obstacle kind " +
                                std::to_string(obstacle_.index()) +
                                " (supported: point-plane, sphere-plane/sphere/capsule/box, capsule-plane/sphere/capsule)");
  }
}

void ObstacleDistance::set_obstacle(const Obstacle& obstacle) {
  if (obstacle.index() != obstacle_.index() && !pair_supported(robot_, obstacle)) {
    throw std::invalid_argument("ObstacleDistance::set_obstacle: unsupported obstacle kind");
  }
  obstacle_ = obstacle;
}

std::string ObstacleDistance::name() const {
  static constexpr const char* kObstacleKinds[] = {"plane", "sphere", "capsule", "box"};
  const std::string robot = std::visit(
      [](const auto& p) -> std::string {
        using T = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<T, LinkPoint>) return "point on link " + std::to_string(p.link);
        else if constexpr (std::is_same_v<T, LinkSphere>) return "sphere on link " + std::to_string(p.link);
        else if constexpr (std::is_same_v<T, ModelCapsule>) return "capsule " + std::to_string(p.index);
        else return "capsule on link " + std::to_string(p.link);
      },
      robot_);
  return "obstacle distance (" + robot + " to " + kObstacleKinds[obstacle_.index()] + ")";
}

void ObstacleDistance::evaluate(const TaskContext& context, TaskRows& out) const {
  const PlacedPrimitive placed = place(context, robot_);
  const Distance d = std::visit(
      [](const auto& a, const auto& b) -> Distance {
        if constexpr (kSupported<std::decay_t<decltype(a)>, std::decay_t<decltype(b)>>) {
          return distance(a, b);
        } else {
          return {};  // excluded by the constructor
        }
      },
      placed.shape, obstacle_);
  robot::Jacobian J;
  robot::point_jacobian_in_root(context.model, context.data, placed.link, d.point_a, J);
  out.e[0] = d.value;
  out.e_lower[0] = min_distance_;
  out.e_upper[0] = kInf;
  out.J.row(0) = d.normal.transpose() * J.topRows<3>();
}

void CapsuleSeparation::evaluate(const TaskContext& context, TaskRows& out) const {
  const auto [a, link_a] = place_capsule(context, a_);
  const auto [b, link_b] = place_capsule(context, b_);
  const Distance d = distance(a, b);
  robot::Jacobian J_a, J_b;
  robot::point_jacobian_in_root(context.model, context.data, link_a, d.point_a, J_a);
  robot::point_jacobian_in_root(context.model, context.data, link_b, d.point_b, J_b);
  out.e[0] = d.value;
  out.e_lower[0] = min_distance_;
  out.e_upper[0] = kInf;
  out.J.row(0) = d.normal.transpose() * (J_a.topRows<3>() - J_b.topRows<3>());
}

}  // namespace apple::control
