// Mechanics throughput: f_gamma (f_C + push + closure) grasp evaluations per second on
// bracket-like parts, sized by real parameters (vertices, candidates, perturbations).
//
//   build/<dir>/bench/mechanics_bench --benchmark_counters_tabular=true
//
// items_per_second = grasp evaluations per second. Targets (issue): >= 5e6/s per core for the
// whole f_gamma on the example brackets (10-30 vertices); a configuration-3 plan (rho = 20,
// |Phi| = 15: thousands of candidates) x 500 perturbations in under 1 s on 2 cores.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/candidates.h"
#include "core/closure.h"
#include "core/closure_intervals.h"
#include "core/grasp_evaluator.h"
#include "core/gripper.h"
#include "core/part.h"
#include "core/perturbation.h"
#include "core/shard.h"
#include "core/tolerance.h"

namespace tolgrasp {
namespace {

struct NamedOutline {
  const char* name;
  std::vector<Vec2> v;
};

// A rectangular plate with `teeth` rectangular notches along its top: 4 + 4 * teeth vertices.
std::vector<Vec2> Comb(int teeth) {
  std::vector<Vec2> v = {{0, 0}, {100, 0}, {100, 40}};
  const double pitch = 100.0 / teeth;
  for (int i = teeth - 1; i >= 0; --i) {
    const double x0 = i * pitch;
    v.push_back({x0 + 0.75 * pitch, 40});
    v.push_back({x0 + 0.75 * pitch, 25});
    v.push_back({x0 + 0.25 * pitch, 25});
    v.push_back({x0 + 0.25 * pitch, 40});
  }
  v.push_back({0, 40});
  return v;
}

// A round flange with `n` vertices, every other one slightly inset (mildly non-convex).
std::vector<Vec2> Flange(int n) {
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    const double r = i % 2 == 0 ? 50 : 44;
    v.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return v;
}

const std::vector<NamedOutline>& Outlines() {
  static const std::vector<NamedOutline> outlines = {
      {"L_bracket_6", {{0, 0}, {60, 0}, {60, 12}, {12, 12}, {12, 45}, {0, 45}}},
      {"U_channel_8",
       {{0, 0}, {50, 0}, {50, 30}, {38, 30}, {38, 10}, {12, 10}, {12, 30}, {0, 30}}},
      {"Z_bracket_10",
       {{0, 0}, {40, 0}, {40, 10}, {18, 10}, {18, 30}, {44, 30}, {44, 40}, {4, 40}, {6, 10},
        {0, 6}}},
      {"comb_16", Comb(3)},
      {"flange_20", Flange(20)},
      {"comb_28", Comb(6)},
  };
  return outlines;
}

// One evaluation set-up: part, paper tolerances (sigma = 2% of r_max), default gripper,
// candidates and a fixed list of valid perturbations.
struct Setup {
  Part part;
  ToleranceModel tolerance;
  Gripper gripper;
  std::vector<Grasp> candidates;
  std::vector<PerturbedPart> perturbations;
};

Setup MakeSetup(std::size_t outline_index, double density, int angles, int perturbations) {
  const NamedOutline& named = Outlines().at(outline_index);
  Result<Part> part = MakePart(named.name, named.v, std::nullopt);
  if (!part.ok()) throw std::runtime_error(part.status().message());
  Setup s{*part, {}, {}, {}, {}};
  const double sigma = 0.02 * s.part.outline.MaxRadius();
  s.tolerance = ToleranceModel::Isotropic(s.part.outline.size(), sigma, sigma);
  s.gripper.width = DefaultGripperWidth(s.part.outline.Diameter());
  s.gripper.mu = 0.7;
  CandidateParams params;
  params.density = density;
  params.angles = EvenAngles(angles, 15.0 * std::numbers::pi / 180.0);
  Result<std::vector<Grasp>> candidates = GenerateCandidates(s.part, params);
  if (!candidates.ok()) throw std::runtime_error(candidates.status().message());
  s.candidates = *candidates;
  const PerturbationSampler sampler(s.part, s.tolerance, 42);
  PerturbedPart p;
  for (std::uint64_t k = 0; static_cast<int>(s.perturbations.size()) < perturbations; ++k) {
    if (sampler.Sample(k, &p) == PerturbationStatus::kValid) s.perturbations.push_back(p);
  }
  return s;
}

// Fast path: Reset per perturbation, every candidate evaluated (as EvaluateShard does).
void BM_FGamma(benchmark::State& state) {
  const Setup s = MakeSetup(static_cast<std::size_t>(state.range(0)),
                            static_cast<double>(state.range(1)) / 10.0,
                            static_cast<int>(state.range(2)), 64);
  GraspEvaluator evaluator(s.gripper);
  std::uint64_t evaluations = 0, successes = 0;
  for (auto _ : state) {
    for (const PerturbedPart& p : s.perturbations) {
      evaluator.Reset(p);
      for (const Grasp& g : s.candidates) successes += evaluator.Succeeds(g) ? 1u : 0u;
      evaluations += s.candidates.size();
    }
  }
  benchmark::DoNotOptimize(successes);
  state.SetItemsProcessed(static_cast<std::int64_t>(evaluations));
  state.SetLabel(Outlines()[static_cast<std::size_t>(state.range(0))].name);
  state.counters["vertices"] = static_cast<double>(s.part.outline.size());
  state.counters["candidates"] = static_cast<double>(s.candidates.size());
  state.counters["success_rate"] =
      evaluations ? static_cast<double>(successes) / static_cast<double>(evaluations) : 0;
  const double perts =
      static_cast<double>(std::max<std::uint64_t>(1, evaluations / s.candidates.size()));
  state.counters["intervals_per_pert"] = static_cast<double>(evaluator.intervals_built()) / perts;
  state.counters["direct_per_pert"] = static_cast<double>(evaluator.direct_evaluations()) / perts;
}

// The brute-force reference, for the speed-up of the fast path.
void BM_FGammaReference(benchmark::State& state) {
  const Setup s = MakeSetup(static_cast<std::size_t>(state.range(0)), 1.5, 5, 8);
  std::uint64_t evaluations = 0, successes = 0;
  for (auto _ : state) {
    for (const PerturbedPart& p : s.perturbations) {
      for (const Grasp& g : s.candidates) {
        successes += GraspSucceedsReference(p, g, s.gripper) ? 1u : 0u;
      }
      evaluations += s.candidates.size();
    }
  }
  benchmark::DoNotOptimize(successes);
  state.SetItemsProcessed(static_cast<std::int64_t>(evaluations));
  state.SetLabel(Outlines()[static_cast<std::size_t>(state.range(0))].name);
  state.counters["vertices"] = static_cast<double>(s.part.outline.size());
  state.counters["candidates"] = static_cast<double>(s.candidates.size());
}

// Closure intervals for one (perturbation, edge), fully evaluated: the worst-case per-edge
// cost (queries evaluate only the pieces they touch).
void BM_ClosureIntervalsBuild(benchmark::State& state) {
  const Setup s = MakeSetup(static_cast<std::size_t>(state.range(0)), 1.5, 5, 16);
  ClosureGeometry geometry;
  ClosureIntervals intervals;
  std::uint64_t builds = 0;
  for (auto _ : state) {
    for (const PerturbedPart& p : s.perturbations) {
      const std::size_t n = p.v_P.size();
      for (std::size_t e = 0; e < n; ++e) {
        const Vec2 d = p.v_P[(e + 1) % n] - p.v_P[e];
        AlignedJaw jaw;
        jaw.o_P = p.v_P[e];
        jaw.u_P = d.normalized();
        jaw.contact_hi = d.norm();
        jaw.edge = static_cast<int>(e);
        geometry.Reset(p.v_P, jaw, s.gripper);
        intervals.Prepare(geometry);
        benchmark::DoNotOptimize(intervals.intervals().data());  // forces every piece
        ++builds;
      }
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(builds));
  state.SetLabel(Outlines()[static_cast<std::size_t>(state.range(0))].name);
  state.counters["vertices"] = static_cast<double>(s.part.outline.size());
}

// A configuration-3 plan's Monte Carlo: every candidate (rho = 20, |Phi| = 15) on 500
// perturbations, sampled and evaluated by EvaluateShard on 2 threads (wall time).
void BM_Config3Plan(benchmark::State& state) {
  const Setup s = MakeSetup(static_cast<std::size_t>(state.range(0)), 20.0, 15, 1);
  JobModel job{s.part, s.tolerance, s.gripper, s.candidates, 7};
  std::vector<std::uint32_t> active(job.candidates.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = static_cast<std::uint32_t>(i);
  const int threads = static_cast<int>(state.range(1));
  std::uint64_t evaluations = 0;
  for (auto _ : state) {
    Result<ShardCounts> counts = EvaluateShard(job, IndexRange{0, 500}, active, threads);
    if (!counts.ok()) {
      state.SkipWithError(counts.status().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(counts->successes.data());
    evaluations += 500 * active.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(evaluations));
  state.SetLabel(Outlines()[static_cast<std::size_t>(state.range(0))].name);
  state.counters["vertices"] = static_cast<double>(s.part.outline.size());
  state.counters["candidates"] = static_cast<double>(s.candidates.size());
  state.counters["threads"] = threads;
}

// MPEG-7-like silhouettes (issue 9 section 2): a star-shaped blob r(theta) = 50 (1 +
// sum_{k=2..6} a_k cos(k theta + phase_k)) with a_k uniform in [0.05, 0.3] / k, vertex angles
// jittered by 0.3 of their spacing and radii by 1%: concavities at several scales, like the
// traced silhouettes. Deterministic: std::mt19937_64 seeded with 1009 * n, libstdc++'s
// uniform_real_distribution.
std::vector<Vec2> Silhouette(int n) {
  std::mt19937_64 rng(1009u * static_cast<unsigned>(n));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double amp[7] = {}, phase[7] = {};
  for (int k = 2; k <= 6; ++k) {
    amp[k] = (0.05 + 0.25 * unit(rng)) / k;
    phase[k] = 2 * std::numbers::pi * unit(rng);
  }
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * (i + 0.3 * unit(rng)) / n;
    double r = 1;
    for (int k = 2; k <= 6; ++k) r += amp[k] * std::cos(k * t + phase[k]);
    r *= 50 * (1 + 0.01 * (unit(rng) - 0.5));
    v.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  return v;
}

// Configuration 3 (examples/jobs/config3.json: d_C = 0.09, rho = 20, |Phi| = 15 over
// +-15 degrees) on a silhouette of n vertices; isotropic sigma = 0.2% of r_max (vertices and
// C), small enough for a 1,000-vertex outline's perturbations to stay simple; default
// gripper (w = 25% of the diameter, mu = 0.7), reachability filter on. Candidates in
// generation order (as EvaluateShard). Only valid perturbations are kept, so items = valid
// evaluations.
struct SilhouetteSetup {
  Part part;
  Gripper gripper;
  std::vector<Grasp> candidates;
  std::vector<PerturbedPart> perturbations;
  double rejected_fraction = 0;
};

const SilhouetteSetup& GetSilhouetteSetup(int n) {
  static std::map<int, SilhouetteSetup> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Result<Part> part = MakePart("silhouette_" + std::to_string(n), Silhouette(n), std::nullopt);
  if (!part.ok()) throw std::runtime_error(part.status().message());
  SilhouetteSetup s{*part, {}, {}, {}, 0};
  const double sigma = 0.002 * s.part.outline.MaxRadius();
  const ToleranceModel tolerance = ToleranceModel::Isotropic(s.part.outline.size(), sigma, sigma);
  s.gripper.width = DefaultGripperWidth(s.part.outline.Diameter());
  s.gripper.mu = 0.7;
  CandidateParams params;
  params.filter_fraction = 0.09;
  params.density = 20;
  params.angles = EvenAngles(15, 15.0 * std::numbers::pi / 180.0);
  params.reachable_width = s.gripper.width;
  Result<std::vector<Grasp>> candidates = GenerateCandidates(s.part, params);
  if (!candidates.ok()) throw std::runtime_error(candidates.status().message());
  s.candidates = *candidates;
  const PerturbationSampler sampler(s.part, tolerance, 42);
  PerturbedPart p;
  std::uint64_t tried = 0;
  for (std::uint64_t k = 0; s.perturbations.size() < 16; ++k, ++tried) {
    if (sampler.Sample(k, &p) == PerturbationStatus::kValid) s.perturbations.push_back(p);
  }
  s.rejected_fraction =
      1.0 - static_cast<double>(s.perturbations.size()) / static_cast<double>(tried);
  return cache.emplace(n, std::move(s)).first->second;
}

// Whole f_gamma on configuration 3, valid evaluations per second on one core. Args: vertices,
// boundary boxes on (1) or off (0: f_C and the push's searches by their O(n) walks, the code
// before issue 9 section 2; same answers, so the same success_rate).
void BM_Config3Silhouette(benchmark::State& state) {
  const SilhouetteSetup& s = GetSilhouetteSetup(static_cast<int>(state.range(0)));
  GraspEvaluator evaluator(s.gripper, state.range(1) != 0);
  std::uint64_t evaluations = 0, successes = 0;
  for (auto _ : state) {
    for (const PerturbedPart& p : s.perturbations) {
      evaluator.Reset(p);
      for (const Grasp& g : s.candidates) successes += evaluator.Succeeds(g) ? 1u : 0u;
      evaluations += s.candidates.size();
    }
  }
  benchmark::DoNotOptimize(successes);
  state.SetItemsProcessed(static_cast<std::int64_t>(evaluations));
  state.SetLabel(state.range(1) ? "boxes" : "walk");
  state.counters["vertices"] = static_cast<double>(s.part.outline.size());
  state.counters["candidates"] = static_cast<double>(s.candidates.size());
  state.counters["success_rate"] =
      evaluations ? static_cast<double>(successes) / static_cast<double>(evaluations) : 0;
  state.counters["rejected"] = s.rejected_fraction;
}

// f_C alone on the same grasps: through the boundary boxes (built in Reset, as in
// GraspEvaluator::Succeeds) against the walk.
void BM_FirstContactSilhouette(benchmark::State& state) {
  const SilhouetteSetup& s = GetSilhouetteSetup(static_cast<int>(state.range(0)));
  GraspEvaluator evaluator(s.gripper, state.range(1) != 0);
  std::uint64_t queries = 0;
  double sink = 0;
  for (auto _ : state) {
    for (const PerturbedPart& p : s.perturbations) {
      evaluator.Reset(p);
      for (const Grasp& g : s.candidates) sink += evaluator.FirstContactOf(g).travel;
      queries += s.candidates.size();
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(static_cast<std::int64_t>(queries));
  state.SetLabel(state.range(1) ? "boxes" : "walk");
  state.counters["vertices"] = static_cast<double>(s.part.outline.size());
}

BENCHMARK(BM_Config3Silhouette)
    ->ArgsProduct({{24, 40, 100, 1000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FirstContactSilhouette)
    ->ArgsProduct({{24, 40, 100, 1000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Args: outline index, density * 10, angle count.
BENCHMARK(BM_FGamma)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {15}, {5}})
    ->Args({5, 200, 15})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FGammaReference)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClosureIntervalsBuild)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Config3Plan)
    ->ArgsProduct({{2, 4, 5}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace tolgrasp

BENCHMARK_MAIN();
