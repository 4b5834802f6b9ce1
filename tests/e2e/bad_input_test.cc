// Bad input at the cluster's edges: the coordinator rejects bad jobs with INVALID_ARGUMENT /
// RESOURCE_EXHAUSTED naming the field or limit (the CLI exits 2 with that message), a worker
// rejects a malformed shard with INVALID_ARGUMENT naming the field, and an unreachable
// coordinator is a clear runtime failure (exit 1).
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

class BadJobs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    cluster_ = new Cluster(*dir_, 1, 1, {"--max-perturbations", "100000", "--max-shards", "50"});
  }
  static void TearDownTestSuite() {
    delete cluster_;
    delete dir_;
  }
  // Submits and expects exit 2 with `field` in the message.
  static void ExpectRejected(std::vector<std::string> flags, const std::string& field) {
    std::vector<std::string> args = {"submit", ExamplePart("l_bracket"), "-c",
                                     cluster_->coordinator()};
    args.insert(args.end(), flags.begin(), flags.end());
    const CliResult r = RunCli(args, *dir_);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << "expected '" << field << "' in: " << r.err;
  }
  static TempDir* dir_;
  static Cluster* cluster_;
};
TempDir* BadJobs::dir_ = nullptr;
Cluster* BadJobs::cluster_ = nullptr;

TEST_F(BadJobs, FieldsAreNamed) {
  ExpectRejected({"--gripper-width", "-3"}, "gripper.width");
  ExpectRejected({"--friction", "-1"}, "gripper.friction");
  ExpectRejected({"--keep-fraction", "0"}, "keep_fraction");
}

TEST_F(BadJobs, CollectionParametersAreChecked) {
  ExpectRejected({"--mode", "first-k", "--shards", "10", "--first", "11"}, "first");
  ExpectRejected({"--mode", "first-k", "--first", "1"}, "shards");
  ExpectRejected({"--mode", "first-k", "--shards", "40", "--first", "2", "--rounds", "20,80"},
                 "perturbations_per_round[0]");
  ExpectRejected({"--mode", "sync", "--first", "3"}, "first");
  ExpectRejected({"--mode", "fastest"}, "--mode");
}

TEST_F(BadJobs, LimitsAreNamed) {
  ExpectRejected({"--perturbations", "200000"}, "100000");
  ExpectRejected({"--mode", "first-k", "--shards", "60", "--first", "1"}, "max_shards");
}

TEST_F(BadJobs, UnknownJobIsABadArgument) {
  const CliResult r = RunCli({"watch", "job-424242", "-c", cluster_->coordinator()}, *dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("job-424242"), std::string::npos) << r.err;
}

TEST(Unreachable, CoordinatorDownIsExit1WithAClearMessage) {
  TempDir dir;
  // A port that was free a moment ago: bind-free by construction (worker exits, port stays
  // unused).
  std::string address;
  {
    Process worker({kWorkerBin, "--listen", "127.0.0.1:0"}, dir.File("w.log"));
    address = worker.WaitForAddress();
  }
  const CliResult r =
      RunCli({"submit", ExamplePart("l_bracket"), "-c", address, "--timeout", "3"}, dir, 30s);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cannot reach the coordinator at " + address), std::string::npos) << r.err;
}

// ---------------------------------------------------------------- worker edge

class MalformedShards : public ::testing::Test {
 protected:
  void SetUp() override {
    worker_ = std::make_unique<Process>(
        std::vector<std::string>{kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"},
        dir_.File("worker.log"));
    stub_ = v1::Worker::NewStub(
        grpc::CreateChannel(worker_->WaitForAddress(), grpc::InsecureChannelCredentials()));
    Result<std::string> text = ReadTextFile(ExamplePart("l_bracket"));
    ASSERT_TRUE(text.ok());
    Result<v1::Part> part = ParsePartJson(text.value(), "l_bracket");
    ASSERT_TRUE(part.ok()) << part.status().message();
    *good_.mutable_job()->mutable_part() = part.value();
    good_.mutable_job()->set_perturbations(100);
    good_.mutable_range()->set_begin(0);
    good_.mutable_range()->set_end(10);
  }
  grpc::Status Call(const v1::ShardRequest& request, v1::ShardResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 10s);
    return stub_->EvaluateShard(&context, request, response);
  }
  void ExpectInvalid(const v1::ShardRequest& request, const std::string& field) {
    v1::ShardResponse response;
    const grpc::Status status = Call(request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
    EXPECT_NE(status.error_message().find(field), std::string::npos)
        << "expected '" << field << "' in: " << status.error_message();
  }
  TempDir dir_;
  std::unique_ptr<Process> worker_;
  std::unique_ptr<v1::Worker::Stub> stub_;
  v1::ShardRequest good_;
};

TEST_F(MalformedShards, AGoodShardIsServed) {
  v1::ShardResponse response;
  const grpc::Status status = Call(good_, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.evaluated(), 10u);
  EXPECT_GT(response.successes_size(), 0);
}

TEST_F(MalformedShards, EachDefectIsInvalidArgumentNamingTheField) {
  v1::ShardRequest r = good_;
  r.clear_job();
  ExpectInvalid(r, "job");

  r = good_;
  r.mutable_range()->set_begin(10);
  r.mutable_range()->set_end(10);
  ExpectInvalid(r, "range");

  r = good_;
  r.mutable_range()->set_end(101);
  ExpectInvalid(r, "range.end");

  r = good_;
  r.add_active(3);
  r.add_active(100000);
  ExpectInvalid(r, "active[1]");

  r = good_;
  r.add_active(5);
  r.add_active(5);
  ExpectInvalid(r, "active[1]");

  r = good_;
  r.mutable_job()->mutable_part()->mutable_vertices()->DeleteSubrange(2, 4);
  ExpectInvalid(r, "job.part.vertices");

  r = good_;
  r.mutable_job()->mutable_gripper()->set_width(-1);
  ExpectInvalid(r, "job.gripper.width");

  r = good_;
  r.add_candidates()->mutable_approach()->set_x(0);  // zero approach direction
  ExpectInvalid(r, "candidates[0]");
}

}  // namespace
}  // namespace tolgrasp::e2e
