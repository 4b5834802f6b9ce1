// The built `tolgrasp` binary on bad inputs (exit code 2 and exactly one line
// "tolgrasp: <field>: <problem>, got <value>") and on a tiny real plan / explain / render.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "proto/convert.h"

namespace tolgrasp {
namespace {

const std::string kBinary = std::string(TOLGRASP_BINARY_DIR) + "/client/tolgrasp";
const std::string kParts = std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/";

struct RunOutput {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(kBinary)) << kBinary << " not built";
    dir_ = std::filesystem::temp_directory_path() /
           ("tolgrasp_cli_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }

  // Runs `tolgrasp <args>` with stdout and stderr captured separately.
  RunOutput Tolgrasp(const std::string& args) const {
    const std::string out = Path("stdout"), err = Path("stderr");
    const std::string command = kBinary + " " + args + " > " + out + " 2> " + err + " < /dev/null";
    const int status = std::system(command.c_str());
    RunOutput run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = Slurp(out);
    run.err = Slurp(err);
    return run;
  }

  // Exit code 2, exactly one line on stderr that starts with "tolgrasp: <prefix>".
  void ExpectUsageError(const std::string& args, const std::string& prefix) const {
    const RunOutput run = Tolgrasp(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\nstderr: " << run.err;
    ASSERT_FALSE(run.err.empty()) << args;
    EXPECT_EQ(run.err.back(), '\n') << args;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "more than one line: " << run.err;
    EXPECT_EQ(run.err.rfind("tolgrasp: " + prefix, 0), 0u) << args << "\nstderr: " << run.err;
  }

  std::filesystem::path dir_;
};

TEST_F(CliTest, MissingPartFile) {
  ExpectUsageError("plan " + Path("nope.json"), Path("nope.json") + ": cannot read");
}

TEST_F(CliTest, MissingPartArgument) { ExpectUsageError("plan", "PART: "); }

TEST_F(CliTest, MalformedJson) {
  const std::string part = Write("bad.json", "{\"vertices\": [ {\"x\": 1,, } ]");
  ExpectUsageError("plan " + part, part + ": not a valid part file");
}

TEST_F(CliTest, UnknownJsonField) {
  const std::string part = Write("typo.json", R"({"vertices": [], "centre_of_mass": {}})");
  ExpectUsageError("plan " + part, part + ": not a valid part file");
}

TEST_F(CliTest, ValidationErrorsNameFieldAndValue) {
  const std::string rect = kParts + "rectangle.json";
  ExpectUsageError("plan " + rect + " --gripper-width -1",
                   "gripper.width: must be a finite jaw width > 0 (part units), got -1");
  ExpectUsageError("plan " + rect + " --friction -0.5", "gripper.friction: ");
  ExpectUsageError("plan " + rect + " --angles 4", "candidates.angle_count: ");
  ExpectUsageError("plan " + rect + " --angle-range 95", "candidates.angle_range: ");
  ExpectUsageError("plan " + rect + " --filter 1", "candidates.filter: ");
  ExpectUsageError("plan " + rect + " --density 0", "candidates.density: ");
  ExpectUsageError("plan " + rect + " --perturbations 0", "perturbations: must be > 0, got 0");
  ExpectUsageError("plan " + rect + " --rounds 20,0", "perturbations_per_round[1]: ");
  ExpectUsageError("plan " + rect + " --rounds 20,480 --perturbations 100", "perturbations: ");
  ExpectUsageError("plan " + rect + " --keep-fraction 0", "keep_fraction: ");
  ExpectUsageError("plan " + rect + " --confidence 1", "confidence: ");
  ExpectUsageError("plan " + rect + " --vertex-sigma -1", "part.tolerance.vertex_sigma: ");
  ExpectUsageError("plan " + rect + " --converge-window 0", "convergence.window: ");
  ExpectUsageError("plan " + rect + " --tolerance-preset loose", "--tolerance-preset: ");
  ExpectUsageError("plan " + rect + " --perturbations 99999999999", "perturbations: ");
}

TEST_F(CliTest, BadPartGeometry) {
  const std::string bowtie = Write(
      "bowtie.json",
      R"({"vertices": [{"x": 0, "y": 0}, {"x": 10, "y": 10}, {"x": 10, "y": 0}, {"x": 0, "y": 10}]})");
  ExpectUsageError("plan " + bowtie, "part.vertices");
  const std::string com = Write(
      "com.json",
      R"({"vertices": [{"x": 0, "y": 0}, {"x": 10, "y": 0}, {"x": 0, "y": 10}], "center_of_mass": {"x": 20, "y": 20}})");
  ExpectUsageError("plan " + com, "part.center_of_mass");
}

TEST_F(CliTest, BadFlagsAndCommands) {
  const std::string rect = kParts + "rectangle.json";
  ExpectUsageError("plan " + rect + " --perturbations many", "");
  ExpectUsageError("plan " + rect + " --no-such-flag", "");
  ExpectUsageError("", "");
  ExpectUsageError("frobnicate", "");
  ExpectUsageError("plan " + rect + " --threads -2", "");
}

TEST_F(CliTest, UnwritableOutput) {
  ExpectUsageError("plan " + kParts + "rectangle.json -n 5 --quiet --out /nonexistent/dir/r.json",
                   "/nonexistent/dir/r.json: cannot write");
}

TEST_F(CliTest, EveryCommandHasHelp) {
  for (const char* command : {"", "plan", "explain", "render", "import"}) {
    const RunOutput run = Tolgrasp(std::string(command) + " --help");
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.out.find("Usage"), std::string::npos) << command << ": " << run.out;
  }
}

TEST_F(CliTest, PlanWritesAResultThatParses) {
  const RunOutput run = Tolgrasp("plan " + kParts + "rectangle.json -n 60 --threads 2 --out " +
                           Path("r.json") + " --csv " + Path("r.csv") + " --svg " + Path("r.svg"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("Q*  = "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("g*  = candidate "), std::string::npos) << run.out;

  Result<std::string> text = ReadTextFile(Path("r.json"));
  ASSERT_TRUE(text.ok());
  Result<v1::PlanResult> result = ParseResultJson(*text, "r.json");
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->perturbations_evaluated(), 60u);
  EXPECT_EQ(result->job().perturbations(), 60u);
  EXPECT_GT(result->candidates_size(), 0);
  EXPECT_GE(result->q_star(), 0.0);
  EXPECT_LE(result->q_star(), 1.0);
  EXPECT_EQ(result->threads(), 2u);
  EXPECT_EQ(result->collection(), "local");
  EXPECT_DOUBLE_EQ(result->q_star(), result->candidates(static_cast<int>(result->best())).q());

  const std::string csv = Slurp(Path("r.csv"));
  EXPECT_EQ(csv.rfind("index,rank,contact_x,", 0), 0u);
  EXPECT_EQ(static_cast<int>(std::count(csv.begin(), csv.end(), '\n')),
            result->candidates_size() + 1);
  EXPECT_NE(Slurp(Path("r.svg")).find("<svg"), std::string::npos);

  // The same plan again is bit-identical in Q (determinism across runs and thread counts).
  const RunOutput again = Tolgrasp("plan " + kParts + "rectangle.json -n 60 --threads 1 --quiet --out " +
                             Path("r1.json"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(again.out.empty()) << "--quiet prints nothing: " << again.out;
  Result<v1::PlanResult> one = ParseResultJson(*ReadTextFile(Path("r1.json")), "r1.json");
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->candidates_size(), result->candidates_size());
  for (int i = 0; i < one->candidates_size(); ++i) {
    EXPECT_EQ(one->candidates(i).successes(), result->candidates(i).successes()) << i;
  }

  // render reads it back and draws it.
  const RunOutput render = Tolgrasp("render " + Path("r.json") + " --svg " + Path("w.svg") + " --png " +
                              Path("w.png") + " --perturbations 5 --tolerance --size 400");
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_NE(Slurp(Path("w.svg")).find("<svg"), std::string::npos);
  EXPECT_EQ(Slurp(Path("w.png")).substr(1, 3), "PNG");
  ExpectUsageError("render " + Path("r.json"), "render: give --svg");
  ExpectUsageError("render " + Path("r.json") + " --svg " + Path("x.svg") + " --size 5", "--size: ");
  ExpectUsageError("render " + Path("nope.json") + " --svg " + Path("x.svg"),
                   Path("nope.json") + ": cannot read");
}

TEST_F(CliTest, ExplainPrintsAGraspExplanation) {
  const std::string part = kParts + "l_bracket.json";
  const RunOutput run = Tolgrasp("explain " + part + " --grasp 3 --perturbation 7");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  v1::GraspExplanation explanation;
  google::protobuf::util::JsonParseOptions options;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(run.out, &explanation, options).ok())
      << run.out;
  EXPECT_EQ(explanation.grasp(), 3u);
  EXPECT_EQ(explanation.perturbation(), 7u);
  EXPECT_EQ(explanation.vertices_size(), 6);
  EXPECT_FALSE(explanation.verdict().empty());
  EXPECT_FALSE(explanation.first_contact().kind().empty());
  if (explanation.success()) {
    EXPECT_GT(explanation.closure_size(), 0);
  }

  const RunOutput nominal = Tolgrasp("explain " + part + " --grasp 3 --nominal");
  ASSERT_EQ(nominal.exit_code, 0) << nominal.err;
  ExpectUsageError("explain " + part + " --grasp 100000", "--grasp: out of range");
  ExpectUsageError("explain " + part, "");  // --grasp is required
}

// ---------------------------------------------------------------- real part inputs

TEST_F(CliTest, ClosedOutlinePlansAndVerboseSaysSo) {
  const std::string ring = Write(
      "ring.json",
      R"({"unit": "mm", "vertices": [{"x": 0, "y": 0}, {"x": 60, "y": 0}, {"x": 60, "y": 30},
          {"x": 0, "y": 30}, {"x": 0, "y": 0}], "tolerance": {"vertex_sigma": 0.3}})");
  const RunOutput quiet = Tolgrasp("plan " + ring + " -n 20 --quiet");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("note:"), std::string::npos) << quiet.err;
  const RunOutput verbose = Tolgrasp("plan " + ring + " -n 20 --quiet --verbose");
  ASSERT_EQ(verbose.exit_code, 0) << verbose.err;
  EXPECT_NE(verbose.err.find("tolgrasp: note: part.vertices[4]: (0, 0) closes the outline on "
                             "vertex 0 (0, 0); dropped as its closing duplicate (4 vertices "
                             "remain)\n"),
            std::string::npos)
      << verbose.err;
  const RunOutput explain = Tolgrasp("explain " + ring + " --grasp 0 --perturbation 1 --verbose");
  ASSERT_EQ(explain.exit_code, 0) << explain.err;
  EXPECT_NE(explain.err.find("closing duplicate"), std::string::npos) << explain.err;
  // Any other repeat is still the field-named error.
  const std::string repeat = Write(
      "repeat.json",
      R"({"vertices": [{"x": 0, "y": 0}, {"x": 60, "y": 0}, {"x": 60, "y": 30}, {"x": 60, "y": 0},
          {"x": 0, "y": 30}, {"x": 0, "y": 0}]})");
  ExpectUsageError("plan " + repeat, "part.vertices[3]: repeats vertex 1 at (60, 0)");
}

