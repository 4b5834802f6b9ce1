// `tolgrasp validate PART [job options] --pairs N --out validate.json`: the model's verdicts
// against a MuJoCo simulation of the push-grasp (sim/push_grasp_sim.h). docs/cli.md "validate".
//
// 1. Pairs. The model is traced (ExplainGrasp) on a pool of (perturbation, candidate) pairs
//    drawn by a seeded hash from perturbations [0, --sample-perturbations) x all candidates;
//    each pair gets its stratum (success by closure mode, or the failure reason). N pairs are
//    then taken round-robin over the strata (sorted by name; within a stratum in hash order),
//    so rare failure reasons and closure modes are represented. Each is simulated.
// 2. Grasps. --grasps G candidates spread over the model's Q (on --q-perturbations) are each
//    simulated on perturbations [0, --grasp-trials); Q is compared with the simulated success
//    rate's two-sided 95% Clopper-Pearson interval.
// Simulations run on --threads threads; results are stored by index, so the output does not
// depend on the thread count.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "client/commands.h"
#include "client/plan_options.h"
#include "client/result_output.h"
#include "core/closure.h"
#include "core/grasp_evaluator.h"
#include "core/perturbation.h"
#include "core/quality.h"
#include "core/shard.h"
#include "sim/push_grasp_sim.h"

