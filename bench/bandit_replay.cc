// Schedules replayed on one job's full-run outcome matrix (issue 9 section 6, docs/results.md
// "Bandit schedules"). The matrix is every candidate on every perturbation index of [0, N),
// from EvaluateShard one index at a time; then each schedule read from stdin drives the real
// AdaptivePlan (rounds or BanditSelection) with counts summed from the matrix. A perturbation
// is a pure function of (seed, index) and a unit's counts are sums over its indices, so the
// replay's g* and evaluations are those of `tolgrasp plan --confirm 0` with the same flags
// (bench/bandit.sh checks a sample against the CLI), at a fraction of the time.
// Usage: bandit_replay PART.json JOB.json SEED < settings
// A setting is one line of key=value words: rounds=20,480 keep=0.1 | schedule=lucb|thompson|
// top-two batch= block= warmup= delta= epsilon= epsilon-relative= bound=population|full-run
// max=M (evaluations; "20x" = 20 x |G_1|); or the word "counts" (every candidate's full-run
// successes, comma-separated). Output per line: the setting, tab, evaluations,
// g*, its full-run Q, Q* (the full run's), |G_1|.
#include <cstdint>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "core/adaptive_plan.h"
#include "core/shard.h"
#include "proto/convert.h"

namespace {

std::vector<std::uint64_t> ParseList(const std::string& s) {
  std::vector<std::uint64_t> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoull(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tolgrasp;
  if (argc != 4) {
    std::cerr << "usage: bandit_replay PART.json JOB.json SEED < settings\n";
    return 2;
  }
  Result<std::string> part_text = ReadTextFile(argv[1]);
  Result<std::string> job_text = ReadTextFile(argv[2]);
  if (!part_text.ok() || !job_text.ok()) {
    std::cerr << (part_text.ok() ? job_text.status() : part_text.status()).message() << "\n";
    return 2;
  }
  Result<v1::Part> part = ParsePartJson(*part_text, argv[1]);
  Result<v1::JobSpec> spec = ParseJobJson(*job_text, argv[2]);
  if (!part.ok() || !spec.ok()) {
    std::cerr << (part.ok() ? spec.status() : part.status()).message() << "\n";
    return 2;
  }
  v1::JobSpec job_spec = *spec;
  *job_spec.mutable_part() = *part;
  job_spec.set_seed(std::stoull(argv[3]));
  Result<ResolvedJob> job = ResolveJob(job_spec);
  if (!job.ok()) {
    std::cerr << job.status().message() << "\n";
    return 2;
  }
  const std::size_t k = job->model.candidates.size();
  const std::uint64_t n = job->spec.perturbations();
  std::vector<std::uint32_t> all(k);
  std::iota(all.begin(), all.end(), std::uint32_t{0});
  // prefix[a][i] = successes of a on [0, i); rejected_prefix likewise.
  std::vector<std::vector<std::uint32_t>> prefix(k, std::vector<std::uint32_t>(n + 1, 0));
  std::vector<std::uint32_t> rejected_prefix(n + 1, 0);
  for (std::uint64_t i = 0; i < n; ++i) {
    Result<ShardCounts> counts = EvaluateShard(job->model, IndexRange{i, i + 1}, all, 1);
    if (!counts.ok()) {
      std::cerr << counts.status().message() << "\n";
      return 1;
    }
    for (std::size_t a = 0; a < k; ++a) {
      prefix[a][i + 1] = prefix[a][i] + static_cast<std::uint32_t>(counts->successes[a]);
    }
    rejected_prefix[i + 1] = rejected_prefix[i] + static_cast<std::uint32_t>(counts->rejected);
  }
  std::uint32_t q_star_count = 0;
  for (std::size_t a = 0; a < k; ++a) q_star_count = std::max(q_star_count, prefix[a][n]);
  const double q_star = static_cast<double>(q_star_count) / static_cast<double>(n);

  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.empty()) continue;
    if (line == "counts") {  // every candidate's full-run success count
      std::cout << "counts";
      for (std::size_t a = 0; a < k; ++a) std::cout << (a ? "," : "\t") << prefix[a][n];
      std::cout << "\n";
      continue;
    }
    ScheduleOptions schedule = job->schedule;
    schedule.confirmation.perturbations = 0;
    schedule.trace = true;  // rounds: g* after every block of convergence.check_every
    std::stringstream words(line);
    std::string word;
    bool bad = false;
    while (words >> word) {
      const std::size_t eq = word.find('=');
      const std::string key = word.substr(0, eq), value = eq == std::string::npos ? "" : word.substr(eq + 1);
      BanditOptions& b = schedule.bandit;
      if (key == "rounds") {
        schedule.perturbations_per_round = ParseList(value);
      } else if (key == "keep") {
        schedule.keep_fraction = std::stod(value);
      } else if (key == "schedule") {
        b.kind = value == "lucb"       ? ScheduleKind::kLucb
                 : value == "thompson" ? ScheduleKind::kThompson
                 : value == "top-two"  ? ScheduleKind::kTopTwo
                                       : ScheduleKind::kRounds;
      } else if (key == "batch") {
        b.batch = static_cast<std::uint32_t>(std::stoul(value));
      } else if (key == "block") {
        b.block = std::stoull(value);
      } else if (key == "warmup") {
        b.initial = std::stoull(value);
      } else if (key == "delta") {
        b.delta = std::stod(value);
      } else if (key == "epsilon") {
        b.epsilon = std::stod(value);
      } else if (key == "epsilon-relative") {
        b.epsilon_relative = std::stod(value);
      } else if (key == "bound") {
        b.bound = value == "full-run" ? BanditBound::kFullRun : BanditBound::kPopulation;
      } else if (key == "exploration") {
        b.exploration = value == "heuristic" ? BanditExploration::kHeuristic : BanditExploration::kUnion;
      } else if (key == "max") {
        b.max_evaluations = value.back() == 'x'
                                ? std::stoull(value.substr(0, value.size() - 1)) * k
                                : std::stoull(value);
      } else {
        std::cerr << "bandit_replay: unknown key " << key << "\n";
        bad = true;
      }
    }
    if (bad) return 2;
    if (Status s = ValidateSchedule(schedule); !s.ok()) {
      std::cerr << "bandit_replay: " << line << ": " << s.message() << "\n";
      return 2;
    }
    AdaptivePlan plan(k, schedule);
    while (!plan.done()) {
      const WorkUnit unit = plan.Next();
      ShardCounts counts;
      for (std::uint32_t a : unit.active) {
        counts.successes.push_back(prefix[a][unit.range.end] - prefix[a][unit.range.begin]);
      }
      counts.evaluated = unit.range.size();
      counts.rejected = rejected_prefix[unit.range.end] - rejected_prefix[unit.range.begin];
      plan.Complete(counts);
    }
    const PlanSummary summary = plan.Summarize();
    // Anytime (Laskey et al.'s measure): the evaluations after which g* so far stays within
    // 3% of Q* (full-run Q >= 0.97 Q*) to the end; the selection's total if it never does.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> points;  // (evaluations, g*)
    if (summary.bandit) {
      for (const BanditPoint& p : summary.bandit_points) points.emplace_back(p.evaluations, p.leader);
    } else {
      std::uint64_t evaluations = 0, done = 0, active = k;
      for (const TracePoint& p : summary.trace) {
        evaluations += (p.perturbations - done) * active;
        done = p.perturbations;
        active = p.active;
        points.emplace_back(evaluations, p.best);
      }
    }
    std::uint64_t anytime = summary.evaluations;
    for (std::size_t i = points.size(); i-- > 0;) {
      if (static_cast<double>(prefix[points[i].second][n]) < 0.97 * q_star_count) break;
      anytime = points[i].first;
    }
    std::cout << line << "\t" << summary.evaluations << "\t" << summary.best << "\t"
              << static_cast<double>(prefix[summary.best][n]) / static_cast<double>(n) << "\t"
              << q_star << "\t" << k << "\t" << anytime << "\n";
  }
  return 0;
}
