#include "apple/control/task.hpp"

#include <algorithm>

namespace apple::control {

std::pair<double, double> velocity_bounds(double e, double e_lower, double e_upper,
                                          const TaskDynamics& dynamics) {
  if (e_lower == e_upper) {
    const double rate = std::clamp(-dynamics.gain * (e - e_lower), -dynamics.max_rate, dynamics.max_rate);
    return {rate, rate};
  }
  double lower = e_lower == -kInf ? -kInf : -dynamics.gain * (e - e_lower);
  double upper = e_upper == kInf ? kInf : -dynamics.gain * (e - e_upper);
  // Saturate only what pulls a violated row back; a permission inside the set stays as it is.
  lower = std::min(lower, dynamics.max_rate);
  upper = std::max(upper, -dynamics.max_rate);
  return {lower, upper};
}

}  // namespace apple::control
