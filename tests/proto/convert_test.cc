// proto/convert: JSON round trips, ResolveJob's field-named validation (one test per field),
// filled defaults, and exact GraspPose conversion.
#include "proto/convert.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "core/grasp.h"

namespace tolgrasp {
namespace {

using google::protobuf::util::MessageDifferencer;

const std::string kSourceDir = TOLGRASP_SOURCE_DIR;

v1::Part ReadPart(const std::string& name) {
  const std::string path = kSourceDir + "/examples/parts/" + name;
  Result<std::string> text = ReadTextFile(path);
  EXPECT_TRUE(text.ok()) << text.status().message();
  Result<v1::Part> part = ParsePartJson(*text, path);
  EXPECT_TRUE(part.ok()) << part.status().message();
  return *part;
}

void AddVertex(v1::Part* part, double x, double y) {
  v1::Point2* p = part->add_vertices();
  p->set_x(x);
  p->set_y(y);
}

// A 60 x 30 rectangle with isotropic tolerance: valid, small, fast to resolve.
v1::JobSpec BaseJob() {
  v1::JobSpec spec;
  v1::Part* part = spec.mutable_part();
  part->set_name("rect");
  AddVertex(part, 0, 0);
  AddVertex(part, 60, 0);
  AddVertex(part, 60, 30);
  AddVertex(part, 0, 30);
  part->mutable_tolerance()->set_vertex_sigma(0.5);
  part->mutable_tolerance()->set_com_sigma(0.5);
  return spec;
}

// The error is INVALID_ARGUMENT (or `code`) and starts with "<field>: ".
void ExpectError(const v1::JobSpec& spec, const std::string& field,
                 Status::Code code = Status::Code::kInvalidArgument,
                 const JobLimits& limits = {}) {
  Result<ResolvedJob> job = ResolveJob(spec, limits);
  ASSERT_FALSE(job.ok()) << "expected an error naming " << field;
  EXPECT_EQ(job.status().code(), code) << job.status().message();
  EXPECT_EQ(job.status().message().rfind(field + ": ", 0), 0u)
      << "message does not start with '" << field << ": ': " << job.status().message();
}

ResolvedJob ResolveOk(const v1::JobSpec& spec) {
  Result<ResolvedJob> job = ResolveJob(spec);
  EXPECT_TRUE(job.ok()) << job.status().message();
  return std::move(job).value();
}

// ---------------------------------------------------------------- JSON

TEST(ConvertJson, PartRoundTripsThroughJson) {
  const v1::Part part = ReadPart("gusseted_bracket.json");
  EXPECT_EQ(part.vertices_size(), 8);
  EXPECT_EQ(part.tolerance().vertex_overrides_size(), 2);
  Result<v1::Part> again = ParsePartJson(ToJson(part), "again");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(part, *again));
}

TEST(ConvertJson, ResolvedJobAndResultRoundTripThroughJson) {
  v1::JobSpec spec = BaseJob();
  const ResolvedJob job = ResolveOk(spec);
  Result<v1::JobSpec> again = ParseJobJson(ToJson(job.spec), "again");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(job.spec, *again));

  PlanSummary summary;
  summary.tallies.resize(job.model.candidates.size(), CandidateTally{7, 10, -1});
  summary.q.assign(job.model.candidates.size(), 0.7);
  summary.q_lower.assign(job.model.candidates.size(), 0.39);
  summary.rank.resize(job.model.candidates.size());
  for (std::size_t i = 0; i < summary.rank.size(); ++i) summary.rank[i] = static_cast<std::uint32_t>(i + 1);
  const v1::PlanResult result = MakePlanResult(job, summary, 1.5, "local");
  Result<v1::PlanResult> parsed = ParseResultJson(ToJson(result), "result");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  std::string differences;
  MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differencer.Compare(result, *parsed)) << differences;
}

TEST(ConvertJson, OutputUsesProtoNamesAndPrintsDefaults) {
  const std::string json = ToJson(ResolveOk(BaseJob()).spec);
  EXPECT_NE(json.find("\"center_of_mass\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"com_at_centroid\": false"), std::string::npos) << json;
  EXPECT_NE(json.find("\"perturbations_per_round\""), std::string::npos) << json;
  EXPECT_EQ(json.find("centerOfMass"), std::string::npos) << json;
}

TEST(ConvertJson, UnknownFieldIsAnErrorNamingTheSource) {
  Result<v1::Part> part = ParsePartJson(R"({"name": "x", "vertexes": []})", "my_part.json");
  ASSERT_FALSE(part.ok());
  EXPECT_EQ(part.status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(part.status().message().rfind("my_part.json: ", 0), 0u) << part.status().message();
  EXPECT_NE(part.status().message().find("vertexes"), std::string::npos) << part.status().message();
}

TEST(ConvertJson, MalformedJsonIsAnErrorNamingTheSource) {
  Result<v1::JobSpec> job = ParseJobJson(R"({"perturbations": 5,)", "job.json");
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().message().rfind("job.json: ", 0), 0u) << job.status().message();
  Result<v1::JobSpec> wrong_type = ParseJobJson(R"({"perturbations": "many"})", "job.json");
  ASSERT_FALSE(wrong_type.ok());
}

TEST(ConvertJson, ReadTextFileNamesTheMissingPath) {
  Result<std::string> text = ReadTextFile("/nonexistent/dir/part.json");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.status().message().rfind("/nonexistent/dir/part.json: ", 0), 0u);
  Result<std::string> dir = ReadTextFile(kSourceDir);
  ASSERT_FALSE(dir.ok());
  EXPECT_NE(dir.status().message().find("directory"), std::string::npos);
}

TEST(ConvertJson, EveryExamplePartAndJobResolves) {
  for (const char* name : {"rectangle.json", "convex_vertex.json", "three_vertex.json",
                           "thin_rectangle.json", "l_bracket.json", "u_channel.json",
                           "z_bracket.json", "t_bracket.json", "gusseted_bracket.json",
                           "notched_plate.json"}) {
    v1::JobSpec spec;
    *spec.mutable_part() = ReadPart(name);
    EXPECT_FALSE(spec.part().description().empty()) << name;
    EXPECT_EQ(spec.part().unit(), "mm") << name;
    Result<ResolvedJob> job = ResolveJob(spec);
    EXPECT_TRUE(job.ok()) << name << ": " << job.status().message();
  }
  for (const char* name : {"config1.json", "config3.json", "adaptive.json"}) {
    const std::string path = kSourceDir + "/examples/jobs/" + name;
    Result<std::string> text = ReadTextFile(path);
    ASSERT_TRUE(text.ok()) << text.status().message();
    Result<v1::JobSpec> spec = ParseJobJson(*text, path);
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    *spec.value().mutable_part() = ReadPart("l_bracket.json");
    Result<ResolvedJob> job = ResolveJob(*spec);
    EXPECT_TRUE(job.ok()) << name << ": " << job.status().message();
  }
}

