// The worker's job cache (worker/job_cache.h) when a resolution throws: the name must not stay
// "resolving" forever with a broken promise, so later and waiting requests for it still work.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <new>
#include <sstream>
#include <thread>

#include "worker/job_cache.h"

namespace tolgrasp::worker {
namespace {

using namespace std::chrono_literals;

// A real resolved job (the cache only looks at `bytes`; the model must exist all the same).
JobCache::Value Job() {
  static const JobModel model = [] {
    std::ifstream in(std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/t_bracket.json");
    std::stringstream text;
    text << in.rdbuf();
    v1::JobSpec spec;
    *spec.mutable_part() = ParsePartJson(text.str(), "t_bracket").value();
    spec.set_perturbations(10);
    return ResolveJob(spec).value().model;
  }();
  return std::shared_ptr<const CachedJob>(
      std::make_shared<const CachedJob>(CachedJob{model, 7, 1}));
}

TEST(JobCacheUnit, AResolverThatThrowsLeavesTheNameResolvableAgain) {
  JobCache cache(1 << 20);
  EXPECT_THROW(cache.Get("name", []() -> JobCache::Value { throw std::bad_alloc(); }),
               std::bad_alloc);
  // Not "resolving" any more: Find answers unknown (no future_error), Get resolves anew.
  EXPECT_EQ(cache.Find("name"), nullptr);
  JobCache::Value again = cache.Get("name", Job);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value()->perturbations_total, 7u);
  EXPECT_EQ(cache.Find("name"), again.value());
  EXPECT_EQ(cache.stats().entries, 1u);
}

TEST(JobCacheUnit, RequestsWaitingOnAResolutionThatThrowsAreAnsweredNotBroken) {
  JobCache cache(1 << 20);
  std::atomic<bool> started{false};
  std::thread thrower([&] {
    EXPECT_THROW(cache.Get("name",
                           [&]() -> JobCache::Value {
                             started = true;
                             std::this_thread::sleep_for(200ms);
                             throw std::bad_alloc();
                           }),
                 std::bad_alloc);
  });
  while (!started) std::this_thread::yield();
  // Both wait on the throwing resolution: Find then answers unknown; Get resolves its own.
  std::shared_ptr<const CachedJob> found;
  std::thread finder([&] { found = cache.Find("name"); });
  JobCache::Value got = cache.Get("name", Job);
  thrower.join();
  finder.join();
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(got.value()->perturbations_total, 7u);
  // The finder either waited on the failed resolution (nullptr) or came after the Get's own.
  EXPECT_TRUE(found == nullptr || found == got.value());
}

TEST(JobCacheUnit, AnErrorIsNotCachedAndAWaiterResolvesWithItsOwnResolver) {
  JobCache cache(1 << 20);
  JobCache::Value refused =
      cache.Get("name", [] { return JobCache::Value(Status::InvalidArgument("bad spec")); });
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(cache.Find("name"), nullptr);
  EXPECT_EQ(cache.stats().entries, 0u);
  ASSERT_TRUE(cache.Get("name", Job).ok());
  EXPECT_EQ(cache.stats().entries, 1u);
}

}  // namespace
}  // namespace tolgrasp::worker
