// Charts with cairo. Data coordinates -> device pixels (y down) through Frame; every value is
// checked finite (and positive on a log axis) before it reaches cairo.
#include "client/chart.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "client/commands.h"

namespace tolgrasp::cli::chart {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Space around the nice range, as a fraction of it: a line at Q = 1 on an axis ending at 1
// would otherwise hide under the frame.
constexpr double kRangePad = 0.03;
// Ticks per axis the nice-number search aims for (a 300 px axis at 12 px labels).
constexpr int kTargetTicks = 5;
constexpr const char* kFace = "sans";

double Clamp01(double t) { return std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0); }

// ------------------------------------------------------------------ text

void SetFont(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFace, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

void SetColor(cairo_t* cr, const Rgb& c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

// Text with its baseline at y, anchored at x.
void ShowText(cairo_t* cr, double x, double y, const std::string& text, Anchor anchor) {
  const double w = TextWidth(cr, text);
  if (anchor == Anchor::kCenter) x -= w / 2;
  if (anchor == Anchor::kRight) x -= w;
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
  cairo_new_path(cr);
}

// Text over busy pixels: a white halo first.
void ShowHaloText(cairo_t* cr, double x, double y, const std::string& text, Anchor anchor,
                  const Rgb& color) {
  const double w = TextWidth(cr, text);
  if (anchor == Anchor::kCenter) x -= w / 2;
  if (anchor == Anchor::kRight) x -= w;
  cairo_new_path(cr);
  cairo_move_to(cr, x, y);
  cairo_text_path(cr, text.c_str());
  cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
  cairo_set_line_width(cr, 3.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_stroke_preserve(cr);
  SetColor(cr, color);
  cairo_fill(cr);
}

// Vertical text reading bottom to top, centred on (x, y_center); x is the baseline.
void ShowVerticalText(cairo_t* cr, double x, double y_center, const std::string& text) {
  cairo_save(cr);
  cairo_translate(cr, x, y_center);
  cairo_rotate(cr, -kPi / 2);
  ShowText(cr, 0, 0, text, Anchor::kCenter);
  cairo_restore(cr);
}

// Splits `text` at "; " so that each line fits `max_width` at the current font.
std::vector<std::string> Wrap(cairo_t* cr, const std::string& text, double max_width) {
  std::vector<std::string> lines;
  std::string rest = text;
  while (TextWidth(cr, rest) > max_width) {
    std::size_t cut = std::string::npos;
    for (std::size_t at = rest.find("; "); at != std::string::npos; at = rest.find("; ", at + 1)) {
      if (TextWidth(cr, rest.substr(0, at + 1)) > max_width) break;
      cut = at;
    }
    if (cut == std::string::npos || cut == 0) break;
    lines.push_back(rest.substr(0, cut + 1));
    rest = rest.substr(cut + 2);
  }
  lines.push_back(rest);
  return lines;
}

// ------------------------------------------------------------------ ranges and ticks

struct Range {
  double lo = 0, hi = 1;
  bool log = false;
  std::vector<double> ticks;
  std::vector<std::string> labels;
  bool Valid(double v) const { return std::isfinite(v) && (!log || v > 0); }
  double T(double v) const { return log ? std::log10(v) : v; }
  double Fraction(double v) const { return (T(v) - T(lo)) / (T(hi) - T(lo)); }
};

double NiceStep(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / magnitude;
  const double step = n < 1.5 ? 1 : n < 2.25 ? 2 : n < 3.5 ? 2.5 : n < 7.5 ? 5 : 10;
  return step * magnitude;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < 1e-12 * step) v = 0;
  if (std::abs(v) >= 1e6 || (v != 0 && std::abs(v) < 1e-4)) return Format("%g", v);
  const double digits = -std::floor(std::log10(step) + 1e-9);
  int decimals = static_cast<int>(std::max(0.0, digits));
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  if (std::abs(mantissa - 2.5) < 1e-6) ++decimals;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

// Log ticks: the decades, with 2 and 5 between them when there are fewer than four.
std::vector<double> LogTicks(double lo, double hi) {
  std::vector<double> ticks;
  const int k_lo = static_cast<int>(std::floor(std::log10(lo)));
  const int k_hi = static_cast<int>(std::ceil(std::log10(hi)));
  for (int k = k_lo; k <= k_hi; ++k) {
    const double v = std::pow(10.0, k);
    if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
  }
  if (ticks.size() < 4) {
    ticks.clear();
    for (int k = k_lo; k <= k_hi; ++k) {
      for (double m : {1.0, 2.0, 5.0}) {
        const double v = m * std::pow(10.0, k);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
      }
    }
  }
  return ticks;
}

// The smallest 1-2-5 value >= v (up) or largest <= v (down), v > 0.
double Nice125(double v, bool up) {
  const double k = std::floor(std::log10(v));
  double best = up ? kInf : 0;
  for (double kk : {k - 1, k, k + 1}) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double c = m * std::pow(10.0, kk);
      if (up && c >= v * (1 - 1e-12)) best = std::min(best, c);
      if (!up && c <= v * (1 + 1e-12)) best = std::max(best, c);
    }
  }
  return best;
}

Range MakeRange(const Axis& axis, const std::vector<double>& values) {
  Range r;
  r.log = axis.log;
  double lo = kInf, hi = -kInf;
  for (double v : values) {
    if (!r.Valid(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const bool fixed_lo = axis.min && r.Valid(*axis.min);
  const bool fixed_hi = axis.max && r.Valid(*axis.max);
  if (lo > hi) {  // no data
    lo = r.log ? 1 : 0;
    hi = r.log ? 10 : 1;
  }
  if (fixed_lo) lo = *axis.min;
  if (fixed_hi) hi = *axis.max;
  if (!(lo < hi)) {  // one value, all equal, or fixed ends that cross
    if (r.log) {
      if (!fixed_lo) lo = lo / 2;
      if (!fixed_hi) hi = std::max(hi, lo) * 2;
      if (!(lo < hi)) hi = lo * 10;
    } else {
      const double pad = (lo == 0 && hi == 0) ? 1.0 : 0.1 * std::max(std::abs(lo), std::abs(hi));
      if (!fixed_lo) lo = lo - pad;
      if (!fixed_hi) hi = std::max(hi, lo) + pad;
      if (!(lo < hi)) hi = lo + std::max(1.0, std::abs(lo));
    }
  }
  auto clamp_auto = [&] {
    if (!fixed_lo && axis.floor && r.Valid(*axis.floor) && *axis.floor < hi) {
      lo = std::max(lo, *axis.floor);
    }
    if (!fixed_hi && axis.ceiling && r.Valid(*axis.ceiling) && *axis.ceiling > lo) {
      hi = std::min(hi, *axis.ceiling);
    }
  };
  clamp_auto();
  // Widen automatic ends to nice values, then pad a little.
  if (r.log) {
    if (!fixed_lo) lo = Nice125(lo, false);
    if (!fixed_hi) hi = Nice125(hi, true);
  } else {
    const double step = NiceStep((hi - lo) / kTargetTicks);
    if (!fixed_lo) lo = std::floor(lo / step + 1e-9) * step;
    if (!fixed_hi) hi = std::ceil(hi / step - 1e-9) * step;
  }
  clamp_auto();
  const double tick_lo = lo, tick_hi = hi;
  if (r.log) {
    const double span = std::log10(hi) - std::log10(lo);
    if (!fixed_lo) lo = std::pow(10.0, std::log10(lo) - kRangePad * span);
    if (!fixed_hi) hi = std::pow(10.0, std::log10(hi) + kRangePad * span);
  } else {
    const double span = hi - lo;
    if (!fixed_lo) lo -= kRangePad * span;
    if (!fixed_hi) hi += kRangePad * span;
  }
  r.lo = lo;
  r.hi = hi;

  if (!axis.ticks.empty()) {
    for (const auto& [value, label] : axis.ticks) {
      if (r.Valid(value) && value >= lo && value <= hi) {
        r.ticks.push_back(value);
        r.labels.push_back(label);
      }
    }
    return r;
  }
  if (r.log) {
    r.ticks = LogTicks(tick_lo, tick_hi);
    if (r.ticks.size() >= 2) {
      for (double t : r.ticks) r.labels.push_back(Format("%g", t));
      return r;
    }
    r.ticks.clear();
  }
  const std::vector<double> ticks = NiceTicks(tick_lo, tick_hi, kTargetTicks);
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : NiceStep(tick_hi - tick_lo);
  for (double t : ticks) {
    if (r.Valid(t) && t >= lo && t <= hi) {
      r.ticks.push_back(t);
      r.labels.push_back(TickLabel(t, step));
    }
  }
  return r;
}

// ------------------------------------------------------------------ frames

struct Frame {
  double left = 0, top = 0, width = 1, height = 1;
  Range x, y;
  double X(double v) const { return left + x.Fraction(v) * width; }
  double Y(double v) const { return top + height - y.Fraction(v) * height; }
  bool Ok(double vx, double vy) const { return x.Valid(vx) && y.Valid(vy); }
};

void Dashes(cairo_t* cr, Dash dash, double width) {
  const double w = std::max(width, 1.0);
  switch (dash) {
    case Dash::kSolid:
      cairo_set_dash(cr, nullptr, 0, 0);
      break;
    case Dash::kDashed: {
      const double d[] = {6 * w, 3.5 * w};
      cairo_set_dash(cr, d, 2, 0);
      break;
    }
    case Dash::kDotted: {
      const double d[] = {0.01, 2.6 * w};  // round caps make the dots
      cairo_set_dash(cr, d, 2, 0);
      break;
    }
    case Dash::kDashDot: {
      const double d[] = {7 * w, 2.6 * w, 0.01, 2.6 * w};
      cairo_set_dash(cr, d, 4, 0);
      break;
    }
  }
}

void StrokeStyled(cairo_t* cr, const Style& s) {
  SetColor(cr, s.color, s.alpha);
  cairo_set_line_width(cr, s.line_width);
  cairo_set_line_cap(cr, s.dash == Dash::kDotted || s.dash == Dash::kDashDot ? CAIRO_LINE_CAP_ROUND
                                                                             : CAIRO_LINE_CAP_BUTT);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  Dashes(cr, s.dash, s.line_width);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

void DrawMarker(cairo_t* cr, double x, double y, const Style& s) {
  const double r = s.marker_size;
  cairo_new_path(cr);
  bool open = false;
  switch (s.marker) {
    case Marker::kNone:
      return;
    case Marker::kOpenCircle:
      open = true;
      [[fallthrough]];
    case Marker::kCircle:
      cairo_arc(cr, x, y, r, 0, 2 * kPi);
      break;
    case Marker::kOpenSquare:
      open = true;
      [[fallthrough]];
    case Marker::kSquare:
      cairo_rectangle(cr, x - 0.9 * r, y - 0.9 * r, 1.8 * r, 1.8 * r);
      break;
    case Marker::kDiamond:
      cairo_move_to(cr, x, y - 1.3 * r);
      cairo_line_to(cr, x + 1.3 * r, y);
      cairo_line_to(cr, x, y + 1.3 * r);
      cairo_line_to(cr, x - 1.3 * r, y);
      cairo_close_path(cr);
      break;
    case Marker::kTriangleDown:
      cairo_move_to(cr, x - 1.2 * r, y - 1.1 * r);
      cairo_line_to(cr, x + 1.2 * r, y - 1.1 * r);
      cairo_line_to(cr, x, y + 1.1 * r);
      cairo_close_path(cr);
      break;
  }
  if (open) {
    cairo_set_source_rgba(cr, 1, 1, 1, s.alpha);
    cairo_fill_preserve(cr);
    SetColor(cr, s.color, s.alpha);
    cairo_set_line_width(cr, std::max(1.2, 0.35 * r));
    cairo_stroke(cr);
  } else {
    SetColor(cr, s.color, s.alpha);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.8 * s.alpha);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
  }
}

// The path of a series' line (steps or straight), broken at invalid points.
void SeriesPath(cairo_t* cr, const Frame& f, const Series& s) {
  cairo_new_path(cr);
  bool pen = false;
  double last_y = 0;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.Ok(s.x[i], s.y[i])) {
      pen = false;
      continue;
    }
    const double px = f.X(s.x[i]), py = f.Y(s.y[i]);
    if (!pen) {
      cairo_move_to(cr, px, py);
      pen = true;
    } else {
      if (s.step) cairo_line_to(cr, px, last_y);
      cairo_line_to(cr, px, py);
    }
    last_y = py;
  }
}

void ClipTo(cairo_t* cr, const Frame& f, double grow) {
  cairo_new_path(cr);
  cairo_rectangle(cr, f.left - grow, f.top - grow, f.width + 2 * grow, f.height + 2 * grow);
  cairo_clip(cr);
  cairo_new_path(cr);
}

// ------------------------------------------------------------------ legend

struct LegendEntry {
  std::string label;
  Style style;
  bool band = false;
  bool bars = false;
};

std::vector<LegendEntry> LegendEntries(const Panel& p) {
  std::vector<LegendEntry> entries;
  for (const Series& s : p.series) {
    if (!s.label.empty()) entries.push_back({s.label, s.style, false, s.bars});
  }
  for (const Band& b : p.bands) {
    if (!b.label.empty()) entries.push_back({b.label, Style{b.color, b.alpha}, true, false});
  }
  for (const RefLine& l : p.lines) {
    if (l.in_legend && !l.label.empty()) entries.push_back({l.label, l.style, false, false});
  }
  return entries;
}

struct LegendLayout {
  double width = 0, height = 0;
  std::size_t columns = 1;
  std::vector<double> column_x;  // left of each column, from the box's left
};

constexpr double kLegendFont = 0.92;  // of the panel font

// As many columns as fit in max_width (entries fill rows left to right), each column as wide
// as its widest entry.
LegendLayout MeasureLegend(cairo_t* cr, const std::vector<LegendEntry>& entries, double font,
                           double max_width, std::size_t max_columns) {
  SetFont(cr, font * kLegendFont);
  const double line_h = font * 1.3, swatch = font * 2.4, pad = font * 0.5;
  std::vector<double> entry_w;
  for (const LegendEntry& e : entries)
    entry_w.push_back(swatch + pad * 2.5 + TextWidth(cr, e.label));
  LegendLayout l;
  for (std::size_t columns =
           std::clamp<std::size_t>(max_columns, 1, std::max<std::size_t>(entries.size(), 1));
       columns >= 1; --columns) {
    std::vector<double> widths(columns, 0.0);
    for (std::size_t k = 0; k < entry_w.size(); ++k) {
      widths[k % columns] = std::max(widths[k % columns], entry_w[k]);
    }
    double total = pad;
    l.column_x.assign(columns, 0.0);
    for (std::size_t c = 0; c < columns; ++c) {
      l.column_x[c] = total - pad;
      total += widths[c];
    }
    l.columns = columns;
    l.width = std::min(total, max_width);
    if (total <= max_width || columns == 1) break;
  }
  const std::size_t rows = (entries.size() + l.columns - 1) / l.columns;
  l.height = pad * 1.4 + line_h * static_cast<double>(rows);
  return l;
}

// Entries in columns (filled row by row) in a white box at (x0, y0).
void DrawLegendBox(cairo_t* cr, const std::vector<LegendEntry>& entries, const LegendLayout& l,
                   double x0, double y0, double font, bool frame) {
  const double line_h = font * 1.3, swatch = font * 2.4, pad = font * 0.5;
  cairo_new_path(cr);
  cairo_rectangle(cr, x0, y0, l.width, l.height);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
  cairo_fill_preserve(cr);
  cairo_set_source_rgba(cr, 0.6, 0.6, 0.6, frame ? 0.9 : 0.0);
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const LegendEntry& e = entries[k];
    const double y = y0 + pad * 0.7 + line_h * (0.5 + static_cast<double>(k / l.columns));
    const double sx0 = x0 + pad + l.column_x[k % l.columns];
    const double sx1 = sx0 + swatch;
    if (e.band || e.bars) {
      cairo_new_path(cr);
      cairo_rectangle(cr, sx0, y - font * 0.4, swatch, font * 0.8);
      SetColor(cr, e.style.color, e.band ? std::max(e.style.alpha, 0.3) : e.style.alpha);
      cairo_fill(cr);
    } else {
      if (e.style.line_width > 0) {
        cairo_new_path(cr);
        cairo_move_to(cr, sx0, y);
        cairo_line_to(cr, sx1, y);
        StrokeStyled(cr, e.style);
      }
      DrawMarker(cr, (sx0 + sx1) / 2, y, e.style);
    }
    SetFont(cr, font * kLegendFont);
    SetColor(cr, kBlack);
    ShowText(cr, sx1 + pad, y + font * 0.33, e.label, Anchor::kLeft);
  }
}

// Inside the frame, in the corner covering the fewest data points.
void DrawLegendInside(cairo_t* cr, const Frame& f, const Panel& p, double font) {
  const std::vector<LegendEntry> entries = LegendEntries(p);
  if (entries.empty() || !p.legend) return;
  const double inset = font * 0.5;
  const LegendLayout l = MeasureLegend(cr, entries, font, f.width - 2 * inset, 1);
  const double w = l.width, h = l.height;
  std::vector<std::pair<double, double>> points;
  for (const Series& s : p.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!f.Ok(s.x[i], s.y[i])) continue;
      points.emplace_back(f.X(s.x[i]), f.Y(s.y[i]));
      if (i + 1 < n && f.Ok(s.x[i + 1], s.y[i + 1]) && s.style.line_width > 0 && !s.bars) {
        for (int k = 1; k < 8; ++k) {  // a line through the box counts too
          const double t = k / 8.0;
          const double y1 = s.step ? f.Y(s.y[i]) : f.Y(s.y[i + 1]);
          points.emplace_back(f.X(s.x[i]) + t * (f.X(s.x[i + 1]) - f.X(s.x[i])),
                              f.Y(s.y[i]) + t * (y1 - f.Y(s.y[i])));
        }
      }
    }
  }
  for (const Note& n : p.notes) {
    if (f.Ok(n.x, n.y)) points.emplace_back(f.X(n.x), f.Y(n.y));
  }
  const std::array<std::pair<double, double>, 4> corners = {{
      {f.left + f.width - inset - w, f.top + inset},
      {f.left + f.width - inset - w, f.top + f.height - inset - h},
      {f.left + inset, f.top + f.height - inset - h},
      {f.left + inset, f.top + inset},
  }};
  std::size_t best = 0, best_count = ~std::size_t{0};
  for (std::size_t c = 0; c < corners.size(); ++c) {
    std::size_t count = 0;
    for (const auto& [px, py] : points) {
      if (px >= corners[c].first - 4 && px <= corners[c].first + w + 4 &&
          py >= corners[c].second - 4 && py <= corners[c].second + h + 4) {
        ++count;
      }
    }
    if (count < best_count) {
      best_count = count;
      best = c;
    }
  }
  DrawLegendBox(cr, entries, l, corners[best].first, corners[best].second, font, true);
}

