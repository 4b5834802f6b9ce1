// Shards name their job by its SHA-256 (ShardRequest.job_hash, proto/job_digest.h): the part
// and job travel to a worker once, and a worker that lacks them answers FAILED_PRECONDITION
// "job unknown" and gets the whole spec on the retry -- which costs time, never a result: every
// job here equals its local plan bit for bit. A worker refuses a spec that does not hash to the
// name it is given, so its cache cannot be poisoned; requests of the older protocol (the whole
// spec, no name) are served as before.
#include <grpcpp/ext/health_check_service_server_builder_option.h>

#include "proto/job_digest.h"
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

std::unique_ptr<Process> StartWorker(const TempDir& dir, const std::string& name,
                                     std::vector<std::string> extra,
                                     const std::string& listen = "127.0.0.1:0") {
  std::vector<std::string> argv = {kWorkerBin, "--listen", listen, "--threads", "1"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File(name + ".log"));
}

std::unique_ptr<Process> StartCoordinator(const TempDir& dir, const std::string& workers,
                                          std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {
      kCoordinatorBin, "--listen",       "127.0.0.1:0",       "--workers", workers,
      "--db",          dir.File("c.db"), "--health-interval", "0.2"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File("coordinator.log"));
}

std::string Submit(const TempDir& dir, const std::string& coordinator,
                   const std::vector<std::string>& job, const std::vector<std::string>& extra,
                   const std::string& out) {
  std::vector<std::string> args = {"submit"};
  args.insert(args.end(), job.begin(), job.end());
  args.insert(args.end(), {"-c", coordinator, "--wait", "--quiet", "--out", out});
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult submit = RunCli(args, dir, 180s);
  EXPECT_EQ(submit.exit_code, 0) << submit.err;
  return CanonicalResult(out);
}

std::string Local(const TempDir& dir, const std::vector<std::string>& job, const std::string& out) {
  EXPECT_EQ(PlanLocally(job, dir, out), 0);
  return CanonicalResult(out);
}