TEST_F(CliTest, DraftedToleranceFlags) {
  const std::string rect = kParts + "rectangle.json";
  ExpectUsageError("plan " + rect + " --iso2768 q", "--iso2768: must be f, m, c or v");
  ExpectUsageError("plan " + rect + " --iso2768 m --vertex-sigma 1", "--iso2768: cannot be combined");
  ExpectUsageError("plan " + rect + " --iso2768 m --profile-tolerance 1",
                   "--profile-tolerance: cannot be combined with --iso2768, got 1");
  ExpectUsageError("plan " + rect + " --profile-tolerance -1", "part.tolerance.profile_tolerance: ");
  const RunOutput iso = Tolgrasp("plan " + rect + " -n 20 --iso2768 m --out " + Path("r.json"));
  ASSERT_EQ(iso.exit_code, 0) << iso.err;
  EXPECT_NE(iso.err.find("tolerance: ISO 2768-m"), std::string::npos) << iso.err;
  Result<v1::PlanResult> result = ParseResultJson(*ReadTextFile(Path("r.json")), "r.json");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->job().part().tolerance().iso2768(), v1::Tolerance::ISO2768_M);
  const RunOutput profile = Tolgrasp("plan " + rect + " -n 20 --quiet --profile-tolerance 0.5");
  ASSERT_EQ(profile.exit_code, 0) << profile.err;
}

