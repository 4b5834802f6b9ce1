#include "analysis/sweep.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "core/format.h"

namespace tolgrasp::analysis {
namespace {

template <typename T>
Status CheckList(const std::string& field, const std::vector<T>& values) {
  if (values.empty()) return Status::InvalidArgument(field + ": needs at least one value, got none");
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[i] == values[j]) {
        return Status::InvalidArgument(field + ": repeats a value, got " +
                                       FormatDouble(static_cast<double>(values[i])) + " twice");
      }
    }
  }
  return Status::Ok();
}

}  // namespace

v1::JobSpec SweepJob(const v1::JobSpec& base, double filter, double density,
                     std::uint32_t angles, double sigma_scale) {
  v1::JobSpec job = base;
  v1::CandidateOptions* c = job.mutable_candidates();
  c->set_filter(filter);
  c->set_density(density);
  c->set_angle_count(angles);
  c->clear_angles();
  job.mutable_part()->mutable_tolerance()->set_scale(sigma_scale);
  return job;
}

Result<v1::SweepResult> RunSweep(const v1::JobSpec& base, const SweepOptions& options,
                                 JobRunner& runner) {
  const auto start_time = std::chrono::steady_clock::now();
  if (Status s = CheckList("filter", options.filters); !s.ok()) return s;
  if (Status s = CheckList("density", options.densities); !s.ok()) return s;
  if (Status s = CheckList("angles", options.angles); !s.ok()) return s;
  if (Status s = CheckList("sigma_scale", options.sigma_scales); !s.ok()) return s;
  Result<ResolvedJob> resolved = ResolveJob(base);
  if (!resolved.ok()) return resolved.status();

  struct Row {
    double filter, density;
    std::uint32_t angles;
    double scale;
  };
  std::vector<Row> rows;
  std::vector<v1::JobSpec> jobs;
  for (double f : options.filters) {
    for (double d : options.densities) {
      for (std::uint32_t a : options.angles) {
        for (double s : options.sigma_scales) {
          rows.push_back({f, d, a, s});
          jobs.push_back(SweepJob(base, f, d, a, s));
          // Check every row before running any, so a bad value fails fast and names its row.
          Result<ResolvedJob> check = ResolveJob(jobs.back());
          if (!check.ok()) {
            const std::string message =
                "sweep row (filter " + FormatDouble(f) + ", density " + FormatDouble(d) +
                              ", angles " + std::to_string(a) + ", sigma_scale " +
                              FormatDouble(s) + "): " + check.status().message();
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
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const v1::PlanResult& r = (*results)[i];
    v1::SweepRow* row = out.add_rows();
    row->set_filter(rows[i].filter);
    row->set_density(rows[i].density);
    row->set_angles(rows[i].angles);
    row->set_sigma_scale(rows[i].scale);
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