// ---------------------------------------------------------------- defaults

TEST(ResolveJobDefaults, EveryDefaultIsFilledIntoTheSpec) {
  v1::JobSpec spec;
  *spec.mutable_part() = BaseJob().part();
  spec.mutable_part()->clear_tolerance();
  const ResolvedJob job = ResolveOk(spec);
  const v1::JobSpec& s = job.spec;
  EXPECT_EQ(s.perturbations(), kDefaultPerturbations);
  ASSERT_EQ(s.perturbations_per_round_size(), 1);
  EXPECT_EQ(s.perturbations_per_round(0), kDefaultPerturbations);
  EXPECT_EQ(s.seed(), kDefaultSeed);
  EXPECT_DOUBLE_EQ(s.keep_fraction(), kDefaultKeepFraction);
  EXPECT_DOUBLE_EQ(s.confidence(), kDefaultConfidence);
  EXPECT_TRUE(s.gripper().has_width());
  EXPECT_DOUBLE_EQ(s.gripper().width(), 0.25 * std::hypot(60.0, 30.0));
  EXPECT_DOUBLE_EQ(s.gripper().friction(), kDefaultFriction);
  EXPECT_DOUBLE_EQ(s.candidates().filter(), 0.0);
  EXPECT_DOUBLE_EQ(s.candidates().density(), kDefaultDensity);
  EXPECT_EQ(s.candidates().angle_count(), kDefaultAngleCount);
  EXPECT_DOUBLE_EQ(s.candidates().angle_range(), kDefaultAngleRangeDeg);
  EXPECT_TRUE(s.convergence().has_window());
  EXPECT_TRUE(s.convergence().has_tolerance());
  EXPECT_TRUE(s.convergence().has_check_every());
  EXPECT_FALSE(s.convergence().enabled());
  // No tolerance given: the paper's preset, recorded as such.
  EXPECT_EQ(s.part().tolerance().preset(), v1::Tolerance::PRESET_PAPER);
  // No centre of mass given: the area centroid, recorded.
  ASSERT_TRUE(s.part().has_center_of_mass());
  EXPECT_DOUBLE_EQ(s.part().center_of_mass().x(), 30.0);
  EXPECT_DOUBLE_EQ(s.part().center_of_mass().y(), 15.0);
  // And the core model agrees with the recorded spec.
  EXPECT_DOUBLE_EQ(job.model.gripper.width, s.gripper().width());
  EXPECT_EQ(job.schedule.perturbations_per_round, std::vector<std::uint64_t>{500});
  EXPECT_EQ(job.candidate_params.angles.size(), 5u);
  EXPECT_EQ(job.model.seed, 1u);
  EXPECT_FALSE(job.model.tolerance.IsZero());
}

TEST(ResolveJobDefaults, TheResolvedSpecResolvesToTheSameJob) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_candidates()->set_density(4);
  spec.add_perturbations_per_round(20);
  spec.add_perturbations_per_round(80);
  const ResolvedJob first = ResolveOk(spec);
  const ResolvedJob second = ResolveOk(first.spec);
  EXPECT_TRUE(MessageDifferencer::Equals(first.spec, second.spec));
  ASSERT_EQ(first.model.candidates.size(), second.model.candidates.size());
  for (std::size_t i = 0; i < first.model.candidates.size(); ++i) {
    EXPECT_EQ(first.model.candidates[i].p_P, second.model.candidates[i].p_P);
    EXPECT_EQ(first.model.candidates[i].phi, second.model.candidates[i].phi);
  }
  EXPECT_EQ(first.spec.perturbations(), 100u);
}

TEST(ResolveJobDefaults, ExplicitAnglesOverrideCountAndRange) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_candidates()->add_angles(-10);
  spec.mutable_candidates()->add_angles(0);
  spec.mutable_candidates()->add_angles(10);
  const ResolvedJob job = ResolveOk(spec);
  ASSERT_EQ(job.candidate_params.angles.size(), 3u);
  EXPECT_DOUBLE_EQ(job.candidate_params.angles[2], 10 * std::numbers::pi / 180);
  EXPECT_FALSE(job.spec.candidates().has_angle_count());
}

TEST(ResolveJobDefaults, PresetNoneIsZeroTolerance) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->Clear();
  spec.mutable_part()->mutable_tolerance()->set_preset(v1::Tolerance::PRESET_NONE);
  EXPECT_TRUE(ResolveOk(spec).model.tolerance.IsZero());
}

TEST(ResolveJobDefaults, OverridesMapThroughTheCollinearMerge) {
  // File vertex 1 is collinear (merged away); file vertex 2 is the corner (60, 0).
  v1::JobSpec spec;
  v1::Part* part = spec.mutable_part();
  AddVertex(part, 0, 0);
  AddVertex(part, 30, 0);
  AddVertex(part, 60, 0);
  AddVertex(part, 60, 30);
  AddVertex(part, 0, 30);
  v1::Tolerance* tol = part->mutable_tolerance();
  tol->set_vertex_sigma(0.5);
  v1::VertexTolerance* merged = tol->add_vertex_overrides();
  merged->set_vertex(1);
  merged->set_sigma(5);
  v1::VertexTolerance* corner = tol->add_vertex_overrides();
  corner->set_vertex(2);
  corner->set_sigma(2);
  const ResolvedJob job = ResolveOk(spec);
  ASSERT_EQ(job.model.part.outline.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const Mat2& c = job.model.tolerance.vertex_covariance[i];
    const double expected = job.model.part.input_index[i] == 2 ? 4.0 : 0.25;
    EXPECT_DOUBLE_EQ(c(0, 0), expected) << "outline vertex " << i;
    EXPECT_DOUBLE_EQ(c(1, 1), expected) << "outline vertex " << i;
    EXPECT_NE(c(0, 0), 25.0) << "the merged vertex's override must be dropped";
  }
}

