// tolgrasp health ADDRESS: one grpc.health.v1.Health/Check call to a worker or a coordinator
// (both serve the standard health service, proto/grpc_server.cc). Exit 0 when the answer is
// SERVING, 1 otherwise (unreachable, deadline passed, NOT_SERVING), with one line saying which.
// It is the container image's HEALTHCHECK (deploy/Dockerfile), so a probe needs no extra
// program in the image; Kubernetes uses its built-in gRPC probe on the same service.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/support/byte_buffer.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "client/commands.h"
#include "client/remote_client.h"

namespace tolgrasp::cli {

namespace {

struct HealthFlags {
  std::string address;
  double timeout_seconds = 3;
};

// The wire form of HealthCheckResponse{status: SERVING}: field 1 (varint) = 1.
bool IsServing(const grpc::ByteBuffer& response) {
  std::vector<grpc::Slice> slices;
  if (!response.Dump(&slices).ok()) return false;
  std::string bytes;
  for (const grpc::Slice& s : slices) {
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  return bytes == std::string("\x08\x01", 2);
}

void RunHealth(const HealthFlags& flags) {
  auto channel = grpc::CreateChannel(flags.address, grpc::InsecureChannelCredentials());
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(flags.timeout_seconds * 1000)));
  context.set_wait_for_ready(true);  // a server still starting is waited for, up to the deadline
  // HealthCheckRequest{service=""} is zero bytes, but a ByteBuffer must hold a slice to be a
  // valid message (a default one makes gRPC abort with "API misuse").
  grpc::Slice empty;
  grpc::ByteBuffer request(&empty, 1), response;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  grpc::Status status;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                 &response, [&](grpc::Status s) {
                   std::lock_guard<std::mutex> lock(mu);
                   status = std::move(s);
                   done = true;
                   cv.notify_one();
                 });
  std::unique_lock<std::mutex> lock(mu);
  cv.wait(lock, [&] { return done; });
  if (!status.ok()) {
    throw RuntimeFailure(flags.address + " health check failed: " + status.error_message());
  }
  if (!IsServing(response)) throw RuntimeFailure(flags.address + " is not serving");
  std::printf("%s SERVING\n", flags.address.c_str());
}

}  // namespace

void AddHealthCommand(CLI::App& app) {
  auto flags = std::make_shared<HealthFlags>();
  CLI::App* health = app.add_subcommand(
      "health",
      "Check a worker or coordinator with the standard gRPC health service; exit 0 if SERVING.\n"
      "Example: tolgrasp health localhost:50051 --timeout 3");
  health->add_option("address", flags->address, "HOST:PORT of a worker or coordinator")
      ->required();
  health->add_option("--timeout", flags->timeout_seconds, "seconds to wait for the answer")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  health->callback([flags] { RunHealth(*flags); });
}

}  // namespace tolgrasp::cli
