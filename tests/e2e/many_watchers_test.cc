// 400 concurrent Watch streams on one coordinator (issue 8, defect 6): Watch runs on gRPC's
// callback API with one hub thread, so the coordinator's thread count stays bounded (read
// from /proc/PID/status) instead of growing by one per stream; every stream gets its events
// and the job's DONE event, which carries the totals. The per-service health name
// tolgrasp.v1.Coordinator answers SERVING.

#include <atomic>

#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

int Threads(pid_t pid) {
  std::istringstream in(ReadFile("/proc/" + std::to_string(pid) + "/status"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.starts_with("Threads:")) return std::stoi(line.substr(8));
  }
  return -1;
}

TEST(ManyWatchers, FourHundredWatchStreamsDoNotNeedFourHundredThreads) {
  TempDir dir;
  Cluster cluster(dir, 1, 1);
  // A job that runs for a while: 36 M grasp evaluations on one single-threaded worker.
  const CliResult submitted =
      RunCli({"submit", ExamplePart("l_bracket"), "--perturbations", "20000", "--density", "20",
              "--angles", "15", "-c", cluster.coordinator(), "--shard-size", "500"},
             dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  const int idle_threads = Threads(cluster.coordinator_pid());

  constexpr int kStreams = 400;
  // Eight connections (distinct channel arguments keep them apart), 50 streams each.
  std::vector<std::unique_ptr<v1::Coordinator::Stub>> stubs;
  for (int c = 0; c < 8; ++c) {
    grpc::ChannelArguments args;
    args.SetInt("tolgrasp.test_connection", c);
    stubs.push_back(v1::Coordinator::NewStub(grpc::CreateCustomChannel(
        cluster.coordinator(), grpc::InsecureChannelCredentials(), args)));
  }
  auto& stub = stubs.front();
  std::atomic<int> open{0}, done_events{0}, with_totals{0}, errors{0};
  std::vector<std::thread> watchers;
  // 400 client threads each blocked in Read(): the client side needs them, the server not.
  for (int i = 0; i < kStreams; ++i) {
    watchers.emplace_back([&, i] {
      v1::Coordinator::Stub& mine = *stubs[static_cast<std::size_t>(i % 8)];
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + 120s);
      v1::JobRef ref;
      ref.set_job_id(job);
      auto reader = mine.Watch(&context, ref);
      v1::ProgressEvent event;
      bool counted = false;
      while (reader->Read(&event)) {
        if (!counted) {
          ++open;
          counted = true;
        }
        if (event.state() == v1::JOB_STATE_DONE) {
          ++done_events;
          if (event.perturbations_total() == 20000 && event.perturbations_done() == 20000) {
            ++with_totals;
          }
        }
      }
      if (!reader->Finish().ok()) ++errors;
    });
  }
  ASSERT_TRUE(WaitUntil([&] { return open.load() == kStreams; }, 60s)) << open.load();
  const int watching_threads = Threads(cluster.coordinator_pid());
  for (std::thread& t : watchers) t.join();
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(done_events.load(), kStreams);
  EXPECT_EQ(with_totals.load(), kStreams) << "the DONE event carries the totals";
  // One thread per stream would be > 400 more; the callback API needs a handful.
  EXPECT_LT(watching_threads - idle_threads, 40)
      << "idle " << idle_threads << ", with " << kStreams << " streams " << watching_threads;
  RecordProperty("coordinator_threads_idle", idle_threads);
  RecordProperty("coordinator_threads_400_watches", watching_threads);

  // A stream for a job that ended long ago gets its DONE event with the totals too.
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::JobRef ref;
  ref.set_job_id(job);
  auto reader = stub->Watch(&context, ref);
  v1::ProgressEvent event;
  ASSERT_TRUE(reader->Read(&event));
  EXPECT_EQ(event.state(), v1::JOB_STATE_DONE);
  EXPECT_EQ(event.perturbations_total(), 20000u);
  EXPECT_FALSE(reader->Read(&event));
  EXPECT_TRUE(reader->Finish().ok());

  ref.set_job_id("job-999999");
  grpc::ClientContext missing;
  missing.set_deadline(std::chrono::system_clock::now() + 10s);
  auto none = stub->Watch(&missing, ref);
  EXPECT_FALSE(none->Read(&event));
  EXPECT_EQ(none->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(ManyWatchers, TheCoordinatorAnswersHealthForItsServiceName) {
  TempDir dir;
  Cluster cluster(dir, 1, 1);
  EXPECT_EQ(HealthStatus(cluster.coordinator(), "tolgrasp.v1.Coordinator"), 1);  // SERVING
  EXPECT_EQ(HealthStatus(cluster.coordinator(), "tolgrasp.v1.NoSuchService"),
            -static_cast<int>(grpc::StatusCode::NOT_FOUND));
}

}  // namespace
}  // namespace tolgrasp::e2e