TEST(ResolveJobDefaults, ZeroSigmasWithCovariancesAreValid) {
  v1::JobSpec spec = BaseJob();
  v1::Covariance2* c = spec.mutable_part()->mutable_tolerance()->mutable_vertex_covariance();
  c->set_xx(1);
  c->set_xy(1);  // perfectly correlated: singular but PSD
  c->set_yy(1);
  const ResolvedJob job = ResolveOk(spec);
  EXPECT_DOUBLE_EQ(job.model.tolerance.vertex_covariance[0](0, 1), 1.0);
}

// ---------------------------------------------------------------- errors, one per field

TEST(ResolveJobErrors, PartWithoutVertices) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->clear_vertices();
  ExpectError(spec, "part.vertices");
}

TEST(ResolveJobErrors, PartVertexNotFinite) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_vertices(2)->set_y(std::numeric_limits<double>::quiet_NaN());
  ExpectError(spec, "part.vertices[2].y");
}

TEST(ResolveJobErrors, PartVertexRepeated) {
  v1::JobSpec spec = BaseJob();
  AddVertex(spec.mutable_part(), 60, 0);
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().message().rfind("part.vertices", 0), 0u) << job.status().message();
}

TEST(ResolveJobDefaults, ClosingDuplicateIsDroppedAndNoted) {
  v1::JobSpec spec = BaseJob();
  AddVertex(spec.mutable_part(), 0, 0);  // closes the rectangle on vertex 0
  EXPECT_EQ(PartNotes(spec.part()).size(), 1u);
  EXPECT_EQ(PartNotes(spec.part()).at(0),
            "part.vertices[4]: (0, 0) closes the outline on vertex 0 (0, 0); dropped as its "
            "closing duplicate (4 vertices remain)");
  const ResolvedJob job = ResolveOk(spec);
  EXPECT_EQ(job.model.part.outline.size(), 4u);
  EXPECT_TRUE(job.model.part.closing_duplicate_dropped);
  // The resolved spec keeps the vertices as written (overrides index them) and resolves again.
  EXPECT_EQ(job.spec.part().vertices_size(), 5);
  EXPECT_TRUE(ResolveJob(job.spec).ok());
  // Same candidates as the open ring.
  const ResolvedJob open = ResolveOk(BaseJob());
  ASSERT_EQ(job.model.candidates.size(), open.model.candidates.size());
  for (std::size_t i = 0; i < open.model.candidates.size(); ++i) {
    EXPECT_EQ(job.model.candidates[i].p_P, open.model.candidates[i].p_P);
  }
  EXPECT_TRUE(PartNotes(BaseJob().part()).empty());
}

TEST(ResolveJobErrors, OverrideOnTheClosingDuplicate) {
  v1::JobSpec spec = BaseJob();
  AddVertex(spec.mutable_part(), 0, 0);
  v1::VertexTolerance* o = spec.mutable_part()->mutable_tolerance()->add_vertex_overrides();
  o->set_vertex(4);
  o->set_sigma(1);
  ExpectError(spec, "part.tolerance.vertex_overrides[0].vertex");
  o->set_vertex(0);
  EXPECT_TRUE(ResolveJob(spec).ok());
}

TEST(ResolveJobErrors, PartSelfIntersecting) {
  v1::JobSpec spec;
  AddVertex(spec.mutable_part(), 0, 0);
  AddVertex(spec.mutable_part(), 10, 10);
  AddVertex(spec.mutable_part(), 10, 0);
  AddVertex(spec.mutable_part(), 0, 10);
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(job.status().message().rfind("part.vertices", 0), 0u) << job.status().message();
}

TEST(ResolveJobErrors, PartTooManyVertices) {
  v1::JobSpec spec = BaseJob();
  JobLimits limits;
  limits.max_vertices = 3;
  ExpectError(spec, "part.vertices", Status::Code::kResourceExhausted, limits);
}

TEST(ResolveJobErrors, CenterOfMassOutsideHull) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_center_of_mass()->set_x(100);
  spec.mutable_part()->mutable_center_of_mass()->set_y(10);
  ExpectError(spec, "part.center_of_mass");
}

TEST(ResolveJobErrors, CenterOfMassNotFinite) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_center_of_mass()->set_x(std::numeric_limits<double>::infinity());
  ExpectError(spec, "part.center_of_mass.x");
}

TEST(ResolveJobErrors, TolerancePresetCombinedWithSigma) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->set_preset(v1::Tolerance::PRESET_PAPER);
  ExpectError(spec, "part.tolerance.vertex_sigma");
}

TEST(ResolveJobErrors, TolerancePresetUnknown) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->set_preset(static_cast<v1::Tolerance::Preset>(7));
  ExpectError(spec, "part.tolerance.preset");
}

TEST(ResolveJobErrors, VertexSigmaNegativeOrNan) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->set_vertex_sigma(-0.1);
  ExpectError(spec, "part.tolerance.vertex_sigma");
  spec.mutable_part()->mutable_tolerance()->set_vertex_sigma(std::nan(""));
  ExpectError(spec, "part.tolerance.vertex_sigma");
  spec.mutable_part()->mutable_tolerance()->set_vertex_sigma(1e200);  // variance overflows
  ExpectError(spec, "part.tolerance.vertex_sigma");
}

TEST(ResolveJobErrors, ComSigmaNegative) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->set_com_sigma(-2);
  ExpectError(spec, "part.tolerance.com_sigma");
}

TEST(ResolveJobErrors, VertexCovarianceNotPsd) {
  v1::JobSpec spec = BaseJob();
  v1::Covariance2* c = spec.mutable_part()->mutable_tolerance()->mutable_vertex_covariance();
  c->set_xx(1);
  c->set_xy(2);
  c->set_yy(1);
  ExpectError(spec, "part.tolerance.vertex_covariance");
  c->set_xx(1e300);
  c->set_xy(0);
  c->set_yy(1e300);
  ExpectError(spec, "part.tolerance.vertex_covariance");
}

TEST(ResolveJobErrors, ComCovarianceNegativeVariance) {
  v1::JobSpec spec = BaseJob();
  v1::Covariance2* c = spec.mutable_part()->mutable_tolerance()->mutable_com_covariance();
  c->set_xx(-1);
  c->set_yy(1);
  ExpectError(spec, "part.tolerance.com_covariance");
}

TEST(ResolveJobErrors, ComSigmaWithComAtCentroid) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->set_com_at_centroid(true);
  ExpectError(spec, "part.tolerance.com_sigma");
}

