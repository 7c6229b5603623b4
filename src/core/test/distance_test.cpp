// Tests of the signed distances in apple/core/distance.hpp. Every random instance has its own seed,
// printed on failure, so a failing instance is reproduced by its seed alone.
//
// Oracles, each independent of the code under test:
//  - central finite differences of the distance under rigid motions of A (gradients);
//  - dense sampling of both solids (separated pairs) and of A against the exact half-space (planes);
//  - the support-function identity: for convex A, B the signed distance is
//    max over unit u of [min_{x in A} u·x - max_{y in B} u·y], positive when separated and minus the
//    penetration depth when overlapping. Every direction gives a lower bound, so an analytic value
//    below any sampled direction's gap is wrong; and value = gap(normal) certifies the normal;
//  - a ternary search of the convex segment-segment distance for the segment routine.

#include "apple/core/distance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <utility>
#include <vector>

// Counts every heap allocation through operator new, so the allocation test can prove the distance
// functions allocate nothing (Eigen's own aligned_malloc goes to malloc and is not counted, but the
// code under test uses only fixed-size Eigen types, which never allocate).
namespace {
std::atomic<long> g_heap_allocations{0};
}  // namespace

// Out of line so the compiler does not pair an inlined free() with the library's operator new.
[[gnu::noinline]] void* operator new(std::size_t size) {
  ++g_heap_allocations;
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t size) { return operator new(size); }
[[gnu::noinline]] void operator delete(void* memory) noexcept { std::free(memory); }
[[gnu::noinline]] void operator delete[](void* memory) noexcept { std::free(memory); }
[[gnu::noinline]] void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
[[gnu::noinline]] void operator delete[](void* memory, std::size_t) noexcept { std::free(memory); }