// ------------------------------------------------------------------ heat grids

struct Segment {
  double x0, y0, x1, y1;
};

// Marching squares over the cell centres (column j at x = j, row i at y = i).
std::vector<Segment> Contour(const std::vector<std::vector<std::optional<double>>>& field,
                             double level) {
  std::vector<Segment> segments;
  for (std::size_t i = 0; i + 1 < field.size(); ++i) {
    const std::size_t columns = std::min(field[i].size(), field[i + 1].size());
    for (std::size_t j = 0; j + 1 < columns; ++j) {
      const std::optional<double> c[4] = {field[i][j], field[i][j + 1], field[i + 1][j + 1],
                                          field[i + 1][j]};  // bl, br, tr, tl
      bool complete = true;
      for (const auto& v : c) complete = complete && v && std::isfinite(*v);
      if (!complete) continue;
      const double x[4] = {static_cast<double>(j), static_cast<double>(j + 1),
                           static_cast<double>(j + 1), static_cast<double>(j)};
      const double y[4] = {static_cast<double>(i), static_cast<double>(i),
                           static_cast<double>(i + 1), static_cast<double>(i + 1)};
      // Crossing on edge e (corner e to corner e+1): bottom, right, top, left.
      std::array<std::pair<double, double>, 4> cross{};
      std::array<bool, 4> has{};
      int count = 0;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        const double va = *c[a], vb = *c[b];
        if ((va < level) != (vb < level)) {
          const double t = (level - va) / (vb - va);
          cross[static_cast<std::size_t>(e)] = {x[a] + t * (x[b] - x[a]), y[a] + t * (y[b] - y[a])};
          has[static_cast<std::size_t>(e)] = true;
          ++count;
        }
      }
      auto add = [&](std::size_t e0, std::size_t e1) {
        segments.push_back({cross[e0].first, cross[e0].second, cross[e1].first, cross[e1].second});
      };
      if (count == 2) {
        std::size_t e0 = 4, e1 = 4;
        for (std::size_t e = 0; e < 4; ++e) {
          if (!has[e]) continue;
          (e0 == 4 ? e0 : e1) = e;
        }
        add(e0, e1);
      } else if (count == 4) {
        const double centre = (*c[0] + *c[1] + *c[2] + *c[3]) / 4;
        if ((centre < level) == (*c[0] < level)) {
          add(0, 1);  // cut off br
          add(2, 3);  // cut off tl
        } else {
          add(3, 0);  // cut off bl
          add(1, 2);  // cut off tr
        }
      }
    }
  }
  return segments;
}

