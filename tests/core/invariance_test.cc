// Invariance of the whole pipeline (candidates -> f_C -> f_alpha -> f_beta -> Q) under rigid
// motions and uniform scaling of the part, Drake-style: the same problem posed in two frames
// must agree.
//   - Zero tolerance: every candidate's outcome is a property of the geometry alone, so
//     rotating, translating or uniformly scaling the part (and the jaw width with it) must
//     leave each candidate's pose transformed the same way and its outcome unchanged.
//   - With tolerance (isotropic sigmas scaled with the part): the sampled perturbations differ
//     draw by draw, but come from the transformed distribution, so Q* must agree within its
//     statistical spread.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/candidates.h"
#include "core/grasp_evaluator.h"
#include "core/part.h"
#include "core/perturbation.h"
#include "core/planner.h"
#include "core/shard.h"
#include "core/tolerance.h"

namespace tolgrasp {
namespace {

struct TestShape {
  std::string name;
  std::vector<Vec2> vertices;
  Vec2 com;
};

// Hand-made shapes, convex and not, with the centre of mass off the centroid on some of them.
std::vector<TestShape> Shapes() {
  return {
      {"rectangle", {{0, 0}, {40, 0}, {40, 20}, {0, 20}}, {21, 9.5}},
      {"convex_vertex", {{0, 0}, {40, 0}, {40, 14}, {20, 26}, {0, 14}}, {19, 10}},
      {"l_bracket", {{0, 0}, {60, 0}, {60, 12}, {14, 12}, {14, 45}, {0, 45}}, {17, 14}},
      {"u_channel",
       {{0, 0}, {50, 0}, {50, 30}, {40, 30}, {40, 9}, {10, 9}, {10, 30}, {0, 30}},
       {25, 11}},
      {"z_bracket",
       {{0, 0}, {35, 0}, {35, 30}, {55, 30}, {55, 40}, {25, 40}, {25, 10}, {0, 10}},
       {28, 20}},
  };
}

struct Transform {
  double angle;  // radians
  double scale;
  Vec2 offset;
  Vec2 Apply(const Vec2& p) const {
    const double c = std::cos(angle), s = std::sin(angle);
    return scale * Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y()) + offset;
  }
};

Part MakeTestPart(const TestShape& shape, const Transform* transform) {
  std::vector<Vec2> vertices = shape.vertices;
  Vec2 com = shape.com;
  if (transform != nullptr) {
    for (Vec2& v : vertices) v = transform->Apply(v);
    com = transform->Apply(com);
  }
  Result<Part> part = MakePart(shape.name, vertices, com);
  EXPECT_TRUE(part.ok()) << part.status().message();
  return part.value();
}

CandidateParams DenseParams() {
  CandidateParams params;
  params.filter_fraction = 0.0;
  params.density = 4.0;
  params.angles = EvenAngles(5, 15.0 * std::numbers::pi / 180.0);
  return params;
}

// Rotations by quarter turns (exact 0/+-1 matrices) and scalings by powers of two: every
// floating-point operation downstream then transforms exactly, so outcomes must agree bit for
// bit even on the axis-aligned shapes, whose many coincidences (edges parallel, vertices level
// with each other) put some grasps exactly on a closure boundary.
struct ExactTransform {
  int quarter_turns;
  double scale;  // a power of two
  Vec2 Apply(const Vec2& p) const {
    Vec2 q = p;
    for (int i = 0; i < quarter_turns; ++i) q = Vec2(-q.y(), q.x());
    return scale * q;
  }
};

std::vector<Transform> RandomTransforms(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> log_scale(std::log(0.01), std::log(100.0));
  std::uniform_real_distribution<double> offset(-1000.0, 1000.0);
  std::vector<Transform> transforms;
  // A pure translation, a pure rotation and a pure scale first, then random mixes.
  transforms.push_back({0.0, 1.0, Vec2(123.25, -77.5)});
  transforms.push_back({1.0, 1.0, Vec2::Zero()});
  transforms.push_back({0.0, 3.0, Vec2::Zero()});
  for (int i = 0; i < count; ++i) {
    transforms.push_back({angle(rng), std::exp(log_scale(rng)), Vec2(offset(rng), offset(rng))});
  }
  return transforms;
}

// The shapes with every vertex and the centre of mass moved by up to 2% of the part's size:
// generic geometry, with no two edges parallel and no two vertices level, so no grasp sits
// exactly on a closure boundary and arbitrary rigid motions and scalings (whose rounding
// differs from frame to frame) must still give identical outcomes.
std::vector<TestShape> GenericShapes() {
  std::mt19937_64 rng(2024);
  std::vector<TestShape> shapes = Shapes();
  for (TestShape& shape : shapes) {
    std::uniform_real_distribution<double> jitter(-0.5, 0.5);
    for (Vec2& v : shape.vertices) v += Vec2(jitter(rng), jitter(rng));
    shape.com += Vec2(jitter(rng), jitter(rng));
    shape.name += "_generic";
  }
  return shapes;
}

// Checks every candidate of `shape` against the same candidate of the shape moved by `apply`
// (scale `scale`): pose transformed, outcome identical in the reference and the fast path.
template <typename ApplyFn>
void ExpectSameOutcomes(const TestShape& shape, ApplyFn apply, double scale,
                        int* successes_seen, int* failures_seen) {
  const Part nominal = MakeTestPart(shape, nullptr);
  Result<std::vector<Grasp>> grasps = GenerateCandidates(nominal, DenseParams());
  ASSERT_TRUE(grasps.ok()) << grasps.status().message();
  const double width = DefaultGripperWidth(nominal.outline.Diameter());
  const Gripper gripper{width, 0.7};
  const PerturbedPart nominal_sample{nominal.outline.vertices(), nominal.p_PC};

  std::vector<Vec2> moved_vertices;
  for (const Vec2& v : shape.vertices) moved_vertices.push_back(apply(v));
  Result<Part> moved_part = MakePart(shape.name, moved_vertices, apply(shape.com));
  ASSERT_TRUE(moved_part.ok()) << moved_part.status().message();
  const Part& moved = moved_part.value();
  ASSERT_EQ(moved.outline.size(), nominal.outline.size());
  Result<std::vector<Grasp>> moved_grasps = GenerateCandidates(moved, DenseParams());
  ASSERT_TRUE(moved_grasps.ok());
  ASSERT_EQ(moved_grasps->size(), grasps->size());
  const Gripper moved_gripper{width * scale, 0.7};
  const PerturbedPart moved_sample{moved.outline.vertices(), moved.p_PC};
  GraspEvaluator evaluator(moved_gripper);
  evaluator.Reset(moved_sample);
  // Poses: position error relative to the part's size, from rounding only.
  const double position_tolerance = 1e-9 * scale * nominal.outline.Diameter();
  for (std::size_t i = 0; i < grasps->size(); ++i) {
    const Grasp& g = (*grasps)[i];
    const Grasp& h = (*moved_grasps)[i];
    const bool expected = GraspSucceedsReference(nominal_sample, g, gripper);
    (expected ? *successes_seen : *failures_seen)++;
    ASSERT_LT((apply(g.p_P) - h.p_P).norm(), position_tolerance) << "grasp " << i;
    EXPECT_EQ(g.side, h.side) << "grasp " << i;
    EXPECT_NEAR(g.phi, h.phi, 1e-12) << "grasp " << i;
    EXPECT_EQ(GraspSucceedsReference(moved_sample, h, moved_gripper), expected)
        << "grasp " << i << ": " << ExplainGrasp(moved_sample, h, moved_gripper).verdict
        << " / nominal frame: " << ExplainGrasp(nominal_sample, g, gripper).verdict;
    EXPECT_EQ(evaluator.Succeeds(h), expected) << "grasp " << i;
  }
}

TEST(InvarianceTest, ZeroToleranceOutcomesSurviveExactTransforms) {
  int successes_seen = 0, failures_seen = 0;
  for (const TestShape& shape : Shapes()) {
    for (int turns = 0; turns < 4; ++turns) {
      for (double scale : {0.125, 1.0, 64.0}) {
        SCOPED_TRACE(shape.name + " quarter_turns=" + std::to_string(turns) +
                     " scale=" + std::to_string(scale));
        const ExactTransform transform{turns, scale};
        ExpectSameOutcomes(
            shape, [&](const Vec2& p) { return transform.Apply(p); }, scale, &successes_seen,
            &failures_seen);
      }
    }
  }
  // The shapes must exercise both outcomes, or the test proves nothing.
  EXPECT_GT(successes_seen, 100);
  EXPECT_GT(failures_seen, 100);
}

TEST(InvarianceTest, ZeroToleranceOutcomesAreFrameIndependentOnGenericShapes) {
  int successes_seen = 0, failures_seen = 0;
  for (const TestShape& shape : GenericShapes()) {
    for (const Transform& transform : RandomTransforms(7, 6)) {
      SCOPED_TRACE(shape.name + " angle=" + std::to_string(transform.angle) +
                   " scale=" + std::to_string(transform.scale));
      ExpectSameOutcomes(
          shape, [&](const Vec2& p) { return transform.Apply(p); }, transform.scale,
          &successes_seen, &failures_seen);
    }
  }
  EXPECT_GT(successes_seen, 100);
  EXPECT_GT(failures_seen, 100);
}

// Q* of the original and the transformed job, each from its own N perturbations, must agree
// within a few standard errors of their difference.
TEST(InvarianceTest, TolerancedQStarAgreesWithinConfidence) {
  constexpr std::uint64_t kPerturbations = 300;
  for (const TestShape& shape : Shapes()) {
    const Part nominal = MakeTestPart(shape, nullptr);
    const double sigma = 0.01 * nominal.outline.Diameter();
    const double width = DefaultGripperWidth(nominal.outline.Diameter());
    auto plan = [&](const Part& part, double scale) {
      JobModel job{part,
                   ToleranceModel::Isotropic(part.outline.size(), sigma * scale, sigma * scale),
                   Gripper{width * scale, 0.7}, GenerateCandidates(part, DenseParams()).value(),
                   11};
      ScheduleOptions schedule;
      schedule.perturbations_per_round = {kPerturbations};
      LocalPlanOptions options;
      options.threads = 2;
      Result<LocalPlanOutput> out = PlanLocal(job, schedule, options);
      EXPECT_TRUE(out.ok()) << out.status().message();
      return out.value().summary.q_star;
    };
    const double q0 = plan(nominal, 1.0);
    const Transform transform{0.7, 2.5, Vec2(-40, 310)};
    const double q1 = plan(MakeTestPart(shape, &transform), transform.scale);
    const double p = 0.5 * (q0 + q1);
    const double spread = std::sqrt(2.0 * std::max(p * (1 - p), 0.01) / kPerturbations);
    EXPECT_NEAR(q0, q1, 4.0 * spread) << shape.name;
  }
}

// ---- Exact maps of the toleranced problem (docs/model.md "Ties") ------------------------------
//
// Translating a part and scaling it by 3 with its sigmas and the jaw width 3x maps
// perturbation k onto the image of perturbation k (the same normal draws), and mirroring a
// sampled part in x is exact in floating point. So every candidate must succeed on exactly the
// same perturbations: any difference is a tie decided by rounding (the review found 691 vs 681
// successes of 2,000 on a tee's candidate, from a far-end support tie at 21.0005).

std::vector<TestShape> ExactMapShapes() {
  std::vector<TestShape> shapes = Shapes();
  shapes.push_back({"tee",
                    {{20, 0}, {34, 0}, {34, 30}, {54, 30}, {54, 42}, {0, 42}, {0, 30}, {20, 30}},
                    {27, 30}});
  shapes.push_back({"chamfered_angle",
                    {{0, 0}, {50, 0}, {50, 10}, {16, 10}, {10, 16}, {10, 40}, {0, 40}},
                    {15, 12}});
  return shapes;
}

constexpr std::uint64_t kExactMapPerturbations = 2000;

std::vector<std::uint64_t> SuccessCounts(const JobModel& job) {
  std::vector<std::uint32_t> active(job.candidates.size());
  std::iota(active.begin(), active.end(), 0u);
  Result<ShardCounts> counts =
      EvaluateShard(job, {0, kExactMapPerturbations}, active, 2, nullptr, {});
  EXPECT_TRUE(counts.ok()) << counts.status().message();
  return counts.ok() ? counts->successes : std::vector<std::uint64_t>{};
}

TEST(InvarianceTest, ScaledTranslatedCopyGivesIdenticalCountsPerCandidate) {
  const Transform transform{0.0, 3.0, Vec2(123.25, -77.5)};
  for (const MechanicsModel model : {MechanicsModel::kDefault, MechanicsModel::kPaper}) {
    for (const double mu : {0.7, 0.3}) {
      for (const TestShape& shape : ExactMapShapes()) {
        SCOPED_TRACE(shape.name + " mu=" + std::to_string(mu) + " model=" + ToString(model));
        const Part nominal = MakeTestPart(shape, nullptr);
        const Part scaled = MakeTestPart(shape, &transform);
        const double sigma = 0.01 * nominal.outline.Diameter();
        const double width = DefaultGripperWidth(nominal.outline.Diameter());
        const JobModel job{nominal, ToleranceModel::Isotropic(nominal.outline.size(), sigma, 2 * sigma),
                           Gripper{width, mu, model},
                           GenerateCandidates(nominal, DenseParams()).value(), 5};
        const JobModel copy{scaled,
                            ToleranceModel::Isotropic(scaled.outline.size(), 3 * sigma, 6 * sigma),
                            Gripper{3 * width, mu, model},
                            GenerateCandidates(scaled, DenseParams()).value(), 5};
        ASSERT_EQ(job.candidates.size(), copy.candidates.size());
        const std::vector<std::uint64_t> a = SuccessCounts(job), b = SuccessCounts(copy);
        ASSERT_EQ(a.size(), b.size());
        std::uint64_t total = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
          EXPECT_EQ(a[i], b[i]) << "candidate " << i;
          total += a[i];
        }
        EXPECT_GT(total, 0u);
      }
    }
  }
}

