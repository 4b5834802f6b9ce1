#include "core/shard.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/candidates.h"
#include "core/grasp_evaluator.h"
#include "core/perturbation.h"

namespace tolgrasp {
namespace {

using ::testing::HasSubstr;

// An L-bracket (non-convex) with a tolerance that makes some perturbations invalid.
JobModel LBracketJob(double sigma, std::uint64_t seed = 11) {
  Result<Part> part =
      MakePart("l", {{0, 0}, {6, 0}, {6, 1.5}, {1.5, 1.5}, {1.5, 5}, {0, 5}}, std::nullopt);
  EXPECT_TRUE(part.ok());
  JobModel job{std::move(part).value(), {}, {}, {}, seed};
  job.tolerance = ToleranceModel::Isotropic(job.part.outline.size(), sigma, 2 * sigma);
  job.gripper.width = DefaultGripperWidth(job.part.outline.Diameter());
  job.gripper.mu = 0.7;
  CandidateParams params;
  params.density = 1.5;
  params.angles = EvenAngles(5, 15 * std::numbers::pi / 180);
  Result<std::vector<Grasp>> candidates = GenerateCandidates(job.part, params);
  EXPECT_TRUE(candidates.ok());
  job.candidates = std::move(candidates).value();
  return job;
}

std::vector<std::uint32_t> All(const JobModel& job) {
  std::vector<std::uint32_t> active(job.candidates.size());
  for (std::uint32_t i = 0; i < active.size(); ++i) active[i] = i;
  return active;
}

TEST(ShardTest, CountsMatchTheReferenceEvaluatorPerPerturbation) {
  const JobModel job = LBracketJob(0.05);
  const std::vector<std::uint32_t> active = All(job);
  Result<ShardCounts> counts = EvaluateShard(job, {100, 140}, active, 1);
  ASSERT_TRUE(counts.ok()) << counts.status().message();
  EXPECT_EQ(counts->evaluated, 40u);
  // The obvious per-grasp loop with the brute-force f_gamma: invalid samples fail everything.
  const PerturbationSampler sampler(job.part, job.tolerance, job.seed);
  std::vector<std::uint64_t> expected(active.size(), 0);
  std::uint64_t rejected = 0;
  PerturbedPart part;
  for (std::uint64_t k = 100; k < 140; ++k) {
    if (sampler.Sample(k, &part) != PerturbationStatus::kValid) {
      ++rejected;
      continue;
    }
    for (std::size_t g = 0; g < active.size(); ++g) {
      expected[g] += GraspSucceedsReference(part, job.candidates[active[g]], job.gripper);
    }
  }
  EXPECT_EQ(counts->successes, expected);
  EXPECT_EQ(counts->rejected, rejected);
  std::uint64_t total = 0;
  for (std::uint64_t s : expected) total += s;
  EXPECT_GT(total, 0u);  // the case is not vacuous
}

// Configuration 3 (d_C 0.09, rho 20, |Phi| 15) on a 120-vertex silhouette, both models:
// EvaluateShard (boundary boxes for f_C and the push) gives the brute-force reference's counts
// candidate by candidate.
TEST(ShardTest, Config3OnASilhouetteMatchesTheReference) {
  std::vector<Vec2> outline;
  for (int i = 0; i < 120; ++i) {
    const double t = 2 * std::numbers::pi * i / 120;
    const double r = 50 * (1 + 0.12 * std::cos(3 * t + 0.4) + 0.06 * std::cos(5 * t + 1.3) +
                           0.004 * ((i * 37) % 11 - 5));
    outline.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  Result<Part> part = MakePart("silhouette", outline, std::nullopt);
  ASSERT_TRUE(part.ok()) << part.status().message();
  for (const MechanicsModel model : {MechanicsModel::kDefault, MechanicsModel::kPaper}) {
    JobModel job{*part, {}, {}, {}, 5};
    const double sigma = 0.004 * job.part.outline.MaxRadius();
    job.tolerance = ToleranceModel::Isotropic(outline.size(), sigma, sigma);
    job.gripper = Gripper{DefaultGripperWidth(job.part.outline.Diameter()), 0.7, model};
    CandidateParams params;
    params.filter_fraction = 0.09;
    params.density = 20;
    params.angles = EvenAngles(15, 15 * std::numbers::pi / 180);
    params.reachable_width = job.gripper.width;
    job.candidates = GenerateCandidates(job.part, params).value();
    const std::vector<std::uint32_t> active = All(job);
    Result<ShardCounts> counts = EvaluateShard(job, {0, 6}, active, 2);
    ASSERT_TRUE(counts.ok()) << counts.status().message();
    const PerturbationSampler sampler(job.part, job.tolerance, job.seed);
    std::vector<std::uint64_t> expected(active.size(), 0);
    PerturbedPart perturbed;
    for (std::uint64_t k = 0; k < 6; ++k) {
      if (sampler.Sample(k, &perturbed) != PerturbationStatus::kValid) continue;
      for (std::size_t g = 0; g < active.size(); ++g) {
        expected[g] += GraspSucceedsReference(perturbed, job.candidates[g], job.gripper);
      }
    }
    EXPECT_EQ(counts->successes, expected);
    std::uint64_t total = 0;
    for (std::uint64_t x : expected) total += x;
    EXPECT_GT(total, 0u);
    EXPECT_GT(job.candidates.size(), 1000u);
  }
}

TEST(ShardTest, ThreadsAndSplitsGiveIdenticalCounts) {
  const JobModel job = LBracketJob(0.08);
  std::vector<std::uint32_t> active;
  for (std::uint32_t i = 0; i < job.candidates.size(); i += 3) active.push_back(i);
  Result<ShardCounts> one = EvaluateShard(job, {0, 60}, active, 1);
  ASSERT_TRUE(one.ok());
  for (int threads : {2, 3, 8, 100}) {
    Result<ShardCounts> many = EvaluateShard(job, {0, 60}, active, threads);
    ASSERT_TRUE(many.ok());
    EXPECT_EQ(many->successes, one->successes) << threads;
    EXPECT_EQ(many->evaluated, one->evaluated);
    EXPECT_EQ(many->rejected, one->rejected);
  }
  ShardCounts sum;
  for (IndexRange r : {IndexRange{37, 60}, IndexRange{0, 1}, IndexRange{1, 37}}) {
    Result<ShardCounts> part = EvaluateShard(job, r, active, 2);
    ASSERT_TRUE(part.ok());
    sum.Add(*part);
  }
  EXPECT_EQ(sum.successes, one->successes);
  EXPECT_EQ(sum.evaluated, 60u);
  EXPECT_EQ(sum.rejected, one->rejected);
}

TEST(ShardTest, LargeToleranceRejectsSomePerturbationsAsFailures) {
  const JobModel job = LBracketJob(0.6);
  const std::vector<std::uint32_t> active = All(job);
  Result<ShardCounts> counts = EvaluateShard(job, {0, 50}, active, 2);
  ASSERT_TRUE(counts.ok());
  EXPECT_GT(counts->rejected, 0u);
  for (std::uint64_t s : counts->successes) EXPECT_LE(s, counts->evaluated - counts->rejected);
}

TEST(ShardTest, ZeroToleranceGivesAllOrNothing) {
  const JobModel job = LBracketJob(0.0);
  Result<ShardCounts> counts = EvaluateShard(job, {0, 7}, All(job), 2);
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->rejected, 0u);
  for (std::uint64_t s : counts->successes) EXPECT_TRUE(s == 0 || s == 7);
}

TEST(ShardTest, EmptyRangeAndEmptyActiveSet) {
  const JobModel job = LBracketJob(0.05);
  Result<ShardCounts> empty = EvaluateShard(job, {5, 5}, All(job), 4);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->evaluated, 0u);
  EXPECT_EQ(empty->successes.size(), job.candidates.size());
  Result<ShardCounts> none = EvaluateShard(job, {0, 3}, {}, 1);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->evaluated, 3u);
}

