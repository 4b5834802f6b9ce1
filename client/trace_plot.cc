// The convergence trace as CSV and as a cairo line plot. Device coordinates: pixels, y down.
#include "client/trace_plot.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "client/commands.h"

namespace tolgrasp::cli {
namespace {

constexpr int kMinWidthPx = 300;
constexpr int kMaxWidthPx = 8000;
constexpr double kAspect = 0.62;  // height / width

// Shortest text that reads back to the same double (as the other CSV files).
std::string Exact(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string Fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

void RequireTrace(const v1::PlanResult& result) {
  if (result.trace_size() == 0) {
    throw UsageError(
        "trace: the result has no trace, got 0 points (plan or submit with --trace FILE, or a "
        "job with \"trace\": true)");
  }
}

// Index of the first point of the final run with the last point's g*.
int SettledIndex(const v1::PlanResult& result) {
  int first = result.trace_size() - 1;
  while (first > 0 && result.trace(first - 1).best() == result.trace(first).best()) --first;
  return first;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `count` ticks over span.
double NiceStep(double span, int count) {
  const double raw = span / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10 * power;
}

struct Frame {
  double left, right, top, bottom;  // plot area, device
  double x_max, y_min, y_max;       // data ranges (x from 0)
  double X(double x) const { return left + (right - left) * x / x_max; }
  double Y(double y) const { return bottom - (bottom - top) * (y - y_min) / (y_max - y_min); }
};

void Draw(cairo_t* cr, const v1::PlanResult& result, double width, double height) {
  const double font = std::max(11.0, width / 60.0);
  const double px = width / 900.0;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  const int n = result.trace_size();
  double y_lo = 1, y_hi = 0;
  for (const v1::TracePoint& p : result.trace()) {
    y_lo = std::min(y_lo, p.q_star_lower());
    y_hi = std::max(y_hi, p.q_star());
  }
  if (result.confirmed()) {
    y_lo = std::min(y_lo, result.q_star_lower());
    y_hi = std::max(y_hi, result.q_star());
  }
  // Pad to whole tenths, within [0, 1], so small changes are visible without exaggeration.
  Frame f{};
  f.y_min = std::max(0.0, std::floor(y_lo * 10 - 0.5) / 10);
  f.y_max = std::min(1.0, std::ceil(y_hi * 10 + 0.5) / 10);
  if (f.y_max - f.y_min < 0.1) f.y_max = std::min(1.0, f.y_min + 0.1), f.y_min = f.y_max - 0.1;
  f.x_max = static_cast<double>(std::max<std::uint64_t>(1, result.trace(n - 1).perturbations()));
  f.left = 4.5 * font;
  f.right = width - 1.5 * font;
  f.top = 5.3 * font;
  f.bottom = height - 3.4 * font;

  // Title and legend lines.
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, font * 1.15);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  const std::string name = result.part_name().empty() ? "(unnamed part)" : result.part_name();
  cairo_move_to(cr, font, font * 1.6);
  cairo_show_text(cr, (name + ": convergence of Q* (Fig. 10)").c_str());
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, font);
  const int settled = SettledIndex(result);
  std::string line = "blocks of " + std::to_string(result.job().convergence().check_every()) +
                     " perturbations, seed " + std::to_string(result.seed()) + "; g* = " +
                     std::to_string(result.trace(n - 1).best()) + " from " +
                     std::to_string(result.settled_at()) + " perturbations on";
  cairo_move_to(cr, font, font * 3.05);
  cairo_show_text(cr, line.c_str());

  // Axes, grid and ticks.
  cairo_set_line_width(cr, 1.0 * px);
  const double y_step = NiceStep(f.y_max - f.y_min, 5);
  for (double y = std::ceil(f.y_min / y_step - 1e-9) * y_step; y <= f.y_max + 1e-9; y += y_step) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, f.left, f.Y(y));
    cairo_line_to(cr, f.right, f.Y(y));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = Fmt("%.2f", y);
    cairo_text_extents_t e;
    cairo_text_extents(cr, label.c_str(), &e);
    cairo_move_to(cr, f.left - e.width - 0.4 * font, f.Y(y) + e.height / 2);
    cairo_show_text(cr, label.c_str());
  }
  const double x_step = NiceStep(f.x_max, 8);
  for (double x = 0; x <= f.x_max + 1e-9; x += x_step) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, f.X(x), f.top);
    cairo_line_to(cr, f.X(x), f.bottom);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = Fmt("%.0f", x);
    cairo_text_extents_t e;
    cairo_text_extents(cr, label.c_str(), &e);
    cairo_move_to(cr, f.X(x) - e.width / 2, f.bottom + 1.3 * font);
    cairo_show_text(cr, label.c_str());
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_stroke(cr);
  cairo_move_to(cr, (f.left + f.right) / 2 - 5 * font, height - 0.8 * font);
  cairo_show_text(cr, "perturbations evaluated");
  cairo_save(cr);
  cairo_move_to(cr, 1.2 * font, (f.top + f.bottom) / 2 + 1.5 * font);
  cairo_rotate(cr, -std::numbers::pi / 2);
  cairo_show_text(cr, "Q* (g* so far)");
  cairo_restore(cr);

  // Where g* settled: a vertical dashed line.
  const double dash[] = {5.0 * px, 4.0 * px};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_source_rgb(cr, 0.80, 0.05, 0.05);
  cairo_set_line_width(cr, 1.4 * px);
  const double xs = f.X(static_cast<double>(result.settled_at()));
  cairo_move_to(cr, xs, f.top);
  cairo_line_to(cr, xs, f.bottom);
  cairo_stroke(cr);
  cairo_move_to(cr, std::min(xs + 0.3 * font, f.right - 7 * font), f.top + 1.1 * font);
  cairo_show_text(cr, "g* settled");

  // The confirmed Q* (held out), if any: a horizontal dotted line.
  if (result.confirmed()) {
    const double dots[] = {1.5 * px, 3.0 * px};
    cairo_set_dash(cr, dots, 2, 0);
    cairo_set_source_rgb(cr, 0.10, 0.45, 0.15);
    cairo_move_to(cr, f.left, f.Y(result.q_star()));
    cairo_line_to(cr, f.right, f.Y(result.q_star()));
    cairo_stroke(cr);
  }

  // The lower bound (dashed grey) and Q* (solid blue), as steps between block ends.
  auto path = [&](bool lower) {
    cairo_new_path(cr);
    for (int i = 0; i < n; ++i) {
      const v1::TracePoint& p = result.trace(i);
      const double x = f.X(static_cast<double>(p.perturbations()));
      const double y = f.Y(lower ? p.q_star_lower() : p.q_star());
      if (i == 0) {
        cairo_move_to(cr, x, y);
      } else {
        cairo_line_to(cr, x, y);
      }
    }
  };
  cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
  cairo_set_line_width(cr, 1.4 * px);
  path(true);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_source_rgb(cr, 0.10, 0.25, 0.70);
  cairo_set_line_width(cr, 2.2 * px);
  path(false);
  cairo_stroke(cr);

  // A dot wherever g* changed (first point included).
  for (int i = 0; i < n; ++i) {
    if (i > 0 && result.trace(i).best() == result.trace(i - 1).best()) continue;
    const v1::TracePoint& p = result.trace(i);
    cairo_new_path(cr);
    cairo_arc(cr, f.X(static_cast<double>(p.perturbations())), f.Y(p.q_star()), 3.2 * px, 0,
              2 * std::numbers::pi);
    if (i >= settled) {
      cairo_set_source_rgb(cr, 0.80, 0.05, 0.05);
    } else {
      cairo_set_source_rgb(cr, 0.95, 0.60, 0.10);
    }
    cairo_fill(cr);
  }

  // Key.
  std::string key = "blue: Q*; grey dashed: " +
                    Fmt("%.0f", 100 * result.job().confidence()) +
                    "% lower bound; dots: g* changed";
  if (result.confirmed()) {
    key += "; green dotted: held-out Q* = " + Fmt("%.3f", result.q_star());
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_move_to(cr, font, font * 4.3 - 0.1 * font);
  cairo_set_font_size(cr, font * 0.9);
  cairo_show_text(cr, key.c_str());
}

