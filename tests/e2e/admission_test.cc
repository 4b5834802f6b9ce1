// Limits enforced where the work is created, before it is created (issue 8, defects 3 and 4),
// against real coordinator and worker processes:
//   - a sync job cut into more shards per round than --max-shards is refused at Submit, fast,
//     naming the limit; so is one over --max-job-shards in all;
//   - a job whose shard requests could not fit --max-message-mb is refused at Submit;
//   - a worker refuses a candidate list over its own --max-candidates on every request;
//   - 16 concurrent clients x 100 submits: every one accepted, and --max-jobs never exceeded.
#include <atomic>
#include <mutex>
#include <set>

#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

std::unique_ptr<v1::Coordinator::Stub> CoordinatorStub(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(128 * 1024 * 1024);
  return v1::Coordinator::NewStub(
      grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
}

v1::SubmitRequest Job(const std::string& part_name, std::uint32_t perturbations) {
  Result<v1::Part> part = ParsePartJson(ReadFile(ExamplePart(part_name.c_str())), part_name);
  if (!part.ok()) throw std::runtime_error(part.status().message());
  v1::SubmitRequest request;
  *request.mutable_job()->mutable_part() = part.value();
  request.mutable_job()->set_perturbations(perturbations);
  request.set_mode(v1::COLLECTION_MODE_SYNC);
  return request;
}

grpc::Status Submit(v1::Coordinator::Stub& stub, const v1::SubmitRequest& request,
                    std::string* id = nullptr) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 30s);
  v1::SubmitResponse response;
  grpc::Status status = stub.Submit(&context, request, &response);
  if (id != nullptr) *id = response.job_id();
  return status;
}

// A coordinator whose only worker never answers: accepted jobs stay unfinished (what --max-jobs
// counts), and nothing but admission is measured.
std::unique_ptr<Process> IdleCoordinator(const TempDir& dir, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {kCoordinatorBin,  "--listen",          "127.0.0.1:0",
                                   "--workers",      "127.0.0.1:1",       "--db",
                                   dir.File("c.db"), "--health-interval", "5"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File("coordinator.log"));
}

TEST(Admission, SyncShardSizeOneOnTenMillionIsRefusedFastNamingTheLimit) {
  TempDir dir;
  auto coordinator = IdleCoordinator(dir);
  auto stub = CoordinatorStub(coordinator->WaitForAddress());
  v1::SubmitRequest request = Job("l_bracket", 10'000'000);
  request.set_shard_size(1);
  const auto start = std::chrono::steady_clock::now();
  const grpc::Status status = Submit(*stub, request);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_NE(status.error_message().find("max_shards = 100000"), std::string::npos)
      << status.error_message();
  EXPECT_NE(status.error_message().find("--max-shards"), std::string::npos);
  EXPECT_LT(seconds, 1.0);

  // The same cut on a small N is fine: the limit is on shards, not on shard_size.
  v1::SubmitRequest small = Job("l_bracket", 1000);
  small.set_shard_size(1);
  EXPECT_TRUE(Submit(*stub, small).ok());
}

