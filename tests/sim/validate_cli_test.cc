// `tolgrasp validate` end to end (the built CLI, real MuJoCo simulations): the JSON's confusion
// counts add up, the result does not depend on the thread count, bad flags are refused.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

const std::string kBinary = std::string(TOLGRASP_BINARY_DIR) + "/client/tolgrasp";
const std::string kPart = std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/rectangle.json";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int RunCli(const std::string& args, const std::string& err_path) {
  const std::string command = kBinary + " validate " + args + " > /dev/null 2> " + err_path + " < /dev/null";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The first `"name": N` (or `"name": "N"`, proto JSON's 64-bit form) in `json`; -1 if absent.
// (Plain string search: GCC 12's <regex> trips -Wmaybe-uninitialized in the sanitizer build.)
long Field(const std::string& json, const std::string& name) {
  const std::string key = "\"" + name + "\": ";
  std::size_t at = json.find(key);
  EXPECT_NE(at, std::string::npos) << name;
  if (at == std::string::npos) return -1;
  at += key.size();
  if (at < json.size() && json[at] == '"') ++at;
  std::size_t end = at;
  while (end < json.size() && json[end] >= '0' && json[end] <= '9') ++end;
  EXPECT_GT(end, at) << name;
  return end > at ? std::stol(json.substr(at, end - at)) : -1;
}

// `json` without its "wall_time_seconds" values (the only field that differs run to run).
std::string WithoutWallTime(std::string json) {
  const std::string key = "\"wall_time_seconds\": ";
  for (std::size_t at = json.find(key); at != std::string::npos; at = json.find(key, at)) {
    std::size_t end = at + key.size();
    while (end < json.size() && std::string_view("0123456789.e+-").find(json[end]) !=
                                    std::string_view::npos) {
      ++end;
    }
    json.erase(at, end - at);
  }
  return json;
}

TEST(ValidateCli, CountsAddUpAndThreadsDoNotMatter) {
  ASSERT_TRUE(std::filesystem::exists(kBinary)) << kBinary << " not built";
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("tolgrasp_validate_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string flags = kPart + " --pairs 5 --grasps 1 --grasp-trials 2 "
                                    "--sample-perturbations 20 --q-perturbations 50 --quiet";
  ASSERT_EQ(RunCli(flags + " -j 2 -o " + dir + "/a.json", dir + "/err"), 0) << Slurp(dir + "/err");
  ASSERT_EQ(RunCli(flags + " -j 1 -o " + dir + "/b.json", dir + "/err"), 0) << Slurp(dir + "/err");
  const std::string a = Slurp(dir + "/a.json"), b = Slurp(dir + "/b.json");
  EXPECT_EQ(WithoutWallTime(a), WithoutWallTime(b));
  const std::string total = a.substr(a.find("\"total\""));
  const long sum = Field(total, "model_success_sim_success") + Field(total, "model_success_sim_failure") +
                   Field(total, "model_failure_sim_success") + Field(total, "model_failure_sim_failure");
  EXPECT_EQ(sum, Field(a, "pairs"));
  EXPECT_EQ(Field(a, "pairs"), 5);
  EXPECT_EQ(Field(a, "model_successes") + Field(a, "model_failures"), 5);
  EXPECT_NE(a.find("\"optimistic_rate\""), std::string::npos);
  EXPECT_NE(a.find("\"pessimistic_rate\""), std::string::npos);
  EXPECT_NE(a.find("\"stratum\": \"success/"), std::string::npos);  // both kinds sampled
  EXPECT_NE(a.find("\"stratum\": \"push/"), std::string::npos);
  EXPECT_NE(a.find("\"q_within\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(ValidateCli, RefusesBadFlags) {
  const std::string err = std::filesystem::temp_directory_path() /
                          ("tolgrasp_validate_err_" + std::to_string(getpid()));
  EXPECT_EQ(RunCli(kPart + " --push-speed -1", err), 2);
  EXPECT_EQ(Slurp(err).rfind("tolgrasp: --push-speed", 0), 0u) << Slurp(err);
  EXPECT_EQ(RunCli(kPart + " --pairs 0 --grasps 0", err), 2);
  EXPECT_EQ(Slurp(err).rfind("tolgrasp: --pairs", 0), 0u) << Slurp(err);
  std::filesystem::remove(err);
}

}  // namespace
