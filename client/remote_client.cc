#include "client/remote_client.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <fstream>
#include <sstream>
#include <thread>

#include "client/commands.h"
#include "client/progress_bar.h"

namespace tolgrasp::cli {
namespace {

// Watch streams are re-opened this often, so that a watch, too, has a deadline.
constexpr std::chrono::seconds kWatchStreamDeadline{60};
// Reconnecting a watch (a coordinator restarting, a stream ended early): exponential backoff
// from 100 ms to 5 s, each delay jittered to [1/2, 1] of itself so that many clients do not
// come back in step; given up after kReconnectWindow without an answer.
constexpr std::chrono::milliseconds kReconnectFirst{100};
constexpr std::chrono::milliseconds kReconnectMax{5000};
constexpr std::chrono::seconds kReconnectWindow{300};

std::chrono::milliseconds ReconnectDelay(int attempt) {
  static thread_local std::uint64_t state =
      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) | 1;
  state ^= state << 13;
  state ^= state >> 7;
  state ^= state << 17;
  const double u = static_cast<double>(state >> 11) * 0x1.0p-53;
  const double full = std::min<double>(
      static_cast<double>(kReconnectMax.count()),
      static_cast<double>(kReconnectFirst.count()) * std::ldexp(1.0, std::min(attempt, 20)));
  return std::chrono::milliseconds(static_cast<std::int64_t>(full * (0.5 + 0.5 * u)));
}
constexpr int kMaxMessageBytes = 64 * 1024 * 1024;

std::string Fixed3(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3f", value);
  return buffer;
}

// The token file's first line, without surrounding whitespace.
std::string ReadToken(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--token-file: cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);
  const std::size_t b = line.find_first_not_of(" \t\r");
  const std::size_t e = line.find_last_not_of(" \t\r");
  if (b == std::string::npos) throw UsageError("--token-file: '" + path + "' is empty");
  return line.substr(b, e - b + 1);
}

}  // namespace

std::string DefaultCoordinator() {
  const char* env = std::getenv("TOLGRASP_COORDINATOR");
  return env != nullptr && *env != '\0' ? env : "localhost:50050";
}

void AddRemoteFlags(CLI::App* command, RemoteFlags* flags) {
  command->add_option("--coordinator,-c", flags->coordinator,
                      "Coordinator address HOST:PORT (default $TOLGRASP_COORDINATOR or "
                      "localhost:50050)");
  command
      ->add_option("--timeout", flags->timeout_seconds,
                   "Deadline of each call to the coordinator, seconds (default 30)")
      ->check(CLI::PositiveNumber);
  command->add_option("--tls-ca", flags->tls.ca,
                      "PEM CA certificate that signed the coordinator's (enables TLS)");
  command->add_option("--tls-cert", flags->tls.cert, "PEM client certificate (optional)");
  command->add_option("--tls-key", flags->tls.key, "PEM key of --tls-cert");
  if (const char* env = std::getenv("TOLGRASP_TOKEN_FILE"); env != nullptr) {
    flags->token_file = env;
  }
  command->add_option("--token-file", flags->token_file,
                      "File whose first line is this client's bearer token (default "
                      "$TOLGRASP_TOKEN_FILE)");
}

std::string StateName(v1::JobState state) {
  switch (state) {
    case v1::JOB_STATE_QUEUED:
      return "QUEUED";
    case v1::JOB_STATE_RUNNING:
      return "RUNNING";
    case v1::JOB_STATE_DONE:
      return "DONE";
    case v1::JOB_STATE_FAILED:
      return "FAILED";
    case v1::JOB_STATE_CANCELLED:
      return "CANCELLED";
    default:
      return "UNKNOWN";
  }
}

