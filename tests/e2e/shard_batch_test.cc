// Several shards per call (Worker.EvaluateShards, docs/operations.md "Several shards per call"):
// the coordinator packs a job's small ready shards into one call; every shard is still reduced,
// retried, cancelled and named on its own. Real worker and coordinator processes on loopback
// (and, for a worker of an earlier version, an in-process gRPC server that serves only
// EvaluateShard), real SQLite; every cluster result equals the local plan bit for bit.
#include <grpcpp/grpcpp.h>

#include "proto/grpc_server.h"
#include "proto/job_digest.h"
#include "tests/e2e/cluster_harness.h"
#include "worker/worker_service.h"

namespace tolgrasp::e2e {
namespace {

std::unique_ptr<Process> StartWorker(const TempDir& dir, const std::string& name,
                                     std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File(name + ".log"));
}

std::unique_ptr<Process> StartCoordinator(const TempDir& dir, const std::string& workers,
                                          std::vector<std::string> extra = {},
                                          const std::string& name = "coordinator") {
  std::vector<std::string> argv = {kCoordinatorBin, "--listen", "127.0.0.1:0", "--workers",
                                   workers, "--db", dir.File(name + ".db"), "--health-interval",
                                   "0.2"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File(name + ".log"));
}

std::string Submit(const TempDir& dir, const std::string& coordinator,
                   const std::vector<std::string>& job, const std::vector<std::string>& extra,
                   const std::string& out) {
  std::vector<std::string> args = {"submit"};
  args.insert(args.end(), job.begin(), job.end());
  args.insert(args.end(), {"-c", coordinator, "--wait", "--quiet", "--out", out});
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult submit = RunCli(args, dir, 240s);
  EXPECT_EQ(submit.exit_code, 0) << submit.err;
  return CanonicalResult(out);
}

std::string SubmitNoWait(const TempDir& dir, const std::string& coordinator,
                         const std::vector<std::string>& job,
                         const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"submit"};
  args.insert(args.end(), job.begin(), job.end());
  args.insert(args.end(), {"-c", coordinator});
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult submit = RunCli(args, dir);
  EXPECT_EQ(submit.exit_code, 0) << submit.err;
  return Trim(submit.out);
}

std::string Local(const TempDir& dir, const std::vector<std::string>& job, const std::string& out) {
  EXPECT_EQ(PlanLocally(job, dir, out, 240s), 0);
  return CanonicalResult(out);
}

// Lines of `log` containing both `a` and `b`.
std::size_t CountLines(const std::string& log, const std::string& a, const std::string& b) {
  std::size_t n = 0;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.find(a) != std::string::npos && line.find(b) != std::string::npos) ++n;
  }
  return n;
}

// An adaptive job of 100 small shards: packed into calls (the workers served batches) it equals
// the same job sent one shard per call (--max-shards-per-call 1: no batch at all) and the
// local plan, bit for bit.
TEST(ShardBatch, PackedShardsEqualSingleShardsAndTheLocalPlan) {
  TempDir dir;
  const std::vector<std::string> job = {ExamplePart("l_bracket"), "--rounds", "400,600",
                                        "--density", "4", "--seed", "5"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  for (const bool packed : {false, true}) {
    SCOPED_TRACE(packed ? "packed" : "single");
    auto w0 = StartWorker(dir, packed ? "p0" : "s0");
    auto w1 = StartWorker(dir, packed ? "p1" : "s1");
    const std::string a0 = w0->WaitForAddress(), a1 = w1->WaitForAddress();
    auto coordinator =
        StartCoordinator(dir, a0 + "," + a1,
                         {"--worker-slots", "4", "--max-shards-per-call", packed ? "16" : "1"},
                         packed ? "packed" : "single");
    const std::string c = coordinator->WaitForAddress();
    EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "10"}, dir.File("remote.json")), local);
    const std::uint64_t batches = WorkerInfo(a0).batches_served() + WorkerInfo(a1).batches_served();
    const std::uint64_t served = WorkerInfo(a0).shards_served() + WorkerInfo(a1).shards_served();
    EXPECT_GE(served, 100u);  // 40 + 60 shards, plus any backups
    if (packed) {
      EXPECT_GE(batches, 1u);
      EXPECT_LT(batches, 100u);
    } else {
      EXPECT_EQ(batches, 0u);
    }
    const std::string log = ReadFile(coordinator->log_path());
    EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  }
}

