// Golden counts: `tolgrasp plan` on example parts reproduces, candidate by candidate, the
// success counts in tests/proto/golden/ (one line of successes per candidate index), for both
// models. The paper model's files were written by the build before rules 2c and 2d (issue 7,
// main at ad47ef6) and are unchanged since: the paper model must reproduce the paper's rules
// as they were. The default model's files were rewritten for issue 7's simulation-decided rules
// (docs/model.md "Rule 2b", "Friction margin", "Slide overshoot": no slip closure, rule 1 with
// a 5% friction margin, a slipping push may run half of mu r into the sticking band), which
// lower counts, never raise them (e.g. gusseted bracket config1: 743 -> 39 successes, its
// grasps closed by slip closure on the 45-degree gusset, which MuJoCo did not hold). Regenerated
// after the slip push's rotation check moved to the closest stop of the overshooting slide
// ((1 - kSlideOvershoot) mu r from C's foot, docs/model.md "Slide overshoot"): identical, no
// count changed (these jobs approach within 15 deg of an edge normal, tan 15 = 0.27 <
// 0.5 mu = 0.35 at mu 0.7, where the check at the closer stop still passes). Regenerated for the
// sticking slide (docs/model.md "Sticking slide": a sticking corner that pivots flush may end up
// to 1.5 r theta towards C's foot): every changed count falls (gusseted bracket config1 36 -> 32
// successes, config3 2619 -> 2167; l_bracket 900 -> 857 and 7608 -> 6764; z_bracket 1089 ->
// 982). Written by:
//   tolgrasp plan examples/parts/PART.json --job examples/jobs/JOB.json --model MODEL -n N --out r.json
// A change of mechanics that alters a count must update them and say why in docs/model.md.
#include <gtest/gtest.h>
#include <unistd.h>
#include <google/protobuf/util/json_util.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "proto/convert.h"
#include "proto/tolgrasp.pb.h"

namespace tolgrasp {
namespace {

const std::string kBinary = std::string(TOLGRASP_BINARY_DIR) + "/client/tolgrasp";
const std::string kSource = std::string(TOLGRASP_SOURCE_DIR);

std::vector<long> ReadGolden(const std::string& path) {
  std::ifstream in(path);
  std::vector<long> counts;
  long x;
  while (in >> x) counts.push_back(x);
  return counts;
}

struct GoldenCase {
  const char* part;
  const char* job;
  const char* model;
  int perturbations;
};

class ModelGoldenTest : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(ModelGoldenTest, SuccessCountsUnchanged) {
  const GoldenCase& c = GetParam();
  ASSERT_TRUE(std::filesystem::exists(kBinary)) << kBinary << " not built";
  const std::string name = std::string(c.part) + "_" + c.job + "_n" +
                           std::to_string(c.perturbations) + "_" + c.model;
  const std::vector<long> golden = ReadGolden(kSource + "/tests/proto/golden/" + name + ".txt");
  ASSERT_GT(golden.size(), 10u) << name;
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("tolgrasp_golden_" + std::to_string(getpid()) + "_" + name + ".json"))
                              .string();
  const std::string command = kBinary + " plan " + kSource + "/examples/parts/" + c.part +
                              ".json --job " + kSource + "/examples/jobs/" + c.job +
                              ".json --model " + c.model + " -n " +
                              std::to_string(c.perturbations) + " -q -t 2 --out " + out;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(out);
  v1::PlanResult result;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(text.str(), &result).ok());
  ASSERT_EQ(static_cast<std::size_t>(result.candidates_size()), golden.size()) << name;
  int differ = 0, nonzero = 0;
  for (int i = 0; i < result.candidates_size(); ++i) {
    const long s = static_cast<long>(result.candidates(i).successes());
    if (s != golden[static_cast<std::size_t>(i)]) {
      if (++differ <= 5) {
        ADD_FAILURE() << name << " candidate " << i << ": " << s << " successes, golden "
                      << golden[static_cast<std::size_t>(i)];
      }
    }
    if (s > 0) ++nonzero;
  }
  EXPECT_EQ(differ, 0) << name;
  // At least 3 candidates with successes (the default model's gusseted bracket at config1 has
  // exactly 3 since rule 2b removed its slip closures and the sticking slide two more; the
  // others have 9 or more).
  EXPECT_GE(nonzero, 3) << name << ": the golden case must have successes to compare";
}

INSTANTIATE_TEST_SUITE_P(
    ExampleParts, ModelGoldenTest,
    ::testing::Values(GoldenCase{"gusseted_bracket", "config1", "paper", 200},
                      GoldenCase{"gusseted_bracket", "config1", "default", 200},
                      GoldenCase{"l_bracket", "config1", "paper", 200},
                      GoldenCase{"l_bracket", "config1", "default", 200},
                      GoldenCase{"z_bracket", "config1", "paper", 200},
                      GoldenCase{"z_bracket", "config1", "default", 200},
                      GoldenCase{"gusseted_bracket", "config3", "paper", 40},
                      GoldenCase{"gusseted_bracket", "config3", "default", 40},
                      GoldenCase{"l_bracket", "config3", "paper", 40},
                      GoldenCase{"l_bracket", "config3", "default", 40}),
    [](const ::testing::TestParamInfo<GoldenCase>& param_info) {
      return std::string(param_info.param.part) + "_" + param_info.param.job + "_" + param_info.param.model;
    });

}  // namespace
}  // namespace tolgrasp
