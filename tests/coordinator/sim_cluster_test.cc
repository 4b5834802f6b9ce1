// coordinator/sim_cluster.h: the production Scheduler on a simulated transport and clock.
// Closed-form makespans on 1 and 2 workers, first-k's cancellations, a straggler's backup,
// retries of injected faults, determinism for a seed, and a synchronous job whose counts are
// the local planner's (the simulated workers replay counts core measured in-process).
#include "coordinator/sim_cluster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "coordinator/admission.h"
#include "core/planner.h"
#include "proto/convert.h"

namespace tolgrasp::coordinator {
namespace {

v1::Part ExamplePart(const std::string& name) {
  const std::string path = std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/" + name + ".json";
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  Result<v1::Part> part = ParsePartJson(text.str(), path);
  EXPECT_TRUE(part.ok()) << part.status().message();
  return part.ok() ? part.value() : v1::Part();
}

v1::JobSpec Spec(std::vector<std::uint32_t> rounds, double density) {
  v1::JobSpec spec;
  *spec.mutable_part() = ExamplePart("l_bracket");
  for (std::uint32_t m : rounds) spec.add_perturbations_per_round(m);
  spec.mutable_candidates()->set_density(density);
  spec.mutable_candidates()->set_angle_count(3);
  spec.set_seed(7);
  return spec;
}

ResolvedJob Resolve(const v1::JobSpec& spec) {
  Result<ResolvedJob> job = ResolveJob(spec);
  EXPECT_TRUE(job.ok()) << job.status().message();
  return std::move(job).value();
}

// Measured once for the file: the counts are core's, the costs this machine's.
const SimWorkload& Measured(const v1::JobSpec& spec) {
  static std::map<std::string, SimWorkload> cache;
  const std::string key = spec.SerializeAsString();
  auto it = cache.find(key);
  if (it == cache.end()) {
    const ResolvedJob job = Resolve(spec);
    Result<SimWorkload> w = SimWorkload::Measure(job, PerturbationIndexEnd(job.schedule));
    EXPECT_TRUE(w.ok()) << w.status().message();
    it = cache.emplace(key, std::move(w).value()).first;
  }
  return it->second;
}

v1::SubmitRequest Sync(const v1::JobSpec& spec, std::uint32_t shards) {
  v1::SubmitRequest r;
  *r.mutable_job() = spec;
  r.set_mode(v1::COLLECTION_MODE_SYNC);
  r.set_shards(shards);
  return r;
}

v1::SubmitRequest FirstK(const v1::JobSpec& spec, std::uint32_t n, std::uint32_t k) {
  v1::SubmitRequest r = Sync(spec, n);
  r.set_mode(v1::COLLECTION_MODE_FIRST_K);
  r.set_first(k);
  return r;
}

SimOptions Quiet(std::uint32_t nodes) {
  SimOptions o;
  o.nodes = nodes;
  o.resolve_on_first_call = false;
  return o;
}

// n equal shards of duration d on k single-slot workers, one-way latency L: the shards go in
// waves of k, each d + 2L long, dispatched the moment the previous wave's replies arrive.
TEST(SimCluster, MakespanOfEqualShardsIsClosedFormOnOneAndTwoWorkers) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  const SimWorkload uniform = Measured(spec).WithUniformCost(0.01);  // 20 x 0.01 = 0.2 s/shard
  for (std::uint32_t workers : {1u, 2u}) {
    SCOPED_TRACE(std::to_string(workers) + " workers");
    SimOptions o = Quiet(workers);
    o.latency_seconds = 0.003;
    SimCluster cluster(uniform, o);
    Result<SimJobResult> run = cluster.Run(Sync(spec, 5));
    ASSERT_TRUE(run.ok()) << run.status().message();
    ASSERT_EQ(run->state, v1::JOB_STATE_DONE) << run->error;
    const double waves = std::ceil(5.0 / workers);
    EXPECT_NEAR(run->wall_seconds, waves * (0.2 + 2 * 0.003), 1e-6);
    EXPECT_EQ(run->calls, 5u);
    EXPECT_EQ(run->cancelled, 0u);
    EXPECT_EQ(run->backups, 0u);
    EXPECT_EQ(run->nodes_used, workers);
    // Per node: its shards' compute; 1 node: all 5, 2 nodes: 3 and 2.
    EXPECT_NEAR(run->compute_max_seconds, waves * 0.2, 1e-6);
    EXPECT_NEAR(run->compute_mean_seconds, 5 * 0.2 / workers, 1e-6);
  }
}

TEST(SimCluster, FirstKCancelsExactlyNMinusK) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  SimOptions o = Quiet(10);
  o.shard_sigma = 0.3;  // the first k back are not the first dispatched
  SimCluster cluster(Measured(spec), o);
  Result<SimJobResult> run = cluster.Run(FirstK(spec, 10, 3));
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->state, v1::JOB_STATE_DONE) << run->error;
  EXPECT_EQ(run->calls, 10u);
  EXPECT_EQ(run->cancelled, 7u);
  EXPECT_EQ(run->result.perturbations_evaluated(), 30u);
  EXPECT_EQ(run->result.collection(), "first-k");
  EXPECT_EQ(run->progress_miscounts, 0u);
  // Checked after each event: the first is an answer, so 9 of the 10 copies are still out.
  EXPECT_EQ(run->progress_max_in_flight, 9u);
}

