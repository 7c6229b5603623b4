#pragma once
// Euclidean clustering without a k-d tree.
//
// - cluster_organized: connected components over the pixel grid of an organized cloud. Two
//   candidate pixels are linked when they are at most `pixel_window` rows and columns apart and
//   their 3D distance is below `tolerance`. O(N * window^2), no allocation after the first frame.
// - cluster_voxel: exact Euclidean clustering (the transitive closure of "distance < tolerance", as
//   PCL's EuclideanClusterExtraction computes it) on any cloud, through a voxel grid of cell size
//   `tolerance`: only points in the 27 neighbouring cells can be closer than the tolerance.
// Both take the candidate points as indices into the x, y, z arrays, and return clusters with at
// least `min_points` and at most `max_points` members, ordered by their smallest index, each with
// its indices ascending.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "apple/core/fields.hpp"

namespace apple::perception {

struct ClusterConfig {
  double tolerance = 0.015;  // m, largest gap inside one cluster
  int pixel_window = 1;      // pixels, organized clustering only (1 = 8-neighbourhood)
  std::size_t min_points = 60;
  std::size_t max_points = 200000;
};

template <typename V>
void visit_fields(V& v, ClusterConfig& c) {
  v.field("tolerance", c.tolerance, "m, largest gap inside one cluster", Range{1e-4, 1.0});
  v.field("pixel_window", c.pixel_window, "pixels, organized clustering only (1 = 8-neighbourhood)", Range{1, 10});
  v.field("min_points", c.min_points, "points, smallest cluster kept", Range{1, 1e9});
  v.field("max_points", c.max_points, "points, largest cluster kept", Range{1, 1e9});
  v.check(c.min_points <= c.max_points, "min_points <= max_points");
}

/// Clusters in compressed rows: cluster k holds indices[offsets[k] .. offsets[k + 1]).
struct Clusters {
  std::vector<std::uint32_t> indices;
  std::vector<std::uint32_t> offsets{0};

  [[nodiscard]] std::size_t size() const { return offsets.size() - 1; }
  [[nodiscard]] std::span<const std::uint32_t> cluster(std::size_t k) const {
    return {indices.data() + offsets[k], indices.data() + offsets[k + 1]};
  }
  void clear() {
    indices.clear();
    offsets.assign(1, 0);
  }
};

/// Scratch memory of the clustering functions; reuse it across frames.
struct ClusterWorkspace {
  std::vector<std::int32_t> slot_of_pixel;  // (width * height), -1 where not a candidate
  std::vector<std::uint32_t> parent;        // union-find over candidate slots
  std::vector<std::uint32_t> root_cluster;
  std::vector<std::uint32_t> counts;
  std::vector<std::uint64_t> keys;          // voxel keys
  std::vector<std::uint32_t> order;
};

/// `x`, `y`, `z`: (width * height) row-major coordinates of an organized cloud; `candidates`:
/// ascending pixel indices to cluster (all finite). Writes `out`.
void cluster_organized(std::span<const float> x, std::span<const float> y, std::span<const float> z,
                       std::uint32_t width, std::uint32_t height,
                       std::span<const std::uint32_t> candidates, const ClusterConfig& config,
                       ClusterWorkspace& workspace, Clusters& out);

/// `candidates`: ascending indices into x, y, z (all finite). `config.pixel_window` is unused.
void cluster_voxel(std::span<const float> x, std::span<const float> y, std::span<const float> z,
                   std::span<const std::uint32_t> candidates, const ClusterConfig& config,
                   ClusterWorkspace& workspace, Clusters& out);

}  // namespace apple::perception
