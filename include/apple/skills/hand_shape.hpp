#pragma once
// How the hand meets one target: fully open, closing on it from the side (the enveloping grasp of
// the paper's Fig. 2), or pre-shaped, its fingers partly closed so they enter the gaps beside it
// and touch it with the fingertips first (the clutter grasp the belt pull-in turns into an
// enveloping one). skills::rank_targets chooses it from the neighbours; the recipes, the rehearsal
// and the skill carry it out.

namespace apple::skills {

struct HandShape {
  double pre_shape_rad = 0.0;        // opening held on the approach (0: fully open)
  // The palm's radial band round the object's axis; 0: the interval configuration's shell.
  double palm_inner_m = 0.0;
  double palm_outer_m = 0.0;
  double approach_half_angle_rad = 0.0;  // 0: the interval configuration's
  double pre_grasp_palm_m = 0.0;     // the pre-grasp point's distance from the axis, the fingertips clear of
                                     // the target; 0: the interval's outer radius plus pre_grasp_distance_m
  bool fingertip = false;            // the pads first touch on the distal phalanges
  double min_pull_in_m = 0.0;        // belt travel before the distal phalanges can wrap: the target drawn from the
                                     // fingertips to the proximal phalanges (GraspExecutor::grasp's minimum)

  [[nodiscard]] bool pre_shaped() const { return pre_shape_rad > 0.0; }
};

}  // namespace apple::skills