// A worker killed while it runs a call of several shards: each of them is lost on its own
// (counted towards --max-losses, not --max-attempts) and rescheduled on its own; the job ends
// DONE and equals the local plan. With one slot per worker, more than one shard lost at the
// kill is only possible because one call carried several.
TEST(ShardBatch, AWorkerKilledMidBatchLosesNoShard) {
  TempDir dir;
  // ~5 s on 2 idle workers (8,000 perturbations finished in 0.5 s, before a second call).
  const std::vector<std::string> job = {ExamplePart("l_bracket"), "--perturbations", "80000",
                                        "--density", "20", "--angles", "15"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto w0 = StartWorker(dir, "w0");
  auto w1 = StartWorker(dir, "w1");
  const std::string a0 = w0->WaitForAddress(), a1 = w1->WaitForAddress();
  // Calls of ~1 s of compute: the kill lands inside one.
  auto coordinator = StartCoordinator(
      dir, a0 + "," + a1, {"--worker-slots", "1", "--call-target-ms", "1000", "--no-backups"});
  const std::string c = coordinator->WaitForAddress();
  const std::string id = SubmitNoWait(dir, c, job, {"--shard-size", "50"});
  // After a first call of several shards came back, a moment when the next is in flight (a
  // poll, not a fixed sleep: under load the gap between calls can outlast any sleep).
  ASSERT_TRUE(WaitUntil(
      [&] {
        const v1::InfoResponse i = WorkerInfo(a0);
        return i.batches_served() >= 1 && i.shards_in_flight() == 1;
      },
      120s))
      << "no call in flight to kill\n" << ReadFile(coordinator->log_path());
  w0->Signal(SIGKILL);
  w0->Reap(5s);
  const CliResult watched = RunCli({"watch", id, "-c", c, "-q"}, dir, 240s);
  ASSERT_EQ(watched.exit_code, 0) << watched.err << ReadFile(coordinator->log_path());
  ASSERT_EQ(RunCli({"result", id, "-c", c, "-q", "--out", dir.File("remote.json")}, dir).exit_code,
            0);
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), local);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_GE(CountLines(log, "shard lost", a0), 2u) << log;
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
}

// A worker of an earlier version: it serves EvaluateShard only, so EvaluateShards is gRPC's
// UNIMPLEMENTED. Its Info (this version's) claims batches, so the coordinator tries one; the
// answer sends that call's shards again (counted nowhere) and that worker single shards from
// then on, while the other worker keeps getting calls of several. The job equals the local plan.
// A worker service in front of a real WorkerService: forwards every call; the tests' variants
// below override only the call they change (an earlier version, a poison shard, an Info that
// omits or changes a field).
class ForwardingWorker : public v1::Worker::Service {
 public:
  explicit ForwardingWorker(worker::WorkerService& inner) : inner_(inner) {}
  grpc::Status EvaluateShard(grpc::ServerContext* context, const v1::ShardRequest* request,
                             v1::ShardResponse* response) override {
    return inner_.EvaluateShard(context, request, response);
  }
  grpc::Status EvaluateShards(grpc::ServerContext* context, const v1::ShardBatchRequest* request,
                              v1::ShardBatchResponse* response) override {
    return inner_.EvaluateShards(context, request, response);
  }
  grpc::Status Info(grpc::ServerContext* context, const v1::InfoRequest* request,
                    v1::InfoResponse* response) override {
    return inner_.Info(context, request, response);
  }

 protected:
  worker::WorkerService& inner_;
};

class SingleShardOnlyWorker final : public ForwardingWorker {
 public:
  using ForwardingWorker::ForwardingWorker;
  // The generated service's own answer for a method it does not implement (UNIMPLEMENTED).
  grpc::Status EvaluateShards(grpc::ServerContext* context, const v1::ShardBatchRequest* request,
                              v1::ShardBatchResponse* response) override {
    return v1::Worker::Service::EvaluateShards(context, request, response);
  }
};

