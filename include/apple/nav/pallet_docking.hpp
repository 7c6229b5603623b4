#pragma once
// Pallet docking for the truck (docs/nav.md, "Docking"): the forks driven into a pallet's pockets
// along the pallet's axis, slowly, while the fork camera keeps re-measuring the pallet; and the
// reverse, the forks driven straight out of a lowered pallet.
//
//   pallet measured (its centre and the direction the forks enter, in the odometry frame)
//     -> estimate: the first measurement, then each one blended in (estimate_gain), a jump of more
//        than max_jump_m or max_jump_rad from the estimate rejected (the authors' 0.2 m / 0.2 rad)
//     -> docked pose: the truck's pose with the pallet on its forks, backrest_gap_m short of the
//        backrest; the approach pose lies on the same line, the fork tips approach_gap_m in front
//        of the pallet's face (the authors' 0.7 m for half pallets)
//     -> LineFollower along that line at insertion_speed_m_s, stopping at the docked pose.
//
// Everything is in the odometry frame, not the map's: the fork camera measures the pallet relative
// to the truck, and the odometry carries that over the 2 m of the insertion without the jumps of a
// localization update. Pure: no clock, no thread; the caller feeds measurements and ticks.

#include <cstdint>
#include <optional>

#include "apple/core/pose2.hpp"
#include "apple/interfaces/truck_driver.hpp"

namespace apple::nav {

/// Drives the truck's reference point onto a straight line, to a stop at the line's end pose,
/// forwards or backwards: the truck's errors against the line are fed back through the exact
/// linearisation of the tricycle's path (lateral error e and tan of the heading error as a double
/// integrator in the distance driven), e'' = -w^2 e - 2 w e' with w = 1 / settle_length_m. For the
/// slow last metres of docking, where no obstacle is near and the line itself may move a little
/// with each new measurement.
struct LineFollowerConfig {
  double speed_m_s = 0.1;              // the authors' insertion speed
  double settle_length_m = 0.25;       // 1/w: errors decay over about four of these of travel
  double deceleration_m_s2 = 0.2;      // to the stop at the end
  double stop_tolerance_m = 0.005;     // arrived within this of the end (along the line)
  double max_steering_rad = 1.0;       // commanded at most (the truck's limit less a margin)
};

enum class [[nodiscard]] LineStatus : std::uint8_t {
  kFollowing,
  kArrived,    ///< at the end, the command is a stop
  kNotFinite,  ///< a NaN or infinite pose or line: the command is a stop
};
[[nodiscard]] const char* to_string(LineStatus status);

struct LineCommand {
  LineStatus status = LineStatus::kFollowing;
  interfaces::DriveCommand drive;
  double lateral_m = 0.0;     // of the reference point from the line, left of the line's heading positive
  double heading_rad = 0.0;   // truck heading less the line's
  double remaining_m = 0.0;   // along the line to its end, in the direction of travel
};

/// The command that takes the truck at `pose` along the line through `end` (its heading the truck's
/// heading there), `forwards` or backwards, to a stop at `end`.
[[nodiscard]] LineCommand follow_line(const Pose2& pose, const Pose2& end, bool forwards, const interfaces::TricycleGeometry& geometry,
                                      const LineFollowerConfig& config);

/// Where docking puts the forks and the pallet, in the truck base frame (from the catalogue:
/// catalog::TruckGeometry and the pallet's geometry).
struct DockingGeometry {
  double backrest_x_m = 1.14;      // the load backrest's face
  double fork_length_m = 1.34;     // from the backrest backwards
  double pallet_depth_m = 0.8;     // the pallet along the forks
  double pocket_clearance_m = 0.025;  // each side of a centred fork in its pocket
};

struct DockingConfig {
  double approach_gap_m = 0.7;     // fork tips to the pallet face at the approach pose
  double backrest_gap_m = 0.02;    // docked, the pallet's face stops this short of the backrest
  double max_jump_m = 0.2;         // a measurement this far from the estimate is rejected
  double max_jump_rad = 0.2;
  double estimate_gain = 0.2;      // share of an accepted measurement blended into the estimate
  double entry_margin_m = 0.01;    // the fork tips enter when off the pocket centres by less than
                                   // pocket_clearance_m less this; else the docking stops
  LineFollowerConfig line{};
};

/// The truck's pose with `pallet` (its centre, theta the direction the forks enter it) on its forks.
[[nodiscard]] Pose2 docked_pose(const Pose2& pallet, const DockingGeometry& geometry, const DockingConfig& config);
/// The pose in front of `pallet` from which the insertion starts: on the docked pose's line, the
/// fork tips approach_gap_m from the pallet's face.
[[nodiscard]] Pose2 approach_pose(const Pose2& pallet, const DockingGeometry& geometry, const DockingConfig& config);
/// How far the fork tips reach past the pallet's far side, docked (negative: they end inside it).
[[nodiscard]] double fork_tips_past_pallet_m(const DockingGeometry& geometry, const DockingConfig& config);

enum class [[nodiscard]] DockStatus : std::uint8_t {
  kInserting,
  kDocked,       ///< the pallet is on the forks at the docked pose; the command is a stop
  kMisaligned,   ///< the fork tips would miss the pockets (tip_offset_m): stopped short of the face
  kNoEstimate,   ///< no accepted measurement yet: the command is a stop
  kNotFinite,    ///< a NaN or infinite pose: the command is a stop
};
[[nodiscard]] const char* to_string(DockStatus status);

struct DockCommand {
  DockStatus status = DockStatus::kNoEstimate;
  interfaces::DriveCommand drive;
  double lateral_m = 0.0;       // of the truck from the pallet's axis
  double heading_rad = 0.0;
  double remaining_m = 0.0;     // to the docked pose
  double tip_offset_m = 0.0;    // of the fork tips from the pallet's axis
};

/// The insertion: fed the pallet's measurements (odometry frame) as they come, ticked with the
/// truck's odometry pose.
class PalletDocking {
 public:
  /// Throws std::invalid_argument for a non-positive speed, settle length, deceleration or
  /// geometry, a gain outside (0, 1] or jump limits not > 0.
  PalletDocking(const interfaces::TricycleGeometry& truck, const DockingGeometry& geometry, const DockingConfig& config = {});

  /// A measurement of the pallet (centre; theta the direction the forks enter). The first one sets
  /// the estimate; later ones are blended in, or rejected (false) when they jump from it by more
  /// than max_jump_m or max_jump_rad. A non-finite one is rejected.
  bool observe(const Pose2& pallet);
  /// Forgets the estimate (a new pallet, a new attempt).
  void reset();
  [[nodiscard]] const std::optional<Pose2>& pallet() const { return pallet_; }
  [[nodiscard]] int accepted() const { return accepted_; }
  [[nodiscard]] int rejected() const { return rejected_; }

  /// The command for the truck at `pose` (odometry frame).
  [[nodiscard]] DockCommand command(const Pose2& pose) const;

 private:
  interfaces::TricycleGeometry truck_;
  DockingGeometry geometry_;
  DockingConfig config_;
  std::optional<Pose2> pallet_;
  int accepted_ = 0, rejected_ = 0;
};

}  // namespace apple::nav