// A worker whose cache is smaller than any job (--cache-mb 0.0001: about 100 bytes, a spec
// larger than its cache) keeps nothing but, unlike --cache-mb 0, cannot say so in its Info, so
// the coordinator names the job: the worker misses on every shard named by its hash: each is
// answered "job unknown", sent again with the spec (not an attempt, not a loss) and the job
// still equals the local plan.
TEST(JobCache, EveryMissIsAnsweredWithTheFullSpecAndTheResultIsIdentical) {
  TempDir dir;
  const std::vector<std::string> job = {
      ExamplePart("l_bracket"), "--rounds", "60,140", "--density", "4", "--seed", "3"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto worker = StartWorker(dir, "worker", {"--cache-mb", "0.0001"});
  const std::string address = worker->WaitForAddress();
  auto coordinator = StartCoordinator(dir, address, {"--worker-slots", "1"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "20"}, dir.File("remote.json")), local);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_NE(log.find("job unknown: "), std::string::npos) << log;
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  EXPECT_EQ(log.find("shard lost"), std::string::npos) << log;
  const v1::InfoResponse info = WorkerInfo(address);
  EXPECT_GE(info.job_cache_misses(), 5u);  // 10 shards: every named one missed
  EXPECT_EQ(info.job_cache_entries(), 0u);
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

// Two workers that cache nothing (--cache-mb 0), two slots each, 60 shards and little patience
// (--max-losses 1, --max-attempts 2). Their Info says so (job_cache_disabled), so every shard
// they are sent carries the spec: no shard bounces "job unknown" at all (before, the start-up
// bounces while a worker's first spec was in flight were uncounted and their number depended
// on timing), no shard fails, and the job equals the local plan. Every shard resolves its spec
// on the worker (a miss each time; nothing is kept).
TEST(JobCache, WorkersThatCacheNothingGetTheSpecWithEveryShardAndNeverBounce) {
  TempDir dir;
  const std::vector<std::string> job = {
      ExamplePart("l_bracket"), "--perturbations", "1200", "--density", "4", "--seed", "8"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto w0 = StartWorker(dir, "worker-0", {"--cache-mb", "0"});
  auto w1 = StartWorker(dir, "worker-1", {"--cache-mb", "0"});
  const std::string a0 = w0->WaitForAddress(), a1 = w1->WaitForAddress();
  EXPECT_TRUE(WorkerInfo(a0).job_cache_disabled());
  auto coordinator = StartCoordinator(
      dir, a0 + "," + a1,
      {"--worker-slots", "2", "--max-losses", "1", "--max-attempts", "2", "--max-shards-per-call",
       "1"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "20"}, dir.File("remote.json")), local);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  EXPECT_EQ(Count(log, "shard sent again with the job's spec"), 0u) << log;
  EXPECT_EQ(log.find("job unknown"), std::string::npos) << log;
  const v1::InfoResponse i0 = WorkerInfo(a0), i1 = WorkerInfo(a1);
  EXPECT_EQ(i0.job_cache_entries() + i1.job_cache_entries(), 0u);
  EXPECT_GE(i0.job_cache_misses() + i1.job_cache_misses(), 60u);  // one resolve per shard
  EXPECT_EQ(i0.job_cache_hits() + i1.job_cache_hits(), 0u);
}

// The worker is killed part-way and a new process takes its address with an empty cache: the
// coordinator still names the job, the new worker does not know it, gets the spec, and the
// result is the local plan's.
TEST(JobCache, WorkerRestartedMidJobLosesItsCacheAndTheResultIsIdentical) {
  TempDir dir;
  const std::vector<std::string> job = {
      ExamplePart("l_bracket"), "--perturbations", "20000", "--density", "20", "--angles", "15"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto worker = StartWorker(dir, "worker", {});
  const std::string address = worker->WaitForAddress();
  auto coordinator = StartCoordinator(dir, address, {"--worker-slots", "1"});
  const std::string c = coordinator->WaitForAddress();
  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), job.begin(), job.end());
  submit.insert(submit.end(), {"-c", c, "--shard-size", "250"});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string id = Trim(submitted.out);
  ASSERT_TRUE(WaitUntil([&] { return WorkerInfo(address).shards_served() >= 10; }, 120s));
  ASSERT_LT(WorkerInfo(address).shards_served(), 70u) << "restarted too late";
  worker->Signal(SIGKILL);
  worker->Reap(5s);
  worker = StartWorker(dir, "worker-restarted", {}, address);
  worker->WaitForAddress();
  const CliResult watched = RunCli({"watch", id, "-c", c, "-q"}, dir, 180s);
  ASSERT_EQ(watched.exit_code, 0) << watched.err << ReadFile(coordinator->log_path());
  ASSERT_EQ(RunCli({"result", id, "-c", c, "-q", "--out", dir.File("remote.json")}, dir).exit_code,
            0);
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), local);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_NE(log.find("job unknown: "), std::string::npos) << log;
  // The new process was asked for the job by name once, then served the rest from its cache.
  const v1::InfoResponse info = WorkerInfo(address);
  EXPECT_EQ(info.job_cache_entries(), 1u);
  EXPECT_GE(info.job_cache_hits(), 1u);
}

// Many tiny shards on two workers (16 slots each): the per-shard path at its busiest still
// reduces to exactly the local plan.
TEST(JobCache, ManyTinyShardsEqualTheLocalPlan) {
  TempDir dir;
  const std::vector<std::string> job = {
      ExamplePart("t_bracket"), "--perturbations", "3000", "--density", "2", "--seed", "11"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto w0 = StartWorker(dir, "worker-0", {});
  auto w1 = StartWorker(dir, "worker-1", {});
  const std::string workers = w0->WaitForAddress() + "," + w1->WaitForAddress();
  auto coordinator = StartCoordinator(dir, workers, {"--worker-slots", "16"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "1"}, dir.File("remote.json")), local);
}

