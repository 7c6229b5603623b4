#include "apple/control/task_library.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "apple/core/distance.hpp"
#include "apple/core/se3.hpp"

namespace apple::control {
namespace {

const Eigen::Isometry3d& link_pose(const TaskContext& context, int link) {
  return context.data.T_root_link[static_cast<std::size_t>(link)];
}

Eigen::Vector3d point_in_root(const TaskContext& context, const LinkPoint& point) {
  return link_pose(context, point.link) * point.p_link;
}

Eigen::Vector3d axis_in_root(const TaskContext& context, const LinkAxis& axis) {
  return link_pose(context, axis.link).linear() * axis.u_link;
}

/// Geometric Jacobian (6 x dof) of the point `p_root` moving with `link`.
robot::Jacobian jacobian_at(const TaskContext& context, int link, const Eigen::Vector3d& p_root) {
  robot::Jacobian J;
  robot::point_jacobian_in_root(context.model, context.data, link, p_root, J);
  return J;
}

/// Writes one equality or inequality row: e, its allowed set, and J = linear_part·J_v + angular_part·J_ω.
void write_row(TaskRows& out, int row, double e, double e_lower, double e_upper, const robot::Jacobian& J,
               const Eigen::Vector3d& linear_part, const Eigen::Vector3d& angular_part) {
  out.e[row] = e;
  out.e_lower[row] = e_lower;
  out.e_upper[row] = e_upper;
  out.J.row(row) = linear_part.transpose() * J.topRows<3>() + angular_part.transpose() * J.bottomRows<3>();
}

/// The inverse of SO(3)'s left Jacobian at rotation vector phi: d log(R)/dt = J_l⁻¹(phi) ω for
/// Ṙ = [ω]x R.
Eigen::Matrix3d inverse_left_jacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d S = skew(phi);
  // 1/θ² - (1 + cos θ)/(2 θ sin θ), whose limit at 0 is 1/12.
  const double c = theta < 1e-4 ? 1.0 / 12.0 + theta * theta / 720.0
                                : 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() - 0.5 * S + c * S * S;
}

}  // namespace

void PointPosition::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d p = point_in_root(context, point_);
  const robot::Jacobian J = jacobian_at(context, point_.link, p);
  out.e = p - target_;
  out.e_lower.setZero();
  out.e_upper.setZero();
  out.J = J.topRows<3>();
}

void FrameOrientation::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Isometry3d& T = link_pose(context, link_);
  const Eigen::Vector3d e = rotation_log(T.linear() * R_root_target_.transpose());
  const robot::Jacobian J = jacobian_at(context, link_, T.translation());
  out.e = e;
  out.e_lower.setZero();
  out.e_upper.setZero();
  out.J = inverse_left_jacobian(e) * J.bottomRows<3>();
}

void Posture::check_model(const robot::Model& model) const {
  if (q_ref_.size() != model.dof()) {
    throw std::invalid_argument("posture: " + std::to_string(q_ref_.size()) + " joint values for " + model.name() + ", which has " +
                                std::to_string(model.dof()) + " joints");
  }
}

void Posture::evaluate(const TaskContext& context, TaskRows& out) const {
  out.e = context.q - q_ref_;
  out.e_lower.setZero();
  out.e_upper.setZero();
  out.J.setIdentity();
}

std::string PointPlane::name() const {
  switch (relation_) {
    case PlaneRelation::kOn: return "point on plane";
    case PlaneRelation::kAbove: return "point above plane";
    case PlaneRelation::kBelow: return "point below plane";
  }
  return "point plane";
}

void PointPlane::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d p = point_in_root(context, point_);
  const double lower = relation_ == PlaneRelation::kOn ? 0.0 : relation_ == PlaneRelation::kAbove ? margin_ : -kInf;
  const double upper = relation_ == PlaneRelation::kOn ? 0.0 : relation_ == PlaneRelation::kBelow ? -margin_ : kInf;
  write_row(out, 0, plane_.signed_distance(p), lower, upper, jacobian_at(context, point_.link, p), plane_.normal,
            Eigen::Vector3d::Zero());
}

PointBetweenPlanes::PointBetweenPlanes(LinkPoint point, Eigen::Vector3d normal, double lower, double upper)
    : point_(point), normal_(std::move(normal)), lower_(lower), upper_(upper) {
  if (!(lower_ <= upper_)) {
    throw std::invalid_argument("PointBetweenPlanes: lower " + std::to_string(lower_) + " is above upper " +
                                std::to_string(upper_));
  }
}

void PointBetweenPlanes::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d p = point_in_root(context, point_);
  write_row(out, 0, normal_.dot(p), lower_, upper_, jacobian_at(context, point_.link, p), normal_,
            Eigen::Vector3d::Zero());
}

std::string PointCylinder::name() const {
  return relation_ == CylinderRelation::kInside ? "point inside cylinder" : "point outside cylinder";
}

void PointCylinder::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d p = point_in_root(context, point_);
  const Distance radial = radial_distance(Point{p}, cylinder_);
  const bool inside = relation_ == CylinderRelation::kInside;
  write_row(out, 0, radial.value, inside ? -kInf : 0.0, inside ? 0.0 : kInf, jacobian_at(context, point_.link, p),
            radial.normal, Eigen::Vector3d::Zero());
}

std::string PointSphere::name() const {
  return relation_ == SphereRelation::kInside ? "point inside sphere" : "point outside sphere";
}

