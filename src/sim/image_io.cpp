#include "apple/sim/image_io.hpp"

#include <fmt/core.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace apple::sim {
namespace {

void write_png(const std::filesystem::path& path, int width, int height, int bit_depth, int color_type,
               const std::vector<png_bytep>& rows) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) throw std::runtime_error(fmt::format("{}: cannot open for writing", path.string()));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error(fmt::format("{}: libpng cannot start", path.string()));
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error(fmt::format("{}: libpng failed to write", path.string()));
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bit_depth, color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);  // our samples are little-endian uint16
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

}  // namespace

void write_png_rgb(const std::filesystem::path& path, std::span<const unsigned char> rgb, int width, int height) {
  if (rgb.size() != static_cast<std::size_t>(3 * width * height)) {
    throw std::invalid_argument(fmt::format("write_png_rgb: {} bytes for {} x {} x 3", rgb.size(), width, height));
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int r = 0; r < height; ++r) rows[static_cast<std::size_t>(r)] = const_cast<png_bytep>(rgb.data() + 3 * r * width);
  write_png(path, width, height, 8, PNG_COLOR_TYPE_RGB, rows);
}

void write_png_depth_mm(const std::filesystem::path& path, std::span<const float> depth_m, int width, int height) {
  if (depth_m.size() != static_cast<std::size_t>(width * height)) {
    throw std::invalid_argument(fmt::format("write_png_depth_mm: {} values for {} x {}", depth_m.size(), width, height));
  }
  std::vector<std::uint16_t> mm(depth_m.size());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    const float z = depth_m[i];
    mm[i] = std::isfinite(z) && z > 0.0F ? static_cast<std::uint16_t>(std::min(65535.0F, std::round(1000.0F * z))) : 0;
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int r = 0; r < height; ++r) {
    rows[static_cast<std::size_t>(r)] = reinterpret_cast<png_bytep>(mm.data() + static_cast<std::size_t>(r * width));
  }
  write_png(path, width, height, 16, PNG_COLOR_TYPE_GRAY, rows);
}

std::vector<float> depth_of(const PointCloud& cloud) { return cloud.z; }

}  // namespace apple::sim