namespace apple {
namespace {

constexpr double kPi = 3.14159265358979323846;

constexpr int kGradientInstances = 500;  // instances per pair checked against finite differences
constexpr int kOracleInstances = 500;    // instances per pair checked by the support oracle
constexpr int kSamplingInstances = 60;   // separated instances per pair checked by dense sampling
constexpr double kStep = 1e-6;           // finite-difference step, m and rad
// Central differences with kStep have truncation error ~ kStep^2 * (third derivative) and rounding
// error ~ 1e-16 / kStep; with the near-kink instances skipped both stay far below this.
constexpr double kGradientTolerance = 1e-6;
constexpr double kExact = 1e-12;  // m, for identities that hold up to rounding

// Dense sampling: a coarse grid of both whole surfaces, then a fine grid on patches around the best
// coarse pair and around the analytic witnesses.
constexpr double kCoarseSpacing = 0.015;  // m
constexpr double kFineSpacing = 0.002;    // m
constexpr double kPatchRadius = 0.04;     // m

std::uint32_t instance_seed(std::uint32_t pair_seed, int instance) {
  return pair_seed * 100003u + static_cast<std::uint32_t>(instance);
}

// ---------------------------------------------------------------------------------------------
// Random primitives.

double uniform(std::mt19937& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

Vec3 random_in_cube(std::mt19937& rng, double half_size) {
  return {uniform(rng, -half_size, half_size), uniform(rng, -half_size, half_size),
          uniform(rng, -half_size, half_size)};
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Vec3 v;
  do {
    v = {normal(rng), normal(rng), normal(rng)};
  } while (v.norm() < 1e-3);
  return v.normalized();
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

Point random_point(std::mt19937& rng, const Vec3& around, double half_size) {
  return {.position = around + random_in_cube(rng, half_size)};
}

Plane random_plane(std::mt19937& rng) {
  const Vec3 normal = random_unit(rng);
  return {.normal = normal, .offset = uniform(rng, -0.3, 0.3)};
}

Sphere random_sphere(std::mt19937& rng) {
  const Vec3 center = random_in_cube(rng, 0.4);
  return {.center = center, .radius = uniform(rng, 0.01, 0.25)};
}

Capsule random_capsule(std::mt19937& rng) {
  const Vec3 a = random_in_cube(rng, 0.4);
  const Vec3 b = a + uniform(rng, 0.02, 0.6) * random_unit(rng);
  return {.a = a, .b = b, .radius = uniform(rng, 0.01, 0.15)};
}

Box random_box(std::mt19937& rng) {
  Box box;
  box.T_frame_box.linear() = random_rotation(rng);
  box.T_frame_box.translation() = random_in_cube(rng, 0.2);
  box.half_extents = {uniform(rng, 0.03, 0.3), uniform(rng, 0.03, 0.3), uniform(rng, 0.03, 0.3)};
  return box;
}

Cylinder random_cylinder(std::mt19937& rng) {
  const Vec3 base = random_in_cube(rng, 0.2);
  const Vec3 axis = random_unit(rng);
  return {.base = base, .axis = axis, .radius = uniform(rng, 0.02, 0.2),
          .height = uniform(rng, 0.05, 0.5)};
}

// ---------------------------------------------------------------------------------------------
// Rigid motion of A about its reference point: x -> ref + R(δθ)(x - ref) + δt.

struct Motion {
  Vec3 translation = Vec3::Zero();  // δt, m
  Vec3 rotation = Vec3::Zero();     // δθ, rad (rotation vector)
};

Vec3 apply(const Motion& motion, const Vec3& reference, const Vec3& x) {
  const double angle = motion.rotation.norm();
  const Eigen::Matrix3d R = angle > 0.0
                                ? Eigen::AngleAxisd(angle, motion.rotation / angle).toRotationMatrix()
                                : Eigen::Matrix3d::Identity();
  return reference + R * (x - reference) + motion.translation;
}

Point moved(const Point& p, const Motion& m) { return {.position = apply(m, p.position, p.position)}; }

Sphere moved(const Sphere& s, const Motion& m) {
  return {.center = apply(m, s.center, s.center), .radius = s.radius};
}

Capsule moved(const Capsule& c, const Motion& m) {
  const Vec3 reference = reference_point(c);
  return {.a = apply(m, reference, c.a), .b = apply(m, reference, c.b), .radius = c.radius};
}

Motion unit_motion(int coordinate, double amount) {
  Motion m;
  if (coordinate < 3) {
    m.translation[coordinate] = amount;
  } else {
    m.rotation[coordinate - 3] = amount;
  }
  return m;
}

// (d value / d(δt, δθ)) by central differences; value_of maps a moved A to the distance value.
template <class A, class ValueOf>
Vector6 central_difference_gradient(const A& a, const ValueOf& value_of) {
  Vector6 gradient;
  for (int i = 0; i < 6; ++i) {
    gradient[i] = (value_of(moved(a, unit_motion(i, kStep))) -
                   value_of(moved(a, unit_motion(i, -kStep)))) /
                  (2.0 * kStep);
  }
  return gradient;
}

// Rate of change of the value when A moves by +kStep along the reported normal (one-sided).
template <class A, class ValueOf>
double rate_along_normal(const A& a, const Distance& d, const ValueOf& value_of) {
  return (value_of(moved(a, Motion{.translation = kStep * d.normal})) - d.value) / kStep;
}

// ---------------------------------------------------------------------------------------------
// Independent descriptions of the solids: support functions h(u) = max_{x} u·x (u unit) and
// signed distances of a point to the solid.

double support(const Point& p, const Vec3& u) { return p.position.dot(u); }
double support(const Sphere& s, const Vec3& u) { return s.center.dot(u) + s.radius; }
double support(const Capsule& c, const Vec3& u) {
  return std::max(c.a.dot(u), c.b.dot(u)) + c.radius;
}
double support(const Box& b, const Vec3& u) {
  const Vec3 u_in_box = b.T_frame_box.linear().transpose() * u;
  return b.T_frame_box.translation().dot(u) + b.half_extents.dot(u_in_box.cwiseAbs());
}
double support(const Cylinder& c, const Vec3& u) {
  const double along = c.axis.dot(u);
  const double across = (u - along * c.axis).norm();
  return c.base.dot(u) + std::max(0.0, c.height * along) + c.radius * across;
}

// min_{x in A} u·x - max_{y in B} u·y: how far A lies beyond B along u (a lower bound of the signed
// distance for every unit u, equal to it at the optimal u).
template <class A, class B>
double gap_along(const A& a, const B& b, const Vec3& u) {
  return -support(a, -u) - support(b, u);
}
// A half-space has a finite support only along its own normal.
template <class A>
double gap_along(const A& a, const Plane& b, const Vec3& /*u = b.normal*/) {
  return -support(a, -b.normal) - b.offset;
}

double signed_distance_to(const Point& p, const Vec3& x) { return (x - p.position).norm(); }
double signed_distance_to(const Sphere& s, const Vec3& x) { return (x - s.center).norm() - s.radius; }
double segment_point_distance(const Vec3& p0, const Vec3& p1, const Vec3& x) {
  const Vec3 u = p1 - p0;
  const double s = u.squaredNorm() > 0.0 ? std::clamp(u.dot(x - p0) / u.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - (p0 + s * u)).norm();
}
double signed_distance_to(const Capsule& c, const Vec3& x) {
  return segment_point_distance(c.a, c.b, x) - c.radius;
}
double signed_distance_to(const Box& b, const Vec3& x) {
  const Vec3 q = (b.T_frame_box.inverse() * x).cwiseAbs() - b.half_extents;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}
double signed_distance_to(const Cylinder& c, const Vec3& x) {
  const double along = c.axis.dot(x - c.base);
  const double across = (x - c.base - along * c.axis).norm();
  const Eigen::Vector2d q(across - c.radius, std::abs(along - 0.5 * c.height) - 0.5 * c.height);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Dense samples of the solids (points on, and for the capsule's end spheres also inside, the solid).

using Samples = std::vector<Vec3>;

int count_for(double length, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing)));
}

void append_sphere(const Vec3& center, double radius, double spacing, Samples& out) {
  const int rings = std::max(2, count_for(kPi * radius, spacing));
  for (int i = 0; i <= rings; ++i) {
    const double polar = kPi * i / rings;
    const int around = count_for(2.0 * kPi * radius * std::sin(polar), spacing);
    for (int j = 0; j < around; ++j) {
      const double azimuth = 2.0 * kPi * j / around;
      out.push_back(center + radius * Vec3(std::sin(polar) * std::cos(azimuth),
                                           std::sin(polar) * std::sin(azimuth), std::cos(polar)));
    }
  }
}

void append_tube(const Vec3& base, const Vec3& axis, double radius, double height, double spacing,
                 Samples& out) {
  const Vec3 e1 = axis.unitOrthogonal();
  const Vec3 e2 = axis.cross(e1);
  const int rings = count_for(height, spacing);
  const int around = count_for(2.0 * kPi * radius, spacing);
  for (int i = 0; i <= rings; ++i) {
    for (int j = 0; j < around; ++j) {
      const double azimuth = 2.0 * kPi * j / around;
      out.push_back(base + (height * i / rings) * axis +
                    radius * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2));
    }
  }
}

void append_disc(const Vec3& center, const Vec3& axis, double radius, double spacing, Samples& out) {
  const Vec3 e1 = axis.unitOrthogonal();
  const Vec3 e2 = axis.cross(e1);
  out.push_back(center);
  const int circles = count_for(radius, spacing);
  for (int k = 1; k <= circles; ++k) {
    const double rho = radius * k / circles;
    const int around = count_for(2.0 * kPi * rho, spacing);
    for (int j = 0; j < around; ++j) {
      const double azimuth = 2.0 * kPi * j / around;
      out.push_back(center + rho * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2));
    }
  }
}

void append_samples(const Point& p, double /*spacing*/, Samples& out) { out.push_back(p.position); }
void append_samples(const Sphere& s, double spacing, Samples& out) {
  append_sphere(s.center, s.radius, spacing, out);
}
void append_samples(const Capsule& c, double spacing, Samples& out) {
  append_sphere(c.a, c.radius, spacing, out);
  append_sphere(c.b, c.radius, spacing, out);
  const double length = (c.b - c.a).norm();
  if (length > 0.0) append_tube(c.a, (c.b - c.a) / length, c.radius, length, spacing, out);
}
void append_samples(const Box& b, double spacing, Samples& out) {
  for (int axis = 0; axis < 3; ++axis) {
    const int j = (axis + 1) % 3;
    const int k = (axis + 2) % 3;
    const int nj = count_for(2.0 * b.half_extents[j], spacing);
    const int nk = count_for(2.0 * b.half_extents[k], spacing);
    for (const double side : {-1.0, 1.0}) {
      for (int m = 0; m <= nj; ++m) {
        for (int n = 0; n <= nk; ++n) {
          Vec3 local;
          local[axis] = side * b.half_extents[axis];
          local[j] = b.half_extents[j] * (2.0 * m / nj - 1.0);
          local[k] = b.half_extents[k] * (2.0 * n / nk - 1.0);
          out.push_back(b.T_frame_box * local);
        }
      }
    }
  }
}
void append_samples(const Cylinder& c, double spacing, Samples& out) {
  append_tube(c.base, c.axis, c.radius, c.height, spacing, out);
  append_disc(c.base, c.axis, c.radius, spacing, out);
  append_disc(c.base + c.height * c.axis, c.axis, c.radius, spacing, out);
}

struct ClosestSamples {
  double distance = std::numeric_limits<double>::infinity();  // m
  Vec3 on_a = Vec3::Zero();
  Vec3 on_b = Vec3::Zero();
};

ClosestSamples closest_samples(const Samples& a, const Samples& b) {
  ClosestSamples best;
  double best_squared = std::numeric_limits<double>::infinity();
  for (const Vec3& x : a) {
    for (const Vec3& y : b) {
      const double squared = (x - y).squaredNorm();
      if (squared < best_squared) {
        best_squared = squared;
        best.on_a = x;
        best.on_b = y;
      }
    }
  }
  best.distance = std::sqrt(best_squared);
  return best;
}

Samples within(const Samples& all, const Vec3& center_1, const Vec3& center_2, double radius) {
  Samples kept;
  for (const Vec3& x : all) {
    if ((x - center_1).norm() <= radius || (x - center_2).norm() <= radius) kept.push_back(x);
  }
  return kept;
}

// Minimum distance over sample pairs of two solids: coarse over everything, fine near the best
// coarse pair and near the analytic witnesses.
template <class A, class B>
double sampled_distance(const A& a, const B& b, const Distance& d) {
  Samples coarse_a, coarse_b;
  append_samples(a, kCoarseSpacing, coarse_a);
  append_samples(b, kCoarseSpacing, coarse_b);
  const ClosestSamples coarse = closest_samples(coarse_a, coarse_b);
  Samples fine_a, fine_b;
  append_samples(a, kFineSpacing, fine_a);
  append_samples(b, kFineSpacing, fine_b);
  const ClosestSamples fine =
      closest_samples(within(fine_a, coarse.on_a, d.point_a, kPatchRadius),
                      within(fine_b, coarse.on_b, d.point_b, kPatchRadius));
  return std::min(coarse.distance, fine.distance);
}

// ---------------------------------------------------------------------------------------------
// Generic checks.

void expect_well_formed(const Distance& d) {
  EXPECT_TRUE(std::isfinite(d.value));
  EXPECT_TRUE(d.point_a.allFinite());
  EXPECT_TRUE(d.point_b.allFinite());
  ASSERT_TRUE(d.normal.allFinite());
  EXPECT_NEAR(d.normal.norm(), 1.0, kExact);
  ASSERT_TRUE(d.gradient.allFinite());
  EXPECT_LE((d.gradient.head<3>() - d.normal).norm(), kExact) << "translational gradient != normal";
  EXPECT_NEAR(d.normal.dot(d.point_a - d.point_b), d.value, kExact);
}

// Checks the gradient of `evaluate` against central differences on kGradientInstances random
// instances from `generate`, skipping (few) instances that `near_kink` flags as within a step of a
// point where the witness is not unique or the distance not differentiable.
template <class Generate, class Evaluate, class NearKink>
void expect_gradients_match_finite_differences(std::uint32_t pair_seed, const Generate& generate,
                                               const Evaluate& evaluate,
                                               const NearKink& near_kink) {
  int checked = 0;
  int skipped = 0;
  for (int instance = 0; checked < kGradientInstances; ++instance) {
    const std::uint32_t seed = instance_seed(pair_seed, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto pair = generate(rng);
    const auto& a = pair.first;
    const auto& b = pair.second;
    const Distance d = evaluate(a, b);
    if (near_kink(a, b, d)) {
      ++skipped;
      ASSERT_LT(skipped, kGradientInstances / 5) << "the near-kink filter skips too much";
      continue;
    }
    const Vector6 numeric = central_difference_gradient(
        a, [&](const auto& moved_a) { return evaluate(moved_a, b).value; });
    ASSERT_LE((numeric - d.gradient).cwiseAbs().maxCoeff(), kGradientTolerance)
        << "analytic          " << d.gradient.transpose() << "\nfinite difference "
        << numeric.transpose() << "\nvalue " << d.value;
    ++checked;
  }
  EXPECT_EQ(checked, kGradientInstances);
}

// Maximum of gap_along over unit directions: the best few of a Fibonacci sphere, each refined by a
// randomised pattern search (the gap is non-smooth along ridges where a support point jumps, so the
// pattern is rotated at random every round and the step only shrinks after repeated failures).
template <class A, class B>
double support_oracle(const A& a, const B& b) {
  constexpr int kDirections = 2000;
  constexpr int kStarts = 3;
  constexpr int kPattern = 32;
  constexpr int kFailuresBeforeShrink = 8;
  std::vector<std::pair<double, Vec3>> scored;
  scored.reserve(kDirections);
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kDirections; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / kDirections;
    const double rho = std::sqrt(1.0 - z * z);
    const Vec3 u(rho * std::cos(golden_angle * i), rho * std::sin(golden_angle * i), z);
    scored.emplace_back(gap_along(a, b, u), u);
  }
  std::partial_sort(scored.begin(), scored.begin() + kStarts, scored.end(),
                    [](const auto& x, const auto& y) { return x.first > y.first; });
  std::mt19937 rng(7);
  double best = scored.front().first;
  for (int start = 0; start < kStarts; ++start) {
    Vec3 u = scored[static_cast<std::size_t>(start)].second;
    double value = scored[static_cast<std::size_t>(start)].first;
    int failures = 0;
    for (double step = 0.05; step > 1e-10;) {
      const Vec3 e1 = u.unitOrthogonal();
      const Vec3 e2 = u.cross(e1);
      const double phase = uniform(rng, 0.0, 2.0 * kPi);
      Vec3 best_candidate = u;
      double best_candidate_value = value;
      for (int k = 0; k < kPattern; ++k) {
        const double angle = phase + 2.0 * kPi * k / kPattern;
        const Vec3 candidate =
            (u + step * (std::cos(angle) * e1 + std::sin(angle) * e2)).normalized();
        const double candidate_value = gap_along(a, b, candidate);
        if (candidate_value > best_candidate_value) {
          best_candidate_value = candidate_value;
          best_candidate = candidate;
        }
      }
      if (best_candidate_value > value) {
        value = best_candidate_value;
        u = best_candidate;
        failures = 0;
      } else if (++failures >= kFailuresBeforeShrink) {
        step *= 0.5;
        failures = 0;
      }
    }
    best = std::max(best, value);
  }
  return best;
}

// For a convex pair: witnesses lie on the boundaries and are support points along the normal, so
// value = gap_along(normal) (a lower bound of the true signed distance); for a separated pair
// |point_a - point_b| = value as well (an upper bound), which together prove the value exact.
// A support oracle over many directions must never exceed the value (else a better separating or
// shallower direction exists); `oracle_misses` counts instances where the oracle stays > 1e-6 below
// (the oracle's own weakness, bounded by the caller so this test cannot pass vacuously).
template <class A, class B>
void expect_certified(const A& a, const B& b, const Distance& d, int& oracle_misses) {
  expect_well_formed(d);
  EXPECT_NEAR(signed_distance_to(a, d.point_a), 0.0, 1e-9) << "point_a not on A's boundary";
  EXPECT_NEAR(signed_distance_to(b, d.point_b), 0.0, 1e-9) << "point_b not on B's boundary";
  EXPECT_NEAR(d.value, gap_along(a, b, d.normal), 1e-9) << "normal is not the optimal direction";
  if (d.value > 0.0) {
    EXPECT_NEAR((d.point_a - d.point_b).norm(), d.value, 1e-9);
  }
  const double oracle = support_oracle(a, b);
  EXPECT_LE(oracle, d.value + 1e-9) << "a direction separates more than the analytic value";
  if (oracle < d.value - 1e-6) ++oracle_misses;
}

template <class Generate, class Evaluate>
void expect_certified_on_random_instances(std::uint32_t pair_seed, const Generate& generate,
                                          const Evaluate& evaluate) {
  int oracle_misses = 0;
  int overlapping = 0;
  for (int instance = 0; instance < kOracleInstances; ++instance) {
    const std::uint32_t seed = instance_seed(pair_seed, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto pair = generate(rng);
    const Distance d = evaluate(pair.first, pair.second);
    if (d.value < 0.0) ++overlapping;
    expect_certified(pair.first, pair.second, d, oracle_misses);
    if (::testing::Test::HasFailure()) return;
  }
  // The generators must exercise both regimes, and the oracle must be sharp enough to matter.
  EXPECT_GT(overlapping, kOracleInstances / 10);
  EXPECT_LT(overlapping, kOracleInstances * 9 / 10);
  EXPECT_LT(oracle_misses, kOracleInstances / 20);
}

// Dense sampling of separated pairs: no sampled pair is closer than the analytic distance, and the
// closest sampled pair is within the sampling resolution of it.
template <class Generate, class Evaluate>
void expect_matches_dense_sampling(std::uint32_t pair_seed, const Generate& generate,
                                   const Evaluate& evaluate) {
  int checked = 0;
  for (int instance = 0; checked < kSamplingInstances; ++instance) {
    const std::uint32_t seed = instance_seed(pair_seed, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto pair = generate(rng);
    const Distance d = evaluate(pair.first, pair.second);
    if (d.value <= 0.0) continue;
    const double sampled = sampled_distance(pair.first, pair.second, d);
    ASSERT_GE(sampled, d.value - 1e-9) << "a sampled pair is closer than the analytic distance";
    ASSERT_LE(sampled, d.value + 2.0 * kFineSpacing) << "no sampled pair is as close as the analytic";
    ++checked;
  }
}

// ---------------------------------------------------------------------------------------------
// Instance generators per pair (A moving, B fixed) and their near-kink filters.

auto point_plane(std::mt19937& rng) {
  return std::pair{random_point(rng, Vec3::Zero(), 0.5), random_plane(rng)};
}
auto sphere_plane(std::mt19937& rng) { return std::pair{random_sphere(rng), random_plane(rng)}; }
// B is placed near A so that about a third of the pairs overlap.
auto sphere_sphere(std::mt19937& rng) {
  const Sphere a = random_sphere(rng);
  Sphere b = random_sphere(rng);
  b.center = a.center + random_in_cube(rng, 0.35);
  return std::pair{a, b};
}
auto capsule_capsule(std::mt19937& rng) {
  const Capsule a = random_capsule(rng);
  Capsule b = random_capsule(rng);
  const Vec3 shift = reference_point(a) + random_in_cube(rng, 0.25) - reference_point(b);
  b.a += shift;
  b.b += shift;
  return std::pair{a, b};
}
auto capsule_sphere(std::mt19937& rng) { return std::pair{random_capsule(rng), random_sphere(rng)}; }
auto sphere_capsule(std::mt19937& rng) { return std::pair{random_sphere(rng), random_capsule(rng)}; }
auto capsule_plane(std::mt19937& rng) { return std::pair{random_capsule(rng), random_plane(rng)}; }
auto sphere_box(std::mt19937& rng) {
  const Box box = random_box(rng);
  Sphere sphere{.center = box.T_frame_box.translation() + random_in_cube(rng, 0.5),
                .radius = uniform(rng, 0.01, 0.2)};
  return std::pair{sphere, box};
}
auto point_cylinder(std::mt19937& rng) {
  // In cylindrical coordinates, so that inside, beside, beyond the caps and beyond the rims all occur.
  const Cylinder cylinder = random_cylinder(rng);
  const double along = uniform(rng, -0.4 * cylinder.height - 0.05, 1.4 * cylinder.height + 0.05);
  const double across = uniform(rng, 0.0, 1.6 * cylinder.radius + 0.05);
  const Vec3 radial = cylinder.axis.cross(random_unit(rng)).normalized();
  return std::pair{Point{.position = cylinder.base + along * cylinder.axis + across * radial},
                   cylinder};
}

const auto evaluate_distance = [](const auto& a, const auto& b) { return distance(a, b); };
const auto evaluate_radial = [](const Point& a, const Cylinder& b) { return radial_distance(a, b); };
const auto evaluate_axial = [](const Point& a, const Cylinder& b) { return axial_coordinate(a, b); };
const auto never_near_kink = [](const auto&, const auto&, const Distance&) { return false; };

// The distance is not differentiable where the closest-point structure changes non-smoothly: cores
// touching, (near-)parallel segments, the medial surfaces inside a box or cylinder, the boundary.
constexpr double kKinkMargin = 1e-3;  // m or rad; kStep is 1000 times smaller

double sine_of_angle(const Vec3& u, const Vec3& v) { return u.cross(v).norm() / (u.norm() * v.norm()); }

bool box_near_kink(const Sphere& a, const Box& b) {
  const Vec3 local = b.T_frame_box.inverse() * a.center;
  const double sdf = signed_distance_to(b, a.center);
  if (std::abs(sdf) < kKinkMargin) return true;
  if (sdf > 0.0) return false;
  Vec3 gap = b.half_extents - local.cwiseAbs();
  std::sort(gap.data(), gap.data() + 3);
  return gap[1] - gap[0] < kKinkMargin || local.cwiseAbs().minCoeff() < kKinkMargin;
}

bool cylinder_near_kink(const Point& a, const Cylinder& b) {
  const double along = b.axis.dot(a.position - b.base);
  const double across = (a.position - b.base - along * b.axis).norm();
  const double sdf = signed_distance_to(b, a.position);
  if (std::abs(sdf) < kKinkMargin || across < kKinkMargin) return true;
  if (sdf > 0.0) return false;
  const double beyond_side = across - b.radius;
  const double beyond_cap = std::abs(along - 0.5 * b.height) - 0.5 * b.height;
  return std::abs(beyond_side - beyond_cap) < kKinkMargin ||
         std::abs(along - 0.5 * b.height) < kKinkMargin;
}

// ---------------------------------------------------------------------------------------------
// (1) Gradients against finite differences.

TEST(DistanceGradient, PointPlane) {
  expect_gradients_match_finite_differences(11, point_plane, evaluate_distance, never_near_kink);
}

TEST(DistanceGradient, SpherePlane) {
  expect_gradients_match_finite_differences(12, sphere_plane, evaluate_distance, never_near_kink);
}

TEST(DistanceGradient, SphereSphere) {
  expect_gradients_match_finite_differences(
      13, sphere_sphere, evaluate_distance, [](const Sphere& a, const Sphere& b, const Distance&) {
        return (a.center - b.center).norm() < kKinkMargin;
      });
}

TEST(DistanceGradient, CapsuleCapsule) {
  expect_gradients_match_finite_differences(
      14, capsule_capsule, evaluate_distance,
      [](const Capsule& a, const Capsule& b, const Distance& d) {
        return d.value + a.radius + b.radius < kKinkMargin ||
               sine_of_angle(a.b - a.a, b.b - b.a) < 0.05;
      });
}

TEST(DistanceGradient, CapsuleSphere) {
  expect_gradients_match_finite_differences(
      15, capsule_sphere, evaluate_distance,
      [](const Capsule& a, const Sphere& b, const Distance& d) {
        return d.value + a.radius + b.radius < kKinkMargin;
      });
}

TEST(DistanceGradient, SphereCapsule) {
  expect_gradients_match_finite_differences(
      18, sphere_capsule, evaluate_distance,
      [](const Sphere& a, const Capsule& b, const Distance& d) { return d.value + a.radius + b.radius < kKinkMargin; });
}

TEST(DistanceGradient, CapsulePlane) {
  expect_gradients_match_finite_differences(
      16, capsule_plane, evaluate_distance, [](const Capsule& a, const Plane& b, const Distance&) {
        return std::abs(b.signed_distance(a.a) - b.signed_distance(a.b)) < kKinkMargin;
      });
}

TEST(DistanceGradient, SphereBox) {
  expect_gradients_match_finite_differences(
      17, sphere_box, evaluate_distance,
      [](const Sphere& a, const Box& b, const Distance&) { return box_near_kink(a, b); });
}

TEST(DistanceGradient, PointCylinder) {
  expect_gradients_match_finite_differences(
      18, point_cylinder, evaluate_distance,
      [](const Point& a, const Cylinder& b, const Distance&) { return cylinder_near_kink(a, b); });
}

TEST(DistanceGradient, RadialDistance) {
  expect_gradients_match_finite_differences(
      19, point_cylinder, evaluate_radial, [](const Point&, const Cylinder& b, const Distance& d) {
        return d.value + b.radius < kKinkMargin;
      });
}

TEST(DistanceGradient, AxialCoordinate) {
  expect_gradients_match_finite_differences(20, point_cylinder, evaluate_axial, never_near_kink);
}

// ---------------------------------------------------------------------------------------------
// (2) Values against dense sampling and against the support oracle.

TEST(DistanceSampling, SphereSphere) {
  expect_matches_dense_sampling(21, sphere_sphere, evaluate_distance);
}
TEST(DistanceSampling, CapsuleCapsule) {
  expect_matches_dense_sampling(22, capsule_capsule, evaluate_distance);
}
TEST(DistanceSampling, CapsuleSphere) {
  expect_matches_dense_sampling(23, capsule_sphere, evaluate_distance);
}
TEST(DistanceSampling, SphereCapsule) {
  expect_matches_dense_sampling(29, sphere_capsule, evaluate_distance);
}
TEST(DistanceSampling, SphereBox) { expect_matches_dense_sampling(24, sphere_box, evaluate_distance); }
TEST(DistanceSampling, PointCylinderOutside) {
  expect_matches_dense_sampling(25, point_cylinder, evaluate_distance);
}

// Planes are half-spaces: A's samples against the exact plane distance, separated or overlapping.
template <class Generate>
void expect_plane_matches_sampling(std::uint32_t pair_seed, const Generate& generate) {
  for (int instance = 0; instance < kSamplingInstances; ++instance) {
    const std::uint32_t seed = instance_seed(pair_seed, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto pair = generate(rng);
    const Distance d = distance(pair.first, pair.second);
    Samples samples;
    append_samples(pair.first, kFineSpacing, samples);
    double sampled = std::numeric_limits<double>::infinity();
    for (const Vec3& x : samples) sampled = std::min(sampled, pair.second.signed_distance(x));
    ASSERT_GE(sampled, d.value - 1e-9);
    ASSERT_LE(sampled, d.value + kFineSpacing);
  }
}

TEST(DistanceSampling, PointPlane) { expect_plane_matches_sampling(26, point_plane); }
TEST(DistanceSampling, SpherePlane) { expect_plane_matches_sampling(27, sphere_plane); }
TEST(DistanceSampling, CapsulePlane) { expect_plane_matches_sampling(28, capsule_plane); }

// A point inside the solid cylinder: minus the distance to the sampled boundary.
TEST(DistanceSampling, PointCylinderInside) {
  int checked = 0;
  for (int instance = 0; checked < kSamplingInstances; ++instance) {
    const std::uint32_t seed = instance_seed(29, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto [point, cylinder] = point_cylinder(rng);
    const Distance d = distance(point, cylinder);
    if (d.value >= 0.0) continue;
    Samples boundary;
    append_samples(cylinder, kFineSpacing, boundary);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& y : boundary) nearest = std::min(nearest, (y - point.position).norm());
    ASSERT_LE(-nearest, d.value + 1e-9) << "a boundary sample is nearer than the depth";
    ASSERT_GE(-nearest, d.value - kFineSpacing);
    ++checked;
  }
}

// The grasp shell: the sampled lateral surface of a long stretch of the infinite cylinder.
TEST(DistanceSampling, RadialDistance) {
  for (int instance = 0; instance < kSamplingInstances; ++instance) {
    const std::uint32_t seed = instance_seed(30, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto [point, cylinder] = point_cylinder(rng);
    const Distance d = radial_distance(point, cylinder);
    // Surface points more than 0.4 m further along the axis are further than any tested point.
    const double along = cylinder.axis.dot(point.position - cylinder.base);
    Samples shell;
    append_tube(cylinder.base + (along - 0.4) * cylinder.axis, cylinder.axis, cylinder.radius, 0.8,
                kFineSpacing, shell);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& y : shell) nearest = std::min(nearest, (y - point.position).norm());
    const bool inside = (point.position - cylinder.base - along * cylinder.axis).norm() < cylinder.radius;
    const double sampled = inside ? -nearest : nearest;
    ASSERT_NEAR(sampled, d.value, kFineSpacing);
    ASSERT_GE(nearest, std::abs(d.value) - 1e-9);
  }
}

// The axial coordinate: the signed distance to the sampled base plane.
TEST(DistanceSampling, AxialCoordinate) {
  for (int instance = 0; instance < kSamplingInstances; ++instance) {
    const std::uint32_t seed = instance_seed(31, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto [point, cylinder] = point_cylinder(rng);
    const Distance d = axial_coordinate(point, cylinder);
    const Vec3 e1 = cylinder.axis.unitOrthogonal();
    const Vec3 e2 = cylinder.axis.cross(e1);
    double nearest = std::numeric_limits<double>::infinity();
    for (double x = -1.2; x <= 1.2; x += 0.01) {
      for (double y = -1.2; y <= 1.2; y += 0.01) {
        nearest = std::min(nearest, (cylinder.base + x * e1 + y * e2 - point.position).norm());
      }
    }
    const bool above = cylinder.axis.dot(point.position - cylinder.base) > 0.0;
    ASSERT_NEAR(above ? nearest : -nearest, d.value, 0.01);
    ASSERT_GE(nearest, std::abs(d.value) - 1e-9);
  }
}

TEST(DistanceSupportOracle, SphereSphere) {
  expect_certified_on_random_instances(41, sphere_sphere, evaluate_distance);
}
TEST(DistanceSupportOracle, CapsuleCapsule) {
  expect_certified_on_random_instances(42, capsule_capsule, evaluate_distance);
}
TEST(DistanceSupportOracle, CapsuleSphere) {
  expect_certified_on_random_instances(43, capsule_sphere, evaluate_distance);
}
TEST(DistanceSupportOracle, SphereCapsule) {
  expect_certified_on_random_instances(49, sphere_capsule, evaluate_distance);
}
TEST(DistanceSupportOracle, SphereBox) {
  expect_certified_on_random_instances(44, sphere_box, evaluate_distance);
}
TEST(DistanceSupportOracle, PointCylinder) {
  expect_certified_on_random_instances(45, point_cylinder, evaluate_distance);
}

// Half-spaces: the witness and support identities (the oracle is the identity itself).
TEST(DistanceSupportOracle, PlanePairsCertified) {
  for (int instance = 0; instance < kOracleInstances; ++instance) {
    const std::uint32_t seed = instance_seed(46, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const Plane plane = random_plane(rng);
    const Point point = random_point(rng, Vec3::Zero(), 0.5);
    const Sphere sphere = random_sphere(rng);
    const Capsule capsule = random_capsule(rng);
    auto check = [&](const auto& a, const Distance& d) {
      expect_well_formed(d);
      EXPECT_NEAR(signed_distance_to(a, d.point_a), 0.0, 1e-9);
      EXPECT_NEAR(plane.signed_distance(d.point_b), 0.0, 1e-9);
      EXPECT_NEAR(d.value, gap_along(a, plane, plane.normal), 1e-9);
      EXPECT_LE((d.normal - plane.normal).norm(), kExact);
    };
    check(point, distance(point, plane));
    check(sphere, distance(sphere, plane));
    check(capsule, distance(capsule, plane));
    if (::testing::Test::HasFailure()) return;
  }
}

// Radial distance and axial coordinate: witness identities.
TEST(DistanceSupportOracle, CylinderCoordinatesCertified) {
  for (int instance = 0; instance < kOracleInstances; ++instance) {
    const std::uint32_t seed = instance_seed(47, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto [point, cylinder] = point_cylinder(rng);
    const Distance radial = radial_distance(point, cylinder);
    expect_well_formed(radial);
    EXPECT_NEAR(radial.normal.dot(cylinder.axis), 0.0, kExact);
    Cylinder infinite = cylinder;
    infinite.base -= 10.0 * cylinder.axis;
    infinite.height = 20.0;
    EXPECT_NEAR(signed_distance_to(infinite, radial.point_b), 0.0, 1e-9);
    EXPECT_NEAR(signed_distance_to(infinite, point.position), radial.value, 1e-9);
    const Distance axial = axial_coordinate(point, cylinder);
    expect_well_formed(axial);
    EXPECT_LE((axial.normal - cylinder.axis).norm(), kExact);
    EXPECT_NEAR(cylinder.axis.dot(axial.point_b - cylinder.base), 0.0, 1e-12);
    if (::testing::Test::HasFailure()) return;
  }
}

// The segment routine against a ternary search of the convex function
// g(s) = min_t |P(s) - Q(t)|, on generic and on nearly and exactly parallel segments.
double segment_distance_by_ternary_search(const Vec3& p0, const Vec3& p1, const Vec3& q0,
                                          const Vec3& q1) {
  const Vec3 v = q1 - q0;
  const auto g = [&](double s) {
    const Vec3 p = p0 + s * (p1 - p0);
    const double t = v.squaredNorm() > 0.0 ? std::clamp(v.dot(p - q0) / v.squaredNorm(), 0.0, 1.0) : 0.0;
    return (p - (q0 + t * v)).norm();
  };
  double low = 0.0;
  double high = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double m1 = low + (high - low) / 3.0;
    const double m2 = high - (high - low) / 3.0;
    if (g(m1) < g(m2)) {
      high = m2;
    } else {
      low = m1;
    }
  }
  return std::min({g(0.5 * (low + high)), g(0.0), g(1.0)});
}

TEST(DistanceSegments, MatchTernarySearch) {
  for (int instance = 0; instance < 3000; ++instance) {
    const std::uint32_t seed = instance_seed(51, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const Capsule a{.a = random_in_cube(rng, 0.4), .b = random_in_cube(rng, 0.4), .radius = 0.0};
    Capsule b{.a = random_in_cube(rng, 0.4), .b = random_in_cube(rng, 0.4), .radius = 0.0};
    // A third of the pairs are within 1e-2 .. 1e-12 rad of parallel, with offsets that make the
    // projections overlap or not and the lines nearly intersect or not.
    const int kind = instance % 3;
    double angle = 1.0;
    if (kind == 1) {
      const Vec3 u = (a.b - a.a).normalized();
      angle = std::pow(10.0, uniform(rng, -12.0, -2.0));
      const Vec3 tilt = u.cross(random_unit(rng)).normalized();
      const Vec3 v = Eigen::AngleAxisd(angle, tilt) * u;
      const Vec3 offset = uniform(rng, -0.5, 0.5) * u +
                          (instance % 2 == 0 ? 0.0 : uniform(rng, 0.0, 0.1)) * random_unit(rng);
      b.a = a.a + offset;
      b.b = b.a + uniform(rng, 0.05, 0.8) * v;
    }
    const double expected = segment_distance_by_ternary_search(a.a, a.b, b.a, b.b);
    const double actual = distance(a, b).value;
    // Segments within 1e-7 rad of parallel are solved as parallel (distance error below
    // angle * length, see kParallelSineSquared); above, the rounding of the cross term a c - b^2
    // costs about 1e-16 * length / angle.
    const double tolerance = angle < 1e-6 ? 1e-7 : 1e-11 + 1e-15 / angle;
    ASSERT_NEAR(actual, expected, tolerance) << "angle " << angle;
  }
}

TEST(DistanceSegments, SymmetricInTheirArguments) {
  for (int instance = 0; instance < 1000; ++instance) {
    const std::uint32_t seed = instance_seed(52, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const auto [a, b] = capsule_capsule(rng);
    const Distance ab = distance(a, b);
    const Distance ba = distance(b, a);
    ASSERT_NEAR(ab.value, ba.value, 1e-12);
    if (ab.value + a.radius + b.radius > kKinkMargin) {
      ASSERT_LE((ab.normal + ba.normal).norm(), 1e-9);
    }
  }
}

// A zero-length capsule is a sphere: all three capsule pairs agree with the sphere versions.
TEST(DistanceSegments, ZeroLengthCapsuleIsASphere) {
  for (int instance = 0; instance < 500; ++instance) {
    const std::uint32_t seed = instance_seed(53, instance);
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const Sphere s = random_sphere(rng);
    const Sphere other = random_sphere(rng);
    const Plane plane = random_plane(rng);
    const Capsule c{.a = s.center, .b = s.center, .radius = s.radius};
    const Capsule c_other{.a = other.center, .b = other.center, .radius = other.radius};
    ASSERT_NEAR(distance(c, other).value, distance(s, other).value, kExact);
    ASSERT_NEAR(distance(c, c_other).value, distance(s, other).value, kExact);
    ASSERT_NEAR(distance(c, plane).value, distance(s, plane).value, kExact);
    ASSERT_LE((distance(c, other).gradient - distance(s, other).gradient).norm(), 1e-9);
    ASSERT_LE((distance(c, plane).gradient - distance(s, plane).gradient).norm(), 1e-9);
    // A point against a segment, either way round, is the capsule-sphere distance.
    const Capsule stick = random_capsule(rng);
    ASSERT_NEAR(distance(c, stick).value, distance(stick, s).value, kExact);
    ASSERT_NEAR(distance(stick, c).value, distance(stick, s).value, kExact);
    ASSERT_LE((distance(stick, c).gradient - distance(stick, s).gradient).norm(), 1e-9);
    ASSERT_LE(distance(c, stick).gradient.tail<3>().norm(), kExact);
  }
}

// ---------------------------------------------------------------------------------------------
// (3) Overlap: negative values with the known depth.

TEST(DistanceOverlap, KnownDepths) {
  const Plane ground{.normal = Vec3::UnitZ(), .offset = 0.0};
  EXPECT_NEAR(distance(Point{.position = {0.3, 0.2, -0.1}}, ground).value, -0.1, kExact);
  EXPECT_NEAR(distance(Sphere{.center = {0.1, 0.0, 0.03}, .radius = 0.05}, ground).value, -0.02,
              kExact);

  const Distance spheres = distance(Sphere{.center = {0.1, 0.0, 0.0}, .radius = 0.08},
                                    Sphere{.center = Vec3::Zero(), .radius = 0.07});
  EXPECT_NEAR(spheres.value, -0.05, kExact);
  EXPECT_LE((spheres.normal - Vec3::UnitX()).norm(), kExact);

  // Crossing at right angles, cores 0.02 apart along z: depth 0.05 + 0.05 - 0.02.
  const Distance crossing = distance(Capsule{.a = {-0.3, 0.0, 0.02}, .b = {0.3, 0.0, 0.02}, .radius = 0.05},
                                     Capsule{.a = {0.0, -0.3, 0.0}, .b = {0.0, 0.3, 0.0}, .radius = 0.05});
  EXPECT_NEAR(crossing.value, -0.08, kExact);
  EXPECT_LE((crossing.normal - Vec3::UnitZ()).norm(), kExact);

  const Distance capsule_ball = distance(Capsule{.a = {-0.2, 0.0, 0.0}, .b = {0.2, 0.0, 0.0}, .radius = 0.05},
                                         Sphere{.center = {0.1, -0.03, 0.0}, .radius = 0.04});
  EXPECT_NEAR(capsule_ball.value, -0.06, kExact);
  EXPECT_LE((capsule_ball.normal - Vec3::UnitY()).norm(), kExact);

  // Tilted capsule whose lower end dips 0.02 below the ground.
  const Distance capsule_ground =
      distance(Capsule{.a = {0.0, 0.0, -0.02}, .b = {0.3, 0.0, 0.2}, .radius = 0.03}, ground);
  EXPECT_NEAR(capsule_ground.value, -0.05, kExact);
  EXPECT_LE((capsule_ground.point_a - Vec3(0.0, 0.0, -0.05)).norm(), kExact);

  // Sphere centre 0.05 inside the +x face of a rotated box.
  Box box{.half_extents = {0.2, 0.3, 0.4}};
  box.T_frame_box.linear() = Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  box.T_frame_box.translation() = Vec3(0.1, -0.2, 0.3);
  const Distance in_box = distance(Sphere{.center = box.T_frame_box * Vec3(0.15, 0.1, -0.1), .radius = 0.1}, box);
  EXPECT_NEAR(in_box.value, -0.15, kExact);
  EXPECT_LE((in_box.normal - box.T_frame_box.linear().col(0)).norm(), kExact);

  const Cylinder can{.base = Vec3::Zero(), .axis = Vec3::UnitZ(), .radius = 0.1, .height = 0.5};
  const Distance near_cap = distance(Point{.position = {0.02, 0.0, 0.48}}, can);
  EXPECT_NEAR(near_cap.value, -0.02, kExact);
  EXPECT_LE((near_cap.normal - Vec3::UnitZ()).norm(), kExact);
  const Distance near_bottom = distance(Point{.position = {0.02, 0.0, 0.01}}, can);
  EXPECT_NEAR(near_bottom.value, -0.01, kExact);
  EXPECT_LE((near_bottom.normal + Vec3::UnitZ()).norm(), kExact);
  const Distance near_side = distance(Point{.position = {0.0, 0.09, 0.25}}, can);
  EXPECT_NEAR(near_side.value, -0.01, kExact);
  EXPECT_LE((near_side.normal - Vec3::UnitY()).norm(), kExact);
  const Distance beyond_rim = distance(Point{.position = {0.13, 0.0, 0.54}}, can);
  EXPECT_NEAR(beyond_rim.value, 0.05, kExact);
  EXPECT_LE((beyond_rim.normal - Vec3(0.6, 0.0, 0.8)).norm(), kExact);

  EXPECT_NEAR(radial_distance(Point{.position = {0.0, 0.03, 0.7}}, can).value, -0.07, kExact);
  EXPECT_NEAR(axial_coordinate(Point{.position = {0.5, 0.03, -0.2}}, can).value, -0.2, kExact);
}

// ---------------------------------------------------------------------------------------------
// (4) Degenerate cases: finite, unit normal, consistent gradient, the right value.

TEST(DistanceDegenerate, CoincidentSphereCentres) {
  const Sphere a{.center = {0.1, 0.2, 0.3}, .radius = 0.05};
  const Sphere b{.center = {0.1, 0.2, 0.3}, .radius = 0.07};
  const Distance d = distance(a, b);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, -0.12, kExact);
  EXPECT_LE((d.normal - Vec3::UnitZ()).norm(), kExact);
  // Along its own normal the value grows at rate 1 (a one-sided derivative of the cone |δt|).
  EXPECT_NEAR(rate_along_normal(a, d, [&](const Sphere& x) { return distance(x, b).value; }), 1.0, 1e-6);
}

TEST(DistanceDegenerate, ParallelCapsulesUseTheMiddleOfTheOverlap) {
  const Capsule a{.a = {0.0, 0.1, 0.0}, .b = {0.6, 0.1, 0.0}, .radius = 0.02};
  const Capsule b{.a = {0.4, 0.0, 0.0}, .b = {1.0, 0.0, 0.0}, .radius = 0.03};
  const Distance d = distance(a, b);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, 0.05, kExact);
  EXPECT_LE((d.normal - Vec3::UnitY()).norm(), kExact);
  EXPECT_NEAR(d.point_a.x(), 0.5, kExact);  // overlap x in [0.4, 0.6]
  // The witness is non-unique, yet central differences are defined (the mean of the one-sided
  // derivatives) and the middle witness reproduces them in all six directions.
  const Vector6 numeric =
      central_difference_gradient(a, [&](const Capsule& x) { return distance(x, b).value; });
  EXPECT_LE((numeric - d.gradient).cwiseAbs().maxCoeff(), kGradientTolerance)
      << numeric.transpose() << "\n" << d.gradient.transpose();
  // A tiny tilt changes the value continuously.
  Capsule tilted = a;
  tilted.b.y() += 1e-9;
  EXPECT_NEAR(distance(tilted, b).value, d.value, 2e-9);
  tilted.b.y() = a.b.y() + 1e-6;
  EXPECT_NEAR(distance(tilted, b).value, d.value, 2e-6);
}

TEST(DistanceDegenerate, ParallelCapsulesWithoutOverlap) {
  const Capsule a{.a = {0.0, 0.1, 0.0}, .b = {0.3, 0.1, 0.0}, .radius = 0.02};
  const Capsule b{.a = {0.7, 0.0, 0.0}, .b = {0.4, 0.0, 0.0}, .radius = 0.03};
  const Distance d = distance(a, b);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, std::hypot(0.1, 0.1) - 0.05, kExact);
  EXPECT_LE((d.point_a - (Vec3(0.3, 0.1, 0.0) - 0.02 * Vec3(-1.0, 1.0, 0.0).normalized())).norm(), kExact);
  const Vector6 numeric =
      central_difference_gradient(a, [&](const Capsule& x) { return distance(x, b).value; });
  EXPECT_LE((numeric - d.gradient).cwiseAbs().maxCoeff(), kGradientTolerance);
}

TEST(DistanceDegenerate, CollinearOverlappingCapsules) {
  const Capsule a{.a = {0.0, 0.0, 0.0}, .b = {0.0, 0.0, 0.5}, .radius = 0.02};
  const Capsule b{.a = {0.0, 0.0, 0.3}, .b = {0.0, 0.0, 0.9}, .radius = 0.03};
  const Distance d = distance(a, b);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, -0.05, kExact);
  EXPECT_NEAR(d.normal.z(), 0.0, kExact);  // out sideways, the shallowest way
  int misses = 0;
  expect_certified(a, b, d, misses);
  EXPECT_EQ(misses, 0);
  EXPECT_NEAR(rate_along_normal(a, d, [&](const Capsule& x) { return distance(x, b).value; }), 1.0, 1e-6);
}

TEST(DistanceDegenerate, CrossingCapsules) {
  const Capsule a{.a = {-0.3, 0.0, 0.0}, .b = {0.3, 0.0, 0.0}, .radius = 0.02};
  const Capsule b{.a = {0.1, -0.3, 0.0}, .b = {0.1, 0.3, 0.0}, .radius = 0.03};
  const Distance d = distance(a, b);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, -0.05, kExact);
  EXPECT_NEAR(std::abs(d.normal.z()), 1.0, kExact);
  int misses = 0;
  expect_certified(a, b, d, misses);
  EXPECT_EQ(misses, 0);
  EXPECT_NEAR(rate_along_normal(a, d, [&](const Capsule& x) { return distance(x, b).value; }), 1.0, 1e-6);
}

TEST(DistanceDegenerate, ZeroLengthCapsules) {
  const Capsule dot{.a = {0.1, 0.2, 0.3}, .b = {0.1, 0.2, 0.3}, .radius = 0.02};
  const Capsule stick{.a = {0.1, -0.3, 0.3}, .b = {0.1, 0.7, 0.3}, .radius = 0.03};
  const Capsule other_dot{.a = {0.1, 0.2, 0.3}, .b = {0.1, 0.2, 0.3}, .radius = 0.01};
  const Capsule far_dot{.a = {0.4, 0.6, 0.3}, .b = {0.4, 0.6, 0.3}, .radius = 0.01};

  // A point on the other segment: out perpendicular to it.
  const Distance on_stick = distance(dot, stick);
  expect_well_formed(on_stick);
  EXPECT_NEAR(on_stick.value, -0.05, kExact);
  EXPECT_NEAR(on_stick.normal.y(), 0.0, kExact);
  EXPECT_LE(on_stick.gradient.tail<3>().norm(), kExact);  // rotating a point about itself
  // The segment on the point (A is the segment).
  const Distance stick_on_dot = distance(stick, dot);
  expect_well_formed(stick_on_dot);
  EXPECT_NEAR(stick_on_dot.value, -0.05, kExact);
  EXPECT_NEAR(stick_on_dot.normal.y(), 0.0, kExact);
  // Two coincident points: +z, like coincident spheres.
  const Distance dots = distance(dot, other_dot);
  expect_well_formed(dots);
  EXPECT_NEAR(dots.value, -0.03, kExact);
  EXPECT_LE((dots.normal - Vec3::UnitZ()).norm(), kExact);
  // Two separated points.
  const Distance apart = distance(dot, far_dot);
  expect_well_formed(apart);
  EXPECT_NEAR(apart.value, 0.5 - 0.03, kExact);
  const Vector6 numeric =
      central_difference_gradient(dot, [&](const Capsule& x) { return distance(x, far_dot).value; });
  EXPECT_LE((numeric - apart.gradient).cwiseAbs().maxCoeff(), kGradientTolerance);
  // Against a sphere and a plane.
  const Distance dot_ball = distance(dot, Sphere{.center = dot.a, .radius = 0.05});
  expect_well_formed(dot_ball);
  EXPECT_NEAR(dot_ball.value, -0.07, kExact);
  const Distance dot_ground = distance(dot, Plane{.normal = Vec3::UnitZ(), .offset = 0.0});
  expect_well_formed(dot_ground);
  EXPECT_NEAR(dot_ground.value, 0.28, kExact);
}

TEST(DistanceDegenerate, SphereCentreOnCapsuleSegment) {
  const Capsule a{.a = {0.0, 0.0, 0.0}, .b = {0.0, 0.4, 0.0}, .radius = 0.02};
  const Sphere b{.center = {0.0, 0.1, 0.0}, .radius = 0.05};
  const Distance d = distance(a, b);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, -0.07, kExact);
  EXPECT_NEAR(d.normal.y(), 0.0, kExact);
  int misses = 0;
  expect_certified(a, b, d, misses);
  EXPECT_EQ(misses, 0);
  EXPECT_NEAR(rate_along_normal(a, d, [&](const Capsule& x) { return distance(x, b).value; }), 1.0, 1e-6);
}

TEST(DistanceDegenerate, CapsuleParallelToPlaneUsesTheMidpoint) {
  const Plane ground{.normal = Vec3::UnitZ(), .offset = 0.0};
  const Capsule a{.a = {-0.2, 0.1, 0.1}, .b = {0.4, 0.1, 0.1}, .radius = 0.03};
  const Distance d = distance(a, ground);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, 0.07, kExact);
  EXPECT_LE((d.point_a - Vec3(0.1, 0.1, 0.07)).norm(), kExact);
  EXPECT_LE(d.gradient.tail<3>().norm(), kExact);
  // Tilting either way lowers the value (a concave kink); the central difference is zero.
  const Vector6 numeric =
      central_difference_gradient(a, [&](const Capsule& x) { return distance(x, ground).value; });
  EXPECT_LE((numeric - d.gradient).cwiseAbs().maxCoeff(), kGradientTolerance);
}

TEST(DistanceDegenerate, SphereAtBoxCentre) {
  Box box{.half_extents = {0.3, 0.1, 0.2}};
  box.T_frame_box.linear() = Eigen::AngleAxisd(1.1, Vec3(0.0, 1.0, 1.0).normalized()).toRotationMatrix();
  box.T_frame_box.translation() = Vec3(0.5, 0.0, 0.2);
  const Sphere a{.center = box.T_frame_box.translation(), .radius = 0.05};
  const Distance d = distance(a, box);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, -0.15, kExact);  // out through the nearest face (half extent 0.1)
  EXPECT_LE((d.normal - box.T_frame_box.linear().col(1)).norm(), kExact);
  int misses = 0;
  expect_certified(a, box, d, misses);
  EXPECT_EQ(misses, 0);
  EXPECT_NEAR(rate_along_normal(a, d, [&](const Sphere& x) { return distance(x, box).value; }), 1.0, 1e-6);

