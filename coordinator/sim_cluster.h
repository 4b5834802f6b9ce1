// A simulated cluster for the coordinator's own Scheduler: hundreds of nodes on virtual time,
// in one thread (discrete events). The Scheduler is the production one (unit cutting,
// AutoShardSize, round-robin dispatch over the WorkerPool's least-loaded Acquire, first-k
// collection and cancellation, backups for stragglers, retries with backoff, persistence in a
// real SQLite JobStore); only its two seams differ: a SimTransport completes EvaluateShard calls
// at simulated times (coordinator/shard_transport.h) and a SimClock is what it reads
// (coordinator/clock.h). Its ticker is an event every SchedulerOptions::tick.
//
// What a simulated call costs (all seconds, all drawn from the seeded stream of the run):
//   one way        latency + jitter * N(0, 1), at least 0, each direction
//   overhead       a sample of the measured per-call overhead (RTT - worker compute on
//                  loopback), added to the reply
//   start-up       a node computes nothing before its start-up time (the paper's PiCloud node
//                  start): startup + U(0, startup_spread), drawn once per node and job
//   resolve        the first call of a job on a node also resolves the job (the worker's cache)
//   compute        SimWorkload::ComputeSeconds(range, active) x the node's slowdown x the
//                  call's slowdown; slowdowns are log-normal with median 1 (node_sigma drawn
//                  once per node and job, shard_sigma per call): the straggler tail
//   fault          with probability fault_rate a call fails INTERNAL after its compute (a
//                  failure of the shard: retried by the scheduler, counts towards max_attempts)
// A call whose reply would come after its deadline ends DEADLINE_EXCEEDED at the deadline. A
// cancelled call ends CANCELLED at once (its worker stops within one perturbation, as
// core's EvaluateShard does). Counts are real: the workload replays the per-perturbation
// counts core measured, so a synchronous job's result equals the local planner's.
//
// Determinism: a run is a pure function of (workload, options, request); the same seed gives
// the same times, the same decisions and the same result. Thread safety: one SimCluster per
// thread; Run() is not reentrant.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "coordinator/scheduler.h"
#include "core/shard.h"
#include "core/status.h"
#include "proto/convert.h"

namespace tolgrasp::coordinator {

// One job's cost and answers per perturbation index, measured by core's EvaluateShard run
// in-process on one thread, one index at a time (all candidates active).
class SimWorkload {
 public:
  // Measures indices [0, indices) of `job` (normally its N plus confirmation). `setup_sample`
  // indices are also evaluated in one call to separate EvaluateShard's per-call setup from the
  // per-perturbation cost: setup = (sum of singles - one call) / (sample - 1), at least 0 (the
  // one call timed three times, the fastest kept).
  // Errors: those of EvaluateShard.
  // `cpu_time`: time each call by the thread's CPU clock (CLOCK_THREAD_CPUTIME_ID) rather than
  // the wall clock: what the call costs a core of its own, whatever else the machine runs.
  static Result<SimWorkload> Measure(const ResolvedJob& job, std::uint64_t indices,
                                     std::uint64_t setup_sample = 1000, bool cpu_time = false);
  // The same answers with every perturbation costing `seconds` and no setup (closed-form tests).
  SimWorkload WithUniformCost(double seconds) const;
  // The same answers with every per-perturbation cost times `factor` > 0 (a slower
  // implementation of the mechanics: the paper's MATLAB on EC2 "c2" cores). The per-call setup
  // and the job's resolve stay as measured: the paper's own Table II shows no per-node fixed
  // cost of that size (config 3: 20.48 s per perturbation on 10 nodes, 18.8 s for one on 500).
  SimWorkload Scaled(double factor) const;

  // Seconds of one thread for `range` with `active` of the job's candidates: setup +
  // sum over the range of (the index's measured seconds) x active / candidates.
  double ComputeSeconds(IndexRange range, std::size_t active) const;
  // The counts core gave for `range` and `active` (indices into the candidates, ascending).
  // REQUIRES: range within [0, indices()), active indices < candidates().
  ShardCounts Counts(IndexRange range, std::span<const std::uint32_t> active) const;

  std::uint64_t indices() const { return seconds_.size(); }
  std::size_t candidates() const { return candidates_; }
  double setup_seconds() const { return setup_; }
  double resolve_seconds() const { return resolve_; }  // ResolveJob of the spec, measured
  // Per-index seconds (setup excluded), for summaries.
  const std::vector<double>& seconds() const { return seconds_; }

