#include "apple/plot/line_plot.hpp"

#include <cairo.h>
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <system_error>

namespace apple::plot {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMinWidthPx = 200;
constexpr int kMinHeightPx = 120;
// Margins around the plot area, px: room for the title, the tick labels and the axis labels.
constexpr double kLeftPx = 78.0, kRightPx = 18.0, kTopPx = 34.0, kBottomPx = 52.0;
constexpr double kFontPx = 13.0;
constexpr double kTitleFontPx = 15.0;

struct Rgb {
  double r, g, b;
};
// Distinct on white and for the common colour-vision deficiencies (Okabe and Ito's palette).
constexpr std::array<Rgb, 7> kPalette{{{0.00, 0.45, 0.70},
                                       {0.84, 0.37, 0.00},
                                       {0.00, 0.62, 0.45},
                                       {0.80, 0.47, 0.65},
                                       {0.90, 0.62, 0.00},
                                       {0.34, 0.71, 0.91},
                                       {0.00, 0.00, 0.00}}};

struct Range {
  double low = kInf;
  double high = -kInf;
  void add(double v) {
    low = std::min(low, v);
    high = std::max(high, v);
  }
};

using Context = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;
using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

/// A tick value as people write it: fixed-point with as many decimals as the step needs ("0.5",
/// "20", "1.05"), scientific only for very large or very small values ("2e+07", "5e-06").
std::string tick_label(double v, double step) {
  if (std::abs(v) < 1e-9 * step) v = 0.0;  // -0 and round-off at the origin
  const double largest = std::max(std::abs(v), step);
  if (largest >= 1e6 || step < 1e-4) return fmt::format("{:.3g}", v);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

void show_text(cairo_t* cr, const std::string& text, double x, double y, double align_x, double align_y) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_move_to(cr, x - align_x * extents.width - extents.x_bearing, y - align_y * extents.height - extents.y_bearing);
  cairo_show_text(cr, text.c_str());
}

/// Maps data coordinates, the range [x0, x1] x [y0, y1], onto the plot area in px (y upwards).
class Frame {
 public:
  Frame(double x0, double x1, double y0, double y1, double width, double height)
      : x0_(x0), x1_(x1), y0_(y0), y1_(y1), right_(width - kRightPx), bottom_(height - kBottomPx) {}
  [[nodiscard]] double px(double x) const { return kLeftPx + (x - x0_) / (x1_ - x0_) * (right_ - kLeftPx); }
  [[nodiscard]] double py(double y) const { return bottom_ - (y - y0_) / (y1_ - y0_) * (bottom_ - kTopPx); }
  [[nodiscard]] double left() const { return kLeftPx; }
  [[nodiscard]] double right() const { return right_; }
  [[nodiscard]] double top() const { return kTopPx; }
  [[nodiscard]] double bottom() const { return bottom_; }

 private:
  double x0_, x1_, y0_, y1_, right_, bottom_;
};

void draw_axes(cairo_t* cr, const Frame& frame, const std::vector<double>& x_ticks, const std::vector<double>& y_ticks,
               const LinePlot& plot) {
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1.0;
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1.0;
  cairo_set_line_width(cr, 1.0);
  cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
  for (const double x : x_ticks) {
    cairo_move_to(cr, std::round(frame.px(x)) + 0.5, frame.top());
    cairo_line_to(cr, std::round(frame.px(x)) + 0.5, frame.bottom());
  }
  for (const double y : y_ticks) {
    cairo_move_to(cr, frame.left(), std::round(frame.py(y)) + 0.5);
    cairo_line_to(cr, frame.right(), std::round(frame.py(y)) + 0.5);
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_rectangle(cr, frame.left() + 0.5, frame.top() + 0.5, frame.right() - frame.left(), frame.bottom() - frame.top());
  cairo_stroke(cr);
  cairo_set_font_size(cr, kFontPx);
  for (const double x : x_ticks) {
    cairo_move_to(cr, std::round(frame.px(x)) + 0.5, frame.bottom());
    cairo_line_to(cr, std::round(frame.px(x)) + 0.5, frame.bottom() + 5.0);
    show_text(cr, tick_label(x, x_step), frame.px(x), frame.bottom() + 8.0, 0.5, 0.0);
  }
  for (const double y : y_ticks) {
    cairo_move_to(cr, frame.left() - 5.0, std::round(frame.py(y)) + 0.5);
    cairo_line_to(cr, frame.left(), std::round(frame.py(y)) + 0.5);
    show_text(cr, tick_label(y, y_step), frame.left() - 8.0, frame.py(y), 1.0, 0.5);
  }
  cairo_stroke(cr);
  show_text(cr, plot.x_label, 0.5 * (frame.left() + frame.right()), frame.bottom() + 30.0, 0.5, 0.0);
  cairo_save(cr);
  cairo_translate(cr, 16.0, 0.5 * (frame.top() + frame.bottom()));
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  show_text(cr, plot.y_label, 0.0, 0.0, 0.5, 0.5);
  cairo_restore(cr);
  cairo_set_font_size(cr, kTitleFontPx);
  show_text(cr, plot.title, 0.5 * (frame.left() + frame.right()), 9.0, 0.5, 0.0);
}

void draw_series(cairo_t* cr, const Frame& frame, const Series& series, const Rgb& colour) {
  cairo_save(cr);
  cairo_rectangle(cr, frame.left(), frame.top(), frame.right() - frame.left(), frame.bottom() - frame.top());
  cairo_clip(cr);
  cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  bool pen_down = false;
  for (std::size_t i = 0; i < series.x.size(); ++i) {
    const double x = series.x[i];
    const double y = series.y[i];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      pen_down = false;
      continue;
    }
    if (pen_down) {
      cairo_line_to(cr, frame.px(x), frame.py(y));
    } else {
      cairo_move_to(cr, frame.px(x), frame.py(y));
      // A lone point still shows: a zero-length segment with round caps is a dot.
      cairo_line_to(cr, frame.px(x), frame.py(y));
    }
    pen_down = true;
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_stroke(cr);
  cairo_restore(cr);
}

void draw_legend(cairo_t* cr, const Frame& frame, const LinePlot& plot) {
  if (plot.series.empty()) return;
  cairo_set_font_size(cr, kFontPx);
  double text_width = 0.0;
  for (const Series& s : plot.series) {
    cairo_text_extents_t extents;
    cairo_text_extents(cr, s.name.c_str(), &extents);
    text_width = std::max(text_width, extents.x_advance);
  }
  const double line_px = 18.0;
  const double row_px = kFontPx + 6.0;
  const double width = 8.0 + 24.0 + text_width + 8.0;
  const double height = 6.0 + row_px * static_cast<double>(plot.series.size());
  const double x = frame.right() - width - 8.0;
  const double y = frame.top() + 8.0;
  cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
  cairo_rectangle(cr, x, y, width, height);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Rgb& c = kPalette[i % kPalette.size()];
    const double row_y = y + 3.0 + row_px * (static_cast<double>(i) + 0.5);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 2.0);
    cairo_move_to(cr, x + 8.0, row_y);
    cairo_line_to(cr, x + 8.0 + line_px, row_y);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    show_text(cr, plot.series[i].name, x + 8.0 + 24.0, row_y, 0.0, 0.5);
  }
}

}  // namespace