namespace tolgrasp::cli {
namespace {

struct ValidateCommand {
  JobFlags job;
  std::uint32_t pairs = 60;
  std::uint64_t sample_perturbations = 100;
  std::uint32_t grasps = 4;
  std::uint32_t grasp_trials = 10;
  std::uint64_t q_perturbations = 500;
  int threads = 0;
  double push_speed = 0;  // 0: the simulation's default
  std::uint32_t success_pairs = 0;  // extra pairs drawn from the model's successes only
  std::vector<std::string> only_pairs;  // "CANDIDATE:PERTURBATION": simulate just these
  int sim_segments = 0;       // 0: SimOptions defaults
  int sim_noslip = -1;
  double sim_vertex_chamfer = 0;
  double sim_timestep = 0;    // 0: SimOptions defaults (fidelity probes, docs/model.md section 8)
  double sim_impratio = 0;
  int sim_support_grid = 0;
  double sim_squeeze_force = 0;
  std::string sim_jaw;  // "" (SimOptions default), "box" or "capsule"
  std::string out_path;
  std::string svg_path;  // a .svg file (first disagreeing pair) or a directory (up to 10)
  bool quiet = false;
};

// Side by side: the model's trace (left: the perturbed part, C, jaw 1 at first contact, the
// aligned jaw line with jaw 1's support and placement range, jaw 2's contacts) and the
// simulated trajectory (right: the part's outline at the start, every few samples of the push
// and close, and at the end, in the world frame = part frame at the start; the jaws' lines).
std::string DisagreementSvg(const PerturbedPart& part, const GraspTrace& trace,
                            const sim::SimOutcome& o, const std::string& title) {
  Vec2 lo = part.v_P[0], hi = part.v_P[0];
  auto grow = [&](const Vec2& p) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); };
  std::vector<std::vector<Vec2>> outlines;
  std::vector<int> phases;
  for (std::size_t i = 0; i < o.trajectory.size(); ++i) {
    const sim::SimSample& smp = o.trajectory[i];
    if (i % 4 != 0 && i + 1 != o.trajectory.size()) continue;
    const double c = std::cos(smp.theta), sn = std::sin(smp.theta);
    std::vector<Vec2> v;
    for (const Vec2& x : part.v_P) {
      v.push_back(Vec2(c * x.x() - sn * x.y(), sn * x.x() + c * x.y()) + smp.p);
      grow(v.back());
    }
    outlines.push_back(std::move(v));
    phases.push_back(smp.phase);
  }
  for (const Vec2& x : part.v_P) grow(x);
  grow(o.corner_start_P);
  const double margin = 0.15 * (hi - lo).maxCoeff();
  lo -= Vec2(margin, margin);
  hi += Vec2(margin, margin);
  const double panel = 420, k = panel / (hi - lo).maxCoeff();
  auto X = [&](const Vec2& p, double off) { return off + (p.x() - lo.x()) * k; };
  auto Y = [&](const Vec2& p) { return 40 + (hi.y() - p.y()) * k; };
  std::ostringstream svg;
  svg.precision(5);
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 2 * panel + 30 << "\" height=\""
      << panel + 60 << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"10\" y=\"16\">" << title << "</text>\n"
      << "<text x=\"10\" y=\"32\">model: " << trace.verdict << "</text>\n"
      << "<text x=\"" << panel + 20 << "\" y=\"32\">simulation: " << o.reason << "</text>\n";
  auto poly = [&](const std::vector<Vec2>& v, double off, const char* style) {
    svg << "<polygon points=\"";
    for (const Vec2& p : v) svg << X(p, off) << "," << Y(p) << " ";
    svg << "\" " << style << "/>\n";
  };
  auto line = [&](const Vec2& a, const Vec2& b, double off, const char* style) {
    svg << "<line x1=\"" << X(a, off) << "\" y1=\"" << Y(a) << "\" x2=\"" << X(b, off) << "\" y2=\""
        << Y(b) << "\" " << style << "/>\n";
  };
  auto dot = [&](const Vec2& p, double off, const char* fill) {
    svg << "<circle cx=\"" << X(p, off) << "\" cy=\"" << Y(p) << "\" r=\"3.5\" fill=\"" << fill << "\"/>\n";
  };
  // Left: the model.
  poly(part.v_P, 10, "fill=\"#dde\" stroke=\"black\"");
  dot(part.p_PC, 10, "black");
  const Vec2 d = o.side * LeftPerp(o.a_P);
  const Vec2 c0 = trace.first_contact.q_P - trace.first_contact.u * d;
  line(c0, c0 + o.width * d, 10, "stroke=\"#0072B2\" stroke-width=\"4\"");
  dot(trace.first_contact.q_P, 10, "#0072B2");
  if (trace.push.ok) {
    const AlignedJaw& j = trace.push.jaw;
    line(j.o_P + j.t_lo * j.u_P, j.o_P + (j.t_hi + o.width) * j.u_P, 10,
         "stroke=\"#E69F00\" stroke-width=\"2\" stroke-dasharray=\"6,3\"");
    line(j.o_P + j.contact_lo * j.u_P, j.o_P + j.contact_hi * j.u_P, 10,
         "stroke=\"#D55E00\" stroke-width=\"4\"");
    for (const GraspTrace::ClosureSample& cs : trace.closure) dot(cs.closure.contact.p_P, 10, "#CC79A7");
  }
  // Right: the simulation.
  const double off = panel + 20;
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    const char* style = phases[i] == 1 ? "fill=\"none\" stroke=\"#999\" stroke-width=\"0.7\""
                        : phases[i] == 2 ? "fill=\"none\" stroke=\"#E69F00\" stroke-width=\"0.9\""
                                         : "fill=\"none\" stroke=\"#009E73\" stroke-width=\"0.9\"";
    poly(outlines[i], off, style);
  }
  poly(part.v_P, off, "fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"");
  if (!outlines.empty()) poly(outlines.back(), off, "fill=\"#9d9\" fill-opacity=\"0.4\" stroke=\"#006\" stroke-width=\"1.5\"");
  if (!o.trajectory.empty()) {
    const sim::SimSample& last = o.trajectory.back();
    const Vec2 c1 = o.corner_start_P + last.gripper_travel * o.a_P;
    line(o.corner_start_P, o.corner_start_P + o.width * d, off, "stroke=\"#0072B2\" stroke-width=\"2\" stroke-dasharray=\"4,3\"");
    line(c1, c1 + o.width * d, off, "stroke=\"#0072B2\" stroke-width=\"4\"");
    const Vec2 c2 = c1 + last.jaw2_opening * o.a_P;
    line(c2, c2 + o.width * d, off, "stroke=\"#D55E00\" stroke-width=\"4\"");
  }
  svg << "<text x=\"10\" y=\"" << panel + 55 << "\">left: perturbed part, C, jaw 1 at first contact (blue), "
      << "aligned line with placements (dashed) and support (red), jaw-2 contacts (pink); right: "
      << "start (black), push (grey), close (orange), hold (green), final (filled), jaws</text>\n</svg>\n";
  return svg.str();
}