TEST(SimCluster, AStragglerGetsABackupThatWins) {
  const v1::JobSpec spec = Spec({90}, 1.0);
  const SimWorkload uniform = Measured(spec).WithUniformCost(0.02);  // 30 x 0.02 = 0.6 s
  SimOptions o = Quiet(4);
  o.node_slowdowns = {20.0, 1.0, 1.0, 1.0};  // sim-node-0 takes 12 s for a shard
  SimCluster cluster(uniform, o);
  Result<SimJobResult> run = cluster.Run(Sync(spec, 3));
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->state, v1::JOB_STATE_DONE) << run->error;
  EXPECT_EQ(run->calls, 4u);
  EXPECT_EQ(run->backups, 1u);
  EXPECT_EQ(run->cancelled, 1u);  // the straggler's own copy
  EXPECT_EQ(run->progress_miscounts, 0u);
  EXPECT_EQ(run->progress_max_in_flight, 3u);  // the 3 shards at the first tick
  // The backup starts at the first tick past 3 x median = 1.8 s and takes 0.6 s.
  EXPECT_GE(run->wall_seconds, 2.4);
  EXPECT_LE(run->wall_seconds, 2.4 + 0.021);
}

TEST(SimCluster, WithoutBackupsTheStragglerSetsTheMakespan) {
  const v1::JobSpec spec = Spec({90}, 1.0);
  const SimWorkload uniform = Measured(spec).WithUniformCost(0.02);
  SimOptions o = Quiet(4);
  o.node_slowdowns = {20.0, 1.0, 1.0, 1.0};
  o.scheduler.backups = false;
  SimCluster cluster(uniform, o);
  Result<SimJobResult> run = cluster.Run(Sync(spec, 3));
  ASSERT_TRUE(run.ok()) << run.status().message();
  EXPECT_EQ(run->backups, 0u);
  EXPECT_NEAR(run->wall_seconds, 12.0, 1e-6);
}

// The RPC deadline is set from the scheduler's clock and enforced by the simulated transport:
// a shard that always takes longer fails --max-attempts times and fails the job, naming it.
TEST(SimCluster, AMissedDeadlineIsAFailureOfTheShard) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  SimOptions o = Quiet(2);
  o.scheduler.rpc_timeout = std::chrono::milliseconds(100);
  const SimWorkload slow = Measured(spec).WithUniformCost(0.01);  // 100 x 0.01 = 1 s > 0.1 s
  SimCluster cluster(slow, o);
  Result<SimJobResult> run = cluster.Run(Sync(spec, 1));
  ASSERT_TRUE(run.ok()) << run.status().message();
  EXPECT_EQ(run->state, v1::JOB_STATE_FAILED);
  EXPECT_NE(run->error.find("failed 3 times"), std::string::npos) << run->error;
  EXPECT_NE(run->error.find("DEADLINE_EXCEEDED"), std::string::npos) << run->error;
  EXPECT_EQ(run->deadline_exceeded, 3u);
  EXPECT_EQ(run->calls, 3u);
}

TEST(SimCluster, SyncCountsEqualTheLocalPlanWithFaultsAndStragglers) {
  const v1::JobSpec spec = Spec({60, 140}, 2.0);
  const ResolvedJob job = Resolve(spec);
  LocalPlanOptions local_options;
  local_options.threads = 1;
  Result<LocalPlanOutput> local = PlanLocal(job.model, job.schedule, local_options);
  ASSERT_TRUE(local.ok()) << local.status().message();
  v1::PlanResult expected = MakePlanResult(job, local->summary, 0, "sync");

  SimOptions o = Quiet(3);
  o.shard_sigma = 0.5;
  o.node_sigma = 0.3;
  o.fault_rate = 0.2;  // INTERNAL after compute: retried elsewhere with backoff
  o.scheduler.max_attempts = 20;
  o.latency_seconds = 0.01;
  o.jitter_seconds = 0.005;
  SimCluster cluster(Measured(spec), o);
  Result<SimJobResult> run = cluster.Run(Sync(spec, 7));
  ASSERT_TRUE(run.ok()) << run.status().message();
  ASSERT_EQ(run->state, v1::JOB_STATE_DONE) << run->error;
  EXPECT_GT(run->faults, 0u);
  EXPECT_EQ(run->progress_miscounts, 0u);
  EXPECT_GT(run->progress_max_in_flight, 0u);
  v1::PlanResult got = run->result;
  for (v1::PlanResult* r : {&got, &expected}) {
    r->clear_wall_time_seconds();
    r->clear_workers();
    r->clear_threads();
    r->clear_grasp_evaluations_per_second();  // of the wall time: simulated here
    r->clear_valid_evaluations_per_second();
  }
  EXPECT_EQ(got.DebugString(), expected.DebugString());
}

