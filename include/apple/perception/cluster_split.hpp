#pragma once
// Touching goods: one Euclidean cluster that holds several upright cylinders (bottles or cans
// packed in rows touch, and their points join), split into the cylinders whose walls it shows.
//
// In the support plane's frame every upright cylinder's wall points lie on its circle and its top
// points inside it, and no other object's points lie inside it. So:
//   wall or top: a point is a wall point when it lies more than top_band below the highest point
//     within local_top_radius_m of it (across the plane), else a top point; the neighbourhood is
//     local so that goods of different heights keep their own tops;
//   circles: RANSAC over wall-point triples (seeded), a circle of radius r_min..r_max whose rim's
//     inside is top (min_top_fill of the sectors just inside it: a cylinder seen from above shows
//     its whole top; a circle grown past the rim into the gap to the next one does not), scored by
//     the wall points on it (within inlier_tolerance_m) less violation_weight times those well
//     inside it (deeper than violation_margin_m: the circle cuts through another object); the best
//     is refined (fit_circle_geometric, its top points inside) and accepted when it is a cylinder's
//     and not another shape's: min_wall_points on it within max_circle_rms, covering at least
//     min_arc_rad of the circle (10 deg sectors of min_sector_points each), curved (a straight
//     line fits them worse than curvature_ratio times the circle: a box's face is straight), and a
//     flat top inside it (min_top_points within 0.8 r, their 10-90 % heights within flat_top_m: a
//     lying cylinder's crest is round); its points are removed and the search repeats;
//   jointly: every point given to the circle it fits best and each circle refitted on its own
//     points, refine_passes times (the greedy pass can hand the first circle a stretch of its
//     neighbour's wall: it came out 5-9 mm too wide, shifted away from the camera).
// A partly hidden cylinder is reported with the arc its wall shows and the centre's standard
// error from the fit (DetectedCylinder::visible_arc_rad, center_sigma_m): a short arc gives a wide
// one, honestly.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "apple/core/fields.hpp"

namespace apple::perception {

struct SplitConfig {
  bool enabled = true;
  int iterations = 300;              // RANSAC hypotheses per circle
  std::size_t max_points = 200000;    // per cluster; larger clusters are evenly subsampled
  double min_top_fill = 0.7;
  double top_cell_m = 0.003;         // the tops rasterized at this
  double erode_m = 0.006;            // and shrunk by this, so that touching tops come apart
  double min_disc_fill = 0.8;        // a disc's cells over the circle of its rim (a box top: <= 0.64)
  double disagreement_m = 0.003;     // a single top disc this far from the wall's circle replaces it         // of the 20 deg sectors just inside a hypothesis' rim, those holding top points
  double inlier_tolerance_m = 0.003;
  double rim_band_m = 0.004;         // rim points farther off a disc's fitted circle are trimmed
  double violation_margin_m = 0.008;
  double violation_weight = 3.0;
  double local_top_radius_m = 0.015;
  double min_arc_rad = 1.6;          // about 90 deg of wall
  int min_sector_points = 3;
  double curvature_ratio = 2.0;
  std::size_t min_top_points = 10;
  double flat_top_m = 0.008;
  int max_cylinders = 24;            // per cluster
  int refine_passes = 3;             // joint refits: each point to the circle it fits best,
  double refine_band = 2.5;          // within this many inlier tolerances of it (the visible arc's
                                     // ends lie off a wrong circle by a few millimetres)
  std::uint64_t seed = 7;
};

template <typename V>
void visit_fields(V& v, SplitConfig& c) {
  v.field("enabled", c.enabled, "split clusters of touching goods into cylinders");
  v.field("iterations", c.iterations, "RANSAC hypotheses per circle", Range{1, 100000});
  v.field("max_points", c.max_points, "points per cluster; larger clusters are evenly subsampled", Range{50, 1e8});
  v.field("min_top_fill", c.min_top_fill, "share of the 20 deg sectors just inside a circle's rim that must hold top points",
          Range{0.0, 1.0});
  v.field("inlier_tolerance_m", c.inlier_tolerance_m, "m, a wall point this near a circle is on it", Range{1e-4, 0.1});
  v.field("rim_band_m", c.rim_band_m, "m, rim points farther off a top disc's fitted circle are trimmed from its fit", Range{1e-4, 0.1});
  v.field("violation_margin_m", c.violation_margin_m, "m, a wall point deeper inside a circle contradicts it", Range{1e-4, 0.1});
  v.field("violation_weight", c.violation_weight, "score lost per contradicting point", Range{0.0, 1000.0});
  v.field("local_top_radius_m", c.local_top_radius_m, "m, the neighbourhood whose highest point a top point is near",
          Range{1e-3, 0.2});
  v.field("min_arc_rad", c.min_arc_rad, "rad, the least arc of wall a split cylinder shows", Range{0.0, 6.3});
  v.field("min_sector_points", c.min_sector_points, "points a 10 deg sector of the arc needs to count", Range{1, 100000});
  v.field("curvature_ratio", c.curvature_ratio, "a line's RMS over the circle's the wall points must reach (not straight)",
          Range{1.0, 100.0});
  v.field("min_top_points", c.min_top_points, "top points within 0.8 r a split cylinder needs", Range{1, 1e6});
  v.field("flat_top_m", c.flat_top_m, "m, the 10-90 % spread of a split cylinder's top heights, at most", Range{1e-4, 0.2});
  v.field("max_cylinders", c.max_cylinders, "cylinders per cluster, at most", Range{1, 1000});
  v.field("refine_band", c.refine_band, "refits take the wall points within this many inlier tolerances", Range{1.0, 100.0});
  v.field("refine_passes", c.refine_passes, "joint refits of a cluster's circles, each point to the circle it fits best", Range{0, 100});
  v.field("seed", c.seed, "the RANSAC's random generator", Range{0, 2147483647.0});
}

}  // namespace apple::perception
