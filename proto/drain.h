// How a draining worker says so. A worker that got SIGTERM (a rolling restart, a scale-down,
// a node drain) first reports NOT_SERVING on grpc.health.v1, then answers every new shard and
// every shard it stops with UNAVAILABLE and a message starting with kDrainingPrefix. The
// coordinator takes such a worker out of its pool at once and requeues the shard elsewhere
// without counting an attempt: the shard did nothing wrong (docs/operations.md, Failure model).
#pragma once

#include <grpcpp/support/status.h>

#include <string>
#include <string_view>

namespace tolgrasp {

inline constexpr std::string_view kDrainingPrefix = "worker draining";

inline grpc::Status DrainingStatus(std::string_view detail) {
  std::string message(kDrainingPrefix);
  message.append(": ").append(detail);
  return {grpc::StatusCode::UNAVAILABLE, message};
}

inline bool IsDrainingStatus(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::UNAVAILABLE &&
         std::string_view(status.error_message()).starts_with(kDrainingPrefix);
}

}  // namespace tolgrasp