TEST(ResolveJobErrors, VertexOverrideIndexOutOfRange) {
  v1::JobSpec spec = BaseJob();
  v1::Tolerance* tol = spec.mutable_part()->mutable_tolerance();
  tol->add_vertex_overrides()->set_vertex(0);
  tol->mutable_vertex_overrides(0)->set_sigma(1);
  tol->add_vertex_overrides()->set_vertex(4);  // the part file has 4 vertices: 0..3
  tol->mutable_vertex_overrides(1)->set_sigma(1);
  ExpectError(spec, "part.tolerance.vertex_overrides[1].vertex");
}

TEST(ResolveJobErrors, VertexOverrideRepeated) {
  v1::JobSpec spec = BaseJob();
  v1::Tolerance* tol = spec.mutable_part()->mutable_tolerance();
  for (int i = 0; i < 2; ++i) {
    tol->add_vertex_overrides()->set_vertex(2);
    tol->mutable_vertex_overrides(i)->set_sigma(1);
  }
  ExpectError(spec, "part.tolerance.vertex_overrides[1].vertex");
}

TEST(ResolveJobErrors, VertexOverrideWithoutSpread) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_part()->mutable_tolerance()->add_vertex_overrides()->set_vertex(1);
  ExpectError(spec, "part.tolerance.vertex_overrides[0]");
}

TEST(ResolveJobErrors, VertexOverrideSigmaNegative) {
  v1::JobSpec spec = BaseJob();
  v1::VertexTolerance* o = spec.mutable_part()->mutable_tolerance()->add_vertex_overrides();
  o->set_vertex(1);
  o->set_sigma(-1);
  ExpectError(spec, "part.tolerance.vertex_overrides[0].sigma");
}

TEST(ResolveJobErrors, VertexOverrideCovarianceNotPsd) {
  v1::JobSpec spec = BaseJob();
  v1::VertexTolerance* o = spec.mutable_part()->mutable_tolerance()->add_vertex_overrides();
  o->set_vertex(1);
  o->mutable_covariance()->set_xx(1);
  o->mutable_covariance()->set_xy(-3);
  o->mutable_covariance()->set_yy(4);
  ExpectError(spec, "part.tolerance.vertex_overrides[0].covariance");
}

TEST(ResolveJobErrors, GripperWidthNotPositive) {
  v1::JobSpec spec = BaseJob();
  for (double width : {0.0, -3.0, std::nan("")}) {
    spec.mutable_gripper()->set_width(width);
    ExpectError(spec, "gripper.width");
  }
  spec.mutable_gripper()->set_width(-3);
  EXPECT_EQ(ResolveJob(spec).status().message(),
            "gripper.width: must be a finite jaw width > 0 (part units), got -3");
}

TEST(ResolveJobErrors, GripperFrictionNegative) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_gripper()->set_friction(-0.1);
  ExpectError(spec, "gripper.friction");
  spec.mutable_gripper()->set_friction(0);  // frictionless is allowed
  ResolveOk(spec);
}

TEST(ResolveJobErrors, CandidateFilterOutOfRange) {
  v1::JobSpec spec = BaseJob();
  for (double filter : {1.0, -0.01, std::nan("")}) {
    spec.mutable_candidates()->set_filter(filter);
    ExpectError(spec, "candidates.filter");
  }
}

TEST(ResolveJobErrors, CandidateDensityNotPositive) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_candidates()->set_density(0);
  ExpectError(spec, "candidates.density");
  spec.mutable_candidates()->set_density(1e12);
  ExpectError(spec, "candidates.density", Status::Code::kResourceExhausted);
}

TEST(ResolveJobErrors, CandidateAngleCountEvenOrZero) {
  v1::JobSpec spec = BaseJob();
  for (std::uint32_t count : {0u, 4u}) {
    spec.mutable_candidates()->set_angle_count(count);
    ExpectError(spec, "candidates.angle_count");
  }
}

TEST(ResolveJobErrors, CandidateAngleRangeOutOfRange) {
  v1::JobSpec spec = BaseJob();
  for (double range : {-1.0, 89.5, 90.0}) {
    spec.mutable_candidates()->set_angle_range(range);
    ExpectError(spec, "candidates.angle_range");
  }
  spec.mutable_candidates()->set_angle_range(0);  // 5 angles all 0
  ExpectError(spec, "candidates.angle_range");
  spec.mutable_candidates()->set_angle_count(1);
  ResolveOk(spec);
}

TEST(ResolveJobErrors, CandidateAngleOutOfRangeOrRepeated) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_candidates()->add_angles(0);
  spec.mutable_candidates()->add_angles(90);
  ExpectError(spec, "candidates.angles[1]");
  spec.mutable_candidates()->set_angles(1, 0);
  ExpectError(spec, "candidates.angles[1]");
}

TEST(ResolveJobErrors, CandidateLimit) {
  v1::JobSpec spec = BaseJob();
  JobLimits limits;
  limits.max_candidates = 10;
  ExpectError(spec, "candidates", Status::Code::kResourceExhausted, limits);
}

// A 12-point star with deep notches: every pose's jaw (25% of the diameter) lands on the tips
// first, so reachability keeps nothing. The error says so and counts the poses it dropped; a
// jaw narrow enough to reach into the notches plans.
TEST(ResolveJobErrors, NoReachableCandidateSaysWhy) {
  v1::JobSpec spec = BaseJob();
  v1::Part* part = spec.mutable_part();
  part->clear_vertices();
  for (int i = 0; i < 24; ++i) {
    const double r = i % 2 == 0 ? 50.0 : 10.0;
    AddVertex(part, r * std::cos(std::numbers::pi * i / 12), r * std::sin(std::numbers::pi * i / 12));
  }
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().code(), Status::Code::kInvalidArgument);
  const std::string& message = job.status().message();
  EXPECT_EQ(message.rfind("candidates: no candidate grasp is reachable", 0), 0u) << message;
  EXPECT_NE(message.find("got 0 of 240 poses reachable"), std::string::npos) << message;
  spec.mutable_gripper()->set_width(1);
  ResolveOk(spec);
}

TEST(ResolveJobErrors, PerturbationsZeroOrOverLimit) {
  v1::JobSpec spec = BaseJob();
  spec.set_perturbations(0);
  ExpectError(spec, "perturbations");
  spec.set_perturbations(1001);
  JobLimits limits;
  limits.max_perturbations = 1000;
  ExpectError(spec, "perturbations", Status::Code::kResourceExhausted, limits);
}