bool IsTerminal(v1::JobState state) {
  return state == v1::JOB_STATE_DONE || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

CoordinatorClient::CoordinatorClient(const RemoteFlags& flags)
    : address_(flags.coordinator),
      timeout_(static_cast<std::int64_t>(flags.timeout_seconds * 1000.0)) {
  if (address_.empty()) throw UsageError("--coordinator: empty address");
  tolgrasp::Result<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      MakeChannelCredentials(flags.tls, /*require_client_cert=*/false);
  if (!credentials.ok()) throw UsageError(credentials.status().message());
  tls_ = flags.tls.enabled();
  if (!flags.token_file.empty()) token_ = ReadToken(flags.token_file);
  if (!token_.empty() && !tls_ && !IsLoopbackAddress(address_)) {
    // A bearer token in plaintext can be read off the network and replayed.
    throw UsageError("--token-file: refusing to send a bearer token without TLS to " + address_ +
                     " (not a loopback address); pass --tls-ca to connect with TLS");
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  stub_ = v1::Coordinator::NewStub(
      grpc::CreateCustomChannel(address_, credentials.value(), args));
}

void CoordinatorClient::SetDeadline(grpc::ClientContext* context) const {
  context->set_deadline(std::chrono::system_clock::now() + timeout_);
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
}

void CoordinatorClient::Check(const grpc::Status& status, std::string_view what) const {
  if (status.ok()) return;
  switch (status.error_code()) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::NOT_FOUND:
      throw UsageError(status.error_message());
    case grpc::StatusCode::UNAUTHENTICATED:
      throw RuntimeFailure(std::string(what) + ": the coordinator at " + address_ +
                           " refused the credentials (--token-file): " + status.error_message());
    case grpc::StatusCode::PERMISSION_DENIED:
      throw RuntimeFailure(std::string(what) + ": permission denied: " + status.error_message());
    case grpc::StatusCode::UNAVAILABLE:
      throw RuntimeFailure(
          "cannot reach the coordinator at " + address_ + " (" + std::string(what) +
          "): " + status.error_message() +
          (tls_ ? " (TLS on: does the coordinator use TLS, and did --tls-ca sign its certificate?)"
                : " (plaintext: if the coordinator uses TLS, pass --tls-ca)"));
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      throw RuntimeFailure("the coordinator at " + address_ + " did not answer " +
                           std::string(what) + " within --timeout " +
                           std::to_string(static_cast<double>(timeout_.count()) / 1000.0) + " s");
    default:
      throw RuntimeFailure(std::string(what) + " at " + address_ + ": " + status.error_message());
  }
}

std::string CoordinatorClient::Submit(const v1::SubmitRequest& request) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::SubmitResponse response;
  Check(stub_->Submit(&context, request, &response), "submit");
  return response.job_id();
}

v1::ResultResponse CoordinatorClient::Result(const std::string& job_id) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::JobRef ref;
  ref.set_job_id(job_id);
  v1::ResultResponse response;
  Check(stub_->Result(&context, ref, &response), "result");
  return response;
}

v1::JobState CoordinatorClient::Cancel(const std::string& job_id) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::JobRef ref;
  ref.set_job_id(job_id);
  v1::CancelResponse response;
  Check(stub_->Cancel(&context, ref, &response), "cancel");
  return response.state();
}

v1::ListJobsResponse CoordinatorClient::ListJobs(std::uint32_t page_size) {
  v1::ListJobsResponse all;
  v1::ListJobsRequest request;
  request.set_page_size(page_size);
  for (;;) {
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::ListJobsResponse page;
    Check(stub_->ListJobs(&context, request, &page), "jobs");
    for (v1::JobSummary& j : *page.mutable_jobs()) *all.add_jobs() = std::move(j);
    if (page.next_page_token().empty()) break;
    request.set_page_token(page.next_page_token());
  }
  return all;
}

v1::JobState CoordinatorClient::Delete(const std::string& job_id) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::JobRef ref;
  ref.set_job_id(job_id);
  v1::DeleteResponse response;
  Check(stub_->Delete(&context, ref, &response), "delete");
  return response.state();
}

v1::ListWorkersResponse CoordinatorClient::ListWorkers() {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::ListWorkersResponse response;
  Check(stub_->ListWorkers(&context, v1::ListWorkersRequest(), &response), "workers");
  return response;
}