void DrawHeat(cairo_t* cr, const Frame& f, const HeatGrid& h, double font) {
  const std::size_t nc = h.columns.size(), nr = h.rows.size();
  const double cw = f.width / static_cast<double>(nc), ch = f.height / static_cast<double>(nr);
  double vmin = kInf, vmax = -kInf;
  for (const auto& row : h.value) {
    for (const auto& v : row) {
      if (v && std::isfinite(*v)) {
        vmin = std::min(vmin, *v);
        vmax = std::max(vmax, *v);
      }
    }
  }
  if (h.vmin && std::isfinite(*h.vmin)) vmin = *h.vmin;
  if (h.vmax && std::isfinite(*h.vmax)) vmax = *h.vmax;
  if (!(vmin <= vmax)) {
    vmin = 0;
    vmax = 1;
  }
  if (!(vmin < vmax)) vmin = vmax - std::max(0.1 * std::abs(vmax), 1e-6);
  auto cell_x = [&](double j) { return f.left + (j + 0.5) * cw; };
  auto cell_y = [&](double i) { return f.top + f.height - (i + 0.5) * ch; };

  const double value_font = std::min({font * 0.9, ch * 0.42, cw * 0.28});
  for (std::size_t i = 0; i < nr; ++i) {
    for (std::size_t j = 0; j < nc; ++j) {
      const double x0 = f.left + static_cast<double>(j) * cw;
      const double y0 = f.top + f.height - static_cast<double>(i + 1) * ch;
      const std::optional<double> v =
          i < h.value.size() && j < h.value[i].size() ? h.value[i][j] : std::nullopt;
      cairo_new_path(cr);
      cairo_rectangle(cr, x0, y0, cw, ch);
      const bool has = v && std::isfinite(*v);
      const double t = has ? Clamp01((*v - vmin) / (vmax - vmin)) : 0;
      if (has) {
        SetColor(cr, Viridis(t));
      } else {
        cairo_set_source_rgb(cr, 0.92, 0.92, 0.92);
      }
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_set_line_width(cr, std::min(1.5, 0.05 * std::min(cw, ch)));
      cairo_stroke(cr);
      if (value_font >= 6.5) {
        SetFont(cr, value_font);
        const std::string text = has ? Format(h.value_format, *v) : "-";
        if (TextWidth(cr, text) <= cw * 0.95) {
          if (has && t < 0.6) {
            cairo_set_source_rgb(cr, 1, 1, 1);
          } else {
            SetColor(cr, kBlack);
          }
          ShowText(cr, x0 + cw / 2, y0 + ch / 2 + value_font * 0.36, text, Anchor::kCenter);
        }
      }
    }
  }

  // Contours of the second field, labelled at their right-most segment.
  for (double level : h.contour_levels) {
    if (!std::isfinite(level)) continue;
    const std::vector<Segment> segments = Contour(h.contour_field, level);
    if (segments.empty()) continue;
    cairo_new_path(cr);
    for (const Segment& s : segments) {
      cairo_move_to(cr, cell_x(s.x0), cell_y(s.y0));
      cairo_line_to(cr, cell_x(s.x1), cell_y(s.y1));
    }
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
    cairo_set_line_width(cr, 3.2);
    cairo_stroke_preserve(cr);
    cairo_set_source_rgb(cr, 0.08, 0.08, 0.08);
    cairo_set_line_width(cr, 1.4);
    cairo_stroke(cr);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    // Label where the contour crosses a vertical cell border (between two printed values),
    // the right-most such place; else at the right-most segment's middle.
    double best_x = -kInf, best_y = 0;
    for (const Segment& s : segments) {
      const double lo = std::min(s.x0, s.x1), hi = std::max(s.x0, s.x1);
      for (double border = std::floor(lo) + 0.5; border <= hi; border += 1) {
        if (border < lo || hi - lo < 1e-12 || border <= best_x) continue;
        const double t = (border - s.x0) / (s.x1 - s.x0);
        best_x = border;
        best_y = s.y0 + t * (s.y1 - s.y0);
      }
    }
    if (best_x == -kInf) {
      for (const Segment& s : segments) {
        if ((s.x0 + s.x1) / 2 > best_x) {
          best_x = (s.x0 + s.x1) / 2;
          best_y = (s.y0 + s.y1) / 2;
        }
      }
    }
    SetFont(cr, font * 0.78, true);
    const std::string label = Format(h.contour_format, level);
    const double lw = TextWidth(cr, label);
    const double lx = cell_x(best_x), ly = cell_y(best_y);
    cairo_new_path(cr);
    cairo_rectangle(cr, lx - lw / 2 - 2, ly - font * 0.5, lw + 4, font * 0.95);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_fill(cr);
    SetColor(cr, kBlack);
    ShowText(cr, lx, ly + font * 0.28, label, Anchor::kCenter);
  }

  // Colour bar.
  const double bx = f.left + f.width + font * 1.0, bw = font * 1.1;
  constexpr int kSteps = 96;
  for (int k = 0; k < kSteps; ++k) {
    const double t0 = static_cast<double>(k) / kSteps;
    cairo_new_path(cr);
    cairo_rectangle(cr, bx, f.top + f.height * (1 - t0 - 1.0 / kSteps) - 0.5, bw,
                    f.height / kSteps + 1.0);
    SetColor(cr, Viridis(t0 + 0.5 / kSteps));
    cairo_fill(cr);
  }
  cairo_new_path(cr);
  cairo_rectangle(cr, bx, f.top, bw, f.height);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  SetFont(cr, font * 0.9);
  const std::vector<double> ticks = NiceTicks(vmin, vmax, kTargetTicks);
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : vmax - vmin;
  double label_w = 0;
  for (double t : ticks) {
    if (t < vmin - 1e-9 * step || t > vmax + 1e-9 * step) continue;
    const double y = f.top + f.height * (1 - (t - vmin) / (vmax - vmin));
    cairo_new_path(cr);
    cairo_move_to(cr, bx + bw, y);
    cairo_line_to(cr, bx + bw + 4, y);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    cairo_stroke(cr);
    const std::string label = TickLabel(t, step);
    label_w = std::max(label_w, TextWidth(cr, label));
    SetColor(cr, kBlack);
    ShowText(cr, bx + bw + 6, y + font * 0.32, label, Anchor::kLeft);
  }
  if (!h.colorbar_label.empty()) {
    SetFont(cr, font);
    ShowVerticalText(cr, bx + bw + 8 + label_w + font * 1.1, f.top + f.height / 2,
                     h.colorbar_label);
  }
}