std::uint64_t Mix(std::uint64_t x) {  // SplitMix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::string Underscored(std::string s) {
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

std::string StratumOf(const GraspTrace& trace) {
  if (trace.success) {
    std::string mode;
    for (const GraspTrace::ClosureSample& sample : trace.closure) {
      const std::string m = ToString(sample.closure.mode);
      if (mode.empty()) mode = m;
      else if (mode != m) return "success/mixed";
    }
    return "success/" + Underscored(mode);
  }
  switch (trace.stage) {
    case GraspTrace::Stage::kFirstContact:
      return "first_contact/no_contact";
    case GraspTrace::Stage::kPush:
      return "push/" + Underscored(ToString(trace.push.failure));
    default: {
      const int i = trace.failing_sample;
      if (i >= 0 && static_cast<std::size_t>(i) < trace.closure.size()) {
        return "closure/" + Underscored(ToString(trace.closure[static_cast<std::size_t>(i)].closure.failure));
      }
      return "closure/unknown";
    }
  }
}

// Runs task(i) for i in [0, n) on `threads` threads.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& task) {
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::string error;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        task(i);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw RuntimeFailure("validate: simulation failed: " + error);
}

void Count(v1::ConfusionCell* cell, bool model, bool sim) {
  if (model && sim) cell->set_model_success_sim_success(cell->model_success_sim_success() + 1);
  if (model && !sim) cell->set_model_success_sim_failure(cell->model_success_sim_failure() + 1);
  if (!model && sim) cell->set_model_failure_sim_success(cell->model_failure_sim_success() + 1);
  if (!model && !sim) cell->set_model_failure_sim_failure(cell->model_failure_sim_failure() + 1);
}

