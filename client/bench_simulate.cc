// tolgrasp bench simulate: the paper's scaling experiment (Figs. 16-18, Table II) predicted for
// node counts this machine cannot run, by the coordinator's own Scheduler on a simulated
// cluster (coordinator/sim_cluster.h). What is measured here, before any simulation:
//   compute    every perturbation index of the job evaluated in-process by core's EvaluateShard
//              on one thread (its seconds and its counts, which the simulated workers replay)
//   overhead   per-call overhead on loopback: a real tolgrasp-worker, EvaluateShard calls of one
//              perturbation, RTT - the worker's compute_seconds (or --overhead-ms)
// and what is a parameter: one-way latency and jitter (no netem on this kernel), the straggler
// tail (node slowdowns fitted to Table II's spread, FitTableII), the per-node start-up cost
// (the paper's PiCloud: 41.6 s, Section VI-D).
// For each mode and node count n (1 is always run: the base of the speedups) and repeat, one
// job with n x --shards-per-node shards per round, as bench scale submits it; the table has
// the same columns (average node compute, slowest node, overall) plus overall with start-up.
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "client/bench_common.h"
#include "client/chart.h"
#include "client/commands.h"
#include "client/local_cluster.h"
#include "client/plan_options.h"
#include "client/result_output.h"
#include "coordinator/sim_cluster.h"
#include "core/adaptive_plan.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::cli {
namespace {

using coordinator::SimCluster;
using coordinator::SimJobResult;
using coordinator::SimOptions;
using coordinator::SimWorkload;

struct SimulateCommand {
  JobFlags job;
  std::string nodes = "10,50,100,250,500";
  std::string mode = "sync,first-k";
  int repeats = 5;  // the paper's Table II: five runs
  int shards_per_node = 1;
  double first_fraction = 0.2;  // the paper's k = n / 5
  double latency_ms = 0, jitter_ms = 0;
  std::optional<double> overhead_ms;
  int loopback_calls = 40;
  std::string straggler = "table2";
  std::optional<double> node_sigma;
  double shard_sigma = 0;
  double startup_s = 41.6, startup_spread_s = 0;
  double fault_rate = 0;
  bool no_backups = false;
  double backup_factor = 3.0;  // the coordinator's --backup-factor default
  int worker_slots = 1;
  int cores = 0;  // > 0: time dilation for n workers sharing this many cores
  double compute_scale = 1;
  std::string timer = "cpu";
  std::optional<double> seconds_per_perturbation;  // sets compute_scale from the measurement
  double rpc_timeout_s = 120;
  std::uint64_t seed = 1;
  std::string out_path, svg_path, png_path, compare_csv;
  bool quiet = false;
};

std::vector<int> ParseNodes(const std::string& text) {
  std::vector<int> nodes = ParseNodeList(text);
  nodes.push_back(1);  // the base of every speedup
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

std::vector<std::string> ParseModes(const std::string& text) {
  if (text == "both") return {"sync", "first-k"};
  std::vector<std::string> modes;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    if (item != "sync" && item != "first-k") {
      throw UsageError("--mode: expected sync, first-k, both or a list like sync,first-k, got '" +
                       item + "'");
    }
    if (std::find(modes.begin(), modes.end(), item) == modes.end()) modes.push_back(item);
  }
  if (modes.empty()) throw UsageError("--mode: give sync, first-k or both");
  return modes;
}

void CheckNonNegative(const char* flag, double value) {
  if (!(value >= 0) || !std::isfinite(value)) {
    throw UsageError(std::string(flag) + ": must be finite and >= 0, got " +
                     chart::Format("%g", value));
  }
}

// Per-call overhead on loopback: a real worker, one-perturbation shards, RTT minus the
// worker's own compute_seconds. The first call (the worker resolves and caches the job) is
// left out: the simulation adds the measured resolve time on a node's first call instead.
std::vector<double> MeasureLoopback(const v1::JobSpec& spec, std::uint64_t indices, int calls) {
  const std::string bin = FindSiblingBinary("tolgrasp-worker", "worker", "TOLGRASP_WORKER_BIN");
  ChildProcess worker =
      ChildProcess::Spawn({bin, "--listen", "127.0.0.1:0", "--threads", "1"}, "/dev/null");
  const std::string address = worker.WaitForWord("listening on ", std::chrono::seconds(30));
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  args.SetMaxSendMessageSize(64 * 1024 * 1024);
  auto stub = v1::Worker::NewStub(
      grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
  v1::ShardRequest request;
  request.set_job_id("bench-simulate");
  *request.mutable_job() = spec;
  std::vector<double> overheads;
  for (int i = 0; i <= calls; ++i) {
    const std::uint64_t k = static_cast<std::uint64_t>(i) % indices;
    request.set_shard(static_cast<std::uint64_t>(i) + 1);
    request.mutable_range()->set_begin(k);
    request.mutable_range()->set_end(k + 1);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    v1::ShardResponse response;
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status status = stub->EvaluateShard(&context, request, &response);
    const double rtt =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!status.ok()) {
      throw RuntimeFailure("bench simulate: loopback worker " + address + ": " +
                           status.error_message());
    }
    if (i > 0) overheads.push_back(std::max(0.0, rtt - response.compute_seconds()));
  }
  worker.Stop(std::chrono::seconds(2));
  return overheads;
}

// A JSON string literal (RFC 8259 escapes; control characters as \u00XX).
std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof(buffer), "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

struct Row {
  int nodes = 0;
  std::string mode;
  std::uint32_t shards = 0, first = 0;
  Stat compute, slowest, overall, startup;
  double speedup_compute = 0, speedup_slowest = 0, speedup_overall = 0, speedup_startup = 0;
  double efficiency = 0;                         // speedup_overall / nodes
  double first_k_vs_sync = 0;                    // overall(sync) / overall(first-k), same nodes
  double calls = 0, backups = 0, cancelled = 0;  // per job, mean
  std::uint64_t perturbations_used = 0;
};

v1::SubmitRequest Request(const v1::JobSpec& spec, std::uint32_t shards, const std::string& mode,
                          double first_fraction, std::uint32_t* first) {
  v1::SubmitRequest request;
  *request.mutable_job() = spec;
  request.set_shards(shards);
  request.set_client("tolgrasp bench simulate");
  *first = 0;
  if (mode == "first-k") {
    *first = std::max<std::uint32_t>(
        1, static_cast<std::uint32_t>(std::floor(shards * first_fraction + 1e-9)));
    request.set_mode(v1::COLLECTION_MODE_FIRST_K);
    request.set_first(*first);
  } else {
    request.set_mode(v1::COLLECTION_MODE_SYNC);
  }
  return request;
}

std::vector<SimJobResult> RunRepeats(const SimWorkload& workload, const SimOptions& options,
                                     const v1::SubmitRequest& request, int repeats) {
  SimCluster cluster(workload, options);
  std::vector<SimJobResult> runs;
  for (int r = 0; r < repeats; ++r) {
    Result<SimJobResult> run = cluster.Run(request);
    if (!run.ok()) {
      if (run.status().code() == Status::Code::kInvalidArgument) {
        throw UsageError(run.status().message());
      }
      throw RuntimeFailure("bench simulate: " + run.status().message());
    }
    if (run->state != v1::JOB_STATE_DONE) {
      throw RuntimeFailure("bench simulate: the simulated job ended " +
                           std::to_string(static_cast<int>(run->state)) + ": " + run->error);
    }
    runs.push_back(std::move(run).value());
  }
  return runs;
}

// bench scale's CSV (--csv): overall_mean_s by (nodes, mode).
std::map<std::pair<int, std::string>, double> ReadScaleCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--compare: cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream s(line);
    std::string f;
    while (std::getline(s, f, ',')) header.push_back(f);
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw UsageError("--compare: " + path + " has no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_nodes = column("nodes"), c_mode = column("mode"),
                    c_overall = column("overall_mean_s");
  std::map<std::pair<int, std::string>, double> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    std::string item;
    while (std::getline(s, item, ',')) f.push_back(item);
    if (f.size() <= std::max({c_nodes, c_mode, c_overall})) continue;
    try {
      out[{std::stoi(f[c_nodes]), f[c_mode]}] = std::stod(f[c_overall]);
    } catch (const std::exception&) {
      throw UsageError("--compare: " + path + ": bad row '" + line + "'");
    }
  }
  return out;
}

