#include "client/result_output.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <sstream>
#include <vector>

#include "client/commands.h"
#include "client/render.h"
#include "client/trace_plot.h"
#include "proto/result_json.h"

namespace tolgrasp::cli {
namespace {

// Shortest text that reads back to the same double: CSV and JSON consumers get exact values.
std::string Exact(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

}  // namespace

void AddOutputFlags(CLI::App* command, OutputFlags* flags) {
  command->add_option("--out,-o", flags->out_path,
                      "Write the full result to this file: PlanResult JSON, or the binary PlanResult if the name ends in .pb (docs/formats.md)");
  command->add_option("--csv", flags->csv_path, "Write one CSV row per candidate to this file");
  command->add_option("--svg", flags->svg_path, "Write the whisker diagram (SVG) to this file");
  command->add_option("--trace", flags->trace_path,
                      "Record Q* and g* after every block of --check-every perturbations and "
                      "write them as CSV to this file (Fig. 10; render it with render --trace)");
  command->add_option("--top", flags->top, "Rows in the printed table of best grasps (default 10)");
  command->add_flag("--quiet,-q", flags->quiet, "No progress and no table (files are still written)");
}

void PrintResultTable(std::ostream& out, const v1::PlanResult& result, std::size_t top) {
  std::vector<int> order(static_cast<std::size_t>(result.candidates_size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const auto& ca = result.candidates(a);
    const auto& cb = result.candidates(b);
    const auto ra = ca.rank() == 0 ? ~0u : ca.rank();  // unranked last
    const auto rb = cb.rank() == 0 ? ~0u : cb.rank();
    return ra < rb;
  });
  const std::size_t rows = std::min(top, order.size());
  char line[256];
  if (rows > 0) {
    std::snprintf(line, sizeof(line), "%5s %6s %11s %11s %7s %5s %5s %7s %8s %13s\n", "rank",
                  "index", "contact_x", "contact_y", "angle", "side", "edge", "Q", "q_lower",
                  "succ/trials");
    out << line;
    for (std::size_t r = 0; r < rows; ++r) {
      const v1::CandidateResult& c = result.candidates(order[r]);
      const std::string counts =
          std::to_string(c.successes()) + "/" + std::to_string(c.trials());
      std::snprintf(line, sizeof(line), "%5u %6u %11.4g %11.4g %7.2f %5s %5u %7.4f %8.4f %13s%s\n",
                    c.rank(), c.pose().index(), c.pose().contact().x(), c.pose().contact().y(),
                    c.pose().angle(), c.pose().side() > 0 ? "+1" : "-1", c.pose().edge(), c.q(),
                    c.q_lower(), counts.c_str(),
                    c.eliminated_round() >= 0
                        ? ("  (eliminated after round " + std::to_string(c.eliminated_round() + 1) + ")").c_str()
                        : "");
      out << line;
    }
    out << "\n";
  }
  const int best = static_cast<int>(result.best());
  if (best < result.candidates_size()) {
    const v1::GraspPose& g = result.candidates(best).pose();
    out << "g*  = candidate " << g.index() << ": contact (" << Exact(g.contact().x()) << ", "
        << Exact(g.contact().y()) << "), angle " << Fixed(g.angle(), 2) << " deg, side "
        << (g.side() > 0 ? "+1" : "-1") << ", edge " << g.edge() << "\n";
  }
  out << "Q*  = " << Fixed(result.q_star(), 4) << "  (one-sided "
      << Fixed(100 * result.job().confidence(), 0) << "% lower bound "
      << Fixed(result.q_star_lower(), 4) << ")";
  if (result.confirmed()) {
    out << " on " << result.confirmation_perturbations_evaluated()
        << " held-out perturbations; the selection's own estimate was "
        << Fixed(result.q_star_selection(), 4) << " (optimistic on average: docs/model.md)";
  }
  out << "\n";
  if (result.trace_size() > 0) {
    out << "trace " << result.trace_size() << " blocks of "
        << result.job().convergence().check_every() << ", g* settled after "
        << result.settled_at() << " perturbations\n";
  }
  out << "candidates " << result.candidates_size() << ", perturbations "
      << result.perturbations_evaluated() << " (rejected as unphysical "
      << result.perturbations_rejected() << "), ";
  if (result.has_bandit()) {
    out << result.bandit().schedule() << " steps " << result.bandit().steps()
        << (result.bandit().stopped_confident()
                ? " (stopped: g* is epsilon-best with probability >= 1 - delta)"
                : " (budget or N ran out before the stopping rule held)");
  } else {
    out << "rounds " << result.rounds() << (result.converged_early() ? " (converged early)" : "");
  }
  out << ", seed " << result.seed() << "\n";
  if (result.boundary_candidates() > 0) {
    out << "boundary " << result.boundary_candidates()
        << " candidates sit on a closure or push boundary of the untoleranced part (within "
           "1e-9 w) and are counted as failures (docs/model.md)\n";
  }
  out << "evaluations " << result.evaluations() << " (valid " << result.valid_evaluations()
      << ", on rejected perturbations " << result.evaluations() - result.valid_evaluations()
      << "), eta_hat " << Fixed(result.eta_hat(), 4) << "\n";
  out << "wall time " << Fixed(result.wall_time_seconds(), 3) << " s, "
      << Fixed(result.valid_evaluations_per_second(), 0) << " valid evaluations/s ("
      << Fixed(result.grasp_evaluations_per_second(), 0) << " counting rejected)";
  if (result.threads() > 0) out << ", " << result.threads() << " threads";
  if (result.workers() > 0) out << ", " << result.workers() << " workers";
  out << " (" << result.collection() << ")\n";
}

void WriteCandidatesCsv(std::ostream& out, const v1::PlanResult& result) {
  out << "index,rank,contact_x,contact_y,approach_x,approach_y,angle_deg,side,edge,"
         "edge_filtered,q,q_lower,successes,trials,eliminated_round\n";
  for (const v1::CandidateResult& c : result.candidates()) {
    const v1::GraspPose& p = c.pose();
    out << p.index() << ',' << c.rank() << ',' << Exact(p.contact().x()) << ','
        << Exact(p.contact().y()) << ',' << Exact(p.approach().x()) << ','
        << Exact(p.approach().y()) << ',' << Exact(p.angle()) << ',' << p.side() << ','
        << p.edge() << ',' << p.edge_filtered() << ',' << Exact(c.q()) << ','
        << Exact(c.q_lower()) << ',' << c.successes() << ',' << c.trials() << ','
        << c.eliminated_round() << '\n';
  }
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(std::ostream&)>& write) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) {
      throw UsageError(path + ": cannot write, got " + std::strerror(errno));
    }
    write(file);
    file.flush();
    if (!file) throw RuntimeFailure(path + ": write failed, got " + std::strerror(errno));
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw UsageError(path + ": cannot write, got " + error.message());
  }
}