// ------------------------------------------------------------------ panels

struct Box {
  double left, top, width, height;
};

std::vector<double> XValues(const Panel& p) {
  std::vector<double> v;
  for (const Series& s : p.series) {
    v.insert(v.end(), s.x.begin(), s.x.end());
    if (s.bars) {
      for (double x : s.x) {
        v.push_back(x - s.bar_width / 2);
        v.push_back(x + s.bar_width / 2);
      }
    }
  }
  for (const Band& b : p.bands) v.insert(v.end(), b.x.begin(), b.x.end());
  for (const RefLine& l : p.lines) {
    if (l.vertical) v.push_back(l.value);
  }
  for (const Note& n : p.notes) v.push_back(n.x);
  return v;
}

std::vector<double> YValues(const Panel& p) {
  std::vector<double> v;
  for (const Series& s : p.series) {
    v.insert(v.end(), s.y.begin(), s.y.end());
    v.insert(v.end(), s.y_lo.begin(), s.y_lo.end());
    v.insert(v.end(), s.y_hi.begin(), s.y_hi.end());
    if (s.bars) v.push_back(0);
  }
  for (const Band& b : p.bands) {
    v.insert(v.end(), b.lo.begin(), b.lo.end());
    v.insert(v.end(), b.hi.begin(), b.hi.end());
  }
  for (const RefLine& l : p.lines) {
    if (!l.vertical) v.push_back(l.value);
  }
  for (const Note& n : p.notes) v.push_back(n.y);
  return v;
}

