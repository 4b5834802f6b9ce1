#include "analysis/bound.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include "analysis/bound_search.h"
#include "core/format.h"
#include "core/quality.h"

namespace tolgrasp::analysis {
namespace {

// A cap below 1e-6 r_max is below any manufacturing tolerance (and a denormal one would stall
// the bisection); above 1000 r_max every sample is a scribble and sigma^2 overflows nothing yet.
constexpr double kMinSigmaCapFraction = 1e-6;
constexpr double kMaxSigmaCapFraction = 1e3;

// Where a sigma has no natural start (the part's own tolerance of the group is zero), start
// at this fraction of r_max: about the paper's tolerances on its parts.
constexpr double kZeroToleranceStartFraction = 0.01;

Status Invalid(const std::string& field, const std::string& problem, const std::string& value) {
  return Status::InvalidArgument(field + ": " + problem + ", got " + value);
}

// One curve being searched and sampled: a group for the grasp, or the `all` group re-planned.
struct Track {
  ToleranceGroup group;
  bool replanned = false;
  std::string name;
  std::unique_ptr<BoundSearch> search;
  std::map<double, v1::BoundPoint> points;  // by sigma
  std::uint64_t evaluations = 0;
  std::uint32_t replanned_best_at_bound = 0;
  std::map<double, std::uint32_t> best_by_sigma;  // replanned: g* at each sigma
};

v1::BoundPoint MakePoint(double sigma, std::uint64_t successes, std::uint64_t trials,
                         double confidence, bool searched) {
  v1::BoundPoint p;
  p.set_sigma(sigma);
  p.set_q(QualityEstimate(successes, trials));
  p.set_q_lower(ClopperPearsonLower(successes, trials, confidence));
  p.set_q_upper(ClopperPearsonUpper(successes, trials, confidence));
  p.set_successes(successes);
  p.set_trials(trials);
  p.set_searched(searched);
  return p;
}

}  // namespace

double ClopperPearsonUpper(std::uint64_t successes, std::uint64_t trials, double confidence) {
  if (trials == 0 || successes > trials) return 1.0;
  return 1.0 - ClopperPearsonLower(trials - successes, trials, confidence);
}

v1::JobSpec SingleGraspJob(const ResolvedJob& base, const v1::GraspPose& grasp,
                           const v1::Tolerance& tolerance) {
  v1::JobSpec job = base.spec;
  *job.mutable_part()->mutable_tolerance() = tolerance;
  job.clear_grasps();
  *job.add_grasps() = grasp;
  job.clear_perturbations_per_round();
  job.set_perturbations(base.spec.perturbations());
  job.mutable_convergence()->set_enabled(false);
  job.set_trace(false);
  return job;
}

Result<v1::BoundResult> RunBound(const v1::JobSpec& base_spec, const BoundOptions& options,
                                 JobRunner& runner) {
  const auto start_time = std::chrono::steady_clock::now();
  if (!std::isfinite(options.quality_threshold) || options.quality_threshold <= 0 ||
      options.quality_threshold > 1) {
    return Invalid("quality", "must be a threshold on Q in (0, 1]",
                   FormatDouble(options.quality_threshold));
  }
  if (!std::isfinite(options.relative_precision) || options.relative_precision <= 0 ||
      options.relative_precision >= 0.5) {
    return Invalid("relative_precision", "must be in (0, 0.5)",
                   FormatDouble(options.relative_precision));
  }
  if (options.grid_points < 2 || options.grid_points > 1000) {
    return Invalid("grid_points", "must be in [2, 1000]", std::to_string(options.grid_points));
  }
  if (options.groups.empty()) return Invalid("groups", "must name at least one group", "none");
  Result<ResolvedJob> resolved = ResolveJob(base_spec);
  if (!resolved.ok()) return resolved.status();
  const ResolvedJob& base = *resolved;
  const double r_max = base.model.part.outline.MaxRadius();
  const double cap = options.sigma_cap > 0 ? options.sigma_cap : kDefaultSigmaCapFraction * r_max;
  if (!std::isfinite(options.sigma_cap) || options.sigma_cap < 0 ||
      (options.sigma_cap > 0 && (options.sigma_cap < kMinSigmaCapFraction * r_max ||
                                 options.sigma_cap > kMaxSigmaCapFraction * r_max))) {
    return Invalid("sigma_cap",
                   "must be 0 (half of r_max) or in [" + FormatDouble(kMinSigmaCapFraction * r_max) +
                       ", " + FormatDouble(kMaxSigmaCapFraction * r_max) +
                       "] part units (1e-6 to 1000 r_max)",
                   FormatDouble(options.sigma_cap));
  }
  const double confidence = base.spec.confidence();
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };

  v1::BoundResult out;
  out.set_part_name(base.spec.part().name());
  *out.mutable_job() = base.spec;
  out.set_quality_threshold(options.quality_threshold);
  out.set_sigma_cap(cap);
  out.set_relative_precision(options.relative_precision);
  out.set_runner(runner.name());
  std::uint64_t evaluations = 0;
  std::uint32_t jobs = 0;

  // The grasp: given, or g* of the base job at the part's own tolerance.
  std::uint32_t grasp_index = 0;
  if (options.grasp) {
    if (*options.grasp >= base.model.candidates.size()) {
      return Invalid("grasp", "must be a candidate index below " +
                                  std::to_string(base.model.candidates.size()),
                     std::to_string(*options.grasp));
    }
    grasp_index = *options.grasp;
  } else {
    say("planning the part at its own tolerance for g*");
    Result<v1::PlanResult> plan = RunOne(runner, base.spec);
    if (!plan.ok()) return plan.status();
    evaluations += plan->evaluations();
    ++jobs;
    grasp_index = plan->best();
    out.set_best(true);
  }
  const Grasp& grasp = base.model.candidates[grasp_index];
  const v1::GraspPose pose = ToProto(grasp, grasp_index);
  const std::size_t edge = static_cast<std::size_t>(grasp.edge);
  out.set_grasp(grasp_index);
  *out.mutable_pose() = pose;

  // Tracks: one per group, plus `all` re-planned.
  std::vector<Track> tracks;
  for (ToleranceGroup group : options.groups) {
    if (std::any_of(tracks.begin(), tracks.end(), [&](const Track& t) { return t.group == group; })) {
      return Invalid("groups", std::string("names ") + ToString(group) + " twice", ToString(group));
    }
    Track t;
    t.group = group;
    t.name = ToString(group);
    tracks.push_back(std::move(t));
    if (group == ToleranceGroup::kAll && options.replan) {
      Track r;
      r.group = group;
      r.replanned = true;
      r.name = "all_replanned";
      tracks.push_back(std::move(r));
    }
  }
  for (Track& t : tracks) {
    if (t.group == ToleranceGroup::kCom && base.model.tolerance.com_at_centroid) continue;
    BoundSearchOptions search;
    search.threshold = options.quality_threshold;
    const double own = OwnGroupSigma(base, t.group, edge);
    search.start = std::min(own > 0 ? own : kZeroToleranceStartFraction * r_max, cap);
    search.cap = cap;
    search.relative_precision = options.relative_precision;
    t.search = std::make_unique<BoundSearch>(search);
  }

  auto job_for = [&](const Track& t, double sigma) {
    const v1::Tolerance tolerance = GroupTolerance(base, t.group, edge, sigma);
    if (!t.replanned) return SingleGraspJob(base, pose, tolerance);
    v1::JobSpec job = base.spec;
    *job.mutable_part()->mutable_tolerance() = tolerance;
    return job;
  };
  // Runs every (track, sigma) not yet evaluated as one batch and records the points.
  auto evaluate = [&](const std::vector<std::pair<Track*, double>>& wanted, bool searched,
                      const std::string& what) -> Status {
    std::vector<v1::JobSpec> batch;
    std::vector<std::pair<Track*, double>> pending;
    for (const auto& [t, sigma] : wanted) {
      auto it = t->points.find(sigma);
      if (it != t->points.end()) {
        if (searched) it->second.set_searched(true);
        continue;
      }
      if (std::find(pending.begin(), pending.end(), std::make_pair(t, sigma)) != pending.end()) {
        continue;
      }
      pending.emplace_back(t, sigma);
      batch.push_back(job_for(*t, sigma));
    }
    if (batch.empty()) return Status::Ok();
    say(what + ": " + std::to_string(batch.size()) + " job(s)");
    Result<std::vector<v1::PlanResult>> results = runner.Run(batch, {});
    if (!results.ok()) return results.status();
    for (std::size_t i = 0; i < pending.size(); ++i) {
      Track& t = *pending[i].first;
      const double sigma = pending[i].second;
      const v1::PlanResult& r = (*results)[i];
      evaluations += r.evaluations();
      t.evaluations += r.evaluations();
      ++jobs;
      std::uint64_t successes = 0, trials = 0;
      if (t.replanned) {
        // Q* as the plan reports it: g*'s counts, on the held-out confirmation set when the
        // base plan is adaptive or early-stopped (then q_star is that estimate).
        const v1::CandidateResult& best = r.candidates(static_cast<int>(r.best()));
        successes = best.confirmed() ? best.confirmation_successes() : best.successes();
        trials = best.confirmed() ? best.confirmation_trials() : best.trials();
        t.best_by_sigma[sigma] = r.best();
        t.points.emplace(sigma, MakePoint(sigma, successes, trials, confidence, searched));
      } else {
        successes = r.candidates(0).successes();
        trials = r.candidates(0).trials();
        t.points.emplace(sigma, MakePoint(sigma, successes, trials, confidence, searched));
      }
    }
    return Status::Ok();
  };