 private:
  std::size_t candidates_ = 0;
  double setup_ = 0, resolve_ = 0;
  std::vector<double> seconds_;
  std::vector<bool> rejected_;
  std::vector<std::uint64_t> success_bits_;  // index-major: bit (k * candidates + c)
};

struct SimOptions {
  std::uint32_t nodes = 1;
  std::uint32_t threads_per_node = 1;  // each call runs on one of them
  std::uint32_t worker_slots = 1;      // the pool's in-flight limit per node (--worker-slots)
  SchedulerOptions scheduler;
  double latency_seconds = 0;            // one way, mean
  double jitter_seconds = 0;             // one way, standard deviation
  std::vector<double> overhead_seconds;  // measured per-call overhead samples; empty: none
  double node_sigma = 0;                 // log-normal sigma of a node's slowdown (per node and job)
  double shard_sigma = 0;                // ... of a call's slowdown
  // Fixed slowdowns instead of node_sigma: node i gets node_slowdowns[i % size] (> 0).
  std::vector<double> node_slowdowns;
  double startup_seconds = 0, startup_spread_seconds = 0;
  bool resolve_on_first_call = true;  // add the workload's resolve_seconds on a node's first call
  double fault_rate = 0;              // probability a call fails INTERNAL
  std::uint64_t seed = 1;
};

// One simulated job, submitted at simulated time 0.
struct SimJobResult {
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
  std::string error;
  v1::PlanResult result;    // DONE only
  double wall_seconds = 0;  // started -> ended, simulated (the overall time)
  // Per node: the worker-side compute (compute_seconds) of its reduced shards, as bench scale
  // measures it. mean over the nodes that reduced a shard, and the largest.
  double compute_mean_seconds = 0, compute_max_seconds = 0;
  std::uint32_t nodes_used = 0;
  std::uint64_t calls = 0;              // EvaluateShard calls started
  std::uint64_t cancelled = 0;          // calls cancelled while in flight
  std::uint64_t backups = 0;            // calls started while another copy of the range ran
  std::uint64_t faults = 0;             // injected failures
  std::uint64_t deadline_exceeded = 0;  // calls that missed their deadline
  std::uint64_t events = 0;             // simulation events processed
  // Progress's shards_in_flight checked after every event against the shards the transport
  // holds (calls started, not yet answered): times it exceeded them, and the largest seen.
  std::uint64_t progress_miscounts = 0;
  std::uint32_t progress_max_in_flight = 0;
};

class SimCluster {
 public:
  // `workload` must outlive the cluster. Errors of Run name the SimOptions field.
  SimCluster(const SimWorkload& workload, SimOptions options);
  ~SimCluster();
  SimCluster(const SimCluster&) = delete;
  SimCluster& operator=(const SimCluster&) = delete;

  // Runs one job from submission to its end on a fresh pool, store (SQLite ":memory:") and
  // scheduler. The job's indices must lie within the workload's. Errors: INVALID_ARGUMENT for a
  // bad option or request (naming it), INTERNAL if the job does not end within the simulated
  // time limit (10 x rpc_timeout x units).
  Result<SimJobResult> Run(const v1::SubmitRequest& request);

 private:
  const SimWorkload& workload_;
  const SimOptions options_;
  std::uint64_t runs_ = 0;
};

// The paper's Table II (Part A, 500 perturbations split evenly over n nodes; five runs each):
// per configuration and node count, the MATLAB runtime mean and spread in seconds.
struct TableIIRow {
  int nodes;
  double matlab_mean[3], matlab_sd[3];
  double picloud_mean[3], picloud_sd[3];
};
std::span<const TableIIRow> PaperTableII();

// The straggler tail fitted to Table II's MATLAB spread: per configuration c and node count n,
// cv = sd / mean of a node's runtime with m = 500 / n perturbations; least squares of
//   cv^2 = node_var + perturbation_var / m
// over all 18 points (a node-level slowdown independent of the shard, plus per-perturbation
// variability that averages out over m). node_sigma is the log-normal sigma whose coefficient
// of variation is sqrt(node_var): sigma^2 = ln(1 + node_var).
struct StragglerFit {
  double node_var = 0, perturbation_var = 0, node_sigma = 0;
  double rms_cv_error = 0;  // of the fitted cv against Table II's, over the 18 points
};
StragglerFit FitTableII();

}  // namespace tolgrasp::coordinator
