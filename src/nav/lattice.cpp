#include "apple/nav/lattice.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "apple/core/pose2.hpp"
#include "apple/nav/collision_grid.hpp"
#include "apple/nav/curvature_spiral.hpp"

namespace apple::nav {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Dense sub-steps of the swept-cell rasterisation, m of path.
constexpr double kSweepStep_m = 0.005;
// A grid point this close to the start's line of heading counts as on it (round-off of the
// rotated coordinates).
constexpr double kOnLine_m = 1e-9;

// The first quadrant of the 16-heading set; the other quadrants are its quarter turns.
constexpr GridVector kOctant16[] = {{1, 0}, {2, 1}, {1, 1}, {1, 2}};

void require(bool ok, const char* field, double value, const char* expected) {
  if (!ok) throw std::invalid_argument(fmt::format("lattice config: {} = {} is not {}", field, value, expected));
}

void validate(const LatticeConfig& c) {
  require(c.headings == 8 || c.headings == 16, "headings", c.headings, "8 or 16");
  require(std::isfinite(c.resolution_m) && c.resolution_m > 0.0, "resolution_m", c.resolution_m, "> 0");
  require(c.collision_cells_per_lattice_cell >= 1 && c.collision_cells_per_lattice_cell <= 8, "collision_cells_per_lattice_cell",
          c.collision_cells_per_lattice_cell, "in [1, 8]");
  require(std::isfinite(c.design_speed_m_s) && c.design_speed_m_s > 0.0, "design_speed_m_s", c.design_speed_m_s, "> 0");
  require(std::isfinite(c.max_steering_rad) && c.max_steering_rad > 0.0 && c.max_steering_rad < std::numbers::pi / 2.0,
          "max_steering_rad", c.max_steering_rad, "in (0, pi/2)");
  require(std::isfinite(c.max_turn_chord_m) && c.max_turn_chord_m >= c.resolution_m, "max_turn_chord_m", c.max_turn_chord_m,
          ">= resolution_m");
  require(c.max_heading_change >= 0 && c.max_heading_change <= c.headings / 4, "max_heading_change", c.max_heading_change,
          "in [0, headings / 4] (at most a quarter turn)");
  for (const int steps : c.straight_steps) require(steps >= 1 && steps <= 50, "straight_steps[i]", steps, "in [1, 50]");
  require(std::isfinite(c.reverse_cost_factor) && c.reverse_cost_factor >= 1.0, "reverse_cost_factor", c.reverse_cost_factor, ">= 1");
  require(std::isfinite(c.turn_cost_m_per_rad) && c.turn_cost_m_per_rad >= 0.0, "turn_cost_m_per_rad", c.turn_cost_m_per_rad, ">= 0");
  require(std::isfinite(c.sample_spacing_m) && c.sample_spacing_m > 0.0 && c.sample_spacing_m <= c.resolution_m,
          "sample_spacing_m", c.sample_spacing_m, "in (0, resolution_m]");
}

/// A forward primitive's path and figures, from the spiral to a grid point.
struct Candidate {
  CurvatureSpiral spiral;
  double cost = 0.0;
  double max_speed_m_s = 0.0;
  double max_abs_steering_rad = 0.0;
  double turn_rad = 0.0;  // integral of |kappa|
};

/// The spiral's limits: its steering stays within the configured angle, and its top speed (the
/// steering rate, centripetal and forward limits along it) reaches the design speed.
std::optional<Candidate> evaluate(const CurvatureSpiral& spiral, const LatticeConfig& config,
                                  const interfaces::TricycleGeometry& geometry, const interfaces::TricycleLimits& limits) {
  constexpr int kChecks = 200;
  Candidate c{.spiral = spiral};
  double max_kappa = 0.0;
  double max_steering_rate_per_m = 0.0;
  for (int i = 0; i <= kChecks; ++i) {
    const double s = spiral.length_m * i / kChecks;
    const double kappa = spiral.curvature(s);
    const double wk = geometry.wheelbase_m * kappa;
    max_kappa = std::max(max_kappa, std::abs(kappa));
    c.max_abs_steering_rad = std::max(c.max_abs_steering_rad, std::abs(std::atan(wk)));
    // phi = atan(L kappa): dphi/ds = L kappa' / (1 + (L kappa)^2).
    max_steering_rate_per_m = std::max(max_steering_rate_per_m, std::abs(geometry.wheelbase_m * spiral.curvature_rate(s)) / (1.0 + wk * wk));
    if (i > 0) c.turn_rad += std::abs(kappa) * spiral.length_m / kChecks;
  }
  double speed = limits.max_forward_speed_m_s;
  if (max_steering_rate_per_m > 0.0) speed = std::min(speed, limits.max_steering_rate_rad_s / max_steering_rate_per_m);
  if (max_kappa > 0.0) speed = std::min(speed, std::sqrt(limits.max_centripetal_m_s2 / max_kappa));
  c.max_speed_m_s = speed;
  if (c.max_abs_steering_rad > config.max_steering_rad || speed < config.design_speed_m_s) return std::nullopt;
  c.cost = spiral.length_m + config.turn_cost_m_per_rad * c.turn_rad;
  return c;
}

/// The samples of a forward primitive from heading angle `theta0`, at most `spacing` apart.
std::vector<PrimitiveSample> sample_spiral(const CurvatureSpiral& spiral, double theta0, double spacing,
                                           const interfaces::TricycleGeometry& geometry) {
  const int count = std::max(1, static_cast<int>(std::ceil(spiral.length_m / spacing - 1e-9)));
  std::vector<PrimitiveSample> samples;
  samples.reserve(static_cast<std::size_t>(count) + 1);
  const double c = std::cos(theta0);
  const double s = std::sin(theta0);
  const std::vector<Pose2> poses = spiral_poses(spiral, count);
  for (int i = 0; i <= count; ++i) {
    const double arc = spiral.length_m * i / count;
    const Pose2& local = poses[static_cast<std::size_t>(i)];
    samples.push_back({.s_m = arc,
                       .x_m = c * local.x_m - s * local.y_m,
                       .y_m = s * local.x_m + c * local.y_m,
                       .theta_rad = theta0 + local.theta_rad,
                       .steering_rad = std::atan(geometry.wheelbase_m * spiral.curvature(arc))});
  }
  return samples;
}

/// The forward primitive driven backwards: from its end state back to its start, the same curve.
MotionPrimitive reversed(const MotionPrimitive& forward, double cost_factor, double max_reverse_speed_m_s,
                         int cells_per_lattice_cell, int headings) {
  MotionPrimitive r = forward;
  // The same cells, seen from the forward motion's end (a grid point: a collision cell corner).
  for (std::vector<CellRun>& runs : r.swept) {
    for (CellRun& run : runs) {
      run.dy -= forward.dy * cells_per_lattice_cell;
      run.dx_begin -= forward.dx * cells_per_lattice_cell;
      run.dx_end -= forward.dx * cells_per_lattice_cell;
    }
  }
  r.max_speed_m_s = std::min(forward.max_speed_m_s, max_reverse_speed_m_s);
  r.start_heading = forward.end_heading;
  r.end_heading = forward.start_heading;
  r.dx = -forward.dx;
  r.dy = -forward.dy;
  r.reverse = true;
  r.cost = forward.cost * cost_factor;
  r.samples.clear();
  const PrimitiveSample& end = forward.samples.back();
  // Headings shifted by whole turns so that the first is the start heading's angle in [0, 2 pi).
  const double turns = std::round((end.theta_rad - heading_angle_rad(r.start_heading, headings)) / kTwoPi);
  for (auto it = forward.samples.rbegin(); it != forward.samples.rend(); ++it) {
    r.samples.push_back({.s_m = forward.length_m - it->s_m,
                         .x_m = it->x_m - end.x_m,
                         .y_m = it->y_m - end.y_m,
                         .theta_rad = it->theta_rad - turns * kTwoPi,
                         .steering_rad = it->steering_rad});
  }
  return r;
}

/// Cells as runs by row (any order in, rows and columns ascending out).
std::vector<CellRun> runs_of(std::vector<GridVector> cells) {
  std::sort(cells.begin(), cells.end(), [](const GridVector& a, const GridVector& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  std::vector<CellRun> runs;
  for (const GridVector& c : cells) {
    if (!runs.empty() && runs.back().dy == c.y && runs.back().dx_end == c.x) {
      ++runs.back().dx_end;
    } else if (runs.empty() || runs.back().dy != c.y || runs.back().dx_end < c.x) {  // (else a duplicate)
      runs.push_back({.dy = c.y, .dx_begin = c.x, .dx_end = c.x + 1});
    }
  }
  return runs;
}

constexpr GridSymmetry kSymmetries[] = {
    {1, 0, 0, 1},   {0, -1, 1, 0},  {-1, 0, 0, -1}, {0, 1, -1, 0},   // rotations by 0, 90, 180, 270 degrees
    {1, 0, 0, -1},  {0, 1, 1, 0},   {-1, 0, 0, 1},  {0, -1, -1, 0},  // reflections
};

/// Headings from 0 to 45 degrees: every heading is the image of one of them.
bool is_base_heading(const GridVector& u) { return u.x >= u.y && u.y >= 0; }

/// Whether the footprint is its own mirror image across the base frame's x axis (y -> -y).
bool mirror_symmetric(const Footprint& f) {
  return std::all_of(f.parts.begin(), f.parts.end(), [&](const Rectangle& r) {
    return std::any_of(f.parts.begin(), f.parts.end(), [&](const Rectangle& q) {
      return q.x_min_m == r.x_min_m && q.x_max_m == r.x_max_m && q.y_min_m == -r.y_max_m && q.y_max_m == -r.y_min_m;
    });
  });
}

/// The image of primitive p under the symmetry m: positions mapped, turns (and steering) mirrored
/// by a reflection, swept cells mapped exactly (a cell's centre goes to a cell's centre). A
/// reflection mirrors the truck too, so a footprint that is not mirror-symmetric (an arm on one
/// side) has its cells swept again along the image's samples instead.
MotionPrimitive transformed(const MotionPrimitive& p, const GridSymmetry& m, int headings, const std::vector<Footprint>& footprints,
                            double cell_m) {
  MotionPrimitive t = p;
  t.start_heading = m.apply_to_heading(p.start_heading, headings);
  t.end_heading = m.apply_to_heading(p.end_heading, headings);
  const GridVector d = m.apply({p.dx, p.dy});
  t.dx = d.x;
  t.dy = d.y;
  const double theta_start = heading_angle_rad(t.start_heading, headings);
  const double theta_base = p.samples.front().theta_rad;
  for (PrimitiveSample& s : t.samples) {
    const double x = s.x_m;
    s.x_m = m.xx * x + m.xy * s.y_m;
    s.y_m = m.yx * x + m.yy * s.y_m;
    s.theta_rad = theta_start + m.det() * (s.theta_rad - theta_base);
    s.steering_rad *= m.det();
  }
  for (std::size_t f = 0; f < t.swept.size(); ++f) {
    std::vector<CellRun>& runs = t.swept[f];
    if (m.det() < 0 && !mirror_symmetric(footprints[f])) {
      runs = swept_cells(t.samples, footprints[f], cell_m);
      continue;
    }
    std::vector<GridVector> cells;
    for (const CellRun& run : runs) {
      for (int x = run.dx_begin; x < run.dx_end; ++x) {
        // Centres doubled to stay integral: (2x + 1, 2y + 1).
        const GridVector c = m.apply({2 * x + 1, 2 * run.dy + 1});
        cells.push_back({(c.x - 1) / 2, (c.y - 1) / 2});
      }
    }
    runs = runs_of(std::move(cells));
  }
  return t;
}

}  // namespace

LatticeConfig fine_lattice_config() {
  LatticeConfig c;
  c.resolution_m = 0.1;
  c.design_speed_m_s = 0.2;
  c.max_turn_chord_m = 2.0;
  return c;
}

GridVector heading_vector(int index, int headings) {
  const int per_quadrant = headings / 4;
  const int i = ((index % headings) + headings) % headings;
  const int quadrant = i / per_quadrant;
  const int k = i % per_quadrant;
  // 16 headings: (1,0), (2,1), (1,1), (1,2) per quadrant; 8: (1,0), (1,1).
  GridVector v = headings == 16 ? kOctant16[k] : (k == 0 ? GridVector{1, 0} : GridVector{1, 1});
  for (int q = 0; q < quadrant; ++q) v = {-v.y, v.x};  // a quarter turn counter-clockwise
  return v;
}

double heading_angle_rad(int index, int headings) {
  const GridVector v = heading_vector(index, headings);
  const double angle = std::atan2(static_cast<double>(v.y), static_cast<double>(v.x));
  return angle < 0.0 ? angle + kTwoPi : angle;
}

int GridSymmetry::apply_to_heading(int heading, int headings) const {
  const GridVector v = apply(heading_vector(heading, headings));
  for (int h = 0; h < headings; ++h) {
    const GridVector u = heading_vector(h, headings);
    if (u.x == v.x && u.y == v.y) return h;
  }
  throw std::logic_error(fmt::format("lattice: ({}, {}) is not a heading vector", v.x, v.y));
}

GridSymmetry GridSymmetry::inverse() const {
  // A signed permutation matrix: its inverse is its transpose.
  return {.xx = xx, .xy = yx, .yx = xy, .yy = yy};
}

BaseHeading base_heading_of(int heading, int headings) {
  const GridVector target = heading_vector(heading, headings);
  for (int b = 0; b < headings; ++b) {
    const GridVector u = heading_vector(b, headings);
    if (!is_base_heading(u)) continue;
    for (const GridSymmetry& m : kSymmetries) {
      const GridVector image = m.apply(u);
      if (image.x == target.x && image.y == target.y) return {.base = b, .symmetry = m};
    }
  }
  throw std::logic_error(fmt::format("lattice: heading {} has no base heading", heading));
}

int nearest_heading(double theta_rad, int headings) {
  int best = 0;
  double best_error = std::numeric_limits<double>::infinity();
  for (int h = 0; h < headings; ++h) {
    const double error = std::abs(wrap_angle(theta_rad - heading_angle_rad(h, headings)));
    if (error < best_error) {
      best_error = error;
      best = h;
    }
  }
  return best;
}

std::vector<CellRun> swept_cells(const std::vector<PrimitiveSample>& samples, const Footprint& footprint, double cell_m) {
  validate_footprint(footprint);
  if (samples.empty()) return {};
  // Dense poses, linearly interpolated between samples (their spacing is small against the
  // curvature, so the chord's error is below a millimetre and is covered by the margin).
  std::vector<PrimitiveSample> dense;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const PrimitiveSample& a = samples[i];
    const PrimitiveSample& b = samples[i + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(b.s_m - a.s_m) / kSweepStep_m)));
    for (int k = 0; k < steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      dense.push_back({.x_m = a.x_m + t * (b.x_m - a.x_m), .y_m = a.y_m + t * (b.y_m - a.y_m),
                       .theta_rad = a.theta_rad + t * (b.theta_rad - a.theta_rad)});
    }
  }
  dense.push_back(samples.back());
  const double radius = footprint_radius_m(footprint);
  double margin = 1e-3;  // interpolation error
  for (std::size_t i = 0; i + 1 < dense.size(); ++i) {
    const double moved = std::hypot(dense[i + 1].x_m - dense[i].x_m, dense[i + 1].y_m - dense[i].y_m) +
                         radius * std::abs(dense[i + 1].theta_rad - dense[i].theta_rad);
    margin = std::max(margin, 1e-3 + 0.5 * moved);
  }
  // A bitmap over the cells within reach of the path.
  double x_low = std::numeric_limits<double>::infinity();
  double x_high = -x_low;
  double y_low = x_low;
  double y_high = -x_low;
  for (const PrimitiveSample& p : dense) {
    x_low = std::min(x_low, p.x_m);
    x_high = std::max(x_high, p.x_m);
    y_low = std::min(y_low, p.y_m);
    y_high = std::max(y_high, p.y_m);
  }
  const double reach = radius + margin + cell_m;
  const int ix0 = static_cast<int>(std::floor((x_low - reach) / cell_m));
  const int iy0 = static_cast<int>(std::floor((y_low - reach) / cell_m));
  const int width = static_cast<int>(std::ceil((x_high + reach) / cell_m)) - ix0 + 1;
  const int height = static_cast<int>(std::ceil((y_high + reach) / cell_m)) - iy0 + 1;
  std::vector<std::uint8_t> marked(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  for (const PrimitiveSample& p : dense) {
    const double c = std::cos(p.theta_rad);
    const double s = std::sin(p.theta_rad);
    for (const Rectangle& r : footprint.parts) {
      // The rectangle grown by the margin.
      const Eigen::Vector2d half(0.5 * (r.x_max_m - r.x_min_m) + margin, 0.5 * (r.y_max_m - r.y_min_m) + margin);
      const double lx = 0.5 * (r.x_max_m + r.x_min_m);
      const double ly = 0.5 * (r.y_max_m + r.y_min_m);
      const Eigen::Vector2d centre(p.x_m + c * lx - s * ly, p.y_m + s * lx + c * ly);
      (void)for_each_covered_cell(cell_m, centre, half, p.theta_rad, [&](int jx, int jy) {
        marked[static_cast<std::size_t>(jx - ix0) + static_cast<std::size_t>(width) * static_cast<std::size_t>(jy - iy0)] = 1;
        return true;
      });
    }
  }
  std::vector<CellRun> runs;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width;) {
      if (!marked[static_cast<std::size_t>(x) + static_cast<std::size_t>(width) * static_cast<std::size_t>(y)]) {
        ++x;
        continue;
      }
      const int begin = x;
      while (x < width && marked[static_cast<std::size_t>(x) + static_cast<std::size_t>(width) * static_cast<std::size_t>(y)]) ++x;
      runs.push_back({.dy = y + iy0, .dx_begin = begin + ix0, .dx_end = x + ix0});
    }
  }
  return runs;
}

