#include "hall_outline.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace apple::cli {

plot::Series hall_outline(const sim::Scenario& s) {
  plot::Series out{.name = "walls, racks, columns, pallets"};
  auto rectangle = [&](double cx, double cy, double hx, double hy, double theta) {
    const double c = std::cos(theta);
    const double sn = std::sin(theta);
    for (const auto& [u, v] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}, {-1.0, -1.0}}) {
      out.x.push_back(cx + c * u * hx - sn * v * hy);
      out.y.push_back(cy + sn * u * hx + c * v * hy);
    }
    out.x.push_back(std::numeric_limits<double>::quiet_NaN());
    out.y.push_back(std::numeric_limits<double>::quiet_NaN());
  };
  rectangle(0.0, 0.0, 0.5 * s.hall_size_m.x(), 0.5 * s.hall_size_m.y(), 0.0);
  for (const Eigen::Vector2d& p : s.pillars) rectangle(p.x(), p.y(), 0.2, 0.2, 0.0);
  for (const sim::RackSpec& r : s.racks) rectangle(r.pose.x_m, r.pose.y_m, 0.5 * r.size_m.x(), 0.5 * r.size_m.y(), r.pose.theta_rad);
  for (const sim::PalletSpec& p : s.pallets) {
    rectangle(p.pose.x_m, p.pose.y_m, 0.5 * p.geometry.length_m, 0.5 * p.geometry.width_m, p.pose.theta_rad);
  }
  return out;
}

}  // namespace apple::cli