TEST(ResolveJobErrors, PerturbationsPerRoundEntryZero) {
  v1::JobSpec spec = BaseJob();
  spec.add_perturbations_per_round(20);
  spec.add_perturbations_per_round(0);
  ExpectError(spec, "perturbations_per_round[1]");
}

TEST(ResolveJobErrors, PerturbationsDisagreeWithSchedule) {
  v1::JobSpec spec = BaseJob();
  spec.add_perturbations_per_round(20);
  spec.add_perturbations_per_round(480);
  spec.set_perturbations(100);
  ExpectError(spec, "perturbations");
  spec.set_perturbations(500);
  EXPECT_EQ(ResolveOk(spec).schedule.perturbations_per_round,
            (std::vector<std::uint64_t>{20, 480}));
}

TEST(ResolveJobErrors, TooManyRoundsOrPerturbationsInRounds) {
  v1::JobSpec spec = BaseJob();
  for (int i = 0; i < 4; ++i) spec.add_perturbations_per_round(10);
  JobLimits limits;
  limits.max_rounds = 3;
  ExpectError(spec, "perturbations_per_round", Status::Code::kResourceExhausted, limits);
  limits = JobLimits{};
  limits.max_perturbations = 30;
  ExpectError(spec, "perturbations_per_round", Status::Code::kResourceExhausted, limits);
}

TEST(ResolveJobErrors, KeepFractionOutOfRange) {
  v1::JobSpec spec = BaseJob();
  for (double keep : {0.0, 1.5, -0.5, std::nan("")}) {
    spec.set_keep_fraction(keep);
    ExpectError(spec, "keep_fraction");
  }
  spec.set_keep_fraction(1.0);
  ResolveOk(spec);
}

TEST(ResolveJobErrors, ConfidenceOutOfRange) {
  v1::JobSpec spec = BaseJob();
  for (double confidence : {0.5, 1.0, 0.2}) {
    spec.set_confidence(confidence);
    ExpectError(spec, "confidence");
  }
}

TEST(ResolveJobErrors, ConvergenceFields) {
  v1::JobSpec spec = BaseJob();
  spec.mutable_convergence()->set_enabled(true);
  spec.mutable_convergence()->set_window(0);
  ExpectError(spec, "convergence.window");
  spec.mutable_convergence()->set_window(50);
  spec.mutable_convergence()->set_check_every(0);
  ExpectError(spec, "convergence.check_every");
  spec.mutable_convergence()->set_check_every(10);
  spec.mutable_convergence()->set_tolerance(-0.1);
  ExpectError(spec, "convergence.tolerance");
  spec.mutable_convergence()->set_tolerance(0.01);
  ResolveOk(spec);
}

// ---------------------------------------------------------------- GraspPose

// Every field exact, except phi within one ulp (see proto/convert.cc: not every radian value
// has a degree double that maps back to it; phi is informational, the mechanics use a_P).
void ExpectSameGrasp(const Grasp& a, const Grasp& b) {
  EXPECT_EQ(a.p_P, b.p_P);
  EXPECT_EQ(a.a_P, b.a_P);
  EXPECT_LE(std::abs(a.phi - b.phi), std::abs(std::nextafter(a.phi, 2.0) - a.phi)) << a.phi;
  EXPECT_EQ(a.side, b.side);
  EXPECT_EQ(a.edge, b.edge);
  EXPECT_EQ(a.edge_filtered, b.edge_filtered);
}

// proto -> core -> proto: exact but for the angle (within one ulp), and a fixed point after
// one trip.
void ExpectPoseRoundTrip(const v1::GraspPose& pose) {
  Result<Grasp> grasp = FromProto(pose, "pose");
  ASSERT_TRUE(grasp.ok()) << grasp.status().message();
  const v1::GraspPose again = ToProto(*grasp, pose.index());
  v1::GraspPose pose_without_angle = pose, again_without_angle = again;
  pose_without_angle.clear_angle();
  again_without_angle.clear_angle();
  EXPECT_TRUE(MessageDifferencer::Equals(pose_without_angle, again_without_angle))
      << pose.DebugString() << " vs " << again.DebugString();
  EXPECT_LE(std::abs(again.angle() - pose.angle()),
            std::abs(std::nextafter(pose.angle(), 100.0) - pose.angle()));
  Result<Grasp> twice = FromProto(again, "pose");
  ASSERT_TRUE(twice.ok());
  EXPECT_EQ(twice->phi, grasp->phi);
  EXPECT_TRUE(MessageDifferencer::Equals(ToProto(*twice, pose.index()), again));
}

TEST(GraspPoseConversion, RoundTripIsExactButForAnUlpOfAngle) {
  v1::JobSpec spec;
  *spec.mutable_part() = ReadPart("notched_plate.json");
  spec.mutable_candidates()->set_density(10);
  spec.mutable_candidates()->set_angle_count(15);
  const ResolvedJob job = ResolveOk(spec);
  ASSERT_GT(job.model.candidates.size(), 1000u);
  for (std::size_t i = 0; i < job.model.candidates.size(); ++i) {
    const Grasp& g = job.model.candidates[i];
    const v1::GraspPose pose = ToProto(g, static_cast<std::uint32_t>(i));
    EXPECT_EQ(pose.index(), i);
    Result<Grasp> back = FromProto(pose, "candidates[" + std::to_string(i) + "]");
    ASSERT_TRUE(back.ok()) << back.status().message();
    ExpectSameGrasp(g, *back);
    ExpectPoseRoundTrip(pose);
    // ... and through JSON, as a shard request or result file carries it.
    v1::PlanResult wrapper;
    *wrapper.add_candidates()->mutable_pose() = pose;
    Result<v1::PlanResult> parsed = ParseResultJson(ToJson(wrapper), "pose");
    ASSERT_TRUE(parsed.ok());
    Result<Grasp> from_json = FromProto(parsed->candidates(0).pose(), "pose");
    ASSERT_TRUE(from_json.ok());
    ExpectSameGrasp(g, *from_json);
  }
}

