// tolgrasp-worker: serves Worker.EvaluateShard, Worker.Info, the standard grpc.health.v1
// health service and server reflection. Prints "tolgrasp-worker listening on HOST:PORT" once
// bound (with --listen HOST:0 the port is picked by the OS and the real one is printed), and
// drains on SIGTERM/SIGINT: health goes NOT_SERVING first, then running and new shards are
// answered UNAVAILABLE "worker draining" (proto/drain.h) for --drain-seconds, so coordinators
// requeue them elsewhere without counting an attempt; then the server shuts down.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "proto/grpc_server.h"
#include "proto/tls_flags.h"
#include "worker/worker_service.h"

namespace {

// Seconds a SIGTERM'd worker waits for in-flight calls to finish before closing them.
constexpr double kDefaultGraceSeconds = 2.0;
// Seconds a draining worker keeps answering "draining" before it closes its port: one health
// probe period of the coordinator (--health-interval, default 1 s), so a coordinator learns of
// the drain from an answer it recognises rather than from a refused connection.
constexpr double kDefaultDrainSeconds = 1.0;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tolgrasp-worker: stateless gRPC server evaluating Monte Carlo shards"};
  std::string listen = "127.0.0.1:50051";
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int max_message_mb = 64;
  double cache_mb = 256;  // MiB; fractions allowed (a cache smaller than any job: tests)
  double grace = kDefaultGraceSeconds;
  double drain_seconds = kDefaultDrainSeconds;
  tolgrasp::JobLimits limits;
  app.add_option("--listen", listen, "address to listen on, HOST:PORT (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--threads", threads, "evaluation threads (default: all cores)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--max-message-mb", max_message_mb, "largest request/response accepted, MiB")
      ->check(CLI::Range(1, 2047))
      ->capture_default_str();
  app.add_option("--cache-mb", cache_mb,
                 "MiB of resolved jobs kept (LRU; shards name cached jobs by hash, 0: none)")
      ->check(CLI::Range(0.0, 1048576.0))
      ->capture_default_str();
  std::uint32_t max_batch_shards = 1024;
  app.add_option("--max-batch-shards", max_batch_shards,
                 "most shards taken in one EvaluateShards call (more: RESOURCE_EXHAUSTED)")
      ->check(CLI::Range(1u, 1u << 20))
      ->capture_default_str();
  app.add_option("--grace", grace, "seconds to drain in-flight calls on SIGTERM")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--drain-seconds", drain_seconds,
                 "on SIGTERM: seconds to answer 'draining' (health NOT_SERVING) before closing")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-vertices", limits.max_vertices, "largest part accepted")
      ->capture_default_str();
  app.add_option("--max-perturbations", limits.max_perturbations, "largest N accepted")
      ->capture_default_str();
  app.add_option("--max-candidates", limits.max_candidates, "largest candidate set accepted")
      ->capture_default_str();
  tolgrasp::TlsOptions tls;
  tolgrasp::AddTlsFlags(&app, &tls, /*server=*/true);
  CLI11_PARSE(app, argc, argv);
  listen = tolgrasp::NormalizeListenAddress(listen);
  // Mutual TLS: only callers holding a certificate of --tls-ca (the coordinator) are served.
  std::string tls_warning;
  tolgrasp::Result<std::shared_ptr<grpc::ServerCredentials>> credentials =
      tolgrasp::MakeServerCredentials(tls, listen, /*require_client_cert=*/true, &tls_warning);
  if (!credentials.ok()) {
    std::cerr << "tolgrasp-worker: " << credentials.status().message() << "\n";
    return 2;
  }
  if (!tls_warning.empty()) std::cerr << "tolgrasp-worker: " << tls_warning << std::endl;

  tolgrasp::worker::WorkerOptions options;
  options.threads = threads;
  options.limits = limits;
  options.cache_bytes = static_cast<std::size_t>(cache_mb * 1048576.0);
  options.max_batch_shards = max_batch_shards;
  options.max_message_bytes = static_cast<std::size_t>(max_message_mb) << 20;
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  options.name = std::string(host) + " pid " + std::to_string(getpid());
  tolgrasp::worker::WorkerService service(options);

  int port = 0;
  std::unique_ptr<grpc::Server> server =
      tolgrasp::StartGrpcServer(listen, &service, max_message_mb, &port, credentials.value());
  if (!server) {
    std::cerr << "tolgrasp-worker: cannot listen on " << listen << "\n";
    return 1;
  }
  std::cout << "tolgrasp-worker listening on " << tolgrasp::WithPort(listen, port) << " (threads "
            << threads << (tls.enabled() ? ", mutual TLS" : ", plaintext") << ")" << std::endl;

  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus(tolgrasp::v1::Worker::service_full_name(), true);

  tolgrasp::ServeUntilSignalled(
      *server, "tolgrasp-worker",
      [&] {
        health->SetServingStatus(false);  // "" and tolgrasp.v1.Worker: NOT_SERVING, before...
        service.Drain();                  // ... running shards stop and answer "draining"
        std::this_thread::sleep_for(std::chrono::duration<double>(drain_seconds));
      },
      grace);
  return 0;
}