// Mirror image in x of a part (vertex order reversed to stay CCW) and of a grasp (side flipped:
// the jaw extends to the mirrored side; phi changes sign).
std::vector<Vec2> MirrorOutline(const std::vector<Vec2>& v) {
  std::vector<Vec2> m;
  for (auto it = v.rbegin(); it != v.rend(); ++it) m.emplace_back(-it->x(), it->y());
  return m;
}
Grasp MirrorGrasp(const Grasp& g) {
  Grasp m = g;
  m.p_P = Vec2(-g.p_P.x(), g.p_P.y());
  m.a_P = Vec2(-g.a_P.x(), g.a_P.y());
  m.side = -g.side;
  m.phi = -g.phi;
  return m;
}

TEST(InvarianceTest, MirroredPerturbationsGiveIdenticalOutcomes) {
  std::uint64_t evaluated = 0, successes = 0, differ = 0;
  for (const MechanicsModel model : {MechanicsModel::kDefault, MechanicsModel::kPaper}) {
    for (const double mu : {0.7, 0.3}) {
      for (const TestShape& shape : ExactMapShapes()) {
        SCOPED_TRACE(shape.name + " mu=" + std::to_string(mu) + " model=" + ToString(model));
        const Part nominal = MakeTestPart(shape, nullptr);
        const double sigma = 0.01 * nominal.outline.Diameter();
        const Gripper gripper{DefaultGripperWidth(nominal.outline.Diameter()), mu, model};
        CandidateParams params = DenseParams();
        params.both_sides_at_zero = true;
        const std::vector<Grasp> grasps = GenerateCandidates(nominal, params).value();
        std::vector<Grasp> mirrored;
        for (const Grasp& g : grasps) mirrored.push_back(MirrorGrasp(g));
        const PerturbationSampler sampler(
            nominal, ToleranceModel::Isotropic(nominal.outline.size(), sigma, 2 * sigma), 9);
        GraspEvaluator evaluator(gripper), mirror_evaluator(gripper);
        PerturbedPart part, image;
        for (std::uint64_t k = 0; k < kExactMapPerturbations / 4; ++k) {
          if (sampler.Sample(k, &part) != PerturbationStatus::kValid) continue;
          image.v_P = MirrorOutline(part.v_P);
          image.p_PC = Vec2(-part.p_PC.x(), part.p_PC.y());
          evaluator.Reset(part);
          mirror_evaluator.Reset(image);
          for (std::size_t i = 0; i < grasps.size(); ++i) {
            const bool a = evaluator.Succeeds(grasps[i]);
            const bool b = mirror_evaluator.Succeeds(mirrored[i]);
            ++evaluated;
            successes += a ? 1 : 0;
            if (a != b) {
              ++differ;
              ADD_FAILURE() << "k " << k << " candidate " << i << ": " << a << " vs " << b
                            << " / " << ExplainGrasp(part, grasps[i], gripper).verdict << " / "
                            << ExplainGrasp(image, mirrored[i], gripper).verdict;
              if (differ > 20) return;
            }
          }
        }
      }
    }
  }
  std::printf("mirror: %llu evaluations, %llu successes, %llu differ\n",
              static_cast<unsigned long long>(evaluated),
              static_cast<unsigned long long>(successes), static_cast<unsigned long long>(differ));
  EXPECT_GT(successes, evaluated / 20);
}

}  // namespace
}  // namespace tolgrasp