TEST(GraspPoseConversion, RoundTripIsWithinOneUlpForRandomAngles) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> radians(-1.55, 1.55);
  std::uniform_real_distribution<double> degrees(-89.9, 89.9);
  int exact = 0;
  constexpr int kSamples = 100000;
  for (int i = 0; i < kSamples; ++i) {
    Grasp g;
    g.phi = radians(rng);
    g.a_P = Vec2(std::cos(g.phi), std::sin(g.phi));
    g.p_P = Vec2(radians(rng) * 100, radians(rng) * 100);
    g.side = (i % 2 == 0) ? 1 : -1;
    const v1::GraspPose pose = ToProto(g, 0);
    Result<Grasp> back = FromProto(pose, "pose");
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_LE(std::abs(back->phi - g.phi), std::abs(std::nextafter(g.phi, 2.0) - g.phi)) << g.phi;
    exact += back->phi == g.phi ? 1 : 0;

    v1::GraspPose written;
    written.set_angle(degrees(rng));
    written.mutable_approach()->set_y(1);
    written.mutable_contact()->set_x(3);
    written.mutable_contact()->set_y(4);
    written.set_side(-1);
    ExpectPoseRoundTrip(written);
  }
  // Most radian values do have an exact degree preimage.
  EXPECT_GT(exact, kSamples / 2);
  Grasp zero;
  zero.a_P = Vec2::UnitY();
  EXPECT_EQ(ToProto(zero, 0).angle(), 0.0);
}

TEST(GraspPoseConversion, FromProtoRejectsBadPoses) {
  v1::GraspPose pose;
  pose.mutable_approach()->set_x(1);
  pose.set_side(1);
  ASSERT_TRUE(FromProto(pose, "candidates[0]").ok());

  v1::GraspPose bad = pose;
  bad.mutable_approach()->set_x(2);
  EXPECT_EQ(FromProto(bad, "candidates[0]").status().message().rfind("candidates[0].approach: ", 0), 0u);
  bad = pose;
  bad.set_side(0);
  EXPECT_EQ(FromProto(bad, "candidates[0]").status().message().rfind("candidates[0].side: ", 0), 0u);
  bad = pose;
  bad.set_angle(95);
  EXPECT_EQ(FromProto(bad, "candidates[0]").status().message().rfind("candidates[0].angle: ", 0), 0u);
  bad = pose;
  bad.mutable_contact()->set_y(std::nan(""));
  EXPECT_EQ(FromProto(bad, "candidates[0]").status().message().rfind("candidates[0].contact.y: ", 0), 0u);
}

// ---------------------------------------------------------------- results

TEST(MakePlanResult, CarriesEveryCandidateAndTheSummary) {
  const ResolvedJob job = ResolveOk(BaseJob());
  const std::size_t n = job.model.candidates.size();
  PlanSummary summary;
  for (std::size_t i = 0; i < n; ++i) {
    summary.tallies.push_back({i, 500, i == 0 ? 0 : -1});
    summary.q.push_back(static_cast<double>(i) / 500);
    summary.q_lower.push_back(static_cast<double>(i) / 1000);
    summary.rank.push_back(static_cast<std::uint32_t>(n - i));
  }
  summary.best = static_cast<std::uint32_t>(n - 1);
  summary.q_star = summary.q.back();
  summary.evaluations = 500 * n;
  summary.perturbations_evaluated = 500;
  summary.perturbations_rejected = 3;
  summary.eta_hat = 1;
  summary.rounds = 1;
  const v1::PlanResult result = MakePlanResult(job, summary, 2.0, "local");
  ASSERT_EQ(static_cast<std::size_t>(result.candidates_size()), n);
  EXPECT_EQ(result.part_name(), "rect");
  EXPECT_EQ(result.best(), n - 1);
  EXPECT_EQ(result.candidates(0).eliminated_round(), 0);
  EXPECT_EQ(result.candidates(1).eliminated_round(), -1);
  EXPECT_EQ(result.candidates(3).successes(), 3u);
  EXPECT_EQ(result.candidates(3).trials(), 500u);
  EXPECT_EQ(result.candidates(0).rank(), n);
  EXPECT_EQ(result.perturbations_rejected(), 3u);
  EXPECT_EQ(result.seed(), 1u);
  EXPECT_EQ(result.collection(), "local");
  ASSERT_EQ(result.perturbations_used_size(), 1);
  EXPECT_EQ(result.perturbations_used(0).end(), 500u);
  EXPECT_DOUBLE_EQ(result.grasp_evaluations_per_second(), 500.0 * static_cast<double>(n) / 2.0);
  EXPECT_TRUE(MessageDifferencer::Equals(result.job(), job.spec));
}

}  // namespace
}  // namespace tolgrasp

