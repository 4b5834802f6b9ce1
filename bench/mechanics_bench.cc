// Mechanics throughput: f_gamma (f_C + push + closure) grasp evaluations per second on
// bracket-like parts, sized by real parameters (vertices, candidates, perturbations).
//
//   build/<dir>/bench/mechanics_bench --benchmark_counters_tabular=true
//
// items_per_second = grasp evaluations per second. Targets (issue): >= 5e6/s per core for the
// whole f_gamma on the example brackets (10-30 vertices); a configuration-3 plan (rho = 20,
// |Phi| = 15: thousands of candidates) x 500 perturbations in under 1 s on 2 cores.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/candidates.h"
#include "core/closure.h"
#include "core/closure_intervals.h"
#include "core/grasp_evaluator.h"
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
