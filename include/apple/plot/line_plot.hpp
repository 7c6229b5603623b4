#pragma once
// Line plots as PNG files a person can read: a title, axes with ticks at round values, axis labels
// (with their units), a grid and a legend. For the pictures a run leaves behind (task errors over a
// pick, a drive, a benchmark curve). Rendered with Cairo inside the library; this header carries no
// Cairo type.

#include <filesystem>
#include <string>
#include <vector>

namespace apple::plot {

struct Series {
  std::string name{};       // the legend entry
  std::vector<double> x{};  // as many as y; a non-finite x or y leaves a gap in the line
  std::vector<double> y{};
};

struct LinePlot {
  std::string title{};
  std::string x_label{};  // with the unit, e.g. "time [s]"
  std::string y_label{};
  std::vector<Series> series{};  // drawn in order, each in its own colour (7, then they repeat)
  int width_px = 1000;
  int height_px = 420;
};

/// Round tick values covering [low, high]: a step of 1, 2 or 5 times a power of ten giving about
/// `target` intervals, the first tick <= low and the last >= high. A degenerate or non-finite range
/// is widened first (to [low - 1, low + 1], or [0, 1]).
[[nodiscard]] std::vector<double> nice_ticks(double low, double high, int target = 6);

/// Writes `plot` to `path` as an RGB PNG, through a temporary file renamed into place, so a reader
/// never sees half a picture. Throws std::invalid_argument for a series whose x and y differ in
/// length or a size below 200 x 120 px, and std::runtime_error naming the file when it cannot be
/// written. A plot with no finite point draws its axes over [0, 1].
void write_line_plot_png(const std::filesystem::path& path, const LinePlot& plot);

}  // namespace apple::plot