  // The grasp's Q at the part's own tolerance.
  {
    say("evaluating grasp " + std::to_string(grasp_index) + " at the part's own tolerance");
    Result<v1::PlanResult> own = RunOne(runner, SingleGraspJob(base, pose, ExplicitTolerance(base)));
    if (!own.ok()) return own.status();
    evaluations += own->evaluations();
    ++jobs;
    out.set_q_own(own->candidates(0).q());
  }

  // Lockstep search: every unfinished search contributes its next sigma to one batch.
  for (int step = 1;; ++step) {
    std::vector<std::pair<Track*, double>> wanted;
    for (Track& t : tracks) {
      if (t.search && !t.search->done()) wanted.emplace_back(&t, t.search->next());
    }
    if (wanted.empty()) break;
    if (Status s = evaluate(wanted, true, "search step " + std::to_string(step)); !s.ok()) return s;
    for (const auto& [t, sigma] : wanted) t->search->Feed(t->points.at(sigma).q());
  }

  // The grid for the curves: k * top / grid_points, k = 0..grid_points, top = 2x the bound.
  std::vector<std::pair<Track*, double>> grid;
  for (Track& t : tracks) {
    if (!t.search) continue;
    const BoundSearch& s = *t.search;
    double top = s.reached() ? 2 * s.bound() : cap;
    if (top <= 0) top = 2 * s.above();
    top = std::min(top, cap);  // nothing is evaluated above the cap
    if (top <= 0) continue;
    for (std::uint32_t k = 0; k <= options.grid_points; ++k) {
      grid.emplace_back(&t, top * k / options.grid_points);
    }
  }
  if (Status s = evaluate(grid, false, "grid"); !s.ok()) return s;

  // Results: one GroupBound per group (the re-planned track folds into `all`).
  for (Track& t : tracks) {
    v1::BoundCurve* curve = out.add_curve();
    curve->set_group(t.name);
    for (const auto& [sigma, point] : t.points) *curve->add_points() = point;
    if (t.replanned) continue;
    v1::GroupBound* g = out.add_groups();
    g->set_group(t.name);
    std::vector<std::uint32_t> vertices =
        FileVertices(base, GroupVertices(t.group, base.model.part.outline.size(), edge));
    std::sort(vertices.begin(), vertices.end());
    for (std::uint32_t v : vertices) g->add_vertices(v);
    g->set_own_sigma(OwnGroupSigma(base, t.group, edge));
    g->set_evaluations(t.evaluations);
    if (!t.search) {
      g->set_note("not applicable: the centre of mass is each perturbation's centroid");
      g->set_reached(false);
      g->set_attainable(false);
      continue;
    }
    const BoundSearch& s = *t.search;
    g->set_reached(s.reached());
    g->set_attainable(s.attainable());
    g->set_max_sigma(s.bound());
    const v1::BoundPoint& at = t.points.at(s.bound());
    g->set_q_at_bound(at.q());
    g->set_q_at_bound_lower(at.q_lower());
    g->set_q_at_bound_upper(at.q_upper());
    if (s.reached() && s.attainable()) {
      g->set_sigma_above(s.above());
      g->set_q_above_bound(s.q_above());
    }
    if (!s.reached()) {
      g->set_note("not reached below sigma_cap " + FormatDouble(cap) + ": Q >= threshold up to the cap");
    } else if (!s.attainable()) {
      g->set_note("not attainable: Q < threshold even with this group at sigma 0");
    } else if (s.bound() == 0) {
      g->set_note("Q >= threshold only at sigma 0 (below " + FormatDouble(s.above()) + ")");
    }
    if (t.group == ToleranceGroup::kAll) {
      for (Track& r : tracks) {
        if (!r.replanned || !r.search) continue;
        const BoundSearch& rs = *r.search;
        g->set_replanned_max_sigma(rs.bound());
        g->set_replanned_q_at_bound(r.points.at(rs.bound()).q());
        g->set_replanned_q_above_bound(rs.reached() ? rs.q_above() : 0.0);
        g->set_replanned_best(r.best_by_sigma.at(rs.bound()));
        g->set_replanned_evaluations(r.evaluations);
      }
    }
  }
  out.set_evaluations(evaluations);
  out.set_jobs(jobs);
  out.set_wall_time_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count());
  return out;
}

}  // namespace tolgrasp::analysis
