#include "core/adaptive_plan.h"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/quality.h"

namespace tolgrasp {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

ScheduleOptions Schedule(std::vector<std::uint64_t> rounds, double keep = 0.1,
                         std::uint64_t tie_seed = 1) {
  ScheduleOptions s;
  s.perturbations_per_round = std::move(rounds);
  s.keep_fraction = keep;
  s.tie_seed = tie_seed;
  return s;
}

ShardCounts Counts(std::vector<std::uint64_t> successes, std::uint64_t evaluated,
                   std::uint64_t rejected = 0) {
  ShardCounts c;
  c.successes = std::move(successes);
  c.evaluated = evaluated;
  c.rejected = rejected;
  return c;
}

// Survivors after one cut on `successes` (out of 4 trials) with the given tie seed.
std::vector<std::uint32_t> SurvivorsAfterCut(const std::vector<std::uint64_t>& successes,
                                             double keep, std::uint64_t tie_seed) {
  AdaptivePlan plan(successes.size(), Schedule({4, 6}, keep, tie_seed));
  plan.Complete(Counts(successes, 4));
  return plan.Next().active;
}

TEST(AdaptivePlanTest, ValidationNamesTheField) {
  EXPECT_THAT(ValidateSchedule(Schedule({})).message(), HasSubstr("perturbations_per_round:"));
  EXPECT_EQ(ValidateSchedule(Schedule({5, 0})).message(),
            "perturbations_per_round[1]: must be > 0, got 0");
  EXPECT_EQ(ValidateSchedule(Schedule({5}, 0.0)).message(),
            "keep_fraction: must be in (0, 1], got 0");
  EXPECT_EQ(ValidateSchedule(Schedule({5}, 1.5)).message(),
            "keep_fraction: must be in (0, 1], got 1.5");
  ScheduleOptions s = Schedule({5});
  s.confidence = 1;
  EXPECT_THAT(ValidateSchedule(s).message(), HasSubstr("confidence: must be in (0, 1)"));
  s = Schedule({5});
  s.convergence.enabled = true;
  s.convergence.window = 0;
  EXPECT_EQ(ValidateSchedule(s).message(), "convergence.window: must be >= 1, got 0");
  s.convergence.window = 10;
  s.convergence.check_every = 0;
  EXPECT_THAT(ValidateSchedule(s).message(), HasSubstr("convergence.check_every"));
  s.convergence.check_every = 5;
  s.convergence.tolerance = -1;
  EXPECT_THAT(ValidateSchedule(s).message(), HasSubstr("convergence.tolerance"));
  EXPECT_THAT(ValidateSchedule(Schedule({1ULL << 62, 1})).message(), HasSubstr("overflows"));
  EXPECT_THROW(AdaptivePlan(0, Schedule({5})), std::invalid_argument);
  EXPECT_THROW(AdaptivePlan(3, Schedule({0})), std::invalid_argument);
}

TEST(AdaptivePlanTest, NonAdaptiveSingleRound) {
  AdaptivePlan plan(3, Schedule({10}));
  ASSERT_FALSE(plan.done());
  const WorkUnit unit = plan.Next();
  EXPECT_EQ(unit.round, 0u);
  EXPECT_EQ(unit.range.begin, 0u);
  EXPECT_EQ(unit.range.end, 10u);
  EXPECT_THAT(unit.active, ElementsAre(0, 1, 2));
  plan.Complete(Counts({7, 10, 3}, 10, 2));
  ASSERT_TRUE(plan.done());
  EXPECT_THROW(plan.Next(), std::logic_error);
  const PlanSummary s = plan.Summarize();
  EXPECT_THAT(s.q, ElementsAre(0.7, 1.0, 0.3));
  EXPECT_THAT(s.rank, ElementsAre(2, 1, 3));
  EXPECT_EQ(s.best, 1u);
  EXPECT_EQ(s.q_star, 1.0);
  EXPECT_DOUBLE_EQ(s.q_star_lower, ClopperPearsonLower(10, 10, 0.95));
  EXPECT_DOUBLE_EQ(s.q_lower[0], ClopperPearsonLower(7, 10, 0.95));
  EXPECT_EQ(s.evaluations, 30u);
  EXPECT_EQ(s.perturbations_evaluated, 10u);
  EXPECT_EQ(s.perturbations_rejected, 2u);
  EXPECT_EQ(s.eta_hat, 1.0);
  EXPECT_EQ(s.rounds, 1u);
  EXPECT_FALSE(s.converged_early);
  for (const CandidateTally& t : s.tallies) EXPECT_EQ(t.eliminated_round, -1);
}

TEST(AdaptivePlanTest, EliminationKeepsTheTopAndCountsEvaluations) {
  // 10 candidates, keep 0.3 -> 3 survive round 0. Distinct top three: no tie at the cut.
  AdaptivePlan plan(10, Schedule({4, 6}, 0.3));
  plan.Complete(Counts({1, 4, 0, 3, 2, 2, 0, 1, 3, 2}, 4));
  ASSERT_FALSE(plan.done());
  // Candidates 1 (4/4), 3 and 8 (3/4) are the top three.
  const WorkUnit unit = plan.Next();
  EXPECT_EQ(unit.round, 1u);
  EXPECT_EQ(unit.range.begin, 4u);
  EXPECT_EQ(unit.range.end, 10u);
  EXPECT_THAT(unit.active, ElementsAre(1, 3, 8));
  EXPECT_EQ(plan.active_count(), 3u);
  plan.Complete(Counts({3, 6, 5}, 6));
  ASSERT_TRUE(plan.done());
  const PlanSummary s = plan.Summarize();
  // eta = 4 * 10 + 6 * 3 = 58; eta_hat = 58 / (N * |G_1|) = 58 / 100.
  EXPECT_EQ(s.evaluations, 58u);
  EXPECT_DOUBLE_EQ(s.eta_hat, 0.58);
  // Survivors by Q over 10 trials: 3 (3 + 6), 8 (3 + 5), 1 (4 + 3).
  EXPECT_EQ(s.tallies[3].successes, 9u);
  EXPECT_EQ(s.tallies[8].successes, 8u);
  EXPECT_EQ(s.tallies[1].successes, 7u);
  EXPECT_EQ(s.best, 3u);
  EXPECT_EQ(s.rank[3], 1u);
  EXPECT_EQ(s.rank[8], 2u);
  EXPECT_EQ(s.rank[1], 3u);
  // Eliminated after round 0, ranked after every survivor by their round-0 Q, then index.
  EXPECT_EQ(s.tallies[0].eliminated_round, 0);
  EXPECT_EQ(s.tallies[0].trials, 4u);
  EXPECT_EQ(s.rank[4], 4u);  // 2/4, lowest index among 4, 5, 9
  EXPECT_EQ(s.rank[5], 5u);
  EXPECT_EQ(s.rank[9], 6u);
  EXPECT_EQ(s.rank[0], 7u);
  EXPECT_EQ(s.rank[7], 8u);
  EXPECT_EQ(s.rank[2], 9u);
  EXPECT_EQ(s.rank[6], 10u);
  EXPECT_EQ(s.rounds, 2u);
}

TEST(AdaptivePlanTest, LaterEliminatedRankAboveEarlierEliminated) {
  AdaptivePlan plan(4, Schedule({2, 2, 2}, 0.5));
  plan.Complete(Counts({2, 2, 0, 1}, 2));  // keep 2: 0 and 1
  EXPECT_THAT(plan.Next().active, ElementsAre(0, 1));
  plan.Complete(Counts({0, 2}, 2));  // keep 1: candidate 1
  EXPECT_THAT(plan.Next().active, ElementsAre(1));
  plan.Complete(Counts({1}, 2));
  const PlanSummary s = plan.Summarize();
  // 1 survives; 0 eliminated in round 1 (Q 2/4) ranks above 3 and 2 eliminated in round 0,
  // even though candidate 3's Q (1/2) is as high as candidate 0's.
  EXPECT_THAT(s.rank, ElementsAre(2, 1, 4, 3));
  EXPECT_EQ(s.tallies[0].eliminated_round, 1);
  EXPECT_EQ(s.tallies[2].eliminated_round, 0);
  EXPECT_EQ(s.evaluations, 2u * 4 + 2u * 2 + 2u * 1);
}

TEST(AdaptivePlanTest, TiesAtTheCutAreBrokenBySeededDraw) {
  // Candidates 0, 1, 3, 8 tie at 4/4; keep 3 of 10.
  const std::vector<std::uint64_t> successes = {4, 4, 3, 4, 2, 1, 0, 3, 4, 2};
  const std::vector<std::uint32_t> tied = {0, 1, 3, 8};
  std::set<std::vector<std::uint32_t>> outcomes;
  std::set<std::uint32_t> ever_dropped;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const std::vector<std::uint32_t> kept = SurvivorsAfterCut(successes, 0.3, seed);
    ASSERT_EQ(kept.size(), 3u);
    for (std::uint32_t i : kept) EXPECT_TRUE(std::find(tied.begin(), tied.end(), i) != tied.end());
    // Deterministic for a seed.
    EXPECT_EQ(SurvivorsAfterCut(successes, 0.3, seed), kept);
    // Independent of the counts of candidates that are not tied.
    std::vector<std::uint64_t> changed = successes;
    changed[5] = 0;
    changed[2] = 1;
    EXPECT_EQ(SurvivorsAfterCut(changed, 0.3, seed), kept);
    outcomes.insert(kept);
    for (std::uint32_t i : tied) {
      if (std::find(kept.begin(), kept.end(), i) == kept.end()) ever_dropped.insert(i);
    }
  }
  // The draw is a real permutation: over 40 seeds every tied candidate is dropped sometimes.
  EXPECT_EQ(ever_dropped.size(), 4u);
  EXPECT_EQ(outcomes.size(), 4u);
}

