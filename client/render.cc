// Whisker diagrams with cairo. World = part frame P (y up); device = pixels (y down).
#include "client/render.h"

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
#include "core/grasp_evaluator.h"
#include "core/perturbation.h"
#include "core/tolerance.h"

#include <Eigen/Eigenvalues>

namespace tolgrasp::cli {
namespace {

// Longest whisker (Q = 1) as a fraction of the part diameter (the paper's figures use about
// a quarter, long enough to compare, short enough not to cross the part).
constexpr double kWhiskerFullLength = 0.25;
// Jaw thickness drawn, fraction of the part diameter: visible, but thin next to the part.
constexpr double kJawThickness = 0.025;
constexpr int kMinSizePx = 200;
constexpr int kMaxSizePx = 8000;
constexpr int kMaxRenderPerturbations = 10000;
// The picture is at most this many widths tall (tall parts are scaled down to fit).
constexpr double kMaxAspect = 1.6;

struct Rgb {
  double r, g, b;
};

// A few stops of the viridis colour map (perceptually uniform, readable in grey scale):
// low Q dark purple, high Q yellow-green.
Rgb Viridis(double t) {
  static constexpr std::array<Rgb, 6> kStops = {{{0.267, 0.005, 0.329},
                                                 {0.231, 0.322, 0.545},
                                                 {0.128, 0.567, 0.551},
                                                 {0.153, 0.682, 0.504},
                                                 {0.478, 0.821, 0.318},
                                                 {0.741, 0.873, 0.150}}};
  t = std::clamp(t, 0.0, 1.0) * static_cast<double>(kStops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  return {kStops[i].r + f * (kStops[i + 1].r - kStops[i].r),
          kStops[i].g + f * (kStops[i + 1].g - kStops[i].g),
          kStops[i].b + f * (kStops[i + 1].b - kStops[i].b)};
}

struct Box {
  double x_min = std::numeric_limits<double>::infinity();
  double y_min = std::numeric_limits<double>::infinity();
  double x_max = -std::numeric_limits<double>::infinity();
  double y_max = -std::numeric_limits<double>::infinity();
  void Add(const Vec2& p) {
    x_min = std::min(x_min, p.x());
    y_min = std::min(y_min, p.y());
    x_max = std::max(x_max, p.x());
    y_max = std::max(y_max, p.y());
  }
};

struct Whisker {
  Vec2 from, to;
  double q = 0;
  bool eliminated = false;
};

struct Jaw {
  std::array<Vec2, 4> corners;
};

// A 2-sigma ellipse: centre and the two semi-axes (world units) along unit direction `axis`
// and its perpendicular.
struct Ellipse {
  Vec2 center = Vec2::Zero();
  Vec2 axis = Vec2::UnitX();
  double r1 = 0, r2 = 0;
};

// Radius of the drawn tolerance region, in standard deviations: 2 sigma covers ~86% of a 2-D
// Gaussian's mass (~95% per axis), the paper's Fig. 11 convention.
constexpr double kEllipseSigmas = 2.0;

Ellipse TwoSigmaEllipse(const Vec2& center, const Mat2& covariance) {
  Eigen::SelfAdjointEigenSolver<Mat2> solver(covariance);
  Ellipse e;
  e.center = center;
  const Vec2 values = solver.eigenvalues().cwiseMax(0.0);
  e.axis = solver.eigenvectors().col(1);
  e.r1 = kEllipseSigmas * std::sqrt(values(1));
  e.r2 = kEllipseSigmas * std::sqrt(values(0));
  return e;
}

// Everything to draw, in world coordinates.
struct Scene {
  std::vector<Vec2> outline;
  Vec2 com = Vec2::Zero();
  std::vector<std::vector<Vec2>> perturbations;
  std::size_t perturbations_rejected = 0;
  std::vector<Whisker> whiskers;
  int best = -1;
  Jaw jaw1, jaw2;
  Vec2 squeeze_from = Vec2::Zero(), squeeze_to = Vec2::Zero();
  double diameter = 1;
  double whisker_full = 1;
  std::vector<std::string> legend;
  bool any_eliminated = false;
  std::vector<Ellipse> ellipses;
};

// Jaw 2's depth along a: the point of the part farthest along a within the band swept by the
// jaw (u = (x - p).d in [0, w]). The maximum of a linear function over polygon-in-strip is at
// a vertex inside the strip or where an edge crosses a strip boundary.
double FarSideDepth(const std::vector<Vec2>& v, const Vec2& p, const Vec2& a, const Vec2& d,
                    double w) {
  double best = 0;
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p0 = v[i];
    const Vec2& p1 = v[(i + 1) % n];
    const double u0 = (p0 - p).dot(d), u1 = (p1 - p).dot(d);
    if (u0 >= 0 && u0 <= w) best = std::max(best, (p0 - p).dot(a));
    for (double boundary : {0.0, w}) {
      if ((u0 - boundary) * (u1 - boundary) < 0) {
        const double t = (boundary - u0) / (u1 - u0);
        best = std::max(best, (p0 + t * (p1 - p0) - p).dot(a));
      }
    }
  }
  return best;
}

Jaw JawRect(const Vec2& corner, const Vec2& d, double w, const Vec2& back, double thickness) {
  return Jaw{{corner, corner + w * d, corner + w * d + thickness * back, corner + thickness * back}};
}

std::string Fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

double LegendFont(int size_px) { return std::max(11.0, size_px / 60.0); }

Scene BuildScene(const v1::PlanResult& result, const RenderOptions& options) {
  Result<ResolvedJob> job = ResolveJob(result.job());
  if (!job.ok()) {
    throw UsageError("result.job: does not resolve any more (" + job.status().message() + ")");
  }
  const Part& part = job->model.part;
  Scene scene;
  scene.outline = part.outline.vertices();
  scene.com = part.p_PC;
  scene.diameter = part.outline.Diameter();
  scene.whisker_full = kWhiskerFullLength * scene.diameter;

  if (options.perturbations > 0) {
    const PerturbationSampler sampler(part, job->model.tolerance, job->model.seed);
    PerturbedPart sample;
    for (int k = 0; k < options.perturbations; ++k) {
      if (sampler.Sample(static_cast<std::uint64_t>(k), &sample) == PerturbationStatus::kValid) {
        scene.perturbations.push_back(sample.v_P);
      } else {
        ++scene.perturbations_rejected;
      }
    }
  }

  if (options.tolerance) {
    const ToleranceModel& tolerance = job->model.tolerance;
    for (std::size_t i = 0; i < scene.outline.size() && i < tolerance.vertex_covariance.size(); ++i) {
      scene.ellipses.push_back(TwoSigmaEllipse(scene.outline[i], tolerance.vertex_covariance[i]));
    }
    if (!tolerance.com_at_centroid) {
      scene.ellipses.push_back(TwoSigmaEllipse(scene.com, tolerance.com_covariance));
    }
  }

  for (const v1::CandidateResult& c : result.candidates()) {
    const Vec2 p(c.pose().contact().x(), c.pose().contact().y());
    const Vec2 a(c.pose().approach().x(), c.pose().approach().y());
    Whisker whisker;
    whisker.from = p;
    whisker.to = p - std::clamp(c.q(), 0.0, 1.0) * scene.whisker_full * a;
    whisker.q = c.q();
    whisker.eliminated = c.eliminated_round() >= 0;
    scene.any_eliminated = scene.any_eliminated || whisker.eliminated;
    scene.whiskers.push_back(whisker);
  }

  const double w = result.job().gripper().width();
  const double thickness = kJawThickness * scene.diameter;
  if (result.best() < static_cast<std::uint32_t>(result.candidates_size()) && w > 0) {
    scene.best = static_cast<int>(result.best());
    const v1::GraspPose& g = result.candidates(scene.best).pose();
    const Vec2 p(g.contact().x(), g.contact().y());
    const Vec2 a(g.approach().x(), g.approach().y());
    const Vec2 d = static_cast<double>(g.side() >= 0 ? 1 : -1) * LeftPerp(a);
    // Prefer the grasp as the model says it ends on the nominal part: jaw 1 aligned flush
    // (first placement of its range), jaw 2 at the height of its first contact. If it does
    // not close on the nominal part, draw the approach pose and the far side of the band.
    PerturbedPart nominal{scene.outline, scene.com};
    const std::uint32_t best = result.best();
    const GraspTrace trace =
        best < job->model.candidates.size()
            ? ExplainGrasp(nominal, job->model.candidates[best], job->model.gripper)
            : GraspTrace{};
    if (trace.push.ok && !trace.closure.empty() && trace.closure.front().closure.ok()) {
      const AlignedJaw& jaw = trace.push.jaw;
      const double t = trace.closure.front().t;
      const double height = trace.closure.front().closure.contact.h;
      const Vec2 n = LeftPerp(jaw.u_P);
      const Vec2 corner = jaw.o_P + t * jaw.u_P;
      scene.jaw1 = JawRect(corner, jaw.u_P, w, -n, thickness);
      scene.jaw2 = JawRect(corner + height * n, jaw.u_P, w, n, thickness);
      // The squeeze line through the middle of jaw 1's support within the band.
      const double lo = std::max(t, jaw.contact_lo), hi = std::min(t + w, jaw.contact_hi);
      const Vec2 middle = jaw.o_P + 0.5 * (lo + hi) * jaw.u_P;
      scene.squeeze_from = middle - 3 * thickness * n;
      scene.squeeze_to = middle + (height + 3 * thickness) * n;
    } else {
      scene.jaw1 = JawRect(p, d, w, -a, thickness);
      const double depth = FarSideDepth(scene.outline, p, a, d, w);
      scene.jaw2 = JawRect(p + depth * a, d, w, a, thickness);
      scene.squeeze_from = p - 3 * thickness * a;
      scene.squeeze_to = p + (depth + 3 * thickness) * a;
    }
  }

  const v1::JobSpec& spec = result.job();
  std::string name = result.part_name().empty() ? "(unnamed part)" : result.part_name();
  if (!spec.part().unit().empty()) name += "  [" + spec.part().unit() + "]";
  scene.legend.push_back(name);
  scene.legend.push_back("Q* = " + Fmt("%.3f", result.q_star()) + "  (g* = candidate " +
                         std::to_string(result.best()) + ", " +
                         Fmt("%.0f", 100 * spec.confidence()) + "% lower bound " +
                         Fmt("%.3f", result.q_star_lower()) + ")");
  std::string line = "N = " + std::to_string(result.perturbations_evaluated()) +
                     " perturbations, seed " + std::to_string(result.seed()) + ", " +
                     std::to_string(result.candidates_size()) + " candidates, w = " +
                     Fmt("%.4g", w) + ", mu = " + Fmt("%.3g", spec.gripper().friction());
  scene.legend.push_back(line);
  std::string key = "whisker length = Q (Q = 1 at full length)";
  if (scene.any_eliminated) key += "; red: eliminated in an adaptive round";
  if (options.tolerance) key += "; orange: 2-sigma tolerance";
  if (options.perturbations > 0) {
    key += "; grey: " + std::to_string(scene.perturbations.size()) + " sampled perturbations";
    if (scene.perturbations_rejected > 0) {
      key += " (" + std::to_string(scene.perturbations_rejected) + " unphysical not drawn)";
    }
  }
  scene.legend.push_back(key);

  // Wrap long legend lines at "; " or ", " so narrow pictures stay readable. The width of a
  // character of the sans-serif face is about 0.56 of the font size.
  const double font = LegendFont(options.size_px);
  const std::size_t max_chars =
      static_cast<std::size_t>(std::max(20.0, (options.size_px - 2 * font) / (0.56 * font)));
  std::vector<std::string> wrapped;
  for (std::string line_left : scene.legend) {
    while (line_left.size() > max_chars) {
      std::size_t cut = line_left.rfind("; ", max_chars);
      if (cut == std::string::npos || cut == 0) cut = line_left.rfind(", ", max_chars);
      if (cut == std::string::npos || cut == 0) break;
      wrapped.push_back(line_left.substr(0, cut + 1));
      line_left = "  " + line_left.substr(cut + 2);
    }
    wrapped.push_back(line_left);
  }
  scene.legend = std::move(wrapped);
  return scene;
}

// World -> device transform and picture size.
struct View {
  double scale = 1, x_min = 0, y_max = 0, left = 0, top = 0;
  double width = 0, height = 0, font = 12, legend_height = 0;
  double X(const Vec2& p) const { return left + (p.x() - x_min) * scale; }
  double Y(const Vec2& p) const { return top + (y_max - p.y()) * scale; }
};

View MakeView(const Scene& scene, int size_px) {
  Box box;
  for (const Vec2& p : scene.outline) box.Add(p);
  for (const auto& poly : scene.perturbations) {
    for (const Vec2& p : poly) box.Add(p);
  }
  for (const Whisker& w : scene.whiskers) box.Add(w.to);
  if (scene.best >= 0) {
    for (const Vec2& p : scene.jaw1.corners) box.Add(p);
    for (const Vec2& p : scene.jaw2.corners) box.Add(p);
    box.Add(scene.squeeze_from);
    box.Add(scene.squeeze_to);
  }
  for (const Ellipse& e : scene.ellipses) {
    const double r = std::max(e.r1, e.r2);
    box.Add(e.center + Vec2(r, r));
    box.Add(e.center - Vec2(r, r));
  }
  View view;
  view.width = size_px;
  view.font = LegendFont(size_px);
  const double margin = std::max(view.font * 2.5, 0.05 * size_px);
  view.legend_height = view.font * 1.45 * static_cast<double>(scene.legend.size()) + view.font;
  const double span_x = std::max(box.x_max - box.x_min, 1e-9 * scene.diameter);
  const double span_y = std::max(box.y_max - box.y_min, 1e-9 * scene.diameter);
  const double max_draw_height = kMaxAspect * size_px - view.legend_height - 2 * margin;
  view.scale = std::min((size_px - 2 * margin) / span_x, max_draw_height / span_y);
  view.x_min = box.x_min;
  view.y_max = box.y_max;
  view.left = (size_px - span_x * view.scale) / 2;
  view.top = view.legend_height + margin;
  view.height = std::ceil(view.top + span_y * view.scale + margin);
  return view;
}

void PolyPath(cairo_t* cr, const View& view, const std::vector<Vec2>& v) {
  cairo_new_path(cr);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i == 0) {
      cairo_move_to(cr, view.X(v[i]), view.Y(v[i]));
    } else {
      cairo_line_to(cr, view.X(v[i]), view.Y(v[i]));
    }
  }
  cairo_close_path(cr);
}