void WriteTextFile(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&text](std::ostream& out) { out << text; });
}

void WriteResultFile(const std::string& path, const v1::PlanResult& result) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    if (IsBinaryResultPath(path)) {
      if (!result.SerializeToOstream(&out)) out.setstate(std::ios::badbit);
    } else {
      WriteResultJson(result, out);
    }
  });
}

void WriteResultFiles(const OutputFlags& flags, const v1::PlanResult& result) {
  if (!flags.out_path.empty()) WriteResultFile(flags.out_path, result);
  if (!flags.csv_path.empty()) {
    std::ostringstream csv;
    WriteCandidatesCsv(csv, result);
    WriteTextFile(flags.csv_path, csv.str());
  }
  if (!flags.svg_path.empty()) RenderWhiskerDiagram(result, RenderOptions{}, flags.svg_path, "");
  if (!flags.trace_path.empty()) {
    std::ostringstream csv;
    WriteTraceCsv(csv, result);
    WriteTextFile(flags.trace_path, csv.str());
  }
}

v1::PlanResult ReadResultFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) throw UsageError(text.status().message());
  Result<v1::PlanResult> result = ParseResultFile(*text, path);
  if (!result.ok()) throw UsageError(result.status().message());
  return *result;
}

}  // namespace tolgrasp::cli
