#pragma once
// Point clouds in structure-of-arrays storage: one std::vector per field, so the hot loops of the
// detector stream through x, y and z without touching colours or normals.
//
// One type covers both layouts, as PCD files do:
// - organized: `width` columns x `height` rows of a depth image, row-major, index = row * width + col;
//   a pixel without a measurement holds NaN in x, y and z.
// - unorganized: `height == 1`, `width` points, no neighbourhood meaning, no NaN required.
// Optional fields are either empty or exactly `size()` long; `validate()` checks that.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace apple {

struct PointCloud {
  std::uint32_t width = 0;   // columns (organized) or number of points (unorganized)
  std::uint32_t height = 1;  // rows (organized) or 1 (unorganized)
  bool organized = false;    // true for depth-image clouds, even a 1-row one

  std::vector<float> x, y, z;             // m, in the frame the cloud is expressed in
  std::vector<std::uint32_t> rgb;         // optional, 0x00RRGGBB as PCL packs it
  std::vector<float> intensity;           // optional
  std::vector<float> normal_x, normal_y, normal_z;  // optional, unit vectors

  /// A width x height depth-image cloud with every pixel missing (NaN).
  [[nodiscard]] static PointCloud make_organized(std::uint32_t width, std::uint32_t height);
  /// An unorganized cloud of `count` points at the origin.
  [[nodiscard]] static PointCloud make_unorganized(std::size_t count);

  [[nodiscard]] std::size_t size() const { return x.size(); }
  [[nodiscard]] bool empty() const { return x.empty(); }
  [[nodiscard]] bool has_rgb() const { return !rgb.empty(); }
  [[nodiscard]] bool has_intensity() const { return !intensity.empty(); }
  [[nodiscard]] bool has_normals() const { return !normal_x.empty(); }
  [[nodiscard]] bool is_finite(std::size_t i) const;
  [[nodiscard]] Eigen::Vector3f point(std::size_t i) const { return {x[i], y[i], z[i]}; }
  void set_point(std::size_t i, const Eigen::Vector3f& p) {
    x[i] = p.x();
    y[i] = p.y();
    z[i] = p.z();
  }
  /// Appends a point (unorganized clouds only; width grows by one). Optional fields are not touched,
  /// so call it only on clouds without them.
  void push_back(const Eigen::Vector3f& p);

  /// Throws std::invalid_argument naming the field when a field length disagrees with
  /// width * height or an optional field is neither empty nor full.
  void validate() const;
};

/// Number of points whose x, y and z are all finite.
[[nodiscard]] std::size_t count_finite(const PointCloud& cloud);

/// A copy of `cloud` with every point mapped through `T_to_from` (normals rotated); NaN stays NaN.
[[nodiscard]] PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T_to_from);

}  // namespace apple
