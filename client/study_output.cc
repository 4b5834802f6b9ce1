#include "client/study_output.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "client/chart.h"
#include "client/commands.h"

namespace tolgrasp::cli {
namespace {

using chart::Anchor;
using chart::Dash;
using chart::Marker;
using chart::Rgb;
using chart::Style;

// Shortest text that reads back to the same double (as the candidates CSV writes numbers).
std::string Exact(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// A CSV field: quoted when it holds a comma, quote or line break.
std::string Field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string F(const char* format, double value) { return chart::Format(format, value); }

std::string PartName(const std::string& name) { return name.empty() ? "(unnamed part)" : name; }

double Confidence(const v1::JobSpec& job) {
  return job.has_confidence() ? job.confidence() : kDefaultConfidence;
}

std::string UnitSuffix(const v1::JobSpec& job) {
  return job.part().unit().empty() ? "" : " [" + job.part().unit() + "]";
}

// Points that no other point beats: less (or equal) x and more y. Sorted by x, as a step line
// that holds its last value out to x_end.
void ParetoFront(const std::vector<double>& x, const std::vector<double>& y, double x_end,
                 std::vector<double>* fx, std::vector<double>* fy) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) order.push_back(i);
  }
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return x[a] != x[b] ? x[a] < x[b] : y[a] > y[b]; });
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i : order) {
    if (y[i] > best) {
      fx->push_back(x[i]);
      fy->push_back(y[i]);
      best = y[i];
    }
  }
  if (!fx->empty() && std::isfinite(x_end) && x_end > fx->back()) {
    fx->push_back(x_end);
    fy->push_back(fy->back());
  }
}

bool SameValue(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

// ------------------------------------------------------------------ bound (Fig. 12)

struct GroupLook {
  Style line;
  int order;
};

GroupLook LookOf(const std::string& group, std::size_t unknown_index) {
  if (group == "near_edge") return {{chart::Palette(0), 1, 2.4, Dash::kSolid}, 0};
  if (group == "other") return {{chart::Palette(1), 1, 2.2, Dash::kDashed}, 1};
  if (group == "com") return {{chart::Palette(2), 1, 2.6, Dash::kDotted}, 2};
  if (group == "all") return {{chart::Palette(3), 1, 2.2, Dash::kDashDot}, 3};
  if (group == "all_replanned") return {{chart::kBlack, 1, 1.1, Dash::kSolid}, 4};
  return {{chart::Palette(4 + unknown_index), 1, 1.8, Dash::kSolid}, 5};
}

std::string VertexList(const v1::GroupBound& g) {
  if (g.vertices_size() == 0) return "";
  if (g.vertices_size() > 4) return std::to_string(g.vertices_size()) + " vertices";
  std::string text = g.vertices_size() == 1 ? "vertex " : "vertices ";
  for (int i = 0; i < g.vertices_size(); ++i) {
    if (i > 0) text += ",";
    text += std::to_string(g.vertices(i));
  }
  return text;
}

}  // namespace

void WriteBoundCsv(std::ostream& out, const v1::BoundResult& result) {
  out << "group,sigma,q,q_lower,q_upper,successes,trials,searched\n";
  for (const v1::BoundCurve& curve : result.curve()) {
    for (const v1::BoundPoint& p : curve.points()) {
      out << Field(curve.group()) << ',' << Exact(p.sigma()) << ',' << Exact(p.q()) << ','
          << Exact(p.q_lower()) << ',' << Exact(p.q_upper()) << ',' << p.successes() << ','
          << p.trials() << ',' << (p.searched() ? 1 : 0) << '\n';
    }
  }
}

void WriteSweepCsv(std::ostream& out, const v1::SweepResult& result) {
  out << "filter,density,angles,sigma_scale,candidates,q_star,q_star_lower,best,"
         "wall_time_seconds,evaluations\n";
  for (const v1::SweepRow& r : result.rows()) {
    out << Exact(r.filter()) << ',' << Exact(r.density()) << ',' << r.angles() << ','
        << Exact(r.sigma_scale()) << ',' << r.candidates() << ',' << Exact(r.q_star()) << ','
        << Exact(r.q_star_lower()) << ',' << r.best() << ',' << Exact(r.wall_time_seconds()) << ','
        << r.evaluations() << '\n';
  }
}

