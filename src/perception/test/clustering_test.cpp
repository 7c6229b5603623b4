#include "apple/perception/clustering.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace apple::perception {
namespace {

struct Grid {
  std::uint32_t width, height;
  std::vector<float> x, y, z;
  std::vector<std::uint32_t> candidates;
};

// Blobs of points on a small pixel grid, some pixels missing, depths that jump between blobs.
Grid random_grid(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Grid g{.width = 24, .height = 18, .x = {}, .y = {}, .z = {}, .candidates = {}};
  const std::size_t n = std::size_t{g.width} * g.height;
  g.x.assign(n, std::numeric_limits<float>::quiet_NaN());
  g.y = g.x;
  g.z = g.x;
  const float spacing = 0.004f + 0.01f * u(rng);
  for (std::uint32_t r = 0; r < g.height; ++r) {
    for (std::uint32_t c = 0; c < g.width; ++c) {
      if (u(rng) < 0.3f) continue;
      const std::size_t i = std::size_t{r} * g.width + c;
      const float depth = 1.0f + 0.05f * static_cast<float>((r / 6 + c / 8) % 3) + 0.01f * u(rng);
      g.x[i] = spacing * static_cast<float>(c);
      g.y[i] = spacing * static_cast<float>(r);
      g.z[i] = depth;
      g.candidates.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return g;
}

// The oracle: every pair, union-find by relabelling, clusters sorted as the fast versions sort.
std::vector<std::vector<std::uint32_t>> brute_force(const Grid& g, const ClusterConfig& config, bool use_window) {
  const std::size_t n = g.candidates.size();
  std::vector<std::size_t> label(n);
  std::iota(label.begin(), label.end(), 0);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const std::uint32_t p = g.candidates[a], q = g.candidates[b];
      const int dr = static_cast<int>(p / g.width) - static_cast<int>(q / g.width);
      const int dc = static_cast<int>(p % g.width) - static_cast<int>(q % g.width);
      if (use_window && (std::abs(dr) > config.pixel_window || std::abs(dc) > config.pixel_window)) continue;
      const double dx = g.x[p] - g.x[q], dy = g.y[p] - g.y[q], dz = g.z[p] - g.z[q];
      if (dx * dx + dy * dy + dz * dz >= config.tolerance * config.tolerance) continue;
      const std::size_t from = label[b], to = label[a];
      if (from == to) continue;
      for (auto& l : label) if (l == from) l = to;
    }
  }
  std::vector<std::vector<std::uint32_t>> clusters;
  std::vector<bool> done(n, false);
  for (std::size_t a = 0; a < n; ++a) {
    if (done[a]) continue;
    std::vector<std::uint32_t> members;
    for (std::size_t b = a; b < n; ++b) {
      if (label[b] == label[a]) {
        done[b] = true;
        members.push_back(g.candidates[b]);
      }
    }
    if (members.size() >= config.min_points && members.size() <= config.max_points) clusters.push_back(members);
  }
  return clusters;
}

std::vector<std::vector<std::uint32_t>> as_lists(const Clusters& c) {
  std::vector<std::vector<std::uint32_t>> out;
  for (std::size_t k = 0; k < c.size(); ++k) out.emplace_back(c.cluster(k).begin(), c.cluster(k).end());
  return out;
}

TEST(Clustering, OrganizedMatchesBruteForceWithTheSameNeighbourhood) {
  ClusterWorkspace ws;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const Grid g = random_grid(seed);
    const ClusterConfig config{.tolerance = 0.012 + 0.001 * static_cast<double>(seed % 5),
                               .pixel_window = 1 + static_cast<int>(seed % 3), .min_points = 2, .max_points = 300};
    Clusters out;
    cluster_organized(g.x, g.y, g.z, g.width, g.height, g.candidates, config, ws, out);
    EXPECT_EQ(as_lists(out), brute_force(g, config, true));
  }
}

TEST(Clustering, VoxelMatchesBruteForceEuclidean) {
  ClusterWorkspace ws;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const Grid g = random_grid(seed);
    const ClusterConfig config{.tolerance = 0.008 + 0.002 * static_cast<double>(seed % 5), .pixel_window = 1,
                               .min_points = 1 + seed % 3, .max_points = 250};
    Clusters out;
    cluster_voxel(g.x, g.y, g.z, g.candidates, config, ws, out);
    EXPECT_EQ(as_lists(out), brute_force(g, config, false));
  }
}

TEST(Clustering, EmptyInputGivesNoClusters) {
  ClusterWorkspace ws;
  Clusters out;
  const std::vector<float> none;
  cluster_voxel(none, none, none, {}, {}, ws, out);
  EXPECT_EQ(out.size(), 0u);
  const std::vector<float> one(4, 0.0f);
  cluster_organized(one, one, one, 2, 2, {}, {}, ws, out);
  EXPECT_EQ(out.size(), 0u);
}

}  // namespace
}  // namespace apple::perception
