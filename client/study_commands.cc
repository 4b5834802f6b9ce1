// The paper's analyses as commands (analysis/): bound, compare, sweep, tradeoff. Each parses
// its flags into a base job and study options, picks a runner (in-process, or a coordinator
// with --coordinator, where the study's jobs run concurrently), runs the study and writes its
// result message as JSON, a CSV and an SVG/PNG plot (client/study_output.h).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/bound.h"
#include "analysis/compare.h"
#include "analysis/sweep.h"
#include "analysis/tradeoff.h"
#include "client/commands.h"
#include "client/coordinator_runner.h"
#include "client/plan_options.h"
#include "client/progress_bar.h"
#include "client/result_output.h"
#include "client/study_output.h"

namespace tolgrasp::cli {
namespace {

std::atomic<bool> g_study_cancel{false};
extern "C" void OnStudyInterrupt(int /*signal*/) { g_study_cancel.store(true); }

// Restores the default SIGINT/SIGTERM handling when a study ends, however it ends.
struct InterruptScope {
  InterruptScope() {
    g_study_cancel.store(false);
    std::signal(SIGINT, OnStudyInterrupt);
    std::signal(SIGTERM, OnStudyInterrupt);
  }
  ~InterruptScope() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
};

// What every study command shares: the job, where to run it, what to write.
struct StudyFlags {
  JobFlags job;
  std::string coordinator;  // empty: run in this process
  double timeout_seconds = 30;
  int threads = 0;
  std::string out_path, csv_path, svg_path, png_path;
  bool quiet = false;
};

void AddStudyFlags(CLI::App* command, StudyFlags* flags) {
  AddJobFlags(command, &flags->job);
  command->add_option("--coordinator,-c", flags->coordinator,
                      "Run the study's jobs on this coordinator HOST:PORT, as one concurrent "
                      "batch per step (default: in this process)");
  command
      ->add_option("--timeout", flags->timeout_seconds,
                   "With --coordinator: deadline of each call, seconds (default 30)")
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--threads,-t", flags->threads,
                   "Local threads (default: all cores); the result does not depend on it")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--out,-o", flags->out_path, "Write the study result (JSON) to this file");
  command->add_option("--csv", flags->csv_path, "Write the study's table as CSV to this file");
  command->add_option("--svg", flags->svg_path, "Write the study's plot as SVG to this file");
  command->add_option("--png", flags->png_path, "Write the study's plot as PNG to this file");
  command->add_flag("--quiet,-q", flags->quiet, "No progress and no table");
}

// Replaces a job flag that a study takes as a list (sweep's --density 1.5,4,20, ...).
void RemoveJobFlag(CLI::App* command, const std::string& name) {
  command->remove_option(command->get_option(name));
}

std::unique_ptr<analysis::JobRunner> MakeRunner(const StudyFlags& flags) {
  if (flags.coordinator.empty()) {
    return std::make_unique<analysis::LocalJobRunner>(LocalThreads(flags.threads),
                                                      &g_study_cancel);
  }
  RemoteFlags remote;
  remote.coordinator = flags.coordinator;
  remote.timeout_seconds = flags.timeout_seconds;
  return std::make_unique<CoordinatorJobRunner>(remote, "tolgrasp study", &g_study_cancel);
}

// A study's Status as the CLI's exit codes: bad input 2, anything else 1.
template <typename T>
T OrThrow(Result<T> result, const std::string& command) {
  if (result.ok()) return std::move(result).value();
  const Status& s = result.status();
  if (g_study_cancel.load()) throw RuntimeFailure(command + ": cancelled");
  if (s.code() == Status::Code::kInvalidArgument || s.code() == Status::Code::kResourceExhausted) {
    throw UsageError(command + ": " + s.message());
  }
  throw RuntimeFailure(command + ": " + s.message());
}

template <typename Writer>
void WriteCsvFile(const std::string& path, Writer write) {
  if (path.empty()) return;
  std::ostringstream text;
  write(text);
  WriteTextFile(path, text.str());
}

void WriteJsonFile(const std::string& path, const google::protobuf::Message& message) {
  if (!path.empty()) WriteTextFile(path, ToJson(message));
}

// Prints the study's table (unless --quiet) and writes its files: the result JSON, the CSV
// and the plot, each only if asked for.
template <typename Message, typename Print, typename Csv, typename Plot>
void DeliverStudy(const StudyFlags& study, const Message& result, Print print, Csv csv,
                  Plot plot) {
  if (!study.quiet) print(result);
  WriteJsonFile(study.out_path, result);
  WriteCsvFile(study.csv_path, [&](std::ostream& out) { csv(out, result); });
  if (!study.svg_path.empty() || !study.png_path.empty()) {
    plot(result, study.svg_path, study.png_path);
  }
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

std::string Pad(const std::string& text, std::size_t width) {
  return text.size() >= width ? text + " " : text + std::string(width - text.size(), ' ');
}

// ------------------------------------------------------------------------------ bound

struct BoundCommand {
  StudyFlags study;
  double quality = 0;
  std::optional<std::uint32_t> grasp;
  bool best = false;
  std::vector<std::string> groups;
  bool no_replan = false;
  double sigma_cap = 0;
  double precision = 0.01;
  std::uint32_t grid = 8;
};

void PrintBound(const v1::BoundResult& r) {
  std::cout << "tolerance bounds for Q >= " << Fixed(r.quality_threshold(), 3) << " of grasp "
            << r.grasp() << (r.best() ? " (g* at the part's own tolerance)" : "") << ", Q "
            << Fixed(r.q_own(), 3) << " at the part's own tolerance\n";
  std::cout << Pad("group", 11) << Pad("own sigma", 11) << Pad("max sigma", 11)
            << Pad("x own", 8) << Pad("Q at bound [95% CI]", 24) << Pad("above", 11)
            << Pad("Q above", 9) << "evaluations\n";
  for (const v1::GroupBound& g : r.groups()) {
    if (g.note().rfind("not applicable", 0) == 0) {
      std::cout << Pad(g.group(), 11) << "n/a: " << g.note() << "\n";
      continue;
    }
    const std::string ratio =
        g.own_sigma() > 0 ? Fixed(g.max_sigma() / g.own_sigma(), 2) : std::string("-");
    std::cout << Pad(g.group(), 11) << Pad(Fixed(g.own_sigma(), 4), 11)
              << Pad(Fixed(g.max_sigma(), 4) + (g.reached() ? "" : "+"), 11) << Pad(ratio, 8)
              << Pad(Fixed(g.q_at_bound(), 3) + " [" + Fixed(g.q_at_bound_lower(), 3) + ", " +
                         Fixed(g.q_at_bound_upper(), 3) + "]",
                     24)
              << Pad(g.sigma_above() > 0 ? Fixed(g.sigma_above(), 4) : "-", 11)
              << Pad(g.sigma_above() > 0 ? Fixed(g.q_above_bound(), 3) : "-", 9)
              << g.evaluations() << "\n";
    if (g.has_replanned_max_sigma()) {
      std::cout << Pad("  replanned", 22) << Pad(Fixed(g.replanned_max_sigma(), 4), 19)
                << Pad("Q* " + Fixed(g.replanned_q_at_bound(), 3) + " (g* " +
                           std::to_string(g.replanned_best()) + ")",
                       35)
                << g.replanned_evaluations() << "\n";
    }
    if (!g.note().empty()) std::cout << "  " << g.group() << ": " << g.note() << "\n";
  }
  std::cout << r.jobs() << " plans, " << r.evaluations() << " grasp evaluations, "
            << Fixed(r.wall_time_seconds(), 2) << " s (" << r.runner() << ")\n";
}

void RunBoundCommand(const BoundCommand& command) {
  if (command.best && command.grasp) {
    throw UsageError("bound: give --grasp I or --best, not both, got --grasp " +
                     std::to_string(*command.grasp) + " and --best");
  }
  analysis::BoundOptions options;
  options.quality_threshold = command.quality;
  options.grasp = command.grasp;
  if (!command.groups.empty()) {
    options.groups.clear();
    for (const std::string& name : command.groups) {
      std::optional<analysis::ToleranceGroup> g = analysis::ParseToleranceGroup(name);
      if (!g) throw UsageError("--groups: expected near_edge, other, com or all, got '" + name + "'");
      options.groups.push_back(*g);
    }
  }
  options.replan = !command.no_replan;
  options.sigma_cap = command.sigma_cap;
  options.relative_precision = command.precision;
  options.grid_points = command.grid;
  const bool quiet = command.study.quiet;
  options.progress = [quiet](const std::string& line) {
    if (!quiet) std::cerr << "tolgrasp bound: " << line << "\n";
  };
  const v1::JobSpec spec = BuildJobSpec(command.study.job);
  std::unique_ptr<analysis::JobRunner> runner = MakeRunner(command.study);
  InterruptScope interrupts;
  const v1::BoundResult result = OrThrow(analysis::RunBound(spec, options, *runner), "bound");
  DeliverStudy(command.study, result, PrintBound, WriteBoundCsv, PlotBound);
}

// ------------------------------------------------------------------------------ compare

void PrintCompare(const v1::CompareResult& r) {
  std::cout << "nominal vs toleranced planning of " << r.part_name() << "\n"
            << "  robust g* (planned under tolerance):  grasp " << r.robust_best().index()
            << ", Q " << Fixed(r.robust_best().q(), 3) << "\n"
            << "  nominal g* (planned on the nominal part): grasp " << r.nominal_best().index()
            << ", Q under tolerance " << Fixed(r.nominal_best().q(), 3) << "\n"
            << "  drop " << Fixed(100 * r.drop(), 1) << "% (1 - nominal/robust)\n"
            << "  " << r.tied() << " grasps tied on the nominal part at Q "
            << Fixed(r.nominal_q(), 3) << ": under tolerance median " << Fixed(r.tied_median_q(), 3)
            << " (drop " << Fixed(100 * r.drop_median(), 1) << "%), worst "
            << Fixed(r.tied_worst_q(), 3) << " (drop " << Fixed(100 * r.drop_worst(), 1)
            << "%), mean " << Fixed(r.tied_mean_q(), 3) << "; "
            << Fixed(100 * r.tied_robust_best_fraction(), 1) << "% of them are a robust best\n"
            << (r.note().empty() ? std::string() : "  note: " + r.note() + "\n")
            << r.jobs() << " plans, " << r.evaluations() << " grasp evaluations, "
            << Fixed(r.wall_time_seconds(), 2) << " s (" << r.runner() << ")\n";
}

void RunCompareCommand(const StudyFlags& study) {
  const v1::JobSpec spec = BuildJobSpec(study.job);
  std::unique_ptr<analysis::JobRunner> runner = MakeRunner(study);
  InterruptScope interrupts;
  const analysis::CompareOutput out = OrThrow(analysis::RunCompare(spec, *runner), "compare");
  DeliverStudy(
      study, out.result, PrintCompare,
      [&](std::ostream& o, const v1::CompareResult& r) { WriteCompareCsv(o, r, out.tied_evaluation); },
      [](const v1::CompareResult& r, const std::string& svg, const std::string& png) {
        PlotCompare(r, svg, png);
      });
}

// ------------------------------------------------------------------------------ sweep

struct SweepCommand {
  StudyFlags study;
  // Empty: that dimension keeps the job's own value (sweep.h).
  std::vector<double> filters, densities, scales;
  std::vector<std::uint32_t> angles;
};

void PrintSweep(const v1::SweepResult& r) {
  std::cout << Pad("filter", 8) << Pad("density", 9) << Pad("angles", 8) << Pad("scale", 7)
            << Pad("cands", 7) << Pad("Q*", 7) << Pad("Q*_lower", 10) << Pad("g*", 6)
            << Pad("time s", 9) << "evaluations\n";
  for (const v1::SweepRow& row : r.rows()) {
    std::cout << Pad(Fixed(row.filter(), 3), 8) << Pad(Fixed(row.density(), 2), 9)
              << Pad(std::to_string(row.angles()), 8) << Pad(Fixed(row.sigma_scale(), 2), 7)
              << Pad(std::to_string(row.candidates()), 7) << Pad(Fixed(row.q_star(), 3), 7)
              << Pad(Fixed(row.q_star_lower(), 3), 10) << Pad(std::to_string(row.best()), 6)
              << Pad(Fixed(row.wall_time_seconds(), 3), 9) << row.evaluations() << "\n";
  }
  std::cout << r.jobs() << " plans, " << Fixed(r.wall_time_seconds(), 2) << " s (" << r.runner()
            << ")\n";
}

void RunSweepCommand(const SweepCommand& command) {
  analysis::SweepOptions options;
  options.filters = command.filters;
  options.densities = command.densities;
  options.angles = command.angles;
  options.sigma_scales = command.scales;
  ProgressBar bar("sweep", "plans", command.study.quiet);
  options.progress = [&bar](std::size_t done, std::size_t total) { bar.Update(done, total); };
  const v1::JobSpec spec = BuildJobSpec(command.study.job);
  std::unique_ptr<analysis::JobRunner> runner = MakeRunner(command.study);
  InterruptScope interrupts;
  const v1::SweepResult result = OrThrow(analysis::RunSweep(spec, options, *runner), "sweep");
  bar.Finish();
  DeliverStudy(command.study, result, PrintSweep, WriteSweepCsv, PlotSweep);
}

// ------------------------------------------------------------------------------ tradeoff

struct TradeoffCommand {
  StudyFlags study;
  std::vector<std::uint64_t> first_rounds{1, 2, 5, 10, 20};
  std::vector<double> keep_fractions{0.0015, 0.01, 0.05, 0.1, 0.2};
  std::uint32_t seeds = 3;
};

void PrintTradeoff(const v1::TradeoffResult& r) {
  std::cout << "adaptive trade-off on " << r.part_name() << ": N " << r.perturbations() << ", "
            << r.candidates() << " candidates, " << r.seeds_size() << " seed(s)\n";
  std::cout << Pad("M_1", 6) << Pad("R", 9) << Pad("eta_hat", 10) << Pad("Q_hat exp", 11)
            << "Q_hat worst\n";
  for (const v1::TradeoffCell& c : r.cells()) {
    std::cout << Pad(std::to_string(c.first_round()), 6) << Pad(Fixed(c.keep_fraction(), 4), 9)
              << Pad(Fixed(c.eta_hat_mean(), 4), 10) << Pad(Fixed(c.q_hat_expected(), 3), 11)
              << Fixed(c.q_hat_worst(), 3) << "\n";
  }
  std::cout << r.jobs() << " plans, " << Fixed(r.wall_time_seconds(), 2) << " s (" << r.runner()
            << ")\n";
}

void RunTradeoffCommand(const TradeoffCommand& command) {
  analysis::TradeoffOptions options;
  options.first_rounds = command.first_rounds;
  options.keep_fractions = command.keep_fractions;
  options.seeds = command.seeds;
  ProgressBar bar("tradeoff", "plans", command.study.quiet);
  options.progress = [&bar](std::size_t done, std::size_t total) { bar.Update(done, total); };
  const v1::JobSpec spec = BuildJobSpec(command.study.job);
  std::unique_ptr<analysis::JobRunner> runner = MakeRunner(command.study);
  InterruptScope interrupts;
  const v1::TradeoffResult result =
      OrThrow(analysis::RunTradeoff(spec, options, *runner), "tradeoff");
  bar.Finish();
  DeliverStudy(command.study, result, PrintTradeoff, WriteTradeoffCsv, PlotTradeoff);
}

}  // namespace

void AddStudyCommands(CLI::App& app) {
  {
    auto command = std::make_shared<BoundCommand>();
    CLI::App* bound = app.add_subcommand(
        "bound", "Tolerance bounds: the largest sigma of each tolerance group that keeps a "
                 "grasp's Q >= a threshold (Section V-E, Fig. 12)");
    bound->footer(
        "Groups: near_edge (the two ends of the edge jaw 1 is pushed against), other (every "
        "other vertex), com (the centre of mass), all (every vertex; also re-planned: the "
        "largest sigma at which Q* of any grasp stays >= the threshold). Each group's sigma is "
        "searched with the others at the part's own tolerance, by bracketing and bisection on "
        "common random numbers, then checked at 1.25x the bound. Exit codes: 0 ok, 1 failure, "
        "2 bad input.\n"
        "Example: tolgrasp bound examples/parts/rectangle.json --quality 0.9 --best "
        "--out bound.json --csv bound.csv --svg bound.svg");
    AddStudyFlags(bound, &command->study);
    bound->add_option("--quality,-Q", command->quality, "Threshold on Q, in (0, 1]")->required();
    bound->add_option("--grasp", command->grasp, "Candidate index of the grasp to bound");
    bound->add_flag("--best", command->best,
                    "Bound g* of the part at its own tolerance (the default)");
    bound
        ->add_option("--groups", command->groups,
                     "Groups to bound, comma separated (default near_edge,other,com,all)")
        ->delimiter(',');
    bound->add_flag("--no-replan", command->no_replan,
                    "Skip the re-planned bound of the all group (a full plan per step)");
    bound->add_option("--sigma-cap", command->sigma_cap,
                      "Never search above this sigma, part units (default r_max / 2)");
    bound->add_option("--precision", command->precision,
                      "Stop bisecting when the bracket is within this fraction (default 0.01)");
    bound->add_option("--grid", command->grid,
                      "Regular grid points per curve, up to 2x the bound (default 8)");
    bound->callback([command] { RunBoundCommand(*command); });
  }
  {
    auto command = std::make_shared<StudyFlags>();
    CLI::App* compare = app.add_subcommand(
        "compare", "Nominal vs toleranced planning: the quality lost by ignoring shape "
                   "uncertainty (Section V-B)");
    compare->footer(
        "Plans the nominal part (zero tolerance) and the toleranced part on the same "
        "candidates, and evaluates the nominal planner's choices under the tolerance on the "
        "same perturbations: nominal_best (its g*), the median and the worst of the grasps "
        "tied on the nominal part, and drop = 1 - nominal_best.q / robust_best.q.\n"
        "Example: tolgrasp compare examples/parts/l_bracket.json --out compare.json");
    AddStudyFlags(compare, command.get());
    compare->callback([command] { RunCompareCommand(*command); });
  }
  {
    auto command = std::make_shared<SweepCommand>();
    CLI::App* sweep = app.add_subcommand(
        "sweep", "Sensitivity of Q* to d_C, rho, |Phi| and the tolerance (Table I): one plan "
                 "per combination");
    sweep->footer(
        "Each row equals `tolgrasp plan` with the same --filter, --density, --angles and "
        "--sigma-scale.\n"
        "Example: tolgrasp sweep part.json --filter 0,0.09 --density 1.5,4,20 --angles 5,15 "
        "--out sweep.json --csv sweep.csv --svg sweep.svg");
    AddStudyFlags(sweep, &command->study);
    for (const char* name : {"--filter", "--density", "--angles", "--sigma-scale"}) {
      RemoveJobFlag(sweep, name);
    }
    sweep->add_option("--filter", command->filters, "d_C values (default: the job's own)")
        ->delimiter(',');
    sweep->add_option("--density", command->densities, "rho values (default: the job's own)")
        ->delimiter(',');
    sweep->add_option("--angles", command->angles, "|Phi| values, odd (default: the job's own)")
        ->delimiter(',');
    sweep
        ->add_option("--sigma-scale", command->scales,
                     "Tolerance scale values (default: the job's own, 1)")
        ->delimiter(',');
    sweep->callback([command] { RunSweepCommand(*command); });
  }
  {
    auto command = std::make_shared<TradeoffCommand>();
    CLI::App* tradeoff = app.add_subcommand(
        "tradeoff", "Adaptive schedule trade-off: evaluations vs quality over (M_1, R) "
                    "(Figs. 14-15)");
    tradeoff->footer(
        "For each first-round size M_1 and keep fraction R, runs the schedule [M_1, N - M_1] "
        "on each seed next to the full non-adaptive run and reports eta_hat (evaluations "
        "performed / N |G_1|) and Q_hat* (full-run Q of the picked grasp / full-run Q*), "
        "expected (mean) and worst over seeds.\n"
        "Example: tolgrasp tradeoff part.json --first-round 1,2,5,10,20 --keep-fraction "
        "0.0015,0.01,0.05,0.1,0.2 --seeds 3 --out tradeoff.json --svg tradeoff.svg");
    AddStudyFlags(tradeoff, &command->study);
    RemoveJobFlag(tradeoff, "--keep-fraction");
    RemoveJobFlag(tradeoff, "--rounds");
    tradeoff
        ->add_option("--first-round", command->first_rounds,
                     "M_1 values, perturbations in the first round (default 1,2,5,10,20)")
        ->delimiter(',')
        ->check(CLI::Validator(
            [](std::string& value) -> std::string {
              const bool digits = !value.empty() && value.find_first_not_of("0123456789") ==
                                                        std::string::npos;
              if (digits && value.find_first_not_of('0') != std::string::npos) return "";
              return "first_round: each M_1 must be a whole number of perturbations >= 1, got '" +
                     value + "'";
            },
            "M_1 >= 1"));
    tradeoff
        ->add_option("--keep-fraction", command->keep_fractions,
                     "R values, in (0, 1] (default 0.0015,0.01,0.05,0.1,0.2)")
        ->delimiter(',');
    tradeoff->add_option("--seeds", command->seeds,
                         "Seeds per cell: the job's seed and the next ones (default 3)");
    tradeoff->callback([command] { RunTradeoffCommand(*command); });
  }
}

}  // namespace tolgrasp::cli
