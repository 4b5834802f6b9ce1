// Writing a PlanResult (`plan --out`): protobuf's JSON printer (ToJson, the old path), the
// streaming writer (WriteResultJson) and the binary form, at 1k / 70k / 200k candidates (a
// configuration-3 job on a 40-vertex part has ~70k; 200k is the candidate limit). Output goes
// to a stream that discards it, so the figures are the writer's own CPU and memory.
//
// Counters: cpu_per_candidate (CPU seconds / candidates), bytes_per_candidate (output size) and
// peak_heap_per_candidate: the peak of live heap bytes above the start of one write, divided
// by the candidates, from a counting global operator new in this program.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <ostream>
#include <streambuf>

#include "proto/convert.h"
#include "proto/result_json.h"

namespace {

// Live and peak heap bytes of the whole program (single-threaded benchmark).
std::atomic<std::int64_t> g_live{0};
std::atomic<std::int64_t> g_peak{0};

void Track(std::int64_t delta) {
  const std::int64_t live = g_live.fetch_add(delta, std::memory_order_relaxed) + delta;
  std::int64_t peak = g_peak.load(std::memory_order_relaxed);
  while (live > peak && !g_peak.compare_exchange_weak(peak, live, std::memory_order_relaxed)) {
  }
}

}  // namespace

// The size is stored in front of each block (16 bytes keep the alignment of new).
void* operator new(std::size_t size) {
  void* block = std::malloc(size + 16);
  if (block == nullptr) throw std::bad_alloc();
  *static_cast<std::size_t*>(block) = size;
  Track(static_cast<std::int64_t>(size));
  return static_cast<char*>(block) + 16;
}
void operator delete(void* p) noexcept {
  if (p == nullptr) return;
  void* block = static_cast<char*>(p) - 16;
  Track(-static_cast<std::int64_t>(*static_cast<std::size_t*>(block)));
  std::free(block);
}
void operator delete(void* p, std::size_t /*size*/) noexcept { operator delete(p); }
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t /*size*/) noexcept { operator delete(p); }

namespace tolgrasp {
namespace {

// Counts bytes and throws them away.
class CountingBuffer : public std::streambuf {
 public:
  std::size_t bytes = 0;

 protected:
  std::streamsize xsputn(const char* /*s*/, std::streamsize n) override {
    bytes += static_cast<std::size_t>(n);
    return n;
  }
  int_type overflow(int_type c) override {
    ++bytes;
    return traits_type::not_eof(c);
  }
};

// A realistic result: a resolved job (a small part), `n` candidates with typical values.
v1::PlanResult MakeResult(std::size_t n) {
  v1::PlanResult r;
  r.set_part_name("gear40");
  v1::JobSpec* job = r.mutable_job();
  for (int i = 0; i < 40; ++i) {
    v1::Point2* p = job->mutable_part()->add_vertices();
    p->set_x(10.0 * std::cos(0.157 * i) + 0.123456789 * i);
    p->set_y(10.0 * std::sin(0.157 * i));
  }
  job->set_perturbations(500);
  for (std::size_t i = 0; i < n; ++i) {
    v1::CandidateResult* c = r.add_candidates();
    v1::GraspPose* pose = c->mutable_pose();
    const double t = static_cast<double>(i) * 0.000731;
    pose->set_index(static_cast<std::uint32_t>(i));
    pose->mutable_contact()->set_x(13.333333333333336 + t);
    pose->mutable_contact()->set_y(-2.718281828459045 * t);
    pose->mutable_approach()->set_x(0.13052619222005157);
    pose->mutable_approach()->set_y(0.99144486137381038);
    pose->set_angle(7.5);
    pose->set_side(i % 2 == 0 ? 1 : -1);
    pose->set_edge_filtered(static_cast<std::uint32_t>(i % 40));
    pose->set_edge(static_cast<std::uint32_t>(i % 40));
    c->set_successes(472 - i % 300);
    c->set_trials(500);
    c->set_q(static_cast<double>(c->successes()) / 500.0);
    c->set_q_lower(c->q() - 0.0213 - t * 1e-9);
    c->set_rank(static_cast<std::uint32_t>(i + 1));
    c->set_eliminated_round(i % 3 == 0 ? -1 : 0);
  }
  r.set_evaluations(500 * n);
  r.add_perturbations_used()->set_end(500);
  r.set_collection("local");
  return r;
}

const v1::PlanResult& Cached(std::size_t n) {
  static std::size_t cached_n = 0;
  static v1::PlanResult* cached = nullptr;
  if (cached == nullptr || cached_n != n) {
    delete cached;
    cached = new v1::PlanResult(MakeResult(n));
    cached_n = n;
  }
  return *cached;
}

template <typename Write>
void Run(benchmark::State& state, Write write) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const v1::PlanResult& result = Cached(n);
  std::size_t bytes = 0;
  std::int64_t peak = 0;
  for (auto _ : state) {
    CountingBuffer buffer;
    std::ostream out(&buffer);
    const std::int64_t before = g_live.load();
    g_peak.store(before);
    write(result, out);
    peak = std::max(peak, g_peak.load() - before);
    bytes = buffer.bytes;
    benchmark::DoNotOptimize(bytes);
  }
  const double candidates = static_cast<double>(n);
  // CPU seconds per candidate (printed with an SI prefix: "640n" is 640 ns).
  state.counters["cpu_per_candidate"] = benchmark::Counter(
      candidates, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_candidate"] = static_cast<double>(bytes) / candidates;
  state.counters["peak_heap_per_candidate"] = static_cast<double>(peak) / candidates;
}

void BM_ProtobufJsonPrinter(benchmark::State& state) {
  Run(state, [](const v1::PlanResult& r, std::ostream& out) { out << ToJson(r); });
}
void BM_StreamingJson(benchmark::State& state) {
  Run(state, [](const v1::PlanResult& r, std::ostream& out) { WriteResultJson(r, out); });
}
void BM_BinaryPb(benchmark::State& state) {
  Run(state, [](const v1::PlanResult& r, std::ostream& out) { r.SerializeToOstream(&out); });
}

// The old printer takes seconds at 200k: one iteration is plenty.
BENCHMARK(BM_ProtobufJsonPrinter)->Arg(1000)->Arg(70000)->Arg(200000)->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StreamingJson)->Arg(1000)->Arg(70000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BinaryPb)->Arg(1000)->Arg(70000)->Arg(200000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tolgrasp

BENCHMARK_MAIN();
