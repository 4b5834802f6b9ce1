// The studies as a user runs them: each of bound, compare, sweep and tradeoff gives the same
// result file in-process and on a coordinator with two workers (every field but the timing
// and the runner's name), and bad options exit 2 naming the field.
#include <google/protobuf/util/json_util.h>

#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

// The study result in `path` with the fields that legitimately differ between runners
// cleared (wall times, the runner's name), as JSON.
template <typename Message>
std::string CanonicalStudy(const std::string& path) {
  Message message;
  google::protobuf::util::JsonParseOptions options;
  const auto status =
      google::protobuf::util::JsonStringToMessage(ReadFile(path), &message, options);
  if (!status.ok()) throw std::runtime_error(path + ": " + std::string(status.message()));
  message.clear_wall_time_seconds();
  message.clear_runner();
  if constexpr (std::is_same_v<Message, v1::SweepResult>) {
    for (v1::SweepRow& row : *message.mutable_rows()) row.clear_wall_time_seconds();
  }
  return ToJson(message);
}

// Every job on the coordinator.
v1::ListJobsResponse ListJobs(v1::Coordinator::Stub& stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::ListJobsResponse response;
  EXPECT_TRUE(stub.ListJobs(&context, v1::ListJobsRequest(), &response).ok());
  return response;
}

// True when every listed job is cancelled (or, if `done_allowed`, done).
bool AllEnded(const v1::ListJobsResponse& jobs, bool done_allowed) {
  for (const v1::JobSummary& j : jobs.jobs()) {
    const bool ok = j.state() == v1::JOB_STATE_CANCELLED ||
                    (done_allowed && j.state() == v1::JOB_STATE_DONE);
    if (!ok) return false;
  }
  return true;
}

class StudyOnCluster : public ::testing::Test {
 protected:
  // Runs `args` locally and on the cluster; both must succeed; returns the two result paths.
  std::pair<std::string, std::string> RunBoth(const std::vector<std::string>& args,
                                              const std::string& name) {
    std::vector<std::string> local = args, remote = args;
    const std::string local_out = dir_.File(name + "-local.json");
    const std::string remote_out = dir_.File(name + "-cluster.json");
    local.insert(local.end(), {"--quiet", "--threads", "2", "--out", local_out});
    remote.insert(remote.end(), {"--quiet", "-c", cluster_.coordinator(), "--out", remote_out,
                                 "--csv", dir_.File(name + ".csv"), "--svg",
                                 dir_.File(name + ".svg")});
    const CliResult a = RunCli(local, dir_, 120s);
    EXPECT_EQ(a.exit_code, 0) << a.err;
    const CliResult b = RunCli(remote, dir_, 240s);
    EXPECT_EQ(b.exit_code, 0) << b.err << cluster_.coordinator_log();
    EXPECT_TRUE(fs::exists(dir_.File(name + ".csv")));
    EXPECT_TRUE(fs::exists(dir_.File(name + ".svg")));
    return {local_out, remote_out};
  }

  TempDir dir_;
  Cluster cluster_{dir_, 2, 1};
};

TEST_F(StudyOnCluster, BoundIsBitIdenticalLocallyAndOnTheCluster) {
  const auto [local, remote] = RunBoth({"bound", ExamplePart("rectangle"), "--quality", "0.9",
                                        "--best", "--perturbations", "200", "--grid", "8"},
                                       "bound");
  EXPECT_EQ(CanonicalStudy<v1::BoundResult>(local), CanonicalStudy<v1::BoundResult>(remote));
}

TEST_F(StudyOnCluster, CompareSweepAndTradeoffAreBitIdenticalLocallyAndOnTheCluster) {
  {
    const auto [local, remote] =
        RunBoth({"compare", ExamplePart("l_bracket"), "--perturbations", "300"}, "compare");
    EXPECT_EQ(CanonicalStudy<v1::CompareResult>(local), CanonicalStudy<v1::CompareResult>(remote));
  }
  {
    const auto [local, remote] =
        RunBoth({"sweep", ExamplePart("t_bracket"), "--filter", "0,0.09", "--density", "1.5,4",
                 "--angles", "5", "--sigma-scale", "1,2", "--perturbations", "200"},
                "sweep");
    EXPECT_EQ(CanonicalStudy<v1::SweepResult>(local), CanonicalStudy<v1::SweepResult>(remote));
  }
  {
    const auto [local, remote] =
        RunBoth({"tradeoff", ExamplePart("l_bracket"), "--first-round", "2,20", "--keep-fraction",
                 "0.01,0.1", "--seeds", "2", "--perturbations", "200"},
                "tradeoff");
    EXPECT_EQ(CanonicalStudy<v1::TradeoffResult>(local),
              CanonicalStudy<v1::TradeoffResult>(remote));
  }
}