TEST(ShardBatch, AWorkerWithoutTheBatchCallGetsSingleShardsAndTheResultIsIdentical) {
  TempDir dir;
  const std::vector<std::string> job = {ExamplePart("l_bracket"), "--rounds", "600,600",
                                        "--density", "4", "--seed", "9"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  worker::WorkerOptions options;
  options.threads = 1;
  options.name = "single-shard-only";
  worker::WorkerService inner(options);
  SingleShardOnlyWorker old_worker(inner);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartGrpcServer("127.0.0.1:0", &old_worker, 64, &port);
  ASSERT_TRUE(server);
  const std::string old_address = "127.0.0.1:" + std::to_string(port);
  auto w1 = StartWorker(dir, "w1");
  const std::string a1 = w1->WaitForAddress();
  auto coordinator = StartCoordinator(dir, old_address + "," + a1, {"--worker-slots", "4"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "10"}, dir.File("remote.json")), local);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_EQ(CountLines(log, "worker has no EvaluateShards", old_address), 1u) << log;
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  EXPECT_GE(WorkerInfo(old_address).shards_served(), 1u);  // it kept working, one by one
  EXPECT_EQ(WorkerInfo(old_address).batches_served(), 0u);
  EXPECT_GE(WorkerInfo(a1).batches_served(), 1u);
  server->Shutdown(std::chrono::system_clock::now() + 1s);
}

// Calls of several shards name their job like single ones: a worker whose cache is smaller than
// any job (--cache-mb 0.0001; with 0 its Info would say so and it would get the spec every
// time, JobCache.WorkersThatCacheNothing...) answers
// every named call "job unknown", every shard of it goes again with the spec (not an attempt),
// the worker then gets the spec with every call, and the job equals the local plan.
TEST(ShardBatch, JobUnknownInsideABatchResendsItsShardsWithTheSpec) {
  TempDir dir;
  const std::vector<std::string> job = {ExamplePart("l_bracket"), "--rounds", "300,500",
                                        "--density", "4", "--seed", "4"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto w0 = StartWorker(dir, "w0", {"--cache-mb", "0.0001"});
  const std::string a0 = w0->WaitForAddress();
  auto coordinator = StartCoordinator(dir, a0, {"--worker-slots", "2", "--max-losses", "3"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "10"}, dir.File("remote.json")), local);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_NE(log.find("job unknown: "), std::string::npos) << log;
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  const v1::InfoResponse info = WorkerInfo(a0);
  EXPECT_GE(info.batches_served(), 1u);
  EXPECT_EQ(info.job_cache_entries(), 0u);
}

// First-k with calls of several shards: exactly k shards are reduced (each on its own, in the
// order their answers are read), the others are dropped, and perturbations_used lists exactly
// the k shards' indices.
TEST(ShardBatch, FirstKWithBatchesReducesExactlyKShards) {
  TempDir dir;
  auto w0 = StartWorker(dir, "w0");
  auto w1 = StartWorker(dir, "w1");
  const std::string a0 = w0->WaitForAddress(), a1 = w1->WaitForAddress();
  auto coordinator = StartCoordinator(dir, a0 + "," + a1, {"--worker-slots", "2"});
  const std::string c = coordinator->WaitForAddress();
  constexpr std::uint64_t kShards = 200, kFirst = 150, kShardSize = 10;
  const std::string out = dir.File("first-k.json");
  const CliResult submit = RunCli(
      {"submit", ExamplePart("l_bracket"), "--rounds", std::to_string(kShards * kShardSize) + ",2000",
       "--density", "4", "-c", c, "--mode", "first-k", "--shards", std::to_string(kShards),
       "--first", std::to_string(kFirst), "--wait", "--quiet", "--out", out},
      dir, 240s);
  ASSERT_EQ(submit.exit_code, 0) << submit.err << ReadFile(coordinator->log_path());
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(out), out);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->collection(), "first-k");
  EXPECT_EQ(result->perturbations_evaluated(), 2 * kFirst * kShardSize);  // two rounds
  std::uint64_t used = 0;
  for (const v1::IndexRange& r : result->perturbations_used()) {
    EXPECT_EQ(r.begin() % kShardSize, 0u) << r.begin();
    EXPECT_EQ(r.end() % kShardSize, 0u) << r.end();
    used += r.end() - r.begin();
  }
  EXPECT_EQ(used, 2 * kFirst * kShardSize);
  EXPECT_GE(WorkerInfo(a0).batches_served() + WorkerInfo(a1).batches_served(), 1u);
}