  // A cube: all faces tie, the deterministic choice is +x.
  const Box cube{.half_extents = {0.1, 0.1, 0.1}};
  const Distance in_cube = distance(Sphere{.center = Vec3::Zero(), .radius = 0.01}, cube);
  expect_well_formed(in_cube);
  EXPECT_NEAR(in_cube.value, -0.11, kExact);
  EXPECT_LE((in_cube.normal - Vec3::UnitX()).norm(), kExact);
  // On a face, an edge and a corner: zero core distance.
  for (const Vec3& on_surface : {Vec3(0.1, 0.0, 0.05), Vec3(0.1, -0.1, 0.0), Vec3(-0.1, 0.1, 0.1)}) {
    const Distance touching = distance(Sphere{.center = on_surface, .radius = 0.02}, cube);
    expect_well_formed(touching);
    EXPECT_NEAR(touching.value, -0.02, kExact);
    EXPECT_NEAR(signed_distance_to(cube, touching.point_b), 0.0, kExact);
  }
}

TEST(DistanceDegenerate, PointOnCylinderAxis) {
  const Cylinder can{.base = {0.1, 0.0, 0.0}, .axis = Vec3(1.0, 1.0, 0.0).normalized(), .radius = 0.05,
                     .height = 0.4};
  // Inside, nearer the side than the caps: out radially along a fixed perpendicular.
  const Point inside{.position = can.base + 0.2 * can.axis};
  const Distance d = distance(inside, can);
  expect_well_formed(d);
  EXPECT_NEAR(d.value, -0.05, kExact);
  EXPECT_NEAR(d.normal.dot(can.axis), 0.0, kExact);
  int misses = 0;
  expect_certified(inside, can, d, misses);
  EXPECT_EQ(misses, 0);
  EXPECT_NEAR(rate_along_normal(inside, d, [&](const Point& x) { return distance(x, can).value; }), 1.0, 1e-6);
  // Beyond the top cap on the axis.
  const Distance above = distance(Point{.position = can.base + 0.5 * can.axis}, can);
  expect_well_formed(above);
  EXPECT_NEAR(above.value, 0.1, kExact);
  EXPECT_LE((above.normal - can.axis).norm(), kExact);
  // Radial distance on the axis: the same fixed perpendicular.
  const Distance radial = radial_distance(inside, can);
  expect_well_formed(radial);
  EXPECT_NEAR(radial.value, -0.05, kExact);
  EXPECT_LE((radial.normal - d.normal).norm(), kExact);
  EXPECT_NEAR(rate_along_normal(inside, radial, [&](const Point& x) { return radial_distance(x, can).value; }), 1.0, 1e-6);
}

