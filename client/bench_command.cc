// tolgrasp bench scale: the paper's scaling experiment (Section VI, Table II, Figs. 16-18) on
// a real cluster or one started here. For every node count n (and repeat), one job is
// submitted with n shards per round (times --shards-per-node): synchronous (all reduced) and
// first-k (k = shards/5, at least 1, reduced; the rest cancelled). Measured per job, as the
// paper does:
//   average compute   mean over the nodes of the worker-side compute time of their shards
//                     (the paper's "average MATLAB runtime")
//   slowest node      the largest per-node compute time (the paper's overall MATLAB time)
//   overall           the coordinator's wall time of the job: the slowest node plus every
//                     overhead (RPC, serialisation, scheduling) -- the paper's overall time
//   overhead          overall - average compute
//   speedup           T(1 node) / T(n nodes) for both times; efficiency = speedup / n
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "client/bench_common.h"
#include "client/commands.h"
#include "client/local_cluster.h"
#include "client/plan_options.h"
#include "client/remote_client.h"
#include "client/result_output.h"

namespace tolgrasp::cli {
namespace {

struct BenchCommand {
  JobFlags job;
  RemoteFlags remote;
  bool local = false;
  std::string nodes = "1,2";  // --nodes, comma-separated
  std::string mode = "both";
  int repeats = 1;
  int threads_per_worker = 1;
  int shards_per_node = 1;  // 1: the paper's even split, one shard per node and round
  std::string csv_path, svg_path;
  bool quiet = false;
};

struct Row {
  int nodes = 0;
  std::string mode;
  Stat compute, slowest, overall;
  double overhead = 0, speedup_compute = 0, speedup_overall = 0, efficiency = 0;
  std::uint64_t perturbations_used = 0;
  // Of the last repeat: grasp evaluations on non-rejected perturbations, and the rejected
  // perturbations beside them (a rejected one costs no mechanics).
  std::uint64_t valid_evaluations = 0, rejected = 0;
  double valid_per_second = 0;  // valid_evaluations / mean overall time
};

struct Sample {
  double compute = 0, slowest = 0, overall = 0;
  std::uint64_t used = 0;
  std::uint64_t valid_evaluations = 0, rejected = 0;
};

Sample RunJob(CoordinatorClient& client, const v1::JobSpec& spec, int nodes, int shards_per_node,
              const std::string& mode) {
  v1::SubmitRequest request;
  *request.mutable_job() = spec;
  const int shards = nodes * shards_per_node;
  request.set_shards(static_cast<std::uint32_t>(shards));
  if (mode == "first-k") {
    request.set_mode(v1::COLLECTION_MODE_FIRST_K);
    request.set_first(static_cast<std::uint32_t>(std::max(1, shards / 5)));
  } else {
    request.set_mode(v1::COLLECTION_MODE_SYNC);
  }
  request.set_client("tolgrasp bench scale");
  const std::string job_id = client.Submit(request);
  client.Watch(job_id, true);
  const v1::ResultResponse response = client.Result(job_id);
  if (response.state() != v1::JOB_STATE_DONE) {
    throw RuntimeFailure("bench: " + job_id + " ended " + StateName(response.state()) + ": " +
                         response.error());
  }
  std::map<std::string, double> per_worker;
  for (const v1::ShardTiming& s : response.shards()) per_worker[s.worker()] += s.compute_seconds();
  Sample sample;
  for (const auto& [worker, seconds] : per_worker) {
    sample.compute += seconds;
    sample.slowest = std::max(sample.slowest, seconds);
  }
  if (!per_worker.empty()) sample.compute /= static_cast<double>(per_worker.size());
  sample.overall = response.result().wall_time_seconds();
  sample.used = response.result().perturbations_evaluated();
  sample.valid_evaluations = response.result().valid_evaluations();
  sample.rejected = response.result().perturbations_rejected();
  return sample;
}

void WriteSvg(const std::string& path, const std::vector<Row>& rows) {
  constexpr double kWidth = 640, kHeight = 440, kLeft = 70, kRight = 170, kTop = 30, kBottom = 60;
  int max_nodes = 1;
  double max_speedup = 1;
  for (const Row& r : rows) {
    max_nodes = std::max(max_nodes, r.nodes);
    max_speedup = std::max({max_speedup, r.speedup_compute, r.speedup_overall});
  }
  max_speedup = std::max(max_speedup, static_cast<double>(max_nodes));
  cairo_surface_t* surface = cairo_svg_surface_create(path.c_str(), kWidth, kHeight);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw UsageError("--svg: cannot create " + path);
  }
  cairo_t* cr = cairo_create(surface);
  const double plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
  const auto X = [&](double n) { return kLeft + plot_w * (n / max_nodes); };
  const auto Y = [&](double s) { return kTop + plot_h * (1 - s / max_speedup); };
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_move_to(cr, kLeft, kTop);
  cairo_line_to(cr, kLeft, kTop + plot_h);
  cairo_line_to(cr, kLeft + plot_w, kTop + plot_h);
  cairo_stroke(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 11);
  for (const Row& r : rows) {  // x ticks at the measured node counts
    cairo_move_to(cr, X(r.nodes) - 4, kTop + plot_h + 15);
    cairo_show_text(cr, std::to_string(r.nodes).c_str());
  }
  for (int i = 0; i <= 4; ++i) {
    const double s = max_speedup * i / 4;
    std::ostringstream label;
    label.precision(3);
    label << s;
    cairo_move_to(cr, kLeft - 35, Y(s) + 4);
    cairo_show_text(cr, label.str().c_str());
  }
  cairo_move_to(cr, kLeft + plot_w / 2 - 30, kHeight - 20);
  cairo_show_text(cr, "nodes (workers)");
  cairo_move_to(cr, 10, kTop - 10);
  cairo_show_text(cr, "speedup vs 1 node");

