#pragma once
// The state lattice of the truck's motion planner (docs/nav.md, "Lattice"): states are grid points
// (resolution 0.2 m; 0.1 m for the fine docking set) with one of 8 or 16 headings, the headings
// being the directions of the grid vectors (1,0), (2,1), (1,1), (1,2), ... so that straight motions
// end on grid points. A motion primitive joins a state to another by a curvature spiral
// (curvature_spiral.hpp) driven forwards or backwards, with the steering wheel straight at both
// states, so primitives chain into paths of continuous steering. Each carries its path samples
// (x, y, theta, phi), the speed at which the truck's limits allow driving it, and the cells its
// footprints sweep on the planner's collision grid.
//
// Cirillo et al. generated their set offline and shipped only the tables; this generator builds
// it from the vehicle model: `apple lattice generate` writes it as a file (lattice_io.hpp).

#include <cstdint>
#include <vector>

#include "apple/interfaces/truck_driver.hpp"
#include "apple/nav/footprint.hpp"

namespace apple::nav {

struct LatticeConfig {
  double resolution_m = 0.2;  // grid spacing of the lattice's states
  int headings = 16;          // 8 or 16
  int collision_cells_per_lattice_cell = 2;  // the collision grid's cell is resolution / this
  // Every primitive can be driven at this speed (m/s) within the steering rate and centripetal
  // limits; its own top speed is stored with it.
  double design_speed_m_s = 0.5;
  double max_steering_rad = 1.2;  // the truck allows 1.45; the rest is the tracker's margin
  double max_turn_chord_m = 3.0;  // turning primitives end within this distance of their start
  int max_heading_change = 4;     // in heading steps: 4 of 16 is a quarter turn
  std::vector<int> straight_steps{1, 2, 5};  // straight primitives, in grid vectors of the heading
  bool lane_changes = true;       // a primitive one cell to each side at the same heading
  bool reverse = true;            // every primitive also driven backwards
  double reverse_cost_factor = 2.0;     // the authors penalised reversing by a multiplier
  double turn_cost_m_per_rad = 0.3;     // added to the length per radian turned (either way)
  double sample_spacing_m = 0.05;       // of the stored path samples
};

/// A fine set for docking: 0.1 m, slow (0.2 m/s), tighter turns.
[[nodiscard]] LatticeConfig fine_lattice_config();

struct PrimitiveSample {
  double s_m = 0.0;  // arc length from the start, growing also when driven backwards
  double x_m = 0.0;  // relative to the start state's grid point, axes of the map
  double y_m = 0.0;
  double theta_rad = 0.0;     // heading, not wrapped: the start heading's angle in [0, 2 pi), plus
                              // the turn so far
  double steering_rad = 0.0;  // the steering angle that drives this curvature
};

/// Collision cells [dx_begin, dx_end) of row dy, relative to the start state's collision cell (the
/// cell whose minimum corner is the start's grid point).
struct CellRun {
  int dy = 0;
  int dx_begin = 0;
  int dx_end = 0;
};

struct MotionPrimitive {
  int start_heading = 0;  // heading indices
  int end_heading = 0;
  int dx = 0;             // end state minus start state, in lattice cells
  int dy = 0;
  bool reverse = false;   // driven backwards
  double length_m = 0.0;  // path length of the reference point
  double cost = 0.0;      // (length + turn cost) times the reverse factor; >= length_m
  double max_speed_m_s = 0.0;  // the steering rate, centripetal and speed limits hold up to this
  double max_abs_steering_rad = 0.0;
  std::vector<PrimitiveSample> samples{};  // at most sample_spacing_m apart, first at 0, last at the end
  std::vector<std::vector<CellRun>> swept{};  // per footprint of the set: every cell the footprint
                                            // overlaps anywhere along the motion, by rows
};

struct PrimitiveSet {
  LatticeConfig config;
  interfaces::TricycleGeometry geometry;
  interfaces::TricycleLimits limits;
  std::vector<Footprint> footprints;
  std::vector<MotionPrimitive> primitives{};  // ordered by start heading
  std::vector<int> heading_begin{};         // (headings + 1): heading h's primitives are
                                            // [heading_begin[h], heading_begin[h + 1])

  [[nodiscard]] double collision_cell_m() const { return config.resolution_m / config.collision_cells_per_lattice_cell; }
};

/// The grid vector of heading `index` (0 = +x, counter-clockwise) of a lattice of `headings`
/// (8 or 16), and its angle in [0, 2 pi).
struct GridVector {
  int x = 0;
  int y = 0;
};
[[nodiscard]] GridVector heading_vector(int index, int headings);
[[nodiscard]] double heading_angle_rad(int index, int headings);
/// The heading index nearest to `theta_rad` (any angle).
[[nodiscard]] int nearest_heading(double theta_rad, int headings);

/// One of the eight symmetries of the square grid, as the integer matrix [[xx, xy], [yx, yy]]. The
/// generated primitive set maps onto itself under each, which planners use to share tables.
struct GridSymmetry {
  int xx = 1;
  int xy = 0;
  int yx = 0;
  int yy = 1;

  [[nodiscard]] int det() const { return xx * yy - xy * yx; }  // -1 for a reflection
  [[nodiscard]] GridVector apply(const GridVector& v) const { return {xx * v.x + xy * v.y, yx * v.x + yy * v.y}; }
  [[nodiscard]] int apply_to_heading(int heading, int headings) const;
  [[nodiscard]] GridSymmetry inverse() const;
};

/// The headings from 0 to 45 degrees are the base ones; every heading is the image of one.
struct BaseHeading {
  int base = 0;
  GridSymmetry symmetry;  // symmetry.apply_to_heading(base) == the heading
};
[[nodiscard]] BaseHeading base_heading_of(int heading, int headings);

/// Generates the set for the truck (docs/nav.md, "Lattice"): per start heading, the straight
/// primitives, for every heading change up to max_heading_change the cheapest spiral within the
/// limits that ends on a grid point within max_turn_chord_m, the lane changes, and (reverse) each of
/// them driven backwards; with every footprint's swept cells. Throws std::invalid_argument, naming
/// the field, for a configuration out of range (headings not 8 or 16, a resolution or speed not
/// > 0, a design speed no primitive can keep) or a bad footprint.
[[nodiscard]] PrimitiveSet generate_primitives(const LatticeConfig& config, const interfaces::TricycleGeometry& geometry,
                                               const interfaces::TricycleLimits& limits,
                                               const std::vector<Footprint>& footprints);

/// The cells `footprint` overlaps at the poses of `samples` and between them (grown by the
/// largest distance a footprint point moves between two dense samples), relative to the start's
/// collision cell of size `cell_m`, as runs by row. Exposed for tests and the swept-cell check.
[[nodiscard]] std::vector<CellRun> swept_cells(const std::vector<PrimitiveSample>& samples, const Footprint& footprint,
                                               double cell_m);

}  // namespace apple::nav
