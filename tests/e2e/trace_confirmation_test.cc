// The convergence trace (JobSpec.trace) and the held-out confirmation after selection, end to
// end: both travel in the JobSpec and come back in the PlanResult, so a cluster result must
// equal the local plan's bit for bit (the confirmation runs as an ordinary unit on the
// workers); the CLI writes the trace CSV and draws it; bad options exit 2 naming the field.
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

// Adaptive (two rounds) with a trace in blocks of 20: cut into blocks, eliminated between
// rounds, then confirmed on [200, 500).
const std::vector<std::string> kTracedAdaptiveJob = {
    ExamplePart("l_bracket"), "--rounds", "60,140", "--density", "4",      "--seed",
    "7",                      "--check-every", "20", "--confirm", "300", "--confirm-top", "4"};

v1::PlanResult ReadResult(const std::string& path) {
  Result<v1::PlanResult> result = ParseResultJson(ReadFile(path), path);
  if (!result.ok()) throw std::runtime_error(result.status().message());
  return result.value();
}

CliResult Submit(const TempDir& dir, const Cluster& cluster, std::vector<std::string> job,
                 const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"submit"};
  args.insert(args.end(), job.begin(), job.end());
  args.insert(args.end(), {"-c", cluster.coordinator(), "--wait", "--quiet"});
  args.insert(args.end(), extra.begin(), extra.end());
  return RunCli(args, dir);
}

TEST(SelectionStatistics, TraceAndConfirmationAreBitIdenticalLocalAndCluster) {
  TempDir dir;
  std::vector<std::string> local = {"plan"};
  local.insert(local.end(), kTracedAdaptiveJob.begin(), kTracedAdaptiveJob.end());
  local.insert(local.end(), {"--quiet", "--threads", "2", "--out", dir.File("local.json"),
                             "--trace", dir.File("local.csv")});
  const CliResult plan = RunCli(local, dir);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;

  const v1::PlanResult result = ReadResult(dir.File("local.json"));
  // Trace: one point per block of 20 of the selection's 200 perturbations.
  ASSERT_EQ(result.trace_size(), 10);
  EXPECT_EQ(result.trace(0).perturbations(), 20u);
  EXPECT_EQ(result.trace(9).perturbations(), 200u);
  EXPECT_EQ(result.trace(9).best(), result.best());
  EXPECT_EQ(result.trace(9).q_star(), result.q_star_selection());
  // The cut after round 1 (60 = block 3) is in block 3's point, recorded after the cut.
  EXPECT_GT(result.trace(1).active(), result.trace(2).active());
  EXPECT_EQ(result.trace(2).active(), result.trace(3).active());
  EXPECT_GT(result.settled_at(), 0u);
  EXPECT_LE(result.settled_at(), 200u);
  // Confirmation: fresh indices, disjoint from the selection's.
  ASSERT_TRUE(result.confirmed());
  ASSERT_EQ(result.perturbations_used_size(), 1);
  EXPECT_EQ(result.perturbations_used(0).end(), 200u);
  ASSERT_EQ(result.confirmation_used_size(), 1);
  EXPECT_EQ(result.confirmation_used(0).begin(), 200u);
  EXPECT_EQ(result.confirmation_used(0).end(), 500u);
  const v1::CandidateResult& best = result.candidates(static_cast<int>(result.best()));
  EXPECT_TRUE(best.confirmed());
  EXPECT_EQ(best.confirmation_trials(), 300u);
  EXPECT_EQ(result.q_star(), best.confirmation_q());
  EXPECT_EQ(result.q_star_lower(), best.confirmation_q_lower());
  EXPECT_EQ(result.q_star_selection(), best.q());
  int confirmed = 0;
  for (const v1::CandidateResult& c : result.candidates()) {
    if (!c.confirmed()) continue;
    ++confirmed;
    EXPECT_LE(c.rank(), 4u);
  }
  EXPECT_EQ(confirmed, 4);

  // The CSV: header + one row per block, the last rows marked settled.
  const std::string csv = ReadFile(dir.File("local.csv"));
  EXPECT_EQ(csv.rfind("perturbations,q_star,q_star_lower,best,active,settled\n", 0), 0u) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11);
  EXPECT_NE(csv.find(",1\n"), std::string::npos);

  // The cluster: several shard sizes (the blocks and the confirmation unit are cut into
  // shards), sync and the same result; --trace on result writes the same CSV.
  Cluster cluster(dir, 2, 1);
  for (const char* shard_size : {"7", "64"}) {
    SCOPED_TRACE(std::string("shard size ") + shard_size);
    const std::string out = dir.File(std::string("remote-") + shard_size + ".json");
    const std::string trace = dir.File(std::string("remote-") + shard_size + ".csv");
    const CliResult submit = Submit(dir, cluster, kTracedAdaptiveJob,
                                    {"--shard-size", shard_size, "--out", out, "--trace", trace});
    ASSERT_EQ(submit.exit_code, 0) << submit.err << cluster.coordinator_log();
    EXPECT_EQ(CanonicalResult(out), CanonicalResult(dir.File("local.json")));
    EXPECT_EQ(ReadFile(trace), csv);
  }

  // render --trace draws it (SVG and PNG).
  const CliResult render = RunCli({"render", dir.File("local.json"), "--trace", "--svg",
                                   dir.File("t.svg"), "--png", dir.File("t.png")},
                                  dir);
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_NE(ReadFile(dir.File("t.svg")).find("<svg"), std::string::npos);
  EXPECT_EQ(ReadFile(dir.File("t.png")).substr(1, 3), "PNG");
}

