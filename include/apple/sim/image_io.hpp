#pragma once
// Files a person can look at: PNG images of the simulated sensors (clouds go through
// perception::write_pcd).

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "apple/core/point_cloud.hpp"

namespace apple::sim {

/// 8-bit RGB PNG, width x height x 3 bytes, row 0 at the top. Throws std::runtime_error naming the
/// file when it cannot be written.
void write_png_rgb(const std::filesystem::path& path, std::span<const unsigned char> rgb, int width, int height);

/// 16-bit grey PNG of depth in mm (0 = no measurement), width x height metres, row 0 at the top.
void write_png_depth_mm(const std::filesystem::path& path, std::span<const float> depth_m, int width, int height);

/// The z channel of an organized cloud as depth for write_png_depth_mm (NaN stays NaN).
[[nodiscard]] std::vector<float> depth_of(const PointCloud& cloud);

}  // namespace apple::sim