TEST(DistanceDegenerate, CylinderTiesAndFlatCylinders) {
  // Centre of a cylinder whose half height equals its radius: side and caps tie, the cap wins.
  const Cylinder can{.base = Vec3::Zero(), .axis = Vec3::UnitZ(), .radius = 0.1, .height = 0.2};
  const Distance centre = distance(Point{.position = {0.0, 0.0, 0.1}}, can);
  expect_well_formed(centre);
  EXPECT_NEAR(centre.value, -0.1, kExact);
  EXPECT_LE((centre.normal - Vec3::UnitZ()).norm(), kExact);
  // A disc (zero height) and a needle (zero radius).
  const Cylinder disc{.base = Vec3::Zero(), .axis = Vec3::UnitZ(), .radius = 0.1, .height = 0.0};
  for (const Vec3& p : {Vec3(0.0, 0.0, 0.0), Vec3(0.05, 0.0, -0.02), Vec3(0.2, 0.0, 0.0)}) {
    const Distance d = distance(Point{.position = p}, disc);
    expect_well_formed(d);
    EXPECT_NEAR(d.value, signed_distance_to(disc, p), kExact);
  }
  const Cylinder needle{.base = Vec3::Zero(), .axis = Vec3::UnitZ(), .radius = 0.0, .height = 0.3};
  for (const Vec3& p : {Vec3(0.0, 0.0, 0.1), Vec3(0.05, 0.0, 0.1), Vec3(0.0, 0.0, 0.4)}) {
    const Distance d = distance(Point{.position = p}, needle);
    expect_well_formed(d);
    EXPECT_NEAR(d.value, signed_distance_to(needle, p), kExact);
  }
}