void WriteTradeoffCsv(std::ostream& out, const v1::TradeoffResult& result) {
  out << "first_round,keep_fraction,eta_hat_mean,q_hat_expected,q_hat_worst\n";
  for (const v1::TradeoffCell& c : result.cells()) {
    out << c.first_round() << ',' << Exact(c.keep_fraction()) << ',' << Exact(c.eta_hat_mean())
        << ',' << Exact(c.q_hat_expected()) << ',' << Exact(c.q_hat_worst()) << '\n';
  }
}

namespace {

struct TiedGrasp {
  std::uint32_t index = 0;
  double q = 0, q_lower = 0;
};

// The tied grasps' Q under tolerance: result.tied_grasps when the result has them (every
// study result written by analysis/compare does); otherwise looked up by candidate index in
// `plan`, a toleranced plan of the whole part, in tied_indices order (nullptr: none).
std::vector<TiedGrasp> TiedGrasps(const v1::CompareResult& result, const v1::PlanResult* plan) {
  std::vector<TiedGrasp> tied;
  if (result.tied_grasps_size() > 0 || plan == nullptr) {
    for (const v1::CompareGrasp& g : result.tied_grasps()) {
      tied.push_back({g.index(), g.q(), g.q_lower()});
    }
    return tied;
  }
  std::map<std::uint32_t, const v1::CandidateResult*> by_index;
  for (const v1::CandidateResult& c : plan->candidates()) by_index[c.pose().index()] = &c;
  for (std::uint32_t index : result.tied_indices()) {
    const auto it = by_index.find(index);
    if (it == by_index.end()) {
      throw UsageError("compare: tied grasp " + std::to_string(index) +
                       " is not a candidate of the robust plan (" +
                       std::to_string(plan->candidates_size()) + " candidates)");
    }
    tied.push_back({index, it->second->q(), it->second->q_lower()});
  }
  return tied;
}

bool IsRobustBest(const v1::CompareResult& result, double q) {
  return q >= result.robust_best().q();
}

}  // namespace

void WriteCompareCsv(std::ostream& out, const v1::CompareResult& result,
                     const v1::PlanResult& robust_plan) {
  out << "index,q,q_lower,is_nominal_best,is_robust_best\n";
  for (const TiedGrasp& g : TiedGrasps(result, &robust_plan)) {
    out << g.index << ',' << Exact(g.q) << ',' << Exact(g.q_lower) << ','
        << (g.index == result.nominal_best().index() ? 1 : 0) << ','
        << (IsRobustBest(result, g.q) ? 1 : 0) << '\n';
  }
}