TEST(AdaptivePlanTest, TieBreakIsPinnedForKnownSeeds) {
  // Golden values: a result reproduced from its seed must not change when the code does.
  // TieKey = SplitMix64(SplitMix64(SplitMix64(tie_seed) ^ round) ^ index), smallest kept.
  const std::vector<std::uint64_t> successes = {4, 4, 3, 4, 2, 1, 0, 3, 4, 2};
  EXPECT_THAT(SurvivorsAfterCut(successes, 0.3, 1), ElementsAre(0, 1, 8));
  EXPECT_THAT(SurvivorsAfterCut(successes, 0.3, 2), ElementsAre(0, 1, 3));
}

TEST(AdaptivePlanTest, TieAtALowerLevelKeepsEveryoneAbove) {
  // Q: 5, 5 above; 4, 4, 4 tied at the cut; keep 3 -> 0, 1 and one of 2, 3, 4.
  const std::vector<std::uint64_t> successes = {4, 4, 3, 3, 3, 0};
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const std::vector<std::uint32_t> kept = SurvivorsAfterCut(successes, 0.5, seed);
    ASSERT_EQ(kept.size(), 3u);
    EXPECT_EQ(kept[0], 0u);
    EXPECT_EQ(kept[1], 1u);
    EXPECT_TRUE(kept[2] >= 2 && kept[2] <= 4);
  }
}

