// coordinator/admission.h by hand: the work units CheckShardCounts walks are AdaptivePlan's
// (rounds, blocks at global multiples of check_every clipped to the round, the confirmation),
// each cut as the request asks, and both limits are exact (at the limit: accepted; one over:
// refused naming the flag). CheckMessageSize's bound is exact at its edge too.
#include <gtest/gtest.h>

#include "coordinator/admission.h"

namespace tolgrasp::coordinator {
namespace {

// Rounds [0, 100) and [100, 350), blocks of 40, confirmation [350, 400). The units:
//   [0,40) [40,80) [80,100) | [100,120) [120,160) [160,200) [200,240) [240,280) [280,320)
//   [320,350) | [350,400)   -- 11 units.
ScheduleOptions Schedule() {
  ScheduleOptions s;
  s.perturbations_per_round = {100, 250};
  s.trace = true;
  s.convergence.check_every = 40;
  s.confirmation.perturbations = 50;
  return s;
}

v1::SubmitRequest Sync(std::uint32_t shard_size) {
  v1::SubmitRequest r;
  r.set_mode(v1::COLLECTION_MODE_SYNC);
  r.set_shard_size(shard_size);
  return r;
}

AdmissionLimits Limits(std::uint64_t per_unit, std::uint64_t per_job) {
  AdmissionLimits l;
  l.max_shards = per_unit;
  l.max_job_shards = per_job;
  return l;
}

TEST(ShardLimits, SyncShardSizeIsCountedPerUnitOfThePlan) {
  // shard_size 30: round 1 units 40, 40, 20 -> 2 + 2 + 1; round 2 units 20, 40 x 5, 30 ->
  // 1 + 10 + 1; confirmation 50 -> 2. 19 in all, at most 2 per unit.
  EXPECT_TRUE(CheckShardCounts(Sync(30), Schedule(), Limits(2, 19)).ok());
  const grpc::Status job = CheckShardCounts(Sync(30), Schedule(), Limits(2, 18));
  EXPECT_EQ(job.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(job.error_message().find("--max-job-shards"), std::string::npos) << job.error_message();
  const grpc::Status unit = CheckShardCounts(Sync(30), Schedule(), Limits(1, 100));
  EXPECT_EQ(unit.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(unit.error_message(),
            "shard_size 30 cuts round 1 of 40 perturbations into 2 shards, over the limit "
            "max_shards = 1 per round (coordinator --max-shards)");
}

TEST(ShardLimits, FirstKCountsItsShardsInEveryUnit) {
  v1::SubmitRequest r;
  r.set_mode(v1::COLLECTION_MODE_FIRST_K);
  r.set_shards(3);
  r.set_first(2);
  EXPECT_TRUE(CheckShardCounts(r, Schedule(), Limits(3, 33)).ok());  // 11 units x 3
  EXPECT_FALSE(CheckShardCounts(r, Schedule(), Limits(3, 32)).ok());
  EXPECT_FALSE(CheckShardCounts(r, Schedule(), Limits(2, 100)).ok());
}

TEST(ShardLimits, TheCoordinatorsOwnCutIsNotTheRequestsToCount) {
  // Neither shard_size nor shards: the coordinator cuts (and clamps to --max-shards itself).
  EXPECT_TRUE(CheckShardCounts(Sync(0), Schedule(), Limits(1, 1)).ok());
  ScheduleOptions big;
  big.perturbations_per_round = {10'000'000};
  EXPECT_TRUE(CheckShardCounts(Sync(0), big, Limits(100'000, 1'000'000)).ok());
  EXPECT_FALSE(CheckShardCounts(Sync(1), big, Limits(100'000, 1'000'000)).ok());
  EXPECT_TRUE(CheckShardCounts(Sync(100), big, Limits(100'000, 1'000'000)).ok());
}

TEST(ShardLimits, MessageSizeBoundIsExactAtItsEdge) {
  v1::SubmitRequest r = Sync(0);
  r.mutable_job()->mutable_part()->set_name("bracket");
  const std::uint64_t bound = ShardRequestBytesBound(r, 1000);
  EXPECT_EQ(bound, 127 + r.job().ByteSizeLong() + 5000);
  AdmissionLimits at;
  at.max_message_bytes = bound;
  EXPECT_TRUE(CheckMessageSize(r, 1000, at).ok());
  at.max_message_bytes = bound - 1;
  const grpc::Status over = CheckMessageSize(r, 1000, at);
  EXPECT_EQ(over.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(over.error_message().find("--max-message-mb"), std::string::npos);
}

}  // namespace
}  // namespace tolgrasp::coordinator
