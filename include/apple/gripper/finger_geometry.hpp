#pragma once
// Planar geometry of the Velvet Fingers 2 in the palm frame (x forward, y across the fingers, z
// along the finger width), for the questions the mission asks before it moves: where does a held
// cylinder sit, at which opening do the pads touch it, and what do the fingers sweep on the way.
//
// A finger is a straight line from its pivot P_s = (pivot_x, s·pivot_y), s = ±1, along
// u_s(θ) = (sin θ, s·cos θ): θ = 0 is fully open (fingers straight out sideways), θ grows as the hand
// closes. Its pad faces the other finger, `pad_offset` inside the line; its back `back_offset`
// outside (the numbers: catalog::FingerGeometry). Until the proximal phalanx touches the object the distal one stays in line with it, so
// the closing fingers sweep the fan of these lines from θ = 0 to the contact angle.

#include <Eigen/Core>

#include "apple/catalog/catalog.hpp"

namespace apple::gripper {

/// One finger standing straight at the opening θ whose sine and cosine are given, in the palm frame:
/// its pivot, its unit direction from the pivot to the tip, u = (sin θ, side·cos θ), and the unit
/// normal of its pad, towards the other finger. `side` is +1 for the finger on +y, -1 for the other.
struct FingerLine {
  Eigen::Vector2d pivot;
  Eigen::Vector2d along;
  Eigen::Vector2d pad_normal;
};
[[nodiscard]] FingerLine finger_line(const catalog::FingerGeometry& finger, double sin_theta, double cos_theta, double side);

/// Opening angle (rad) at which both pads touch an upright cylinder of `radius_m` whose axis crosses
/// the palm x axis at `axis_x_m`: the pad line at distance radius from the axis,
/// (axis_x - pivot_x) cos θ + pivot_y sin θ = radius + pad_offset. Returns NaN when the pads never
/// touch it before the fingers point straight forward (θ = π/2) or the touching point lies beyond
/// the fingertips.
[[nodiscard]] double pad_contact_angle(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m);

/// The inverse of pad_contact_angle: where on the palm x axis the axis of a cylinder of `radius_m`
/// held between the pads at opening `theta_rad` lies, with the pads `compression_m` deeper into the
/// object than rigid geometry says; never behind the palm body (palm_front + radius).
[[nodiscard]] double held_axis_x(const catalog::FingerGeometry& finger, double radius_m, double theta_rad, double compression_m = 0.0);

/// Smallest distance (m) between the fingers' bodies (lines thickened by the pad offset on the pad
/// side, the back offset behind), swept through every opening between `from_rad` and `to_rad`
/// (either order; equal: the fingers standing at that opening, as a pre-shaped hand approaches),
/// and a disc of `radius_m` centred at `p_palm` (palm frame, z ignored). Negative: the fingers pass
/// through the disc.
[[nodiscard]] double sweep_clearance(const catalog::FingerGeometry& finger, double from_rad, double to_rad, const Eigen::Vector2d& p_palm,
                                     double radius_m);

/// sweep_clearance from fully open (θ = 0) to `closed_rad`: a hand that closes from fully open.
[[nodiscard]] double closing_sweep_clearance(const catalog::FingerGeometry& finger, double closed_rad, const Eigen::Vector2d& p_palm,
                                             double radius_m);

/// The pre-shaped hand's approach: the fingers standing at `opening_rad` while the palm comes in
/// along its x axis over the last `travel_m` to where the disc lies at `p_palm`. The smallest
/// sweep_clearance over the way (palm positions every 5 mm and the end).
[[nodiscard]] double approach_clearance(const catalog::FingerGeometry& finger, double opening_rad, const Eigen::Vector2d& p_palm,
                                        double radius_m, double travel_m);

/// Where along a finger (m from the pivot) its pad touches a cylinder whose axis lies at `axis_x_m`
/// at the pad contact angle `theta_rad` (pad_contact_angle's foot point).
[[nodiscard]] double contact_along_finger(const catalog::FingerGeometry& finger, double axis_x_m, double theta_rad);

/// The pull-in with the palm still: the belts draw a cylinder of `radius_m` from `axis_x_m` towards
/// the palm and the fingers, pressed on it, open to its pad contact angle at each place, until the
/// contact reaches the proximal phalanx (from there the distal phalanges wrap round it: see
/// wrap_clearance). The smallest clearance of those straight fingers to a disc of `disc_radius_m` at
/// `p_palm` (a neighbour, which stays where it is). +inf when the pull-in has no such part (the
/// contact starts on the proximal phalanx).
[[nodiscard]] double pull_in_clearance(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m, const Eigen::Vector2d& p_palm,
                                       double disc_radius_m);

/// Where on the palm x axis the distal phalanges start to wrap round a cylinder of `radius_m`
/// drawn in from `axis_x_m`: there the pads' contact reaches the proximal phalanx (at once when it
/// starts there).
[[nodiscard]] double wrap_start_x(const catalog::FingerGeometry& finger, double radius_m, double axis_x_m);

/// The distal phalanges wrapping round a held cylinder of `radius_m`: straight, each pressing its pad
/// on the object somewhere along its length, so its tip stands off the axis by up to
/// hypot(radius + pad offset, distal length) plus the back offset (96 mm for a 33 mm bottle, the pad
/// touching at the distal joint), on the object's far side: every direction more than
/// `palm_side_rad` from the palm's (the proximal contacts lie about there). Clearance (m) of that
/// band to a disc of `disc_radius_m` at `p_object` (relative to the held object's axis, in the palm
/// frame: x from the palm towards the object); +inf for a disc on the palm's side, which the
/// straight fingers' checks cover.
[[nodiscard]] double wrap_clearance(const catalog::FingerGeometry& finger, double radius_m, const Eigen::Vector2d& p_object,
                                    double disc_radius_m, double palm_side_rad = 1.4);

}  // namespace apple::gripper