TEST(AdaptivePlanTest, KeepCountRoundsProductsThatAreIntegers) {
  // 0.1 * 30 is 3.0000000000000004 in doubles: must keep 3, not 4.
  std::vector<std::uint64_t> successes(30);
  for (std::size_t i = 0; i < 30; ++i) successes[i] = i % 5;
  EXPECT_EQ(SurvivorsAfterCut(successes, 0.1, 1).size(), 3u);
  EXPECT_EQ(SurvivorsAfterCut(successes, 0.11, 1).size(), 4u);  // ceil(3.3)
  EXPECT_EQ(SurvivorsAfterCut(successes, 0.001, 1).size(), 1u);  // at least one
  EXPECT_EQ(SurvivorsAfterCut(successes, 1.0, 1).size(), 30u);
}

TEST(AdaptivePlanTest, FirstKCountsMayCoverFewerPerturbations) {
  AdaptivePlan plan(2, Schedule({10}));
  plan.Complete(Counts({3, 6}, 7));  // only 7 of the 10 indices came back
  ASSERT_TRUE(plan.done());
  const PlanSummary s = plan.Summarize();
  EXPECT_EQ(s.tallies[0].trials, 7u);
  EXPECT_DOUBLE_EQ(s.q[1], 6.0 / 7.0);
  EXPECT_EQ(s.evaluations, 14u);
  EXPECT_DOUBLE_EQ(s.eta_hat, 14.0 / 20.0);
  EXPECT_EQ(plan.perturbations_done(), 10u);
}

