// --workers dns:///name:port: the name is resolved with getaddrinfo and every address it
// yields is a worker (how a Kubernetes headless service is consumed). "localhost" resolves to
// 127.0.0.1 (and ::1 where IPv6 is configured); the worker listens on 127.0.0.1 only, so the
// coordinator must find it healthy there, mark any ::1 entry down, and run jobs on it.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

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
