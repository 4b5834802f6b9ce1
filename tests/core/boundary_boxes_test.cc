// BoundaryBoxes: f_C through the boxes (FindFirstContact(boxes, ...)) must equal the O(n)
// walk FindFirstContact(v, ...) bit for bit -- kind, edge, vertex, contact point, travel, u
// and the flush section -- on random star-shaped non-convex outlines of 3-1,000 vertices
// (perturbed and not), on axis-parallel outlines full of exact ties, and on the candidate
// grasps of real parameter sets, including the flush phi = 0 poses.
#include "core/boundary_boxes.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/candidates.h"
#include "core/first_contact.h"
#include "core/gripper.h"
#include "core/part.h"
#include "core/perturbation.h"
#include "core/tolerance.h"

namespace tolgrasp {
namespace {

bool Same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Empty string when equal, else what differs.
std::string Diff(const FirstContact& fast, const FirstContact& ref) {
  std::string d;
  if (fast.kind != ref.kind) d += std::string(" kind ") + ToString(fast.kind) + "/" + ToString(ref.kind);
  if (fast.edge != ref.edge) d += " edge " + std::to_string(fast.edge) + "/" + std::to_string(ref.edge);
  if (fast.vertex != ref.vertex) {
    d += " vertex " + std::to_string(fast.vertex) + "/" + std::to_string(ref.vertex);
  }
  if (!Same(fast.q_P.x(), ref.q_P.x()) || !Same(fast.q_P.y(), ref.q_P.y())) d += " q_P";
  if (!Same(fast.travel, ref.travel)) d += " travel";
  if (!Same(fast.u, ref.u)) d += " u";
  if (!Same(fast.u_lo, ref.u_lo) || !Same(fast.u_hi, ref.u_hi)) d += " u_lo/u_hi";
  return d;
}

// Star-shaped about the origin, CCW, non-convex (radii vary by up to 65%), n vertices.
std::vector<Vec2> RandomStar(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i) {
    const double ang = 2 * std::numbers::pi * (i + 0.1 + 0.8 * unit(rng)) / n;
    const double rad = 40 * (0.35 + 0.65 * unit(rng));
    v.emplace_back(rad * std::cos(ang), rad * std::sin(ang));
  }
  return v;
}

// A plate with `teeth` rectangular notches on top and bottom: axis-parallel, integer
// coordinates, so many vertices share a travel exactly and corners sit exactly on vertices.
std::vector<Vec2> DoubleComb(int teeth) {
  std::vector<Vec2> v;
  for (int i = 0; i < teeth; ++i) {  // bottom, left to right
    v.push_back({4.0 * i, 0});
    v.push_back({4.0 * i + 2, 0});
    v.push_back({4.0 * i + 2, 3});
    v.push_back({4.0 * i + 4, 3});
  }
  v.push_back({4.0 * teeth, 10});
  for (int i = teeth - 1; i >= 0; --i) {  // top, right to left
    v.push_back({4.0 * i + 3, 10});
    v.push_back({4.0 * i + 3, 7});
    v.push_back({4.0 * i + 1, 7});
    v.push_back({4.0 * i + 1, 10});
  }
  v.push_back({0, 10});
  return v;
}

struct Stats {
  int queries = 0, mismatches = 0;
  std::map<std::string, int> kinds;
};

void Check(const BoundaryBoxes& boxes, std::span<const Vec2> v, const Grasp& g, double w,
           Stats* stats, const std::string& where) {
  const FirstContact ref = FindFirstContact(v, g, w);
  const FirstContact fast = FindFirstContact(boxes, g, w);
  ++stats->queries;
  ++stats->kinds[ToString(ref.kind)];
  const std::string d = Diff(fast, ref);
  if (!d.empty()) {
    ++stats->mismatches;
    if (stats->mismatches <= 10) {
      ADD_FAILURE() << where << ": p=(" << g.p_P.x() << ", " << g.p_P.y() << ") a=("
                    << g.a_P.x() << ", " << g.a_P.y() << ") side " << g.side << " w " << w
                    << ":" << d;
    }
  }
}

TEST(BoundaryBoxesTest, MatchesWalkOnRandomStarOutlines) {
  std::mt19937_64 rng(0xe17e10);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Stats stats;
  BoundaryBoxes boxes;
  const int sizes[] = {3, 5, 24, 25, 40, 100, 101, 250, 1000};
  for (int trial = 0; trial < 120; ++trial) {
    const int n = sizes[trial % 9];
    std::vector<Vec2> v = RandomStar(n, rng);
    if (trial % 2 == 1) {  // a perturbation: vertices moved by Gaussians (0.5% of the radius)
      for (Vec2& p : v) p += Vec2(0.2 * gauss(rng), 0.2 * gauss(rng));
    }
    boxes.Build(v);
    for (int dir = 0; dir < 6; ++dir) {
      const double ang = 2 * std::numbers::pi * unit(rng);
      const Vec2 a(std::cos(ang), std::sin(ang));
      for (int q = 0; q < 60; ++q) {
        Grasp g;
        g.a_P = a;
        // The nominal contact edge only orders the search (any value, even out of range).
        g.edge = static_cast<int>(unit(rng) * (n + 2)) - 1;
        g.side = unit(rng) < 0.5 ? 1 : -1;
        // Corner anywhere across the part's lateral extent, from outside or inside.
        g.p_P = (unit(rng) - 0.5) * 100 * LeftPerp(a) + (unit(rng) - 0.7) * 100 * a;
        if (q % 5 == 0) g.p_P = v[static_cast<std::size_t>(unit(rng) * n) % v.size()];
        const double w = q % 7 == 0 ? 1e-3 : 100 * unit(rng) * unit(rng);
        Check(boxes, v, g, w, &stats, "star n=" + std::to_string(n));
      }
    }
  }
  EXPECT_EQ(stats.mismatches, 0);
  EXPECT_GT(stats.queries, 40000);
  // Not vacuous: every contact kind except flush occurs often.
  EXPECT_GT(stats.kinds["corner-on-edge"], 2000);
  EXPECT_GT(stats.kinds["vertex-on-face"], 2000);
  EXPECT_GT(stats.kinds["none"], 100);
}

// Axis-parallel outlines: exact ties of travel between many vertices and edges, corners
// exactly on vertex lines (lat = 0 or w), flush contacts. The walk's first-found choice must
// be reproduced.
TEST(BoundaryBoxesTest, MatchesWalkOnExactTies) {
  Stats stats;
  BoundaryBoxes boxes;
  const std::vector<Vec2> comb = DoubleComb(12);  // 98 vertices
  boxes.Build(comb);
  for (const Vec2& a : {Vec2(0, 1), Vec2(0, -1), Vec2(1, 0), Vec2(-1, 0),
                        Vec2(std::sqrt(0.5), std::sqrt(0.5))}) {
    for (int x = -4; x <= 56; ++x) {
      for (const double w : {1.0, 2.0, 3.0, 4.0, 6.5, 8.0, 20.0}) {
        for (const int side : {1, -1}) {
          Grasp g;
          g.a_P = a;
          g.side = side;
          // Integer lateral positions: corners on vertex lines; start well outside.
          g.p_P = static_cast<double>(x) * LeftPerp(a) - 30 * a;
          g.edge = (x + 40) % 98;
          Check(boxes, comb, g, w, &stats, "comb");
          g.p_P = (x + 0.5) * LeftPerp(a) - 30 * a;
          Check(boxes, comb, g, w, &stats, "comb half");
        }
      }
    }
  }
  EXPECT_EQ(stats.mismatches, 0);
  EXPECT_GT(stats.kinds["flush"], 500);
  EXPECT_GT(stats.kinds["vertex-on-face"], 300);
}

// The candidate grasps of real parameter sets on nominal and perturbed outlines (the order
// and directions EvaluateShard uses): phi = 0 poses are flush on the nominal part.
TEST(BoundaryBoxesTest, MatchesWalkOnCandidateGrasps) {
  std::mt19937_64 rng(20261221);
  Stats stats;
  BoundaryBoxes boxes;
  const std::vector<std::vector<Vec2>> outlines = {DoubleComb(8), RandomStar(100, rng),
                                                   RandomStar(400, rng)};
  for (const auto& outline : outlines) {
    Result<Part> part = MakePart("p", outline, std::nullopt);
    ASSERT_TRUE(part.ok()) << part.status().message();
    CandidateParams params;
    params.filter_fraction = 0.09;
    params.density = 6;
    params.angles = EvenAngles(7, 15.0 * std::numbers::pi / 180.0);
    params.both_sides_at_zero = true;
    Result<std::vector<Grasp>> grasps = GenerateCandidates(*part, params);
    ASSERT_TRUE(grasps.ok());
    const double w = DefaultGripperWidth(part->outline.Diameter());
    const double sigma = 0.01 * part->outline.MaxRadius();
    const PerturbationSampler sampler(*part, ToleranceModel::Isotropic(outline.size(), sigma, sigma),
                                      7);
    PerturbedPart perturbed;
    for (std::uint64_t k = 0; k < 4; ++k) {
      if (k == 0) {
        perturbed.v_P = part->outline.vertices();
      } else if (sampler.Sample(k, &perturbed) != PerturbationStatus::kValid) {
        continue;
      }
      boxes.Build(perturbed.v_P);
      for (const Grasp& g : *grasps) {
        Check(boxes, perturbed.v_P, g, w, &stats, "candidates k=" + std::to_string(k));
      }
    }
  }
  EXPECT_EQ(stats.mismatches, 0);
  EXPECT_GT(stats.kinds["flush"], 50);
  EXPECT_GT(stats.kinds["corner-on-edge"], 1000);
}

}  // namespace
}  // namespace tolgrasp