void DrawJaw(cairo_t* cr, const View& view, const Jaw& jaw) {
  PolyPath(cr, view, {jaw.corners.begin(), jaw.corners.end()});
  cairo_set_source_rgb(cr, 0.20, 0.22, 0.26);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
}

void Draw(cairo_t* cr, const Scene& scene, const View& view) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  const double px = view.width / 900.0;  // line widths scale with the picture

  // Legend.
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, view.font * 1.15);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  double y = view.font * 1.6;
  for (std::size_t i = 0; i < scene.legend.size(); ++i) {
    cairo_move_to(cr, view.font, y);
    cairo_show_text(cr, scene.legend[i].c_str());
    if (i == 0) {
      cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
      cairo_set_font_size(cr, view.font);
    }
    y += view.font * 1.45;
  }

  // Sampled perturbations, underneath everything.
  cairo_set_line_width(cr, 0.8 * px);
  for (const auto& poly : scene.perturbations) {
    PolyPath(cr, view, poly);
    cairo_set_source_rgba(cr, 0.55, 0.55, 0.55, 0.35);
    cairo_stroke(cr);
  }

  // Nominal part.
  PolyPath(cr, view, scene.outline);
  cairo_set_source_rgba(cr, 0.86, 0.90, 0.96, scene.perturbations.empty() ? 1.0 : 0.6);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.10, 0.15, 0.25);
  cairo_set_line_width(cr, 2.0 * px);
  cairo_stroke(cr);

  // Tolerance ellipses (device y points down: the world angle flips sign).
  cairo_set_line_width(cr, 1.0 * px);
  for (const Ellipse& e : scene.ellipses) {
    const double r1 = std::max(e.r1 * view.scale, 0.5), r2 = std::max(e.r2 * view.scale, 0.5);
    cairo_save(cr);
    cairo_new_path(cr);
    cairo_translate(cr, view.X(e.center), view.Y(e.center));
    cairo_rotate(cr, -std::atan2(e.axis.y(), e.axis.x()));
    cairo_scale(cr, r1, r2);
    cairo_arc(cr, 0, 0, 1, 0, 2 * std::numbers::pi);
    cairo_restore(cr);
    cairo_set_source_rgba(cr, 0.95, 0.55, 0.10, 0.25);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 0.85, 0.45, 0.05, 0.9);
    cairo_stroke(cr);
  }

  // Squeeze line of g* (under the whiskers, over the part).
  if (scene.best >= 0) {
    const double dash[] = {6.0 * px, 4.0 * px};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_source_rgba(cr, 0.75, 0.10, 0.10, 0.8);
    cairo_set_line_width(cr, 1.2 * px);
    cairo_move_to(cr, view.X(scene.squeeze_from), view.Y(scene.squeeze_from));
    cairo_line_to(cr, view.X(scene.squeeze_to), view.Y(scene.squeeze_to));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }

  // Whiskers: weakest first so strong ones stay visible where they overlap.
  std::vector<std::size_t> order(scene.whiskers.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scene.whiskers[a].q < scene.whiskers[b].q;
  });
  for (std::size_t i : order) {
    if (static_cast<int>(i) == scene.best) continue;
    const Whisker& w = scene.whiskers[i];
    if (w.eliminated) {
      cairo_set_source_rgba(cr, 0.85, 0.25, 0.20, 0.85);
    } else {
      const Rgb c = Viridis(w.q);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
    }
    cairo_set_line_width(cr, 1.4 * px);
    cairo_move_to(cr, view.X(w.from), view.Y(w.from));
    cairo_line_to(cr, view.X(w.to), view.Y(w.to));
    cairo_stroke(cr);
    // Contact dot: shows candidates with Q = 0 too.
    cairo_new_path(cr);
    cairo_arc(cr, view.X(w.from), view.Y(w.from), 1.6 * px, 0, 2 * std::numbers::pi);
    cairo_fill(cr);
  }

  // g*: both jaws, its whisker and a label.
  if (scene.best >= 0) {
    DrawJaw(cr, view, scene.jaw1);
    DrawJaw(cr, view, scene.jaw2);
    const Whisker& w = scene.whiskers[static_cast<std::size_t>(scene.best)];
    cairo_set_source_rgb(cr, 0.80, 0.05, 0.05);
    cairo_set_line_width(cr, 3.0 * px);
    cairo_move_to(cr, view.X(w.from), view.Y(w.from));
    cairo_line_to(cr, view.X(w.to), view.Y(w.to));
    cairo_stroke(cr);
    cairo_new_path(cr);
    cairo_arc(cr, view.X(w.from), view.Y(w.from), 3.0 * px, 0, 2 * std::numbers::pi);
    cairo_fill(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_ITALIC, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, view.font * 1.2);
    const std::string label = "g*  Q = " + Fmt("%.3f", w.q);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, label.c_str(), &extents);
    // Place the label beyond the whisker tip, on the side the whisker points to.
    const double dx = view.X(w.to) - view.X(w.from), dy = view.Y(w.to) - view.Y(w.from);
    const double len = std::max(std::hypot(dx, dy), 1e-9);
    double lx = view.X(w.to) + dx / len * view.font * 0.8;
    double ly = view.Y(w.to) + dy / len * view.font * 0.8;
    if (dx < 0) lx -= extents.width;
    if (dy > 0) ly += extents.height;
    lx = std::clamp(lx, 2.0, view.width - extents.width - 2.0);
    ly = std::clamp(ly, view.legend_height + extents.height, view.height - 2.0);
    // A white box and halo first, so the label stays readable over whiskers and outlines.
    cairo_new_path(cr);
    const double pad = 0.25 * view.font;
    cairo_rectangle(cr, lx + extents.x_bearing - pad, ly + extents.y_bearing - pad,
                    extents.width + 2 * pad, extents.height + 2 * pad);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
    cairo_fill(cr);
    cairo_move_to(cr, lx, ly);
    cairo_text_path(cr, label.c_str());
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, 4.0 * px);
    cairo_stroke_preserve(cr);
    cairo_set_source_rgb(cr, 0.80, 0.05, 0.05);
    cairo_fill(cr);
  }

  // Centre of mass: the quartered-circle symbol.
  const double r = std::max(5.0, view.font * 0.5);
  const double cx = view.X(scene.com), cy = view.Y(scene.com);
  cairo_set_line_width(cr, 1.2 * px);
  cairo_new_path(cr);  // show_text leaves a current point; do not connect to it
  cairo_arc(cr, cx, cy, r, 0, 2 * std::numbers::pi);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_stroke(cr);
  cairo_move_to(cr, cx, cy);
  cairo_arc(cr, cx, cy, r, -std::numbers::pi / 2, 0);
  cairo_close_path(cr);
  cairo_fill(cr);
  cairo_move_to(cr, cx, cy);
  cairo_arc(cr, cx, cy, r, std::numbers::pi / 2, std::numbers::pi);
  cairo_close_path(cr);
  cairo_fill(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, view.font);
  cairo_move_to(cr, cx + r * 1.3, cy - r * 1.1);
  cairo_show_text(cr, "C");
}

