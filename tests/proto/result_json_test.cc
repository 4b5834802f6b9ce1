// proto/result_json: the streaming JSON writer reads back (protobuf's own JSON parser) into a
// PlanResult equal to the one written, on real plans (adaptive, traced, confirmed, first-k
// ranges, explicit grasps) and on random messages that set every field by reflection (so a
// field added to the schema but not to the writer fails here); the binary form likewise.
#include "proto/result_json.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "core/planner.h"
#include "proto/convert.h"

namespace tolgrasp {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::util::MessageDifferencer;

const std::string kSourceDir = TOLGRASP_SOURCE_DIR;

v1::JobSpec ExampleJob(const std::string& part_name) {
  const std::string path = kSourceDir + "/examples/parts/" + part_name;
  Result<std::string> text = ReadTextFile(path);
  EXPECT_TRUE(text.ok()) << text.status().message();
  Result<v1::Part> part = ParsePartJson(*text, path);
  EXPECT_TRUE(part.ok()) << part.status().message();
  v1::JobSpec spec;
  *spec.mutable_part() = *part;
  return spec;
}

v1::PlanResult Plan(const v1::JobSpec& spec) {
  Result<ResolvedJob> job = ResolveJob(spec);
  EXPECT_TRUE(job.ok()) << job.status().message();
  LocalPlanOptions options;
  options.threads = 1;
  Result<LocalPlanOutput> out = PlanLocal(job->model, job->schedule, options);
  EXPECT_TRUE(out.ok()) << out.status().message();
  v1::PlanResult result = MakePlanResult(*job, out->summary, out->wall_time_seconds, "local");
  result.set_threads(1);
  return result;
}

void ExpectJsonRoundTrip(const v1::PlanResult& result) {
  const std::string json = ResultToJson(result);
  Result<v1::PlanResult> parsed = ParseResultJson(json, "streamed.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message() << "\n" << json.substr(0, 2000);
  std::string differences;
  MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differencer.Compare(result, *parsed)) << differences;
}

void ExpectBinaryRoundTrip(const v1::PlanResult& result) {
  Result<v1::PlanResult> parsed = ParseResultFile(result.SerializeAsString(), "r.pb");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(result, *parsed));
}

TEST(ResultJson, AdaptiveTracedConfirmedPlanRoundTrips) {
  v1::JobSpec spec = ExampleJob("l_bracket.json");
  for (std::uint32_t m : {20u, 80u}) spec.add_perturbations_per_round(m);
  spec.set_keep_fraction(0.2);
  spec.set_trace(true);
  spec.mutable_convergence()->set_check_every(10);
  spec.mutable_confirmation()->set_perturbations(40);
  const v1::PlanResult result = Plan(spec);
  ASSERT_TRUE(result.confirmed());
  ASSERT_GT(result.trace_size(), 0);
  ASSERT_GT(result.candidates_size(), 10);
  ExpectJsonRoundTrip(result);
  ExpectBinaryRoundTrip(result);
}

TEST(ResultJson, EarlyStoppedLargeSigmaPlanRoundTrips) {
  v1::JobSpec spec = ExampleJob("u_channel.json");
  spec.set_perturbations(200);
  spec.mutable_convergence()->set_enabled(true);
  spec.mutable_part()->clear_tolerance();  // a sigma this large rejects many samples
  spec.mutable_part()->mutable_tolerance()->set_vertex_sigma(6.0);
  spec.mutable_part()->mutable_tolerance()->set_com_sigma(1.0);
  const v1::PlanResult result = Plan(spec);
  EXPECT_GT(result.perturbations_rejected(), 0u);
  EXPECT_LT(result.valid_evaluations(), result.evaluations());
  ExpectJsonRoundTrip(result);
}

