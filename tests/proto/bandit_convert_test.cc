// JobSpec.bandit: defaults filled, field-named validation, and a bandit result through the
// streaming JSON writer and back.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <string>

#include "core/planner.h"
#include "proto/convert.h"
#include "proto/result_json.h"

namespace tolgrasp {
namespace {

v1::JobSpec BanditJob(const std::string& schedule) {
  v1::JobSpec spec;
  v1::Part* part = spec.mutable_part();
  part->set_name("rect");
  for (auto [x, y] : {std::pair{0.0, 0.0}, {60.0, 0.0}, {60.0, 30.0}, {0.0, 30.0}}) {
    v1::Point2* p = part->add_vertices();
    p->set_x(x);
    p->set_y(y);
  }
  part->mutable_tolerance()->set_vertex_sigma(1.5);
  part->mutable_tolerance()->set_com_sigma(2);
  spec.set_perturbations(120);
  spec.mutable_bandit()->set_schedule(schedule);
  return spec;
}

std::string ErrorOf(const v1::JobSpec& spec) {
  Result<ResolvedJob> job = ResolveJob(spec);
  return job.ok() ? "ok" : job.status().message();
}

TEST(BanditConvert, DefaultsAreFilledOnlyForABandit) {
  Result<ResolvedJob> job = ResolveJob(BanditJob("lucb"));
  ASSERT_TRUE(job.ok()) << job.status().message();
  EXPECT_EQ(job->schedule.bandit.kind, ScheduleKind::kLucb);
  EXPECT_EQ(job->spec.bandit().batch(), 8u);
  EXPECT_EQ(job->spec.bandit().block(), 10u);
  EXPECT_EQ(job->spec.bandit().initial(), 2u);
  EXPECT_EQ(job->spec.bandit().delta(), 0.05);
  EXPECT_EQ(job->spec.bandit().epsilon(), 0.02);
  EXPECT_EQ(job->spec.bandit().max_evaluations(), 0u);
  EXPECT_EQ(job->spec.bandit().exploration(), "union");
  EXPECT_EQ(job->schedule.bandit.exploration, BanditExploration::kUnion);
  // The worker accepts the confirmation's indices [N, N + C).
  EXPECT_EQ(PerturbationIndexEnd(job->schedule), 120u + 500u);
  // Re-resolving the filled spec (what a worker does) gives the same schedule.
  Result<ResolvedJob> again = ResolveJob(job->spec);
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(job->spec, again->spec));

  Result<ResolvedJob> rounds = ResolveJob(BanditJob(""));
  ASSERT_TRUE(rounds.ok());
  EXPECT_EQ(rounds->schedule.bandit.kind, ScheduleKind::kRounds);
  EXPECT_EQ(rounds->spec.bandit().schedule(), "rounds");
  EXPECT_FALSE(rounds->spec.bandit().has_batch());
}

TEST(BanditConvert, ErrorsNameTheFieldAndValue) {
  EXPECT_EQ(ErrorOf(BanditJob("ucb")), "bandit.schedule: must be rounds, thompson, lucb or top-two, got \"ucb\"");
  v1::JobSpec spec = BanditJob("thompson");
  spec.mutable_bandit()->set_batch(0);
  EXPECT_EQ(ErrorOf(spec), "bandit.batch: must be >= 1 candidate, got 0");
  spec = BanditJob("thompson");
  spec.mutable_bandit()->set_block(0);
  EXPECT_EQ(ErrorOf(spec), "bandit.block: must be >= 1 perturbation, got 0");
  spec = BanditJob("thompson");
  spec.mutable_bandit()->set_initial(0);
  EXPECT_EQ(ErrorOf(spec).rfind("bandit.initial: must be >= 1", 0), 0u) << ErrorOf(spec);
  spec = BanditJob("lucb");
  spec.mutable_bandit()->set_delta(1);
  EXPECT_EQ(ErrorOf(spec).rfind("bandit.delta: must be in (0, 1)", 0), 0u) << ErrorOf(spec);
  spec = BanditJob("lucb");
  spec.mutable_bandit()->set_epsilon(-0.1);
  EXPECT_EQ(ErrorOf(spec).rfind("bandit.epsilon: must be in [0, 1)", 0), 0u) << ErrorOf(spec);
  spec = BanditJob("top-two");
  spec.mutable_bandit()->set_epsilon_relative(1);
  EXPECT_EQ(ErrorOf(spec).rfind("bandit.epsilon_relative: must be in [0, 1)", 0), 0u) << ErrorOf(spec);
  EXPECT_NE(ErrorOf(spec).find("got 1"), std::string::npos) << ErrorOf(spec);
  spec = BanditJob("lucb");
  spec.mutable_bandit()->set_bound("full");
  EXPECT_EQ(ErrorOf(spec), "bandit.bound: must be population or full-run, got \"full\"");
  spec = BanditJob("lucb");
  spec.mutable_bandit()->set_exploration("loose");
  EXPECT_EQ(ErrorOf(spec), "bandit.exploration: must be union or heuristic, got \"loose\"");
  spec = BanditJob("lucb");
  spec.mutable_bandit()->set_exploration("heuristic");
  Result<ResolvedJob> heuristic = ResolveJob(spec);
  ASSERT_TRUE(heuristic.ok()) << heuristic.status().message();
  EXPECT_EQ(heuristic->schedule.bandit.exploration, BanditExploration::kHeuristic);
  spec = BanditJob("lucb");
  spec.clear_perturbations();
  spec.add_perturbations_per_round(20);
  spec.add_perturbations_per_round(100);
  EXPECT_EQ(ErrorOf(spec).rfind("perturbations_per_round: must be absent with bandit.schedule lucb", 0), 0u)
      << ErrorOf(spec);
  spec = BanditJob("thompson");
  spec.mutable_convergence()->set_enabled(true);
  EXPECT_EQ(ErrorOf(spec).rfind("convergence.enabled: cannot be combined", 0), 0u) << ErrorOf(spec);
}

TEST(BanditConvert, ResultRoundTripsThroughTheStreamingWriter) {
  v1::JobSpec spec = BanditJob("thompson");
  spec.set_trace(true);
  spec.mutable_confirmation()->set_perturbations(40);
  Result<ResolvedJob> job = ResolveJob(spec);
  ASSERT_TRUE(job.ok()) << job.status().message();
  Result<LocalPlanOutput> out = PlanLocal(job->model, job->schedule, {1, nullptr, {}});
  ASSERT_TRUE(out.ok()) << out.status().message();
  const v1::PlanResult result = MakePlanResult(*job, out->summary, 0.5, "local");
  ASSERT_TRUE(result.has_bandit());
  EXPECT_EQ(result.bandit().schedule(), "thompson");
  EXPECT_EQ(result.bandit().steps(), result.rounds());
  EXPECT_EQ(result.bandit().steps_trace_size(), static_cast<int>(result.rounds()));
  EXPECT_EQ(result.trace_size(), static_cast<int>(result.rounds()));
  std::uint64_t trials = 0;
  for (const v1::CandidateResult& c : result.candidates()) {
    trials += c.trials();
    EXPECT_LE(c.bandit_lower(), c.q());
    EXPECT_GE(c.bandit_upper(), c.q());
  }
  EXPECT_EQ(trials, result.evaluations());
  EXPECT_EQ(result.bandit().steps_trace(result.bandit().steps_trace_size() - 1).evaluations(),
            result.evaluations());
  Result<v1::PlanResult> parsed = ParseResultJson(ResultToJson(result), "bandit.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(result, *parsed));
}

}  // namespace
}  // namespace tolgrasp