namespace tolgrasp {
namespace {

TEST(ToleranceScale, MultipliesEveryStandardDeviation) {
  v1::JobSpec spec = BaseJob();
  v1::VertexTolerance* o = spec.mutable_part()->mutable_tolerance()->add_vertex_overrides();
  o->set_vertex(2);
  o->set_sigma(1.5);
  Result<ResolvedJob> one = ResolveJob(spec);
  ASSERT_TRUE(one.ok()) << one.status().message();
  EXPECT_EQ(one->spec.part().tolerance().scale(), 1.0);  // the default is filled in
  spec.mutable_part()->mutable_tolerance()->set_scale(3.0);
  Result<ResolvedJob> three = ResolveJob(spec);
  ASSERT_TRUE(three.ok()) << three.status().message();
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(three->model.tolerance.vertex_covariance[i],
              9.0 * one->model.tolerance.vertex_covariance[i]) << i;
  }
  EXPECT_EQ(three->model.tolerance.vertex_covariance[2](0, 0), 9.0 * 1.5 * 1.5);
  EXPECT_EQ(three->model.tolerance.com_covariance, 9.0 * one->model.tolerance.com_covariance);
  // The paper's preset scales too; scale 0 is the nominal part.
  v1::JobSpec preset = BaseJob();
  preset.mutable_part()->clear_tolerance();
  preset.mutable_part()->mutable_tolerance()->set_scale(0.0);
  Result<ResolvedJob> zero = ResolveJob(preset);
  ASSERT_TRUE(zero.ok()) << zero.status().message();
  EXPECT_TRUE(zero->model.tolerance.IsZero());
}

TEST(ToleranceScale, OutOfRangeNamesTheField) {
  for (double bad : {-1.0, std::nan(""), 1e6, std::numeric_limits<double>::infinity()}) {
    v1::JobSpec spec = BaseJob();
    spec.mutable_part()->mutable_tolerance()->set_scale(bad);
    ExpectError(spec, "part.tolerance.scale");
  }
}

TEST(ExplicitGrasps, ReplaceTheGeneratedCandidatesInOrder) {
  Result<ResolvedJob> generated = ResolveJob(BaseJob());
  ASSERT_TRUE(generated.ok());
  ASSERT_GE(generated->model.candidates.size(), 5u);
  v1::JobSpec spec = BaseJob();
  for (std::uint32_t i : {4u, 0u, 2u}) {
    *spec.add_grasps() = ToProto(generated->model.candidates[i], i);
  }
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_TRUE(job.ok()) << job.status().message();
  ASSERT_EQ(job->model.candidates.size(), 3u);
  const std::uint32_t order[] = {4, 0, 2};
  for (std::size_t k = 0; k < 3; ++k) {
    const Grasp& want = generated->model.candidates[order[k]];
    EXPECT_EQ(job->model.candidates[k].p_P, want.p_P);
    EXPECT_EQ(job->model.candidates[k].a_P, want.a_P);
    EXPECT_EQ(job->model.candidates[k].side, want.side);
    EXPECT_EQ(job->model.candidates[k].edge, want.edge);
    EXPECT_EQ(job->spec.grasps(static_cast<int>(k)).index(), k);  // re-indexed from 0
  }
}

TEST(ExplicitGrasps, BadPosesNameTheField) {
  Result<ResolvedJob> generated = ResolveJob(BaseJob());
  ASSERT_TRUE(generated.ok());
  v1::JobSpec spec = BaseJob();
  *spec.add_grasps() = ToProto(generated->model.candidates[0], 0);
  *spec.add_grasps() = ToProto(generated->model.candidates[1], 1);
  spec.mutable_grasps(1)->set_edge(4);  // the rectangle has edges 0..3
  ExpectError(spec, "grasps[1].edge");
  spec.mutable_grasps(1)->set_edge(0);
  spec.mutable_grasps(1)->mutable_approach()->set_x(3);
  ExpectError(spec, "grasps[1].approach");
  spec.mutable_grasps(1)->mutable_approach()->set_x(0);
  spec.mutable_grasps(1)->mutable_approach()->set_y(1);
  spec.mutable_grasps(1)->set_side(0);
  ExpectError(spec, "grasps[1].side");
  JobLimits limits;
  limits.max_candidates = 1;
  spec.mutable_candidates()->set_angle_count(1);  // so only the explicit grasps exceed it
  spec.mutable_grasps(1)->set_side(1);
  ExpectError(spec, "grasps", Status::Code::kResourceExhausted, limits);
}

}  // namespace
}  // namespace tolgrasp

namespace tolgrasp {
namespace {

TEST(ExplicitGrasps, AContactOffItsEdgeNamesTheEdgeItIsOn) {
  Result<ResolvedJob> generated = ResolveJob(BaseJob());
  ASSERT_TRUE(generated.ok());
  const Grasp& g = generated->model.candidates[0];
  v1::JobSpec spec = BaseJob();
  *spec.add_grasps() = ToProto(g, 0);
  spec.mutable_grasps(0)->set_edge(static_cast<std::uint32_t>((g.edge + 2) % 4));
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().message().rfind("grasps[0].edge: ", 0), 0u) << job.status().message();
  EXPECT_NE(job.status().message().find("outline edge " + std::to_string(g.edge)),
            std::string::npos)
      << job.status().message();
}

}  // namespace
}  // namespace tolgrasp

namespace tolgrasp {
namespace {

TEST(TraceBlocks, ATraceAloneMayUseBlocksLargerThanTheConvergenceWindow) {
  v1::JobSpec spec = BaseJob();
  spec.set_perturbations(400);
  spec.set_trace(true);
  spec.mutable_convergence()->set_check_every(100);  // window stays at its default 50
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_TRUE(job.ok()) << job.status().message();
  EXPECT_FALSE(job->schedule.convergence.enabled);
  spec.mutable_convergence()->set_enabled(true);  // with the stop, the window rule applies
  ExpectError(spec, "convergence.check_every");
}

}  // namespace
}  // namespace tolgrasp

