// f_gamma: the fast path (GraspEvaluator, cached closure intervals per edge) against the
// per-grasp brute-force reference (GraspSucceedsReference) on >= 100,000 random
// (part, perturbation, grasp) triples, plus checks that the random cases exercise successes
// and every kind of failure, so agreement cannot be vacuous.
#include "core/grasp_evaluator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/candidates.h"
#include "core/part.h"
#include "core/perturbation.h"
#include "core/shard.h"
#include "core/tolerance.h"

#if defined(__SANITIZE_ADDRESS__)
#define TOLGRASP_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TOLGRASP_SANITIZED 1
#endif
#endif

namespace tolgrasp {
namespace {

#ifdef TOLGRASP_SANITIZED
constexpr int kTriples = 100000;  // ASan/UBSan are ~10x slower: ~4 s instead of ~0.5 s
#else
constexpr int kTriples = 200000;
#endif

// Example-like brackets (CCW), in part units.
std::vector<std::vector<Vec2>> Brackets() {
  return {
      // L-bracket
      {{0, 0}, {60, 0}, {60, 12}, {12, 12}, {12, 45}, {0, 45}},
      // U-channel
      {{0, 0}, {50, 0}, {50, 30}, {38, 30}, {38, 10}, {12, 10}, {12, 30}, {0, 30}},
      // T-bracket
      {{20, 0}, {34, 0}, {34, 30}, {54, 30}, {54, 42}, {0, 42}, {0, 30}, {20, 30}},
      // Z-bracket with a chamfer
      {{0, 0}, {40, 0}, {40, 10}, {18, 10}, {18, 30}, {44, 30}, {44, 40}, {4, 40}, {6, 10},
       {0, 6}},
  };
}

std::vector<Vec2> RandomStar(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> count(3, 24);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = count(rng);
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(unit(rng) * 2 * std::numbers::pi);
  std::sort(angles.begin(), angles.end());
  const bool convexish = unit(rng) < 0.3;
  std::vector<Vec2> v;
  for (double a : angles) {
    const double r = 40 * (convexish ? 1.0 : 0.35 + 0.65 * unit(rng));
    v.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return v;
}

// Random grasp pose on the nominal outline: a boundary point, an approach within 70 degrees of
// the inward normal, either side.
Grasp RandomPose(const Polygon& outline, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t n = outline.size();
  const std::size_t e = std::min(n - 1, static_cast<std::size_t>(unit(rng) * static_cast<double>(n)));
  const Vec2 a = outline.vertex(e), b = outline.vertex(e + 1);
  Grasp g;
  g.edge = static_cast<int>(e);
  g.p_P = a + (0.05 + 0.9 * unit(rng)) * (b - a);
  const Vec2 inward = LeftPerp((b - a).normalized());
  g.phi = (unit(rng) - 0.5) * 2 * (70.0 * std::numbers::pi / 180.0);
  if (unit(rng) < 0.15) g.phi = 0;
  // Positive phi is clockwise from the inward normal.
  const double c = std::cos(-g.phi), s = std::sin(-g.phi);
  g.a_P = Vec2(c * inward.x() - s * inward.y(), s * inward.x() + c * inward.y());
  g.side = unit(rng) < 0.5 ? +1 : -1;
  return g;
}

struct Tally {
  int triples = 0, successes = 0;
  std::map<std::string, int> by_outcome;  // "push:<failure>", "closure:<failure>", "ok:<mode>"
};

void Record(const GraspTrace& trace, Tally* tally) {
  ++tally->triples;
  if (trace.success) {
    ++tally->successes;
    for (const auto& sample : trace.closure) {
      ++tally->by_outcome[std::string("ok:") + ToString(sample.closure.mode)];
    }
    if (trace.push.slip) ++tally->by_outcome["ok:slip_push"];
    return;
  }
  if (trace.stage == GraspTrace::Stage::kFirstContact) {
    ++tally->by_outcome["first_contact:none"];
  } else if (trace.stage == GraspTrace::Stage::kPush) {
    ++tally->by_outcome[std::string("push:") + ToString(trace.push.failure)];
  } else {
    const auto& bad = trace.closure[static_cast<std::size_t>(trace.failing_sample)];
    ++tally->by_outcome[std::string("closure:") + ToString(bad.closure.failure)];
    if (trace.push.slip) ++tally->by_outcome["closure:after_slip_push"];
  }
}

TEST(GraspEvaluatorTest, FastPathMatchesReferenceOnRandomTriples) {
  std::mt19937_64 rng(0x5eed2026);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto brackets = Brackets();
  Tally tally;
  int mismatches = 0;
  int part_index = 0;
  std::uint64_t built = 0;
  while (tally.triples < kTriples) {
    const bool use_bracket = part_index % 3 == 0;
    const std::vector<Vec2> outline =
        use_bracket ? brackets[static_cast<std::size_t>(part_index / 3) % brackets.size()]
                    : RandomStar(rng);
    ++part_index;
    Result<Part> part = MakePart("random", outline, std::nullopt);
    if (!part.ok()) continue;
    const double r_max = part->outline.MaxRadius();
    const double sigma = r_max * (0.002 + 0.03 * unit(rng));
    const ToleranceModel tolerance =
        ToleranceModel::Isotropic(part->outline.size(), sigma, sigma * (1 + 2 * unit(rng)));
    const PerturbationSampler sampler(*part, tolerance, rng());
    // Both mechanics models, alternating by part.
    const Gripper gripper{part->outline.Diameter() * (0.1 + 0.4 * unit(rng)),
                          unit(rng) < 0.1 ? 0.0 : 0.1 + 0.9 * unit(rng),
                          part_index % 2 == 0 ? MechanicsModel::kDefault
                                              : MechanicsModel::kPaper};

    std::vector<Grasp> grasps;
    CandidateParams params;
    params.density = 1.0 + 2 * unit(rng);
    params.angles = EvenAngles(5, 15.0 * std::numbers::pi / 180.0);
    params.both_sides_at_zero = unit(rng) < 0.5;
    Result<std::vector<Grasp>> candidates = GenerateCandidates(*part, params);
    ASSERT_TRUE(candidates.ok()) << candidates.status().message();
    grasps = *candidates;
    for (int k = 0; k < 20; ++k) grasps.push_back(RandomPose(part->outline, rng));

    GraspEvaluator evaluator(gripper);
    PerturbedPart perturbed;
    for (std::uint64_t k = 0; k < 6 && tally.triples < kTriples; ++k) {
      if (k == 0 && use_bracket) {
        // The nominal bracket itself: axis-parallel edges, exact ties and flush contacts.
        perturbed.v_P = part->outline.vertices();
        perturbed.p_PC = part->p_PC;
      } else if (sampler.Sample(k, &perturbed) != PerturbationStatus::kValid) {
        continue;
      }
      evaluator.Reset(perturbed);
      for (const Grasp& grasp : grasps) {
        const bool fast = evaluator.Succeeds(grasp);
        const GraspTrace trace = ExplainGrasp(perturbed, grasp, gripper);
        const bool reference = GraspSucceedsReference(perturbed, grasp, gripper);
        ASSERT_EQ(trace.success, reference);
        if (fast != reference) {
          ++mismatches;
          ADD_FAILURE() << "part " << part_index << " k " << k << " grasp p=("
                        << grasp.p_P.x() << ", " << grasp.p_P.y() << ") phi " << grasp.phi
                        << " side " << grasp.side << ": fast " << fast << " reference "
                        << reference << " (" << trace.verdict << ")";
          if (mismatches > 10) return;
        }
        if (trace.push.ok) {
          // The trace covers the whole range in order and its verdict is all of its samples.
          ASSERT_FALSE(trace.closure.empty());
          ASSERT_EQ(trace.closure.front().t, trace.push.jaw.t_lo);
          ASSERT_EQ(trace.closure.back().t, trace.push.jaw.t_hi);
          bool all_close = true;
          for (std::size_t i = 0; i < trace.closure.size(); ++i) {
            if (i > 0) {
              // Equal only for the midpoint of breakpoints one ulp apart.
              ASSERT_LE(trace.closure[i - 1].t, trace.closure[i].t);
            }
            all_close = all_close && trace.closure[i].closure.ok();
          }
          ASSERT_EQ(all_close, trace.success);
        }
        Record(trace, &tally);
      }
    }
    built += evaluator.intervals_built();
  }
  std::string summary;
  for (const auto& [key, count] : tally.by_outcome) {
    summary += key + "=" + std::to_string(count) + " ";
  }
  std::printf("triples %d successes %d intervals built %llu\n%s\n", tally.triples,
              tally.successes, static_cast<unsigned long long>(built), summary.c_str());
  EXPECT_EQ(mismatches, 0);
  EXPECT_GE(tally.triples, kTriples);
  // Not vacuous: successes through every closure mode, and every major failure kind.
  const auto count = [&](const std::string& key) {
    const auto it = tally.by_outcome.find(key);
    return it == tally.by_outcome.end() ? 0 : it->second;
  };
  EXPECT_GT(tally.successes, tally.triples / 50);
  EXPECT_GT(tally.triples - tally.successes, tally.triples / 10);
  EXPECT_GT(count("ok:friction"), 100);
  EXPECT_GT(count("ok:convex_vertex"), 100);
  EXPECT_GT(count("ok:slip"), 10);
  EXPECT_GT(count("ok:slip_push"), 10);
  EXPECT_GT(count("closure:friction_line_misses_support"), 10);
  EXPECT_GT(count("closure:vertex_not_opposite"), 10);
  EXPECT_GT(count("closure:slip_end_fails") + count("closure:slip_blocked"), 10);
  EXPECT_GT(count("closure:after_slip_push"), 10);
  EXPECT_GT(count("push:rotates-away"), 10);
  EXPECT_GT(count("push:com-not-covered"), 10);
  EXPECT_GT(count("push:slip-range-fails"), 10);
}

// The default model is the paper's with rules that only take successes away (no slip closure,
// the friction margin, the slide overshoot and the rotation check where it may stop, the
// sticking slide, rules 2c and 2d): on the random triples of FastPathMatchesReferenceOnRandomTriples (same generator),
// each grasp evaluated under both models with the same w and mu, the default never succeeds
// where the paper fails. (Fast path; it matches the reference by the test above.) Not vacuous:
// both succeed often, and the paper alone succeeds through each of those rules somewhere.
TEST(GraspEvaluatorTest, DefaultModelSucceedsOnlyWherePaperDoesOnRandomTriples) {
  std::mt19937_64 rng(0x5eed2026);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto brackets = Brackets();
  int triples = 0, both = 0, paper_only = 0, default_only = 0;
  std::map<std::string, int> paper_only_by;
  int part_index = 0;
  while (triples < kTriples) {
    const bool use_bracket = part_index % 3 == 0;
    const std::vector<Vec2> outline =
        use_bracket ? brackets[static_cast<std::size_t>(part_index / 3) % brackets.size()]
                    : RandomStar(rng);
    ++part_index;
    Result<Part> part = MakePart("random", outline, std::nullopt);
    if (!part.ok()) continue;
    const double r_max = part->outline.MaxRadius();
    const double sigma = r_max * (0.002 + 0.03 * unit(rng));
    const ToleranceModel tolerance =
        ToleranceModel::Isotropic(part->outline.size(), sigma, sigma * (1 + 2 * unit(rng)));
    const PerturbationSampler sampler(*part, tolerance, rng());
    const double w = part->outline.Diameter() * (0.1 + 0.4 * unit(rng));
    const double mu = unit(rng) < 0.1 ? 0.0 : 0.1 + 0.9 * unit(rng);
    const Gripper paper{w, mu, MechanicsModel::kPaper};
    const Gripper def{w, mu, MechanicsModel::kDefault};
    CandidateParams params;
    params.density = 1.0 + 2 * unit(rng);
    params.angles = EvenAngles(5, 15.0 * std::numbers::pi / 180.0);
    params.both_sides_at_zero = unit(rng) < 0.5;
    Result<std::vector<Grasp>> candidates = GenerateCandidates(*part, params);
    ASSERT_TRUE(candidates.ok()) << candidates.status().message();
    std::vector<Grasp> grasps = *candidates;
    for (int k = 0; k < 20; ++k) grasps.push_back(RandomPose(part->outline, rng));

    GraspEvaluator eval_paper(paper), eval_default(def);
    PerturbedPart perturbed;
    for (std::uint64_t k = 0; k < 6 && triples < kTriples; ++k) {
      if (k == 0 && use_bracket) {
        perturbed.v_P = part->outline.vertices();
        perturbed.p_PC = part->p_PC;
      } else if (sampler.Sample(k, &perturbed) != PerturbationStatus::kValid) {
        continue;
      }
      eval_paper.Reset(perturbed);
      eval_default.Reset(perturbed);
      for (const Grasp& grasp : grasps) {
        ++triples;
        const bool p = eval_paper.Succeeds(grasp);
        const bool d = eval_default.Succeeds(grasp);
        both += p && d;
        if (d && !p) {
          ++default_only;
          if (default_only <= 10) {
            ADD_FAILURE() << "part " << part_index << " k " << k << " grasp p=("
                          << grasp.p_P.x() << ", " << grasp.p_P.y() << ") phi " << grasp.phi
                          << " side " << grasp.side << ": default succeeds, paper fails ("
                          << ExplainGrasp(perturbed, grasp, paper).verdict << ")";
          }
        }
        if (p && !d) {
          ++paper_only;
          const GraspTrace t = ExplainGrasp(perturbed, grasp, def);
          ++paper_only_by[t.push.ok ? "closure" : std::string("push:") + ToString(t.push.failure)];
        }
      }
    }
  }
  std::string summary;
  for (const auto& [key, count] : paper_only_by) summary += key + "=" + std::to_string(count) + " ";
  std::printf("triples %d both %d paper_only %d default_only %d\npaper only: %s\n", triples, both,
              paper_only, default_only, summary.c_str());
  EXPECT_EQ(default_only, 0);
  EXPECT_GT(both, triples / 50);
  EXPECT_GT(paper_only_by["closure"], 10);
  EXPECT_GT(paper_only_by["push:slip-not-guaranteed"], 10);
}

// An MPEG-7-like silhouette of n vertices: a star-shaped blob r(theta) with a few random
// harmonics (concavities of several scales) and 1% radial jitter, CCW.
std::vector<Vec2> Silhouette(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double amp[7], phase[7];
  for (int k = 2; k <= 6; ++k) {
    amp[k] = (0.05 + 0.25 * unit(rng)) / k;
    phase[k] = 2 * std::numbers::pi * unit(rng);
  }
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * (i + 0.3 * unit(rng)) / n;
    double r = 1;
    for (int k = 2; k <= 6; ++k) r += amp[k] * std::cos(k * t + phase[k]);
    r *= 50 * (1 + 0.01 * (unit(rng) - 0.5));
    v.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  return v;
}

// The fast path (boundary boxes for f_C and the push's searches, closure intervals) against
// the reference on 100-1,000-vertex silhouettes, perturbed, with configuration-3-like
// candidates and random poses; f_C's result is compared field by field too.
TEST(GraspEvaluatorTest, FastPathMatchesReferenceOnLargeOutlines) {
  std::mt19937_64 rng(0x1a79e);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
#ifdef TOLGRASP_SANITIZED
  constexpr int kLargeTriples = 6000;
#else
  constexpr int kLargeTriples = 40000;
#endif
  int triples = 0, successes = 0, mismatches = 0, contact_mismatches = 0;
  std::uint64_t boxes = 0;
  const int sizes[] = {100, 1000, 160, 400, 110};
  for (int part_index = 0; triples < kLargeTriples; ++part_index) {
    const int n = sizes[part_index % 5];
    Result<Part> part = MakePart("silhouette", Silhouette(n, rng), std::nullopt);
    ASSERT_TRUE(part.ok()) << part.status().message();
    const double r_max = part->outline.MaxRadius();
    const double sigma = r_max * (n >= 400 ? 0.0005 : 0.003) * (0.5 + unit(rng));
    const PerturbationSampler sampler(*part, ToleranceModel::Isotropic(static_cast<std::size_t>(n), sigma, sigma), rng());
    const Gripper gripper{part->outline.Diameter() * (0.1 + 0.3 * unit(rng)),
                          0.2 + 0.8 * unit(rng),
                          part_index % 2 == 0 ? MechanicsModel::kDefault : MechanicsModel::kPaper};
    CandidateParams params;
    params.filter_fraction = 0.09;
    params.density = 4;
    params.angles = EvenAngles(15, 15.0 * std::numbers::pi / 180.0);
    params.both_sides_at_zero = part_index % 3 == 0;
    Result<std::vector<Grasp>> candidates = GenerateCandidates(*part, params);
    ASSERT_TRUE(candidates.ok()) << candidates.status().message();
    std::vector<Grasp> grasps = *candidates;
    for (int k = 0; k < 10; ++k) grasps.push_back(RandomPose(part->outline, rng));
    GraspEvaluator evaluator(gripper);
    PerturbedPart perturbed;
    for (std::uint64_t k = 0; k < 3 && triples < kLargeTriples; ++k) {
      if (k == 0) {
        perturbed.v_P = part->outline.vertices();
        perturbed.p_PC = part->p_PC;
      } else if (sampler.Sample(k, &perturbed) != PerturbationStatus::kValid) {
        continue;
      }
      evaluator.Reset(perturbed);
      for (const Grasp& grasp : grasps) {
        const FirstContact fast_contact = evaluator.FirstContactOf(grasp);
        const FirstContact ref_contact = FindFirstContact(perturbed.v_P, grasp, gripper.width);
        const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
        if (fast_contact.kind != ref_contact.kind || fast_contact.edge != ref_contact.edge ||
            fast_contact.vertex != ref_contact.vertex ||
            bits(fast_contact.travel) != bits(ref_contact.travel) ||
            bits(fast_contact.u) != bits(ref_contact.u) ||
            bits(fast_contact.q_P.x()) != bits(ref_contact.q_P.x()) ||
            bits(fast_contact.q_P.y()) != bits(ref_contact.q_P.y())) {
          ++contact_mismatches;
        }
        const bool fast = evaluator.Succeeds(grasp);
        const bool reference = GraspSucceedsReference(perturbed, grasp, gripper);
        ++triples;
        successes += reference ? 1 : 0;
        if (fast != reference && ++mismatches <= 10) {
          ADD_FAILURE() << "n " << n << " part " << part_index << " k " << k << ": fast "
                        << fast << " reference " << reference;
        }
      }
    }
    boxes += evaluator.boxes_built();
  }
  std::printf("large outlines: triples %d successes %d boxes %llu\n", triples, successes,
              static_cast<unsigned long long>(boxes));
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(contact_mismatches, 0);
  EXPECT_GT(successes, triples / 50);
  EXPECT_GT(boxes, 10u);  // the boundary-box path really ran
}

// The cache is per perturbation: after Reset on a different part the answers follow the new
// part, and a grasp evaluated twice gives the same answer.
TEST(GraspEvaluatorTest, ResetInvalidatesCache) {
  const std::vector<Vec2> box = {{0, 0}, {40, 0}, {40, 20}, {0, 20}};
  const std::vector<Vec2> wedge = {{0, 0}, {40, 0}, {40, 60}, {0, 20}};
  Result<Part> part = MakePart("box", box, std::nullopt);
  ASSERT_TRUE(part.ok());
  CandidateParams params;
  params.angles = EvenAngles(3, 10.0 * std::numbers::pi / 180.0);
  Result<std::vector<Grasp>> grasps = GenerateCandidates(*part, params);
  ASSERT_TRUE(grasps.ok());
  // The paper model: the wedge's 45 degree top closes only by slip closure, which the default
  // model never credits (rule 2b), and the parts must disagree somewhere.
  const Gripper gripper{10, 0.3, MechanicsModel::kPaper};
  PerturbedPart a, b;
  a.v_P = box;
  a.p_PC = Vec2(20, 10);
  b.v_P = wedge;
  b.p_PC = Vec2(25, 20);
  GraspEvaluator evaluator(gripper);
  int differ = 0;
  for (int round = 0; round < 3; ++round) {
    for (const PerturbedPart* p : {&a, &b}) {
      evaluator.Reset(*p);
      for (const Grasp& g : *grasps) {
        const bool reference = GraspSucceedsReference(*p, g, gripper);
        EXPECT_EQ(evaluator.Succeeds(g), reference);
        EXPECT_EQ(evaluator.Succeeds(g), reference);
        if (p == &a && reference != GraspSucceedsReference(b, g, gripper)) ++differ;
      }
    }
  }
  EXPECT_GT(differ, 0);  // the two parts really disagree on some grasps
}

// Boundary grasps (zero tolerance). Rectangle 40 x 20, C = (20, 10), w = 10, mu = 0.7. A flush
// grasp from below at p = (10, 0) with the jaw over x in [10, 20] has C's foot exactly on the
// support's end: com-not-covered; shifted by +2e-9 w it covers C by 1e-9 w more than the margin
// and closes on the flush top: a boundary grasp. At p = (12, 0) the foot is 2 = 0.2 w inside:
// not a boundary, success.
TEST(GraspEvaluatorTest, BoundaryGraspsAreFlaggedAndCountedAsFailures) {
  PerturbedPart box;
  box.v_P = {{0, 0}, {40, 0}, {40, 20}, {0, 20}};
  box.p_PC = Vec2(20, 10);
  const Gripper gripper{10, 0.7};
  Grasp tie;
  tie.p_P = Vec2(10, 0);
  tie.a_P = Vec2(0, 1);
  tie.side = -1;  // jaw along -LeftPerp(a) = +x
  EXPECT_FALSE(GraspSucceedsReference(box, tie, gripper));
  EXPECT_TRUE(OnBoundary(box, tie, gripper));
  Grasp clear = tie;
  clear.p_P = Vec2(12, 0);
  EXPECT_TRUE(GraspSucceedsReference(box, clear, gripper));
  EXPECT_FALSE(OnBoundary(box, clear, gripper));
  // A zero-tolerance plan of the L-bracket: flagged grasps get no success, the others their
  // nominal verdict on every perturbation; some flagged grasps succeed nominally.
  const std::vector<Vec2> l = {{0, 0}, {60, 0}, {60, 12}, {12, 12}, {12, 45}, {0, 45}};
  Result<Part> part = MakePart("l", l, std::nullopt);
  ASSERT_TRUE(part.ok());
  CandidateParams params;
  params.density = 6;
  params.angles = EvenAngles(5, 15.0 * std::numbers::pi / 180.0);
  JobModel job{*part, ToleranceModel::Isotropic(l.size(), 0.0, 0.0),
               Gripper{DefaultGripperWidth(part->outline.Diameter()), 0.7},
               GenerateCandidates(*part, params).value(), 1};
  const std::vector<bool> flagged = BoundaryCandidates(job);
  std::vector<std::uint32_t> active(job.candidates.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = static_cast<std::uint32_t>(i);
  Result<ShardCounts> counts = EvaluateShard(job, {0, 3}, active, 1, nullptr, {});
  ASSERT_TRUE(counts.ok());
  const PerturbedPart nominal{part->outline.vertices(), part->p_PC};
  int flagged_successes = 0;
  for (std::size_t i = 0; i < active.size(); ++i) {
    const bool nominal_ok = GraspSucceedsReference(nominal, job.candidates[i], job.gripper);
    if (flagged[i]) {
      EXPECT_EQ(counts->successes[i], 0u) << "candidate " << i;
      flagged_successes += nominal_ok ? 1 : 0;
    } else {
      EXPECT_EQ(counts->successes[i], nominal_ok ? 3u : 0u) << "candidate " << i;
    }
  }
  EXPECT_GT(flagged_successes, 0);
  // A toleranced job flags nothing.
  job.tolerance = ToleranceModel::Isotropic(l.size(), 0.1, 0.1);
  const std::vector<bool> none = BoundaryCandidates(job);
  EXPECT_EQ(std::count(none.begin(), none.end(), true), 0);
}

// Explain: a box grasped square on its long side succeeds by friction closure at a single
// placement; the trace names every stage.
TEST(GraspEvaluatorTest, ExplainBox) {
  PerturbedPart box;
  box.v_P = {{0, 0}, {40, 0}, {40, 20}, {0, 20}};
  box.p_PC = Vec2(20, 10);
  Grasp g;
  g.p_P = Vec2(15, 0);
  g.a_P = Vec2(0, 1);
  g.side = -1;  // jaw_dir = -LeftPerp(a) = +x: covers [15, 25] from (15, 0), C's foot is 20
  g.edge = 0;
  const Gripper gripper{10, 0.5};
  const GraspTrace trace = ExplainGrasp(box, g, gripper);
  EXPECT_TRUE(trace.success) << trace.verdict;
  EXPECT_EQ(trace.stage, GraspTrace::Stage::kSuccess);
  EXPECT_EQ(trace.first_contact.kind, FirstContact::Kind::kFlush);
  EXPECT_TRUE(trace.push.ok);
  EXPECT_EQ(trace.push.jaw.edge, 0);
  ASSERT_FALSE(trace.closure.empty());
  EXPECT_EQ(trace.closure[0].closure.mode, ClosureMode::kFriction);
  EXPECT_EQ(trace.closure[0].closure.contact.feature, 2);
  EXPECT_EQ(trace.failing_sample, -1);
  // Shifted so the jaw no longer covers C's foot: the push fails and the trace says so.
  g.p_P = Vec2(2, 0);  // covers [2, 12]: misses C's foot
  const GraspTrace miss = ExplainGrasp(box, g, gripper);
  EXPECT_FALSE(miss.success);
  EXPECT_NE(miss.stage, GraspTrace::Stage::kSuccess);
  EXPECT_FALSE(miss.verdict.empty());
}

}  // namespace
}  // namespace tolgrasp