void WriteSvg(const std::string& path, const std::string& png_path, const std::vector<Row>& rows,
              const std::vector<std::string>& modes, const SimulateCommand& command,
              const std::string& part) {
  chart::Figure fig;
  fig.title = "Simulated speedup of " + part + " (coordinator scheduler on virtual time)";
  fig.subtitle = {
      "paper, PiCloud, 500 nodes, best part: 445x average (Fig. 16); 315x overall "
      "MATLAB (Fig. 17); 52x overall PiCloud (Fig. 18)",
      "start-up " + chart::Format("%g", command.startup_s) + " s per node; latency " +
          chart::Format("%g", command.latency_ms) + " ms +- " +
          chart::Format("%g", command.jitter_ms) + " ms one way; " +
          std::to_string(command.repeats) + " runs per point"};
  fig.width = 1000;
  fig.height = 760;
  fig.columns = 2;
  int max_nodes = 1;
  for (const Row& r : rows) max_nodes = std::max(max_nodes, r.nodes);
  // The paper's best part at 500 nodes (Figs. 16, 17, 18), one marker per panel.
  const auto paper_point = [&](chart::Panel& p, double speedup) {
    chart::Series s;
    s.label = "paper, best part: " + chart::Format("%g", speedup) + "x";
    s.x = {500};
    s.y = {speedup};
    s.style =
        chart::Style{chart::kBlack, 1.0, 0.0, chart::Dash::kSolid, chart::Marker::kDiamond, 6};
    p.series.push_back(std::move(s));
  };
  const auto panel = [&](const std::string& title, const std::string& y_label,
                         std::vector<std::pair<std::string, double Row::*>> fields, bool ideal,
                         double paper) {
    chart::Panel p;
    p.title = title;
    p.x.label = "nodes";
    p.y.label = y_label;
    p.x.min = 0;
    p.y.floor = 0;
    std::size_t colour = 0;
    for (const auto& [label, field] : fields) {
      for (const std::string& mode : modes) {
        chart::Series s;
        s.label = mode + ": " + label;
        for (const Row& r : rows) {
          if (r.mode != mode) continue;
          s.x.push_back(r.nodes);
          s.y.push_back(r.*field);
        }
        s.style.color = chart::Palette(colour++);
        s.style.marker = mode == "sync" ? chart::Marker::kCircle : chart::Marker::kSquare;
        if (mode != "sync") s.style.dash = chart::Dash::kDashed;
        p.series.push_back(std::move(s));
      }
    }
    if (ideal) {
      chart::Series line;
      line.label = "linear";
      line.x = {1, static_cast<double>(max_nodes)};
      line.y = {1, static_cast<double>(max_nodes)};
      line.style = chart::Style{chart::kGrey, 1.0, 1.0, chart::Dash::kDotted};
      p.series.push_back(std::move(line));
    }
    paper_point(p, paper);
    fig.panels.push_back(std::move(p));
  };
  panel("Fig. 16 analogue: average node compute", "speedup vs 1 node",
        {{"average node", &Row::speedup_compute}}, true, 445);
  panel("Fig. 17 analogue: slowest node, and overall", "speedup vs 1 node",
        {{"slowest node", &Row::speedup_slowest}, {"overall (coordinator)", &Row::speedup_overall}},
        true, 315);
  panel("Fig. 18 analogue: overall with " + chart::Format("%g", command.startup_s) +
            " s start-up per node",
        "speedup vs 1 node", {{"overall with start-up", &Row::speedup_startup}}, false, 52);
  {
    chart::Panel p;
    p.title = "first-k (k = n/5) vs sync: overall time ratio";
    p.x.label = "nodes";
    p.y.label = "overall(sync) / overall(first-k)";
    p.x.min = 0;
    p.y.floor = 0;
    chart::Series s;
    s.label = "simulated";
    for (const Row& r : rows) {
      if (r.mode == "first-k" && r.first_k_vs_sync > 0) {
        s.x.push_back(r.nodes);
        s.y.push_back(r.first_k_vs_sync);
      }
    }
    s.style.color = chart::Palette(0);
    s.style.marker = chart::Marker::kSquare;
    p.series.push_back(std::move(s));
    chart::RefLine paper;
    paper.value = 1.43;
    paper.label = "paper: 1.43x on average (PiCloud)";
    paper.in_legend = true;
    p.lines.push_back(paper);
    fig.panels.push_back(std::move(p));
  }
  chart::WriteFigure(fig, path, png_path);
}