std::vector<double> nice_ticks(double low, double high, int target) {
  if (!std::isfinite(low) || !std::isfinite(high)) {
    low = 0.0;
    high = 1.0;
  }
  if (low > high) std::swap(low, high);
  if (high - low <= 1e-12 * std::max(1.0, std::abs(low))) {
    low -= 1.0;
    high += 1.0;
  }
  target = std::max(target, 2);
  const double rough = (high - low) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(rough)));
  double step = 10.0 * magnitude;
  for (const double factor : {1.0, 2.0, 5.0}) {
    if (factor * magnitude >= rough) {
      step = factor * magnitude;
      break;
    }
  }
  const double first = std::floor(low / step + 1e-9);
  const double last = std::ceil(high / step - 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last; k += 1.0) ticks.push_back(k * step);
  return ticks;
}

void write_line_plot_png(const std::filesystem::path& path, const LinePlot& plot) {
  if (plot.width_px < kMinWidthPx || plot.height_px < kMinHeightPx) {
    throw std::invalid_argument(fmt::format("write_line_plot_png: {}: size {} x {} px, at least {} x {} needed",
                                            path.string(), plot.width_px, plot.height_px, kMinWidthPx, kMinHeightPx));
  }
  Range x_range;
  Range y_range;
  for (const Series& s : plot.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument(fmt::format("write_line_plot_png: {}: series '{}' has {} x but {} y values",
                                              path.string(), s.name, s.x.size(), s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_range.add(s.x[i]);
      y_range.add(s.y[i]);
    }
  }
  const std::vector<double> x_ticks = nice_ticks(x_range.low, x_range.high);
  const std::vector<double> y_ticks = nice_ticks(y_range.low, y_range.high, 5);
  const Frame frame(x_ticks.front(), x_ticks.back(), y_ticks.front(), y_ticks.back(), plot.width_px, plot.height_px);

  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, plot.width_px, plot.height_px), &cairo_surface_destroy);
  Context cr(cairo_create(surface.get()), &cairo_destroy);
  cairo_set_source_rgb(cr.get(), 1.0, 1.0, 1.0);
  cairo_paint(cr.get());
  cairo_select_font_face(cr.get(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  draw_axes(cr.get(), frame, x_ticks, y_ticks, plot);
  for (std::size_t i = 0; i < plot.series.size(); ++i) draw_series(cr.get(), frame, plot.series[i], kPalette[i % kPalette.size()]);
  draw_legend(cr.get(), frame, plot);
  cairo_surface_flush(surface.get());

  std::filesystem::path temporary = path;
  temporary += ".partial";
  const cairo_status_t status = cairo_surface_write_to_png(surface.get(), temporary.c_str());
  if (status != CAIRO_STATUS_SUCCESS) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw std::runtime_error(fmt::format("write_line_plot_png: cannot write {}: {}", path.string(), cairo_status_to_string(status)));
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw std::runtime_error(fmt::format("write_line_plot_png: cannot move {} into place: {}", path.string(), error.message()));
  }
}

}  // namespace apple::plot
