// A small chart layer on cairo for the study plots (client/study_output.cc): figures of one or
// more panels, each with nice-tick axes (linear or log), line / step / marker / bar series with
// optional error bars, shaded bands, reference lines, text notes and an automatically placed
// legend, or a heat grid with printed values, a colour bar and contour lines of a second field.
// Written as SVG and/or PNG. A Figure is plain data; drawing has no shared state.
//
// Robustness contract: non-finite values (and values <= 0 on a log axis) are skipped, breaking
// the line; empty panels show `empty_message`; a degenerate range (one value, all equal) is
// widened around the value, so nothing ever divides by zero or writes NaN into the SVG.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tolgrasp::cli::chart {

struct Rgb {
  double r = 0, g = 0, b = 0;
};

// The viridis colour map (perceptually uniform, readable in grey scale), t in [0, 1].
Rgb Viridis(double t);
// Okabe-Ito colours (distinguishable with colour-blindness), cycled by index.
Rgb Palette(std::size_t i);
inline constexpr Rgb kBlack{0.10, 0.10, 0.10};
inline constexpr Rgb kGrey{0.45, 0.45, 0.45};
inline constexpr Rgb kMagenta{0.80, 0.10, 0.60};

enum class Dash { kSolid, kDashed, kDotted, kDashDot };
enum class Marker { kNone, kCircle, kOpenCircle, kSquare, kOpenSquare, kDiamond, kTriangleDown };

struct Style {
  Rgb color = kBlack;
  double alpha = 1.0;
  double line_width = 2.0;  // px at the figure's size; 0: no line
  Dash dash = Dash::kSolid;
  Marker marker = Marker::kNone;
  double marker_size = 4.0;  // radius, px
};

struct Series {
  std::string label;  // empty: not in the legend
  std::vector<double> x, y;
  Style style;
  bool step = false;  // post-step line: y holds until the next x (Pareto fronts)
  // Bars: one bar per point from the axis floor (or 0) up to y, `bar_width` wide in x units;
  // style.color fills it. Overrides line and marker.
  bool bars = false;
  double bar_width = 0.8;
  // Error bars: y_lo[i] .. y_hi[i] at x[i] (both empty, or the size of x).
  std::vector<double> y_lo, y_hi;
};

// A shaded region between lo(x) and hi(x).
struct Band {
  std::string label;
  std::vector<double> x, lo, hi;
  Rgb color = kGrey;
  double alpha = 0.18;
};

struct RefLine {
  bool vertical = false;  // false: horizontal line at y = value
  double value = 0;
  std::string label;  // written at the line's end inside the panel; empty: none
  Style style{kGrey, 1.0, 1.2, Dash::kDashed};
  bool in_legend = false;  // also list `label` in the legend
};

enum class Anchor { kLeft, kCenter, kRight };

// Text at a data point, offset up by half a line (down if `below`).
struct Note {
  double x = 0, y = 0;
  std::string text;
  Rgb color = kBlack;
  Anchor anchor = Anchor::kLeft;
  bool below = false;
};

struct Axis {
  std::string label;
  bool log = false;
  std::optional<double> min, max;  // fixed ends; otherwise the data's, widened to nice ticks
  // Limits on an automatic range (e.g. Q in [0, 1]): the nice widening never passes them.
  std::optional<double> floor, ceiling;
  // Custom ticks (value, label) instead of nice numbers: categories, bar labels.
  std::vector<std::pair<double, std::string>> ticks;
};

// A second x axis along the top: tick labels show x * scale.
struct SecondaryAxis {
  std::string label;
  double scale = 1.0;
};

struct HeatGrid {
  std::vector<std::string> columns;                       // x category labels, left to right
  std::vector<std::string> rows;                          // y category labels, bottom to top
  std::vector<std::vector<std::optional<double>>> value;  // [row][column]; nullopt: no cell
  const char* value_format = "%.3f";                      // printed in each cell
  std::string colorbar_label;
  std::optional<double> vmin, vmax;  // colour range; default the values' range
  // Contours of a second field over the cell centres ([row][column], same shape), at the
  // given levels, each labelled with contour_format (one %-conversion of the level).
  std::vector<std::vector<std::optional<double>>> contour_field;
  std::vector<double> contour_levels;
  const char* contour_format = "%g";
};

struct Panel {
  std::string title;
  Axis x, y;
  std::optional<SecondaryAxis> x_top;
  std::vector<Band> bands;
  std::vector<Series> series;
  std::vector<RefLine> lines;
  std::vector<Note> notes;
  std::optional<HeatGrid> heat;  // set: a heat grid (x, y give only the axis labels)
  bool legend = true;
  bool legend_below = false;  // under the x axis, in columns; otherwise inside, in a free corner
  std::string empty_message = "no data";
};

struct Figure {
  std::string title;
  std::vector<std::string> subtitle;  // smaller lines under the title (wrapped at "; ")
  int width = 900, height = 600;      // px (SVG points)
  int columns = 1;                    // panels are laid out row-major in this many columns
  std::vector<Panel> panels;
};

// Draws `figure` to either or both paths (empty: skip that format). Throws RuntimeFailure
// naming the path if a file cannot be written.
void WriteFigure(const Figure& figure, const std::string& svg_path, const std::string& png_path);

// Nice tick values (1, 2, 2.5, 5 x 10^k steps) covering [lo, hi] with about `target` ticks;
// lo < hi required. Exposed for the scratch checks of the layout.
std::vector<double> NiceTicks(double lo, double hi, int target);

// printf-style formatting into a std::string (one double argument).
std::string Format(const char* format, double value);

}  // namespace tolgrasp::cli::chart