// The same Scheduler packing several shards per call (EvaluateShards through the simulated
// transport): the counts are still the local planner's, with faults that fail whole calls (each
// of their shards retried alone), and far fewer calls than shards.
TEST(SimCluster, PackedCallsGiveTheLocalPlanWithFewerCalls) {
  const v1::JobSpec spec = Spec({60, 140}, 2.0);
  const ResolvedJob job = Resolve(spec);
  LocalPlanOptions local_options;
  local_options.threads = 1;
  Result<LocalPlanOutput> local = PlanLocal(job.model, job.schedule, local_options);
  ASSERT_TRUE(local.ok()) << local.status().message();
  v1::PlanResult expected = MakePlanResult(job, local->summary, 0, "sync");
  for (const std::uint32_t per_call : {1u, 16u}) {
    SCOPED_TRACE(per_call);
    SimOptions o = Quiet(2);
    o.fault_rate = 0.1;
    o.scheduler.max_attempts = 20;
    o.scheduler.max_shards_per_call = per_call;
    o.scheduler.call_target = std::chrono::seconds(10);
    o.latency_seconds = 0.001;
    SimCluster cluster(Measured(spec), o);
    v1::SubmitRequest request = Sync(spec, 0);
    request.set_shard_size(2);  // 30 + 70 shards
    Result<SimJobResult> run = cluster.Run(request);
    ASSERT_TRUE(run.ok()) << run.status().message();
    ASSERT_EQ(run->state, v1::JOB_STATE_DONE) << run->error;
    v1::PlanResult got = run->result;
    for (v1::PlanResult* r : {&got, &expected}) {
      r->clear_wall_time_seconds();
      r->clear_workers();
      r->clear_threads();
      r->clear_grasp_evaluations_per_second();
      r->clear_valid_evaluations_per_second();
    }
    EXPECT_EQ(got.DebugString(), expected.DebugString());
    EXPECT_EQ(run->progress_miscounts, 0u);
    EXPECT_GT(run->progress_max_in_flight, 1u);
    if (per_call == 1) {
      EXPECT_GE(run->calls, 100u);
    } else {
      EXPECT_LT(run->calls, 80u);  // a shard that failed is then sent alone: ~1 call per retry
    }
  }
}

TEST(SimCluster, SameSeedSameRunOtherSeedOtherTimes) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  const auto run = [&](std::uint64_t seed) {
    SimOptions o = Quiet(5);
    o.seed = seed;
    o.shard_sigma = 0.4;
    o.node_sigma = 0.2;
    o.latency_seconds = 0.005;
    o.jitter_seconds = 0.002;
    SimCluster cluster(Measured(spec), o);
    Result<SimJobResult> r = cluster.Run(Sync(spec, 10));
    EXPECT_TRUE(r.ok()) << r.status().message();
    return r.ok() ? r.value() : SimJobResult();
  };
  const SimJobResult a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a.wall_seconds, b.wall_seconds);
  EXPECT_EQ(a.compute_max_seconds, b.compute_max_seconds);
  EXPECT_EQ(a.calls, b.calls);
  EXPECT_EQ(a.backups, b.backups);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.result.DebugString(), b.result.DebugString());
  EXPECT_NE(a.wall_seconds, c.wall_seconds);
}