bool HasData(const Panel& p, const Frame& f) {
  for (const Series& s : p.series) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (f.Ok(s.x[i], s.y[i])) return true;
    }
  }
  for (const Band& b : p.bands) {
    if (!b.x.empty()) return true;
  }
  return false;
}

void DrawEmpty(cairo_t* cr, const Box& box, const std::string& message, double font) {
  SetFont(cr, font * 1.1);
  cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
  ShowText(cr, box.left + box.width / 2, box.top + box.height / 2, message, Anchor::kCenter);
}

void DrawPanel(cairo_t* cr, const Panel& p, const Box& box, double font) {
  cairo_save(cr);
  double top = box.top;
  if (!p.title.empty()) {
    SetFont(cr, font * 1.05, true);
    SetColor(cr, kBlack);
    ShowText(cr, box.left + box.width / 2, top + font * 1.15, p.title, Anchor::kCenter);
    top += font * 1.8;
  }
  const bool heat = p.heat.has_value();
  if (heat && (p.heat->columns.empty() || p.heat->rows.empty())) {
    DrawEmpty(cr, Box{box.left, top, box.width, box.height - (top - box.top)}, p.empty_message,
              font);
    cairo_restore(cr);
    return;
  }

  Frame f;
  if (!heat) {
    f.x = MakeRange(p.x, XValues(p));
    f.y = MakeRange(p.y, YValues(p));
  }
  // Margins from the tick labels.
  SetFont(cr, font * 0.9);
  double y_label_w = 0;
  if (heat) {
    for (const std::string& r : p.heat->rows) y_label_w = std::max(y_label_w, TextWidth(cr, r));
  } else {
    for (const std::string& l : f.y.labels) y_label_w = std::max(y_label_w, TextWidth(cr, l));
  }
  double right = font * 1.0;
  if (heat) {
    double bar_label_w = 0;
    for (double v : {0.0, -0.888, 8.888})
      bar_label_w = std::max(bar_label_w, TextWidth(cr, Format("%.3f", v)));
    right += font * 1.0 + font * 1.1 + 8 + std::min(bar_label_w, font * 4) +
             (p.heat->colorbar_label.empty() ? 0 : font * 1.6);
  }
  if (p.x_top) top += font * 2.9;
  const double left =
      box.left + font * 0.4 + (p.y.label.empty() ? 0 : font * 1.7) + y_label_w + font * 0.6;
  double bottom = font * 1.6 + (p.x.label.empty() ? 0 : font * 1.6) + font * 0.3;
  // A legend below the x axis label, in as many columns as fit.
  std::vector<LegendEntry> below_entries;
  LegendLayout below;
  if (!heat && p.legend && p.legend_below) {
    below_entries = LegendEntries(p);
    if (!below_entries.empty()) {
      below = MeasureLegend(cr, below_entries, font, box.left + box.width - right - left,
                            below_entries.size());
      bottom += below.height + font * 0.2;
    }
  }
  f.left = left;
  f.top = top + font * 0.3;
  f.width = std::max(10.0, box.left + box.width - right - left);
  f.height = std::max(10.0, box.top + box.height - bottom - f.top);

  if (heat) {
    DrawHeat(cr, f, *p.heat, font);
  } else {
    cairo_new_path(cr);
    cairo_rectangle(cr, f.left, f.top, f.width, f.height);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill(cr);
    // Grid lines at the ticks.
    cairo_set_line_width(cr, 0.6);
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    for (double t : f.x.ticks) {
      cairo_move_to(cr, f.X(t), f.top);
      cairo_line_to(cr, f.X(t), f.top + f.height);
    }
    for (double t : f.y.ticks) {
      cairo_move_to(cr, f.left, f.Y(t));
      cairo_line_to(cr, f.left + f.width, f.Y(t));
    }
    cairo_stroke(cr);

    cairo_save(cr);
    ClipTo(cr, f, 0.5);
    for (const Band& b : p.bands) {
      cairo_new_path(cr);
      bool started = false;
      const std::size_t n = std::min({b.x.size(), b.lo.size(), b.hi.size()});
      for (std::size_t i = 0; i < n; ++i) {
        if (!f.Ok(b.x[i], b.hi[i]) || !f.Ok(b.x[i], b.lo[i])) continue;
        if (!started) {
          cairo_move_to(cr, f.X(b.x[i]), f.Y(b.hi[i]));
          started = true;
        } else {
          cairo_line_to(cr, f.X(b.x[i]), f.Y(b.hi[i]));
        }
      }
      for (std::size_t i = n; i-- > 0;) {
        if (!f.Ok(b.x[i], b.hi[i]) || !f.Ok(b.x[i], b.lo[i])) continue;
        cairo_line_to(cr, f.X(b.x[i]), f.Y(b.lo[i]));
      }
      if (started) {
        cairo_close_path(cr);
        SetColor(cr, b.color, b.alpha);
        cairo_fill(cr);
      }
    }
    for (const RefLine& l : p.lines) {
      if (!(l.vertical ? f.x : f.y).Valid(l.value)) continue;
      cairo_new_path(cr);
      if (l.vertical) {
        cairo_move_to(cr, f.X(l.value), f.top);
        cairo_line_to(cr, f.X(l.value), f.top + f.height);
      } else {
        cairo_move_to(cr, f.left, f.Y(l.value));
        cairo_line_to(cr, f.left + f.width, f.Y(l.value));
      }
      StrokeStyled(cr, l.style);
    }
    for (const Series& s : p.series) {
      if (!s.bars) continue;
      const double floor_y = f.y.Valid(0) && f.y.lo <= 0 ? f.Y(0) : f.top + f.height;
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!f.Ok(s.x[i], s.y[i]) || !f.x.Valid(s.x[i] - s.bar_width / 2) ||
            !f.x.Valid(s.x[i] + s.bar_width / 2)) {
          continue;
        }
        const double x0 = f.X(s.x[i] - s.bar_width / 2), x1 = f.X(s.x[i] + s.bar_width / 2);
        const double y1 = f.Y(s.y[i]);
        cairo_new_path(cr);
        cairo_rectangle(cr, x0, std::min(y1, floor_y), std::max(x1 - x0, 0.6),
                        std::abs(floor_y - y1));
        SetColor(cr, s.style.color, s.style.alpha);
        cairo_fill(cr);
      }
    }
    for (const Series& s : p.series) {
      if (s.bars || s.style.line_width <= 0) continue;
      SeriesPath(cr, f, s);
      StrokeStyled(cr, s.style);
    }
    cairo_restore(cr);

    cairo_save(cr);
    ClipTo(cr, f, font * 0.8);
    for (const Series& s : p.series) {
      const std::size_t n = std::min(s.x.size(), s.y.size());
      if (s.y_lo.size() == n && s.y_hi.size() == n) {
        cairo_new_path(cr);
        for (std::size_t i = 0; i < n; ++i) {
          if (!f.Ok(s.x[i], s.y_lo[i]) || !f.Ok(s.x[i], s.y_hi[i])) continue;
          const double x = f.X(s.x[i]), cap = std::max(2.5, 0.7 * s.style.marker_size);
          cairo_move_to(cr, x, f.Y(s.y_lo[i]));
          cairo_line_to(cr, x, f.Y(s.y_hi[i]));
          cairo_move_to(cr, x - cap, f.Y(s.y_lo[i]));
          cairo_line_to(cr, x + cap, f.Y(s.y_lo[i]));
          cairo_move_to(cr, x - cap, f.Y(s.y_hi[i]));
          cairo_line_to(cr, x + cap, f.Y(s.y_hi[i]));
        }
        SetColor(cr, s.style.color, 0.7 * s.style.alpha);
        cairo_set_line_width(cr, 1.0);
        cairo_stroke(cr);
      }
      if (s.bars) continue;
      std::size_t valid = 0;
      for (std::size_t i = 0; i < n; ++i) valid += f.Ok(s.x[i], s.y[i]) ? 1u : 0u;
      Style style = s.style;
      if (valid == 1 && style.line_width > 0) {  // a line of one point would not show
        if (style.marker == Marker::kNone) style.marker = Marker::kCircle;
        style.marker_size = std::max(style.marker_size, 1.8 * style.line_width);
      }
      if (style.marker == Marker::kNone) continue;
      for (std::size_t i = 0; i < n; ++i) {
        if (f.Ok(s.x[i], s.y[i])) DrawMarker(cr, f.X(s.x[i]), f.Y(s.y[i]), style);
      }
    }
    cairo_restore(cr);

    // Reference-line labels and notes, over the data.
    SetFont(cr, font * 0.85);
    for (const RefLine& l : p.lines) {
      if (l.label.empty() || l.in_legend || !(l.vertical ? f.x : f.y).Valid(l.value)) continue;
      if (l.vertical) {
        ShowHaloText(cr, f.X(l.value) + 3, f.top + font * 1.0, l.label, Anchor::kLeft,
                     l.style.color);
      } else {
        ShowHaloText(cr, f.left + 4, f.Y(l.value) - 4, l.label, Anchor::kLeft, l.style.color);
      }
    }
    for (const Note& n : p.notes) {
      if (!f.Ok(n.x, n.y)) continue;
      const double w = TextWidth(cr, n.text);
      double x = f.X(n.x);
      if (n.anchor == Anchor::kCenter) x -= w / 2;
      if (n.anchor == Anchor::kRight) x -= w;
      x = std::clamp(x, f.left + 2, std::max(f.left + 2, f.left + f.width - w - 2));
      double y = f.Y(n.y) + (n.below ? font * 1.25 : -font * 0.55);
      y = std::clamp(y, f.top + font, f.top + f.height - 3);
      ShowHaloText(cr, x, y, n.text, Anchor::kLeft, n.color);
    }
    if (!HasData(p, f)) {
      DrawEmpty(cr, Box{f.left, f.top, f.width, f.height}, p.empty_message, font);
    }
  }

  // Frame, ticks, tick labels, axis labels.
  cairo_new_path(cr);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  SetFont(cr, font * 0.9);
  const double tick = 4;
  std::vector<std::pair<double, std::string>> xt, yt;
  if (heat) {
    const std::size_t nc = p.heat->columns.size(), nr = p.heat->rows.size();
    const double cw = f.width / static_cast<double>(nc), ch = f.height / static_cast<double>(nr);
    double widest = 0;
    for (const std::string& c : p.heat->columns) widest = std::max(widest, TextWidth(cr, c));
    const std::size_t every_x = static_cast<std::size_t>(std::ceil((widest + font * 0.6) / cw));
    const std::size_t every_y = static_cast<std::size_t>(std::ceil(font * 1.1 / ch));
    for (std::size_t j = 0; j < nc; j += std::max<std::size_t>(every_x, 1)) {
      xt.emplace_back(f.left + (static_cast<double>(j) + 0.5) * cw, p.heat->columns[j]);
    }
    for (std::size_t i = 0; i < nr; i += std::max<std::size_t>(every_y, 1)) {
      yt.emplace_back(f.top + f.height - (static_cast<double>(i) + 0.5) * ch, p.heat->rows[i]);
    }
  } else {
    for (std::size_t k = 0; k < f.x.ticks.size(); ++k)
      xt.emplace_back(f.X(f.x.ticks[k]), f.x.labels[k]);
    for (std::size_t k = 0; k < f.y.ticks.size(); ++k)
      yt.emplace_back(f.Y(f.y.ticks[k]), f.y.labels[k]);
  }
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_new_path(cr);
  for (const auto& [x, label] : xt) {
    cairo_move_to(cr, x, f.top + f.height);
    cairo_line_to(cr, x, f.top + f.height + tick);
  }
  for (const auto& [y, label] : yt) {
    cairo_move_to(cr, f.left, y);
    cairo_line_to(cr, f.left - tick, y);
  }
  cairo_stroke(cr);
  SetColor(cr, kBlack);
  // Skip x labels that would overlap the one before.
  double last_right = -kInf;
  for (const auto& [x, label] : xt) {
    const double w = TextWidth(cr, label);
    if (x - w / 2 < last_right + font * 0.4) continue;
    ShowText(cr, x, f.top + f.height + tick + font * 1.05, label, Anchor::kCenter);
    last_right = x + w / 2;
  }
  for (const auto& [y, label] : yt) {
    ShowText(cr, f.left - tick - 3, y + font * 0.32, label, Anchor::kRight);
  }
  SetFont(cr, font);
  if (!p.x.label.empty()) {
    ShowText(cr, f.left + f.width / 2, f.top + f.height + tick + font * 2.6, p.x.label,
             Anchor::kCenter);
  }
  if (!p.y.label.empty()) {
    ShowVerticalText(cr, box.left + font * 1.4, f.top + f.height / 2, p.y.label);
  }
  if (p.x_top && !heat && std::isfinite(p.x_top->scale) && p.x_top->scale > 0) {
    // Top axis: nice values of x * scale, placed at x = value / scale.
    const double s = p.x_top->scale;
    Axis top_axis;
    top_axis.log = p.x.log;
    top_axis.min = f.x.lo * s;
    top_axis.max = f.x.hi * s;
    const Range r = MakeRange(top_axis, {});
    SetFont(cr, font * 0.9);
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
    cairo_new_path(cr);
    for (double t : r.ticks) {
      cairo_move_to(cr, f.X(t / s), f.top);
      cairo_line_to(cr, f.X(t / s), f.top - tick);
    }
    cairo_stroke(cr);
    SetColor(cr, kGrey);
    for (std::size_t k = 0; k < r.ticks.size(); ++k) {
      ShowText(cr, f.X(r.ticks[k] / s), f.top - tick - font * 0.35, r.labels[k], Anchor::kCenter);
    }
    SetFont(cr, font * 0.95);
    ShowText(cr, f.left + f.width / 2, f.top - tick - font * 1.65, p.x_top->label, Anchor::kCenter);
  }
  if (!heat && !p.legend_below) DrawLegendInside(cr, f, p, font);
  if (below.height > 0) {
    DrawLegendBox(cr, below_entries, below, f.left + (f.width - below.width) / 2,
                  f.top + f.height + tick + (p.x.label.empty() ? font * 1.6 : font * 3.1), font,
                  false);
  }
  cairo_restore(cr);
}

