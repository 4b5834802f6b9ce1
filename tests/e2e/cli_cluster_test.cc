// The launcher and the benchmark as a user runs them: `tolgrasp cluster` starts a working
// coordinator and workers and stops them all on SIGTERM; `tolgrasp bench scale --local`
// writes its table as CSV and a plot.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

bool Alive(pid_t pid) { return kill(pid, 0) == 0; }

std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> children;
  std::ifstream in("/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) +
                   "/children");
  pid_t pid;
  while (in >> pid) children.push_back(pid);
  return children;
}

TEST(ClusterCommand, StartsAWorkingClusterAndStopsEveryChildOnSigterm) {
  TempDir dir;
  Process cluster({kCliBin, "cluster", "--workers", "2", "--log-dir", dir.File("")},
                  dir.File("cluster.log"));
  const std::string coordinator = cluster.WaitForAddress(30s, "coordinator ");
  const std::vector<pid_t> children = ChildrenOf(cluster.pid());
  EXPECT_EQ(children.size(), 3u);  // two workers and the coordinator

  const CliResult submit = RunCli({"submit", ExamplePart("t_bracket"), "--perturbations", "200",
                                   "-c", coordinator, "--wait", "--quiet"},
                                  dir);
  EXPECT_EQ(submit.exit_code, 0) << submit.err;
  const CliResult workers = RunCli({"workers", "-c", coordinator}, dir);
  EXPECT_EQ(workers.exit_code, 0);
  EXPECT_EQ(workers.out.find("DOWN"), std::string::npos) << workers.out;

  cluster.Signal(SIGTERM);
  ASSERT_TRUE(cluster.Reap(15s)) << ReadFile(cluster.log_path());
  EXPECT_TRUE(WIFEXITED(cluster.exit_status()));
  EXPECT_EQ(WEXITSTATUS(cluster.exit_status()), 0);
  // Children are reaped by the launcher before it exits.
  for (pid_t child : children) EXPECT_FALSE(Alive(child)) << child;
}

TEST(BenchScale, LocalRunWritesCsvAndSvg) {
  TempDir dir;
  const std::string csv = dir.File("scale.csv"), svg = dir.File("scale.svg");
  const CliResult bench =
      RunCli({"bench", "scale", "--local", "--nodes", "1,2", ExamplePart("l_bracket"),
              "--perturbations", "400", "--density", "4", "--csv", csv, "--svg", svg, "-q"},
             dir, 120s);
  ASSERT_EQ(bench.exit_code, 0) << bench.err;
  std::stringstream lines(ReadFile(csv));
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("nodes,mode,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 4);  // {1, 2} nodes x {sync, first-k}
  EXPECT_NE(ReadFile(csv).find("2,first-k,1,200,"), std::string::npos) << ReadFile(csv);
  EXPECT_NE(ReadFile(svg).find("<svg"), std::string::npos);
  EXPECT_NE(bench.out.find("efficiency"), std::string::npos) << bench.out;

  const CliResult bad =
      RunCli({"bench", "scale", "--local", "--nodes", "0,2", ExamplePart("l_bracket")}, dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--nodes"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace tolgrasp::e2e