TEST(Admission, TheWholeJobsShardCountIsBoundedToo) {
  TempDir dir;
  auto coordinator = IdleCoordinator(dir, {"--max-shards", "1000", "--max-job-shards", "5000"});
  auto stub = CoordinatorStub(coordinator->WaitForAddress());
  // 10 rounds of 1000 perturbations and the confirmation unit (500), one perturbation per
  // shard: 1000 shards per round (at the limit), 10500 in all (over it).
  v1::SubmitRequest request = Job("l_bracket", 0);
  for (int m = 0; m < 10; ++m) request.mutable_job()->add_perturbations_per_round(1000);
  request.mutable_job()->clear_perturbations();
  request.set_shard_size(1);
  const grpc::Status status = Submit(*stub, request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_NE(status.error_message().find("--max-job-shards"), std::string::npos)
      << status.error_message();
  request.set_shard_size(4);  // 2625 in all: accepted
  const grpc::Status ok = Submit(*stub, request);
  EXPECT_TRUE(ok.ok()) << ok.error_message();
}

TEST(Admission, AJobWhoseShardRequestsCannotFitTheMessageLimitIsRefusedAtSubmit) {
  TempDir dir;
  auto coordinator = IdleCoordinator(dir, {"--max-message-mb", "1"});
  auto stub = CoordinatorStub(coordinator->WaitForAddress());
  v1::SubmitRequest request = Job("l_bracket", 100);
  // The SubmitRequest itself fits 1 MiB (by 64 bytes); a shard request adds the active list.
  request.mutable_job()->mutable_part()->set_description(std::string(1000, 'x'));
  const std::size_t pad = 1024 * 1024 - 64 - request.ByteSizeLong();
  request.mutable_job()->mutable_part()->set_description(std::string(1000 + pad, 'x'));
  ASSERT_LT(request.ByteSizeLong(), 1024u * 1024u);
  const grpc::Status status = Submit(*stub, request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_NE(status.error_message().find("--max-message-mb 1"), std::string::npos)
      << status.error_message();
}

TEST(Admission, AWorkerRefusesACandidateListOverItsOwnLimit) {
  TempDir dir;
  Process worker(
      {kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1", "--max-candidates", "1000"},
      dir.File("worker.log"));
  auto stub = v1::Worker::NewStub(
      grpc::CreateChannel(worker.WaitForAddress(), grpc::InsecureChannelCredentials()));
  v1::ShardRequest request;
  *request.mutable_job() = Job("l_bracket", 100).job();
  request.mutable_range()->set_begin(0);
  request.mutable_range()->set_end(10);
  for (int i = 0; i < 1001; ++i) {
    v1::GraspPose* pose = request.add_candidates();
    pose->set_index(static_cast<std::uint32_t>(i));
    pose->mutable_contact()->set_x(40);
    pose->mutable_approach()->set_y(1);
    pose->set_side(1);
  }
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::ShardResponse response;
  const grpc::Status status = stub->EvaluateShard(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_NE(status.error_message().find("candidates: 1001"), std::string::npos)
      << status.error_message();
  EXPECT_NE(status.error_message().find("max_candidates = 1000"), std::string::npos);
}

TEST(Admission, SixteenConcurrentClientsSubmitAHundredJobsEachWithoutAnError) {
  TempDir dir;
  auto coordinator = IdleCoordinator(dir, {"--max-jobs", "2000"});
  const std::string address = coordinator->WaitForAddress();
  const v1::SubmitRequest request = Job("t_bracket", 100);
  std::atomic<int> errors{0};
  std::mutex mu;
  std::set<std::string> ids;
  std::string first_error;
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c) {
    clients.emplace_back([&] {
      auto stub = CoordinatorStub(address);  // a channel per client, as separate programs have
      for (int i = 0; i < 100; ++i) {
        std::string id;
        const grpc::Status status = Submit(*stub, request, &id);
        std::lock_guard lock(mu);
        if (!status.ok()) {
          if (errors++ == 0) first_error = status.error_message();
        } else {
          ids.insert(id);
        }
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(errors.load(), 0) << first_error;
  EXPECT_EQ(ids.size(), 1600u);
}

TEST(Admission, MaxJobsIsNeverExceededByConcurrentSubmits) {
  TempDir dir;
  auto coordinator = IdleCoordinator(dir, {"--max-jobs", "20"});
  const std::string address = coordinator->WaitForAddress();
  const v1::SubmitRequest request = Job("t_bracket", 100);
  std::atomic<int> accepted{0}, refused{0}, other{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c) {
    clients.emplace_back([&] {
      auto stub = CoordinatorStub(address);
      for (int i = 0; i < 10; ++i) {
        const grpc::Status status = Submit(*stub, request);
        if (status.ok()) {
          ++accepted;
        } else if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
                   status.error_message().find("--max-jobs") != std::string::npos) {
          ++refused;
        } else {
          ++other;
        }
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(accepted.load(), 20);
  EXPECT_EQ(refused.load(), 140);
  EXPECT_EQ(other.load(), 0);
}

}  // namespace
}  // namespace tolgrasp::e2e
