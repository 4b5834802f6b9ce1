// What every command that talks to a coordinator shares: the channel, a deadline on every
// call, the mapping of gRPC failures to the CLI's exit codes (bad input -> UsageError, exit 2,
// with the coordinator's INVALID_ARGUMENT message; unreachable/other -> RuntimeFailure, exit 1)
// and watching a job with a progress bar.
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "proto/tls.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::cli {

namespace v1 = ::tolgrasp::v1;

// Default coordinator address: $TOLGRASP_COORDINATOR, else localhost:50050.
std::string DefaultCoordinator();

struct RemoteFlags {
  std::string coordinator = DefaultCoordinator();  // --coordinator HOST:PORT
  double timeout_seconds = 30;                     // --timeout: deadline of each call
  TlsOptions tls;                                  // --tls-ca (and --tls-cert/--tls-key)
  std::string token_file;  // --token-file (default $TOLGRASP_TOKEN_FILE): bearer token
};
void AddRemoteFlags(CLI::App* command, RemoteFlags* flags);

class CoordinatorClient {
 public:
  explicit CoordinatorClient(const RemoteFlags& flags);

  // Each throws on failure (see Check).
  std::string Submit(const v1::SubmitRequest& request);
  v1::ResultResponse Result(const std::string& job_id);
  v1::JobState Cancel(const std::string& job_id);
  // Every job visible to this client, page by page (page_size per call).
  v1::ListJobsResponse ListJobs(std::uint32_t page_size = 1000);
  // Deletes a finished job and its shards; returns the state it had.
  v1::JobState Delete(const std::string& job_id);
  v1::ListWorkersResponse ListWorkers();
  // Streams the job's progress (a bar on stderr unless quiet) until it ends; the stream is
  // re-opened every minute so even watching has a deadline. Once an event has come, losing
  // the coordinator (a restart) or a stream ending early is retried with exponential backoff
  // and jitter (100 ms .. 5 s) for up to 5 minutes; then it throws a RuntimeFailure that
  // names the `tolgrasp watch JOB -c ADDR` command to resume with. Returns the last event.
  v1::ProgressEvent Watch(const std::string& job_id, bool quiet);
  // Waits at most `wait` for the job to end: true once it has ended, false if it is still
  // running after `wait` (so a caller can poll a cancel flag between calls). Throws as Check.
  bool WaitForEnd(const std::string& job_id, std::chrono::milliseconds wait);

  const std::string& address() const { return address_; }

 private:
  // The deadline and the bearer token (authorization metadata) of a call.
  void SetDeadline(grpc::ClientContext* context) const;
  // OK: nothing. INVALID_ARGUMENT, RESOURCE_EXHAUSTED, NOT_FOUND: UsageError with the
  // coordinator's message. UNAVAILABLE / DEADLINE_EXCEEDED: RuntimeFailure "cannot reach".
  void Check(const grpc::Status& status, std::string_view what) const;

  std::string address_;
  bool tls_ = false;
  std::string token_;  // "" : no authorization metadata
  std::chrono::milliseconds timeout_;
  std::unique_ptr<v1::Coordinator::Stub> stub_;
};

std::string StateName(v1::JobState state);
bool IsTerminal(v1::JobState state);

// tolgrasp cluster (client/cluster_command.cc) and tolgrasp bench (client/bench_command.cc),
// registered by AddRemoteCommands.
void AddClusterCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
// tolgrasp health (client/health_command.cc), registered by AddRemoteCommands.
void AddHealthCommand(CLI::App& app);

}  // namespace tolgrasp::cli