// ---------------------------------------------------------------------------------------------
// Allocation budget: the distance functions run on every control tick.

TEST(DistanceBudget, NoHeapAllocation) {
  std::mt19937 rng(61);
  const auto capsules = capsule_capsule(rng);
  const auto capsule_ball = capsule_sphere(rng);
  const auto capsule_ground = capsule_plane(rng);
  const auto ball_box = sphere_box(rng);
  const auto point_can = point_cylinder(rng);
  const auto balls = sphere_sphere(rng);
  const auto ball_ground = sphere_plane(rng);
  const auto point_ground = point_plane(rng);
  double sum = 0.0;
  const long before = g_heap_allocations.load();
  for (int i = 0; i < 100; ++i) {
    sum += distance(capsules.first, capsules.second).value;
    sum += distance(capsule_ball.first, capsule_ball.second).value;
    sum += distance(capsule_ground.first, capsule_ground.second).value;
    sum += distance(ball_box.first, ball_box.second).value;
    sum += distance(point_can.first, point_can.second).value;
    sum += radial_distance(point_can.first, point_can.second).value;
    sum += axial_coordinate(point_can.first, point_can.second).value;
    sum += distance(balls.first, balls.second).value;
    sum += distance(ball_ground.first, ball_ground.second).value;
    sum += distance(point_ground.first, point_ground.second).value;
  }
  const long after = g_heap_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(DistanceReferencePoint, IsTheDocumentedPoint) {
  EXPECT_EQ(reference_point(Point{.position = {1.0, 2.0, 3.0}}), Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(reference_point(Sphere{.center = {1.0, 2.0, 3.0}, .radius = 0.1}), Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(reference_point(Capsule{.a = {0.0, 0.0, 0.0}, .b = {1.0, 2.0, 4.0}}), Vec3(0.5, 1.0, 2.0));
  Box box;
  box.T_frame_box.translation() = Vec3(1.0, -1.0, 0.5);
  EXPECT_EQ(reference_point(box), Vec3(1.0, -1.0, 0.5));
  EXPECT_EQ(reference_point(Cylinder{.base = {0.0, 1.0, 0.0}, .axis = Vec3::UnitX()}), Vec3(0.0, 1.0, 0.0));
}

}  // namespace
}  // namespace apple
