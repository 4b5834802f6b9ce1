#include "analysis/sweep.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "analysis/list_checks.h"
#include "core/format.h"

namespace tolgrasp::analysis {
namespace {

// The values of one dimension: the list, or the base's own value (nullopt) when it is empty.
template <typename T>
std::vector<std::optional<T>> Values(const std::vector<T>& list) {
  if (list.empty()) return {std::nullopt};
  return std::vector<std::optional<T>>(list.begin(), list.end());
}

}  // namespace

v1::JobSpec SweepJob(const v1::JobSpec& base, std::optional<double> filter,
                     std::optional<double> density, std::optional<std::uint32_t> angles,
                     std::optional<double> sigma_scale) {
  v1::JobSpec job = base;
  v1::CandidateOptions* c = job.mutable_candidates();
  if (filter) c->set_filter(*filter);
  if (density) c->set_density(*density);
  if (angles) {
    c->set_angle_count(*angles);
    c->clear_angles();
  }
  if (sigma_scale) job.mutable_part()->mutable_tolerance()->set_scale(*sigma_scale);
  return job;
}

Result<v1::SweepResult> RunSweep(const v1::JobSpec& base, const SweepOptions& options,
                                 JobRunner& runner) {
  const auto start_time = std::chrono::steady_clock::now();
  if (Status s = CheckNoRepeats("filter", options.filters); !s.ok()) return s;
  if (Status s = CheckNoRepeats("density", options.densities); !s.ok()) return s;
  if (Status s = CheckNoRepeats("angles", options.angles); !s.ok()) return s;
  if (Status s = CheckNoRepeats("sigma_scale", options.sigma_scales); !s.ok()) return s;
  Result<ResolvedJob> resolved = ResolveJob(base);
  if (!resolved.ok()) return resolved.status();

  const auto filters = Values(options.filters);
  const auto densities = Values(options.densities);
  const auto angles = Values(options.angles);
  const auto scales = Values(options.sigma_scales);
  const std::size_t count = filters.size() * densities.size() * angles.size() * scales.size();
  if (count > kMaxSweepRows) {
    return Status::ResourceExhausted("sweep: the lists make " + std::to_string(count) +
                                     " plans, above the limit of " +
                                     std::to_string(kMaxSweepRows));
  }
  auto text = [](const auto& value) {
    if (!value) return std::string("the job's");
    return FormatDouble(static_cast<double>(*value));
  };
  std::vector<v1::JobSpec> jobs;
  std::vector<ResolvedJob> resolved_rows;
  for (const auto& f : filters) {
    for (const auto& d : densities) {
      for (const auto& a : angles) {
        for (const auto& s : scales) {
          jobs.push_back(SweepJob(base, f, d, a, s));
          // Check every row before running any, so a bad value fails fast and names its row.
          Result<ResolvedJob> check = ResolveJob(jobs.back());
          if (check.ok()) {
            resolved_rows.push_back(std::move(check).value());
          } else {
            const std::string message =
                "sweep row (filter " + text(f) + ", density " + text(d) + ", angles " +
                text(a) + ", sigma_scale " + text(s) + "): " + check.status().message();
            return check.status().code() == Status::Code::kResourceExhausted
                       ? Status::ResourceExhausted(message)
                       : Status::InvalidArgument(message);
          }
        }
      }
    }
  }
  Result<std::vector<v1::PlanResult>> results = runner.Run(jobs, options.progress);
  if (!results.ok()) return results.status();

  v1::SweepResult out;
  out.set_part_name(resolved->spec.part().name());
  *out.mutable_job() = resolved->spec;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const v1::PlanResult& r = (*results)[i];
    // The row's values as the plan resolved them (the base's own where not swept).
    const v1::CandidateOptions& c = resolved_rows[i].spec.candidates();
    v1::SweepRow* row = out.add_rows();
    row->set_filter(c.filter());
    row->set_density(c.density());
    row->set_angles(c.angles_size() > 0 ? static_cast<std::uint32_t>(c.angles_size())
                                        : c.angle_count());
    row->set_sigma_scale(resolved_rows[i].spec.part().tolerance().scale());
    row->set_candidates(static_cast<std::uint32_t>(r.candidates_size()));
    row->set_q_star(r.q_star());
    row->set_q_star_lower(r.q_star_lower());
    row->set_best(r.best());
    row->set_wall_time_seconds(r.wall_time_seconds());
    row->set_evaluations(r.evaluations());
    *row->mutable_best_pose() = r.candidates(static_cast<int>(r.best())).pose();
  }
  out.set_jobs(static_cast<std::uint32_t>(jobs.size()));
  out.set_runner(runner.name());
  out.set_wall_time_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count());
  return out;
}

}  // namespace tolgrasp::analysis