  struct Series {
    std::string mode;
    bool compute;
    double r, g, b;
    const char* label;
  };
  const std::vector<Series> series = {
      {"sync", true, 0.0, 0.45, 0.8, "sync: average compute"},
      {"sync", false, 0.85, 0.35, 0.0, "sync: overall"},
      {"first-k", false, 0.1, 0.6, 0.2, "first-k: overall"},
  };
  // Ideal (linear) speedup, dashed.
  const double dash[] = {4, 4};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
  cairo_move_to(cr, X(0), Y(0));
  cairo_line_to(cr, X(max_nodes), Y(max_nodes));
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  double legend_y = kTop + 10;
  cairo_move_to(cr, kLeft + plot_w + 15, legend_y);
  cairo_show_text(cr, "- - ideal");
  for (const Series& s : series) {
    std::vector<const Row*> points;
    for (const Row& r : rows) {
      if (r.mode == s.mode) points.push_back(&r);
    }
    if (points.empty()) continue;
    cairo_set_source_rgb(cr, s.r, s.g, s.b);
    cairo_set_line_width(cr, 2);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double v = s.compute ? points[i]->speedup_compute : points[i]->speedup_overall;
      if (i == 0) {
        cairo_move_to(cr, X(points[i]->nodes), Y(v));
      } else {
        cairo_line_to(cr, X(points[i]->nodes), Y(v));
      }
    }
    cairo_stroke(cr);
    for (const Row* p : points) {
      const double v = s.compute ? p->speedup_compute : p->speedup_overall;
      cairo_arc(cr, X(p->nodes), Y(v), 3, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    legend_y += 18;
    cairo_move_to(cr, kLeft + plot_w + 15, legend_y);
    cairo_show_text(cr, s.label);
  }
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) throw RuntimeFailure("--svg: writing " + path + " failed");
}

void RunBench(const BenchCommand& command) {
  std::vector<int> nodes = ParseNodeList(command.nodes);
  std::vector<std::string> modes;
  if (command.mode == "both") {
    modes = {"sync", "first-k"};
  } else if (command.mode == "sync" || command.mode == "first-k") {
    modes = {command.mode};
  } else {
    throw UsageError("--mode: expected sync, first-k or both, got '" + command.mode + "'");
  }
  const v1::JobSpec spec = BuildJobSpec(command.job);
  (void)ResolveOrThrow(spec);  // bad jobs fail here, before any cluster starts

  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  std::vector<Row> rows;
  std::map<std::string, std::vector<Sample>> samples;  // key: mode/nodes
  for (int n : nodes) {
    std::unique_ptr<LocalCluster> cluster;
    RemoteFlags remote = command.remote;
    if (command.local) {
      LocalClusterOptions options;
      options.workers = n;
      options.threads_per_worker = command.threads_per_worker;
      options.silent = true;
      options.coordinator_args = {"--worker-slots", "1", "--no-backups"};
      cluster = std::make_unique<LocalCluster>(options);
      cluster->Start();
      remote.coordinator = cluster->coordinator_address();
    }
    CoordinatorClient client(remote);
    for (const std::string& mode : modes) {
      std::vector<double> compute, slowest, overall;
      Row row;
      row.nodes = n;
      row.mode = mode;
      for (int r = 0; r < command.repeats; ++r) {
        const Sample s = RunJob(client, spec, n, command.shards_per_node, mode);
        compute.push_back(s.compute);
        slowest.push_back(s.slowest);
        overall.push_back(s.overall);
        row.perturbations_used = s.used;
        row.valid_evaluations = s.valid_evaluations;
        row.rejected = s.rejected;
        if (!command.quiet) {
          std::cerr << "bench: " << n << " nodes, " << mode << ", run " << (r + 1) << "/"
                    << command.repeats << ": compute " << s.compute << " s, overall " << s.overall
                    << " s\n";
        }
      }
      row.compute = Summarize(compute);
      row.slowest = Summarize(slowest);
      row.overall = Summarize(overall);
      row.overhead = row.overall.mean - row.compute.mean;
      row.valid_per_second =
          row.overall.mean > 0 ? static_cast<double>(row.valid_evaluations) / row.overall.mean : 0;
      rows.push_back(row);
    }
  }
  // Speedups relative to the smallest node count (1 if measured), scaled so that the base
  // has speedup = its node count.
  for (const std::string& mode : modes) {
    const Row* base = nullptr;
    for (const Row& r : rows) {
      if (r.mode == mode && (base == nullptr || r.nodes < base->nodes)) base = &r;
    }
    for (Row& r : rows) {
      if (r.mode != mode || base == nullptr) continue;
      r.speedup_compute = base->compute.mean / r.compute.mean * base->nodes;
      r.speedup_overall = base->overall.mean / r.overall.mean * base->nodes;
      r.efficiency = r.speedup_overall / r.nodes;
    }
  }

  std::ostringstream csv;
  csv << "nodes,mode,repeats,perturbations_used,compute_mean_s,compute_sd_s,slowest_mean_s,"
         "slowest_sd_s,overall_mean_s,overall_sd_s,overhead_s,speedup_compute,speedup_overall,"
         "efficiency,valid_evaluations,perturbations_rejected,valid_evaluations_per_second\n";
  std::printf("%5s %-7s %8s %16s %16s %16s %9s %8s %8s %10s %9s %12s\n", "nodes", "mode",
              "used", "avg compute (s)", "slowest node (s)", "overall (s)", "overhead", "speedup",
              "speedup", "efficiency", "rejected", "valid eval/s");
  std::printf("%5s %-7s %8s %16s %16s %16s %9s %8s %8s %10s %9s %12s\n", "", "", "", "", "", "",
              "(s)", "compute", "overall", "(overall)", "(perturb.)", "(overall)");
  for (const Row& r : rows) {
    char compute[64], slowest[64], overall[64];
    std::snprintf(compute, sizeof(compute), "%.3f +- %.3f", r.compute.mean, r.compute.sd);
    std::snprintf(slowest, sizeof(slowest), "%.3f +- %.3f", r.slowest.mean, r.slowest.sd);
    std::snprintf(overall, sizeof(overall), "%.3f +- %.3f", r.overall.mean, r.overall.sd);
    std::printf("%5d %-7s %8llu %16s %16s %16s %9.3f %8.2f %8.2f %9.1f%% %9llu %12.0f\n",
                r.nodes, r.mode.c_str(), static_cast<unsigned long long>(r.perturbations_used),
                compute, slowest, overall, r.overhead, r.speedup_compute, r.speedup_overall,
                100 * r.efficiency, static_cast<unsigned long long>(r.rejected),
                r.valid_per_second);
    csv << r.nodes << "," << r.mode << "," << command.repeats << "," << r.perturbations_used << ","
        << r.compute.mean << "," << r.compute.sd << "," << r.slowest.mean << "," << r.slowest.sd
        << "," << r.overall.mean << "," << r.overall.sd << "," << r.overhead << ","
        << r.speedup_compute << "," << r.speedup_overall << "," << r.efficiency << ","
        << r.valid_evaluations << "," << r.rejected << "," << r.valid_per_second << "\n";
  }
  if (!command.csv_path.empty()) WriteTextFile(command.csv_path, csv.str());
  if (!command.svg_path.empty()) WriteSvg(command.svg_path, rows);
}

}  // namespace