PrimitiveSet generate_primitives(const LatticeConfig& config, const interfaces::TricycleGeometry& geometry,
                                 const interfaces::TricycleLimits& limits, const std::vector<Footprint>& footprints) {
  validate(config);
  if (footprints.empty()) throw std::invalid_argument("generate_primitives: no footprint");
  for (const Footprint& f : footprints) validate_footprint(f);
  const int headings = config.headings;
  const double res = config.resolution_m;
  const double cell = res / config.collision_cells_per_lattice_cell;

  // Forward primitives of the base headings (the first octant, 0 to 45 degrees) with their swept
  // cells; every other heading's are their images under the grid's symmetries.
  std::vector<std::vector<MotionPrimitive>> base(static_cast<std::size_t>(headings));
  auto add = [&](int h, int h_end, int dx, int dy, const Candidate& c) {
    MotionPrimitive p{.start_heading = h, .end_heading = h_end, .dx = dx, .dy = dy, .reverse = false,
                      .length_m = c.spiral.length_m, .cost = c.cost, .max_speed_m_s = c.max_speed_m_s,
                      .max_abs_steering_rad = c.max_abs_steering_rad};
    p.samples = sample_spiral(c.spiral, heading_angle_rad(h, headings), config.sample_spacing_m, geometry);
    for (const Footprint& f : footprints) p.swept.push_back(swept_cells(p.samples, f, cell));
    base[static_cast<std::size_t>(h)].push_back(std::move(p));
  };
  const int reach = static_cast<int>(std::floor(config.max_turn_chord_m / res));
  for (int h = 0; h < headings; ++h) {
    const GridVector u = heading_vector(h, headings);
    if (!is_base_heading(u)) continue;
    const double theta0 = heading_angle_rad(h, headings);
    const double c0 = std::cos(theta0);
    const double s0 = std::sin(theta0);
    // The cheapest feasible spiral to any grid point within reach that satisfies `accept` (local
    // end coordinates in the start's frame) with total turn `turn`.
    auto cheapest = [&](double turn, auto accept) {
      // Grid points within reach ahead, nearest first: the chord bounds the cost from below, so
      // the search ends at the first chord no shorter than the best cost found.
      struct End {
        double chord;
        GridVector cell;
        double x, y;
      };
      std::vector<End> ends;
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          const double wx = dx * res;
          const double wy = dy * res;
          const double chord = std::hypot(wx, wy);
          const double lx = c0 * wx + s0 * wy;
          const double ly = -s0 * wx + c0 * wy;
          if (chord <= config.max_turn_chord_m && lx > 0.0 && accept(lx, ly)) ends.push_back({chord, {dx, dy}, lx, ly});
        }
      }
      std::sort(ends.begin(), ends.end(), [](const End& a, const End& b) { return a.chord < b.chord; });
      std::optional<Candidate> best;
      GridVector best_cell;
      for (const End& e : ends) {
        if (best && e.chord >= best->cost) break;
        const SpiralSolve solve = solve_spiral({.x_m = e.x, .y_m = e.y, .theta_rad = turn});
        if (solve.status != SpiralStatus::kSolved) continue;
        const std::optional<Candidate> c = evaluate(solve.spiral, config, geometry, limits);
        if (c && (!best || c->cost < best->cost)) {
          best = c;
          best_cell = e.cell;
        }
      }
      return std::make_pair(best, best_cell);
    };
    for (const int steps : config.straight_steps) {
      const CurvatureSpiral line{.a = 0.0, .b = 0.0, .length_m = steps * res * std::hypot(u.x, u.y)};
      const std::optional<Candidate> c = evaluate(line, config, geometry, limits);
      if (c) add(h, h, steps * u.x, steps * u.y, *c);
    }
    for (int change = -config.max_heading_change; change <= config.max_heading_change; ++change) {
      if (change == 0) continue;
      const int h_end = ((h + change) % headings + headings) % headings;
      const double turn = wrap_angle(heading_angle_rad(h_end, headings) - theta0);
      // Ends that turn the way the heading does (a quarter turn left ends to the left).
      const auto [best, end] = cheapest(turn, [&](double, double ly) { return ly * turn > kOnLine_m; });
      if (best) add(h, h_end, end.x, end.y, *best);
    }
    if (config.lane_changes) {
      for (const double side : {1.0, -1.0}) {
        const auto [best, end] = cheapest(0.0, [&](double, double ly) { return ly * side > kOnLine_m && std::abs(ly) <= 1.5 * res; });
        if (best) add(h, h, end.x, end.y, *best);
      }
    }
  }

  PrimitiveSet set{.config = config, .geometry = geometry, .limits = limits, .footprints = footprints};
  std::vector<std::vector<MotionPrimitive>> by_start(static_cast<std::size_t>(headings));
  for (int h = 0; h < headings; ++h) {
    const BaseHeading b = base_heading_of(h, headings);
    for (const MotionPrimitive& p : base[static_cast<std::size_t>(b.base)]) {
      MotionPrimitive image = transformed(p, b.symmetry, headings, footprints, cell);
      if (config.reverse) {
        by_start[static_cast<std::size_t>(image.end_heading)].push_back(
            reversed(image, config.reverse_cost_factor, limits.max_reverse_speed_m_s, config.collision_cells_per_lattice_cell, headings));
      }
      by_start[static_cast<std::size_t>(h)].push_back(std::move(image));
    }
  }
  for (int h = 0; h < headings; ++h) {
    set.heading_begin.push_back(static_cast<int>(set.primitives.size()));
    for (MotionPrimitive& p : by_start[static_cast<std::size_t>(h)]) set.primitives.push_back(std::move(p));
  }
  set.heading_begin.push_back(static_cast<int>(set.primitives.size()));
  return set;
}

}  // namespace apple::nav