TEST(SimWorkload, ReplaysCoresCountsAndScalesCosts) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  const ResolvedJob job = Resolve(spec);
  const SimWorkload& w = Measured(spec);
  std::vector<std::uint32_t> all(job.model.candidates.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const std::vector<std::uint32_t> some = {1, 4, 7};
  for (const IndexRange range : {IndexRange{0, 100}, IndexRange{13, 14}, IndexRange{40, 77}}) {
    for (const std::vector<std::uint32_t>* active : {&std::as_const(all), &some}) {
      Result<ShardCounts> core = EvaluateShard(job.model, range, *active, 1);
      ASSERT_TRUE(core.ok());
      const ShardCounts replay = w.Counts(range, *active);
      EXPECT_EQ(replay.successes, core->successes);
      EXPECT_EQ(replay.evaluated, core->evaluated);
      EXPECT_EQ(replay.rejected, core->rejected);
    }
  }
  const SimWorkload doubled = w.Scaled(2.0);
  EXPECT_NEAR(doubled.ComputeSeconds({0, 100}, all.size()) - w.setup_seconds(),
              2 * (w.ComputeSeconds({0, 100}, all.size()) - w.setup_seconds()), 1e-12);
  EXPECT_EQ(doubled.setup_seconds(), w.setup_seconds());
  EXPECT_EQ(doubled.resolve_seconds(), w.resolve_seconds());
  // A third of the candidates active: a third of the per-perturbation cost, plus the setup.
  const SimWorkload flat = w.WithUniformCost(0.003);
  const std::size_t third = all.size() / 3;
  EXPECT_NEAR(flat.ComputeSeconds({0, 10}, third),
              10 * 0.003 * static_cast<double>(third) / static_cast<double>(all.size()), 1e-12);
}

TEST(SimCluster, BadOptionsAreNamed) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  SimOptions o = Quiet(0);
  Result<SimJobResult> run = SimCluster(Measured(spec), o).Run(Sync(spec, 2));
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.status().message().find("nodes"), std::string::npos) << run.status().message();
  o = Quiet(2);
  o.latency_seconds = -1;
  run = SimCluster(Measured(spec), o).Run(Sync(spec, 2));
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.status().message().find("latency_seconds"), std::string::npos);
  // A job needing more indices than were measured.
  run = SimCluster(Measured(spec), Quiet(2)).Run(Sync(Spec({200}, 1.0), 2));
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.status().message().find("workload"), std::string::npos);
}

// The simulator refuses a request exactly as the service does (one check, admission.h): first-k
// with a shard_size, a mode the schema does not know, and n larger than a convergence block --
// each of which the simulator used to run.
TEST(SimCluster, RefusesWhatTheServiceRefuses) {
  const v1::JobSpec spec = Spec({100}, 1.0);
  v1::SubmitRequest with_size = FirstK(spec, 10, 3);
  with_size.set_shard_size(10);
  v1::SubmitRequest unknown_mode = Sync(spec, 2);
  unknown_mode.set_mode(static_cast<v1::CollectionMode>(77));
  v1::JobSpec converging = spec;
  converging.mutable_convergence()->set_enabled(true);
  converging.mutable_convergence()->set_check_every(20);
  const v1::SubmitRequest big_n = FirstK(converging, 50, 3);
  for (const v1::SubmitRequest& request : {with_size, unknown_mode, big_n}) {
    const ResolvedJob job = Resolve(request.job());
    const grpc::Status service =
        CheckCollection(request, job.schedule, AdmissionLimits{}.max_shards);
    ASSERT_FALSE(service.ok());
    Result<SimJobResult> run = SimCluster(Measured(spec), Quiet(2)).Run(request);
    ASSERT_FALSE(run.ok()) << service.error_message();
    EXPECT_EQ(run.status().message(), service.error_message());
  }
}

// The transcription of Table II against the paper's own summary of it (Section VI-E): the
// PiCloud runtimes' spread is 7.9% of the mean at 10 nodes and 20.3% at 500 (averaged over
// the three configurations).
TEST(TableII, TranscriptionMatchesThePapersText) {
  const auto rows = PaperTableII();
  ASSERT_EQ(rows.size(), 6u);
  const auto mean_cv = [](const TableIIRow& r) {
    double sum = 0;
    for (int c = 0; c < 3; ++c) sum += r.picloud_sd[c] / r.picloud_mean[c];
    return sum / 3;
  };
  EXPECT_NEAR(mean_cv(rows.front()), 0.079, 0.0015);
  EXPECT_NEAR(mean_cv(rows.back()), 0.203, 0.0015);
}

TEST(TableII, FitExplainsTheSpreadGrowingWithNodes) {
  const StragglerFit fit = FitTableII();
  EXPECT_GT(fit.node_var, 0);
  EXPECT_GT(fit.perturbation_var, 0);
  EXPECT_NEAR(fit.node_sigma, std::sqrt(std::log1p(fit.node_var)), 1e-12);
  // 18 points, two parameters: the fit is no better than a few percent of cv.
  EXPECT_LT(fit.rms_cv_error, 0.06);
}

}  // namespace
}  // namespace tolgrasp::coordinator
