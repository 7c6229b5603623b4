#include "apple/core/se3.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace apple {

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
  T.translation() = xyz;
  return T;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return S;
}

bool is_rotation(const Eigen::Matrix3d& R, double tolerance) {
  if (!R.allFinite()) return false;
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality <= tolerance && std::abs(R.determinant() - 1.0) <= tolerance;
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.angle() * angle_axis.axis();
}

Eigen::Isometry3d parse_pose_xyz_quat(std::string_view text) {
  std::istringstream in{std::string(text)};
  double v[7];
  for (int i = 0; i < 7; ++i) {
    if (!(in >> v[i]) || !std::isfinite(v[i])) {
      throw std::invalid_argument("pose '" + std::string(text) +
                                  "': expected seven finite numbers \"x y z qx qy qz qw\", value " +
                                  std::to_string(i + 1) + " is missing or not a number");
    }
  }
  std::string rest;
  if (in >> rest) {
    throw std::invalid_argument("pose '" + std::string(text) + "': more than seven values");
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    throw std::invalid_argument("pose '" + std::string(text) + "': quaternion norm " +
                                std::to_string(q.norm()) + " is not 1 (not a rotation)");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

}  // namespace apple