namespace tolgrasp {
namespace {

// ---------------------------------------------------------------- drafted tolerances

// A 100 x 20 mm rectangle rotated by `degrees` about the origin.
v1::JobSpec DraftedJob(double degrees, const std::string& unit = "mm") {
  v1::JobSpec spec;
  v1::Part* part = spec.mutable_part();
  part->set_unit(unit);
  const double a = degrees * std::numbers::pi / 180;
  for (const auto& [x, y] : {std::pair{0.0, 0.0}, {100.0, 0.0}, {100.0, 20.0}, {0.0, 20.0}}) {
    AddVertex(part, x * std::cos(a) - y * std::sin(a), x * std::sin(a) + y * std::cos(a));
  }
  return spec;
}

TEST(DraftedTolerance, Iso2768MediumOnARectangleAndARotatedOne) {
  // Diameter sqrt(100^2 + 20^2) = 101.98 mm: range 30-120, class m +-0.3 mm = 3 sigma.
  for (double degrees : {0.0, 30.0}) {
    v1::JobSpec spec = DraftedJob(degrees);
    spec.mutable_part()->mutable_tolerance()->set_iso2768(v1::Tolerance::ISO2768_M);
    const ResolvedJob job = ResolveOk(spec);
    ASSERT_EQ(job.model.tolerance.vertex_covariance.size(), 4u);
    for (const Mat2& c : job.model.tolerance.vertex_covariance) {
      EXPECT_NEAR(c(0, 0), 0.01, 1e-15);
      EXPECT_NEAR(c(1, 1), 0.01, 1e-15);
      EXPECT_EQ(c(0, 1), 0);
    }
    EXPECT_TRUE(job.model.tolerance.com_covariance.isZero(0));
    // Recorded as given: the result's job resolves to the same tolerance.
    EXPECT_EQ(job.spec.part().tolerance().iso2768(), v1::Tolerance::ISO2768_M);
    EXPECT_EQ(job.spec.part().tolerance().preset(), v1::Tolerance::PRESET_UNSPECIFIED);
    EXPECT_TRUE(ResolveJob(job.spec).ok());
  }
  // The same part in cm: diameter 10.198 cm = 101.98 mm, sigma 0.1 mm = 0.01 cm.
  v1::JobSpec cm = DraftedJob(0, "cm");
  for (v1::Point2& p : *cm.mutable_part()->mutable_vertices()) {
    p.set_x(p.x() / 10);
    p.set_y(p.y() / 10);
  }
  cm.mutable_part()->mutable_tolerance()->set_iso2768(v1::Tolerance::ISO2768_F);
  const ResolvedJob fine = ResolveOk(cm);
  // class f, 30-120 mm: +-0.15 mm -> sigma 0.05 mm = 0.005 cm.
  EXPECT_NEAR(fine.model.tolerance.vertex_covariance[0](0, 0), 0.005 * 0.005, 1e-18);
}

TEST(DraftedTolerance, ProfileOnARectangleAndARotatedOne) {
  for (double degrees : {0.0, 30.0}) {
    v1::JobSpec spec = DraftedJob(degrees, "");  // a profile zone needs no unit
    spec.mutable_part()->mutable_tolerance()->set_profile_tolerance(0.6);
    spec.mutable_part()->mutable_tolerance()->set_com_sigma(0.2);
    const ResolvedJob job = ResolveOk(spec);
    const double a = degrees * std::numbers::pi / 180;
    // Corner i's normal: the rotated diagonal direction (sx, sy) / sqrt 2; sigma 0.1.
    const double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (std::size_t i = 0; i < 4; ++i) {
      const Vec2 d = Vec2(s[i][0], s[i][1]) / std::sqrt(2.0);
      const Vec2 n(d.x() * std::cos(a) - d.y() * std::sin(a), d.x() * std::sin(a) + d.y() * std::cos(a));
      const Mat2& c = job.model.tolerance.vertex_covariance[i];
      EXPECT_NEAR(c(0, 0), 0.01 * n.x() * n.x(), 1e-16) << degrees << " " << i;
      EXPECT_NEAR(c(0, 1), 0.01 * n.x() * n.y(), 1e-16) << degrees << " " << i;
      EXPECT_NEAR(c(1, 1), 0.01 * n.y() * n.y(), 1e-16) << degrees << " " << i;
    }
    EXPECT_NEAR(job.model.tolerance.com_covariance(0, 0), 0.04, 1e-16);
  }
}

TEST(DraftedTolerance, OverridesAndScaleStillApply) {
  v1::JobSpec spec = DraftedJob(0);
  v1::Tolerance* t = spec.mutable_part()->mutable_tolerance();
  t->set_iso2768(v1::Tolerance::ISO2768_C);  // 30-120 mm: +-0.8 -> sigma 0.8 / 3
  t->set_scale(2);
  v1::VertexTolerance* o = t->add_vertex_overrides();
  o->set_vertex(2);
  o->set_sigma(1);
  const ResolvedJob job = ResolveOk(spec);
  EXPECT_NEAR(job.model.tolerance.vertex_covariance[0](0, 0), 4 * (0.8 / 3) * (0.8 / 3), 1e-15);
  EXPECT_NEAR(job.model.tolerance.vertex_covariance[2](0, 0), 4.0, 1e-15);
}

TEST(DraftedTolerance, ErrorsNameTheField) {
  v1::JobSpec spec = DraftedJob(0, "px");
  spec.mutable_part()->mutable_tolerance()->set_iso2768(v1::Tolerance::ISO2768_M);
  ExpectError(spec, "part.tolerance.iso2768");
  // f has no value above 2000 mm: the part scaled to 3 m.
  v1::JobSpec large = DraftedJob(0, "m");
  for (v1::Point2& p : *large.mutable_part()->mutable_vertices()) {
    p.set_x(p.x() * 0.03);
    p.set_y(p.y() * 0.03);
  }
  large.mutable_part()->mutable_tolerance()->set_iso2768(v1::Tolerance::ISO2768_F);
  Result<ResolvedJob> job = ResolveJob(large);
  ASSERT_FALSE(job.ok());
  const std::string& message = job.status().message();
  EXPECT_EQ(message.rfind("part.tolerance.iso2768: ISO 2768-1 Table 1 gives no deviation for "
                          "this class at the part's diameter of 3059.4",
                          0),
            0u)
      << message;
  EXPECT_NE(message.find("(f: 0.5 to 2000 mm, m and c: 0.5 to 4000 mm, v: over 3 to 4000 mm), "
                         "got ISO2768_F"),
            std::string::npos)
      << message;
  v1::JobSpec both = DraftedJob(0);
  both.mutable_part()->mutable_tolerance()->set_iso2768(v1::Tolerance::ISO2768_M);
  both.mutable_part()->mutable_tolerance()->set_profile_tolerance(0.5);
  ExpectError(both, "part.tolerance.profile_tolerance");
  v1::JobSpec preset = DraftedJob(0);
  preset.mutable_part()->mutable_tolerance()->set_preset(v1::Tolerance::PRESET_PAPER);
  preset.mutable_part()->mutable_tolerance()->set_profile_tolerance(0.5);
  ExpectError(preset, "part.tolerance.profile_tolerance");
  v1::JobSpec sigma = DraftedJob(0);
  sigma.mutable_part()->mutable_tolerance()->set_vertex_sigma(0.1);
  sigma.mutable_part()->mutable_tolerance()->set_iso2768(v1::Tolerance::ISO2768_V);
  ExpectError(sigma, "part.tolerance.iso2768");
  v1::JobSpec negative = DraftedJob(0);
  negative.mutable_part()->mutable_tolerance()->set_profile_tolerance(-1);
  ExpectError(negative, "part.tolerance.profile_tolerance");
  v1::JobSpec unknown = DraftedJob(0);
  unknown.mutable_part()->mutable_tolerance()->set_iso2768(static_cast<v1::Tolerance::Iso2768>(9));
  ExpectError(unknown, "part.tolerance.iso2768");
}

TEST(DraftedTolerance, JsonNames) {
  Result<v1::Part> part = ParsePartJson(
      R"({"unit": "mm", "vertices": [{"x": 0, "y": 0}, {"x": 10, "y": 0}, {"x": 0, "y": 10}],
          "tolerance": {"iso2768": "ISO2768_M", "com_at_centroid": true}})",
      "part");
  ASSERT_TRUE(part.ok()) << part.status().message();
  EXPECT_EQ(part->tolerance().iso2768(), v1::Tolerance::ISO2768_M);
  v1::JobSpec spec;
  *spec.mutable_part() = *part;
  // Diameter 14.14 mm: 6-30 mm, m: +-0.2 -> sigma 0.0667.
  const ResolvedJob job = ResolveOk(spec);
  EXPECT_NEAR(job.model.tolerance.vertex_covariance[1](1, 1), (0.2 / 3) * (0.2 / 3), 1e-16);
}

}  // namespace
}  // namespace tolgrasp
