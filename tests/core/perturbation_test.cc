#include "core/perturbation.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <numbers>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

// Counts every heap allocation of this test program, to check that sampling allocates nothing
// in steady state.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
// noinline: inlined into a new/delete pair, GCC 12 flags malloc/free as mismatched.
__attribute__((noinline)) void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tolgrasp {
namespace {

Part MustPart(std::vector<Vec2> v, std::optional<Vec2> com = std::nullopt) {
  Result<Part> part = MakePart("test", std::move(v), com);
  EXPECT_TRUE(part.ok()) << part.status().message();
  return std::move(part).value();
}

Part Square() { return MustPart({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, Vec2(0.4, 0.5)); }

bool BitEqual(const PerturbedPart& a, const PerturbedPart& b) {
  if (a.v_P.size() != b.v_P.size()) return false;
  return std::memcmp(a.v_P.data(), b.v_P.data(), a.v_P.size() * sizeof(Vec2)) == 0 &&
         std::memcmp(a.p_PC.data(), b.p_PC.data(), sizeof(Vec2)) == 0;
}

TEST(PerturbationTest, ZeroToleranceGivesTheNominalPartExactly) {
  const Part part = Square();
  const PerturbationSampler sampler(part, ToleranceModel::Isotropic(4, 0, 0), 42);
  PerturbedPart out;
  for (std::uint64_t k : {0ULL, 1ULL, 123456789ULL}) {
    EXPECT_EQ(sampler.Sample(k, &out), PerturbationStatus::kValid);
    EXPECT_EQ(out.v_P, part.outline.vertices());
    EXPECT_EQ(out.p_PC, part.p_PC);
  }
}

TEST(PerturbationTest, SampleIsAPureFunctionOfSeedAndIndex) {
  const Part part = Square();
  const ToleranceModel tolerance = ToleranceModel::Isotropic(4, 0.01, 0.02);
  const PerturbationSampler sampler(part, tolerance, 7);
  const std::uint64_t ks[] = {0, 1, 2, 99, 1ULL << 33, ~0ULL};
  std::vector<PerturbedPart> forward;
  for (std::uint64_t k : ks) {
    PerturbedPart p;
    sampler.Sample(k, &p);
    forward.push_back(p);
  }
  // Reverse order, a fresh sampler, and another thread: bit-identical.
  const PerturbationSampler again(part, tolerance, 7);
  std::vector<PerturbedPart> reverse(std::size(ks));
  std::thread other([&] {
    for (std::size_t i = std::size(ks); i-- > 0;) again.Sample(ks[i], &reverse[i]);
  });
  other.join();
  for (std::size_t i = 0; i < std::size(ks); ++i) EXPECT_TRUE(BitEqual(forward[i], reverse[i]));
  // Different index or seed: different draws.
  EXPECT_FALSE(BitEqual(forward[0], forward[1]));
  const PerturbationSampler other_seed(part, tolerance, 8);
  PerturbedPart p;
  other_seed.Sample(0, &p);
  EXPECT_FALSE(BitEqual(forward[0], p));
  // The high half of the seed matters too (the key is 64 bits).
  const PerturbationSampler high_seed(part, tolerance, 7 + (1ULL << 40));
  high_seed.Sample(0, &p);
  EXPECT_FALSE(BitEqual(forward[0], p));
}

TEST(PerturbationTest, DrawsArePinned) {
  // Golden values for (seed 1, k = 0 and 1000), unit sigma on the unit square: any change of
  // the stream mapping (key, counter layout, uniform or Box-Muller) changes every result a user
  // reproduces from a seed, so it must show up here. Tolerance only for libm differences.
  const Part part = MustPart({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, Vec2(0.5, 0.5));
  const PerturbationSampler sampler(part, ToleranceModel::Isotropic(4, 1.0, 1.0), 1);
  PerturbedPart p;
  sampler.Sample(0, &p);
  const double k0[] = {-0.41389781465270709, -0.24733359080497044, 1.4561437951876486,
                       2.6424511815283758,   1.0107711077619306,   1.4512703523593569,
                       0.99193229194281896,  0.49649082248153997};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.v_P[i].x(), k0[2 * i], 1e-14);
    EXPECT_NEAR(p.v_P[i].y(), k0[2 * i + 1], 1e-14);
  }
  EXPECT_NEAR(p.p_PC.x(), -0.055691220878628434, 1e-14);
  EXPECT_NEAR(p.p_PC.y(), 1.0632806474608678, 1e-14);
  sampler.Sample(1000, &p);
  EXPECT_NEAR(p.v_P[0].x(), -0.5928964757675198, 1e-14);
  EXPECT_NEAR(p.v_P[3].y(), 1.4775798978667776, 1e-14);
  EXPECT_NEAR(p.p_PC.y(), 0.65356227446679882, 1e-14);
}

TEST(PerturbationTest, EmpiricalMomentsMatchTheModel) {
  const Part part = Square();
  ToleranceModel tolerance = ToleranceModel::Isotropic(4, 0.01, 0.02);
  Mat2 correlated;
  correlated << 4e-4, 1.2e-4, 1.2e-4, 1e-4;
  tolerance.vertex_covariance[0] = correlated;
  const PerturbationSampler sampler(part, tolerance, 2024);
  const int n = 40000;
  Vec2 sum0 = Vec2::Zero(), sum_c = Vec2::Zero();
  Mat2 sq0 = Mat2::Zero(), sq_c = Mat2::Zero(), cross01 = Mat2::Zero();
  PerturbedPart p;
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(sampler.Sample(static_cast<std::uint64_t>(k), &p), PerturbationStatus::kValid);
    const Vec2 d0 = p.v_P[0] - part.outline.vertex(0);
    const Vec2 d1 = p.v_P[1] - part.outline.vertex(1);
    const Vec2 dc = p.p_PC - part.p_PC;
    sum0 += d0;
    sum_c += dc;
    sq0 += d0 * d0.transpose();
    sq_c += dc * dc.transpose();
    cross01 += d0 * d1.transpose();
  }
  const double count = n;
  // Means within 5 standard errors.
  EXPECT_LT(std::abs(sum0.x() / count), 5 * 0.02 / std::sqrt(count));
  EXPECT_LT(std::abs(sum0.y() / count), 5 * 0.01 / std::sqrt(count));
  EXPECT_LT(std::abs(sum_c.x() / count), 5 * 0.02 / std::sqrt(count));
  // Covariances within 5 standard errors (relative se of a variance ~ sqrt(2 / n) = 0.7%).
  const Mat2 cov0 = sq0 / count, cov_c = sq_c / count, cov01 = cross01 / count;
  const double rel = 5 * std::sqrt(2.0 / count);
  EXPECT_NEAR(cov0(0, 0), 4e-4, rel * 4e-4);
  EXPECT_NEAR(cov0(1, 1), 1e-4, rel * 1e-4);
  EXPECT_NEAR(cov0(0, 1), 1.2e-4, 5 * std::sqrt(4e-4 * 1e-4 / count) + 0);
  EXPECT_NEAR(cov_c(0, 0), 4e-4, rel * 4e-4);
  EXPECT_NEAR(cov_c(1, 1), 4e-4, rel * 4e-4);
  EXPECT_NEAR(cov_c(0, 1), 0, 5 * 4e-4 / std::sqrt(count));
  // Vertices are independent of one another.
  EXPECT_NEAR(cov01(0, 0), 0, 5 * 0.02 * 0.01 / std::sqrt(count));
  EXPECT_NEAR(cov01(1, 1), 0, 5 * 0.01 * 0.01 / std::sqrt(count));
}

TEST(PerturbationTest, RankDeficientCovarianceStaysOnItsLine) {
  const Part part = Square();
  ToleranceModel tolerance = ToleranceModel::Isotropic(4, 0, 0);
  tolerance.vertex_covariance[2] << 1e-4, 1e-4, 1e-4, 1e-4;  // along (1, 1) only
  ASSERT_TRUE(ValidateTolerance(tolerance, 4).ok());
  const PerturbationSampler sampler(part, tolerance, 5);
  PerturbedPart p;
  double spread = 0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    sampler.Sample(k, &p);
    const Vec2 d = p.v_P[2] - part.outline.vertex(2);
    EXPECT_NEAR(d.x(), d.y(), 1e-15);
    spread += d.squaredNorm();
    EXPECT_EQ(p.v_P[0], part.outline.vertex(0));  // zero covariance: exactly nominal
  }
  EXPECT_GT(spread, 0);
}