TEST(AdaptivePlanTest, CompleteChecksItsPreconditions) {
  AdaptivePlan plan(2, Schedule({10}));
  EXPECT_THROW(plan.Complete(Counts({1}, 10)), std::invalid_argument);
  EXPECT_THROW(plan.Complete(Counts({1, 1}, 11)), std::invalid_argument);
  EXPECT_THROW(plan.Complete(Counts({1, 11}, 10)), std::invalid_argument);
  EXPECT_THROW(plan.Complete(Counts({1, 1}, 10, 11)), std::invalid_argument);
  plan.Complete(Counts({1, 1}, 10));
  EXPECT_THROW(plan.Complete(Counts({1, 1}, 10)), std::logic_error);
}

TEST(AdaptivePlanTest, ConvergenceBlocksAreFixedIndicesClippedToRounds) {
  ScheduleOptions s = Schedule({15, 20}, 1.0);
  s.convergence.enabled = true;
  s.convergence.check_every = 10;
  s.convergence.window = 1000;  // never converges here
  s.convergence.tolerance = 0.01;
  AdaptivePlan plan(2, s);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> units;
  while (!plan.done()) {
    const WorkUnit u = plan.Next();
    units.emplace_back(u.range.begin, u.range.end);
    plan.Complete(Counts({0, u.range.size()}, u.range.size()));
  }
  EXPECT_THAT(units, ElementsAre(std::pair<std::uint64_t, std::uint64_t>{0, 10},
                                 std::pair<std::uint64_t, std::uint64_t>{10, 15},
                                 std::pair<std::uint64_t, std::uint64_t>{15, 20},
                                 std::pair<std::uint64_t, std::uint64_t>{20, 30},
                                 std::pair<std::uint64_t, std::uint64_t>{30, 35}));
  EXPECT_FALSE(plan.Summarize().converged_early);
}

TEST(AdaptivePlanTest, ConvergenceStopsOnceQStarSettles) {
  ScheduleOptions s = Schedule({100}, 1.0);
  s.convergence.enabled = true;
  s.convergence.check_every = 10;
  s.convergence.window = 20;
  s.convergence.tolerance = 0.01;
  AdaptivePlan plan(3, s);
  // Candidate 2 always succeeds: Q* = 1 from the first block. At 20 evaluated there is no
  // record at <= 0 (none with at least one perturbation), at 30 the record at 10 matches.
  int blocks = 0;
  while (!plan.done()) {
    const std::uint64_t n = plan.Next().range.size();
    plan.Complete(Counts({0, n / 2, n}, n));
    ++blocks;
  }
  EXPECT_EQ(blocks, 3);
  const PlanSummary summary = plan.Summarize();
  EXPECT_TRUE(summary.converged_early);
  EXPECT_EQ(summary.perturbations_evaluated, 30u);
  EXPECT_EQ(summary.rounds, 1u);
  EXPECT_DOUBLE_EQ(summary.eta_hat, 90.0 / 300.0);
}

