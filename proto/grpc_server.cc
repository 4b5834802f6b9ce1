#include "proto/grpc_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <csignal>
#include <iostream>
#include <thread>

namespace tolgrasp {

grpc::Status ToGrpcStatus(const Status& status) {
  switch (status.code()) {
    case Status::Code::kOk:
      return grpc::Status::OK;
    case Status::Code::kInvalidArgument:
      return {grpc::StatusCode::INVALID_ARGUMENT, status.message()};
    case Status::Code::kResourceExhausted:
      return {grpc::StatusCode::RESOURCE_EXHAUSTED, status.message()};
    case Status::Code::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, status.message()};
    case Status::Code::kInternal:
      return {grpc::StatusCode::INTERNAL, status.message()};
  }
  return {grpc::StatusCode::UNKNOWN, status.message()};
}

std::string NormalizeListenAddress(const std::string& address) {
  return !address.empty() && address.front() == ':' ? "0.0.0.0" + address : address;
}

std::string WithPort(const std::string& address, int port) {
  const std::size_t colon = address.rfind(':');
  const std::string host = colon == std::string::npos ? address : address.substr(0, colon);
  return host + ":" + std::to_string(port);
}

std::unique_ptr<grpc::Server> StartGrpcServer(
    const std::string& listen, grpc::Service* service, int max_message_mb, int* port,
    std::shared_ptr<grpc::ServerCredentials> credentials) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  *port = 0;
  builder.AddListeningPort(listen,
                           credentials ? std::move(credentials) : grpc::InsecureServerCredentials(),
                           port);
  builder.SetMaxReceiveMessageSize(max_message_mb * 1024 * 1024);
  builder.SetMaxSendMessageSize(max_message_mb * 1024 * 1024);
  builder.RegisterService(service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || *port == 0) return nullptr;
  return server;
}

void ServeUntilSignalled(grpc::Server& server, const std::string& program,
                         const std::function<void()>& on_signal, double grace_seconds) {
  boost::asio::io_context io;
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& error, int signal) {
    if (error) return;
    std::cerr << program << ": signal " << signal << ", shutting down" << std::endl;
    if (on_signal) on_signal();
    server.Shutdown(std::chrono::system_clock::now() +
                    std::chrono::duration_cast<std::chrono::system_clock::duration>(
                        std::chrono::duration<double>(grace_seconds)));
  });
  std::thread signal_thread([&] { io.run(); });
  server.Wait();
  // Shutting down already: a second SIGINT/SIGTERM (srun, a supervisor that repeats its signal,
  // an impatient Ctrl-C) must not kill the process half-way through its clean exit. Ignored
  // before the signal_set goes away, which would put back the default (terminating) action.
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  io.stop();
  signal_thread.join();
}

}  // namespace tolgrasp
