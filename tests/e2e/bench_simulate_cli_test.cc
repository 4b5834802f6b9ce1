// `tolgrasp bench simulate` as a user runs it: --help, bad options (exit 2, one line naming the
// flag), and a real run -- the per-call overhead measured against a real tolgrasp-worker on
// loopback, the scheduler simulated -- whose --out JSON parses and whose table is consistent
// (node count 1 added as the base, speedup 1 there, first-k using k = n/5 of the shards).
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tolgrasp {
namespace {

const std::string kBinary = std::string(TOLGRASP_BINARY_DIR) + "/client/tolgrasp";
const std::string kPart = std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/rectangle.json";

struct RunOutput {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class BenchSimulateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("tolgrasp_bench_simulate_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  RunOutput Tolgrasp(const std::string& args) const {
    const std::filesystem::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string command =
        kBinary + " " + args + " > " + out.string() + " 2> " + err.string() + " < /dev/null";
    const int status = std::system(command.c_str());
    RunOutput run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = Slurp(out);
    run.err = Slurp(err);
    return run;
  }

  void ExpectUsageError(const std::string& args, const std::string& prefix) const {
    const RunOutput run = Tolgrasp("bench simulate " + kPart + " -n 40 " + args);
    EXPECT_EQ(run.exit_code, 2) << args << "\nstderr: " << run.err;
    ASSERT_FALSE(run.err.empty()) << args;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "more than one line: " << run.err;
    EXPECT_EQ(run.err.rfind("tolgrasp: " + prefix, 0), 0u) << args << "\nstderr: " << run.err;
  }

  std::filesystem::path dir_;
};

TEST_F(BenchSimulateCli, HelpNamesTheOptions) {
  const RunOutput run = Tolgrasp("bench simulate --help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* option : {"Usage", "--nodes", "--mode", "--latency-ms", "--startup-s",
                             "--straggler", "--timer", "--compare"}) {
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
  }
}

TEST_F(BenchSimulateCli, BadOptionsExitTwoNamingTheFlag) {
  ExpectUsageError("--nodes 10,zero", "--nodes: ");
  ExpectUsageError("--nodes 0", "--nodes: ");
  ExpectUsageError("--mode async", "--mode: ");
  ExpectUsageError("--latency-ms -1", "--latency-ms: ");
  ExpectUsageError("--startup-s -41.6", "--startup-s: ");
  ExpectUsageError("--first-fraction 0", "--first-fraction: ");
  ExpectUsageError("--fault-rate 1", "--fault-rate: ");
  ExpectUsageError("--straggler cloud", "--straggler: ");
  ExpectUsageError("--timer gpu", "--timer: ");
  ExpectUsageError("--backup-factor 0.5", "--backup-factor: ");
  ExpectUsageError("--out table.txt", "--out: ");
  ExpectUsageError("--nodes 50 --mode first-k", "--nodes: first-k with 50 shards");
}

TEST_F(BenchSimulateCli, ARunMeasuresLoopbackAndWritesATable) {
  const std::string json = (dir_ / "sim.json").string(), svg = (dir_ / "sim.svg").string();
  const RunOutput run = Tolgrasp("bench simulate " + kPart +
                                 " -n 60 --nodes 2,5 --mode sync,first-k --repeats 2 "
                                 "--loopback-calls 3 --startup-s 1 --out " +
                                 json + " --svg " + svg);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("per-call overhead"), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("fk/sync"), std::string::npos) << run.out;
  EXPECT_GT(std::filesystem::file_size(svg), 1000u);

  google::protobuf::Struct table;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(Slurp(json), &table).ok()) << Slurp(json);
  const auto& fields = table.fields();
  EXPECT_EQ(fields.at("perturbation_indices").number_value(), 60);
  EXPECT_GT(fields.at("overhead_mean_seconds").number_value(), 0);
  const auto& rows = fields.at("rows").list_value().values();
  ASSERT_EQ(rows.size(), 6u);  // nodes 1 (the base), 2, 5 x sync, first-k
  for (const auto& value : rows) {
    const auto& row = value.struct_value().fields();
    const double nodes = row.at("nodes").number_value();
    const bool first_k = row.at("mode").string_value() == "first-k";
    SCOPED_TRACE(row.at("mode").string_value() + " on " + std::to_string(nodes) + " nodes");
    EXPECT_EQ(row.at("shards").number_value(), nodes);
    EXPECT_EQ(row.at("first").number_value(), first_k ? std::max(1.0, std::floor(nodes / 5)) : 0);
    // Sync uses every perturbation; first-k the k of n shards' share.
    const double used = row.at("perturbations_used").number_value();
    EXPECT_EQ(used, first_k ? 60 * row.at("first").number_value() / nodes : 60);
    if (nodes == 1) {
      EXPECT_EQ(row.at("speedup_overall").number_value(), 1);
    }
    // The start-up delays every node: the overall time with it is longer by about 1 s.
    EXPECT_GT(row.at("startup_mean_s").number_value(),
              row.at("overall_mean_s").number_value() + 0.9);
    EXPECT_EQ(row.at("calls").number_value(), nodes);  // one shard per node, no faults
    EXPECT_EQ(row.at("cancelled").number_value(),
              first_k ? nodes - row.at("first").number_value() : 0);
  }
}

}  // namespace
}  // namespace tolgrasp
