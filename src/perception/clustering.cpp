#include "apple/perception/clustering.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

namespace apple::perception {
namespace {

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a == b) return;
  // The smaller slot becomes the root, so roots are the smallest member of their set.
  if (a < b) {
    parent[b] = a;
  } else {
    parent[a] = b;
  }
}

// Turns the union-find forest over candidate slots into size-filtered clusters in `out`.
void collect(std::span<const std::uint32_t> candidates, const ClusterConfig& config,
             ClusterWorkspace& ws, Clusters& out) {
  const std::size_t n = candidates.size();
  out.clear();
  ws.counts.assign(n, 0);
  for (std::uint32_t s = 0; s < n; ++s) ++ws.counts[find_root(ws.parent, s)];
  // Roots in ascending slot order are the clusters ordered by smallest member (slots ascend with
  // candidate indices).
  constexpr auto kNone = std::numeric_limits<std::uint32_t>::max();
  ws.root_cluster.assign(n, kNone);
  std::uint32_t total = 0;
  for (std::uint32_t s = 0; s < n; ++s) {
    if (ws.parent[s] != s) continue;
    const std::size_t count = ws.counts[s];
    if (count < config.min_points || count > config.max_points) continue;
    ws.root_cluster[s] = static_cast<std::uint32_t>(out.size());
    total += static_cast<std::uint32_t>(count);
    out.offsets.push_back(total);
  }
  out.indices.resize(total);
  // Fill positions: counts reused as write cursors per cluster.
  std::vector<std::uint32_t>& cursor = ws.counts;
  const std::size_t clusters = out.size();
  cursor.assign(clusters, 0);
  for (std::size_t k = 0; k < clusters; ++k) cursor[k] = out.offsets[k];
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t k = ws.root_cluster[ws.parent[s]];  // parent is the root after collect's finds
    if (k == kNone) continue;
    out.indices[cursor[k]++] = candidates[s];
  }
}

}  // namespace

void cluster_organized(std::span<const float> x, std::span<const float> y, std::span<const float> z,
                       std::uint32_t width, std::uint32_t height,
                       std::span<const std::uint32_t> candidates, const ClusterConfig& config,
                       ClusterWorkspace& ws, Clusters& out) {
  const std::size_t pixels = std::size_t{width} * height;
  assert(x.size() == pixels && y.size() == pixels && z.size() == pixels);
  if (ws.slot_of_pixel.size() != pixels) ws.slot_of_pixel.assign(pixels, -1);
  const std::size_t n = candidates.size();
  ws.parent.resize(n);
  std::iota(ws.parent.begin(), ws.parent.end(), 0u);
  for (std::uint32_t s = 0; s < n; ++s) ws.slot_of_pixel[candidates[s]] = static_cast<std::int32_t>(s);

  const float tol2 = static_cast<float>(config.tolerance * config.tolerance);
  const int w = std::max(1, config.pixel_window);
  const auto W = static_cast<int>(width);
  const auto H = static_cast<int>(height);
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t p = candidates[s];
    const int row = static_cast<int>(p / width);
    const int col = static_cast<int>(p % width);
    const float px = x[p], py = y[p], pz = z[p];
    // Forward half of the window: the rest of this row, then the next w rows.
    for (int dr = 0; dr <= w; ++dr) {
      const int r = row + dr;
      if (r >= H) break;
      const int c_begin = dr == 0 ? col + 1 : std::max(0, col - w);
      const int c_end = std::min(W - 1, col + w);
      for (int c = c_begin; c <= c_end; ++c) {
        const std::size_t q = static_cast<std::size_t>(r) * width + static_cast<std::size_t>(c);
        const std::int32_t t = ws.slot_of_pixel[q];
        if (t < 0) continue;
        const float dx = x[q] - px, dy = y[q] - py, dz = z[q] - pz;
        if (dx * dx + dy * dy + dz * dz < tol2) unite(ws.parent, s, static_cast<std::uint32_t>(t));
      }
    }
  }
  for (std::uint32_t s = 0; s < n; ++s) ws.slot_of_pixel[candidates[s]] = -1;
  for (std::uint32_t s = 0; s < n; ++s) find_root(ws.parent, s);
  for (std::uint32_t s = 0; s < n; ++s) ws.parent[s] = find_root(ws.parent, s);
  collect(candidates, config, ws, out);
}

