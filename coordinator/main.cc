// tolgrasp-coordinator: accepts jobs, cuts them into shards, schedules the shards on the
// workers, reduces their counts into Q and persists jobs, shards and results in SQLite.
// Prints "tolgrasp-coordinator listening on HOST:PORT" once bound (port 0: picked by the OS).
// On start it resumes every unfinished job in --db; on SIGTERM/SIGINT it stops accepting
// calls, cancels the shards in flight and exits, leaving those jobs to the next start.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "coordinator/job_store.h"
#include "coordinator/scheduler.h"
#include "coordinator/service.h"
#include "coordinator/worker_pool.h"
#include "proto/grpc_server.h"

namespace {

std::chrono::milliseconds Ms(double seconds) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000.0));
}

}  // namespace

int main(int argc, char** argv) {
  namespace co = tolgrasp::coordinator;
  CLI::App app{"tolgrasp-coordinator: shards grasp-planning jobs over tolgrasp-worker processes"};
  std::string listen = "0.0.0.0:50050", workers, db_path;
  double rpc_timeout = 120, health_interval = 1, health_timeout = 1, resolve_interval = 5;
  double backup_factor = 3.0, backup_min_age = 0.2;
  std::uint64_t shard_size = 0, shards_per_slot = 4;
  std::uint32_t max_attempts = 3, max_losses = 10, worker_slots = 0, max_shards = 100'000;
  std::size_t max_jobs = 1000, max_running_jobs = 16;
  std::uint64_t max_job_shards = 1'000'000;
  int max_message_mb = 64;
  bool no_backups = false;
  tolgrasp::JobLimits limits;
  app.add_option("--listen", listen, "address to listen on, HOST:PORT (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--workers", workers,
                 "comma-separated worker addresses host:port, or dns:///name:port (every "
                 "address it resolves to is a worker; re-resolved every --resolve-interval)")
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
  app.add_option("--resolve-interval", resolve_interval, "seconds between DNS re-resolutions")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--worker-slots", worker_slots,
                 "shards in flight per worker (0: the worker's thread count from Info)")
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
  CLI11_PARSE(app, argc, argv);
  listen = tolgrasp::NormalizeListenAddress(listen);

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
                                                       job.finished_unix, job.error);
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
  co::CoordinatorService service(scheduler, *store.value(), pool, service_options);

  int port = 0;
  std::unique_ptr<grpc::Server> server =
      tolgrasp::StartGrpcServer(listen, &service, max_message_mb, &port);
  if (!server) {
    std::cerr << "tolgrasp-coordinator: cannot listen on " << listen << "\n";
    return 1;
  }
  std::cout << "tolgrasp-coordinator listening on " << tolgrasp::WithPort(listen, port) << " ("
            << pool.HealthyCount() << " healthy workers, db " << db_path << ")" << std::endl;

  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus(tolgrasp::v1::Coordinator::service_full_name(), true);

  tolgrasp::ServeUntilSignalled(
      *server, "tolgrasp-coordinator",
      [&] {
        health->SetServingStatus(false);
        service.Shutdown();
      },
      2.0);
  scheduler_ptr.store(nullptr);
  scheduler.Stop();
  pool.Stop();
  return 0;
}
