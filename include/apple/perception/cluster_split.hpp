#pragma once
// Touching goods: one Euclidean cluster that holds several upright cylinders (bottles or cans
// packed in rows touch, and their points join), split into the cylinders whose tops it shows.
//
// In the support plane's frame each upright cylinder's top is a flat disc, and touching tops meet
// in a point (or a narrow neck, where the rasterized gap between them closes). So:
//   wall or top: a point is a wall point when it lies more than top_band below the highest point
//     within local_top_radius_m of it (across the plane), else a top point; the neighbourhood is
//     local so that goods of different heights keep their own tops;
//   discs: the top points rasterized (top_cell_m), the occupied cells shrunk by erode_m (a
//     city-block distance transform) so that touching discs come apart, each core (4-neighbour
//     component) shrunk deeper while it stays one piece and replaced by its pieces where it comes
//     apart into two or more of min_core_radius_m (a convex top never does; the rasterized neck
//     between touching discs is as wide as the gap beside it is narrower than a cell), the cores
//     labelled and grown back over the occupied cells by what their erosion took;
//   a cylinder per disc: its outline (the cells next to empty ones) fitted with a circle, every
//     cell of the disc inside, those off it by more than rim_band_m trimmed (where a neighbour or
//     the image border cut the disc) and the rest fitted again: the centre; the radius from the
//     disc's points around that centre; accepted when the disc fills min_disc_fill of its circle
//     (a box top fills at most 2/pi), r_min..r_max, and its top is flat (min_top_points within
//     0.8 r, their 10-90 % heights within flat_top_m, and the quadric fitted to them curved by
//     at most max_top_curvature_per_m: a lying cylinder's crest is round).
// A partly hidden cylinder is reported with the arc its rim shows and the centre's standard error
// from the circle (DetectedCylinder::visible_arc_rad, center_sigma_m).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "apple/core/fields.hpp"

namespace apple::perception {

/// Part of split_cluster's work: cells pool[begin, end) deeper than `level` from an empty cell.
struct CorePart {
  int begin = 0, end = 0, level = 0;
};

struct SplitConfig {
  bool enabled = true;
  std::size_t max_points = 200000;   // per cluster; larger clusters are evenly subsampled
  double local_top_radius_m = 0.015; // a point is top when near the highest point this close to it
  double top_cell_m = 0.003;         // the tops rasterized at this
  double erode_m = 0.006;            // and shrunk by this, so that touching tops come apart,
  double min_core_radius_m = 0.006;  // deeper where that leaves a core that comes apart into cores this big
  double min_disc_fill = 0.8;        // a disc's cells over the circle of its rim (a box top: <= 0.64)
  double rim_band_m = 0.004;         // outline cells farther off the fitted circle are trimmed
  double disc_margin_m = 0.003;      // a disc's points: within its radius and this of its centre
  double disagreement_m = 0.003;     // a single disc this far from the wall's circle replaces it,
  double trusted_wall_rms_m = 0.002; // unless the wall's points fit that circle within this
  int min_sector_points = 3;         // a 10 deg sector of the rim counts as seen with these
  std::size_t min_top_points = 10;
  double flat_top_m = 0.008;
  double max_top_curvature_per_m = 6.0;  // of the quadric fitted to the top (a lying 0.5 l bottle's crest: 30 /m)
  int max_cylinders = 24;            // per cluster
};

template <typename V>
void visit_fields(V& v, SplitConfig& c) {
  v.field("enabled", c.enabled, "split clusters of touching goods into cylinders");
  v.field("max_points", c.max_points, "points per cluster; larger clusters are evenly subsampled", Range{50, 1e8});
  v.field("local_top_radius_m", c.local_top_radius_m, "m, the neighbourhood whose highest point a top point is near",
          Range{1e-3, 0.2});
  v.field("top_cell_m", c.top_cell_m, "m, the cells the tops are rasterized into", Range{5e-4, 0.05});
  v.field("erode_m", c.erode_m, "m, the rasterized tops shrunk by this so that touching ones come apart", Range{0.0, 0.1});
  v.field("min_core_radius_m", c.min_core_radius_m, "m, a core eroded deeper that comes apart into pieces of this radius is split",
          Range{1e-3, 0.1});
  v.field("min_disc_fill", c.min_disc_fill, "a disc's cells over the circle of its rim, at least", Range{0.0, 1.0});
  v.field("rim_band_m", c.rim_band_m, "m, outline cells farther off a disc's fitted circle are trimmed from its fit", Range{1e-4, 0.1});
  v.field("disc_margin_m", c.disc_margin_m, "m, a disc's points lie within its radius and this of its centre", Range{0.0, 0.1});
  v.field("disagreement_m", c.disagreement_m, "m, a single disc this far from the wall's circle replaces that circle", Range{0.0, 0.1});
  v.field("trusted_wall_rms_m", c.trusted_wall_rms_m, "m, a wall circle fitting its points within this is kept over a disagreeing disc",
          Range{0.0, 0.1});
  v.field("min_sector_points", c.min_sector_points, "points a 10 deg sector of the rim needs to count as seen", Range{1, 100000});
  v.field("min_top_points", c.min_top_points, "top points within 0.8 r a split cylinder needs", Range{1, 1e6});
  v.field("flat_top_m", c.flat_top_m, "m, the 10-90 % spread of a split cylinder's top heights, at most", Range{1e-4, 0.2});
  v.field("max_top_curvature_per_m", c.max_top_curvature_per_m, "1/m, the largest curvature of the quadric fitted to a split cylinder's top",
          Range{0.0, 1e4});
  v.field("max_cylinders", c.max_cylinders, "cylinders per cluster, at most", Range{1, 1000});
}

}  // namespace apple::perception
