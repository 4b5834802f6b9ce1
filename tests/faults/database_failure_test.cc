// A failed database write is visible (issue 8, defect 2), and clients ride out a coordinator
// restart:
//   - disk full (a small tmpfs holding --db; needs root to mount, skipped otherwise): the job
//     whose shard cannot be stored is FAILED "database write failed: database or disk is full"
//     in Result, Watch and ListJobs at once; Submit is refused UNAVAILABLE with that reason;
//     once space returns, Submit works again, new jobs finish, and the failed job's end is
//     written to the database;
//   - `tolgrasp submit --wait` survives a coordinator SIGKILL + restart by re-watching with
//     backoff (little CPU while the coordinator is away) and delivers the identical result.
#include <sys/mount.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

// A tmpfs of `megabytes` on a fresh directory; unmounted on destruction.
class Tmpfs {
 public:
  Tmpfs(const TempDir& dir, int megabytes) : path_(dir.File("tmpfs")) {
    fs::create_directories(path_);
    const std::string options = "size=" + std::to_string(megabytes) + "m";
    if (geteuid() != 0) {
      why_not_ = "not root: cannot mount a tmpfs";
    } else if (mount("tmpfs", path_.c_str(), "tmpfs", 0, options.c_str()) != 0) {
      why_not_ = std::string("mount -t tmpfs failed: ") + std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~Tmpfs() {
    if (mounted_) umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why_not() const { return why_not_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

  // Writes a file until the file system is full; returns the bytes written.
  std::uint64_t Fill(const std::string& name) const {
    std::FILE* f = std::fopen(File(name).c_str(), "wb");
    if (f == nullptr) return 0;
    std::setvbuf(f, nullptr, _IONBF, 0);
    const std::string chunk(4096, 'x');
    std::uint64_t written = 0;
    for (;;) {
      const std::size_t n = std::fwrite(chunk.data(), 1, chunk.size(), f);
      written += n;
      if (n < chunk.size()) break;
    }
    std::fclose(f);
    return written;
  }

 private:
  std::string path_;
  bool mounted_ = false;
  std::string why_not_;
};

std::unique_ptr<v1::Coordinator::Stub> Stub(const std::string& address) {
  return v1::Coordinator::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
}

v1::ResultResponse ResultOf(const std::string& address, const std::string& job) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::JobRef ref;
  ref.set_job_id(job);
  v1::ResultResponse response;
  const grpc::Status status = Stub(address)->Result(&context, ref, &response);
  if (!status.ok()) throw std::runtime_error("Result: " + status.error_message());
  return response;
}

grpc::Status SubmitSmall(const std::string& address, std::string* id) {
  Result<v1::Part> part = ParsePartJson(ReadFile(ExamplePart("t_bracket")), "t_bracket");
  if (!part.ok()) throw std::runtime_error(part.status().message());
  v1::SubmitRequest request;
  *request.mutable_job()->mutable_part() = part.value();
  request.mutable_job()->set_perturbations(100);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::SubmitResponse response;
  grpc::Status status = Stub(address)->Submit(&context, request, &response);
  *id = response.job_id();
  return status;
}

// 36 M grasp evaluations in 100 shards: a second or two on two single-threaded workers.
const std::vector<std::string> kLongJob = {
    ExamplePart("l_bracket"), "--perturbations", "20000", "--density", "20", "--angles", "15"};

TEST(DatabaseFailure, DiskFullFailsTheJobVisiblyRefusesSubmitsAndRecovers) {
  TempDir dir;
  Tmpfs disk(dir, 8);
  if (!disk.mounted()) GTEST_SKIP() << "disk-full test skipped: " << disk.why_not();

  Cluster cluster(dir, 2, 1, {"--no-backups"}, disk.File("coordinator.db"));
  std::vector<std::string> submit = {"submit"};
  submit.insert(submit.end(), kLongJob.begin(), kLongJob.end());
  submit.insert(submit.end(), {"-c", cluster.coordinator(), "--shard-size", "200"});
  const CliResult submitted = RunCli(submit, dir);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  ASSERT_TRUE(WaitUntil([&] { return cluster.TotalServed() >= 5; }, 60s));

  ASSERT_GT(disk.Fill("filler"), 0u);
  // The next shard cannot be stored: the job is FAILED with the reason, not RUNNING.
  const std::string reason = "database write failed: database or disk is full";
  ASSERT_TRUE(WaitUntil(
      [&] { return ResultOf(cluster.coordinator(), job).state() == v1::JOB_STATE_FAILED; }, 30s,
      50ms))
      << cluster.coordinator_log();
  EXPECT_EQ(ResultOf(cluster.coordinator(), job).error(), reason);
  const CliResult watched = RunCli({"watch", job, "-c", cluster.coordinator(), "-q"}, dir, 20s);
  EXPECT_EQ(watched.exit_code, 1);
  EXPECT_NE(watched.out.find("FAILED: " + reason), std::string::npos) << watched.out;
  const CliResult jobs = RunCli({"jobs", "-c", cluster.coordinator()}, dir, 20s);
  EXPECT_NE(jobs.out.find(reason), std::string::npos) << jobs.out;

  std::string id;
  grpc::Status refused = SubmitSmall(cluster.coordinator(), &id);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE) << refused.error_message();
  EXPECT_NE(refused.error_message().find(reason), std::string::npos) << refused.error_message();
  EXPECT_EQ(refused.error_message().find("INSERT"), std::string::npos) << "no SQL to clients";

  // Space returns: submits are accepted and run, and the failed job's end gets stored.
  fs::remove(disk.File("filler"));
  grpc::Status accepted = SubmitSmall(cluster.coordinator(), &id);
  ASSERT_TRUE(accepted.ok()) << accepted.error_message();
  ASSERT_TRUE(WaitUntil(
      [&] { return ResultOf(cluster.coordinator(), id).state() == v1::JOB_STATE_DONE; }, 30s))
      << cluster.coordinator_log();
  ASSERT_TRUE(WaitUntil(
      [&] {
        return cluster.coordinator_log().find("its end is stored now job=" + job) != std::string::npos;
      },
      10s))
      << cluster.coordinator_log();
  // After a restart (what the database says), the job is still FAILED with its reason.
  cluster.KillCoordinator();
  cluster.StartCoordinator();
  EXPECT_EQ(ResultOf(cluster.coordinator(), job).state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(ResultOf(cluster.coordinator(), job).error(), reason);
}

// utime + stime of a process, seconds (/proc/PID/stat fields 14 and 15).
double CpuSeconds(pid_t pid) {
  std::istringstream in(ReadFile("/proc/" + std::to_string(pid) + "/stat"));
  std::string field;
  double ticks = 0;
  for (int i = 1; i <= 15 && in >> field; ++i) {
    if (i == 2) {  // (comm) may contain spaces: skip to the closing parenthesis
      while (!field.empty() && field.back() != ')' && in >> field) {
      }
    }
    if (i >= 14) ticks += std::stod(field);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

TEST(DatabaseFailure, SubmitWaitSurvivesACoordinatorRestart) {
  TempDir dir;
  ASSERT_EQ(PlanLocally(kLongJob, dir, dir.File("local.json")), 0);
  Cluster cluster(dir, 2, 1);
  std::vector<std::string> argv = {kCliBin, "submit"};
  argv.insert(argv.end(), kLongJob.begin(), kLongJob.end());
  argv.insert(argv.end(), {"-c", cluster.coordinator(), "--shard-size", "200", "--wait", "--quiet",
                           "--out", dir.File("remote.json")});
  Process client(argv, dir.File("client.log"));
  ASSERT_TRUE(WaitUntil([&] { return cluster.TotalServed() >= 10; }, 60s));
  cluster.KillCoordinator();
  const double cpu_before = CpuSeconds(client.pid());
  std::this_thread::sleep_for(3s);  // the client keeps trying, with backoff
  const double cpu_away = CpuSeconds(client.pid()) - cpu_before;
  cluster.RestartCoordinatorOnItsAddress();
  ASSERT_TRUE(client.Reap(120s)) << ReadFile(client.log_path()) << cluster.coordinator_log();
  ASSERT_TRUE(WIFEXITED(client.exit_status()) && WEXITSTATUS(client.exit_status()) == 0)
      << ReadFile(client.log_path());
  EXPECT_EQ(CanonicalResult(dir.File("remote.json")), CanonicalResult(dir.File("local.json")));
  EXPECT_LT(cpu_away, 0.3) << "a reconnect loop must back off";
}

}  // namespace
}  // namespace tolgrasp::e2e