v1::ProgressEvent CoordinatorClient::Watch(const std::string& job_id, bool quiet) {
  ProgressBar bar(job_id, "perturbations", quiet);
  v1::JobRef ref;
  ref.set_job_id(job_id);
  v1::ProgressEvent last;
  int attempt = 0;    // reconnects since the last event
  bool ever = false;  // an event came: the coordinator exists; losing it later is retried
  auto lost_since = std::chrono::steady_clock::now();
  for (;;) {
    grpc::ClientContext context;
    SetDeadline(&context);
    context.set_deadline(std::chrono::system_clock::now() + kWatchStreamDeadline);
    std::unique_ptr<grpc::ClientReader<v1::ProgressEvent>> reader = stub_->Watch(&context, ref);
    v1::ProgressEvent event;
    bool any = false;
    while (reader->Read(&event)) {
      any = true;
      last = event;
      std::string detail = StateName(event.state());
      if (event.rounds() > 0) {
        detail += ", round " + std::to_string(event.round()) + "/" + std::to_string(event.rounds());
      }
      detail += ", shards " + std::to_string(event.shards_done()) + "/" +
                std::to_string(event.shards_total()) + " (" +
                std::to_string(event.shards_in_flight()) + " running, " +
                std::to_string(event.shards_retried()) + " retried), " +
                std::to_string(event.workers()) + " workers, Q* " + Fixed3(event.q_star());
      if (!event.message().empty()) detail += ", " + event.message();
      if (event.perturbations_total() > 0) {
        bar.Update(event.perturbations_done(), event.perturbations_total(), detail);
      }
      if (IsTerminal(event.state())) break;
    }
    const grpc::Status status = reader->Finish();
    if (IsTerminal(last.state())) break;
    if (any) {
      ever = true;
      attempt = 0;
      lost_since = std::chrono::steady_clock::now();
    }
    if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED && any) continue;
    // A coordinator restarting (UNAVAILABLE), or a stream that ended before the job did:
    // reconnect with backoff. Anything else (NOT_FOUND, bad input) is final.
    const bool retry = ever && (status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                                status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED ||
                                (status.ok() && any));
    if (!retry) {
      bar.Finish();
      Check(status, "watch");
      throw RuntimeFailure("watch: the coordinator closed the stream without an event");
    }
    if (std::chrono::steady_clock::now() - lost_since > kReconnectWindow) {
      bar.Finish();
      throw RuntimeFailure("lost the coordinator at " + address_ + " while watching " + job_id +
                           " (" + status.error_message() + "); the job goes on there: resume " +
                           "with `tolgrasp watch " + job_id + " -c " + address_ + "`");
    }
    if (attempt == 0 && !status.ok() && !quiet) {
      std::cerr << "\ntolgrasp: lost the coordinator at " << address_ << " ("
                << status.error_message() << "); reconnecting (or later: tolgrasp watch " << job_id
                << " -c " << address_ << ")" << std::endl;
    }
    std::this_thread::sleep_for(ReconnectDelay(attempt++));
  }
  bar.Finish();
  return last;
}

bool CoordinatorClient::WaitForEnd(const std::string& job_id, std::chrono::milliseconds wait) {
  grpc::ClientContext context;
  SetDeadline(&context);
  context.set_deadline(std::chrono::system_clock::now() + wait);
  v1::JobRef ref;
  ref.set_job_id(job_id);
  std::unique_ptr<grpc::ClientReader<v1::ProgressEvent>> reader = stub_->Watch(&context, ref);
  v1::ProgressEvent event;
  bool ended = false;
  while (!ended && reader->Read(&event)) ended = IsTerminal(event.state());
  if (ended) context.TryCancel();  // the rest of the stream is of no interest
  const grpc::Status status = reader->Finish();
  if (ended) return true;
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) return false;
  Check(status, "watch");
  throw RuntimeFailure("watch: the coordinator closed the stream of " + job_id +
                       " before the job ended");
}

}  // namespace tolgrasp::cli
