// `tolgrasp health ADDRESS`, the container image's HEALTHCHECK (deploy/Dockerfile): one
// grpc.health.v1 Check against a real worker and a real coordinator on loopback (exit 0,
// "SERVING"), and against a port nothing listens on (exit 1 within the --timeout, naming the
// address).
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

TEST(HealthCommand, ServingWorkerAndCoordinatorExitZero) {
  TempDir dir;
  Cluster cluster(dir, 1, 1);
  for (const std::string& address : {cluster.workers().at(0), cluster.coordinator()}) {
    const CliResult health = RunCli({"health", address, "--timeout", "5"}, dir);
    EXPECT_EQ(health.exit_code, 0) << health.err;
    EXPECT_EQ(health.out, address + " SERVING\n");
  }
}

TEST(HealthCommand, NothingListeningExitsOneWithinTheTimeout) {
  TempDir dir;
  // A port that was free a moment ago: bound by a worker that is then killed.
  std::string address;
  {
    Process worker({kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"}, dir.File("w.log"));
    address = worker.WaitForAddress();
  }
  const auto start = std::chrono::steady_clock::now();
  const CliResult health = RunCli({"health", address, "--timeout", "1"}, dir);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(health.exit_code, 1);
  EXPECT_NE(health.err.find(address + " health check failed"), std::string::npos) << health.err;
  EXPECT_LT(took, 10s);

  const CliResult bad = RunCli({"health", address, "--timeout", "0"}, dir);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--timeout"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace tolgrasp::e2e
