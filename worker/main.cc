// tolgrasp-worker: serves Worker.EvaluateShard, Worker.Info, the standard grpc.health.v1
// health service and server reflection. Prints "tolgrasp-worker listening on HOST:PORT" once
// bound (with --listen HOST:0 the port is picked by the OS and the real one is printed), and
// shuts down gracefully on SIGTERM/SIGINT: running shards are cancelled, the server drains.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "worker/worker_service.h"

namespace {

// Seconds a SIGTERM'd worker waits for in-flight calls to finish before closing them.
constexpr double kDefaultGraceSeconds = 2.0;

// ":50051" (all interfaces, as in the docs' examples) -> "0.0.0.0:50051".
std::string Normalize(const std::string& address) {
  return !address.empty() && address.front() == ':' ? "0.0.0.0" + address : address;
}

std::string WithPort(const std::string& address, int port) {
  const std::size_t colon = address.rfind(':');
  const std::string host = colon == std::string::npos ? address : address.substr(0, colon);
  return host + ":" + std::to_string(port);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tolgrasp-worker: stateless gRPC server evaluating Monte Carlo shards"};
  std::string listen = "0.0.0.0:50051";
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int max_message_mb = 64;
  std::size_t cache_entries = 4;
  double grace = kDefaultGraceSeconds;
  tolgrasp::JobLimits limits;
  app.add_option("--listen", listen, "address to listen on, HOST:PORT (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--threads", threads, "evaluation threads (default: all cores)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--max-message-mb", max_message_mb, "largest request/response accepted, MiB")
      ->check(CLI::Range(1, 2047))
      ->capture_default_str();
  app.add_option("--cache-entries", cache_entries, "resolved jobs kept in the LRU cache")
      ->capture_default_str();
  app.add_option("--grace", grace, "seconds to drain in-flight calls on SIGTERM")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-vertices", limits.max_vertices, "largest part accepted")
      ->capture_default_str();
  app.add_option("--max-perturbations", limits.max_perturbations, "largest N accepted")
      ->capture_default_str();
  app.add_option("--max-candidates", limits.max_candidates, "largest candidate set accepted")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  listen = Normalize(listen);

  tolgrasp::worker::WorkerOptions options;
  options.threads = threads;
  options.limits = limits;
  options.cache_entries = cache_entries;
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  options.name = std::string(host) + " pid " + std::to_string(getpid());
  tolgrasp::worker::WorkerService service(options);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &port);
  builder.SetMaxReceiveMessageSize(max_message_mb * 1024 * 1024);
  builder.SetMaxSendMessageSize(max_message_mb * 1024 * 1024);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::cerr << "tolgrasp-worker: cannot listen on " << listen << "\n";
    return 1;
  }
  std::cout << "tolgrasp-worker listening on " << WithPort(listen, port) << " (threads " << threads
            << ")" << std::endl;

  boost::asio::io_context io;
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& error, int signal) {
    if (error) return;
    std::cerr << "tolgrasp-worker: signal " << signal << ", shutting down" << std::endl;
    service.CancelAll();
    server->Shutdown(std::chrono::system_clock::now() +
                     std::chrono::duration_cast<std::chrono::system_clock::duration>(
                         std::chrono::duration<double>(grace)));
  });
  std::thread signal_thread([&] { io.run(); });
  server->Wait();
  io.stop();
  signal_thread.join();
  return 0;
}