TEST(PerturbationTest, ComAtCentroidUsesThePerturbedCentroid) {
  const Part part = Square();
  ToleranceModel tolerance = ToleranceModel::Isotropic(4, 0.05, 0.5);
  tolerance.com_at_centroid = true;
  const PerturbationSampler sampler(part, tolerance, 9);
  PerturbedPart p;
  for (std::uint64_t k = 0; k < 50; ++k) {
    ASSERT_EQ(sampler.Sample(k, &p), PerturbationStatus::kValid);
    EXPECT_EQ(p.p_PC, AreaCentroid(p.v_P));
  }
}

TEST(PerturbationTest, ClassificationMatchesTheGeometry) {
  // A thin sliver with a large tolerance flips or self-intersects often; a huge centre-of-mass
  // tolerance puts C outside the hull often.
  const Part part = MustPart({{0, 0}, {1, 0}, {1, 0.1}, {0.5, 0.05}, {0, 0.1}});
  const PerturbationSampler sampler(part, ToleranceModel::Isotropic(5, 0.05, 0.5), 1);
  PerturbedPart p;
  int counts[3] = {0, 0, 0};
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const PerturbationStatus status = sampler.Sample(k, &p);
    ++counts[static_cast<int>(status)];
    const bool simple = IsSimplePolygon(p.v_P) && SignedArea(p.v_P) > 0;
    switch (status) {
      case PerturbationStatus::kValid:
        EXPECT_TRUE(simple);
        EXPECT_TRUE(InsideConvexHull(p.v_P, p.p_PC));
        break;
      case PerturbationStatus::kNotSimple:
        EXPECT_FALSE(simple);
        break;
      case PerturbationStatus::kComOutsideHull:
        EXPECT_TRUE(simple);
        EXPECT_FALSE(InsideConvex(ConvexHull(p.v_P), p.p_PC));
        break;
    }
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
  EXPECT_STREQ(ToString(PerturbationStatus::kNotSimple), "not a simple counter-clockwise polygon");
}

