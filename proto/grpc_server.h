// What tolgrasp's two gRPC servers (worker, coordinator) share: Status -> grpc::Status, and
// start-up with the standard health service and reflection, and shutdown on SIGINT/SIGTERM.
#pragma once

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <string>

#include "core/status.h"

namespace tolgrasp {

// INVALID_ARGUMENT, RESOURCE_EXHAUSTED, FAILED_PRECONDITION and INTERNAL map one to one; the
// message (which names the field and value) is kept.
grpc::Status ToGrpcStatus(const Status& status);

// ":50051" (all interfaces, as in the docs' examples) -> "0.0.0.0:50051"; others unchanged.
std::string NormalizeListenAddress(const std::string& address);

// "host:port" with the port replaced, for printing the address a ":0" listener really bound.
std::string WithPort(const std::string& address, int port);

// Builds and starts a server on `listen` serving `service` plus grpc.health.v1 and server
// reflection, with send/receive limits of max_message_mb MiB. Returns nullptr if it cannot
// listen; *port receives the bound port (useful with port 0). `credentials`: TLS or plaintext
// (proto/tls.h MakeServerCredentials); nullptr means plaintext.
std::unique_ptr<grpc::Server> StartGrpcServer(
    const std::string& listen, grpc::Service* service, int max_message_mb, int* port,
    std::shared_ptr<grpc::ServerCredentials> credentials = nullptr);

// Blocks until `server` has shut down. On SIGINT or SIGTERM (Boost.Asio's signal_set, on its
// own thread) prints "<program>: signal N, shutting down", calls on_signal (stop accepting and
// cancel work), then shuts the server down with `grace_seconds` for calls in flight.
void ServeUntilSignalled(grpc::Server& server, const std::string& program,
                         const std::function<void()>& on_signal, double grace_seconds);

}  // namespace tolgrasp