// A worker of an earlier version: knows nothing of job_hash, answers a shard without its spec as
// those workers did, and evaluates the others on a real worker (with the name removed, as an
// old worker never sees it).
class OldProtocolWorker final : public v1::Worker::Service {
 public:
  explicit OldProtocolWorker(const std::string& real)
      : stub_(v1::Worker::NewStub(grpc::CreateChannel(real, grpc::InsecureChannelCredentials()))) {}
  grpc::Status EvaluateShard(grpc::ServerContext*, const v1::ShardRequest* request,
                             v1::ShardResponse* response) override {
    if (!request->has_job()) {
      ++refused;
      return {grpc::StatusCode::INVALID_ARGUMENT, "job: missing (a shard carries its whole job)"};
    }
    v1::ShardRequest old = *request;
    old.clear_job_hash();
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 30s);
    return stub_->EvaluateShard(&context, old, response);
  }
  grpc::Status Info(grpc::ServerContext*, const v1::InfoRequest* request,
                    v1::InfoResponse* response) override {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 5s);
    return stub_->Info(&context, *request, response);
  }
  std::atomic<int> refused{0};

 private:
  std::unique_ptr<v1::Worker::Stub> stub_;
};

TEST(JobCache, AWorkerOfAnEarlierVersionGetsTheSpecWithEveryShard) {
  TempDir dir;
  const std::vector<std::string> job = {ExamplePart("t_bracket"), "--perturbations", "200",
                                        "--seed", "4"};
  const std::string local = Local(dir, job, dir.File("local.json"));
  auto real = StartWorker(dir, "real", {});
  OldProtocolWorker old(real->WaitForAddress());
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&old);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(port, 0);
  auto coordinator =
      StartCoordinator(dir, "127.0.0.1:" + std::to_string(port), {"--worker-slots", "4"});
  const std::string c = coordinator->WaitForAddress();
  EXPECT_EQ(Submit(dir, c, job, {"--shard-size", "10"}, dir.File("remote.json")), local);
  // Refused by name at most once per slot in flight before the first refusal came back; every
  // later shard carried the spec.
  EXPECT_GE(old.refused.load(), 1);
  EXPECT_LE(old.refused.load(), 4);
  const std::string log = ReadFile(coordinator->log_path());
  EXPECT_NE(log.find("shard sent again with the job's spec (not an attempt)"), std::string::npos)
      << log;
  EXPECT_EQ(log.find("shard failed"), std::string::npos) << log;
  server->Shutdown();
}

class WorkerProtocol : public ::testing::Test {
 protected:
  void SetUp() override {
    worker_ = StartWorker(dir_, "worker", {});
    address_ = worker_->WaitForAddress();
    stub_ = v1::Worker::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
    Result<std::string> text = ReadTextFile(ExamplePart("t_bracket"));
    ASSERT_TRUE(text.ok());
    Result<v1::Part> part = ParsePartJson(text.value(), "t_bracket");
    ASSERT_TRUE(part.ok());
    *job_.mutable_part() = part.value();
    job_.set_perturbations(40);
    job_.set_seed(5);
    other_ = job_;
    other_.set_seed(6);
  }
  grpc::Status Call(const v1::ShardRequest& request, v1::ShardResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 30s);
    return stub_->EvaluateShard(&context, request, response);
  }
  v1::ShardRequest Request(const v1::JobSpec* job, const std::string& hash) {
    v1::ShardRequest request;
    request.set_job_id("protocol-test");
    if (job != nullptr) *request.mutable_job() = *job;
    request.set_job_hash(hash);
    request.mutable_range()->set_begin(3);
    request.mutable_range()->set_end(17);
    return request;
  }

  TempDir dir_;
  std::unique_ptr<Process> worker_;
  std::string address_;
  std::unique_ptr<v1::Worker::Stub> stub_;
  v1::JobSpec job_, other_;
};