// Cancelling a job whose calls each carry ~20 s of shards: every call is cancelled at once (all
// its shards are unwanted), so the workers are idle within a few seconds, not after the calls.
TEST(ShardBatch, CancellingAJobCancelsItsCallsOfSeveralShards) {
  TempDir dir;
  auto w0 = StartWorker(dir, "w0");
  auto w1 = StartWorker(dir, "w1");
  const std::string a0 = w0->WaitForAddress(), a1 = w1->WaitForAddress();
  auto coordinator = StartCoordinator(
      dir, a0 + "," + a1,
      {"--worker-slots", "1", "--call-target-ms", "20000", "--max-shards-per-call", "2000",
       "--no-backups"});
  const std::string c = coordinator->WaitForAddress();
  const std::string id = SubmitNoWait(
      dir, c,
      {ExamplePart("l_bracket"), "--perturbations", "200000", "--density", "20", "--angles", "15"},
      {"--shard-size", "20"});
  // The first (single) shards measure the job; then calls of several go out.
  ASSERT_TRUE(WaitUntil(
      [&] {
        const v1::InfoResponse i0 = WorkerInfo(a0), i1 = WorkerInfo(a1);
        return i0.shards_served() + i1.shards_served() >= 4 && i0.shards_in_flight() == 1 &&
               i1.shards_in_flight() == 1;
      },
      120s))
      << ReadFile(coordinator->log_path());
  std::this_thread::sleep_for(300ms);  // well inside the ~20 s calls
  const std::uint64_t served_before = WorkerInfo(a0).shards_served() + WorkerInfo(a1).shards_served();
  const CliResult cancelled = RunCli({"cancel", id, "-c", c}, dir);
  ASSERT_EQ(cancelled.exit_code, 0) << cancelled.err;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(WaitUntil(
      [&] { return WorkerInfo(a0).shards_in_flight() + WorkerInfo(a1).shards_in_flight() == 0; },
      10s))
      << ReadFile(coordinator->log_path());
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
  EXPECT_GE(WorkerInfo(a0).shards_cancelled() + WorkerInfo(a1).shards_cancelled(), 1u);
  // The calls were of many shards: far fewer shards were served than a call would have done.
  EXPECT_LT(WorkerInfo(a0).shards_served() + WorkerInfo(a1).shards_served(), served_before + 500);
  const CliResult status = RunCli({"watch", id, "-c", c, "-q"}, dir);
  EXPECT_NE(status.exit_code, 0);  // not DONE
}

