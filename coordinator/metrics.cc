#include "coordinator/metrics.h"

#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

namespace tolgrasp::coordinator::metrics {
namespace {

struct Static {
  std::shared_ptr<prometheus::Registry> registry = std::make_shared<prometheus::Registry>();
  prometheus::Counter& dispatched = prometheus::BuildCounter()
                                        .Name("tolgrasp_shards_dispatched_total")
                                        .Help("EvaluateShard calls started, backup copies included")
                                        .Register(*registry)
                                        .Add({});
  prometheus::Counter& completed = prometheus::BuildCounter()
                                       .Name("tolgrasp_shards_completed_total")
                                       .Help("Shard results reduced into a job")
                                       .Register(*registry)
                                       .Add({});
  prometheus::Counter& retried = prometheus::BuildCounter()
                                     .Name("tolgrasp_shards_retried_total")
                                     .Help("Shards queued again after a failed attempt")
                                     .Register(*registry)
                                     .Add({});
  prometheus::Counter& failed =
      prometheus::BuildCounter()
          .Name("tolgrasp_shards_failed_total")
          .Help("Failed shard attempts (call errors and implausible counts)")
          .Register(*registry)
          .Add({});
  prometheus::Counter& backed_up = prometheus::BuildCounter()
                                       .Name("tolgrasp_shards_backed_up_total")
                                       .Help("Backup copies sent for straggling shards")
                                       .Register(*registry)
                                       .Add({});
  prometheus::Histogram& shard_seconds =
      prometheus::BuildHistogram()
          .Name("tolgrasp_shard_seconds")
          .Help("Wall time of each reduced shard's EvaluateShard call, seconds")
          .Register(*registry)
          .Add({}, prometheus::Histogram::BucketBoundaries{0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                                                           1, 2.5, 5, 10, 30, 60, 120});
  prometheus::Counter& evaluations =
      prometheus::BuildCounter()
          .Name("tolgrasp_grasp_evaluations_total")
          .Help(
              "Grasp evaluations (candidates x perturbations) reduced; rate() gives "
              "evaluations per second")
          .Register(*registry)
          .Add({});
  prometheus::Histogram& db_seconds =
      prometheus::BuildHistogram()
          .Name("tolgrasp_db_write_seconds")
          .Help("Latency of each database write (job, shard, result), seconds")
          .Register(*registry)
          .Add({}, prometheus::Histogram::BucketBoundaries{0.0001, 0.00025, 0.0005, 0.001, 0.0025,
                                                           0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 1});
  prometheus::Counter& db_errors = prometheus::BuildCounter()
                                       .Name("tolgrasp_db_write_errors_total")
                                       .Help("Database writes that failed")
                                       .Register(*registry)
                                       .Add({});
};

Static& S() {
  static Static* s = new Static();  // never destroyed: hooks may run during shutdown
  return *s;
}

const char* StateLabel(v1::JobState state) {
  switch (state) {
    case v1::JOB_STATE_QUEUED:
      return "queued";
    case v1::JOB_STATE_RUNNING:
      return "running";
    case v1::JOB_STATE_DONE:
      return "done";
    case v1::JOB_STATE_FAILED:
      return "failed";
    case v1::JOB_STATE_CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

// Gauges computed at scrape time from the scheduler's, store's and pool's own state.
class LiveCollectable : public prometheus::Collectable {
 public:
  explicit LiveCollectable(Sources sources) : sources_(std::move(sources)) {}
  std::vector<prometheus::MetricFamily> Collect() const override {
    std::vector<prometheus::MetricFamily> out;
    prometheus::MetricFamily jobs{
        "tolgrasp_jobs", "Jobs in the database by state", prometheus::MetricType::Gauge, {}};
    std::map<v1::JobState, std::uint64_t> counts;
    if (sources_.jobs_by_state) counts = sources_.jobs_by_state();
    for (v1::JobState state : {v1::JOB_STATE_QUEUED, v1::JOB_STATE_RUNNING, v1::JOB_STATE_DONE,
                               v1::JOB_STATE_FAILED, v1::JOB_STATE_CANCELLED}) {
      prometheus::ClientMetric m;
      m.label.push_back({"state", StateLabel(state)});
      m.gauge.value = static_cast<double>(counts[state]);
      jobs.metric.push_back(m);
    }
    out.push_back(std::move(jobs));
    prometheus::MetricFamily healthy{"tolgrasp_worker_healthy",
                                     "1 if the worker passes its health checks (dispatchable)",
                                     prometheus::MetricType::Gauge,
                                     {}};
    prometheus::MetricFamily in_flight{"tolgrasp_worker_in_flight",
                                       "Shards running on the worker",
                                       prometheus::MetricType::Gauge,
                                       {}};
    if (sources_.workers) {
      for (const v1::WorkerStatus& w : sources_.workers()) {
        prometheus::ClientMetric h;
        h.label.push_back({"worker", w.address()});
        h.gauge.value = w.healthy() ? 1 : 0;
        healthy.metric.push_back(h);
        prometheus::ClientMetric f;
        f.label.push_back({"worker", w.address()});
        f.gauge.value = w.in_flight();
        in_flight.metric.push_back(f);
      }
    }
    out.push_back(std::move(healthy));
    out.push_back(std::move(in_flight));
    return out;
  }

 private:
  Sources sources_;
};

}  // namespace

void ShardDispatched(bool backup) {
  S().dispatched.Increment();
  if (backup) S().backed_up.Increment();
}
void ShardCompleted(double seconds, std::uint64_t evaluations) {
  S().completed.Increment();
  S().shard_seconds.Observe(seconds);
  S().evaluations.Increment(static_cast<double>(evaluations));
}
void ShardRetried() { S().retried.Increment(); }
void ShardFailed() { S().failed.Increment(); }
void DbWrite(double seconds, bool ok) {
  S().db_seconds.Observe(seconds);
  if (!ok) S().db_errors.Increment();
}

struct Exposition::Impl {
  std::unique_ptr<prometheus::Exposer> exposer;
  std::shared_ptr<LiveCollectable> live;
};

Exposition::Exposition(std::unique_ptr<Impl> impl, int port)
    : impl_(std::move(impl)), port_(port) {}
Exposition::~Exposition() = default;

Result<std::unique_ptr<Exposition>> Exposition::Start(const std::string& listen, Sources sources) {
  auto impl = std::make_unique<Impl>();
  try {
    impl->exposer = std::make_unique<prometheus::Exposer>(listen, 2);
  } catch (const std::exception& e) {
    return Status::InvalidArgument("--metrics-listen: cannot listen on '" + listen +
                                   "': " + e.what());
  }
  impl->live = std::make_shared<LiveCollectable>(std::move(sources));
  impl->exposer->RegisterCollectable(S().registry);
  impl->exposer->RegisterCollectable(impl->live);
  const std::vector<int> ports = impl->exposer->GetListeningPorts();
  const int port = ports.empty() ? 0 : ports.front();
  return std::unique_ptr<Exposition>(new Exposition(std::move(impl), port));
}

}  // namespace tolgrasp::coordinator::metrics
