// tolgrasp-coordinator: accepts jobs, cuts them into shards, schedules the shards on the
// workers, reduces their counts into Q and persists jobs, shards and results in SQLite.
// Prints "tolgrasp-coordinator listening on HOST:PORT" once bound (port 0: picked by the OS).
// On start it resumes every unfinished job in --db; on SIGTERM/SIGINT it stops accepting
// calls, cancels the shards in flight and exits, leaving those jobs to the next start.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "coordinator/auth.h"
#include "coordinator/job_store.h"
#include "coordinator/metrics.h"
#include "coordinator/retention.h"
#include "coordinator/scheduler.h"
#include "coordinator/service.h"
#include "coordinator/worker_pool.h"
#include "proto/grpc_server.h"
#include "proto/log.h"
#include "proto/tls_flags.h"

namespace {

std::chrono::milliseconds Ms(double seconds) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000.0));
}

}  // namespace

int main(int argc, char** argv) {
  namespace co = tolgrasp::coordinator;
  CLI::App app{"tolgrasp-coordinator: shards grasp-planning jobs over tolgrasp-worker processes"};
  std::string listen = "127.0.0.1:50050", workers, db_path;
  double rpc_timeout = 120, health_interval = 1, health_timeout = 1, resolve_interval = 5;
  double backup_factor = 3.0, backup_min_age = 0.2;
  std::uint64_t shard_size = 0, shards_per_slot = 4;
  std::uint32_t max_attempts = 3, max_losses = 10, worker_slots = 0, max_shards = 100'000;
  std::size_t max_jobs = 1000, max_running_jobs = 16;
  std::uint64_t max_job_shards = 1'000'000;
  int max_message_mb = 64;
  bool no_backups = false;
  std::uint32_t max_shards_per_call = 64;
  double call_target_ms = 10;
  tolgrasp::JobLimits limits;
  app.add_option("--listen", listen, "address to listen on, HOST:PORT (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--workers", workers,
                 "comma-separated worker addresses host:port, dns:///name:port (every "
                 "address it resolves to is a worker) or file:PATH (a file of host:port lines, "
                 "or a directory of such files, one per worker); dns: and file: targets are "
                 "re-read every --resolve-interval")
      ->required();
  app.add_option("--db", db_path, "SQLite file for jobs, shards and results (created if missing)")
      ->required();
  app.add_option("--shard-size", shard_size,
                 "perturbations per shard in sync mode (0: about --shards-per-slot shards per "
                 "worker slot and round)")
      ->capture_default_str();
  app.add_option("--shards-per-slot", shards_per_slot, "automatic sharding target")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-attempts", max_attempts, "failures per shard before the job fails")
      ->check(CLI::Range(1u, 100u))
      ->capture_default_str();
  app.add_option("--max-losses", max_losses,
                 "times one shard may be lost with its worker (disconnect, not a drain) before "
                 "the job fails")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--rpc-timeout", rpc_timeout, "deadline of every shard call, seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--health-interval", health_interval, "seconds between health probes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--health-timeout", health_timeout, "deadline of a health probe, seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--resolve-interval", resolve_interval, "seconds between re-reads of dns:/// and file: worker targets")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--worker-slots", worker_slots,
                 "calls in flight per worker, each of one shard or of several packed ones "
                 "(0: the worker's thread count from Info)")
      ->capture_default_str();
  app.add_option("--max-shards-per-call", max_shards_per_call,
                 "most shards of one job packed into one call to a worker (EvaluateShards) when "
                 "they are small; 1: one shard per call")
      ->check(CLI::Range(1u, 4096u))
      ->capture_default_str();
  app.add_option("--call-target-ms", call_target_ms,
                 "pack only as many shards into one call as fit about this much worker compute "
                 "(by the job's measured time per evaluation), ms")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--no-backups", no_backups, "never send backup copies of straggling shards");
  app.add_option("--backup-factor", backup_factor,
                 "a shard running longer than this times the round's median gets a backup copy")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--backup-min-age", backup_min_age, "... and longer than this, seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-jobs", max_jobs, "unfinished jobs accepted at once")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-running-jobs", max_running_jobs, "jobs sharing the workers at once")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-message-mb", max_message_mb, "largest message accepted or sent, MiB")
      ->check(CLI::Range(1, 2047))
      ->capture_default_str();
  app.add_option("--max-vertices", limits.max_vertices, "largest part accepted")
      ->capture_default_str();
  app.add_option("--max-perturbations", limits.max_perturbations, "largest N accepted")
      ->capture_default_str();
  app.add_option("--max-candidates", limits.max_candidates, "largest candidate set accepted")
      ->capture_default_str();
  app.add_option("--max-shards", max_shards,
                 "largest shard count per round (work unit) accepted, in every mode")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-job-shards", max_job_shards,
                 "largest shard count of a whole job accepted (bounds its stored rows and the "
                 "replay after a restart)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  tolgrasp::TlsOptions tls;
  tolgrasp::AddTlsFlags(&app, &tls, /*server=*/true);
  std::string tokens_path, log_format = "text", retain = "7d", metrics_listen;
  app.add_option("--tokens", tokens_path,
                 "Bearer tokens of the clients, lines 'NAME SHA256HEX [admin]' (default: no "
                 "authentication, every caller is an admin)");
  app.add_option("--log-format", log_format, "text (PROGRAM: message key=value) or json")
      ->capture_default_str();
  app.add_option("--retain", retain,
                 "Delete finished jobs this long after they ended (7d, 12h, 30m, 45s; 0: keep)")
      ->capture_default_str();
  app.add_option("--metrics-listen", metrics_listen,
                 "Serve Prometheus metrics at http://HOST:PORT/metrics (default: off)");
  CLI11_PARSE(app, argc, argv);
  if (tolgrasp::Status s = tolgrasp::log::SetFormat(log_format); !s.ok()) {
    std::cerr << "tolgrasp-coordinator: " << s.message() << "\n";
    return 2;
  }
  tolgrasp::Result<std::chrono::seconds> retain_for = co::ParseDuration(retain, "--retain");
  if (!retain_for.ok()) {
    std::cerr << "tolgrasp-coordinator: " << retain_for.status().message() << "\n";
    return 2;
  }
  co::Authenticator auth;
  if (!tokens_path.empty()) {
    tolgrasp::Result<co::Authenticator> loaded = co::Authenticator::Load(tokens_path);
    if (!loaded.ok()) {
      std::cerr << "tolgrasp-coordinator: " << loaded.status().message() << "\n";
      return 2;
    }
    auth = std::move(loaded).value();
  }
  listen = tolgrasp::NormalizeListenAddress(listen);

  // Clients authenticate with tokens (--tokens), so the listener does not ask for client
  // certificates; to the workers the coordinator presents --tls-cert (mutual TLS).
  std::string tls_warning;
  tolgrasp::Result<std::shared_ptr<grpc::ServerCredentials>> server_credentials =
      tolgrasp::MakeServerCredentials(tls, listen, /*require_client_cert=*/false, &tls_warning);
  if (!server_credentials.ok()) {
    std::cerr << "tolgrasp-coordinator: " << server_credentials.status().message() << "\n";
    return 2;
  }
  if (!tls_warning.empty()) std::cerr << "tolgrasp-coordinator: " << tls_warning << std::endl;
  if (!auth.enabled() && !tolgrasp::IsLoopbackAddress(listen)) {
    std::cerr << "tolgrasp-coordinator: WARNING: no --tokens: every client on the network may "
                 "submit, read and cancel every job"
              << std::endl;
  }
  tolgrasp::Result<std::shared_ptr<grpc::ChannelCredentials>> worker_credentials =
      tolgrasp::MakeChannelCredentials(tls, /*require_client_cert=*/true);
  if (!worker_credentials.ok()) {
    std::cerr << "tolgrasp-coordinator: " << worker_credentials.status().message() << "\n";
    return 2;
  }

  tolgrasp::Result<std::vector<std::string>> targets = co::ParseWorkerTargets(workers);
  if (!targets.ok()) {
    std::cerr << "tolgrasp-coordinator: " << targets.status().message() << "\n";
    return 2;
  }
  tolgrasp::Result<std::unique_ptr<co::JobStore>> store = co::JobStore::Open(db_path);
  if (!store.ok()) {
    std::cerr << "tolgrasp-coordinator: " << store.status().message() << "\n";
    return 2;
  }

  std::atomic<co::Scheduler*> scheduler_ptr{nullptr};
  co::WorkerPoolOptions pool_options;
  pool_options.targets = targets.value();
  pool_options.health_interval = Ms(health_interval);
  pool_options.health_timeout = Ms(health_timeout);
  pool_options.resolve_interval = Ms(resolve_interval);
  pool_options.max_message_bytes = max_message_mb * 1024 * 1024;
  pool_options.slots_override = worker_slots;
  pool_options.credentials = worker_credentials.value();
  co::WorkerPool pool(pool_options, [&] {
    if (co::Scheduler* s = scheduler_ptr.load()) s->Kick();
  });
  pool.Start();

  co::SchedulerOptions scheduler_options;
  scheduler_options.max_attempts = max_attempts;
  scheduler_options.max_losses = max_losses;
  scheduler_options.rpc_timeout = Ms(rpc_timeout);
  scheduler_options.shard_size = shard_size;
  scheduler_options.shards_per_slot = shards_per_slot;
  scheduler_options.backups = !no_backups;
  scheduler_options.backup_factor = backup_factor;
  scheduler_options.backup_min_age = Ms(backup_min_age);
  scheduler_options.max_running_jobs = max_running_jobs;
  scheduler_options.limits = limits;
  scheduler_options.max_shards = max_shards;
  scheduler_options.max_shards_per_call = max_shards_per_call;
  scheduler_options.call_target =
      std::chrono::microseconds(static_cast<std::int64_t>(call_target_ms * 1000));
  scheduler_options.max_call_bytes = static_cast<std::size_t>(max_message_mb) << 20;
  co::Scheduler scheduler(pool, *store.value(), scheduler_options);
  scheduler_ptr.store(&scheduler);

  tolgrasp::Result<std::vector<co::StoredJob>> jobs = store.value()->LoadJobs();
  if (!jobs.ok()) {
    std::cerr << "tolgrasp-coordinator: " << jobs.status().message() << "\n";
    return 1;
  }
  for (const co::StoredJob& job : jobs.value()) {
    if (job.unreadable_unmarked) {
      std::cerr << "tolgrasp-coordinator: " << job.id << ": " << job.error << "; marked FAILED\n";
      if (tolgrasp::Status s = store.value()->SetEnded(job.id, tolgrasp::v1::JOB_STATE_FAILED,
                                                       job.finished_unix > 0
                                                           ? job.finished_unix
                                                           : std::chrono::duration<double>(
                                                                 std::chrono::system_clock::now()
                                                                     .time_since_epoch())
                                                                 .count(),  // --retain ages it
                                                       job.error);
          !s.ok()) {
        std::cerr << "tolgrasp-coordinator: " << job.id << ": " << s.message() << "\n";
      }
      continue;
    }
    if (job.state != tolgrasp::v1::JOB_STATE_QUEUED &&
        job.state != tolgrasp::v1::JOB_STATE_RUNNING) {
      continue;
    }
    if (tolgrasp::Status s = scheduler.Restore(job); !s.ok()) {
      std::cerr << "tolgrasp-coordinator: " << job.id << ": " << s.message() << "\n";
    }
  }

  co::ServiceOptions service_options;
  service_options.limits = limits;
  service_options.max_jobs = max_jobs;
  service_options.max_shards = max_shards;
  service_options.admission.max_shards = max_shards;
  service_options.admission.max_job_shards = max_job_shards;
  service_options.admission.max_message_bytes =
      static_cast<std::uint64_t>(max_message_mb) * 1024 * 1024;
  service_options.auth = auth;
  co::CoordinatorService service(scheduler, *store.value(), pool, service_options);

  co::Retention retention(*store.value(), retain_for.value(),
                          std::chrono::milliseconds(std::clamp<std::int64_t>(
                              retain_for.value().count() * 100, 1000, 600'000)));
  retention.Start();

  std::unique_ptr<co::metrics::Exposition> exposition;
  if (!metrics_listen.empty()) {
    co::metrics::Sources sources;
    co::JobStore* store_ptr = store.value().get();
    sources.jobs_by_state = [store_ptr] {
      auto counts = store_ptr->CountByState();
      return counts.ok() ? counts.value() : std::map<tolgrasp::v1::JobState, std::uint64_t>();
    };
    sources.workers = [&pool] { return pool.Status(); };
    tolgrasp::Result<std::unique_ptr<co::metrics::Exposition>> started =
        co::metrics::Exposition::Start(metrics_listen, std::move(sources));
    if (!started.ok()) {
      std::cerr << "tolgrasp-coordinator: " << started.status().message() << "\n";
      return 1;
    }
    exposition = std::move(started).value();
    std::cout << "tolgrasp-coordinator metrics on "
              << tolgrasp::WithPort(metrics_listen, exposition->port()) << std::endl;
  }

  int port = 0;
  std::unique_ptr<grpc::Server> server =
      tolgrasp::StartGrpcServer(listen, &service, max_message_mb, &port,
                                server_credentials.value());
  if (!server) {
    std::cerr << "tolgrasp-coordinator: cannot listen on " << listen << "\n";
    return 1;
  }
  std::cout << "tolgrasp-coordinator listening on " << tolgrasp::WithPort(listen, port) << " ("
            << pool.HealthyCount() << " healthy workers, db " << db_path
            << (tls.enabled() ? ", TLS" : ", plaintext") << ")" << std::endl;

  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus(tolgrasp::v1::Coordinator::service_full_name(), true);

  tolgrasp::ServeUntilSignalled(
      *server, "tolgrasp-coordinator",
      [&] {
        health->SetServingStatus(false);
        service.Shutdown();
      },
      2.0);
  retention.Stop();
  scheduler_ptr.store(nullptr);
  scheduler.Stop();
  pool.Stop();
  return 0;
}