TEST(AdaptivePlanTest, ConvergenceWaitsWhileQStarMoves) {
  ScheduleOptions s = Schedule({200}, 1.0);
  s.convergence.enabled = true;
  s.convergence.check_every = 10;
  s.convergence.window = 30;
  s.convergence.tolerance = 0.05;
  AdaptivePlan plan(1, s);
  // Successes per block of 10: Q* goes 1, 0.5, 0.33, 0.25, 0.2, 0.2, ... (all later blocks 2).
  const std::uint64_t per_block[] = {10, 0, 0, 0, 0, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2};
  std::size_t b = 0;
  while (!plan.done()) {
    const std::uint64_t n = plan.Next().range.size();
    plan.Complete(Counts({per_block[b++]}, n));
  }
  // Q* after block m (0-based) is the running mean; the plan must stop after the first block m
  // with |Q*(m) - Q*(m - 3)| < 0.05 (window 30 = 3 blocks back), computed here directly.
  std::vector<double> q;
  std::uint64_t succ = 0;
  for (std::size_t i = 0; i < 20; ++i) {
    succ += per_block[i];
    q.push_back(static_cast<double>(succ) / static_cast<double>(10 * (i + 1)));
  }
  std::size_t expected_blocks = 0;
  for (std::size_t m = 3; m < 20; ++m) {
    if (std::abs(q[m] - q[m - 3]) < 0.05) {
      expected_blocks = m + 1;
      break;
    }
  }
  EXPECT_EQ(b, expected_blocks);
  EXPECT_TRUE(plan.Summarize().converged_early);
}

TEST(AdaptivePlanTest, SummaryBeforeAnyWork) {
  AdaptivePlan plan(3, Schedule({5, 5}, 0.5));
  const PlanSummary s = plan.Summarize();
  EXPECT_EQ(s.evaluations, 0u);
  EXPECT_EQ(s.eta_hat, 0.0);
  EXPECT_EQ(s.best, 0u);
  EXPECT_THAT(s.rank, ElementsAre(1, 2, 3));
  EXPECT_EQ(s.rounds, 0u);
}

// ---------------------------------------------------------------- confirmation (held out)

ScheduleOptions Confirmed(std::vector<std::uint64_t> rounds, double keep, std::uint64_t c,
                          std::uint32_t top) {
  ScheduleOptions s = Schedule(std::move(rounds), keep);
  s.confirmation.perturbations = c;
  s.confirmation.top = top;
  return s;
}

TEST(AdaptivePlanTest, ConfirmationValidationNamesTheField) {
  ScheduleOptions s = Confirmed({5, 5}, 0.5, 10, 0);
  EXPECT_EQ(ValidateSchedule(s).message(), "confirmation.top: must be >= 1, got 0");
  s = Confirmed({5, 5}, 0.5, 0, 0);  // disabled: top is not looked at
  EXPECT_TRUE(ValidateSchedule(s).ok());
  s = Confirmed({1ULL << 61, 1ULL << 61}, 0.5, 1ULL << 61, 1);
  EXPECT_THAT(ValidateSchedule(s).message(), HasSubstr("confirmation.perturbations"));
  s = Schedule({5});
  s.trace = true;
  s.convergence.check_every = 0;  // trace cuts blocks of check_every even without convergence
  EXPECT_EQ(ValidateSchedule(s).message(), "convergence.check_every: must be >= 1, got 0");
  EXPECT_EQ(PerturbationIndexEnd(Confirmed({4, 6}, 0.5, 25, 1)), 35u);
  EXPECT_EQ(PerturbationIndexEnd(Confirmed({10}, 0.5, 25, 1)), 10u);  // never confirmed
  s = Confirmed({10}, 0.5, 25, 1);
  s.convergence.enabled = true;
  EXPECT_EQ(PerturbationIndexEnd(s), 35u);  // may stop early
}