TEST(SelectionStatistics, FirstKConfirmationKeepsItsIndicesApart) {
  TempDir dir;
  Cluster cluster(dir, 2, 1);
  const std::string out = dir.File("first-k.json");
  const CliResult submit =
      Submit(dir, cluster, {ExamplePart("t_bracket"), "--rounds", "40,80", "--confirm", "200"},
             {"--mode", "first-k", "--shards", "4", "--first", "2", "--out", out});
  ASSERT_EQ(submit.exit_code, 0) << submit.err << cluster.coordinator_log();
  const v1::PlanResult result = ReadResult(out);
  // Selection: 2 of 4 shards per round (20 + 40); confirmation: 2 of 4 shards of [120, 320).
  EXPECT_EQ(result.perturbations_evaluated(), 60u);
  EXPECT_EQ(result.confirmation_perturbations_evaluated(), 100u);
  EXPECT_TRUE(result.confirmed());
  std::uint64_t used = 0, held_out = 0;
  for (const v1::IndexRange& r : result.perturbations_used()) {
    EXPECT_LE(r.end(), 120u);
    used += r.end() - r.begin();
  }
  for (const v1::IndexRange& r : result.confirmation_used()) {
    EXPECT_GE(r.begin(), 120u);
    EXPECT_LE(r.end(), 320u);
    held_out += r.end() - r.begin();
  }
  EXPECT_EQ(used, 60u);
  EXPECT_EQ(held_out, 100u);
  EXPECT_EQ(result.candidates(static_cast<int>(result.best())).confirmation_trials(), 100u);

  // A confirmation unit too small for n shards is refused at submission, naming the field.
  const CliResult small =
      Submit(dir, cluster, {ExamplePart("t_bracket"), "--rounds", "40,80", "--confirm", "3"},
             {"--mode", "first-k", "--shards", "4", "--first", "2"});
  EXPECT_EQ(small.exit_code, 2) << small.err;
  EXPECT_NE(small.err.find("confirmation.perturbations"), std::string::npos) << small.err;
}

TEST(SelectionStatistics, NonAdaptivePlansAreNotConfirmed) {
  TempDir dir;
  const std::string out = dir.File("plain.json");
  ASSERT_EQ(PlanLocally({ExamplePart("t_bracket"), "--perturbations", "60"}, dir, out), 0);
  const v1::PlanResult result = ReadResult(out);
  EXPECT_FALSE(result.confirmed());
  EXPECT_EQ(result.confirmation_used_size(), 0);
  EXPECT_EQ(result.q_star(), result.q_star_selection());
  EXPECT_EQ(result.job().confirmation().perturbations(), 500u);  // the default, recorded
  EXPECT_EQ(result.job().confirmation().top(), 5u);
  EXPECT_EQ(result.trace_size(), 0);
  // --trace on a result without one is a usage error naming it.
  const CliResult render =
      RunCli({"render", out, "--trace", "--svg", dir.File("x.svg")}, dir);
  EXPECT_EQ(render.exit_code, 2);
  EXPECT_NE(render.err.find("trace:"), std::string::npos) << render.err;
}

TEST(SelectionStatistics, BadOptionsExitTwoNamingTheField) {
  TempDir dir;
  const auto expect = [&](std::vector<std::string> flags, const std::string& field) {
    std::vector<std::string> args = {"plan", ExamplePart("t_bracket"), "--quiet"};
    args.insert(args.end(), flags.begin(), flags.end());
    const CliResult r = RunCli(args, dir);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << "expected '" << field << "' in: " << r.err;
  };
  expect({"--rounds", "20,40", "--confirm-top", "0"}, "confirmation.top: ");
  expect({"--rounds", "20,40", "--confirm-top", "-2"}, "confirmation.top: ");
  expect({"--rounds", "20,40", "--confirm", "-1"}, "confirmation.perturbations: ");
  expect({"--rounds", "20,40", "--confirm", "20000000"}, "confirmation.perturbations: ");
  expect({"--trace", dir.File("t.csv"), "--check-every", "0"}, "convergence.check_every: ");
  expect({"--trace", dir.File("t.csv"), "--check-every", "-5"}, "convergence.check_every: ");
  expect({"--trace", dir.File("t.csv"), "--perturbations", "2000000", "--check-every", "1"},
         "convergence.check_every: ");
  // The same through a job file: {"confirmation": {"top": 0}}.
  const std::string job = dir.File("job.json");
  std::ofstream(job) << R"({"confirmation": {"top": 0}})";
  expect({"--job", job}, "confirmation.top: must be >= 1");
}

}  // namespace
}  // namespace tolgrasp::e2e
