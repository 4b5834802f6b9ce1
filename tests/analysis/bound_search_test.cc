// BoundSearch on hand-made Q(sigma) functions whose answers can be checked on paper.
#include "analysis/bound_search.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

namespace tolgrasp::analysis {
namespace {

// Runs the search to the end on q(sigma); returns it and counts the evaluations.
BoundSearch Search(const BoundSearchOptions& options, const std::function<double(double)>& q,
                   int* evaluations = nullptr) {
  BoundSearch search(options);
  int n = 0;
  while (!search.done()) {
    search.Feed(q(search.next()));
    if (++n >= 500) {
      ADD_FAILURE() << "the search does not terminate";
      break;
    }
  }
  if (evaluations) *evaluations = n;
  return search;
}

BoundSearchOptions Options(double threshold, double start, double cap) {
  BoundSearchOptions o;
  o.threshold = threshold;
  o.start = start;
  o.cap = cap;
  o.relative_precision = 0.01;
  return o;
}

// Q falls linearly from 1 at sigma 0 to 0 at sigma 10: Q >= 0.7 exactly for sigma <= 3.
double Linear(double sigma) { return std::max(0.0, 1.0 - sigma / 10.0); }

TEST(BoundSearch, FindsTheCrossingOfAMonotoneFunctionFromBelowAndAbove) {
  for (double start : {0.1, 1.0, 2.9, 3.1, 7.0}) {
    SCOPED_TRACE(start);
    const BoundSearch s = Search(Options(0.7, start, 100), Linear);
    EXPECT_TRUE(s.reached());
    EXPECT_TRUE(s.attainable());
    EXPECT_LE(s.bound(), 3.0 + 1e-12);
    EXPECT_GE(Linear(s.bound()), 0.7);
    EXPECT_LT(Linear(s.above()), 0.7);
    EXPECT_LE(s.above() - s.bound(), 0.01 * s.above() + 1e-12);
    EXPECT_GT(s.bound(), 3.0 * 0.98);
    EXPECT_LT(Linear(1.25 * s.bound()), 0.7);
  }
}

TEST(BoundSearch, EveryVisitedPointIsRecordedInOrder) {
  const BoundSearch s = Search(Options(0.7, 1.0, 100), Linear);
  ASSERT_GE(s.visited().size(), 3u);
  EXPECT_EQ(s.visited()[0].first, 1.0);
  EXPECT_EQ(s.visited()[1].first, 2.0);
  EXPECT_EQ(s.visited()[2].first, 4.0);  // the bracket doubles until Q < 0.7
  for (const auto& [sigma, q] : s.visited()) EXPECT_EQ(q, Linear(sigma));
}

TEST(BoundSearch, ANonMonotoneDipIsCaughtByTheCheckAtOneQuarterAbove) {
  // Q dips below the threshold on [2, 2.2) and recovers until 5: the bisection first lands
  // near 2; Q(1.25 * 2) = Q(2.5) passes, so the search continues upward and ends near 5.
  auto dip = [](double sigma) {
    if (sigma >= 2.0 && sigma < 2.2) return 0.5;
    return sigma <= 5.0 ? 0.9 : 0.1;
  };
  const BoundSearch s = Search(Options(0.7, 1.0, 100), dip);
  EXPECT_TRUE(s.reached());
  EXPECT_GT(s.bound(), 4.9);
  EXPECT_LE(s.bound(), 5.0);
  EXPECT_LT(dip(1.25 * s.bound()), 0.7);
}

TEST(BoundSearch, NeverCrossingBelowTheCapIsNotReached) {
  const BoundSearch s = Search(Options(0.5, 1.0, 12.0), [](double) { return 0.8; });
  EXPECT_FALSE(s.reached());
  EXPECT_EQ(s.bound(), 12.0);
  EXPECT_EQ(s.visited().back().first, 12.0);
}

TEST(BoundSearch, BelowTheThresholdEvenAtZeroIsNotAttainable) {
  const BoundSearch s = Search(Options(0.95, 1.0, 100), Linear, nullptr);
  // Linear(0) = 1 >= 0.95, so this one IS attainable: bound = 0.5.
  EXPECT_TRUE(s.attainable());
  EXPECT_NEAR(s.bound(), 0.5, 0.01);
  const BoundSearch never = Search(Options(0.95, 1.0, 100), [](double) { return 0.9; });
  EXPECT_FALSE(never.attainable());
  EXPECT_EQ(never.bound(), 0.0);
  EXPECT_EQ(never.visited().back().first, 0.0);
}

TEST(BoundSearch, OnlyAtZeroGivesBoundZero) {
  const BoundSearch s = Search(Options(0.9, 1.0, 100), [](double sigma) { return sigma == 0 ? 1.0 : 0.2; });
  EXPECT_TRUE(s.attainable());
  EXPECT_TRUE(s.reached());
  EXPECT_EQ(s.bound(), 0.0);
  EXPECT_GT(s.above(), 0.0);
}

TEST(BoundSearch, ScalingStartAndCapByTwoScalesEveryVisitedSigmaExactly) {
  auto q = [](double sigma) { return Linear(sigma); };
  auto q2 = [](double sigma) { return Linear(sigma / 2); };
  const BoundSearch a = Search(Options(0.7, 1.3, 50), q);
  const BoundSearch b = Search(Options(0.7, 2.6, 100), q2);
  ASSERT_EQ(a.visited().size(), b.visited().size());
  for (std::size_t i = 0; i < a.visited().size(); ++i) {
    EXPECT_EQ(2 * a.visited()[i].first, b.visited()[i].first);
  }
  EXPECT_EQ(2 * a.bound(), b.bound());
}

TEST(BoundSearch, RejectsBadOptions) {
  EXPECT_THROW(BoundSearch(Options(0.7, 0.0, 1)), std::invalid_argument);
  EXPECT_THROW(BoundSearch(Options(0.7, 2.0, 1)), std::invalid_argument);
  EXPECT_THROW(BoundSearch(Options(1.5, 1.0, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace tolgrasp::analysis

namespace tolgrasp::analysis {
namespace {

TEST(BoundSearch, WhenOneQuarterAboveIsPastTheCapItChecksTheCap) {
  // Q >= 0.7 up to 3 and again from 3.3 to the cap 3.5: the bisection finds 3, 1.25 x 3 is
  // past the cap, so the cap is checked: it passes, so the bound is "not reached".
  auto q = [](double sigma) { return sigma <= 3.0 || sigma >= 3.3 ? 0.9 : 0.1; };
  BoundSearchOptions o;
  o.threshold = 0.7;
  o.start = 1.0;
  o.cap = 3.5;
  BoundSearch s(o);
  int n = 0;
  while (!s.done() && ++n < 500) s.Feed(q(s.next()));
  EXPECT_FALSE(s.reached());
  EXPECT_EQ(s.bound(), 3.5);
  // And when the cap fails, the bound stands with Q(cap) < threshold checked.
  auto falls = [](double sigma) { return sigma <= 3.0 ? 0.9 : 0.1; };
  BoundSearch t(o);
  n = 0;
  while (!t.done() && ++n < 500) t.Feed(falls(t.next()));
  EXPECT_TRUE(t.reached());
  EXPECT_NEAR(t.bound(), 3.0, 0.03);
  EXPECT_EQ(t.visited().back().first, 3.5);
}

}  // namespace
}  // namespace tolgrasp::analysis
