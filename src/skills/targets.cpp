#include "apple/skills/targets.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "apple/core/pose2.hpp"

namespace apple::skills {
namespace {

constexpr int kSamples = 360;
constexpr double kStep = 2.0 * M_PI / kSamples;


Eigen::Vector3d horizontal(double angle) { return {std::cos(angle), std::sin(angle), 0.0}; }

/// Samples on each side of `sample` that stay free (capped at kSamples / 2).
int free_half_width(const std::array<bool, kSamples>& free, int sample) {
  int width = 0;
  while (width < kSamples / 2 && free[static_cast<std::size_t>((sample + width + 1) % kSamples)] &&
         free[static_cast<std::size_t>((sample - width - 1 + kSamples) % kSamples)]) {
    ++width;
  }
  return width;
}

/// The wrist point with the palm `palm_distance_m` from the axis along `approach`, at the interval's mid-height.
Eigen::Vector3d wrist_point(const perception::DetectedCylinder& c, const grasp::CylinderIntervalConfig& interval, const Eigen::Vector3d& approach,
                            double palm_distance_m, const TargetConfig& config) {
  const double z = c.center.z() + (0.5 * (interval.low_fraction + interval.high_fraction) - 0.5) * c.height;
  return Eigen::Vector3d(c.center.x(), c.center.y(), z) + (palm_distance_m + config.wrist_behind_palm_m) * approach;
}

/// A neighbour's disc, its centre relative to the target's axis (base frame, horizontal).
struct Disc {
  Eigen::Vector2d p;
  double r = 0.0;
};

std::vector<Disc> neighbours_of(std::span<const perception::DetectedCylinder> cylinders, std::size_t target, double within_m) {
  std::vector<Disc> near;
  const Eigen::Vector2d c = cylinders[target].center.head<2>();
  for (std::size_t j = 0; j < cylinders.size(); ++j) {
    const Eigen::Vector2d d = cylinders[j].center.head<2>() - c;
    if (j != target && d.norm() < within_m + cylinders[j].radius) near.push_back({.p = d, .r = cylinders[j].radius});
  }
  return near;
}

/// The palm frame of an approach from direction `angle` (axis to palm): x towards the axis, y = z × x.
struct ApproachFrame {
  explicit ApproachFrame(double angle) : a(std::cos(angle), std::sin(angle)), y(a.y(), -a.x()) {}
  /// A point given relative to the target's axis, in the frame of the palm `palm_distance_m` out.
  [[nodiscard]] Eigen::Vector2d palm_frame(const Eigen::Vector2d& p, double palm_distance_m) const {
    return {palm_distance_m - p.dot(a), p.dot(y)};
  }
  Eigen::Vector2d a, y;
};

/// The fingers wrapped round the target (gripper::wrap_clearance) anywhere from where the distal
/// phalanges start to wrap (gripper::wrap_start_x: at once for a target in front of the palm, after
/// the pull-in's first part for a fingertip grasp) to the target against the palm body, the palm
/// still. `p_palm`: a neighbour in the palm frame at the grasp, the target `palm_distance_m` out.
double wrapped_clearance(const Eigen::Vector2d& p_palm, double palm_distance_m, double radius_m, double disc_radius_m,
                         const catalog::FingerGeometry& finger) {
  const double start_x = gripper::wrap_start_x(finger, radius_m, palm_distance_m);
  const double end_x = std::min(start_x, finger.palm_front_m + radius_m);
  constexpr int kSteps = 4;
  double clearance = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kSteps; ++k) {
    const double x = start_x + (end_x - start_x) * k / kSteps;  // the target's place on the palm x axis
    clearance = std::min(clearance, gripper::wrap_clearance(finger, radius_m, p_palm - Eigen::Vector2d(x, 0.0), disc_radius_m));
  }
  return clearance;
}

/// Whether the pre-shaped `hand` passes every neighbour from direction `frame`: closing from fully
/// open to the pre-shape at the pre-grasp point, on the approach from there to the shell's inner
/// radius, closing to the contact at the outer radius with the palm anywhere in the shell, over the
/// pull-in, and wrapped round the target.
bool shape_fits(const HandShape& hand, std::span<const Disc> near, const ApproachFrame& frame, double radius_m,
                const catalog::FingerGeometry& finger, const TargetConfig& config) {
  const double contact = gripper::pad_contact_angle(finger, radius_m, hand.palm_outer_m);
  const double travel = hand.pre_grasp_palm_m - hand.palm_inner_m;
  const double clearance = config.pre_shaped_clearance_m;
  // Every finger point stays within this of the palm origin: goods farther off, all the way in from
  // the pre-grasp point, cannot be touched and are left out.
  const double finger_reach = std::hypot(finger.pivot_x_m, finger.pivot_y_m) + finger.finger_length_m +
                              std::max(finger.pad_offset_m, finger.back_offset_m);
  const auto out_of_reach = [&](const Disc& n) {
    const Eigen::Vector2d p = frame.palm_frame(n.p, hand.palm_inner_m);
    // Nearest the palm origin over the approach: the disc at p + (t, 0), t in [0, travel].
    return std::hypot(std::clamp(0.0, p.x(), p.x() + travel), p.y()) > finger_reach + n.r + clearance;
  };
  // The cheap checks first: most directions fail where the fingers end up.
  for (const Disc& n : near) {
    if (out_of_reach(n)) continue;
    for (const double palm : {hand.palm_inner_m, hand.palm_outer_m}) {
      if (gripper::sweep_clearance(finger, hand.pre_shape_rad, contact, frame.palm_frame(n.p, palm), n.r) < clearance) return false;
    }
  }
  for (const Disc& n : near) {
    if (out_of_reach(n)) continue;
    if (gripper::approach_clearance(finger, hand.pre_shape_rad, frame.palm_frame(n.p, hand.palm_inner_m), n.r, travel) < clearance) {
      return false;
    }
    // At the pre-grasp point most goods are beyond the fingers' reach, and closing from fully open
    // is the long sweep.
    const Eigen::Vector2d p_pre = frame.palm_frame(n.p, hand.pre_grasp_palm_m);
    if (p_pre.norm() <= finger_reach + n.r + clearance &&
        gripper::closing_sweep_clearance(finger, hand.pre_shape_rad, p_pre, n.r) < clearance) {
      return false;
    }
  }
  for (const Disc& n : near) {
    if (out_of_reach(n)) continue;
    for (const double palm : {hand.palm_inner_m, hand.palm_outer_m}) {
      if (wrapped_clearance(frame.palm_frame(n.p, palm), palm, radius_m, n.r, finger) < clearance) return false;
      if (gripper::pull_in_clearance(finger, radius_m, palm, frame.palm_frame(n.p, palm), n.r) < clearance) return false;
    }
  }
  return true;
}

/// Every pre-shaped hand for a cylinder of `radius_m`, nearest first: palm distances every 5 mm from
/// where a pre-shape exists to where the pad contact leaves the fingertips (targets.hpp). They do not
/// depend on the direction, so the scan over directions reuses them.
std::vector<HandShape> pre_shapes(double radius_m, const catalog::FingerGeometry& finger, const TargetConfig& config) {
  constexpr double kPalmStep = 0.005;
  std::vector<HandShape> shapes;
  // Nearer than this the pads of any pre-shape would touch the target: the distance at which the
  // pad line through the pivot clears it by the margin.
  const double reach = radius_m + config.pre_shape_margin_m + finger.pad_offset_m;
  if (reach <= finger.pivot_y_m) return shapes;
  const double nearest = finger.pivot_x_m + std::sqrt(reach * reach - finger.pivot_y_m * finger.pivot_y_m) + 1e-4;
  for (double inner = nearest;; inner += kPalmStep) {
    HandShape hand{.pre_shape_rad = gripper::pad_contact_angle(finger, radius_m + config.pre_shape_margin_m, inner),
                   .palm_inner_m = inner,
                   .palm_outer_m = inner + config.pre_shaped_shell_width_m,
                   .approach_half_angle_rad = config.pre_shaped_approach_half_angle_rad};
    const double contact = gripper::pad_contact_angle(finger, radius_m, hand.palm_outer_m);
    if (std::isnan(hand.pre_shape_rad) || std::isnan(contact)) break;  // the contact has left the fingertips
    // The pre-shaped fingers reach far ahead of the palm: the pre-grasp point keeps their tips off
    // the target by the pre-grasp distance.
    const double tips_x = finger.pivot_x_m + finger.finger_length_m * std::sin(hand.pre_shape_rad);
    hand.pre_grasp_palm_m = std::max(hand.palm_outer_m, tips_x + radius_m) + config.pre_grasp_distance_m;
    hand.fingertip = gripper::contact_along_finger(finger, inner, gripper::pad_contact_angle(finger, radius_m, inner)) > finger.phalanx_length_m;
    hand.min_pull_in_m = inner - gripper::wrap_start_x(finger, radius_m, inner);
    shapes.push_back(hand);
  }
  return shapes;
}

/// The nearest of `shapes` that fits from `frame`, or none.
std::optional<HandShape> pre_shaped_hand(std::span<const HandShape> shapes, std::span<const Disc> near, const ApproachFrame& frame,
                                         double radius_m, const catalog::FingerGeometry& finger, const TargetConfig& config) {
  for (const HandShape& hand : shapes) {
    if (shape_fits(hand, near, frame, radius_m, finger, config)) return hand;
  }
  return std::nullopt;
}

/// The free sample nearest the direction `facing` among those whose free arc is widest (capped at
/// `wanted` samples each side); -1 when none is free.
int best_sample(const std::array<bool, kSamples>& free, double facing, int wanted) {
  int best = -1, best_width = -1;
  double best_offset = INFINITY;
  for (int s = 0; s < kSamples; ++s) {
    if (!free[static_cast<std::size_t>(s)]) continue;
    const int width = std::min(free_half_width(free, s), wanted);
    const double offset = std::abs(wrap_angle(s * kStep - facing));
    if (width > best_width || (width == best_width && offset < best_offset)) {
      best = s;
      best_width = width;
      best_offset = offset;
    }
  }
  return best;
}

}  // namespace