void Draw(cairo_t* cr, const Figure& fig) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const double width = fig.width, height = fig.height;
  const double font = std::clamp(width / 68, 11.0, 18.0);
  double y = font * 1.6;
  if (!fig.title.empty()) {
    SetFont(cr, font * 1.25, true);
    SetColor(cr, kBlack);
    for (const std::string& line : Wrap(cr, fig.title, width - 2 * font)) {
      ShowText(cr, font, y, line, Anchor::kLeft);
      y += font * 1.5;
    }
  }
  SetFont(cr, font * 0.9);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  for (const std::string& text : fig.subtitle) {
    for (const std::string& line : Wrap(cr, text, width - 2 * font)) {
      ShowText(cr, font, y - font * 0.2, line, Anchor::kLeft);
      y += font * 1.25;
    }
  }
  const std::size_t n = fig.panels.size();
  if (n == 0) return;
  const std::size_t columns = static_cast<std::size_t>(std::max(1, fig.columns));
  const std::size_t rows = (n + columns - 1) / columns;
  const double top = y - font * 0.2;
  const double cell_w = (width - font) / static_cast<double>(std::min(columns, n));
  const double cell_h = (height - top - font * 0.4) / static_cast<double>(rows);
  const double panel_font = std::clamp(cell_w / 34, 10.0, font);
  for (std::size_t k = 0; k < n; ++k) {
    const Box box{font * 0.5 + static_cast<double>(k % columns) * cell_w,
                  top + static_cast<double>(k / columns) * cell_h, cell_w, cell_h};
    DrawPanel(cr, fig.panels[k], box, panel_font);
  }
}