TEST(AdaptivePlanTest, AdaptivePlanEndsWithAHeldOutUnitOnFreshIndices) {
  // 6 candidates, keep 0.5: 3 survive round 0; top 4 by rank are confirmed on [10, 30).
  AdaptivePlan plan(6, Confirmed({4, 6}, 0.5, 20, 4));
  plan.Complete(Counts({4, 1, 3, 0, 2, 3}, 4));  // survivors 0, 2, 5
  ASSERT_THAT(plan.Next().active, ElementsAre(0, 2, 5));
  plan.Complete(Counts({5, 2, 6}, 6));  // 0: 9/10, 2: 5/10, 5: 9/10
  ASSERT_TRUE(plan.selection_done());
  ASSERT_FALSE(plan.done());
  const WorkUnit unit = plan.Next();
  EXPECT_TRUE(unit.confirmation);
  EXPECT_EQ(unit.round, 2u);
  // Disjoint from everything the selection used: [N, N + C) with N = 10.
  EXPECT_EQ(unit.range.begin, 10u);
  EXPECT_EQ(unit.range.end, 30u);
  EXPECT_EQ(unit.range.begin, plan.perturbations_total());
  // Ranks: 0 (9/10, index first), 5 (9/10), 2 (5/10), then eliminated 4 (2/4) -> top 4.
  EXPECT_THAT(unit.active, ElementsAre(0, 2, 4, 5));
  const PlanSummary before = plan.Summarize();
  plan.Complete(Counts({15, 20, 12, 18}, 20, 1));
  ASSERT_TRUE(plan.done());
  const PlanSummary s = plan.Summarize();
  // g* is the selection's; its Q* is the held-out estimate, the selection's is kept apart.
  EXPECT_EQ(s.best, 0u);
  EXPECT_EQ(s.best, before.best);
  EXPECT_EQ(s.q_star_selection, 0.9);
  EXPECT_DOUBLE_EQ(s.q_star_selection_lower, ClopperPearsonLower(9, 10, 0.95));
  EXPECT_TRUE(s.confirmed);
  EXPECT_EQ(s.q_star, 0.75);
  EXPECT_DOUBLE_EQ(s.q_star_lower, ClopperPearsonLower(15, 20, 0.95));
  // Not re-picked: candidate 2 confirms higher (20/20) but g* stays 0, and no rank moves.
  EXPECT_EQ(s.rank, before.rank);
  EXPECT_EQ(s.q, before.q);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(s.tallies[i].trials, before.tallies[i].trials);
  ASSERT_EQ(s.confirmation.size(), 4u);  // rank order: 0, 5, 2, 4
  EXPECT_EQ(s.confirmation[0].candidate, 0u);
  EXPECT_EQ(s.confirmation[1].candidate, 5u);
  EXPECT_EQ(s.confirmation[1].successes, 18u);
  EXPECT_EQ(s.confirmation[2].candidate, 2u);
  EXPECT_EQ(s.confirmation[2].q, 1.0);
  EXPECT_EQ(s.confirmation[3].candidate, 4u);
  EXPECT_EQ(s.confirmation[3].trials, 20u);
  EXPECT_EQ(s.confirmation_range.begin, 10u);
  EXPECT_EQ(s.confirmation_range.end, 30u);
  EXPECT_EQ(s.confirmation_perturbations_evaluated, 20u);
  EXPECT_EQ(s.confirmation_perturbations_rejected, 1u);
  EXPECT_EQ(s.confirmation_evaluations, 80u);
  // The selection's own accounting does not include the held-out unit.
  EXPECT_EQ(s.evaluations, 6u * 4u + 3u * 6u);
  EXPECT_EQ(s.perturbations_evaluated, 10u);
  EXPECT_EQ(s.rounds, 2u);
}

TEST(AdaptivePlanTest, NonAdaptiveFullRunGetsNoConfirmation) {
  AdaptivePlan plan(3, Confirmed({10}, 0.5, 20, 2));
  plan.Complete(Counts({7, 10, 3}, 10));
  EXPECT_TRUE(plan.done());
  const PlanSummary s = plan.Summarize();
  EXPECT_FALSE(s.confirmed);
  EXPECT_TRUE(s.confirmation.empty());
  EXPECT_EQ(s.confirmation_range.size(), 0u);
  EXPECT_EQ(s.q_star, 1.0);
  EXPECT_EQ(s.q_star, s.q_star_selection);
  EXPECT_EQ(s.q_star_lower, s.q_star_selection_lower);
}

