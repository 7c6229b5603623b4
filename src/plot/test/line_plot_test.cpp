#include "apple/plot/line_plot.hpp"

#include <cairo.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

namespace apple::plot {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(NiceTicks, CoverTheRangeInRoundEqualSteps) {
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    const double a = scale * unit(rng);
    const double b = a + scale * std::abs(unit(rng)) + 1e-3 * scale;
    const std::vector<double> ticks = nice_ticks(a, b);
    ASSERT_GE(ticks.size(), 3U) << "range [" << a << ", " << b << "]";
    ASSERT_LE(ticks.size(), 9U) << "range [" << a << ", " << b << "]";
    EXPECT_LE(ticks.front(), a);
    EXPECT_GE(ticks.back(), b);
    const double step = ticks[1] - ticks[0];
    for (std::size_t i = 1; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 1e-9 * step);
    // step = m 10^k with m in {1, 2, 5}
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1.0) < 1e-6 || std::abs(mantissa - 2.0) < 1e-6 || std::abs(mantissa - 5.0) < 1e-6)
        << "step " << step;
  }
}

TEST(NiceTicks, WidensDegenerateAndNonFiniteRanges) {
  const std::vector<double> flat = nice_ticks(3.0, 3.0);
  EXPECT_LE(flat.front(), 2.0);
  EXPECT_GE(flat.back(), 4.0);
  const std::vector<double> none = nice_ticks(kNaN, kNaN);
  EXPECT_LE(none.front(), 0.0);
  EXPECT_GE(none.back(), 1.0);
}

using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

struct Image {
  Surface surface{nullptr, &cairo_surface_destroy};
  int width = 0, height = 0, stride = 0;
  const unsigned char* data = nullptr;

  explicit Image(const std::filesystem::path& path) {
    surface.reset(cairo_image_surface_create_from_png(path.c_str()));
    width = cairo_image_surface_get_width(surface.get());
    height = cairo_image_surface_get_height(surface.get());
    stride = cairo_image_surface_get_stride(surface.get());
    data = cairo_image_surface_get_data(surface.get());
  }
  /// r, g, b in [0, 1] of pixel (x, y); the PNG reads back as 32-bit native-endian xRGB.
  [[nodiscard]] std::array<double, 3> rgb(int x, int y) const {
    const auto* p = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride) + x;
    return {((*p >> 16) & 0xff) / 255.0, ((*p >> 8) & 0xff) / 255.0, (*p & 0xff) / 255.0};
  }
  /// Pixels within `tolerance` of `colour` in the rectangle [x0, x1) x [y0, y1).
  [[nodiscard]] int count(std::array<double, 3> colour, int x0, int y0, int x1, int y1, double tolerance = 0.12) const {
    int n = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const auto c = rgb(x, y);
        if (std::abs(c[0] - colour[0]) + std::abs(c[1] - colour[1]) + std::abs(c[2] - colour[2]) < tolerance) ++n;
      }
    }
    return n;
  }
};

class LinePlotFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("apple_plot_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(LinePlotFile, DrawsEachSeriesInItsColourWithAxesTextAndLegend) {
  // Two horizontal lines: 1.0 over the whole time range, 3.0 over its first half.
  const LinePlot plot{.title = "two levels", .x_label = "time [s]", .y_label = "violation [m]",
                      .series = {{.name = "level 0", .x = {0.0, 5.0, 10.0}, .y = {1.0, 1.0, 1.0}},
                                 {.name = "level 1", .x = {0.0, 5.0}, .y = {3.0, 3.0}}}};
  const auto path = dir_ / "plot.png";
  write_line_plot_png(path, plot);
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "plot.png.partial"));
  const Image image(path);
  ASSERT_EQ(image.width, plot.width_px);
  ASSERT_EQ(image.height, plot.height_px);
  const std::array<double, 3> blue{0.00, 0.45, 0.70}, orange{0.84, 0.37, 0.00}, black{0.0, 0.0, 0.0};
  // Each line is a horizontal run across its share of the plot: count its pixels per column.
  const int w = image.width, h = image.height;
  const int blue_pixels = image.count(blue, 0, 0, w, h);
  const int orange_pixels = image.count(orange, 0, 0, w, h);
  EXPECT_GT(blue_pixels, w / 2) << "the first series spans the width";
  EXPECT_GT(orange_pixels, w / 4) << "the second series spans half of it";
  EXPECT_LT(orange_pixels, blue_pixels) << "the second series is the shorter";
  // y grows upwards: the line at 3 is above the line at 1.
  int blue_row = -1, orange_row = -1;
  for (int y = 0; y < h; ++y) {
    if (blue_row < 0 && image.count(blue, w / 4, y, w / 4 + 40, y + 1) > 30) blue_row = y;
    if (orange_row < 0 && image.count(orange, w / 4, y, w / 4 + 40, y + 1) > 30) orange_row = y;
  }
  ASSERT_GE(blue_row, 0);
  ASSERT_GE(orange_row, 0);
  EXPECT_LT(orange_row, blue_row);
  // Text: the title above the plot, tick and axis labels below it and left of it.
  EXPECT_GT(image.count(black, w / 3, 0, 2 * w / 3, 30, 0.5), 20) << "title";
  EXPECT_GT(image.count(black, 80, h - 50, w, h, 0.5), 100) << "x tick labels and x label";
  EXPECT_GT(image.count(black, 0, 30, 76, h - 52, 0.5), 100) << "y tick labels and y label";
}

TEST_F(LinePlotFile, GapsAndEmptySeriesStillDrawAxes) {
  const LinePlot plot{.title = "gaps", .x_label = "x", .y_label = "y",
                      .series = {{.name = "with a gap", .x = {0.0, 1.0, 2.0, 3.0}, .y = {0.0, kNaN, 2.0, 3.0}},
                                 {.name = "nothing", .x = {}, .y = {}}}};
  EXPECT_NO_THROW(write_line_plot_png(dir_ / "gaps.png", plot));
  const LinePlot empty{.title = "empty", .x_label = "x", .y_label = "y", .series = {{.name = "nan", .x = {kNaN}, .y = {kNaN}}}};
  EXPECT_NO_THROW(write_line_plot_png(dir_ / "empty.png", empty));
  EXPECT_EQ(Image(dir_ / "empty.png").width, empty.width_px);
}

TEST_F(LinePlotFile, BadInputNamesWhatAndWhere) {
  const LinePlot mismatched{.title = "t", .x_label = "x", .y_label = "y",
                            .series = {{.name = "odd series", .x = {0.0, 1.0}, .y = {0.0}}}};
  try {
    write_line_plot_png(dir_ / "bad.png", mismatched);
    FAIL() << "a series with 2 x and 1 y was drawn";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("odd series"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_line_plot_png(dir_ / "tiny.png", LinePlot{.width_px = 50, .height_px = 50}), std::invalid_argument);
  const auto unwritable = dir_ / "no_such_folder" / "plot.png";
  try {
    write_line_plot_png(unwritable, LinePlot{.title = "t"});
    FAIL() << "wrote into a folder that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(unwritable.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "tiny.png"));
}

}  // namespace
}  // namespace apple::plot