TEST(ShardTest, BadArgumentsAreNamed) {
  JobModel job = LBracketJob(0.05);
  const std::vector<std::uint32_t> bad = {0, static_cast<std::uint32_t>(job.candidates.size())};
  EXPECT_THAT(EvaluateShard(job, {0, 3}, bad, 1).status().message(),
              HasSubstr("active[1]: candidate"));
  EXPECT_THAT(EvaluateShard(job, {4, 3}, {}, 1).status().message(),
              HasSubstr("range: begin 4 is after end 3"));
  EXPECT_THAT(EvaluateShard(job, {0, 3}, {}, 0).status().message(), HasSubstr("threads"));
  job.gripper.width = -1;
  EXPECT_THAT(EvaluateShard(job, {0, 3}, {}, 1).status().message(), HasSubstr("gripper.width"));
  job = LBracketJob(0.05);
  job.tolerance.vertex_covariance.pop_back();
  EXPECT_THAT(EvaluateShard(job, {0, 3}, {}, 1).status().message(),
              HasSubstr("tolerance.vertex_covariance"));
}

TEST(ShardTest, CancellationAndProgress) {
  const JobModel job = LBracketJob(0.05);
  const std::vector<std::uint32_t> active = All(job);
  std::atomic<bool> cancel{true};
  Result<ShardCounts> cancelled = EvaluateShard(job, {0, 50}, active, 2, &cancel);
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(cancelled.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_EQ(cancelled.status().message(), "cancelled");

  // Cancel from the progress callback part-way: stops early, still reports cancelled.
  cancel = false;
  std::vector<std::uint64_t> seen;
  Result<ShardCounts> stopped = EvaluateShard(job, {0, 400}, active, 2, &cancel,
                                              [&](std::uint64_t done) {
                                                seen.push_back(done);
                                                if (done >= 20) cancel = true;
                                              });
  EXPECT_FALSE(stopped.ok());
  ASSERT_FALSE(seen.empty());
  EXPECT_LT(seen.back(), 400u);

  // Progress is serialised, increasing, and ends at the range size.
  cancel = false;
  seen.clear();
  Result<ShardCounts> full = EvaluateShard(job, {10, 43}, active, 3, &cancel,
                                           [&](std::uint64_t done) { seen.push_back(done); });
  ASSERT_TRUE(full.ok());
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 33u);
}

TEST(ShardTest, AddRequiresTheSameActiveList) {
  ShardCounts a;
  a.successes = {1, 2};
  a.evaluated = 3;
  ShardCounts b;
  b.successes = {1};
  b.evaluated = 1;
  EXPECT_THROW(a.Add(b), std::invalid_argument);
}

}  // namespace
}  // namespace tolgrasp