void PlotBound(const v1::BoundResult& result, const std::string& svg_path,
               const std::string& png_path) {
  chart::Figure fig;
  fig.title = "Tolerance bound: " + PartName(result.part_name()) + ", grasp " +
              std::to_string(result.grasp()) + (result.best() ? " (g*)" : "");
  const double confidence = Confidence(result.job());
  fig.subtitle.push_back(
      "Q of the grasp as one tolerance group's σ grows, the others at the part's own; Q at "
      "own tolerance " +
      F("%.3f", result.q_own()) + "; threshold " + F("%.3g", result.quality_threshold()) +
      "; bars: " + F("%.0f", 100 * confidence) + "% bounds of searched points; " +
      std::to_string(result.evaluations()) + " evaluations in " + std::to_string(result.jobs()) +
      " plans, " + F("%.1f", result.wall_time_seconds()) + " s");

  chart::Panel panel;
  const std::string unit = UnitSuffix(result.job());
  panel.x.label = "σ of the group's vertices / centre of mass" + unit;
  panel.x.floor = 0;
  panel.y.label = "Q (probability of force closure, lower bound)";
  panel.y.floor = 0;
  panel.y.ceiling = 1;

  // A top axis in multiples of the own sigma when every group shares one.
  double own = 0;
  bool shared = true;
  for (const v1::GroupBound& g : result.groups()) {
    if (!(g.own_sigma() > 0) || !std::isfinite(g.own_sigma())) continue;
    if (own == 0) {
      own = g.own_sigma();
    } else if (!SameValue(own, g.own_sigma())) {
      shared = false;
    }
  }
  if (own > 0 && shared) panel.x_top = chart::SecondaryAxis{"σ / the part's own σ", 1.0 / own};

  std::map<std::string, const v1::GroupBound*> bounds;
  for (const v1::GroupBound& g : result.groups()) bounds[g.group()] = &g;

  std::size_t unknown = 0;
  bool any_searched = false;
  std::vector<chart::Series> markers;
  for (const v1::BoundCurve& curve : result.curve()) {
    const bool is_known = curve.group() == "near_edge" || curve.group() == "other" ||
                          curve.group() == "com" || curve.group() == "all" ||
                          curve.group() == "all_replanned";
    const GroupLook look = LookOf(curve.group(), is_known ? 0 : unknown++);
    chart::Series grid, searched;
    grid.style = look.line;
    grid.style.marker = Marker::kCircle;
    grid.style.marker_size = curve.group() == "all_replanned" ? 1.8 : 2.4;
    searched.style = look.line;
    searched.style.line_width = 0;
    searched.style.marker = Marker::kCircle;
    searched.style.marker_size = 3.6;
    for (const v1::BoundPoint& p : curve.points()) {
      chart::Series& s = p.searched() ? searched : grid;
      s.x.push_back(p.sigma());
      s.y.push_back(p.q());
      s.y_lo.push_back(p.q_lower());
      s.y_hi.push_back(p.q_upper());
    }
    grid.y_lo.clear();
    grid.y_hi.clear();
    any_searched = any_searched || !searched.x.empty();

    // Legend: group, its vertices and own sigma, and where its bound is.
    std::string label = curve.group();
    const bool replanned = curve.group() == "all_replanned";
    const auto it = bounds.find(replanned ? "all" : curve.group());
    if (it != bounds.end()) {
      const v1::GroupBound& g = *it->second;
      const std::string vertices = replanned ? "" : VertexList(g);
      if (!vertices.empty()) label += " (" + vertices + ")";
      if (curve.group() == "com") label += " (centre of mass)";
      const double own_sigma = g.own_sigma();
      auto ratio = [&](double sigma) {
        return own_sigma > 0 ? " (" + F("%.3g", sigma / own_sigma) + "× own)" : std::string();
      };
      chart::Series bound;
      bound.style = look.line;
      bound.style.line_width = 0;
      bound.style.marker = Marker::kDiamond;
      bound.style.marker_size = 6;
      if (replanned) {
        label = "all, re-planned (Q*)";
        if (g.has_replanned_max_sigma()) {
          label += ": σ ≤ " + F("%.3g", g.replanned_max_sigma()) + ratio(g.replanned_max_sigma());
          bound.x.push_back(g.replanned_max_sigma());
          bound.y.push_back(g.has_replanned_q_at_bound() ? g.replanned_q_at_bound()
                                                         : result.quality_threshold());
        }
      } else if (!g.attainable()) {
        label += ": below threshold at σ = 0";
      } else if (!g.reached()) {
        label += ": not reached up to σ = " + F("%.3g", result.sigma_cap());
      } else {
        label += ": σ ≤ " + F("%.3g", g.max_sigma()) + ratio(g.max_sigma());
        bound.x.push_back(g.max_sigma());
        bound.y.push_back(g.q_at_bound());
      }
      if (!g.note().empty() && !replanned) fig.subtitle.push_back(curve.group() + ": " + g.note());
      if (!bound.x.empty()) markers.push_back(bound);
    }
    grid.label = label;
    if (grid.x.empty()) {  // only searched points: their dots carry the legend entry
      searched.label = label;
      grid.label.clear();
    }
    panel.series.push_back(std::move(grid));
    panel.series.push_back(std::move(searched));
  }
  for (chart::Series& m : markers) panel.series.push_back(std::move(m));
  if (any_searched) {
    chart::Series key;
    key.label = "searched (bisection) point";
    key.style = {chart::kGrey, 1, 0, Dash::kSolid, Marker::kCircle, 3.6};
    panel.series.push_back(key);
  }
  if (!markers.empty()) {
    chart::Series key;
    key.label = "bound: largest σ with Q ≥ threshold";
    key.style = {chart::kGrey, 1, 0, Dash::kSolid, Marker::kDiamond, 6};
    panel.series.push_back(key);
  }
  chart::RefLine threshold;
  threshold.value = result.quality_threshold();
  threshold.label = "threshold Q = " + F("%.3g", result.quality_threshold());
  threshold.style = {chart::Rgb{0.75, 0.1, 0.1}, 0.9, 1.2, Dash::kDashed};
  threshold.in_legend = true;
  panel.legend_below = true;
  fig.height = 640;
  panel.lines.push_back(threshold);
  panel.empty_message = "no curve points";
  fig.panels.push_back(std::move(panel));
  chart::WriteFigure(fig, svg_path, png_path);
}