// The worker's batch call itself: one bad range fails that shard alone, the others' counts are
// those EvaluateShard gives for the same ranges, and results come back in the shards' order.
TEST(ShardBatch, OneBadShardFailsAloneAndTheOthersEqualSingleCalls) {
  worker::WorkerOptions options;
  options.threads = 2;
  worker::WorkerService service(options);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartGrpcServer("127.0.0.1:0", &service, 64, &port);
  ASSERT_TRUE(server);
  auto stub = v1::Worker::NewStub(grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                                      grpc::InsecureChannelCredentials()));
  const std::string path = ExamplePart("l_bracket");
  Result<v1::Part> part = ParsePartJson(ReadFile(path), path);
  ASSERT_TRUE(part.ok()) << part.status().message();
  v1::JobSpec spec;
  *spec.mutable_part() = part.value();
  spec.add_perturbations_per_round(300);
  spec.mutable_candidates()->set_density(4);
  spec.set_seed(11);

  v1::ShardBatchRequest batch;
  batch.set_job_id("j");
  batch.set_job_hash(JobDigest(spec));
  *batch.mutable_job() = spec;
  const std::pair<std::uint64_t, std::uint64_t> ranges[] = {{0, 40}, {40, 40}, {40, 300}, {7, 301}};
  for (std::size_t i = 0; i < std::size(ranges); ++i) {
    v1::BatchShard* shard = batch.add_shards();
    shard->set_shard(100 + i);
    shard->mutable_range()->set_begin(ranges[i].first);
    shard->mutable_range()->set_end(ranges[i].second);
  }
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 60s);
  v1::ShardBatchResponse answer;
  const grpc::Status status = stub->EvaluateShards(&context, batch, &answer);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(answer.results_size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(answer.results(i).shard(), 100u + static_cast<unsigned>(i));
  EXPECT_EQ(answer.results(1).code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_NE(answer.results(1).message().find("shards[1].range"), std::string::npos)
      << answer.results(1).message();
  EXPECT_EQ(answer.results(3).code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_NE(answer.results(3).message().find("shards[3].range.end: 301"), std::string::npos)
      << answer.results(3).message();
  for (int i : {0, 2}) {
    ASSERT_EQ(answer.results(i).code(), 0) << answer.results(i).message();
    v1::ShardRequest single;
    single.set_job_hash(JobDigest(spec));  // the batch left the job in the worker's cache
    single.mutable_range()->set_begin(ranges[i].first);
    single.mutable_range()->set_end(ranges[i].second);
    grpc::ClientContext one;
    one.set_deadline(std::chrono::system_clock::now() + 60s);
    v1::ShardResponse expected;
    ASSERT_TRUE(stub->EvaluateShard(&one, single, &expected).ok());
    const v1::ShardResponse& got = answer.results(i).response();
    EXPECT_EQ(got.evaluated(), expected.evaluated());
    EXPECT_EQ(got.rejected(), expected.rejected());
    EXPECT_EQ(std::vector<std::uint64_t>(got.successes().begin(), got.successes().end()),
              std::vector<std::uint64_t>(expected.successes().begin(), expected.successes().end()));
    EXPECT_GT(got.successes_size(), 0);
  }
  // A batch that names a job the worker does not hold is refused as a whole, as EvaluateShard.
  v1::ShardBatchRequest unknown = batch;
  unknown.clear_job();
  unknown.set_job_hash(std::string(kJobDigestBytes, 'x'));
  grpc::ClientContext context2;
  context2.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::ShardBatchResponse refused;
  const grpc::Status s2 = stub->EvaluateShards(&context2, unknown, &refused);
  EXPECT_EQ(s2.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(s2.error_message().starts_with("job unknown: ")) << s2.error_message();
  server->Shutdown(std::chrono::system_clock::now() + 1s);
}

// The worker's counters for a call cancelled part-way (its deadline passes while it runs):
// none of its shards is returned, so none counts as served (even those computed before the
// cancel) and every one of them counts as cancelled; a call answered OK counts all its shards
// as served.
TEST(ShardBatch, ACancelledCallCountsItsShardsAsCancelledNotServed) {
  worker::WorkerOptions options;
  options.threads = 2;
  worker::WorkerService service(options);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartGrpcServer("127.0.0.1:0", &service, 64, &port);
  ASSERT_TRUE(server);
  const std::string address = "127.0.0.1:" + std::to_string(port);
  auto stub = v1::Worker::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  const std::string path = ExamplePart("l_bracket");
  Result<v1::Part> part = ParsePartJson(ReadFile(path), path);
  ASSERT_TRUE(part.ok()) << part.status().message();
  v1::JobSpec spec;
  *spec.mutable_part() = part.value();
  constexpr std::uint64_t kShards = 1000, kShardSize = 10;
  spec.add_perturbations_per_round(kShards * kShardSize);
  spec.mutable_candidates()->set_density(100);
  spec.set_seed(3);
  v1::ShardBatchRequest batch;
  batch.set_job_id("j");
  batch.set_job_hash(JobDigest(spec));
  *batch.mutable_job() = spec;
  for (std::uint64_t i = 0; i < kShards; ++i) {
    v1::BatchShard* shard = batch.add_shards();
    shard->set_shard(i);
    shard->mutable_range()->set_begin(i * kShardSize);
    shard->mutable_range()->set_end((i + 1) * kShardSize);
  }
  // A short call first: answered OK, its shards count as served.
  v1::ShardBatchRequest small = batch;
  small.mutable_shards()->DeleteSubrange(2, kShards - 2);
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    v1::ShardBatchResponse answer;
    ASSERT_TRUE(stub->EvaluateShards(&context, small, &answer).ok());
  }
  const auto t0 = std::chrono::steady_clock::now();
  {
    grpc::ClientContext context;  // timed: sizes the cancelled call's deadline below
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    v1::ShardBatchResponse answer;
    ASSERT_TRUE(stub->EvaluateShards(&context, small, &answer).ok());
  }
  const auto per_two = std::chrono::steady_clock::now() - t0;  // ~2 shards of compute
  v1::InfoResponse info = WorkerInfo(address);
  EXPECT_EQ(info.shards_served(), 4u);
  EXPECT_EQ(info.shards_cancelled(), 0u);
  // Long enough for several shards to complete, far shorter than the whole call.
  const auto wait = std::max<std::chrono::steady_clock::duration>(per_two * 8, 300ms);
  ASSERT_GT(per_two * (kShards / 2), wait * 4) << "shards too fast for this test";
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::milliseconds>(wait));
  v1::ShardBatchResponse answer;
  const grpc::Status status = stub->EvaluateShards(&context, batch, &answer);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  ASSERT_TRUE(WaitUntil([&] { return WorkerInfo(address).shards_in_flight() == 0; }, 60s));
  info = WorkerInfo(address);
  EXPECT_EQ(info.shards_served(), 4u);  // only the two calls answered OK
  EXPECT_EQ(info.shards_cancelled(), kShards);
  EXPECT_EQ(info.batches_served(), 2u);
  server->Shutdown(std::chrono::system_clock::now() + 1s);
}

// A worker whose every call carrying one poison shard (the range beginning at `poison`) fails
// as a whole (INTERNAL, an attempt for each shard in it), as a shard that crashes its worker's
// call would; all other calls are the real worker's.
class PoisonShardWorker final : public ForwardingWorker {
 public:
  PoisonShardWorker(worker::WorkerService& inner, std::uint64_t poison)
      : ForwardingWorker(inner), poison_(poison) {}
  grpc::Status EvaluateShard(grpc::ServerContext* context, const v1::ShardRequest* request,
                             v1::ShardResponse* response) override {
    if (request->range().begin() == poison_) return Poisoned();
    return inner_.EvaluateShard(context, request, response);
  }
  grpc::Status EvaluateShards(grpc::ServerContext* context, const v1::ShardBatchRequest* request,
                              v1::ShardBatchResponse* response) override {
    for (const v1::BatchShard& shard : request->shards()) {
      if (shard.range().begin() == poison_) return Poisoned();
    }
    return inner_.EvaluateShards(context, request, response);
  }

 private:
  static grpc::Status Poisoned() { return {grpc::StatusCode::INTERNAL, "poison shard"}; }
  const std::uint64_t poison_;
};

// A shard whose calls always fail: once it failed it goes alone in its calls, so the healthy
// shards packed with it in its first call are charged one attempt and none after, and the job's
// error names the poison shard. (Packed with it again, they were charged each of its failures.)
TEST(ShardBatch, AShardThatFailedGoesAloneAndChargesNoHealthyShard) {
  TempDir dir;
  constexpr std::uint64_t kPoison = 200;
  worker::WorkerOptions options;
  options.threads = 1;
  std::vector<std::unique_ptr<worker::WorkerService>> inner;
  std::vector<std::unique_ptr<PoisonShardWorker>> poisoned;
  std::vector<std::unique_ptr<grpc::Server>> servers;
  std::string workers;
  for (int i = 0; i < 2; ++i) {
    options.name = "poison-" + std::to_string(i);
    inner.push_back(std::make_unique<worker::WorkerService>(options));
    poisoned.push_back(std::make_unique<PoisonShardWorker>(*inner.back(), kPoison));
    int port = 0;
    servers.push_back(StartGrpcServer("127.0.0.1:0", poisoned.back().get(), 64, &port));
    ASSERT_TRUE(servers.back());
    workers += (i ? "," : "") + std::string("127.0.0.1:") + std::to_string(port);
  }
  auto coordinator = StartCoordinator(
      dir, workers,
      {"--worker-slots", "1", "--max-attempts", "4", "--call-target-ms", "100000",
       "--no-backups"});
  const std::string c = coordinator->WaitForAddress();
  const CliResult submit =
      RunCli({"submit", ExamplePart("l_bracket"), "--perturbations", "2000", "--density", "4",
              "--shard-size", "10", "-c", c, "--wait", "--quiet", "--out", dir.File("r.json")},
             dir, 240s);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_NE(submit.exit_code, 0) << log;
  // The job failed on the poison shard's own attempts.
  const std::string poison = "[" + std::to_string(kPoison) + ", " + std::to_string(kPoison + 10) + ")";
  EXPECT_NE((submit.err + submit.out).find("shard " + poison), std::string::npos)
      << submit.err << submit.out << log;
  EXPECT_EQ(CountLines(log, "shard failed (4/4)", poison), 1u) << log;
  // It was packed (the first call of it carried others), and only that once.
  std::size_t healthy_first = 0, healthy_again = 0;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.find("shard failed") == std::string::npos || line.find(poison) != std::string::npos) {
      continue;
    }
    if (line.find("shard failed (1/") != std::string::npos) {
      ++healthy_first;
    } else {
      ++healthy_again;
    }
  }
  EXPECT_GE(healthy_first, 1u) << log;  // else the test did not pack the poison shard
  EXPECT_EQ(healthy_again, 0u) << log;
  for (auto& server : servers) server->Shutdown(std::chrono::system_clock::now() + 1s);
}