TEST(AdaptivePlanTest, EarlyStoppedPlanIsConfirmed) {
  ScheduleOptions s = Confirmed({100}, 0.5, 30, 1);
  s.convergence.enabled = true;
  s.convergence.check_every = 10;
  s.convergence.window = 20;
  s.convergence.tolerance = 0.01;
  AdaptivePlan plan(2, s);
  for (int b = 0; b < 3; ++b) plan.Complete(Counts({10, 5}, 10));  // Q* 1.0 all along
  ASSERT_TRUE(plan.selection_done());
  ASSERT_FALSE(plan.done());
  const WorkUnit unit = plan.Next();
  EXPECT_TRUE(unit.confirmation);
  // Fresh: beyond N = 100, not just beyond the 30 the early stop used.
  EXPECT_EQ(unit.range.begin, 100u);
  EXPECT_EQ(unit.range.end, 130u);
  EXPECT_THAT(unit.active, ElementsAre(0));
  plan.Complete(Counts({27}, 30));
  const PlanSummary summary = plan.Summarize();
  EXPECT_TRUE(summary.converged_early);
  EXPECT_EQ(summary.q_star_selection, 1.0);
  EXPECT_EQ(summary.q_star, 0.9);
}

TEST(AdaptivePlanTest, FirstKConfirmationMayCoverFewerPerturbations) {
  {
    AdaptivePlan plan(2, Confirmed({4, 4}, 0.5, 20, 2));
    plan.Complete(Counts({4, 1}, 4));
    plan.Complete(Counts({3}, 4));
    plan.Complete(Counts({5, 2}, 7));  // first-k: 7 of the unit's 20 indices
    const PlanSummary s = plan.Summarize();
    EXPECT_TRUE(s.confirmed);
    EXPECT_EQ(s.confirmation_perturbations_evaluated, 7u);
    EXPECT_EQ(s.confirmation[0].trials, 7u);
    EXPECT_EQ(s.q_star, 5.0 / 7.0);
  }
  {
    // Nothing came back: nothing is confirmed, Q* stays the selection's.
    AdaptivePlan plan(2, Confirmed({4, 4}, 0.5, 20, 2));
    plan.Complete(Counts({4, 1}, 4));
    plan.Complete(Counts({3}, 4));
    plan.Complete(Counts({0, 0}, 0));
    EXPECT_TRUE(plan.done());
    const PlanSummary s = plan.Summarize();
    EXPECT_FALSE(s.confirmed);
    EXPECT_EQ(s.q_star, s.q_star_selection);
    EXPECT_EQ(s.q_star, 7.0 / 8.0);
  }
  AdaptivePlan plan(2, Confirmed({4, 4}, 0.5, 20, 2));
  plan.Complete(Counts({4, 1}, 4));
  plan.Complete(Counts({3}, 4));
  EXPECT_THROW(plan.Complete(Counts({5}, 7)), std::invalid_argument);  // 2 are confirmed
  EXPECT_THROW(plan.Complete(Counts({5, 2}, 21)), std::invalid_argument);
}

// ---------------------------------------------------------------- trace (Fig. 10)

