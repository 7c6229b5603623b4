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

}  // namespace apple::gripper