void CheckSurface(cairo_surface_t* surface, const std::string& path) {
  const cairo_status_t status = cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw RuntimeFailure(path + ": cannot write, got " + cairo_status_to_string(status));
  }
}

}  // namespace

Rgb Viridis(double t) {
  static constexpr std::array<Rgb, 9> kStops = {{{0.267, 0.005, 0.329},
                                                 {0.283, 0.141, 0.458},
                                                 {0.254, 0.265, 0.530},
                                                 {0.207, 0.372, 0.553},
                                                 {0.164, 0.471, 0.558},
                                                 {0.128, 0.567, 0.551},
                                                 {0.135, 0.659, 0.518},
                                                 {0.478, 0.821, 0.318},
                                                 {0.993, 0.906, 0.144}}};
  t = Clamp01(t) * static_cast<double>(kStops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  return {kStops[i].r + f * (kStops[i + 1].r - kStops[i].r),
          kStops[i].g + f * (kStops[i + 1].g - kStops[i].g),
          kStops[i].b + f * (kStops[i + 1].b - kStops[i].b)};
}

Rgb Palette(std::size_t i) {
  static constexpr std::array<Rgb, 7> kColors = {{{0.00, 0.45, 0.70},    // blue
                                                  {0.84, 0.37, 0.00},    // vermillion
                                                  {0.00, 0.62, 0.45},    // green
                                                  {0.80, 0.47, 0.65},    // purple
                                                  {0.90, 0.62, 0.00},    // orange
                                                  {0.34, 0.71, 0.91},    // sky
                                                  {0.45, 0.45, 0.45}}};  // grey
  return kColors[i % kColors.size()];
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) return ticks;
  const double step = NiceStep((hi - lo) / std::max(1, target));
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first; k * step <= hi + 1e-9 * step && ticks.size() < 100; k += 1) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return ticks;
}