void CheckSurface(cairo_surface_t* surface, const std::string& path) {
  const cairo_status_t status = cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw UsageError(path + ": cannot write, got " + cairo_status_to_string(status));
  }
}

}  // namespace

void WriteTraceCsv(std::ostream& out, const v1::PlanResult& result) {
  RequireTrace(result);
  const int settled = SettledIndex(result);
  out << "perturbations,q_star,q_star_lower,best,active,settled\n";
  for (int i = 0; i < result.trace_size(); ++i) {
    const v1::TracePoint& p = result.trace(i);
    out << p.perturbations() << ',' << Exact(p.q_star()) << ',' << Exact(p.q_star_lower()) << ','
        << p.best() << ',' << p.active() << ',' << (i >= settled ? 1 : 0) << '\n';
  }
}

void RenderTracePlot(const v1::PlanResult& result, const TracePlotOptions& options,
                     const std::string& svg_path, const std::string& png_path) {
  if (options.width_px < kMinWidthPx || options.width_px > kMaxWidthPx) {
    throw UsageError("--size: must be in [" + std::to_string(kMinWidthPx) + ", " +
                     std::to_string(kMaxWidthPx) + "] pixels for a trace, got " +
                     std::to_string(options.width_px));
  }
  RequireTrace(result);
  const double width = options.width_px;
  const double height = std::ceil(kAspect * width);
  if (!svg_path.empty()) {
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
        cairo_svg_surface_create(svg_path.c_str(), width, height), &cairo_surface_destroy);
    CheckSurface(surface.get(), svg_path);
    cairo_t* cr = cairo_create(surface.get());
    Draw(cr, result, width, height);
    cairo_destroy(cr);
    cairo_surface_finish(surface.get());
    CheckSurface(surface.get(), svg_path);
  }
  if (!png_path.empty()) {
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(width),
                                   static_cast<int>(height)),
        &cairo_surface_destroy);
    CheckSurface(surface.get(), png_path);
    cairo_t* cr = cairo_create(surface.get());
    Draw(cr, result, width, height);
    cairo_destroy(cr);
    const cairo_status_t status = cairo_surface_write_to_png(surface.get(), png_path.c_str());
    if (status != CAIRO_STATUS_SUCCESS) {
      throw UsageError(png_path + ": cannot write, got " + cairo_status_to_string(status));
    }
  }
}

}  // namespace tolgrasp::cli
