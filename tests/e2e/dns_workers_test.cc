// --workers dns:///name:port: the name is resolved with getaddrinfo and every address it
// yields is a worker (how a Kubernetes headless service is consumed). "localhost" resolves to
// 127.0.0.1 (and ::1 where IPv6 is configured); the worker listens on 127.0.0.1 only, so the
// coordinator must find it healthy there, mark any ::1 entry down, and run jobs on it.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

TEST(DnsWorkers, EveryResolvedAddressIsAWorker) {
  TempDir dir;
  Process worker({kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"}, dir.File("w.log"));
  const std::string address = worker.WaitForAddress();
  const std::string port = address.substr(address.rfind(':') + 1);
  Process coordinator(
      {kCoordinatorBin, "--listen", "127.0.0.1:0", "--workers", "dns:///localhost:" + port, "--db",
       dir.File("c.db"), "--health-interval", "0.2", "--resolve-interval", "0.5"},
      dir.File("c.log"));
  const std::string c = coordinator.WaitForAddress();

  const CliResult submit = RunCli(
      {"submit", ExamplePart("t_bracket"), "--perturbations", "100", "-c", c, "--wait", "--quiet"},
      dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err << ReadFile(coordinator.log_path());
  const CliResult workers = RunCli({"workers", "-c", c}, dir);
  ASSERT_EQ(workers.exit_code, 0);
  EXPECT_NE(workers.out.find(address + " "), std::string::npos) << workers.out;
  EXPECT_NE(workers.out.find("healthy"), std::string::npos) << workers.out;
  EXPECT_GT(WorkerInfo(address).shards_served(), 0u);
}

// --workers file:DIR: each file in DIR names workers (a Slurm job array's tasks register so);
// a worker joins when its file appears, is used, and leaves when its file is removed.
TEST(FileWorkers, WorkersJoinAndLeaveWithTheirFiles) {
  TempDir dir;
  const std::string registry = dir.File("workers");
  ASSERT_TRUE(std::filesystem::create_directory(registry));
  Process w1({kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"}, dir.File("w1.log"));
  Process w2({kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"}, dir.File("w2.log"));
  const std::string a1 = w1.WaitForAddress();
  const std::string a2 = w2.WaitForAddress();
  WriteFile(registry + "/task1", "# task 1\n" + a1 + "\n");
  // A temporary of a writer that has not renamed it into place yet is not read.
  WriteFile(registry + "/.task2.tmp", a2 + "\n");
  Process coordinator({kCoordinatorBin, "--listen", "127.0.0.1:0", "--workers",
                       "file:" + registry, "--db", dir.File("c.db"), "--health-interval", "0.2",
                       "--resolve-interval", "0.3"},
                      dir.File("c.log"));
  const std::string c = coordinator.WaitForAddress();
  const auto listed = [&](const std::string& address) {
    const CliResult workers = RunCli({"workers", "-c", c}, dir);
    return workers.out.find(address + " ") != std::string::npos;
  };
  EXPECT_TRUE(listed(a1));
  EXPECT_FALSE(listed(a2));

  // Task 2 registers (renamed into place, as deploy/slurm/tolgrasp-workers.sbatch does).
  std::filesystem::rename(registry + "/.task2.tmp", registry + "/task2");
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!listed(a2) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(100ms);
  ASSERT_TRUE(listed(a2)) << ReadFile(coordinator.log_path());
  const CliResult submit = RunCli({"submit", ExamplePart("t_bracket"), "--perturbations", "400",
                                   "--shards", "8", "-c", c, "--wait", "--quiet"},
                                  dir);
  ASSERT_EQ(submit.exit_code, 0) << submit.err << ReadFile(coordinator.log_path());
  EXPECT_GT(WorkerInfo(a1).shards_served() + WorkerInfo(a2).shards_served(), 0u);

  // Task 1 ends: its file goes, and so does the worker.
  ASSERT_TRUE(std::filesystem::remove(registry + "/task1"));
  while (listed(a1) && std::chrono::steady_clock::now() < deadline + 20s) std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(listed(a1)) << ReadFile(coordinator.log_path());
  EXPECT_TRUE(listed(a2));
}

TEST(FileWorkers, EmptyFileTargetIsRejectedAtStartup) {
  TempDir dir;
  Process coordinator({kCoordinatorBin, "--listen", "127.0.0.1:0", "--workers", "file:", "--db",
                       dir.File("c.db")},
                      dir.File("c.log"));
  ASSERT_TRUE(coordinator.Reap(10s));
  EXPECT_EQ(WEXITSTATUS(coordinator.exit_status()), 2);
  EXPECT_NE(ReadFile(coordinator.log_path()).find("--workers: file: needs a path"), std::string::npos);
}

TEST(DnsWorkers, BadWorkerListIsRejectedAtStartup) {
  TempDir dir;
  Process coordinator({kCoordinatorBin, "--listen", "127.0.0.1:0", "--workers", "no-port-here",
                       "--db", dir.File("c.db")},
                      dir.File("c.log"));
  ASSERT_TRUE(coordinator.Reap(10s));
  EXPECT_EQ(WEXITSTATUS(coordinator.exit_status()), 2);
  EXPECT_NE(ReadFile(coordinator.log_path()).find("--workers"), std::string::npos);
}

}  // namespace
}  // namespace tolgrasp::e2e