void RunValidate(const ValidateCommand& command) {
  const auto start = std::chrono::steady_clock::now();
  if (command.pairs == 0 && command.grasps == 0 && command.success_pairs == 0 &&
      command.only_pairs.empty()) {
    throw UsageError("--pairs and --grasps: at least one must be > 0");
  }
  if (command.sample_perturbations == 0) throw UsageError("--sample-perturbations: must be > 0, got 0");
  if (command.push_speed < 0 || !std::isfinite(command.push_speed)) {
    throw UsageError("--push-speed: must be > 0 m/s, got " + std::to_string(command.push_speed));
  }
  const ResolvedJob job = ResolveOrThrow(BuildJobSpec(command.job));
  const JobModel& model = job.model;
  const std::size_t candidates = model.candidates.size();
  if (candidates == 0) throw UsageError("the job has no candidate grasps");
  const int threads = LocalThreads(command.threads);
  sim::SimOptions options;
  if (command.push_speed > 0) options.push_speed = command.push_speed;
  if (command.sim_segments > 0) options.segments = command.sim_segments;
  if (command.sim_noslip >= 0) options.noslip_iterations = command.sim_noslip;
  if (command.sim_vertex_chamfer < 0 || !std::isfinite(command.sim_vertex_chamfer)) {
    throw UsageError("--sim-vertex-chamfer: must be >= 0, got " + std::to_string(command.sim_vertex_chamfer));
  }
  options.vertex_chamfer = command.sim_vertex_chamfer;
  if (command.sim_timestep < 0 || !std::isfinite(command.sim_timestep)) {
    throw UsageError("--sim-timestep: must be > 0 s, got " + std::to_string(command.sim_timestep));
  }
  if (command.sim_impratio < 0 || !std::isfinite(command.sim_impratio)) {
    throw UsageError("--sim-impratio: must be >= 1, got " + std::to_string(command.sim_impratio));
  }
  if (command.sim_squeeze_force < 0 || !std::isfinite(command.sim_squeeze_force)) {
    throw UsageError("--sim-squeeze-force: must be > 0 N, got " + std::to_string(command.sim_squeeze_force));
  }
  if (!command.sim_jaw.empty() && command.sim_jaw != "box" && command.sim_jaw != "capsule") {
    throw UsageError("--sim-jaw: must be box or capsule, got " + command.sim_jaw);
  }
  if (!command.sim_jaw.empty()) options.capsule_jaw = command.sim_jaw == "capsule";
  if (command.sim_timestep > 0) options.timestep = command.sim_timestep;
  if (command.sim_impratio > 0) options.impratio = command.sim_impratio;
  if (command.sim_support_grid > 0) options.support_grid = command.sim_support_grid;
  if (command.sim_squeeze_force > 0) options.squeeze_force = command.sim_squeeze_force;
  const PerturbationSampler sampler(model.part, model.tolerance, model.seed);

  // 1. The pool and its strata.
  struct Pair {
    std::uint32_t candidate;
    std::uint64_t perturbation;
    std::uint64_t key;
    std::string stratum;
    bool model_success;
    std::string verdict;
  };
  const std::uint64_t pool_size =
      std::min<std::uint64_t>(command.sample_perturbations * candidates,
                              std::max<std::uint64_t>(200 * std::uint64_t{command.pairs}, 2000));
  std::vector<std::uint64_t> flat(pool_size);
  {
    // Distinct pairs by hash order over the whole grid when it is small, else hashed draws.
    const std::uint64_t grid = command.sample_perturbations * candidates;
    if (grid <= pool_size) {
      for (std::uint64_t i = 0; i < grid; ++i) flat[i] = i;
    } else {
      for (std::uint64_t i = 0; i < pool_size; ++i) flat[i] = Mix(model.seed * 0x51ED27ULL + i) % grid;
      std::sort(flat.begin(), flat.end());
      flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
    }
  }
  std::vector<Pair> pool(flat.size());
  ParallelFor(flat.size(), threads, [&](std::size_t i) {
    Pair& p = pool[i];
    p.perturbation = flat[i] / candidates;
    p.candidate = static_cast<std::uint32_t>(flat[i] % candidates);
    p.key = Mix(model.seed ^ Mix(flat[i]));
    PerturbedPart part;
    if (sampler.Sample(p.perturbation, &part) != PerturbationStatus::kValid) {
      p.stratum.clear();  // rejected: not simulated
      return;
    }
    const GraspTrace trace = ExplainGrasp(part, model.candidates[p.candidate], model.gripper);
    p.stratum = StratumOf(trace);
    p.model_success = trace.success;
    p.verdict = trace.verdict;
  });
  std::map<std::string, std::vector<const Pair*>> strata;
  for (const Pair& p : pool) {
    if (!p.stratum.empty()) strata[p.stratum].push_back(&p);
  }
  for (auto& [name, list] : strata) {
    std::sort(list.begin(), list.end(), [](const Pair* a, const Pair* b) { return a->key < b->key; });
  }
  std::vector<const Pair*> chosen;
  std::vector<Pair> explicit_pairs;
  if (!command.only_pairs.empty()) {
    // --pair C:K: just these pairs, traced as the pool's are.
    for (const std::string& text : command.only_pairs) {
      const std::size_t colon = text.find(':');
      Pair p;
      try {
        if (colon == std::string::npos) throw std::invalid_argument(text);
        p.candidate = static_cast<std::uint32_t>(std::stoul(text.substr(0, colon)));
        p.perturbation = std::stoull(text.substr(colon + 1));
      } catch (const std::exception&) {
        throw UsageError("--pair: must be CANDIDATE:PERTURBATION, got '" + text + "'");
      }
      if (p.candidate >= candidates) {
        throw UsageError("--pair: candidate " + std::to_string(p.candidate) + " out of range (" +
                         std::to_string(candidates) + " candidates)");
      }
      PerturbedPart part;
      if (sampler.Sample(p.perturbation, &part) != PerturbationStatus::kValid) {
        throw UsageError("--pair: perturbation " + std::to_string(p.perturbation) + " is rejected");
      }
      const GraspTrace trace = ExplainGrasp(part, model.candidates[p.candidate], model.gripper);
      p.key = 0;
      p.stratum = StratumOf(trace);
      p.model_success = trace.success;
      p.verdict = trace.verdict;
      explicit_pairs.push_back(std::move(p));
    }
    for (const Pair& p : explicit_pairs) chosen.push_back(&p);
  } else {
    // Round-robin over the strata (all of them, then, for --success-pairs, the successes').
    const auto draw = [&](std::uint32_t count, bool successes_only) {
      std::vector<const Pair*> picked;
      for (std::size_t round = 0; picked.size() < count; ++round) {
        bool any = false;
        for (auto& [name, list] : strata) {
          if (successes_only && name.rfind("success/", 0) != 0) continue;
          if (round < list.size() && picked.size() < count) {
            if (std::find(chosen.begin(), chosen.end(), list[round]) == chosen.end()) {
              picked.push_back(list[round]);
            }
            any = true;
          }
        }
        if (!any) break;
      }
      chosen.insert(chosen.end(), picked.begin(), picked.end());
    };
    draw(command.pairs, false);
    draw(command.success_pairs, true);
  }

  // 2. The grasps for Q against the simulated rate: spread over the model's Q.
  std::vector<std::uint32_t> all(candidates);
  for (std::uint32_t i = 0; i < candidates; ++i) all[i] = i;
  std::vector<double> q(candidates, 0);
  std::vector<std::uint32_t> grasp_list;
  if (command.grasps > 0) {
    Result<ShardCounts> counts =
        EvaluateShard(model, {0, command.q_perturbations}, all, threads);
    if (!counts.ok()) throw UsageError(counts.status().message());
    for (std::size_t i = 0; i < candidates; ++i) {
      q[i] = static_cast<double>(counts->successes[i]) / static_cast<double>(command.q_perturbations);
    }
    std::vector<std::uint32_t> order = all;
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return q[a] > q[b]; });
    // The best candidate, then evenly spaced ranks among those with Q > 0.
    std::size_t positive = 0;
    while (positive < order.size() && q[order[positive]] > 0) ++positive;
    const std::size_t span = std::max<std::size_t>(positive, 1);
    for (std::uint32_t g = 0; g < command.grasps && g < span; ++g) {
      const std::size_t rank = span * g / command.grasps;
      if (std::find(grasp_list.begin(), grasp_list.end(), order[rank]) == grasp_list.end()) {
        grasp_list.push_back(order[rank]);
      }
    }
  }

  // 3. Simulate everything.
  struct Task {
    std::uint32_t candidate;
    std::uint64_t perturbation;
  };
  std::vector<Task> tasks;
  for (const Pair* p : chosen) tasks.push_back({p->candidate, p->perturbation});
  for (std::uint32_t c : grasp_list) {
    for (std::uint32_t k = 0; k < command.grasp_trials; ++k) tasks.push_back({c, k});
  }
  std::vector<sim::SimOutcome> outcomes(tasks.size());
  std::vector<char> valid(tasks.size(), 0);
  std::atomic<std::size_t> done{0};
  std::mutex print_mutex;
  ParallelFor(tasks.size(), threads, [&](std::size_t i) {
    PerturbedPart part;
    if (sampler.Sample(tasks[i].perturbation, &part) == PerturbationStatus::kValid) {
      outcomes[i] = sim::SimulatePushGrasp(part, model.candidates[tasks[i].candidate], model.gripper, options);
      if (i >= chosen.size()) outcomes[i].trajectory.clear();  // pairs keep theirs (close turn, --svg)
      valid[i] = 1;
    }
    const std::size_t n = ++done;
    if (!command.quiet && (n % 10 == 0 || n == tasks.size())) {
      std::lock_guard<std::mutex> lock(print_mutex);
      std::cerr << "\rtolgrasp validate: " << n << " / " << tasks.size() << " simulations" << std::flush;
    }
  });
  if (!command.quiet) std::cerr << "\n";

  // 4. The result.
  v1::ValidateResult result;
  result.set_part_name(job.spec.part().name());
  *result.mutable_job() = job.spec;
  result.set_seed(model.seed);
  result.set_push_speed(options.push_speed);
  result.set_timestep(options.timestep);
  result.set_support_friction(options.mu_support);
  std::map<std::string, v1::ConfusionCell> by;
  v1::ConfusionCell* total = result.mutable_total();
  total->set_stratum("all");
  std::uint32_t optimistic_small = 0, pessimistic_small = 0;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const Pair& p = *chosen[i];
    const sim::SimOutcome& o = outcomes[i];
    v1::ValidatePair* out = result.add_pair_results();
    out->set_candidate(p.candidate);
    out->set_perturbation(p.perturbation);
    out->set_stratum(p.stratum);
    out->set_model_success(p.model_success);
    out->set_model_verdict(p.verdict);
    out->set_sim_success(o.success);
    out->set_sim_reason(o.reason);
    out->set_sim_push_rotation_deg(o.push_rotation * 180 / std::numbers::pi);
    out->set_sim_test_displacement(o.test_displacement);
    out->set_sim_success_small_wrench(o.held_small_wrench);
    double turn_lo = 0, turn_hi = 0;
    bool first = true;
    for (const sim::SimSample& smp : o.trajectory) {
      if (smp.phase != 2) continue;
      turn_lo = first ? smp.theta : std::min(turn_lo, smp.theta);
      turn_hi = first ? smp.theta : std::max(turn_hi, smp.theta);
      first = false;
    }
    out->set_sim_close_turn_deg((turn_hi - turn_lo) * 180 / std::numbers::pi);
    if (p.model_success && !o.held_small_wrench) ++optimistic_small;
    if (!p.model_success && o.held_small_wrench) ++pessimistic_small;
    v1::ConfusionCell& cell = by[p.stratum];
    cell.set_stratum(p.stratum);
    Count(&cell, p.model_success, o.success);
    Count(total, p.model_success, o.success);
  }
  for (auto& [name, cell] : by) *result.add_by_stratum() = cell;
  const std::uint32_t ms = total->model_success_sim_success() + total->model_success_sim_failure();
  const std::uint32_t mf = total->model_failure_sim_success() + total->model_failure_sim_failure();
  result.set_pairs(ms + mf);
  result.set_model_successes(ms);
  result.set_model_failures(mf);
  result.set_optimistic_rate(ms ? static_cast<double>(total->model_success_sim_failure()) / ms : 0);
  result.set_pessimistic_rate(mf ? static_cast<double>(total->model_failure_sim_success()) / mf : 0);
  result.set_optimistic_small_wrench(optimistic_small);
  result.set_pessimistic_small_wrench(pessimistic_small);
  result.set_optimistic_rate_small_wrench(ms ? static_cast<double>(optimistic_small) / ms : 0);
  result.set_pessimistic_rate_small_wrench(mf ? static_cast<double>(pessimistic_small) / mf : 0);
  std::size_t within = 0, within_small = 0;
  for (std::size_t g = 0; g < grasp_list.size(); ++g) {
    std::uint32_t trials = 0, successes = 0, successes_small = 0;
    for (std::uint32_t k = 0; k < command.grasp_trials; ++k) {
      const std::size_t i = chosen.size() + g * command.grasp_trials + k;
      if (!valid[i]) continue;
      ++trials;
      successes += outcomes[i].success ? 1u : 0u;
      successes_small += outcomes[i].held_small_wrench ? 1u : 0u;
    }
    v1::GraspValidation* gv = result.add_grasps();
    gv->set_candidate(grasp_list[g]);
    gv->set_q(q[grasp_list[g]]);
    gv->set_q_perturbations(command.q_perturbations);
    gv->set_sim_trials(trials);
    gv->set_sim_successes(successes);
    if (trials > 0) {
      gv->set_sim_rate(static_cast<double>(successes) / trials);
      gv->set_sim_lower(ClopperPearsonLower(successes, trials, 0.975));
      gv->set_sim_upper(1 - ClopperPearsonLower(trials - successes, trials, 0.975));
    }
    gv->set_q_within(trials > 0 && gv->q() <= gv->sim_upper());
    within += gv->q_within() ? 1u : 0u;
    gv->set_sim_successes_small_wrench(successes_small);
    if (trials > 0) {
      gv->set_sim_upper_small_wrench(1 - ClopperPearsonLower(trials - successes_small, trials, 0.975));
    }
    gv->set_q_within_small_wrench(trials > 0 && gv->q() <= gv->sim_upper_small_wrench());
    within_small += gv->q_within_small_wrench() ? 1u : 0u;
  }
  result.set_grasps_within_fraction(grasp_list.empty() ? 0 : static_cast<double>(within) / static_cast<double>(grasp_list.size()));
  result.set_grasps_within_fraction_small_wrench(
      grasp_list.empty() ? 0 : static_cast<double>(within_small) / static_cast<double>(grasp_list.size()));
  result.set_wall_time_seconds(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());

  if (!command.svg_path.empty()) {
    const bool one_file = command.svg_path.size() > 4 &&
                          command.svg_path.compare(command.svg_path.size() - 4, 4, ".svg") == 0;
    if (!one_file) std::filesystem::create_directories(command.svg_path);
    int written = 0;
    for (std::size_t i = 0; i < chosen.size() && written < (one_file ? 1 : 10); ++i) {
      const Pair& p = *chosen[i];
      if (p.model_success == outcomes[i].success) continue;
      PerturbedPart part;
      (void)sampler.Sample(p.perturbation, &part);
      const GraspTrace trace = ExplainGrasp(part, model.candidates[p.candidate], model.gripper);
      const std::string title = job.spec.part().name() + ": candidate " + std::to_string(p.candidate) +
                                ", perturbation " + std::to_string(p.perturbation) + " (" +
                                (p.model_success ? "optimistic" : "pessimistic") + ")";
      const std::string path = one_file ? command.svg_path
                                        : command.svg_path + "/pair_c" + std::to_string(p.candidate) +
                                              "_k" + std::to_string(p.perturbation) + ".svg";
      WriteTextFile(path, DisagreementSvg(part, trace, outcomes[i], title));
      ++written;
    }
    if (!command.quiet) std::cerr << "tolgrasp validate: " << written << " disagreement picture(s) written\n";
  }
  const std::string json = ToJson(result);
  if (command.out_path.empty()) {
    std::cout << json;
  } else {
    WriteTextFile(command.out_path, json);
  }
  if (!command.quiet) {
    std::cerr << "tolgrasp validate: " << result.pairs() << " pairs: model successes " << ms
              << " (optimistic " << total->model_success_sim_failure() << ", rate "
              << result.optimistic_rate() << "), model failures " << mf << " (pessimistic "
              << total->model_failure_sim_success() << ", rate " << result.pessimistic_rate()
              << "); grasps with Q within the simulated interval: " << within << " / "
              << grasp_list.size() << "\n";
  }
}

}  // namespace

