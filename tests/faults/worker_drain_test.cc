// Graceful drain (issue 8, defect 1): a worker that gets SIGTERM -- what a Kubernetes rollout,
// scale-down or node drain does -- says so (health NOT_SERVING, then UNAVAILABLE "worker
// draining" for new and stopped shards); the coordinator takes it out of the pool at once and
// requeues its shards elsewhere without counting an attempt, so a rolling restart of every
// worker, twice, during a job leaves the job DONE and bit-identical to `tolgrasp plan`.
#include "proto/drain.h"
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

v1::ListWorkersResponse Workers(const std::string& coordinator) {
  auto stub = v1::Coordinator::NewStub(
      grpc::CreateChannel(coordinator, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::ListWorkersResponse response;
  const grpc::Status status = stub->ListWorkers(&context, v1::ListWorkersRequest(), &response);
  if (!status.ok()) throw std::runtime_error("ListWorkers: " + status.error_message());
  return response;
}

bool Healthy(const std::string& coordinator, const std::string& worker) {
  const v1::ListWorkersResponse workers = Workers(coordinator);
  for (const v1::WorkerStatus& w : workers.workers()) {
    if (w.address() == worker) return w.healthy();
  }
  return false;
}

v1::JobState StateOf(const std::string& coordinator, const std::string& job) {
  auto stub = v1::Coordinator::NewStub(
      grpc::CreateChannel(coordinator, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::JobRef ref;
  ref.set_job_id(job);
  v1::ResultResponse response;
  const grpc::Status status = stub->Result(&context, ref, &response);
  if (!status.ok()) throw std::runtime_error("Result: " + status.error_message());
  return response.state();
}

TEST(WorkerDrain, SigtermTurnsHealthNotServingAndAnswersShardsDraining) {
  TempDir dir;
  Process worker({kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1", "--drain-seconds", "5"},
                 dir.File("worker.log"));
  const std::string address = worker.WaitForAddress();
  EXPECT_EQ(HealthStatus(address, ""), 1);
  EXPECT_EQ(HealthStatus(address, "tolgrasp.v1.Worker"), 1);  // the per-service name
  EXPECT_EQ(HealthStatus(address, "no.such.Service"),
            -static_cast<int>(grpc::StatusCode::NOT_FOUND));

  worker.Signal(SIGTERM);
  ASSERT_TRUE(WaitUntil([&] { return HealthStatus(address, "") == 2; }, 3s))
      << ReadFile(worker.log_path());
  EXPECT_EQ(HealthStatus(address, "tolgrasp.v1.Worker"), 2);

  // A shard sent now is handed back with the reason the coordinator recognises.
  Result<v1::JobSpec> spec = ParseJobJson(
      R"({"part": )" + ReadFile(ExamplePart("l_bracket")) + R"(, "perturbations": 100})", "job");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  v1::ShardRequest request;
  *request.mutable_job() = spec.value();
  request.mutable_range()->set_begin(0);
  request.mutable_range()->set_end(10);
  auto stub = v1::Worker::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::ShardResponse response;
  const grpc::Status status = stub->EvaluateShard(&context, request, &response);
  EXPECT_TRUE(IsDrainingStatus(status))
      << static_cast<int>(status.error_code()) << " " << status.error_message();
  EXPECT_TRUE(worker.Reap(15s)) << "a draining worker exits after --drain-seconds";
}

// 1800 candidates x 150000 perturbations (270 M grasp evaluations) in 300 shards of 500: over
// 10 s on two single-threaded workers even on a fast idle machine (~12 M evaluations/s per
// thread), so the four restarts (each ~1.5 s: 1 s of draining, a restart, a health probe) all
// happen while it runs -- the test checks that they did.
const std::vector<std::string> kJob = {
    ExamplePart("l_bracket"), "--perturbations", "150000", "--density", "20", "--angles", "15"};

TEST(WorkerDrain, RollingRestartOfEveryWorkerTwiceLeavesTheJobDoneAndIdentical) {
  TempDir dir;
  ASSERT_EQ(PlanLocally(kJob, dir, dir.File("local.json"), 400s), 0);

  Cluster cluster(dir, 2, 1, {"--rpc-timeout", "60"});
  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), kJob.begin(), kJob.end());
  submit.insert(submit.end(), {"-c", cluster.coordinator(), "--shard-size", "500"});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  ASSERT_TRUE(WaitUntil([&] { return cluster.TotalServed() >= 2; }, 60s));

  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < cluster.workers().size(); ++i) {
      ASSERT_EQ(StateOf(cluster.coordinator(), job), v1::JOB_STATE_RUNNING)
          << "pass " << pass << ", worker " << i << ": the job must still run\n"
          << cluster.coordinator_log();
      ASSERT_TRUE(cluster.TerminateWorker(i)) << "worker " << i << " did not exit on SIGTERM";
      cluster.RestartWorker(i);
      ASSERT_TRUE(WaitUntil([&] { return Healthy(cluster.coordinator(), cluster.workers()[i]); },
                            15s, 50ms))
          << cluster.coordinator_log();
    }
  }

  const CliResult watched = RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir, 400s);
  ASSERT_EQ(watched.exit_code, 0) << watched.out << watched.err << cluster.coordinator_log();
  ASSERT_EQ(
      RunCli({"result", job, "-c", cluster.coordinator(), "-q", "--out", dir.File("remote.json")},
             dir)
          .exit_code,
      0);
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), CanonicalResult(dir.File("local.json")));
  const std::string log = cluster.coordinator_log();
  // The drains were seen as drains: shards handed back, none counted as a failed attempt.
  EXPECT_NE(log.find("requeued (not an attempt): "), std::string::npos) << log;
  EXPECT_NE(log.find(" draining: out of the pool"), std::string::npos) << log;
  EXPECT_EQ(log.find(" failed ("), std::string::npos) << log;
}

}  // namespace
}  // namespace tolgrasp::e2e