// ------------------------------------------------------------------ compare

namespace {

const Rgb kNominalColor{0.85, 0.20, 0.15};
const Rgb kRobustColor{0.00, 0.55, 0.35};
const Rgb kTiedColor{0.62, 0.66, 0.72};

std::string CompareTitle(const v1::CompareResult& r) {
  std::string title = "Nominal vs robust g*: " + PartName(r.part_name()) + ": ";
  if (r.nominal_best_is_robust_best()) return title + "the nominal g* is also a robust g*";
  return title + "the nominal g* loses " + F("%.1f", 100 * r.drop()) + "% of Q*";
}

std::vector<std::string> CompareSubtitle(const v1::CompareResult& r) {
  return {
      std::to_string(r.tied()) + " grasps tie at nominal Q = " + F("%.3f", r.nominal_q()) +
          "; nominal g* = candidate " + std::to_string(r.nominal_best().index()) +
          ": Q under tolerance " + F("%.3f", r.nominal_best().q()) + "; robust g* = candidate " +
          std::to_string(r.robust_best().index()) + ": Q* = " + F("%.3f", r.robust_best().q()),
      "drop of the median tied grasp " + F("%.1f", 100 * r.drop_median()) + "%, of the worst " +
          F("%.1f", 100 * r.drop_worst()) + "%; " + F("%.0f", 100 * r.tied_robust_best_fraction()) +
          "% of the tied set is a robust g*; " + std::to_string(r.evaluations()) +
          " evaluations in " + std::to_string(r.jobs()) + " plans, " +
          F("%.1f", r.wall_time_seconds()) + " s"};
}

chart::RefLine Line(double value, const std::string& label, Rgb color, Dash dash) {
  chart::RefLine l;
  l.value = value;
  l.label = label;
  l.style = {color, 0.95, 1.5, dash};
  l.in_legend = true;
  return l;
}

// Without per-grasp Qs (a result written before tied_grasps existed): the summaries as bars.
void PlotCompareSummary(const v1::CompareResult& result, const std::string& svg_path,
                        const std::string& png_path) {
  chart::Figure fig;
  fig.title = CompareTitle(result);
  fig.subtitle = CompareSubtitle(result);
  chart::Panel panel;
  panel.y.label = "Q under the part's tolerance";
  panel.y.floor = 0;
  panel.y.ceiling = 1;
  panel.x.min = -0.6;
  panel.x.max = 4.6;
  struct Bar {
    const char* name;
    double q;
    Rgb color;
  };
  const Bar bars[] = {{"nominal g*", result.nominal_best().q(), kNominalColor},
                      {"worst tied", result.tied_worst_q(), kTiedColor},
                      {"median tied", result.tied_median_q(), kTiedColor},
                      {"mean tied", result.tied_mean_q(), kTiedColor},
                      {"robust g* (Q*)", result.robust_best().q(), kRobustColor}};
  for (std::size_t i = 0; i < std::size(bars); ++i) {
    const double x = static_cast<double>(i);
    chart::Series s;
    s.bars = true;
    s.bar_width = 0.62;
    s.style.color = bars[i].color;
    s.x = {x};
    s.y = {bars[i].q};
    panel.series.push_back(s);
    panel.x.ticks.emplace_back(x, bars[i].name);
    panel.notes.push_back({x, bars[i].q, F("%.3f", bars[i].q), chart::kBlack, Anchor::kCenter});
  }
  panel.lines.push_back(Line(result.robust_best().q(),
                             "Q* = " + F("%.3f", result.robust_best().q()), kRobustColor,
                             Dash::kSolid));
  panel.legend = false;
  panel.lines.back().in_legend = false;
  fig.panels.push_back(std::move(panel));
  chart::WriteFigure(fig, svg_path, png_path);
}

}  // namespace

