// The edge between the schema (proto/tolgrasp.proto) and core: JSON files in protobuf's JSON
// mapping, validation with errors that name the field path and value, and conversion both
// ways. Every program (CLI, worker, coordinator) converts here and nowhere else.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/adaptive_plan.h"
#include "core/candidates.h"
#include "core/shard.h"
#include "core/status.h"
#include "proto/tolgrasp.pb.h"

namespace tolgrasp {

struct GraspTrace;
struct PerturbedPart;
enum class PerturbationStatus;

namespace v1 = ::tolgrasp::v1;

// Documented size limits (docs/formats.md). Exceeding one is RESOURCE_EXHAUSTED naming it.
struct JobLimits {
  std::size_t max_vertices = 4096;
  std::uint64_t max_perturbations = 10'000'000;
  std::size_t max_candidates = 200'000;
  std::size_t max_rounds = 1000;
  // JobSpec.trace: at most this many points (N / convergence.check_every blocks). Fig. 10
  // needs a few hundred; a million would make the result file ~100 MB.
  std::uint64_t max_trace_points = 100'000;
};

// Defaults, stated once (docs/formats.md repeats them).
inline constexpr std::uint64_t kDefaultPerturbations = 500;
inline constexpr double kDefaultFriction = 0.7;
inline constexpr double kDefaultDensity = 1.5;
inline constexpr std::uint32_t kDefaultAngleCount = 5;
inline constexpr double kDefaultAngleRangeDeg = 15.0;
inline constexpr double kDefaultKeepFraction = 0.1;
inline constexpr std::uint64_t kDefaultSeed = 1;
inline constexpr double kDefaultConfidence = 0.95;
// The held-out confirmation after an adaptive or early-stopped selection (docs/model.md):
// 500 fresh perturbations put a 95% one-sided bound within ~0.02-0.04 of Q for the Q ~ 0.9
// of a good grasp (Clopper-Pearson at 450/500 is 0.875), the accuracy of the paper's own
// 500-perturbation runs, at 500 * 5 evaluations: well under 1% of an adaptive plan's eta on
// the example parts. Top 5 shows whether the runners-up hold up too (g* is never re-picked).
inline constexpr std::uint32_t kDefaultConfirmationPerturbations = 500;
inline constexpr std::uint32_t kDefaultConfirmationTop = 5;

// Reads a whole file; error names the path.
Result<std::string> ReadTextFile(const std::string& path);

// Protobuf JSON mapping -> message; unknown fields are errors; the message names `source`.
Result<v1::Part> ParsePartJson(std::string_view json, std::string_view source);
Result<v1::JobSpec> ParseJobJson(std::string_view json, std::string_view source);
// A result file written by `tolgrasp plan --out` (or the coordinator).
Result<v1::PlanResult> ParseResultJson(std::string_view json, std::string_view source);
// Message -> JSON with the .proto field names, pretty-printed, defaults included.
std::string ToJson(const google::protobuf::Message& message);

// A JobSpec validated and resolved into core types, with every default filled in `spec`.
struct ResolvedJob {
  v1::JobSpec spec;           // as given, defaults made explicit
  JobModel model;             // part, tolerance, gripper, candidates, seed
  ScheduleOptions schedule;
  CandidateParams candidate_params;
};

// Validates everything and generates candidates. Errors are INVALID_ARGUMENT naming the field
// path as in the JSON file ("part.vertices[3]", "gripper.width", "keep_fraction", ...) and the
// value, or RESOURCE_EXHAUSTED naming the limit.
Result<ResolvedJob> ResolveJob(const v1::JobSpec& spec, const JobLimits& limits = {});

// What validation will quietly do to a part file's outline, one line each, for `--verbose`
// (the CLI prints them as "tolgrasp: note: ..."): a closing duplicate dropped, collinear
// vertices merged. Empty when there is nothing to say or the part is invalid (ResolveJob then
// reports the error).
std::vector<std::string> PartNotes(const v1::Part& part);

v1::GraspPose ToProto(const Grasp& grasp, std::uint32_t index);
Result<Grasp> FromProto(const v1::GraspPose& pose, std::string_view field);

// The full result file: every candidate (pose, Q, bound, counts, rank, round eliminated), g*,
// Q*, evaluation and rejection counts, eta_hat, the seed; the confirmation (q_star is then
// the confirmed Q, q_star_selection the selection's) and the trace when the summary has them.
v1::PlanResult MakePlanResult(const ResolvedJob& job, const PlanSummary& summary,
                              double wall_time_seconds, std::string_view collection);

// `tolgrasp explain` (proto/explain_convert.cc): what happened to candidate `grasp` on
// perturbation `perturbation` (or on the nominal part), as a message. `trace` is null when the
// perturbation was rejected (no mechanics ran: a failure for every grasp).
v1::GraspExplanation MakeGraspExplanation(const ResolvedJob& job, std::uint32_t grasp,
                                          std::uint64_t perturbation, bool nominal,
                                          PerturbationStatus status, const PerturbedPart& part,
                                          const GraspTrace* trace);

}  // namespace tolgrasp