class CliDxfTest : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    const std::string command = std::string(TOLGRASP_PYTHON) + " " + TOLGRASP_SOURCE_DIR +
                                "/tests/import/make_dxf_fixtures.py " + Path("dxf");
    ASSERT_EQ(std::system(command.c_str()), 0) << "needs python3-ezdxf (scripts/setup)";
  }
  std::string Dxf(const std::string& name) const { return Path("dxf/" + name); }
  v1::Part ReadPartFile(const std::string& path) const {
    Result<v1::Part> part = ParsePartJson(*ReadTextFile(path), path);
    EXPECT_TRUE(part.ok()) << part.status().message();
    return part.ok() ? *part : v1::Part{};
  }
};

TEST_F(CliDxfTest, ImportWritesAPartFile) {
  const RunOutput run = Tolgrasp("import " + Dxf("rectangle.dxf") + " --out " + Path("r.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("outer boundary: the loop of LWPOLYLINE #1"), std::string::npos) << run.out;
  const v1::Part part = ReadPartFile(Path("r.json"));
  EXPECT_EQ(part.name(), "rectangle");
  EXPECT_EQ(part.unit(), "mm");
  ASSERT_EQ(part.vertices_size(), 4);
  EXPECT_EQ(part.vertices(2).x(), 100);
  EXPECT_EQ(part.vertices(2).y(), 40);
  EXPECT_FALSE(part.has_tolerance());
  // The written part plans.
  const RunOutput plan = Tolgrasp("plan " + Path("r.json") + " -n 20 --quiet");
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
}

TEST_F(CliDxfTest, ImportReportsHolesAndUnitsAndTolerances) {
  const RunOutput run = Tolgrasp("import " + Dxf("plate_with_holes.dxf") +
                                 " --layer CUT --chord-tolerance 0.01 --name plate --iso2768 m"
                                 " --out " + Path("p.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::size_t holes = 0;
  for (std::size_t at = run.out.find("hole ignored"); at != std::string::npos;
       at = run.out.find("hole ignored", at + 1)) {
    ++holes;
  }
  EXPECT_EQ(holes, 2u) << run.out;
  const v1::Part part = ReadPartFile(Path("p.json"));
  EXPECT_EQ(part.name(), "plate");
  EXPECT_EQ(part.vertices_size(), 4);
  EXPECT_EQ(part.tolerance().iso2768(), v1::Tolerance::ISO2768_M);
  EXPECT_NE(part.description().find("2 holes ignored"), std::string::npos) << part.description();

  const RunOutput inches = Tolgrasp("import " + Dxf("inches.dxf") + " --unit mm --out " +
                                    Path("i.json"));
  ASSERT_EQ(inches.exit_code, 0) << inches.err;
  const v1::Part mm = ReadPartFile(Path("i.json"));
  EXPECT_EQ(mm.unit(), "mm");
  EXPECT_DOUBLE_EQ(mm.vertices(2).x(), 101.6);
  EXPECT_DOUBLE_EQ(mm.vertices(2).y(), 50.8);
}

TEST_F(CliDxfTest, PlanAndStudiesTakeADxfPartDirectly) {
  const RunOutput plan = Tolgrasp("plan " + Dxf("rounded_plate.dxf") +
                                  " -n 20 --chord-tolerance 0.5 --verbose --out " + Path("r.json"));
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_NE(plan.err.find("tolgrasp: note: " + Dxf("rounded_plate.dxf") + ": outer boundary"),
            std::string::npos)
      << plan.err;
  Result<v1::PlanResult> result = ParseResultJson(*ReadTextFile(Path("r.json")), "r.json");
  ASSERT_TRUE(result.ok());
  // 90 degrees at T = 0.5, r = 10: 4 asin(sqrt(0.025)) = 36.4 deg per chord -> 3 chords.
  EXPECT_EQ(result->job().part().vertices_size(), 7);
  EXPECT_EQ(result->job().part().name(), "rounded_plate");
  const RunOutput hole = Tolgrasp("plan " + Dxf("plate_with_holes.dxf") +
                                  " --layer CUT -n 20 --quiet --iso2768 f");
  EXPECT_EQ(hole.exit_code, 0) << hole.err;
  const RunOutput compare =
      Tolgrasp("compare " + Dxf("rectangle.dxf") + " -n 20 --quiet --vertex-sigma 0.5");
  EXPECT_EQ(compare.exit_code, 0) << compare.err;
  // Unitless drawing: ISO 2768 needs --unit.
  ExpectUsageError("plan " + Dxf("unitless.dxf") + " -n 20 --iso2768 m",
                   "part.tolerance.iso2768: ISO 2768-1 is in mm");
  const RunOutput unit = Tolgrasp("plan " + Dxf("unitless.dxf") + " -n 20 --quiet --unit mm --iso2768 m");
  EXPECT_EQ(unit.exit_code, 0) << unit.err;
}

TEST_F(CliDxfTest, BadDrawingsExitTwoWithOneLine) {
  ExpectUsageError("import " + Dxf("open_chain.dxf") + " --out " + Path("x.json"),
                   Dxf("open_chain.dxf") + ": open outline: LINE #1");
  ExpectUsageError("import " + Dxf("two_loops.dxf") + " --out " + Path("x.json"),
                   Dxf("two_loops.dxf") + ": several outer loops: ");
  ExpectUsageError("import " + Dxf("bowtie.dxf") + " --out " + Path("x.json"),
                   Dxf("bowtie.dxf") + ": self-intersecting loop");
  ExpectUsageError("import " + Dxf("plate_with_holes.dxf") + " --layer NOPE --out " + Path("x.json"),
                   Dxf("plate_with_holes.dxf") + ": --layer: no such layer");
  ExpectUsageError("import " + Dxf("nope.dxf") + " --out " + Path("x.json"),
                   Dxf("nope.dxf") + ": cannot read, got no such file");
  ExpectUsageError("import " + Dxf("rectangle.dxf") + " --unit px --out " + Path("x.json"),
                   "--unit: must be one of mm, cm, dm, m, um, in, ft, mil, got px");
  ExpectUsageError("import " + Dxf("rectangle.dxf") + " --chord-tolerance 0 --out " + Path("x.json"),
                   Dxf("rectangle.dxf") + ": --chord-tolerance: must be finite and > 0");
  ExpectUsageError("plan " + Dxf("open_chain.dxf"), Dxf("open_chain.dxf") + ": open outline");
  ExpectUsageError("plan " + kParts + "rectangle.json --layer CUT",
                   "--layer: applies to a .dxf PART only, got ");
  EXPECT_FALSE(std::filesystem::exists(Path("x.json")));
}

}  // namespace
}  // namespace tolgrasp