void PlotCompare(const v1::CompareResult& result, const std::string& svg_path,
                 const std::string& png_path) {
  std::vector<TiedGrasp> tied = TiedGrasps(result, nullptr);
  if (tied.empty() && result.tied_indices_size() > 0) {
    PlotCompareSummary(result, svg_path, png_path);
    return;
  }
  std::stable_sort(tied.begin(), tied.end(),
                   [](const TiedGrasp& a, const TiedGrasp& b) { return a.q > b.q; });
  chart::Figure fig;
  fig.title = CompareTitle(result);
  fig.subtitle = CompareSubtitle(result);
  chart::Panel panel;
  panel.x.label = "tied grasps (nominal Q = " + F("%.3f", result.nominal_q()) +
                  "), sorted by Q under tolerance";
  panel.y.label = "Q under the part's tolerance";
  panel.y.floor = 0;
  panel.y.ceiling = 1;
  const double n = static_cast<double>(tied.size());
  panel.x.min = 0.4;
  panel.x.max = std::max(n, 1.0) + 0.6;
  chart::Series others, robust, nominal;
  others.bars = robust.bars = nominal.bars = true;
  others.bar_width = robust.bar_width = nominal.bar_width = tied.size() > 60 ? 1.0 : 0.8;
  others.style.color = kTiedColor;
  others.label = "tied grasp";
  robust.style.color = kRobustColor;
  robust.label = "a robust g* (Q = Q*)";
  nominal.style.color = kNominalColor;
  nominal.label = "nominal g* (candidate " + std::to_string(result.nominal_best().index()) + ")";
  for (std::size_t k = 0; k < tied.size(); ++k) {
    const double x = static_cast<double>(k + 1);
    chart::Series& s = tied[k].index == result.nominal_best().index() ? nominal
                       : IsRobustBest(result, tied[k].q)              ? robust
                                                                      : others;
    s.x.push_back(x);
    s.y.push_back(tied[k].q);
    if (&s == &nominal) {
      panel.notes.push_back({x, tied[k].q, "nominal g*", kNominalColor, Anchor::kCenter});
    }
  }
  if (tied.size() <= 30) {  // label every bar with its candidate index
    for (std::size_t k = 0; k < tied.size(); ++k) {
      panel.x.ticks.emplace_back(static_cast<double>(k + 1), std::to_string(tied[k].index));
    }
    panel.x.label = "tied grasps (candidate index; nominal Q = " + F("%.3f", result.nominal_q()) +
                    "), sorted by Q under tolerance";
  }
  if (others.x.empty()) others.label.clear();
  if (robust.x.empty()) robust.label.clear();
  if (nominal.x.empty()) nominal.label.clear();
  panel.series = {others, robust, nominal};
  if (tied.empty()) {
    panel.x.ticks = {{1.0, ""}};
    panel.lines.clear();
    panel.empty_message = "no tied grasps";
    fig.panels.push_back(std::move(panel));
    chart::WriteFigure(fig, svg_path, png_path);
    return;
  }
  panel.lines.push_back(Line(result.robust_best().q(),
                             "Q* = " + F("%.3f", result.robust_best().q()) +
                                 " (robust g*, candidate " +
                                 std::to_string(result.robust_best().index()) + ")",
                             kRobustColor, Dash::kSolid));
  panel.lines.push_back(Line(result.tied_median_q(),
                             "median tied " + F("%.3f", result.tied_median_q()), chart::kBlack,
                             Dash::kDashed));
  panel.lines.push_back(Line(result.tied_worst_q(),
                             "worst tied " + F("%.3f", result.tied_worst_q()), chart::kBlack,
                             Dash::kDotted));
  panel.empty_message = "no tied grasps";
  fig.panels.push_back(std::move(panel));
  chart::WriteFigure(fig, svg_path, png_path);
}

// ------------------------------------------------------------------ sweep (Table I)

