// The commands that run in this process: plan (the whole Monte Carlo on local cores),
// explain (what happened to one grasp on one perturbation) and render (whisker diagrams).
#include <atomic>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "client/commands.h"
#include "client/explain.h"
#include "client/plan_options.h"
#include "client/progress_bar.h"
#include "client/render.h"
#include "client/result_output.h"
#include "client/trace_plot.h"
#include "core/planner.h"
#include "core/tolerance.h"

namespace tolgrasp::cli {
namespace {

// Set by SIGINT/SIGTERM; the planner polls it between perturbations and stops cleanly.
std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free, "used from a signal handler");

extern "C" void OnInterrupt(int /*signal*/) { g_cancel.store(true); }

struct PlanCommand {
  JobFlags job;
  OutputFlags output;
  int threads = 0;
};

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

// Above this share of unphysical samples, plan says so: Q is then dominated by the tolerance
// model's rejections rather than by the grasps (a few percent is normal for thin features).
constexpr double kRejectedWarningFraction = 0.05;

// One line for the console: which tolerance the plan uses (the default is the paper's preset,
// which users should notice).
std::string DescribeTolerance(const ResolvedJob& job) {
  const v1::Tolerance& t = job.spec.part().tolerance();
  std::string text;
  switch (t.preset()) {
    case v1::Tolerance::PRESET_PAPER: {
      const double r_max = job.model.part.outline.MaxRadius();
      text = "paper preset (vertex sigma " +
             Fixed(std::sqrt(kPaperVertexVarianceFactor * r_max), 3) + ", C sigma " +
             Fixed(std::sqrt(kPaperComVarianceFactor * r_max), 3) + " part units)";
      break;
    }
    case v1::Tolerance::PRESET_NONE:
      text = "none (every perturbation is the nominal part)";
      break;
    default:
      text = t.iso2768() != v1::Tolerance::ISO2768_UNSPECIFIED
                 ? "ISO 2768-" +
                       std::string(1, static_cast<char>(std::tolower(static_cast<unsigned char>(
                                          v1::Tolerance::Iso2768_Name(t.iso2768()).back())))) +
                       " (vertex sigma " +
                       Fixed(std::sqrt(job.model.tolerance.vertex_covariance[0](0, 0)), 4) + ")"
             : t.has_profile_tolerance()
                 ? "profile tolerance " + Fixed(t.profile_tolerance(), 4) +
                       " (sigma " + Fixed(t.profile_tolerance() / 6, 4) + " along vertex normals)"
             : t.has_vertex_covariance() ? std::string("vertex covariance")
                                         : "vertex sigma " + Fixed(t.vertex_sigma(), 4);
      text += t.has_com_covariance() ? std::string(", C covariance")
                                     : ", C sigma " + Fixed(t.com_sigma(), 4);
      if (t.vertex_overrides_size() > 0) {
        text += ", " + std::to_string(t.vertex_overrides_size()) + " vertex override(s)";
      }
  }
  if (t.com_at_centroid()) text += ", C at each perturbation's centroid";
  return text;
}

void RunPlan(const PlanCommand& command) {
  JobFlags flags = command.job;
  flags.trace = flags.trace || !command.output.trace_path.empty();  // --trace FILE records it
  const ResolvedJob job = ResolveOrThrow(BuildJobSpec(flags));
  const int threads = LocalThreads(command.threads);
  if (!command.output.quiet) {
    std::cerr << "tolgrasp plan: " << (job.spec.part().name().empty() ? "part" : job.spec.part().name())
              << ": " << job.model.part.outline.size() << " vertices, "
              << job.model.candidates.size() << " candidate grasps, "
              << job.spec.perturbations() << " perturbations in "
              << job.schedule.perturbations_per_round.size() << " round(s), " << threads
              << " threads\n";
    std::cerr << "tolerance: " << DescribeTolerance(job) << "\n";
  }

  ProgressBar bar("plan", "perturbations", command.output.quiet);
  g_cancel.store(false);
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  LocalPlanOptions options;
  options.threads = threads;
  options.cancel = &g_cancel;
  const std::size_t rounds = job.schedule.perturbations_per_round.size();
  options.progress = [&bar, rounds](const PlanProgress& p) {
    if (p.confirmation) {
      bar.Update(p.perturbations_done, p.perturbations_total,
                 "confirming the top " + std::to_string(p.active) + " on fresh perturbations");
      return;
    }
    bar.Update(p.perturbations_done, p.perturbations_total,
               "round " + std::to_string(p.round + 1) + "/" + std::to_string(rounds) + ", " +
                   std::to_string(p.active) + " active" +
                   (p.q_star > 0 ? ", Q* " + Fixed(p.q_star, 3) : std::string()));
  };
  Result<LocalPlanOutput> planned = PlanLocal(job.model, job.schedule, options);
  bar.Finish();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (!planned.ok()) {
    if (g_cancel.load()) throw RuntimeFailure("plan: cancelled");
    throw RuntimeFailure("plan: " + planned.status().message());
  }
  v1::PlanResult result =
      MakePlanResult(job, planned->summary, planned->wall_time_seconds, "local");
  result.set_threads(static_cast<std::uint32_t>(threads));
  result.set_workers(0);
  if (!command.output.quiet) {
    PrintResultTable(std::cout, result, command.output.top);
    const double rejected = result.perturbations_evaluated() == 0
                                ? 0.0
                                : static_cast<double>(result.perturbations_rejected()) /
                                      static_cast<double>(result.perturbations_evaluated());
    if (rejected > kRejectedWarningFraction) {
      std::cerr << "tolgrasp plan: note: " << Fixed(100 * rejected, 1)
                << "% of the perturbations were unphysical (self-intersecting, or C outside "
                   "the hull) and count as failures for every grasp; the tolerance may be too "
                   "large for this part\n";
    }
  }
  WriteResultFiles(command.output, result);
}

struct RenderCommand {
  std::string result_path;
  std::string svg_path;
  std::string png_path;
  RenderOptions options;
  bool trace = false;  // draw the convergence trace instead of the whisker diagram
};

void RunRender(const RenderCommand& command) {
  if (command.svg_path.empty() && command.png_path.empty()) {
    throw UsageError("render: give --svg FILE and/or --png FILE, got neither");
  }
  const v1::PlanResult result = ReadResultFile(command.result_path);
  if (command.trace) {
    RenderTracePlot(result, TracePlotOptions{command.options.size_px}, command.svg_path,
                    command.png_path);
    return;
  }
  RenderWhiskerDiagram(result, command.options, command.svg_path, command.png_path);
}

}  // namespace