const char* to_string(Reason reason) {
  switch (reason) {
    case Reason::kNone: return "none";
    case Reason::kNothingDetected: return "nothing_detected";
    case Reason::kOutOfReach: return "out_of_reach";
    case Reason::kBlocked: return "blocked";
    case Reason::kFacingAway: return "facing_away";
    case Reason::kNoApproach: return "no_approach";
    case Reason::kLying: return "lying";
    case Reason::kApproachTimeout: return "approach_timeout";
    case Reason::kNothingInside: return "nothing_inside";
    case Reason::kSlipped: return "slipped";
    case Reason::kOverCurrent: return "over_current";
    case Reason::kGripperTimeout: return "gripper_timeout";
    case Reason::kMotionTimeout: return "motion_timeout";
    case Reason::kControllerFault: return "controller_fault";
    case Reason::kDriverFault: return "driver_fault";
  }
  return "unknown";
}

std::vector<Candidate> rank_targets(std::span<const perception::DetectedCylinder> cylinders,
                                    const Eigen::Vector3d& p_shoulder, std::span<const Eigen::Vector3d> excluded,
                                    const grasp::CylinderIntervalConfig& interval, const catalog::FingerGeometry& finger,
                                    const TargetConfig& config) {
  std::vector<Candidate> pickable, rejected;
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    const perception::DetectedCylinder& c = cylinders[i];
    const bool is_excluded = std::any_of(excluded.begin(), excluded.end(), [&](const Eigen::Vector3d& p) {
      return (p - c.center).head<2>().norm() < config.same_object_m;
    });
    if (is_excluded) continue;
    Candidate candidate;
    candidate.index = static_cast<int>(i);

    // The open hand: directions far enough from every neighbour's, whose closing fan (from fully
    // open to the pad contact) passes the neighbours.
    std::array<bool, kSamples> free{};
    free.fill(true);
    for (std::size_t j = 0; j < cylinders.size(); ++j) {
      const Eigen::Vector2d d = (cylinders[j].center - c.center).head<2>();
      if (j == i || d.norm() > config.neighbour_radius_m) continue;
      const double neighbour = std::atan2(d.y(), d.x());
      for (int s = 0; s < kSamples; ++s) {
        if (std::abs(wrap_angle(s * kStep - neighbour)) < config.finger_clearance_rad) free[static_cast<std::size_t>(s)] = false;
      }
    }
    const double inner = interval.sigma_factor * std::sqrt(0.5) * c.radius + interval.clearance;
    const double rho = inner + 0.5 * interval.shell_width;  // the palm's distance from the axis
    const double contact = gripper::pad_contact_angle(finger, c.radius, rho);
    const double swept = std::isnan(contact) ? 0.5 * M_PI : contact;
    // Goods the fingers can reach from any palm position considered: a pre-shaped hand's pre-grasp
    // point lies up to the fingers' length plus the pre-grasp distance beyond their pivots.
    const double palm_reach = std::max(rho, finger.pivot_x_m + finger.finger_length_m + c.radius) + config.pre_grasp_distance_m;
    const std::vector<Disc> near = neighbours_of(cylinders, i, palm_reach + finger.pivot_x_m + finger.finger_length_m);
    int swept_blocked = 0;
    Eigen::Vector2d swept_neighbour = Eigen::Vector2d::Zero();
    for (int s = 0; s < kSamples; ++s) {
      if (!free[static_cast<std::size_t>(s)]) continue;
      const ApproachFrame frame(s * kStep);
      for (const Disc& n : near) {
        // Goods centred beyond the fingers' length in front of the palm count as clear of the fan
        // (which is taken, conservatively, all the way to fingers pointing straight ahead).
        const Eigen::Vector2d p = frame.palm_frame(n.p, rho);
        if (p.norm() > finger.pivot_x_m + finger.finger_length_m + n.r) continue;
        if (gripper::closing_sweep_clearance(finger, swept, p, n.r) < config.sweep_clearance_m ||
            wrapped_clearance(p, rho, c.radius, n.r, finger) < config.sweep_clearance_m) {
          free[static_cast<std::size_t>(s)] = false;
          ++swept_blocked;
          swept_neighbour = c.center.head<2>() + n.p;
          break;
        }
      }
    }
    const Eigen::Vector2d to_shoulder = (p_shoulder - c.center).head<2>();
    const double facing = std::atan2(to_shoulder.y(), to_shoulder.x());
    const auto faces_arm = [&](int s) { return std::abs(wrap_angle(s * kStep - facing)) <= config.max_facing_angle_rad; };
    bool open_usable = false;
    for (int s = 0; s < kSamples; ++s) open_usable = open_usable || (free[static_cast<std::size_t>(s)] && faces_arm(s));
    const int wanted = static_cast<int>(std::lround(config.sector_half_angle_rad / kStep));
    HandShape hand{};
    double palm_distance = rho;
    if (!open_usable && config.pre_shape) {
      // The pre-shaped hand over the directions that face the arm, each with its nearest fitting
      // shape; the chosen direction's shape then decides its sector.
      std::array<std::optional<HandShape>, kSamples> shapes{};
      // Its pre-grasp point lies far out (the fingertips clear of the target): the wrist must reach
      // it as well as the grasp.
      const auto reachable = [&](int s, double palm_distance_m) {
        const double reach = (wrist_point(c, interval, horizontal(s * kStep), palm_distance_m, config) - p_shoulder).norm();
        return reach >= config.min_wrist_reach_m && reach <= config.max_wrist_reach_m;
      };
      const std::vector<HandShape> candidates = pre_shapes(c.radius, finger, config);
      for (int s = 0; s < kSamples; ++s) {
        if (std::abs(wrap_angle(s * kStep - facing)) > std::min(config.pre_shaped_max_facing_angle_rad, config.max_facing_angle_rad)) continue;
        std::optional<HandShape>& shape = shapes[static_cast<std::size_t>(s)];
        shape = pre_shaped_hand(candidates, near, ApproachFrame(s * kStep), c.radius, finger, config);
        if (shape && !(reachable(s, shape->palm_inner_m) && reachable(s, shape->pre_grasp_palm_m))) shape.reset();
      }
      // The fitting direction nearest the arm: pre-shaped fits come in narrow arcs, and the arm
      // reaches round to the side of the goods poorly.
      int chosen = -1;
      for (int s = 0; s < kSamples; ++s) {
        if (shapes[static_cast<std::size_t>(s)] &&
            (chosen < 0 || std::abs(wrap_angle(s * kStep - facing)) < std::abs(wrap_angle(chosen * kStep - facing)))) {
          chosen = s;
        }
      }
      if (chosen >= 0) {
        hand = *shapes[static_cast<std::size_t>(chosen)];
        palm_distance = 0.5 * (hand.palm_inner_m + hand.palm_outer_m);
        free.fill(false);
        for (int k = -wanted - 1; k <= wanted + 1; ++k) {
          const int s = (chosen + k + kSamples) % kSamples;
          free[static_cast<std::size_t>(s)] = shape_fits(hand, near, ApproachFrame(s * kStep), c.radius, finger, config);
        }
      }
    }
    const int best = best_sample(free, facing, wanted);
    const int best_width = best < 0 ? 0 : std::min(free_half_width(free, best), wanted);
    const double best_offset = best < 0 ? 0.0 : std::abs(wrap_angle(best * kStep - facing));
    if (best < 0) {
      candidate.reason = Reason::kBlocked;
      candidate.text = swept_blocked > 0 ? fmt::format("the closing or wrapping fingers would push the neighbour at ({:.3f}, {:.3f})",
                                                      swept_neighbour.x(), swept_neighbour.y())
                                         : "neighbours on every side";
      if (config.pre_shape) candidate.text += "; no pre-shape fits the gaps towards the arm";
      rejected.push_back(candidate);
      continue;
    }
    const double theta = best * kStep;
    candidate.approach = horizontal(theta);
    candidate.sector = grasp::Sector{.direction = candidate.approach,
                                     .half_angle = std::max(kStep, best_width * kStep)};
    candidate.hand = hand;
    if (best_offset > config.max_facing_angle_rad) {
      candidate.reason = Reason::kFacingAway;
      candidate.text = fmt::format("free side {:.0f} deg from the arm", best_offset * 180.0 / M_PI);
      rejected.push_back(candidate);
      continue;
    }
    candidate.wrist_reach_m = (wrist_point(c, interval, candidate.approach, palm_distance, config) - p_shoulder).norm();
    if (candidate.wrist_reach_m > config.max_wrist_reach_m || candidate.wrist_reach_m < config.min_wrist_reach_m) {
      candidate.reason = Reason::kOutOfReach;
      candidate.text = fmt::format("wrist {:.2f} m from the shoulder (reach {:.2f} to {:.2f} m)", candidate.wrist_reach_m,
                                   config.min_wrist_reach_m, config.max_wrist_reach_m);
      rejected.push_back(candidate);
      continue;
    }
    pickable.push_back(candidate);
  }
  // The open hand's targets first: its grasp is the proven one, and taking them opens gaps.
  std::sort(pickable.begin(), pickable.end(), [](const Candidate& a, const Candidate& b) {
    return std::pair(a.hand.pre_shaped(), a.wrist_reach_m) < std::pair(b.hand.pre_shaped(), b.wrist_reach_m);
  });
  pickable.insert(pickable.end(), rejected.begin(), rejected.end());
  return pickable;
}

std::vector<Eigen::Vector3d> layer_slots(const LayerPattern& pattern, const Eigen::Vector3d& p_deck_center,
                                         const Eigen::Vector3d& p_arm_base) {
  std::vector<Eigen::Vector3d> slots;
  for (int row = 0; row < pattern.rows; ++row) {
    for (int col = 0; col < pattern.columns; ++col) {
      slots.push_back(p_deck_center +
                      Eigen::Vector3d(pattern.grid_center_offset.x() + (col - 0.5 * (pattern.columns - 1)) * pattern.pitch_x_m,
                                      pattern.grid_center_offset.y() + (row - 0.5 * (pattern.rows - 1)) * pattern.pitch_y_m,
                                      0.0));
    }
  }
  std::stable_sort(slots.begin(), slots.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a - p_arm_base).head<2>().norm() > (b - p_arm_base).head<2>().norm();
  });
  return slots;
}

}  // namespace apple::skills
