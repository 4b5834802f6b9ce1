#include "analysis/compare.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "analysis/bound.h"

namespace tolgrasp::analysis {

v1::JobSpec NominalJob(const ResolvedJob& base) {
  v1::JobSpec job = base.spec;
  v1::Tolerance* tolerance = job.mutable_part()->mutable_tolerance();
  // The nominal part has the same centre of mass rule: with com_at_centroid, C is the nominal
  // outline's centroid, not the file's center_of_mass.
  const bool com_at_centroid = tolerance->com_at_centroid();
  tolerance->Clear();
  tolerance->set_preset(v1::Tolerance::PRESET_NONE);
  tolerance->set_com_at_centroid(com_at_centroid);
  job.clear_perturbations_per_round();
  job.set_perturbations(1);  // with zero tolerance every perturbation is the nominal part
  job.mutable_convergence()->set_enabled(false);
  job.set_trace(false);
  return job;
}

Result<CompareOutput> RunCompare(const v1::JobSpec& base_spec, JobRunner& runner) {
  const auto start_time = std::chrono::steady_clock::now();
  Result<ResolvedJob> resolved = ResolveJob(base_spec);
  if (!resolved.ok()) return resolved.status();
  const ResolvedJob& base = *resolved;

  Result<std::vector<v1::PlanResult>> plans = runner.Run({base.spec, NominalJob(base)}, {});
  if (!plans.ok()) return plans.status();
  CompareOutput out;
  out.robust_plan = std::move((*plans)[0]);
  out.nominal_plan = std::move((*plans)[1]);
  const v1::PlanResult& nominal = out.nominal_plan;
  const v1::PlanResult& robust = out.robust_plan;

  // The tied set: every candidate with the nominal plan's best (integer) count.
  const std::uint64_t best_successes = nominal.candidates(static_cast<int>(nominal.best())).successes();
  std::vector<std::uint32_t> tied;
  for (const v1::CandidateResult& c : nominal.candidates()) {
    if (c.successes() == best_successes) tied.push_back(c.pose().index());
  }
  // Evaluate them (and the robust g*) under tolerance on [0, N).
  std::vector<std::uint32_t> evaluated = tied;
  if (std::find(evaluated.begin(), evaluated.end(), robust.best()) == evaluated.end()) {
    evaluated.push_back(robust.best());
  }
  v1::JobSpec tied_job = SingleGraspJob(base, ToProto(base.model.candidates[evaluated[0]], 0),
                                        base.spec.part().tolerance());
  tied_job.clear_grasps();
  for (std::size_t i = 0; i < evaluated.size(); ++i) {
    *tied_job.add_grasps() =
        ToProto(base.model.candidates[evaluated[i]], static_cast<std::uint32_t>(i));
  }
  Result<v1::PlanResult> tied_result = RunOne(runner, tied_job);
  if (!tied_result.ok()) return tied_result.status();
  out.tied_evaluation = std::move(tied_result).value();
  const v1::PlanResult& te = out.tied_evaluation;

  auto q_of = [&](std::uint32_t candidate) {
    const auto it = std::find(evaluated.begin(), evaluated.end(), candidate);
    return te.candidates(static_cast<int>(it - evaluated.begin()));
  };
  auto grasp = [&](std::uint32_t candidate) {
    const v1::CandidateResult c = q_of(candidate);
    v1::CompareGrasp g;
    g.set_index(candidate);
    g.set_q(c.q());
    g.set_q_lower(c.q_lower());
    *g.mutable_pose() = ToProto(base.model.candidates[candidate], candidate);
    return g;
  };

  v1::CompareResult& r = out.result;
  r.set_part_name(base.spec.part().name());
  *r.mutable_job() = base.spec;
  *r.mutable_nominal_best() = grasp(nominal.best());
  *r.mutable_robust_best() = grasp(robust.best());
  const double q_star = r.robust_best().q();
  auto drop = [&](double q) { return q_star > 0 ? 1.0 - q / q_star : 0.0; };
  r.set_drop(drop(r.nominal_best().q()));
  r.set_tied(static_cast<std::uint32_t>(tied.size()));
  r.set_nominal_q(nominal.q_star());
  std::vector<double> qs;
  const std::uint64_t robust_successes = q_of(robust.best()).successes();
  std::uint32_t also_best = 0;
  for (std::uint32_t candidate : tied) {
    qs.push_back(q_of(candidate).q());
    also_best += q_of(candidate).successes() >= robust_successes ? 1u : 0u;
    r.add_tied_indices(candidate);
    *r.add_tied_grasps() = grasp(candidate);
  }
  std::vector<double> sorted = qs;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  const double median = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  double mean = 0;
  for (double q : sorted) mean += q;
  mean /= static_cast<double>(n);
  r.set_tied_median_q(median);
  r.set_tied_worst_q(sorted.front());
  r.set_tied_mean_q(mean);
  r.set_drop_median(drop(median));
  r.set_drop_worst(drop(sorted.front()));
  r.set_nominal_best_is_robust_best(nominal.best() == robust.best());
  if (nominal.q_star() == 0) {
    r.set_note("no grasp closes on the nominal part: every candidate is tied at Q 0");
  }
  r.set_tied_robust_best_fraction(static_cast<double>(also_best) / static_cast<double>(n));
  r.set_evaluations(robust.evaluations() + nominal.evaluations() + te.evaluations());
  r.set_jobs(3);
  r.set_runner(runner.name());
  r.set_wall_time_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count());
  return out;
}

}  // namespace tolgrasp::analysis