void cluster_voxel(std::span<const float> x, std::span<const float> y, std::span<const float> z,
                   std::span<const std::uint32_t> candidates, const ClusterConfig& config,
                   ClusterWorkspace& ws, Clusters& out) {
  const std::size_t n = candidates.size();
  ws.parent.resize(n);
  std::iota(ws.parent.begin(), ws.parent.end(), 0u);
  const double inv = 1.0 / config.tolerance;
  // 21 bits per axis around an offset: cells of 1.5 cm cover +-15 km.
  constexpr std::int64_t kOffset = std::int64_t{1} << 20;
  auto cell = [inv](float v) { return static_cast<std::int64_t>(std::floor(v * inv)) + kOffset; };
  auto key_of = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return (static_cast<std::uint64_t>(i) << 42) | (static_cast<std::uint64_t>(j) << 21) |
           static_cast<std::uint64_t>(k);
  };
  ws.keys.resize(n);
  ws.order.resize(n);
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t p = candidates[s];
    ws.keys[s] = key_of(cell(x[p]), cell(y[p]), cell(z[p]));
  }
  std::iota(ws.order.begin(), ws.order.end(), 0u);
  std::sort(ws.order.begin(), ws.order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return ws.keys[a] < ws.keys[b]; });
  auto key_at = [&](std::size_t i) { return ws.keys[ws.order[i]]; };
  auto range_of = [&](std::uint64_t key) {
    std::size_t lo = 0, hi = n;
    while (lo < hi) {  // lower bound
      const std::size_t mid = (lo + hi) / 2;
      if (key_at(mid) < key) lo = mid + 1; else hi = mid;
    }
    std::size_t end = lo;
    while (end < n && key_at(end) == key) ++end;
    return std::pair{lo, end};
  };
  const float tol2 = static_cast<float>(config.tolerance * config.tolerance);
  std::size_t begin = 0;
  while (begin < n) {
    const std::uint64_t key = key_at(begin);
    std::size_t end = begin;
    while (end < n && key_at(end) == key) ++end;
    const auto i = static_cast<std::int64_t>(key >> 42);
    const auto j = static_cast<std::int64_t>((key >> 21) & ((1u << 21) - 1));
    const auto k = static_cast<std::int64_t>(key & ((1u << 21) - 1));
    // Each unordered pair of neighbouring cells once: this cell with itself and with the 13
    // neighbours whose key is larger.
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        for (int dk = -1; dk <= 1; ++dk) {
          const std::uint64_t other = key_of(i + di, j + dj, k + dk);
          if (other < key) continue;
          const auto [obegin, oend] = other == key ? std::pair{begin, end} : range_of(other);
          for (std::size_t a = begin; a < end; ++a) {
            const std::uint32_t sa = ws.order[a];
            const std::uint32_t pa = candidates[sa];
            for (std::size_t b = other == key ? a + 1 : obegin; b < oend; ++b) {
              const std::uint32_t sb = ws.order[b];
              const std::uint32_t pb = candidates[sb];
              const float dx = x[pa] - x[pb], dy = y[pa] - y[pb], dz = z[pa] - z[pb];
              if (dx * dx + dy * dy + dz * dz < tol2) unite(ws.parent, sa, sb);
            }
          }
        }
      }
    }
    begin = end;
  }
  for (std::uint32_t s = 0; s < n; ++s) ws.parent[s] = find_root(ws.parent, s);
  collect(candidates, config, ws, out);
}

}  // namespace apple::perception
