// CSV files and plots of the four studies (`tolgrasp bound|compare|sweep|tradeoff`, results in
// proto/tolgrasp.proto "Studies"). CSVs have one header line, then rows, numbers in shortest
// round-trip form, booleans as 0/1. Plots are drawn with client/chart.h at 900 x 600 px.
#pragma once

#include <ostream>
#include <string>

#include "proto/convert.h"

namespace tolgrasp::cli {

// bound: group,sigma,q,q_lower,q_upper,successes,trials,searched
// One row per curve point, groups in result order, points in curve order (ascending sigma).
void WriteBoundCsv(std::ostream& out, const v1::BoundResult& result);

// compare: index,q,q_lower,is_nominal_best,is_robust_best
// One row per tied grasp, from result.tied_grasps (its order); a result without them (older
// files) takes Q and q_lower from `robust_plan`, a toleranced plan of the whole part, by
// candidate index in tied_indices order (UsageError if one is missing). is_nominal_best: the
// nominal g*; is_robust_best: Q >= Q* (a robust g*, the set tied_robust_best_fraction counts).
void WriteCompareCsv(std::ostream& out, const v1::CompareResult& result,
                     const v1::PlanResult& robust_plan);

// sweep: filter,density,angles,sigma_scale,candidates,q_star,q_star_lower,best,
// wall_time_seconds,evaluations -- one row per SweepRow.
void WriteSweepCsv(std::ostream& out, const v1::SweepResult& result);

// tradeoff: first_round,keep_fraction,eta_hat_mean,q_hat_expected,q_hat_worst -- one row per cell.
void WriteTradeoffCsv(std::ostream& out, const v1::TradeoffResult& result);

// Plots. Either path may be empty (skip that format). Throw RuntimeFailure naming the path if
// it cannot be written. Empty or degenerate results draw a labelled empty panel.

// The paper's Fig. 12: Q of the grasp against sigma (part units; a top axis in sigma / own
// sigma when the groups share one) per tolerance group: near_edge solid, other dashed, com
// dotted, all dash-dot, all_replanned thin. Grid points as lines, searched points as dots
// with their q_lower..q_upper bars, the threshold as a horizontal line, each group's bound
// max_sigma as a diamond.
void PlotBound(const v1::BoundResult& result, const std::string& svg_path,
               const std::string& png_path);

// Nominal vs robust g*: one bar per tied grasp (result.tied_grasps), its Q under tolerance,
// sorted descending; the nominal g* red, robust g*s (Q = Q*) green; lines at Q*, the median
// and the worst; the drop in the title. A result without tied_grasps draws its summaries
// (nominal g*, worst, median, mean, Q*) as five bars instead.
void PlotCompare(const v1::CompareResult& result, const std::string& svg_path,
                 const std::string& png_path);

// Table I as small multiples: Q* (points; q_star_lower lighter) against each swept parameter
// with more than one value, the mean per value as a line, and Q* against the plan's wall time.
void PlotSweep(const v1::SweepResult& result, const std::string& svg_path,
               const std::string& png_path);

// The paper's Figs. 14 and 15: Q-hat* (expected and worst case over seeds) against percent of
// grasp evaluations with both Pareto fronts as step lines; and the (M_1, R) grid coloured by
// the worst-case Q-hat* with its value printed and contours of eta-hat.
void PlotTradeoff(const v1::TradeoffResult& result, const std::string& svg_path,
                  const std::string& png_path);

}  // namespace tolgrasp::cli