void PointSphere::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d p = point_in_root(context, point_);
  const Eigen::Vector3d d = p - sphere_.center;
  const double norm = d.norm();
  const Eigen::Vector3d direction = norm > 1e-12 ? Eigen::Vector3d(d / norm) : Eigen::Vector3d::UnitZ();
  const bool inside = relation_ == SphereRelation::kInside;
  write_row(out, 0, norm - sphere_.radius, inside ? -kInf : 0.0, inside ? 0.0 : kInf,
            jacobian_at(context, point_.link, p), direction, Eigen::Vector3d::Zero());
}

AxisInCone::AxisInCone(LinkAxis axis, Eigen::Vector3d cone_axis, double half_angle)
    : axis_(axis), cone_axis_(cone_axis.normalized()), cos_half_angle_(std::cos(half_angle)) {
  if (!(half_angle >= 0.0 && half_angle < M_PI)) {
    throw std::invalid_argument("AxisInCone: half angle " + std::to_string(half_angle) + " rad is not in [0, pi)");
  }
}

void AxisInCone::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d u = axis_in_root(context, axis_);
  const Eigen::Isometry3d& T = link_pose(context, axis_.link);
  // d(u·c)/dt = (ω × u)·c = ω·(u × c).
  write_row(out, 0, u.dot(cone_axis_), cos_half_angle_, kInf, jacobian_at(context, axis_.link, T.translation()),
            Eigen::Vector3d::Zero(), u.cross(cone_axis_));
}

AxisTowardsLine::AxisTowardsLine(LinkAxis axis, LinkPoint point, Line line, double half_angle)
    : axis_(axis), point_(point), line_(line), cos_half_angle_(std::cos(half_angle)) {
  if (!(half_angle >= 0.0 && half_angle < M_PI)) {
    throw std::invalid_argument("AxisTowardsLine: half angle " + std::to_string(half_angle) +
                                " rad is not in [0, pi)");
  }
}

void AxisTowardsLine::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d u = axis_in_root(context, axis_);
  const Eigen::Vector3d p = point_in_root(context, point_);
  const Eigen::Vector3d& w = line_.direction;
  const Eigen::Vector3d d = p - line_.point;
  const Eigen::Vector3d r = d - w.dot(d) * w;  // from the line to p, perpendicular to it
  const double rho = r.norm();
  Eigen::Vector3d linear_part = Eigen::Vector3d::Zero();
  Eigen::Vector3d c;
  if (rho > 1e-9) {
    const Eigen::Vector3d r_hat = r / rho;
    c = -r_hat;
    // dc/dp = -(1/ρ)(P⊥ - r̂ r̂ᵀ) with P⊥ = I - w wᵀ; both are symmetric, so uᵀ dc/dp is this row.
    linear_part = -(u - w.dot(u) * w - r_hat.dot(u) * r_hat) / rho;
  } else {
    c = w.unitOrthogonal();  // on the line every perpendicular is "towards" it
  }
  // ω comes from the link that carries u, ṗ from the link that carries p (often both the palm).
  write_row(out, 0, u.dot(c), cos_half_angle_, kInf, jacobian_at(context, axis_.link, p), Eigen::Vector3d::Zero(),
            u.cross(c));
  out.J.row(0) += linear_part.transpose() * jacobian_at(context, point_.link, p).topRows<3>();
}

AxisTowardsPoint::AxisTowardsPoint(LinkAxis axis, LinkPoint point, Eigen::Vector3d target, double half_angle)
    : axis_(axis), point_(point), target_(std::move(target)), cos_half_angle_(std::cos(half_angle)) {
  if (!(half_angle >= 0.0 && half_angle < M_PI)) {
    throw std::invalid_argument("AxisTowardsPoint: half angle " + std::to_string(half_angle) +
                                " rad is not in [0, pi)");
  }
}

void AxisTowardsPoint::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d u = axis_in_root(context, axis_);
  const Eigen::Vector3d p = point_in_root(context, point_);
  const Eigen::Vector3d to_target = target_ - p;
  const double length = to_target.norm();
  Eigen::Vector3d c = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d linear_part = Eigen::Vector3d::Zero();
  if (length > 1e-9) {
    c = to_target / length;
    // dc/dp = -(I - c cᵀ)/L.
    linear_part = -(u - c.dot(u) * c) / length;
  }
  write_row(out, 0, u.dot(c), cos_half_angle_, kInf, jacobian_at(context, axis_.link, p), Eigen::Vector3d::Zero(),
            u.cross(c));
  out.J.row(0) += linear_part.transpose() * jacobian_at(context, point_.link, p).topRows<3>();
}

void AxisCoplanarWithLine::evaluate(const TaskContext& context, TaskRows& out) const {
  const Eigen::Vector3d u = axis_in_root(context, axis_);
  const Eigen::Vector3d p = point_in_root(context, point_);
  const Eigen::Vector3d& w = line_.direction;
  const Eigen::Vector3d d = p - line_.point;
  const Eigen::Vector3d u_cross_w = u.cross(w);
  // de/dt = ((ω × u) × w)·d + (u × w)·ṗ = ω·(u × (w × d)) + (u × w)·ṗ.
  write_row(out, 0, u_cross_w.dot(d), 0.0, 0.0, jacobian_at(context, axis_.link, p), Eigen::Vector3d::Zero(),
            u.cross(w.cross(d)));
  const robot::Jacobian J_point = jacobian_at(context, point_.link, p);
  out.J.row(0) += u_cross_w.transpose() * J_point.topRows<3>();
}

}  // namespace apple::control