void PlotSweep(const v1::SweepResult& result, const std::string& svg_path,
               const std::string& png_path) {
  chart::Figure fig;
  const auto& rows = result.rows();
  fig.title = "Sensitivity sweep: " + PartName(result.part_name()) + ", " +
              std::to_string(rows.size()) + (rows.size() == 1 ? " plan" : " plans");
  if (!rows.empty()) {
    int best = 0;
    for (int i = 1; i < rows.size(); ++i) {
      if (rows[i].q_star() > rows[best].q_star()) best = i;
    }
    const v1::SweepRow& b = rows[best];
    fig.title += "; best Q* = " + F("%.3f", b.q_star());
    fig.subtitle.push_back(
        "best at d_C = " + F("%g", b.filter()) + ", ρ = " + F("%g", b.density()) +
        ", |Φ| = " + std::to_string(b.angles()) + ", σ scale " + F("%g", b.sigma_scale()) + " (" +
        std::to_string(b.candidates()) + " candidates, g* = " + std::to_string(b.best()) +
        "); points: one plan each, line: mean Q* " +
        "per value, band: mean lower bound to mean Q*; " + std::to_string(result.jobs()) +
        " plans in " + F("%.1f", result.wall_time_seconds()) + " s");
  }
  // Every panel spans the same Q range: an invisible series holds its ends.
  chart::Series span;
  span.style.line_width = 0;
  for (const v1::SweepRow& r : rows) {
    span.x.push_back(std::numeric_limits<double>::quiet_NaN());
    span.y.push_back(r.q_star());
    span.x.push_back(std::numeric_limits<double>::quiet_NaN());
    span.y.push_back(r.q_star_lower());
  }
  const Rgb point_color = chart::Palette(0);
  const Rgb light{0.55, 0.75, 0.90};
  struct Parameter {
    const char* name;
    const char* label;
    double (*get)(const v1::SweepRow&);
    bool integer;
  };
  const Parameter parameters[] = {
      {"d_C", "d_C, filter (fraction of r_max)", [](const v1::SweepRow& r) { return r.filter(); },
       false},
      {"ρ", "ρ, contact sample density", [](const v1::SweepRow& r) { return r.density(); }, false},
      {"|Φ|", "|Φ|, approach angles",
       [](const v1::SweepRow& r) { return static_cast<double>(r.angles()); }, true},
      {"σ scale", "σ scale (× the part's tolerance)",
       [](const v1::SweepRow& r) { return r.sigma_scale(); }, false},
  };
  for (const Parameter& p : parameters) {
    std::map<double, std::vector<const v1::SweepRow*>> by_value;
    for (const v1::SweepRow& r : rows) {
      const double v = p.get(r);
      if (std::isfinite(v)) by_value[v].push_back(&r);
    }
    if (by_value.size() < 2) continue;
    chart::Panel panel;
    panel.title = std::string("Q* vs ") + p.name;
    panel.x.label = p.label;
    panel.y.label = "Q*";
    panel.y.floor = 0;
    panel.y.ceiling = 1;
    chart::Series points, mean;
    chart::Band band;
    points.label = "plan";
    points.style = {point_color, 0.55, 0, Dash::kSolid, Marker::kCircle, 3.4};
    mean.label = "mean Q*";
    mean.style = {point_color, 1, 2.0, Dash::kSolid, Marker::kSquare, 2.6};
    band.label = "mean lower bound";
    band.color = light;
    band.alpha = 0.35;
    for (const auto& [value, group] : by_value) {
      double q = 0, lower = 0;
      for (const v1::SweepRow* r : group) {
        points.x.push_back(value);
        points.y.push_back(r->q_star());
        q += r->q_star();
        lower += r->q_star_lower();
      }
      const double count = static_cast<double>(group.size());
      mean.x.push_back(value);
      mean.y.push_back(q / count);
      band.x.push_back(value);
      band.lo.push_back(lower / count);
      band.hi.push_back(q / count);
      if (p.integer) panel.x.ticks.emplace_back(value, F("%.0f", value));
    }
    panel.bands.push_back(band);
    panel.series = {span, points, mean};
    panel.legend_below = true;
    fig.panels.push_back(std::move(panel));
  }
  {
    chart::Panel panel;
    panel.title = "Q* vs wall time";
    panel.x.label = "plan wall time [s]";
    panel.x.floor = 0;
    panel.y.label = "Q*";
    panel.y.floor = 0;
    panel.y.ceiling = 1;
    chart::Series points, lower;
    points.label = "plan";
    points.style = {point_color, 0.7, 0, Dash::kSolid, Marker::kCircle, 3.4};
    lower.label = "lower bound";
    lower.style = {light, 1, 0, Dash::kSolid, Marker::kOpenCircle, 2.6};
    double t_min = std::numeric_limits<double>::infinity(), t_max = 0;
    for (const v1::SweepRow& r : rows) {
      points.x.push_back(r.wall_time_seconds());
      points.y.push_back(r.q_star());
      lower.x.push_back(r.wall_time_seconds());
      lower.y.push_back(r.q_star_lower());
      t_min = std::min(t_min, r.wall_time_seconds());
      t_max = std::max(t_max, r.wall_time_seconds());
    }
    // Log time when it spans more than a factor 20 (Table I: 12 s to 1550 s).
    panel.x.log = t_min > 0 && std::isfinite(t_max) && t_max / t_min > 20;
    chart::Series front;
    front.label = "best Q* within the time";
    front.step = true;
    front.style = {chart::kBlack, 0.8, 1.3, Dash::kDashed};
    ParetoFront(points.x, points.y, t_max, &front.x, &front.y);
    if (rows.size() < 2) front = chart::Series{};
    panel.series = {span, lower, front, points};
    panel.legend_below = true;
    panel.empty_message = "no plans";
    fig.panels.push_back(std::move(panel));
  }
  const std::size_t n = fig.panels.size();
  fig.columns = n <= 3 ? static_cast<int>(n) : n == 4 ? 2 : 3;
  if (n > 3) fig.height = 760;
  chart::WriteFigure(fig, svg_path, png_path);
}