std::string Format(const char* format, double value) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

void WriteFigure(const Figure& figure, const std::string& svg_path, const std::string& png_path) {
  const int width = std::clamp(figure.width, 100, 8000);
  const int height = std::clamp(figure.height, 100, 8000);
  Figure sized = figure;
  sized.width = width;
  sized.height = height;
  if (!svg_path.empty()) {
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
        cairo_svg_surface_create(svg_path.c_str(), width, height), &cairo_surface_destroy);
    CheckSurface(surface.get(), svg_path);
    cairo_t* cr = cairo_create(surface.get());
    Draw(cr, sized);
    cairo_destroy(cr);
    cairo_surface_finish(surface.get());
    CheckSurface(surface.get(), svg_path);
  }
  if (!png_path.empty()) {
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height), &cairo_surface_destroy);
    CheckSurface(surface.get(), png_path);
    cairo_t* cr = cairo_create(surface.get());
    Draw(cr, sized);
    cairo_destroy(cr);
    const cairo_status_t status = cairo_surface_write_to_png(surface.get(), png_path.c_str());
    if (status != CAIRO_STATUS_SUCCESS) {
      throw RuntimeFailure(png_path + ": cannot write, got " + cairo_status_to_string(status));
    }
  }
}

}  // namespace tolgrasp::cli::chart