void RunSimulate(const SimulateCommand& command) {
  const std::vector<int> nodes = ParseNodes(command.nodes);
  const std::vector<std::string> modes = ParseModes(command.mode);
  for (const auto& [flag, value] :
       {std::pair<const char*, double>{"--latency-ms", command.latency_ms},
        {"--jitter-ms", command.jitter_ms},
        {"--shard-sigma", command.shard_sigma},
        {"--startup-s", command.startup_s},
        {"--startup-spread-s", command.startup_spread_s}}) {
    CheckNonNegative(flag, value);
  }
  if (command.overhead_ms) CheckNonNegative("--overhead-ms", *command.overhead_ms);
  if (command.node_sigma) CheckNonNegative("--node-sigma", *command.node_sigma);
  if (!(command.first_fraction > 0 && command.first_fraction <= 1)) {
    throw UsageError("--first-fraction: must be in (0, 1], got " +
                     chart::Format("%g", command.first_fraction));
  }
  if (!(command.fault_rate >= 0 && command.fault_rate < 1)) {
    throw UsageError("--fault-rate: must be in [0, 1), got " +
                     chart::Format("%g", command.fault_rate));
  }
  if (!(command.compute_scale > 0) || !std::isfinite(command.compute_scale)) {
    throw UsageError("--compute-scale: must be finite and > 0, got " +
                     chart::Format("%g", command.compute_scale));
  }
  if (command.seconds_per_perturbation && !(*command.seconds_per_perturbation > 0)) {
    throw UsageError("--seconds-per-perturbation: must be > 0, got " +
                     chart::Format("%g", *command.seconds_per_perturbation));
  }
  if (!(command.rpc_timeout_s > 0) || !std::isfinite(command.rpc_timeout_s)) {
    throw UsageError("--rpc-timeout-s: must be finite and > 0, got " +
                     chart::Format("%g", command.rpc_timeout_s));
  }
  if (!(command.backup_factor >= 1) || !std::isfinite(command.backup_factor)) {
    throw UsageError("--backup-factor: must be finite and >= 1, got " +
                     chart::Format("%g", command.backup_factor));
  }
  if (command.timer != "cpu" && command.timer != "wall") {
    throw UsageError("--timer: expected cpu or wall, got '" + command.timer + "'");
  }
  if (command.straggler != "table2" && command.straggler != "none") {
    throw UsageError("--straggler: expected table2 or none, got '" + command.straggler + "'");
  }
  std::string out_format;
  if (!command.out_path.empty()) {
    const std::string& p = command.out_path;
    if (p.size() > 5 && p.ends_with(".json")) {
      out_format = "json";
    } else if (p.size() > 4 && p.ends_with(".csv")) {
      out_format = "csv";
    } else {
      throw UsageError("--out: expected a path ending in .json or .csv, got '" + p + "'");
    }
  }
  std::map<std::pair<int, std::string>, double> measured;
  if (!command.compare_csv.empty()) measured = ReadScaleCsv(command.compare_csv);

  const v1::JobSpec spec = BuildJobSpec(command.job);
  const ResolvedJob resolved = ResolveOrThrow(spec);
  const std::uint64_t indices = PerturbationIndexEnd(resolved.schedule);
  const std::uint64_t shards_max = static_cast<std::uint64_t>(nodes.back()) *
                                   static_cast<std::uint64_t>(command.shards_per_node);
  for (std::uint64_t m : resolved.schedule.perturbations_per_round) {
    if (std::find(modes.begin(), modes.end(), "first-k") != modes.end() && m < shards_max) {
      throw UsageError("--nodes: first-k with " + std::to_string(shards_max) +
                       " shards does not fit a round of " + std::to_string(m) +
                       " perturbations (give more --perturbations or fewer nodes)");
    }
  }

  if (!command.quiet) {
    std::cerr << "simulate: measuring " << indices << " perturbations x "
              << resolved.model.candidates.size() << " candidates in-process (one thread, "
              << command.timer << " time)\n";
  }
  Result<SimWorkload> measured_workload =
      SimWorkload::Measure(resolved, indices, 1000, command.timer == "cpu");
  if (!measured_workload.ok()) {
    throw RuntimeFailure("bench simulate: " + measured_workload.status().message());
  }
  double compute_scale = command.compute_scale;
  if (command.seconds_per_perturbation) {
    double measured_total = 0;  // per-perturbation costs only: what Scaled() multiplies
    for (double v : measured_workload->seconds()) measured_total += v;
    compute_scale = *command.seconds_per_perturbation * static_cast<double>(indices) /
                    std::max(1e-12, measured_total);
  }
  const std::optional<SimWorkload> workload = measured_workload->Scaled(compute_scale);
  std::vector<double> overheads;
  if (command.overhead_ms) {
    overheads = {*command.overhead_ms / 1000};
  } else {
    if (!command.quiet) {
      std::cerr << "simulate: measuring the per-call overhead on loopback ("
                << command.loopback_calls << " calls to a real worker)\n";
    }
    overheads = MeasureLoopback(spec, indices, command.loopback_calls);
  }
  const coordinator::StragglerFit fit = coordinator::FitTableII();
  const double node_sigma = command.node_sigma
                                ? *command.node_sigma
                                : (command.straggler == "table2" ? fit.node_sigma : 0.0);
  const Stat overhead = Summarize(overheads);
  // As measured (before --compute-scale).
  double total_compute = measured_workload->setup_seconds();
  for (double v : measured_workload->seconds()) total_compute += v;
  if (!command.quiet) {
    std::cerr << "simulate: measured compute " << chart::Format("%.3f", total_compute) << " s for "
              << indices << " perturbations ("
              << chart::Format("%.3f", 1000 * total_compute / static_cast<double>(indices))
              << " ms each; EvaluateShard setup "
              << chart::Format("%.3f", 1000 * measured_workload->setup_seconds())
              << " ms; job resolve "
              << chart::Format("%.3f", 1000 * measured_workload->resolve_seconds())
              << " ms), simulated x " << chart::Format("%g", compute_scale)
              << "; per-call overhead " << chart::Format("%.3f", 1000 * overhead.mean) << " +- "
              << chart::Format("%.3f", 1000 * overhead.sd) << " ms; node sigma "
              << chart::Format("%.4f", node_sigma) << " (Table II fit: node cv^2 "
              << chart::Format("%.5f", fit.node_var) << ", per-perturbation cv^2 "
              << chart::Format("%.4f", fit.perturbation_var) << ", rms cv error "
              << chart::Format("%.3f", fit.rms_cv_error) << ")\n";
  }

  SimOptions base;
  base.worker_slots = static_cast<std::uint32_t>(command.worker_slots);
  base.scheduler.backups = !command.no_backups;
  base.scheduler.backup_factor = command.backup_factor;
  base.scheduler.rpc_timeout = std::chrono::milliseconds(
      static_cast<std::int64_t>(std::min(command.rpc_timeout_s, 1e9) * 1000));
  base.latency_seconds = command.latency_ms / 1000;
  base.jitter_seconds = command.jitter_ms / 1000;
  base.overhead_seconds = overheads;
  base.node_sigma = node_sigma;
  base.shard_sigma = command.shard_sigma;
  base.fault_rate = command.fault_rate;
  base.scheduler.max_attempts = command.fault_rate > 0 ? 50 : base.scheduler.max_attempts;

  std::vector<Row> rows;
  for (const std::string& mode : modes) {
    for (int n : nodes) {
      Row row;
      row.nodes = n;
      row.mode = mode;
      row.shards = static_cast<std::uint32_t>(n * command.shards_per_node);
      const v1::SubmitRequest request =
          Request(spec, row.shards, mode, command.first_fraction, &row.first);
      SimOptions options = base;
      options.nodes = static_cast<std::uint32_t>(n);
      if (command.cores > 0 && n > command.cores) {
        // n single-threaded workers time-share `cores` cores: each computes at cores / n of
        // a core's speed (fair scheduling), so every node is n / cores times slower.
        options.node_slowdowns = {static_cast<double>(n) / command.cores};
      }
      options.seed =
          command.seed * 1000003 + static_cast<std::uint64_t>(n) * 7919 + (mode == "sync" ? 0 : 1);
      const std::vector<SimJobResult> runs =
          RunRepeats(*workload, options, request, command.repeats);
      std::vector<double> compute, slowest, overall, startup;
      for (const SimJobResult& r : runs) {
        compute.push_back(r.compute_mean_seconds);
        slowest.push_back(r.compute_max_seconds);
        overall.push_back(r.wall_seconds);
        row.calls += static_cast<double>(r.calls) / static_cast<double>(runs.size());
        row.backups += static_cast<double>(r.backups) / static_cast<double>(runs.size());
        row.cancelled += static_cast<double>(r.cancelled) / static_cast<double>(runs.size());
        row.perturbations_used = r.result.perturbations_evaluated();
      }
      if (command.startup_s > 0 || command.startup_spread_s > 0) {
        options.startup_seconds = command.startup_s;
        options.startup_spread_seconds = command.startup_spread_s;
        for (const SimJobResult& r : RunRepeats(*workload, options, request, command.repeats)) {
          startup.push_back(r.wall_seconds);
        }
      }
      row.compute = Summarize(compute);
      row.slowest = Summarize(slowest);
      row.overall = Summarize(overall);
      row.startup = Summarize(startup);
      rows.push_back(row);
      if (!command.quiet) {
        std::cerr << "simulate: " << n << " nodes, " << mode << ": overall "
                  << chart::Format("%.4f", row.overall.mean) << " s\n";
      }
    }
  }
  for (Row& r : rows) {
    const Row* one = nullptr;
    const Row* sync = nullptr;
    for (const Row& o : rows) {
      if (o.mode == r.mode && o.nodes == 1) one = &o;
      if (o.mode == "sync" && o.nodes == r.nodes) sync = &o;
    }
    const auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
    r.speedup_compute = ratio(one->compute.mean, r.compute.mean);
    r.speedup_slowest = ratio(one->slowest.mean, r.slowest.mean);
    r.speedup_overall = ratio(one->overall.mean, r.overall.mean);
    r.speedup_startup = ratio(one->startup.mean, r.startup.mean);
    r.efficiency = r.speedup_overall / r.nodes;
    if (r.mode == "first-k" && sync != nullptr)
      r.first_k_vs_sync = ratio(sync->overall.mean, r.overall.mean);
  }

  std::printf("%5s %-7s %6s %5s %8s %18s %18s %18s %18s %8s %8s %8s %8s %7s %7s %7s\n", "nodes",
              "mode", "shards", "k", "used", "avg node (s)", "slowest node (s)", "overall (s)",
              "w/ start-up (s)", "S avg", "S slow", "S over", "S start", "backups", "cancel",
              "fk/sync");
  std::ostringstream csv;
  csv << "nodes,mode,shards,first,repeats,perturbations_used,compute_mean_s,compute_sd_s,"
         "slowest_mean_s,slowest_sd_s,overall_mean_s,overall_sd_s,startup_mean_s,startup_sd_s,"
         "speedup_compute,speedup_slowest,speedup_overall,speedup_startup,efficiency,"
         "first_k_vs_sync,calls,backups,cancelled,measured_overall_s,prediction_error\n";
  std::ostringstream json;
  json << "{\n  \"part\": " << JsonString(spec.part().name())
       << ",\n  \"perturbation_indices\": " << indices
       << ",\n  \"compute_seconds_total\": " << total_compute
       << ",\n  \"evaluate_shard_setup_seconds\": " << workload->setup_seconds()
       << ",\n  \"resolve_seconds\": " << workload->resolve_seconds()
       << ",\n  \"overhead_mean_seconds\": " << overhead.mean
       << ",\n  \"overhead_sd_seconds\": " << overhead.sd
       << ",\n  \"latency_ms\": " << command.latency_ms
       << ",\n  \"jitter_ms\": " << command.jitter_ms << ",\n  \"node_sigma\": " << node_sigma
       << ",\n  \"table2_node_var\": " << fit.node_var
       << ",\n  \"table2_perturbation_var\": " << fit.perturbation_var << ",\n  \"timer\": \""
       << command.timer << "\""
       << ",\n  \"compute_scale\": " << compute_scale << ",\n  \"startup_s\": " << command.startup_s
       << ",\n  \"repeats\": " << command.repeats << ",\n  \"seed\": " << command.seed
       << ",\n  \"rows\": [";
  bool first_row = true;
  for (const Row& r : rows) {
    char avg[48], slow[48], over[48], start[48];
    std::snprintf(avg, sizeof(avg), "%.4f +- %.4f", r.compute.mean, r.compute.sd);
    std::snprintf(slow, sizeof(slow), "%.4f +- %.4f", r.slowest.mean, r.slowest.sd);
    std::snprintf(over, sizeof(over), "%.4f +- %.4f", r.overall.mean, r.overall.sd);
    std::snprintf(start, sizeof(start), "%.2f +- %.2f", r.startup.mean, r.startup.sd);
    std::printf(
        "%5d %-7s %6u %5u %8llu %18s %18s %18s %18s %8.2f %8.2f %8.2f %8.2f %7.1f %7.1f %7s\n",
        r.nodes, r.mode.c_str(), r.shards, r.first,
        static_cast<unsigned long long>(r.perturbations_used), avg, slow, over, start,
        r.speedup_compute, r.speedup_slowest, r.speedup_overall, r.speedup_startup, r.backups,
        r.cancelled, r.first_k_vs_sync > 0 ? chart::Format("%.2f", r.first_k_vs_sync).c_str() : "");
    const auto m = measured.find({r.nodes, r.mode});
    const double measured_overall = m == measured.end() ? 0 : m->second;
    const double error = measured_overall > 0 ? r.overall.mean / measured_overall - 1 : 0;
    csv << r.nodes << "," << r.mode << "," << r.shards << "," << r.first << "," << command.repeats
        << "," << r.perturbations_used << "," << r.compute.mean << "," << r.compute.sd << ","
        << r.slowest.mean << "," << r.slowest.sd << "," << r.overall.mean << "," << r.overall.sd
        << "," << r.startup.mean << "," << r.startup.sd << "," << r.speedup_compute << ","
        << r.speedup_slowest << "," << r.speedup_overall << "," << r.speedup_startup << ","
        << r.efficiency << "," << r.first_k_vs_sync << "," << r.calls << "," << r.backups << ","
        << r.cancelled << "," << measured_overall << "," << error << "\n";
    json << (first_row ? "\n" : ",\n") << "    {\"nodes\": " << r.nodes << ", \"mode\": \""
         << r.mode << "\", \"shards\": " << r.shards << ", \"first\": " << r.first
         << ", \"perturbations_used\": " << r.perturbations_used
         << ", \"compute_mean_s\": " << r.compute.mean << ", \"compute_sd_s\": " << r.compute.sd
         << ", \"slowest_mean_s\": " << r.slowest.mean << ", \"slowest_sd_s\": " << r.slowest.sd
         << ", \"overall_mean_s\": " << r.overall.mean << ", \"overall_sd_s\": " << r.overall.sd
         << ", \"startup_mean_s\": " << r.startup.mean << ", \"startup_sd_s\": " << r.startup.sd
         << ", \"speedup_compute\": " << r.speedup_compute
         << ", \"speedup_slowest\": " << r.speedup_slowest
         << ", \"speedup_overall\": " << r.speedup_overall
         << ", \"speedup_startup\": " << r.speedup_startup << ", \"efficiency\": " << r.efficiency
         << ", \"first_k_vs_sync\": " << r.first_k_vs_sync << ", \"calls\": " << r.calls
         << ", \"backups\": " << r.backups << ", \"cancelled\": " << r.cancelled
         << ", \"measured_overall_s\": " << measured_overall << ", \"prediction_error\": " << error
         << "}";
    first_row = false;
  }
  json << "\n  ]\n}\n";
  if (!measured.empty()) {
    std::printf("\nprediction vs measured overall (bench scale --csv %s):\n",
                command.compare_csv.c_str());
    for (const Row& r : rows) {
      const auto m = measured.find({r.nodes, r.mode});
      if (m == measured.end()) continue;
      std::printf("  %3d nodes %-7s predicted %.4f s  measured %.4f s  error %+.1f%%\n", r.nodes,
                  r.mode.c_str(), r.overall.mean, m->second,
                  100 * (r.overall.mean / m->second - 1));
    }
  }
  if (out_format == "csv") WriteTextFile(command.out_path, csv.str());
  if (out_format == "json") WriteTextFile(command.out_path, json.str());
  if (!command.svg_path.empty() || !command.png_path.empty()) {
    WriteSvg(command.svg_path, command.png_path, rows, modes, command, spec.part().name());
  }
}

}  // namespace