// What the coordinator's first-k collection writes: several used ranges, cluster fields.
TEST(ResultJson, FirstKFieldsRoundTrip) {
  v1::JobSpec spec = ExampleJob("z_bracket.json");
  for (std::uint32_t m : {30u, 30u}) spec.add_perturbations_per_round(m);
  v1::PlanResult result = Plan(spec);
  result.set_collection("first-k");
  result.set_workers(3);
  result.clear_perturbations_used();
  for (std::uint64_t begin : {0u, 20u, 45u}) {
    v1::IndexRange* r = result.add_perturbations_used();
    r->set_begin(begin);
    r->set_end(begin + 10);
  }
  v1::IndexRange* held_out = result.add_confirmation_used();
  held_out->set_begin(600);
  held_out->set_end(610);
  ExpectJsonRoundTrip(result);
}

// Explicit grasps are the one part of the job the writer streams itself.
TEST(ResultJson, ExplicitGraspsInTheJobRoundTrip) {
  v1::JobSpec spec = ExampleJob("l_bracket.json");
  spec.set_perturbations(20);
  const v1::PlanResult generated = Plan(spec);
  for (int i = 0; i < 7; ++i) *spec.add_grasps() = generated.candidates(i).pose();
  const v1::PlanResult result = Plan(spec);
  ASSERT_EQ(result.job().grasps_size(), 7);
  ExpectJsonRoundTrip(result);
  const std::string json = ResultToJson(result);
  EXPECT_EQ(json.find("\"grasps\": []"), std::string::npos) << "the empty key must be replaced";
}

// ---------------------------------------------------------------- random messages

// Doubles a file must carry exactly: extremes, subnormals, integers, short and long decimals.
double RandomDouble(std::mt19937_64& rng) {
  static const double kSpecial[] = {0.0,
                                    -0.0,
                                    1.0,
                                    -1.0,
                                    0.1,
                                    1e-7,
                                    1e21,
                                    1e300,
                                    -1e-300,
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::lowest(),
                                    std::numeric_limits<double>::min(),
                                    std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::epsilon(),
                                    9007199254740993.0,
                                    123456789.125,
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity()};
  switch (rng() % 3) {
    case 0: return kSpecial[rng() % std::size(kSpecial)];
    case 1: return std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
    default: {  // any finite bit pattern
      for (;;) {
        const std::uint64_t bits = rng();
        double value;
        std::memcpy(&value, &bits, sizeof(value));
        if (std::isfinite(value)) return value;
      }
    }
  }
}

std::string RandomString(std::mt19937_64& rng) {
  static const std::string kPieces[] = {"a", "Z", " ", "\"", "\\", "/", "\n", "\t", "\r",
                                        std::string(1, '\x01'), std::string(1, '\x1f'),
                                        "\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x94\xa7", "{}[],:"};
  std::string text;
  const std::size_t n = rng() % 12;
  for (std::size_t i = 0; i < n; ++i) text += kPieces[rng() % std::size(kPieces)];
  return text;
}

template <typename Int>
Int RandomInt(std::mt19937_64& rng) {
  switch (rng() % 4) {
    case 0: return 0;
    case 1: return std::numeric_limits<Int>::max();
    case 2: return std::numeric_limits<Int>::min();
    default: return static_cast<Int>(rng());
  }
}