void AddLocalCommands(CLI::App& app) {
  {
    auto command = std::make_shared<PlanCommand>();
    CLI::App* plan = app.add_subcommand(
        "plan",
        "Plan robust push-grasps for a part on all local cores");
    plan->footer(
        "Samples N perturbations of the part, evaluates every candidate grasp on each, ranks the "
        "candidates by Q (the fraction of perturbations on which the push-grasp reaches force "
        "closure) and prints the best. Exit codes: 0 ok, 1 failure, 2 bad input.\n"
        "Example: tolgrasp plan examples/parts/l_bracket.json --out result.json --svg l.svg");
    AddJobFlags(plan, &command->job);
    AddOutputFlags(plan, &command->output);
    plan->add_option("--threads,-t", command->threads,
                     "Worker threads (default: all cores); the result does not depend on it")
        ->check(CLI::NonNegativeNumber);
    plan->callback([command] { RunPlan(*command); });
  }
  AddExplainCommand(app);
  {
    auto command = std::make_shared<RenderCommand>();
    CLI::App* render = app.add_subcommand(
        "render",
        "Draw a result's whisker diagram (SVG and/or PNG)");
    render->footer(
        "Draws the nominal part, its centre of mass C, one segment per candidate along its "
        "approach line outside the part (length proportional to Q), and g* with both jaws.\n"
        "Example: tolgrasp render result.json --svg l.svg --png l.png --perturbations 40");
    render->add_option("result", command->result_path, "Result file written by plan --out (JSON, or binary if it ends in .pb)")
        ->required();
    render->add_option("--svg", command->svg_path, "Write the diagram as SVG to this file");
    render->add_option("--png", command->png_path, "Write the diagram as PNG to this file");
    render->add_option("--perturbations,-k", command->options.perturbations,
                       "Draw K sampled perturbations in grey underneath (default 0)");
    render->add_flag("--tolerance", command->options.tolerance,
                     "Draw the 2-sigma tolerance ellipse of every vertex and of C");
    render->add_option("--size", command->options.size_px,
                       "Picture width in pixels (SVG: points), 200..8000 (default 900)");
    render->add_flag("--trace", command->trace,
                     "Draw the convergence trace (Q* and g* per block, Fig. 10) instead; the "
                     "result must have one (plan --trace FILE)");
    render->callback([command] { RunRender(*command); });
  }
}

}  // namespace tolgrasp::cli