TEST(StudyCli, BadOptionsExitTwoNamingTheField) {
  TempDir dir;
  struct Case {
    std::vector<std::string> args;
    std::string field;
  };
  const std::vector<Case> cases = {
      {{"bound", ExamplePart("rectangle"), "--quality", "1.5"}, "quality"},
      {{"bound", ExamplePart("rectangle"), "--quality", "0.9", "--grasp", "3", "--best"}, "--best"},
      {{"bound", ExamplePart("rectangle"), "--quality", "0.9", "--grasp", "99999"}, "grasp"},
      {{"bound", ExamplePart("rectangle"), "--quality", "0.9", "--groups", "near,all"}, "--groups"},
      {{"bound", ExamplePart("rectangle")}, "--quality"},
      {{"sweep", ExamplePart("rectangle"), "--angles", "4"}, "angle_count"},
      {{"sweep", ExamplePart("rectangle"), "--density", "1,1"}, "density"},
      {{"sweep", ExamplePart("rectangle"), "--sigma-scale", "-2"}, "scale"},
      {{"tradeoff", ExamplePart("rectangle"), "--first-round", "0"}, "first_round"},
      {{"tradeoff", ExamplePart("rectangle"), "--keep-fraction", "1.5"}, "keep_fraction"},
      {{"compare", ExamplePart("rectangle"), "--friction", "-1"}, "gripper.friction"},
      {{"plan", ExamplePart("rectangle"), "--sigma-scale", "-1"}, "part.tolerance.scale"},
  };
  for (const Case& c : cases) {
    const CliResult r = RunCli(c.args, dir);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << " " << c.field << ": " << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
}

TEST(StudyCli, AStudyOnAnUnreachableCoordinatorExitsOne) {
  TempDir dir;
  const CliResult r = RunCli({"compare", ExamplePart("rectangle"), "-c", "127.0.0.1:1",
                              "--timeout", "2", "--quiet"},
                             dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cannot reach"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tolgrasp::e2e

namespace tolgrasp::e2e {
namespace {

// A sweep of `plans` plans far too large to finish during a test (notched plate, 200 000
// perturbations each) on a one-worker cluster, started and waited for until the coordinator
// has accepted all of them.
class LongSweepOnCluster : public ::testing::Test {
 protected:
  void Start(int plans) {
    std::string densities;
    for (int i = 0; i < plans; ++i) {
      if (i > 0) densities += ',';
      densities += std::to_string(10 + 5 * i);
    }
    sweep_ = std::make_unique<Process>(
        std::vector<std::string>{kCliBin, "sweep", ExamplePart("notched_plate"), "--density",
                                 densities, "--angles", "15", "--perturbations", "200000",
                                 "--quiet", "-c", cluster_.coordinator()},
        dir_.File("sweep.log"));
    ASSERT_TRUE(WaitUntil([&] { return Jobs().jobs_size() == plans; }, 30s));
  }
  v1::ListJobsResponse Jobs() { return ListJobs(*stub_); }
  std::string Log() const { return ReadFile(sweep_->log_path()); }

  TempDir dir_;
  Cluster cluster_{dir_, 1, 1};
  std::unique_ptr<v1::Coordinator::Stub> stub_ = v1::Coordinator::NewStub(
      grpc::CreateChannel(cluster_.coordinator(), grpc::InsecureChannelCredentials()));
  std::unique_ptr<Process> sweep_;
};

// Ctrl-C during a study on a coordinator cancels the batch's unfinished jobs there and exits 1
// saying so; no job of the batch is left running.
TEST_F(LongSweepOnCluster, InterruptCancelsTheBatch) {
  Start(3);
  sweep_->Signal(SIGINT);
  ASSERT_TRUE(sweep_->Reap(15s)) << Log();
  EXPECT_TRUE(WIFEXITED(sweep_->exit_status()));
  EXPECT_EQ(WEXITSTATUS(sweep_->exit_status()), 1);
  EXPECT_NE(Log().find("cancelled"), std::string::npos) << Log();
  EXPECT_TRUE(WaitUntil([&] { return AllEnded(Jobs(), /*done_allowed=*/true); }, 15s));
  int cancelled = 0;
  const v1::ListJobsResponse final_jobs = Jobs();
  for (const v1::JobSummary& j : final_jobs.jobs()) cancelled += j.state() == v1::JOB_STATE_CANCELLED;
  EXPECT_GE(cancelled, 2);
}

// A job of the batch that ends badly (here: cancelled by someone else) stops the study at
// once, whatever its place in the batch, and the batch's other jobs are cancelled.
TEST_F(LongSweepOnCluster, AJobThatFailsLateInTheBatchStopsTheStudyAtOnce) {
  Start(4);
  std::string last;
  const v1::ListJobsResponse listed = Jobs();
  for (const v1::JobSummary& j : listed.jobs()) last = std::max(last, j.job_id());
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 5s);
    v1::JobRef ref;
    ref.set_job_id(last);
    v1::CancelResponse response;
    ASSERT_TRUE(stub_->Cancel(&context, ref, &response).ok());
  }
  // The first jobs take minutes; the study must not wait for them.
  ASSERT_TRUE(sweep_->Reap(10s)) << Log();
  EXPECT_EQ(WEXITSTATUS(sweep_->exit_status()), 1);
  EXPECT_NE(Log().find(last), std::string::npos) << Log();
  EXPECT_NE(Log().find("CANCELLED"), std::string::npos) << Log();
  EXPECT_TRUE(WaitUntil([&] { return AllEnded(Jobs(), /*done_allowed=*/false); }, 15s));
}

}  // namespace
}  // namespace tolgrasp::e2e