void AddValidateCommand(CLI::App& app) {
  auto command = std::make_shared<ValidateCommand>();
  CLI::App* validate = app.add_subcommand(
      "validate", "Compare the model's verdicts with a MuJoCo simulation of the push-grasp (JSON)");
  validate->footer(
      "Samples --pairs (perturbation, candidate) pairs stratified over the model's closure modes "
      "and failure reasons, simulates each push-grasp in MuJoCo and reports the confusion "
      "matrix, optimistic_rate and pessimistic_rate; and for --grasps candidates spread over Q, "
      "Q against the simulated success rate on --grasp-trials perturbations with a 95% "
      "Clopper-Pearson interval. Takes the same job options as plan.\n"
      "Example: tolgrasp validate examples/parts/l_bracket.json --pairs 40 --out v.json");
  AddJobFlags(validate, &command->job);
  validate->add_option("--pairs", command->pairs, "Stratified pairs to simulate (default 60)");
  validate->add_option("--sample-perturbations", command->sample_perturbations,
                       "Perturbations [0, K) the pairs are drawn from (default 100)");
  validate->add_option("--grasps", command->grasps,
                       "Candidates (spread over Q) whose Q is checked against simulation (default 4)");
  validate->add_option("--grasp-trials", command->grasp_trials,
                       "Perturbations simulated per checked candidate (default 10)");
  validate->add_option("--q-perturbations", command->q_perturbations,
                       "Perturbations the model's Q is computed on (default 500)");
  validate->add_option("--push-speed", command->push_speed,
                       "Jaw 1's push speed in m/s (default 0.05; the part is scaled to 0.1 m)");
  validate->add_option("--success-pairs", command->success_pairs,
                       "Extra pairs drawn only from the model's successes (round-robin over their "
                       "closure modes; the optimistic rate's denominator)");
  validate->add_option("--pair", command->only_pairs,
                       "CANDIDATE:PERTURBATION: simulate only these pairs (repeatable)");
  validate->add_option("--sim-segments", command->sim_segments,
                       "Boxes per jaw face in the simulation (default 10)");
  validate->add_option("--sim-noslip", command->sim_noslip,
                       "MuJoCo noslip iterations (default 10)");
  validate->add_option("--sim-vertex-chamfer", command->sim_vertex_chamfer,
                       "Cut convex vertices sharper than 60 degrees by this x diameter in the "
                       "simulated geometry only (an artefact probe; default 0)");
  validate->add_option("--sim-jaw", command->sim_jaw,
                       "Jaw geometry in the simulation: box (a row of boxes) or capsule (a row of "
                       "collinear capsules, one smooth rounded bar)");
  validate->add_option("--sim-timestep", command->sim_timestep,
                       "MuJoCo timestep in s (default 0.002; a fidelity probe)");
  validate->add_option("--sim-impratio", command->sim_impratio,
                       "MuJoCo impratio (default 10; a fidelity probe)");
  validate->add_option("--sim-support-grid", command->sim_support_grid,
                       "Support spheres per side of the grid under the part (default 5)");
  validate->add_option("--sim-squeeze-force", command->sim_squeeze_force,
                       "Jaw 2's squeeze force in N (default 5; a fidelity probe)");
  validate->add_option("--threads,-j", command->threads, "Threads (default: all cores)");
  validate->add_option("--out,-o", command->out_path, "Write the JSON here (default: stdout)");
  validate->add_option("--svg", command->svg_path,
                       "Draw disagreeing pairs (model trace | simulated trajectory): FILE.svg for the "
                       "first, or a directory for up to 10");
  validate->add_flag("--quiet,-q", command->quiet, "No progress or summary on stderr");
  validate->callback([command] { RunValidate(*command); });
}

}  // namespace tolgrasp::cli