void CheckSurface(cairo_surface_t* surface, const std::string& path) {
  const cairo_status_t status = cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw UsageError(path + ": cannot write, got " + cairo_status_to_string(status));
  }
}

}  // namespace

void RenderWhiskerDiagram(const v1::PlanResult& result, const RenderOptions& options,
                          const std::string& svg_path, const std::string& png_path) {
  if (options.size_px < kMinSizePx || options.size_px > kMaxSizePx) {
    throw UsageError("--size: must be in [" + std::to_string(kMinSizePx) + ", " +
                     std::to_string(kMaxSizePx) + "] pixels, got " +
                     std::to_string(options.size_px));
  }
  if (options.perturbations < 0 || options.perturbations > kMaxRenderPerturbations) {
    throw UsageError("--perturbations: must be in [0, " + std::to_string(kMaxRenderPerturbations) +
                     "], got " + std::to_string(options.perturbations));
  }
  if (result.candidates_size() == 0) {
    throw UsageError("result.candidates: nothing to draw, got 0 candidates");
  }
  const Scene scene = BuildScene(result, options);
  const View view = MakeView(scene, options.size_px);

  if (!svg_path.empty()) {
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
        cairo_svg_surface_create(svg_path.c_str(), view.width, view.height),
        &cairo_surface_destroy);
    CheckSurface(surface.get(), svg_path);
    cairo_t* cr = cairo_create(surface.get());
    Draw(cr, scene, view);
    cairo_destroy(cr);
    cairo_surface_finish(surface.get());
    CheckSurface(surface.get(), svg_path);
  }
  if (!png_path.empty()) {
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(view.width),
                                   static_cast<int>(view.height)),
        &cairo_surface_destroy);
    CheckSurface(surface.get(), png_path);
    cairo_t* cr = cairo_create(surface.get());
    Draw(cr, scene, view);
    cairo_destroy(cr);
    const cairo_status_t status = cairo_surface_write_to_png(surface.get(), png_path.c_str());
    if (status != CAIRO_STATUS_SUCCESS) {
      throw UsageError(png_path + ": cannot write, got " + cairo_status_to_string(status));
    }
  }
}

}  // namespace tolgrasp::cli