// A worker of this version whose Info hides max_message_bytes (as an earlier one would), so the
// coordinator sizes calls by its own --max-message-mb alone.
class NoMessageLimitInInfoWorker final : public ForwardingWorker {
 public:
  using ForwardingWorker::ForwardingWorker;
  grpc::Status Info(grpc::ServerContext* context, const v1::InfoRequest* request,
                    v1::InfoResponse* response) override {
    grpc::Status s = inner_.Info(context, request, response);
    response->clear_max_message_bytes();
    return s;
  }
};

// A worker with --max-message-mb 1 behind a coordinator with 64, a job of ~32,000 candidates in
// shards of one perturbation (~32 KB of answer each): 64 of them in a call would not fit the
// worker's answer. The coordinator packs to the worker's advertised limit; a worker that does not
// advertise it refuses a call too large up front (RESOURCE_EXHAUSTED naming --max-message-mb),
// and the coordinator splits the call (not an attempt). Both equal the local plan.
TEST(ShardBatch, AWorkerWithASmallerMessageLimitGetsCallsThatFit) {
  TempDir dir;
  const std::vector<std::string> job = {ExamplePart("l_bracket"), "--perturbations", "160",
                                        "--density", "400", "--angles", "15", "--seed", "2"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  const std::vector<std::string> extra = {"--worker-slots", "1", "--call-target-ms", "100000",
                                          "--max-attempts", "2"};
  {
    SCOPED_TRACE("advertised");
    auto w0 = StartWorker(dir, "w0", {"--max-message-mb", "1"});
    const std::string a0 = w0->WaitForAddress();
    EXPECT_EQ(WorkerInfo(a0).max_message_bytes(), 1u << 20);
    auto coordinator = StartCoordinator(dir, a0, extra, "advertised");
    const std::string c = coordinator->WaitForAddress();
    EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "1"}, dir.File("advertised.json")), local);
    const std::string log = ReadFile(coordinator->log_path());
    EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
    EXPECT_EQ(log.find("call too large"), std::string::npos) << log;  // sized right at once
    EXPECT_GE(WorkerInfo(a0).batches_served(), 2u) << log;
  }
  {
    SCOPED_TRACE("not advertised");
    worker::WorkerOptions options;
    options.threads = 1;
    options.name = "quiet-limit";
    options.max_message_bytes = std::size_t{1} << 20;
    worker::WorkerService inner(options);
    NoMessageLimitInInfoWorker quiet(inner);
    int port = 0;
    std::unique_ptr<grpc::Server> server = StartGrpcServer("127.0.0.1:0", &quiet, 1, &port);
    ASSERT_TRUE(server);
    const std::string address = "127.0.0.1:" + std::to_string(port);
    auto coordinator = StartCoordinator(dir, address, extra, "split");
    const std::string c = coordinator->WaitForAddress();
    EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "1"}, dir.File("split.json")), local);
    const std::string log = ReadFile(coordinator->log_path());
    EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
    EXPECT_GE(CountLines(log, "call too large for its worker", "--max-message-mb 1"), 1u) << log;
    EXPECT_GE(WorkerInfo(address).batches_served(), 2u) << log;
    server->Shutdown(std::chrono::system_clock::now() + 1s);
  }
}