// ------------------------------------------------------------------ tradeoff (Figs. 14, 15)

void PlotTradeoff(const v1::TradeoffResult& result, const std::string& svg_path,
                  const std::string& png_path) {
  chart::Figure fig;
  fig.width = 1000;
  fig.height = 600;
  fig.columns = 2;
  const auto& cells = result.cells();
  fig.title = "Adaptive tradeoff: " + PartName(result.part_name()) +
              ", N = " + std::to_string(result.perturbations()) + ", " +
              std::to_string(result.seeds_size()) + " seeds, " +
              std::to_string(result.candidates()) + " candidates";
  double q_full = 0;
  for (double q : result.q_star_full()) q_full += q;
  std::string subtitle =
      "Q-hat* = full-run Q of the grasp the schedule picks / full-run Q*; eta-hat = evaluations "
      "/ (N |G_1|)";
  if (result.q_star_full_size() > 0) {
    subtitle += "; mean full-run Q* " + F("%.3f", q_full / result.q_star_full_size());
  }
  // The cheapest schedule whose worst case still finds the best grasp.
  const v1::TradeoffCell* cheapest = nullptr;
  for (const v1::TradeoffCell& c : cells) {
    if (c.q_hat_worst() >= 1 - 1e-12 &&
        (!cheapest || c.eta_hat_mean() < cheapest->eta_hat_mean())) {
      cheapest = &c;
    }
  }
  if (cheapest) {
    subtitle += "; worst case reaches 1 at " + F("%.3g", 100 * cheapest->eta_hat_mean()) +
                "% of evaluations (M_1 = " + std::to_string(cheapest->first_round()) +
                ", R = " + F("%g", cheapest->keep_fraction()) + ")";
  } else if (!cells.empty()) {
    subtitle += "; no schedule reaches Q-hat* = 1 in the worst case";
  }
  subtitle += "; " + std::to_string(result.jobs()) + " plans in " +
              F("%.1f", result.wall_time_seconds()) + " s";
  fig.subtitle.push_back(subtitle);

  // Fig. 14.
  chart::Panel pareto;
  pareto.title = "Q-hat* vs evaluations (Fig. 14)";
  pareto.x.label = "grasp evaluations performed, % (100 eta-hat)";
  pareto.y.label = "Q-hat*";
  pareto.y.floor = 0;
  pareto.y.ceiling = 1;
  chart::Series expected, worst, expected_front, worst_front;
  expected.label = "expected (mean over seeds)";
  expected.style = {chart::kMagenta, 0.75, 0, Dash::kSolid, Marker::kCircle, 3.4};
  worst.label = "worst case (min over seeds)";
  worst.style = {chart::kBlack, 0.75, 0, Dash::kSolid, Marker::kOpenSquare, 3.2};
  double x_min = std::numeric_limits<double>::infinity(), x_max = 0;
  for (const v1::TradeoffCell& c : cells) {
    const double x = 100 * c.eta_hat_mean();
    expected.x.push_back(x);
    expected.y.push_back(c.q_hat_expected());
    worst.x.push_back(x);
    worst.y.push_back(c.q_hat_worst());
    if (std::isfinite(x)) {
      x_min = std::min(x_min, x);
      x_max = std::max(x_max, x);
    }
  }
  // eta-hat spans decades (M_1 = 1, R small: far under 1%; R = 1: 100%).
  pareto.x.log = x_min > 0 && x_max / x_min >= 10;
  expected_front.label = "Pareto front, expected";
  expected_front.step = true;
  expected_front.style = {chart::kMagenta, 1, 2.2, Dash::kSolid};
  worst_front.label = "Pareto front, worst case";
  worst_front.step = true;
  worst_front.style = {chart::kBlack, 1, 1.8, Dash::kDashed};
  ParetoFront(expected.x, expected.y, x_max, &expected_front.x, &expected_front.y);
  ParetoFront(worst.x, worst.y, x_max, &worst_front.x, &worst_front.y);
  pareto.series = {expected_front, worst_front, expected, worst};
  pareto.empty_message = "no schedules";
  fig.panels.push_back(std::move(pareto));

  // Fig. 15.
  chart::Panel grid;
  grid.title = "worst-case Q-hat* (colour), eta-hat (lines) (Fig. 15)";
  grid.x.label = "M_1, perturbations in the first round";
  grid.y.label = "R, fraction of candidates kept";
  std::set<std::uint32_t> m_values;
  std::set<double> r_values;
  for (const v1::TradeoffCell& c : cells) {
    m_values.insert(c.first_round());
    if (std::isfinite(c.keep_fraction())) r_values.insert(c.keep_fraction());
  }
  chart::HeatGrid heat;
  std::map<std::uint32_t, std::size_t> column_of;
  std::map<double, std::size_t> row_of;
  for (std::uint32_t m : m_values) {
    column_of[m] = heat.columns.size();
    heat.columns.push_back(std::to_string(m));
  }
  for (double r : r_values) {
    row_of[r] = heat.rows.size();
    heat.rows.push_back(F("%g", r));
  }
  heat.value.assign(heat.rows.size(), std::vector<std::optional<double>>(heat.columns.size()));
  heat.contour_field = heat.value;
  double eta_min = std::numeric_limits<double>::infinity(), eta_max = -eta_min, q_max = 1;
  for (const v1::TradeoffCell& c : cells) {
    if (!std::isfinite(c.keep_fraction())) continue;
    const std::size_t i = row_of[c.keep_fraction()], j = column_of[c.first_round()];
    if (std::isfinite(c.q_hat_worst())) {
      heat.value[i][j] = c.q_hat_worst();
      q_max = std::max(q_max, c.q_hat_worst());
    }
    if (std::isfinite(c.eta_hat_mean())) {
      heat.contour_field[i][j] = c.eta_hat_mean();
      eta_min = std::min(eta_min, c.eta_hat_mean());
      eta_max = std::max(eta_max, c.eta_hat_mean());
    }
  }
  heat.vmax = q_max;  // Q-hat* = 1: the best grasp found; the colour scale ends there
  heat.value_format = "%.2f";
  heat.colorbar_label = "worst-case Q-hat*";
  if (eta_min < eta_max) {
    for (double level : chart::NiceTicks(eta_min, eta_max, 5)) {
      if (level > eta_min && level < eta_max) heat.contour_levels.push_back(level);
    }
  }
  heat.contour_format = "%g";
  grid.heat = std::move(heat);
  grid.empty_message = "no schedules";
  fig.panels.push_back(std::move(grid));
  chart::WriteFigure(fig, svg_path, png_path);
}

}  // namespace tolgrasp::cli
