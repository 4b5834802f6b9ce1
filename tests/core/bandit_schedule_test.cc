// Bandit schedules (core/bandit_schedule.h) driven through AdaptivePlan, on simulated
// candidates whose outcome on perturbation k is a fixed Bernoulli draw of (candidate, k): the
// same index always gives the same answer, as EvaluateShard does on a real job.
#include "core/bandit_schedule.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/adaptive_plan.h"
#include "core/planner.h"
#include "core/candidates.h"
#include "core/quality.h"

namespace tolgrasp {
namespace {

using ::testing::HasSubstr;

std::uint64_t Hash(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Candidate a succeeds on perturbation k with probability q[a], a pure function of
// (world, a, k).
struct World {
  std::vector<double> q;
  std::uint64_t world = 1;
  bool Success(std::uint32_t a, std::uint64_t k) const {
    const double u = static_cast<double>(Hash(Hash(Hash(world) ^ a) ^ k) >> 11) * 0x1.0p-53;
    return u < q[a];
  }
};

ScheduleOptions Bandit(ScheduleKind kind, std::uint64_t n, std::uint64_t seed = 1) {
  ScheduleOptions s;
  s.perturbations_per_round = {n};
  s.tie_seed = seed;
  s.bandit.kind = kind;
  return s;
}

struct Driven {
  PlanSummary summary;
  std::vector<WorkUnit> units;
  // Per candidate, every selection index it was evaluated on (with multiplicity).
  std::map<std::uint32_t, std::multiset<std::uint64_t>> evaluated;
};

// Drives the plan; `short_by(unit number, range size)` perturbations of each unit are left
// unevaluated (first-k), the rest are the range's first ones.
template <typename ShortBy>
Driven Drive(const World& world, const ScheduleOptions& schedule, ShortBy short_by) {
  Driven run;
  AdaptivePlan plan(world.q.size(), schedule);
  while (!plan.done()) {
    const WorkUnit unit = plan.Next();
    run.units.push_back(unit);
    const std::uint64_t size = unit.range.size();
    const std::uint64_t missing = std::min<std::uint64_t>(short_by(run.units.size() - 1, size), size);
    ShardCounts counts;
    counts.successes.assign(unit.active.size(), 0);
    counts.evaluated = size - missing;
    for (std::uint64_t k = unit.range.begin; k < unit.range.begin + counts.evaluated; ++k) {
      for (std::size_t i = 0; i < unit.active.size(); ++i) {
        counts.successes[i] += world.Success(unit.active[i], k) ? 1u : 0u;
        if (!unit.confirmation) run.evaluated[unit.active[i]].insert(k);
      }
    }
    plan.Complete(counts);
  }
  run.summary = plan.Summarize();
  return run;
}

Driven Drive(const World& world, const ScheduleOptions& schedule) {
  return Drive(world, schedule, [](std::size_t, std::uint64_t) { return std::uint64_t{0}; });
}

TEST(BanditScheduleTest, KlBoundsAreHandCheckable) {
  const double beta = 3.0;
  // 0 of 10: lower 0, upper solves 10 * -log(1 - q) = beta.
  KlInterval zero = KlConfidenceInterval(0, 10, beta);
  EXPECT_EQ(zero.lower, 0.0);
  EXPECT_NEAR(zero.upper, 1 - std::exp(-0.3), 1e-12);
  EXPECT_GE(zero.upper, 1 - std::exp(-0.3));  // the outer end: never narrower
  // 10 of 10: upper 1, lower solves 10 * -log(q) = beta.
  KlInterval all = KlConfidenceInterval(10, 10, beta);
  EXPECT_EQ(all.upper, 1.0);
  EXPECT_NEAR(all.lower, std::exp(-0.3), 1e-12);
  EXPECT_LE(all.lower, std::exp(-0.3));
  // 5 of 10: symmetric about 1/2, and t * kl(1/2, bound) = beta at both ends.
  KlInterval half = KlConfidenceInterval(5, 10, beta);
  EXPECT_NEAR(half.lower + half.upper, 1.0, 1e-12);
  const double q = half.upper;
  EXPECT_NEAR(10 * (0.5 * std::log(0.5 / q) + 0.5 * std::log(0.5 / (1 - q))), beta, 1e-9);
  // No trials: [0, 1].
  KlInterval none = KlConfidenceInterval(0, 0, beta);
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_EQ(none.upper, 1.0);
}

TEST(BanditScheduleTest, BetaDrawsHaveTheBetaMeanAndArePure) {
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) sum += BetaDraw(3, 7, Hash(static_cast<std::uint64_t>(i)));
  EXPECT_NEAR(sum / n, 0.3, 0.005);  // sd of the mean: 0.138 / sqrt(20000) = 0.001
  EXPECT_EQ(BetaDraw(5, 2, 42), BetaDraw(5, 2, 42));
  EXPECT_NE(BetaDraw(5, 2, 42), BetaDraw(5, 2, 43));
}

TEST(BanditScheduleTest, ValidationNamesTheField) {
  ScheduleOptions s = Bandit(ScheduleKind::kLucb, 100);
  s.bandit.delta = 0;
  EXPECT_EQ(ValidateSchedule(s).message(), "bandit.delta: must be in (0, 1), got 0");
  s = Bandit(ScheduleKind::kThompson, 100);
  s.bandit.batch = 0;
  EXPECT_EQ(ValidateSchedule(s).message(), "bandit.batch: must be >= 1 candidate, got 0");
  s = Bandit(ScheduleKind::kThompson, 100);
  s.bandit.epsilon = 1;
  EXPECT_THAT(ValidateSchedule(s).message(), HasSubstr("bandit.epsilon: must be in [0, 1)"));
  s = Bandit(ScheduleKind::kThompson, 100);
  s.perturbations_per_round = {10, 90};
  EXPECT_THAT(ValidateSchedule(s).message(),
              HasSubstr("perturbations_per_round: the bandit schedule thompson takes one entry"));
  s = Bandit(ScheduleKind::kLucb, 100);
  s.convergence.enabled = true;
  EXPECT_THAT(ValidateSchedule(s).message(), HasSubstr("convergence.enabled: cannot be combined"));
  // The confirmation may follow any bandit selection: the worker must accept [N, N + C).
  s = Bandit(ScheduleKind::kLucb, 100);
  s.confirmation.perturbations = 30;
  EXPECT_EQ(PerturbationIndexEnd(s), 130u);
}

// Two arms, Q = 0.1 (index 0) and 0.9 (index 1): LUCB with epsilon 0 must stop on its rule
// long before N and pick arm 1, with L_1 >= U_0 at the stop.
TEST(BanditScheduleTest, LucbStopsOnTwoVeryDifferentArmsAndPicksTheBetter) {
  World world{{0.1, 0.9}};
  ScheduleOptions s = Bandit(ScheduleKind::kLucb, 10000);
  s.bandit.epsilon = 0;
  s.confirmation.perturbations = 200;
  const Driven run = Drive(world, s);
  const PlanSummary& sum = run.summary;
  EXPECT_TRUE(sum.stopped_confident);
  EXPECT_EQ(sum.best, 1u);
  EXPECT_EQ(sum.rank[1], 1u);
  EXPECT_GE(sum.bandit_lower[1], sum.bandit_upper[0]);
  EXPECT_EQ(sum.leader_lower, sum.bandit_lower[1]);
  EXPECT_EQ(sum.challenger_upper, sum.bandit_upper[0]);
  // Hand check of the scale: beta = log(2 * 2 * j (j + 1) / 0.05) is ~10 for j ~ 5 pulls, and
  // t kl(0.1, 0.5) + ... separates the arms in well under 100 trials each.
  EXPECT_LT(sum.evaluations, 200u);
  EXPECT_GT(sum.evaluations, 10u);
  // The confirmation unit came last, on the fresh indices [N, N + C), g* among its candidates.
  const WorkUnit& last = run.units.back();
  EXPECT_TRUE(last.confirmation);
  EXPECT_EQ(last.range.begin, 10000u);
  EXPECT_EQ(last.range.end, 10200u);
  EXPECT_TRUE(sum.confirmed);
  EXPECT_EQ(sum.confirmation.front().candidate, 1u);
  EXPECT_EQ(sum.q_star, sum.confirmation.front().q);
  EXPECT_NEAR(sum.q_star, 0.9, 0.07);
  EXPECT_EQ(sum.q_star_selection, sum.q[1]);
}

// The stated confidence: over 300 independent worlds with arms 0.5 and 0.6 (epsilon 0,
// delta 0.1), LUCB stops on its rule and names the worse arm at most delta of the time.
// (The union bound makes the real error rate far lower; a wrong bound would show here.)
TEST(BanditScheduleTest, LucbErrorRateIsWithinDelta) {
  int wrong = 0, stopped = 0;
  for (std::uint64_t w = 1; w <= 300; ++w) {
    World world{{0.6, 0.5}, w};
    ScheduleOptions s = Bandit(ScheduleKind::kLucb, 100000, w);
    s.bandit.epsilon = 0;
    s.bandit.delta = 0.1;
    s.bandit.block = 50;
    s.confirmation.perturbations = 0;
    const PlanSummary sum = Drive(world, s).summary;
    stopped += sum.stopped_confident ? 1 : 0;
    wrong += sum.best != 0 ? 1 : 0;
  }
  EXPECT_EQ(stopped, 300);
  EXPECT_LE(wrong, 30);
}

TEST(BanditScheduleTest, UnitsArePrefixBlocksAndNoIndexIsEvaluatedTwice) {
  World world{{}};
  for (int a = 0; a < 40; ++a) world.q.push_back(0.02 * a + (a % 7 == 0 ? 0.1 : 0));
  for (ScheduleKind kind : {ScheduleKind::kThompson, ScheduleKind::kLucb, ScheduleKind::kTopTwo}) {
    ScheduleOptions s = Bandit(kind, 300, 9);
    s.bandit.batch = 5;
    s.bandit.block = 7;
    s.bandit.initial = 3;
    s.bandit.max_evaluations = 3000;
    s.confirmation.perturbations = 50;
    const Driven run = Drive(world, s);
    const PlanSummary& sum = run.summary;
    // Step 0 is the warm-up of every candidate on [0, 3).
    ASSERT_FALSE(run.units.empty());
    EXPECT_EQ(run.units[0].round, 0u);
    EXPECT_EQ(run.units[0].range.begin, 0u);
    EXPECT_EQ(run.units[0].range.end, 3u);
    EXPECT_EQ(run.units[0].active.size(), 40u);
    std::uint64_t trials = 0;
    for (std::uint32_t a = 0; a < 40; ++a) {
      const auto& indices = run.evaluated.at(a);
      EXPECT_EQ(std::set<std::uint64_t>(indices.begin(), indices.end()).size(), indices.size())
          << "candidate " << a << " saw an index twice";
      // A prefix [0, trials): the same data a full run has on its first trials perturbations.
      EXPECT_EQ(indices.size(), sum.tallies[a].trials);
      if (!indices.empty()) {
        EXPECT_EQ(*indices.rbegin() + 1, sum.tallies[a].trials);
      }
      EXPECT_LE(sum.tallies[a].trials, 300u);
      EXPECT_EQ(sum.tallies[a].eliminated_round, -1);
      trials += sum.tallies[a].trials;
    }
    EXPECT_EQ(trials, sum.evaluations);
    // The budget stops it; the last step may overshoot by at most batch * block.
    EXPECT_GE(sum.evaluations, 3000u);
    EXPECT_LE(sum.evaluations, 3000u + 5 * 7);
    EXPECT_FALSE(sum.stopped_confident);
    // Units of one step share a cursor each; blocks after the warm-up are [3 + 7 j, ...).
    for (const WorkUnit& u : run.units) {
      if (u.confirmation || u.round == 0) continue;
      EXPECT_EQ((u.range.begin - 3) % 7, 0u);
      EXPECT_EQ(u.range.size(), std::min<std::uint64_t>(7, 300 - u.range.begin));
      EXPECT_TRUE(std::is_sorted(u.active.begin(), u.active.end()));
    }
    EXPECT_TRUE(run.units.back().confirmation);
    std::uint64_t most = 0;
    for (const CandidateTally& t : sum.tallies) most = std::max(most, t.trials);
    EXPECT_EQ(sum.perturbations_evaluated, most);
    // g* is rank 1 and has the largest anytime lower bound.
    EXPECT_EQ(sum.rank[sum.best], 1u);
    for (std::uint32_t a = 0; a < 40; ++a) EXPECT_LE(sum.bandit_lower[a], sum.bandit_lower[sum.best]);
  }
}

TEST(BanditScheduleTest, ThompsonIsDeterministicForASeedAndPullsTheBetterArmMore) {
  World world{{0.3, 0.8, 0.5, 0.75}};
  ScheduleOptions s = Bandit(ScheduleKind::kThompson, 2000, 5);
  s.bandit.batch = 1;
  s.bandit.max_evaluations = 1500;
  const Driven a = Drive(world, s), b = Drive(world, s);
  ASSERT_EQ(a.units.size(), b.units.size());
  for (std::size_t i = 0; i < a.units.size(); ++i) {
    EXPECT_EQ(a.units[i].range.begin, b.units[i].range.begin);
    EXPECT_EQ(a.units[i].range.end, b.units[i].range.end);
    EXPECT_EQ(a.units[i].active, b.units[i].active);
  }
  EXPECT_EQ(a.summary.rank, b.summary.rank);
  // Another seed draws differently.
  s.tie_seed = 6;
  const Driven c = Drive(world, s);
  bool differs = c.units.size() != a.units.size();
  for (std::size_t i = 0; !differs && i < a.units.size(); ++i) {
    differs = a.units[i].active != c.units[i].active;
  }
  EXPECT_TRUE(differs);
  // Thompson concentrates on the two good arms (0.8 and 0.75), the 0.3 arm stays small.
  EXPECT_GT(a.summary.tallies[1].trials + a.summary.tallies[3].trials, 1000u);
  EXPECT_LT(a.summary.tallies[0].trials, 150u);
}

// First-k: a unit completed on fewer perturbations than its range consumes the whole range
// (the next unit of that candidate starts after it) and adds only what was evaluated.
TEST(BanditScheduleTest, PartialFirstKCompletionsConsumeTheRange) {
  World world{{0.2, 0.7, 0.6}};
  ScheduleOptions s = Bandit(ScheduleKind::kLucb, 200, 3);
  s.bandit.batch = 2;
  s.bandit.block = 10;
  s.bandit.initial = 4;
  s.bandit.epsilon = 0.2;
  s.confirmation.perturbations = 20;
  // Every third unit (the warm-up first) is short by 3; the confirmation (the only unit of
  // 20) by all of it (degenerate first-k).
  const Driven run = Drive(world, s, [](std::size_t unit, std::uint64_t size) -> std::uint64_t {
    return size == 20 ? 20 : unit % 3 == 0 ? 3 : 0;
  });
  const PlanSummary& sum = run.summary;
  std::map<std::uint32_t, std::uint64_t> next_begin;
  for (std::size_t i = 0; i < run.units.size(); ++i) {
    const WorkUnit& u = run.units[i];
    if (u.confirmation) continue;
    for (std::uint32_t a : u.active) {
      EXPECT_EQ(u.range.begin, next_begin[a]) << "unit " << i << " candidate " << a;
      next_begin[a] = u.range.end;
    }
  }
  std::uint64_t trials = 0;
  for (std::uint32_t a = 0; a < 3; ++a) {
    EXPECT_EQ(run.evaluated.at(a).size(), sum.tallies[a].trials);
    EXPECT_LT(sum.tallies[a].trials, next_begin[a]);  // some of its ranges were cut short
    trials += sum.tallies[a].trials;
  }
  EXPECT_EQ(trials, sum.evaluations);
  EXPECT_TRUE(run.units.back().confirmation);
  EXPECT_FALSE(sum.confirmed);  // 0 of 20 confirmation perturbations came back
  EXPECT_EQ(sum.q_star, sum.q_star_selection);
}

// Settled candidates (U_a - epsilon <= L_g: not more than epsilon better than g, with the
// bounds holding) are never pulled again; only the ones in doubt run on towards N.
TEST(BanditScheduleTest, ClearlyWorseCandidatesStopBeingPulled) {
  World world{{0.95, 0.94, 0.1, 0.0, 0.05}};
  for (ScheduleKind kind : {ScheduleKind::kThompson, ScheduleKind::kLucb, ScheduleKind::kTopTwo}) {
    ScheduleOptions s = Bandit(kind, 3000, 2);
    s.bandit.epsilon = 0.005;
    s.bandit.batch = 2;
    s.confirmation.perturbations = 0;
    const Driven run = Drive(world, s);
    const PlanSummary& sum = run.summary;
    EXPECT_FALSE(sum.stopped_confident);  // 0.95 vs 0.94 within 0.005: not in 3000 trials
    EXPECT_EQ(sum.tallies[0].trials, 3000u);
    EXPECT_EQ(sum.tallies[1].trials, 3000u);
    for (std::uint32_t a = 2; a < 5; ++a) {
      EXPECT_LT(sum.tallies[a].trials, 100u) << a;
      EXPECT_LE(sum.bandit_upper[a] - 0.005, sum.leader_lower) << a;
    }
  }
}

TEST(BanditScheduleTest, RunsToNWhenNothingStopsIt) {
  // Equal arms and epsilon 0: the rule cannot hold, so every candidate ends at N.
  World world{{0.5, 0.5, 0.5}};
  ScheduleOptions s = Bandit(ScheduleKind::kLucb, 60);
  s.bandit.epsilon = 0;
  s.confirmation.perturbations = 0;
  const Driven run = Drive(world, s);
  EXPECT_FALSE(run.summary.stopped_confident);
  for (const CandidateTally& t : run.summary.tallies) EXPECT_EQ(t.trials, 60u);
  EXPECT_EQ(run.summary.evaluations, 180u);
  EXPECT_FALSE(run.units.back().confirmation);
}

TEST(BanditScheduleTest, OneCandidateStopsAfterTheWarmup) {
  World world{{0.5}};
  ScheduleOptions s = Bandit(ScheduleKind::kThompson, 100);
  s.confirmation.perturbations = 10;
  const Driven run = Drive(world, s);
  ASSERT_EQ(run.units.size(), 2u);
  EXPECT_TRUE(run.summary.stopped_confident);
  EXPECT_EQ(run.summary.evaluations, 2u);
  EXPECT_TRUE(run.summary.confirmed);
}

// The local planner on a real job: the same summary on 1 and 3 threads, for both schedules.
TEST(BanditScheduleTest, LocalPlanIsThreadIndependent) {
  Result<Part> part = MakePart(
      "bracket", {{0, 0}, {10, 0}, {10, 6}, {8.5, 6}, {8.5, 1.5}, {1.5, 1.5}, {1.5, 5}, {3, 5},
                  {3, 6.2}, {0, 6.2}},
      Vec2(4.6, 2.4));
  ASSERT_TRUE(part.ok());
  JobModel job{std::move(part).value(), {}, {}, {}, 0x5eedULL};
  job.tolerance = ToleranceModel::Isotropic(job.part.outline.size(), 0.35, 0.6);
  job.gripper.width = DefaultGripperWidth(job.part.outline.Diameter());
  job.gripper.mu = 0.7;
  CandidateParams params;
  params.density = 1;
  params.angles = EvenAngles(3, 0.2);
  Result<std::vector<Grasp>> candidates = GenerateCandidates(job.part, params);
  ASSERT_TRUE(candidates.ok());
  job.candidates = std::move(candidates).value();
  for (ScheduleKind kind : {ScheduleKind::kThompson, ScheduleKind::kLucb, ScheduleKind::kTopTwo}) {
    ScheduleOptions s = Bandit(kind, 400, 11);
    if (kind == ScheduleKind::kTopTwo) s.bandit.bound = BanditBound::kFullRun;
    s.confirmation.perturbations = 50;
    s.bandit.epsilon = 0.1;
    s.bandit.max_evaluations = 4000;
    Result<LocalPlanOutput> one = PlanLocal(job, s, {1, nullptr, {}});
    Result<LocalPlanOutput> three = PlanLocal(job, s, {3, nullptr, {}});
    ASSERT_TRUE(one.ok() && three.ok());
    const PlanSummary &x = one->summary, &y = three->summary;
    EXPECT_GT(x.rounds, 1u);
    EXPECT_LT(x.eta_hat, 1.0);
    EXPECT_EQ(x.rank, y.rank);
    EXPECT_EQ(x.best, y.best);
    EXPECT_EQ(x.evaluations, y.evaluations);
    EXPECT_EQ(x.q_star, y.q_star);
    EXPECT_EQ(x.pulls, y.pulls);
    EXPECT_EQ(x.bandit_lower, y.bandit_lower);
    for (std::size_t i = 0; i < x.tallies.size(); ++i) {
      EXPECT_EQ(x.tallies[i].successes, y.tallies[i].successes);
      EXPECT_EQ(x.tallies[i].trials, y.tallies[i].trials);
    }
  }
}

// Hypergeometric tails, population 4 with 2 marked, 2 drawn: P(X = 0, 1, 2) = 1/6, 4/6, 1/6.
TEST(BanditScheduleTest, HypergeometricTailsAreHandCheckable) {
  HypergeometricTails at0 = HypergeometricTail(0, 4, 2, 2);
  EXPECT_NEAR(at0.at_most, 1.0 / 6, 1e-15);
  EXPECT_NEAR(at0.at_least, 1.0, 1e-15);
  HypergeometricTails at1 = HypergeometricTail(1, 4, 2, 2);
  EXPECT_NEAR(at1.at_most, 5.0 / 6, 1e-15);
  EXPECT_NEAR(at1.at_least, 5.0 / 6, 1e-15);
  HypergeometricTails at2 = HypergeometricTail(2, 4, 2, 2);
  EXPECT_NEAR(at2.at_most, 1.0, 1e-15);
  EXPECT_NEAR(at2.at_least, 1.0 / 6, 1e-15);
  // Outside the support (at least 1 marked among 3 of 4 when 2 are marked).
  EXPECT_EQ(HypergeometricTail(0, 4, 2, 3).at_most, 0.0);
  EXPECT_EQ(HypergeometricTail(0, 4, 2, 3).at_least, 1.0);
  EXPECT_EQ(HypergeometricTail(3, 4, 2, 3).at_least, 0.0);
}

// Fast recurrence vs the direct sum of lgamma-based pmf terms on random (x, N, K, t).
TEST(BanditScheduleTest, HypergeometricTailsMatchTheDirectSum) {
  auto log_choose = [](double n, double k) {
    return std::lgamma(n + 1) - std::lgamma(k + 1) - std::lgamma(n - k + 1);
  };
  for (std::uint64_t i = 0; i < 300; ++i) {
    const std::uint64_t n = 1 + Hash(i) % 600, k = Hash(i + 1000) % (n + 1),
                        t = Hash(i + 2000) % (n + 1);
    const std::uint64_t lo = t + k > n ? t + k - n : 0, hi = std::min(t, k);
    const std::uint64_t x = lo + Hash(i + 3000) % (hi - lo + 1);
    double at_most = 0, at_least = 0;
    for (std::uint64_t y = lo; y <= hi; ++y) {
      const double p = std::exp(log_choose(static_cast<double>(k), static_cast<double>(y)) +
                                log_choose(static_cast<double>(n - k), static_cast<double>(t - y)) -
                                log_choose(static_cast<double>(n), static_cast<double>(t)));
      if (y <= x) at_most += p;
      if (y >= x) at_least += p;
    }
    const HypergeometricTails fast = HypergeometricTail(x, n, k, t);
    EXPECT_NEAR(fast.at_most, at_most, 1e-9 + 1e-9 * at_most) << n << " " << k << " " << t << " " << x;
    EXPECT_NEAR(fast.at_least, at_least, 1e-9 + 1e-9 * at_least) << n << " " << k << " " << t << " " << x;
  }
}

// N = 10, 5 of 5 tried succeeded, alpha / 2 = 0.025: P(X >= 5 | S) = C(S, 5) / 252 is
// 1/252 = 0.0040 (S = 5), 6/252 = 0.0238 (6), 21/252 = 0.083 (7), so S_lo = 7; S_hi = 10.
// All 10 tried: the point S = s.
TEST(BanditScheduleTest, FullRunCountIntervalIsHandCheckable) {
  CountInterval all = FullRunCountInterval(5, 5, 10, 0.025);
  EXPECT_EQ(all.lower, 7u);
  EXPECT_EQ(all.upper, 10u);
  CountInterval none = FullRunCountInterval(0, 5, 10, 0.025);  // the mirror image
  EXPECT_EQ(none.lower, 0u);
  EXPECT_EQ(none.upper, 3u);
  CountInterval done = FullRunCountInterval(4, 10, 10, 1e-9);
  EXPECT_EQ(done.lower, 4u);
  EXPECT_EQ(done.upper, 4u);
  CountInterval untried = FullRunCountInterval(0, 0, 10, 0.025);
  EXPECT_EQ(untried.lower, 0u);
  EXPECT_EQ(untried.upper, 10u);
}

// Coverage: over 4,000 full runs of 200 Bernoulli(0.3) trials, the interval from the first 50
// at alpha / 2 = 0.05 misses the full run's count at most ~10% of the time (5% a side).
TEST(BanditScheduleTest, FullRunCountIntervalCoversTheFullRun) {
  int low = 0, high = 0;
  for (std::uint64_t r = 0; r < 4000; ++r) {
    std::uint64_t prefix = 0, total = 0;
    for (std::uint64_t k = 0; k < 200; ++k) {
      const bool hit = static_cast<double>(Hash(Hash(r) ^ k) >> 11) * 0x1.0p-53 < 0.3;
      total += hit ? 1 : 0;
      if (k < 50) prefix += hit ? 1 : 0;
    }
    const CountInterval c = FullRunCountInterval(prefix, 50, 200, 0.05);
    low += total < c.lower ? 1 : 0;
    high += total > c.upper ? 1 : 0;
  }
  EXPECT_LE(low, 250);  // 5% of 4,000 = 200, sd ~14
  EXPECT_LE(high, 250);
  EXPECT_GT(low + high, 0);  // not vacuous: the interval is not the whole range
}

// The stopping rule on two arms with known counts, hand-checked: N = 10, warm-up 5 (step 0),
// K = 2 and delta 0.2 give alpha / 2 = delta / (2 K j (j + 1)) = 0.025 after one pull. Arm 0
// has 5 of 5, arm 1 has 0 of 5. Full-run bounds: S_0 in [7, 10], S_1 in [0, 3], so
// U_1 = 0.3 <= L_0 = 0.7 and it stops. Population (KL) bounds with 5 trials each: L_0 =
// exp(-log(2 / 0.05) / 5) = 0.478 < U_1 = 0.522, so it does not.
TEST(BanditScheduleTest, StoppingRuleOnTwoArmsWithKnownCounts) {
  BanditOptions o;
  o.kind = ScheduleKind::kLucb;
  o.initial = 5;
  o.delta = 0.2;
  o.epsilon = 0;
  ShardCounts counts;
  counts.evaluated = 5;
  counts.successes = {5, 0};
  o.bound = BanditBound::kFullRun;
  BanditSelection full(2, 10, o, 1);
  full.Complete(counts);
  EXPECT_TRUE(full.done());
  EXPECT_TRUE(full.stopped_confident());
  EXPECT_EQ(full.Leader(), 0u);
  EXPECT_DOUBLE_EQ(full.leader_lower(), 0.7);
  EXPECT_DOUBLE_EQ(full.challenger_upper(), 0.3);
  o.bound = BanditBound::kPopulation;
  BanditSelection population(2, 10, o, 1);
  population.Complete(counts);
  EXPECT_FALSE(population.done());
  EXPECT_NEAR(population.leader_lower(), std::exp(-std::log(40.0) / 5), 1e-9);
  EXPECT_NEAR(population.challenger_upper(), 1 - std::exp(-std::log(40.0) / 5), 1e-9);
}

// The heuristic exploration rate, hand-checked on full-run bounds (N = 10, 5 trials each, arm
// 0 with 5 successes, arm 1 with 1, delta 0.1). Union: alpha / 2 = 0.1 / (2 * 2 * 1 * 2) =
// 0.0125; heuristic: alpha / 2 = 0.1 / (1 + log 5) = 0.0383. P(X >= 5 | S) = C(S, 5) / 252 is
// 6/252 = 0.024 at S = 6 and 21/252 = 0.083 at S = 7; P(X <= 1 | S) = (C(10 - S, 5) + S C(10 -
// S, 4)) / 252 is 26/252 = 0.103 at S = 5 and 6/252 = 0.024 at S = 6. So union: L_0 = 0.6,
// U_1 = 0.6; heuristic: L_0 = 0.7, U_1 = 0.5 (the 0.024 tails fall between the two levels).
TEST(BanditScheduleTest, HeuristicExplorationNarrowsTheBoundsByHand) {
  ShardCounts counts;
  counts.evaluated = 5;
  counts.successes = {5, 1};
  BanditOptions o;
  o.kind = ScheduleKind::kLucb;
  o.initial = 5;
  o.delta = 0.1;
  o.epsilon = 0;
  o.bound = BanditBound::kFullRun;
  BanditSelection union_rate(2, 10, o, 1);
  union_rate.Complete(counts);
  EXPECT_DOUBLE_EQ(union_rate.leader_lower(), 0.6);
  EXPECT_DOUBLE_EQ(union_rate.challenger_upper(), 0.6);
  o.exploration = BanditExploration::kHeuristic;
  BanditSelection heuristic(2, 10, o, 1);
  heuristic.Complete(counts);
  EXPECT_DOUBLE_EQ(heuristic.leader_lower(), 0.7);
  EXPECT_DOUBLE_EQ(heuristic.challenger_upper(), 0.5);
  EXPECT_TRUE(heuristic.stopped_confident());
  EXPECT_STREQ(BanditExplorationName(BanditExploration::kHeuristic), "heuristic");
  EXPECT_STREQ(BanditExplorationName(BanditExploration::kUnion), "union");
}

// The relative tolerance, hand-checked: delta 0.02 gives alpha / 2 = 0.0025. Arm 0 has 5 of 5:
// P(X >= 5 | S = 5) = 1/252 = 0.0040 > 0.0025, so S_0 >= 5 only (L_0 = 0.5). Arm 1 has 1 of
// 5: P(X <= 1 | S = 6) = 6/252 = 0.024 > 0.0025, so U_1 = 0.6. With epsilon 0 it goes on
// (0.6 > 0.5); with epsilon_relative 0.2 it stops ((1 - 0.2) 0.6 = 0.48 <= 0.5); with 0.1 it
// goes on (0.54 > 0.5).
TEST(BanditScheduleTest, RelativeEpsilonStopsWhenTheChallengerIsWithinItsFraction) {
  ShardCounts counts;
  counts.evaluated = 5;
  counts.successes = {5, 1};
  for (double relative : {0.0, 0.1, 0.2}) {
    SCOPED_TRACE(relative);
    BanditOptions o;
    o.kind = ScheduleKind::kTopTwo;
    o.initial = 5;
    o.delta = 0.02;
    o.epsilon = 0;
    o.epsilon_relative = relative;
    o.bound = BanditBound::kFullRun;
    BanditSelection b(2, 10, o, 3);
    b.Complete(counts);
    EXPECT_DOUBLE_EQ(b.leader_lower(), 0.5);
    EXPECT_DOUBLE_EQ(b.challenger_upper(), 0.6);
    EXPECT_EQ(b.done(), relative == 0.2);
    if (!b.done()) {  // the next step pulls [5, 15) clipped to N = 10
      EXPECT_EQ(b.Next().begin, 5u);
      EXPECT_EQ(b.Next().end, 10u);
    }
  }
  BanditOptions bad;
  bad.kind = ScheduleKind::kTopTwo;
  bad.epsilon_relative = -0.5;
  EXPECT_EQ(ValidateBandit(bad).message(), "bandit.epsilon_relative: must be in [0, 1), got -0.5");
}

// Full-run bounds are exact at N: a candidate run to N has L = U = its full-run Q, so two
// arms 0.62 and 0.60 (relative gap 3.3%) are told apart by the relative 3% rule, and the
// chosen one's full-run Q is within 3% of the best full-run Q, for every seed.
TEST(BanditScheduleTest, FullRunRelativeRuleMeetsItsCriterionOnAFullRun) {
  World world{{0.62, 0.6, 0.3, 0.55, 0.61}};
  const std::uint64_t n = 400;
  for (ScheduleKind kind : {ScheduleKind::kLucb, ScheduleKind::kTopTwo, ScheduleKind::kThompson}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(std::string(ScheduleKindName(kind)) + " seed " + std::to_string(seed));
      world.world = seed;
      ScheduleOptions s = Bandit(kind, n, seed);
      s.bandit.bound = BanditBound::kFullRun;
      s.bandit.epsilon = 0;
      s.bandit.epsilon_relative = 0.03;
      s.bandit.delta = 0.05;
      s.confirmation.perturbations = 0;
      const PlanSummary sum = Drive(world, s).summary;
      std::vector<double> full(world.q.size(), 0);
      for (std::uint32_t a = 0; a < world.q.size(); ++a) {
        for (std::uint64_t k = 0; k < n; ++k) full[a] += world.Success(a, k) ? 1 : 0;
        full[a] /= static_cast<double>(n);
        if (sum.tallies[a].trials == n) {  // exact at N
          EXPECT_EQ(sum.bandit_lower[a], full[a]);
          EXPECT_EQ(sum.bandit_upper[a], full[a]);
        }
        EXPECT_LE(sum.bandit_lower[a], full[a]);
        EXPECT_GE(sum.bandit_upper[a], full[a]);
      }
      const double best = *std::max_element(full.begin(), full.end());
      EXPECT_GE(full[sum.best], 0.97 * best);
      EXPECT_LT(sum.evaluations, n * world.q.size());
    }
  }
}

TEST(BanditScheduleTest, TopTwoIsDeterministicForASeedAndSplitsBetweenLeaderAndChallenger) {
  World world{{0.3, 0.8, 0.5, 0.75}};
  ScheduleOptions s = Bandit(ScheduleKind::kTopTwo, 2000, 5);
  s.bandit.batch = 1;
  s.bandit.max_evaluations = 1500;
  const Driven a = Drive(world, s), b = Drive(world, s);
  ASSERT_EQ(a.units.size(), b.units.size());
  for (std::size_t i = 0; i < a.units.size(); ++i) {
    EXPECT_EQ(a.units[i].range.begin, b.units[i].range.begin);
    EXPECT_EQ(a.units[i].active, b.units[i].active);
  }
  s.tie_seed = 6;
  const Driven c = Drive(world, s);
  bool differs = c.units.size() != a.units.size();
  for (std::size_t i = 0; !differs && i < a.units.size(); ++i) {
    differs = a.units[i].active != c.units[i].active;
  }
  EXPECT_TRUE(differs);
  // Half the pulls go to a challenger: the runner-up (0.75) gets a large share, not a sliver.
  EXPECT_GT(a.summary.tallies[3].trials, 300u);
  EXPECT_GT(a.summary.tallies[1].trials, 300u);
  EXPECT_LT(a.summary.tallies[0].trials, 200u);
}

}  // namespace
}  // namespace tolgrasp