// A worker at one address "upgraded in place": first without EvaluateShards (UNIMPLEMENTED,
// though its Info claims batches), then for a while an Info without max_batch_shards (the
// restart), then with both. The coordinator's "single shards from now on" lasts only until a
// probe reports batches again.
class UpgradedInPlaceWorker final : public ForwardingWorker {
 public:
  using ForwardingWorker::ForwardingWorker;
  std::atomic<bool> batches{false};
  std::atomic<std::uint32_t> info_max_batch_shards{1024};
  grpc::Status EvaluateShards(grpc::ServerContext* context, const v1::ShardBatchRequest* request,
                              v1::ShardBatchResponse* response) override {
    if (!batches.load()) return {grpc::StatusCode::UNIMPLEMENTED, "no EvaluateShards"};
    return inner_.EvaluateShards(context, request, response);
  }
  grpc::Status Info(grpc::ServerContext* context, const v1::InfoRequest* request,
                    v1::InfoResponse* response) override {
    grpc::Status s = inner_.Info(context, request, response);
    response->set_max_batch_shards(info_max_batch_shards.load());
    return s;
  }
};

TEST(ShardBatch, AWorkerUpgradedInPlaceGetsCallsOfSeveralShardsAgain) {
  TempDir dir;
  const std::vector<std::string> job = {ExamplePart("l_bracket"), "--rounds", "300,300",
                                        "--density", "4", "--seed", "9"};
  const std::vector<std::string> job2 = {ExamplePart("l_bracket"), "--rounds", "300,300",
                                         "--density", "4", "--seed", "10"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  const std::string local2 = Local(dir, job2, dir.File("local2.json"));
  worker::WorkerOptions options;
  options.threads = 1;
  options.name = "upgraded";
  worker::WorkerService inner(options);
  UpgradedInPlaceWorker upgraded(inner);
  int port = 0;
  std::unique_ptr<grpc::Server> server = StartGrpcServer("127.0.0.1:0", &upgraded, 64, &port);
  ASSERT_TRUE(server);
  const std::string address = "127.0.0.1:" + std::to_string(port);
  auto coordinator = StartCoordinator(dir, address, {"--worker-slots", "2"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "10"}, dir.File("before.json")), local);
  std::string log = ReadFile(coordinator->log_path());
  ASSERT_EQ(CountLines(log, "worker has no EvaluateShards", address), 1u) << log;
  EXPECT_EQ(WorkerInfo(address).batches_served(), 0u);
  // The restart: probes see an Info without batches, then the new version.
  upgraded.info_max_batch_shards = 0;
  std::this_thread::sleep_for(1s);  // health interval 0.2 s
  upgraded.batches = true;
  upgraded.info_max_batch_shards = 1024;
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(Submit(dir, c, job2, {"--shard-size", "10"}, dir.File("after.json")), local2);
  log = ReadFile(coordinator->log_path());
  EXPECT_GE(WorkerInfo(address).batches_served(), 1u) << log;
  EXPECT_EQ(CountLines(log, "worker has no EvaluateShards", address), 1u) << log;
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  server->Shutdown(std::chrono::system_clock::now() + 1s);
}

}  // namespace
}  // namespace tolgrasp::e2e