TEST(PerturbationTest, SteadyStateAllocatesNothing) {
  {
    const long before = g_allocations.load();
    std::vector<double> probe(10);  // the counter is live
    probe[3] = 1;
    ASSERT_GT(g_allocations.load(), before);
  }
  // Both simplicity-check paths: a small outline and one above kSimpleCheckSmallN.
  for (std::size_t n : {8u, 150u}) {
    std::vector<Vec2> v;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
      v.emplace_back(10 * std::cos(t), 10 * std::sin(t));
    }
    const Part part = MustPart(v);
    const PerturbationSampler sampler(part, ToleranceModel::Isotropic(n, 0.01, 0.1), 4);
    PerturbedPart p;
    sampler.Sample(0, &p);  // warm-up: sizes the output and the per-thread scratch
    const long before = g_allocations.load();
    for (std::uint64_t k = 1; k < 200; ++k) sampler.Sample(k, &p);
    EXPECT_EQ(g_allocations.load(), before) << "n=" << n;
  }
}

TEST(PerturbationTest, SteadyStateReusesStorage) {
  const Part part = Square();
  const PerturbationSampler sampler(part, ToleranceModel::Isotropic(4, 0.01, 0.01), 3);
  PerturbedPart p;
  sampler.Sample(0, &p);
  const Vec2* data = p.v_P.data();
  for (std::uint64_t k = 1; k < 100; ++k) {
    sampler.Sample(k, &p);
    EXPECT_EQ(p.v_P.data(), data);
  }
}

}  // namespace
}  // namespace tolgrasp