TEST(AdaptivePlanTest, TraceRecordsQStarAndBestAfterEveryBlock) {
  ScheduleOptions s = Schedule({25});
  s.trace = true;
  s.convergence.check_every = 10;
  AdaptivePlan plan(3, s);
  std::vector<IndexRange> ranges;
  const std::vector<std::vector<std::uint64_t>> blocks = {{6, 8, 8}, {9, 9, 10}, {4, 5, 3}};
  for (const auto& b : blocks) {
    const WorkUnit unit = plan.Next();
    ranges.push_back(unit.range);
    plan.Complete(Counts(b, unit.range.size()));
  }
  ASSERT_TRUE(plan.done());
  ASSERT_EQ(ranges.size(), 3u);  // blocks of 10 clipped to the round: [0,10) [10,20) [20,25)
  EXPECT_EQ(ranges[2].begin, 20u);
  EXPECT_EQ(ranges[2].end, 25u);
  const PlanSummary sum = plan.Summarize();
  ASSERT_EQ(sum.trace.size(), 3u);
  // After block 1: 1 and 2 tie at 8/10, the smaller index is g*.
  EXPECT_EQ(sum.trace[0].perturbations, 10u);
  EXPECT_EQ(sum.trace[0].best, 1u);
  EXPECT_EQ(sum.trace[0].q_star, 0.8);
  EXPECT_DOUBLE_EQ(sum.trace[0].q_star_lower, ClopperPearsonLower(8, 10, 0.95));
  // After block 2: 2 leads with 18/20.
  EXPECT_EQ(sum.trace[1].best, 2u);
  EXPECT_EQ(sum.trace[1].q_star, 0.9);
  // After block 3: 1 (22/25) beats 2 (21/25); the last point is the summary's g* and Q*.
  EXPECT_EQ(sum.trace[2].perturbations, 25u);
  EXPECT_EQ(sum.trace[2].best, 1u);
  EXPECT_EQ(sum.trace[2].best, sum.best);
  EXPECT_EQ(sum.trace[2].q_star, sum.q_star);
  EXPECT_EQ(sum.trace[2].q_star_lower, sum.q_star_lower);
  EXPECT_EQ(sum.trace[2].active, 3u);
  EXPECT_EQ(sum.trace_settled_at, 25u);  // g* changed at the last block
}

TEST(AdaptivePlanTest, TraceFollowsTheCutAndSettles) {
  ScheduleOptions s = Schedule({10, 20}, 0.5);
  s.trace = true;
  s.convergence.check_every = 10;
  AdaptivePlan plan(4, s);
  plan.Complete(Counts({9, 2, 7, 1}, 10));  // g* 0; cut keeps 0 and 2
  plan.Complete(Counts({9, 10}, 10));       // 0: 18/20, 2: 17/20
  plan.Complete(Counts({8, 10}, 10));       // 0: 26/30, 2: 27/30
  const PlanSummary sum = plan.Summarize();
  ASSERT_EQ(sum.trace.size(), 3u);
  EXPECT_EQ(sum.trace[0].active, 2u);  // recorded after the cut
  EXPECT_EQ(sum.trace[0].best, 0u);
  EXPECT_EQ(sum.trace[1].best, 0u);
  EXPECT_EQ(sum.trace[2].best, 2u);
  EXPECT_EQ(sum.trace_settled_at, 30u);
  EXPECT_EQ(sum.best, 2u);
  // Without a trace the same counts give the same plan (blocks only cut the rounds).
  AdaptivePlan plain(4, Schedule({10, 20}, 0.5));
  plain.Complete(Counts({9, 2, 7, 1}, 10));
  plain.Complete(Counts({17, 20}, 20));
  EXPECT_EQ(plain.Summarize().rank, sum.rank);
  EXPECT_TRUE(plain.Summarize().trace.empty());
  EXPECT_EQ(plain.Summarize().trace_settled_at, 0u);
}

TEST(AdaptivePlanTest, ConvergingOnTheLastBlockIsNotAnEarlyStop) {
  // N = 50, window 40, blocks of 10, Q* constant: the first block with a record 40 back is the
  // last one (at 50, against 10). The plan ran to N, so it did not stop early and, being
  // non-adaptive, gets no confirmation unit.
  ScheduleOptions s = Schedule({50});
  s.convergence.enabled = true;
  s.convergence.window = 40;
  s.convergence.tolerance = 0.9;
  s.convergence.check_every = 10;
  s.confirmation.perturbations = 100;
  s.confirmation.top = 2;
  AdaptivePlan plan(3, s);
  int units = 0;
  while (!plan.done()) {
    const WorkUnit unit = plan.Next();
    ASSERT_FALSE(unit.confirmation);
    plan.Complete(Counts({unit.range.size(), 0, 1}, unit.range.size()));
    ASSERT_LE(++units, 5);
  }
  EXPECT_EQ(units, 5);
  const PlanSummary summary = plan.Summarize();
  EXPECT_FALSE(summary.converged_early);
  EXPECT_FALSE(summary.confirmed);
  EXPECT_EQ(summary.perturbations_evaluated, 50u);
}

}  // namespace
}  // namespace tolgrasp