// bench simulate (client/bench_simulate.cc, coordinator/sim_cluster.h), under `bench`.
void AddBenchSimulateCommand(CLI::App* bench);

void AddBenchCommand(CLI::App& app) {
  CLI::App* bench = app.add_subcommand(
      "bench", "Benchmarks (see `tolgrasp bench scale --help`, `tolgrasp bench simulate --help`)");
  bench->require_subcommand(1);
  auto command = std::make_shared<BenchCommand>();
  CLI::App* scale = bench->add_subcommand(
      "scale",
      "Speedup and efficiency vs node count, synchronous and first-k (k = n/5), as the "
      "paper's Table II and Figs. 16-18.\n"
      "Example: tolgrasp bench scale --local --nodes 1,2 part.json --perturbations 2000 "
      "--csv scale.csv --svg scale.svg");
  AddJobFlags(scale, &command->job);
  AddRemoteFlags(scale, &command->remote);
  scale->add_option("--nodes", command->nodes, "Node counts, e.g. 1,2,4 (default 1,2)");
  scale->add_flag("--local", command->local,
                  "Start a local cluster of n single-threaded workers for each node count n "
                  "(otherwise use --coordinator; n is then the shard count per round)");
  scale->add_option("--mode", command->mode, "sync, first-k or both (default both)");
  scale->add_option("--repeats", command->repeats, "Jobs per node count and mode (default 1)")
      ->check(CLI::Range(1, 1000));
  scale
      ->add_option("--threads-per-worker", command->threads_per_worker,
                   "--local: threads of each worker (default 1)")
      ->check(CLI::Range(1, 4096));
  scale
      ->add_option("--shards-per-node", command->shards_per_node,
                   "Shards per node and round (default 1, the paper's even split; more lets "
                   "sync mode balance uneven nodes; first-k then uses k = shards/5)")
      ->check(CLI::Range(1, 10000));
  scale->add_option("--csv", command->csv_path, "Write the table as CSV to this file");
  scale->add_option("--svg", command->svg_path, "Plot speedup vs nodes (SVG) to this file");
  scale->add_flag("--quiet,-q", command->quiet, "No per-run lines");
  scale->callback([command] { RunBench(*command); });
  AddBenchSimulateCommand(bench);
}

}  // namespace tolgrasp::cli