TEST_F(WorkerProtocol, AMismatchedSpecIsEvaluatedAsSentAndNeverCached) {
  v1::ShardResponse response, own;
  // The spec of one job under the name of another: the spec is authoritative for the call (the
  // counts are the job's own), and it is cached under no name.
  grpc::Status s = Call(Request(&job_, JobDigest(other_)), &response);
  ASSERT_TRUE(s.ok()) << s.error_message();
  // ... so the other name is still unknown, and so is the job's own.
  s = Call(Request(nullptr, JobDigest(other_)), &own);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(s.error_message(), "job unknown: " + DigestHex(JobDigest(other_)));
  s = Call(Request(nullptr, JobDigest(job_)), &own);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(WorkerInfo(address_).job_cache_entries(), 0u);
  s = Call(Request(&job_, JobDigest(job_)), &own);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(std::vector<std::uint64_t>(response.successes().begin(), response.successes().end()),
            std::vector<std::uint64_t>(own.successes().begin(), own.successes().end()));
  // A name that is no SHA-256 at all.
  s = Call(Request(nullptr, "short"), &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("job_hash: "), std::string::npos) << s.error_message();
}

// A rolling upgrade: the coordinator knows a JobSpec field (here number 20) this worker does
// not. It serializes the field in number order, before `model` (40); the worker keeps it as an
// unknown field and writes it last, so the worker's hash differs from the name. The shard is
// evaluated from the spec sent (not refused: the scheduler would fail the job), and the name is
// not cached, so it can never stand for what the worker understood of the spec.
TEST_F(WorkerProtocol, ASpecWithAFieldThisWorkerDoesNotKnowIsEvaluatedButNotCached) {
  v1::JobSpec known = job_;
  known.set_model("default");
  v1::JobSpec tail;
  tail.set_model("default");
  v1::JobSpec head = known;
  head.clear_model();
  // Field 20, varint 7: tag (20 << 3 | 0) = 160 = 0xA0 0x01.
  const std::string sender =
      head.SerializeAsString() + std::string("\xA0\x01\x07", 3) + tail.SerializeAsString();
  v1::JobSpec received;
  ASSERT_TRUE(received.ParseFromString(sender));
  const std::string name = Sha256(sender);
  ASSERT_NE(JobDigest(received), name) << "the unknown field did not move";
  v1::ShardResponse newer, plain;
  grpc::Status s = Call(Request(&received, name), &newer);
  ASSERT_TRUE(s.ok()) << s.error_message();
  s = Call(Request(&known, JobDigest(known)), &plain);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(std::vector<std::uint64_t>(newer.successes().begin(), newer.successes().end()),
            std::vector<std::uint64_t>(plain.successes().begin(), plain.successes().end()));
  EXPECT_EQ(newer.evaluated(), plain.evaluated());
  // The sender's name was not entered; only the plain spec's own name is cached.
  s = Call(Request(nullptr, name), &newer);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_EQ(WorkerInfo(address_).job_cache_entries(), 1u);
}

TEST_F(WorkerProtocol, NamedShardsCountExactlyAsFullOnesAndOldRequestsStillWork) {
  // The older protocol: the whole job, no name.
  v1::ShardResponse old_style;
  ASSERT_TRUE(Call(Request(&job_, ""), &old_style).ok());
  ASSERT_GT(old_style.successes_size(), 0);
  // Full spec with its name, then the name alone: the same counts.
  v1::ShardResponse full, named;
  ASSERT_TRUE(Call(Request(&other_, JobDigest(other_)), &full).ok());
  grpc::Status s = Call(Request(nullptr, JobDigest(other_)), &named);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(std::vector<std::uint64_t>(named.successes().begin(), named.successes().end()),
            std::vector<std::uint64_t>(full.successes().begin(), full.successes().end()));
  EXPECT_EQ(named.evaluated(), full.evaluated());
  EXPECT_EQ(named.rejected(), full.rejected());
  // The older request resolved the same job under the same key: its name is known too.
  v1::ShardResponse named_old;
  s = Call(Request(nullptr, JobDigest(job_)), &named_old);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(std::vector<std::uint64_t>(named_old.successes().begin(), named_old.successes().end()),
            std::vector<std::uint64_t>(old_style.successes().begin(), old_style.successes().end()));
  const v1::InfoResponse info = WorkerInfo(address_);
  EXPECT_EQ(info.job_cache_entries(), 2u);
  EXPECT_GT(info.job_cache_bytes(), 0u);
}

}  // namespace
}  // namespace tolgrasp::e2e