// Sets every field of `message` (recursively, except `job`, which stays the small resolved
// job protobuf prints) to a random value; repeated fields get 0..3 elements.
void Randomize(Message* message, std::mt19937_64& rng, int depth = 0) {
  const Descriptor* d = message->GetDescriptor();
  const Reflection* r = message->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (f->message_type() == v1::JobSpec::descriptor()) continue;
    const int count = f->is_repeated() ? static_cast<int>(rng() % 4) : 1;
    if (f->is_repeated() && depth == 0 && f->name() == "candidates") continue;  // set by caller
    for (int k = 0; k < count; ++k) {
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          f->is_repeated() ? r->AddDouble(message, f, RandomDouble(rng))
                           : r->SetDouble(message, f, RandomDouble(rng));
          break;
        case FieldDescriptor::CPPTYPE_UINT64:
          f->is_repeated() ? r->AddUInt64(message, f, RandomInt<std::uint64_t>(rng))
                           : r->SetUInt64(message, f, RandomInt<std::uint64_t>(rng));
          break;
        case FieldDescriptor::CPPTYPE_UINT32:
          f->is_repeated() ? r->AddUInt32(message, f, RandomInt<std::uint32_t>(rng))
                           : r->SetUInt32(message, f, RandomInt<std::uint32_t>(rng));
          break;
        case FieldDescriptor::CPPTYPE_INT32:
          f->is_repeated() ? r->AddInt32(message, f, RandomInt<std::int32_t>(rng))
                           : r->SetInt32(message, f, RandomInt<std::int32_t>(rng));
          break;
        case FieldDescriptor::CPPTYPE_BOOL:
          f->is_repeated() ? r->AddBool(message, f, rng() % 2 == 0)
                           : r->SetBool(message, f, rng() % 2 == 0);
          break;
        case FieldDescriptor::CPPTYPE_STRING:
          f->is_repeated() ? r->AddString(message, f, RandomString(rng))
                           : r->SetString(message, f, RandomString(rng));
          break;
        case FieldDescriptor::CPPTYPE_MESSAGE:
          // Leave some optional messages unset: the writer must omit them.
          if (!f->is_repeated() && rng() % 5 == 0) break;
          Randomize(f->is_repeated() ? r->AddMessage(message, f) : r->MutableMessage(message, f),
                    rng, depth + 1);
          break;
        default:
          FAIL() << "the writer test does not know field " << f->full_name();
      }
    }
  }
}

v1::PlanResult RandomResult(std::mt19937_64& rng, std::size_t candidates) {
  v1::PlanResult result;
  Randomize(&result, rng);
  result.mutable_candidates()->Reserve(static_cast<int>(candidates));
  for (std::size_t i = 0; i < candidates; ++i) Randomize(result.add_candidates(), rng, 1);
  return result;
}

TEST(ResultJson, RandomResultsRoundTrip) {
  std::mt19937_64 rng(20240519);
  for (int trial = 0; trial < 200; ++trial) {
    const v1::PlanResult result = RandomResult(rng, rng() % 20);
    ExpectJsonRoundTrip(result);
    ExpectBinaryRoundTrip(result);
    if (HasFailure()) return;
  }
}

TEST(ResultJson, EmptyResultRoundTrips) {
  ExpectJsonRoundTrip(v1::PlanResult());
  v1::PlanResult only_job;
  *only_job.mutable_job() = ExampleJob("l_bracket.json");
  ExpectJsonRoundTrip(only_job);
}

// Larger than the writer's 64 KiB buffer many times over, and through a real stream.
TEST(ResultJson, HugeCandidateListRoundTrips) {
  std::mt19937_64 rng(7);
  const v1::PlanResult result = RandomResult(rng, 50'000);
  std::stringstream stream;
  WriteResultJson(result, stream);
  ASSERT_TRUE(stream.good());
  const std::string json = std::move(stream).str();
  EXPECT_GT(json.size(), 10u << 20);
  Result<v1::PlanResult> parsed = ParseResultJson(json, "huge.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(result, *parsed));
}

TEST(ResultJson, FilesAreReadByExtension) {
  std::mt19937_64 rng(3);
  const v1::PlanResult result = RandomResult(rng, 5);
  Result<v1::PlanResult> json = ParseResultFile(ResultToJson(result), "r.json");
  ASSERT_TRUE(json.ok()) << json.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(result, *json));
  EXPECT_TRUE(IsBinaryResultPath("out/r.pb"));
  EXPECT_FALSE(IsBinaryResultPath("out/r.pb.json"));
  Result<v1::PlanResult> bad = ParseResultFile("\xff\xff\xff", "bad.pb");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message().rfind("bad.pb: ", 0), 0u) << bad.status().message();
}

}  // namespace
}  // namespace tolgrasp
