// Issue 9 section 5 "Limits that break jobs": RDP filtering of large outlines and the
// Clopper-Pearson bounds of a plan's candidates, each next to the implementation it replaced
// (the reference kept for the tests), so one run gives the before/after ratio.
//
//   build/<dir>/bench/limits_bench --benchmark_counters_tabular=true
//
// BM_Rdp{Fast,Reference}/V: FilterPolygonRdp on a V-vertex wavy outline (d_C = 0.09 r_max, as
// configuration 3), one call per iteration. Target <= 50 ms at 4,096 vertices (was 350-560 ms).
// BM_ClopperPearson{Cached,Direct}/C: the lower bounds of C candidates with N = 500 trials and
// successes spread over (0, N) as a plan leaves them; items = candidates. Target <= 1 us per
// candidate amortised (was 20-300 us).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "core/candidates.h"
#include "core/polygon.h"
#include "core/quality.h"

namespace tolgrasp {
namespace {

// A wavy outline with `n` vertices: radius 50 + 8 sin(5 a) + 2 sin(23 a) + tiny noise, the kind
// of traced silhouette that needs RDP (many vertices, few features).
Polygon Wavy(int n) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    const double r = 50 + 8 * std::sin(5 * a) + 2 * std::sin(23 * a) + 0.05 * unit(rng);
    v.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return Polygon::Make(std::move(v)).value();
}

void BM_RdpFast(benchmark::State& state) {
  const Polygon poly = Wavy(static_cast<int>(state.range(0)));
  const double d = 0.09 * poly.MaxRadius();
  std::size_t kept = 0;
  for (auto _ : state) {
    const std::vector<int> s_c = FilterPolygonRdp(poly, d);
    kept = s_c.size();
    benchmark::DoNotOptimize(s_c.data());
  }
  state.counters["kept"] = static_cast<double>(kept);
}

void BM_RdpReference(benchmark::State& state) {
  const Polygon poly = Wavy(static_cast<int>(state.range(0)));
  const double d = 0.09 * poly.MaxRadius();
  std::size_t kept = 0;
  for (auto _ : state) {
    const std::vector<int> s_c = FilterPolygonRdpReference(poly, d);
    kept = s_c.size();
    benchmark::DoNotOptimize(s_c.data());
  }
  state.counters["kept"] = static_cast<double>(kept);
}

std::vector<std::uint64_t> PlanSuccesses(std::size_t candidates, std::uint64_t trials) {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> q(0.02, 0.98);
  std::vector<std::uint64_t> s(candidates);
  for (std::uint64_t& x : s) {
    std::binomial_distribution<std::uint64_t> b(trials, q(rng));
    x = b(rng);
  }
  return s;
}

constexpr std::uint64_t kTrials = 500;

void BM_ClopperPearsonCached(benchmark::State& state) {
  const auto successes = PlanSuccesses(static_cast<std::size_t>(state.range(0)), kTrials);
  for (auto _ : state) {
    ClopperPearsonCache cache(0.95);  // one per plan summary, as AdaptivePlan::LowerBounds
    double sum = 0;
    for (const std::uint64_t s : successes) sum += cache.Lower(s, kTrials);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}

void BM_ClopperPearsonDirect(benchmark::State& state) {
  const auto successes = PlanSuccesses(static_cast<std::size_t>(state.range(0)), kTrials);
  for (auto _ : state) {
    double sum = 0;
    for (const std::uint64_t s : successes) sum += ClopperPearsonLower(s, kTrials, 0.95);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK(BM_RdpFast)->Arg(256)->Arg(1024)->Arg(4096)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RdpReference)->Arg(256)->Arg(1024)->Arg(4096)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClopperPearsonCached)->Arg(1000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClopperPearsonDirect)->Arg(1000)->Arg(50000)->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace tolgrasp

BENCHMARK_MAIN();