void AddBenchSimulateCommand(CLI::App* bench) {
  auto command = std::make_shared<SimulateCommand>();
  CLI::App* sim = bench->add_subcommand(
      "simulate",
      "Predicted speedup to hundreds of nodes (the paper's Figs. 16-18): the coordinator's own "
      "scheduler on a simulated cluster and clock, with this part's per-perturbation compute "
      "measured in-process and the per-call overhead measured on loopback.\n"
      "Example: tolgrasp bench simulate --nodes 10,50,100,250,500 --mode sync,first-k "
      "part.json --perturbations 500 --out sim.json --svg sim.svg");
  AddJobFlags(sim, &command->job);
  sim->add_option("--nodes", command->nodes,
                  "Node counts (default 10,50,100,250,500; 1 is always added as the base)");
  sim->add_option("--mode", command->mode, "sync, first-k, both, or a list (default sync,first-k)");
  sim->add_option("--repeats", command->repeats,
                  "Simulated jobs per point (default 5, as Table II)")
      ->check(CLI::Range(1, 1000));
  sim->add_option("--shards-per-node", command->shards_per_node,
                  "Shards per node and round (default 1, the paper's even split)")
      ->check(CLI::Range(1, 10000));
  sim->add_option("--first-fraction", command->first_fraction,
                  "first-k: k = max(1, floor(shards x this)) (default 0.2, the paper's 1/5)");
  sim->add_option("--latency-ms", command->latency_ms,
                  "One-way network latency added to every call (default 0: loopback; this "
                  "kernel has no netem, so a cloud network is this parameter)");
  sim->add_option("--jitter-ms", command->jitter_ms,
                  "One-way jitter, standard deviation (default 0)");
  sim->add_option("--overhead-ms", command->overhead_ms,
                  "Per-call overhead instead of measuring it on loopback");
  sim->add_option("--loopback-calls", command->loopback_calls,
                  "Calls to a real worker to measure the loopback overhead (default 40)")
      ->check(CLI::Range(1, 100000));
  sim->add_option("--straggler", command->straggler,
                  "table2 (default): node slowdowns log-normal with the sigma fitted to the "
                  "paper's Table II; none");
  sim->add_option("--node-sigma", command->node_sigma,
                  "Log-normal sigma of node slowdowns (overrides --straggler)");
  sim->add_option("--shard-sigma", command->shard_sigma,
                  "Log-normal sigma of a per-call slowdown (default 0: the measured "
                  "per-perturbation times carry the per-shard variability)");
  sim->add_option("--startup-s", command->startup_s,
                  "Per-node start-up before its first shard, for the with-start-up curve "
                  "(default 41.6, the paper's PiCloud minimum; 0: no such curve)");
  sim->add_option(
      "--startup-spread-s", command->startup_spread_s,
      "Extra start-up drawn uniformly in [0, this] per node (the paper saw up to 133 s)");
  sim->add_option("--fault-rate", command->fault_rate,
                  "Probability a call fails (INTERNAL) and is retried (default 0)");
  sim->add_flag("--no-backups", command->no_backups,
                "No backup copies for stragglers (as bench scale --local runs its coordinator)");
  sim->add_option("--backup-factor", command->backup_factor,
                  "A shard running longer than this x its unit's median gets a backup copy "
                  "(default 3, the coordinator's --backup-factor)");
  sim->add_option("--worker-slots", command->worker_slots,
                  "In-flight shards per node (default 1, as bench scale --local)")
      ->check(CLI::Range(1, 4096));
  sim->add_option("--cores", command->cores,
                  "Time dilation: n > cores simulated workers share this many cores, each n / "
                  "cores times slower (to validate against bench scale --local with more workers "
                  "than cores; default 0: off)")
      ->check(CLI::Range(0, 4096));
  sim->add_option("--timer", command->timer,
                  "cpu (default): the in-process compute is timed by the thread's CPU clock, "
                  "what it costs a core of its own on a shared machine; wall: by the wall clock");
  sim->add_option("--compute-scale", command->compute_scale,
                  "Every measured per-perturbation time x this (default 1; the per-call setup "
                  "and the job's resolve stay as measured), to put e.g. the paper's MATLAB "
                  "regime on the real scheduler");
  sim->add_option("--seconds-per-perturbation", command->seconds_per_perturbation,
                  "Set --compute-scale so one perturbation costs this on average (e.g. 20.48, "
                  "the paper's MATLAB time for configuration 3: Table II, 1023.9 s for 50)");
  sim->add_option("--rpc-timeout-s", command->rpc_timeout_s,
                  "Deadline of every simulated call (default 120, the coordinator's "
                  "--rpc-timeout)");
  sim->add_option("--sim-seed", command->seed, "Seed of the simulated times (default 1)");
  sim->add_option("--out", command->out_path, "Write the table as JSON (.json) or CSV (.csv)");
  sim->add_option("--svg", command->svg_path, "Plot the speedup curves (SVG) to this file");
  sim->add_option("--png", command->png_path, "The same plot as PNG");
  sim->add_option("--compare", command->compare_csv,
                  "A bench scale --csv file: print the prediction error against its overall times");
  sim->add_flag("--quiet,-q", command->quiet, "No progress lines");
  sim->callback([command] { RunSimulate(*command); });
}

}  // namespace tolgrasp::cli
