#include "client/coordinator_runner.h"

#include <exception>
#include <utility>

#include "client/commands.h"

namespace tolgrasp::cli {

CoordinatorJobRunner::CoordinatorJobRunner(const RemoteFlags& flags, std::string client_name,
                                           const std::atomic<bool>* cancel)
    : client_(flags), client_name_(std::move(client_name)), cancel_(cancel) {}

Result<std::vector<v1::PlanResult>> CoordinatorJobRunner::Run(
    const std::vector<v1::JobSpec>& jobs, const analysis::BatchProgress& progress) {
  std::vector<std::string> ids;
  std::size_t collected = 0;
  // Cancels what this batch left running; never throws (the error being reported matters more).
  auto cancel_rest = [&] {
    for (std::size_t i = collected; i < ids.size(); ++i) {
      try {
        client_.Cancel(ids[i]);
      } catch (const std::exception&) {
      }
    }
  };
  try {
    for (const v1::JobSpec& job : jobs) {
      if (cancel_ != nullptr && cancel_->load()) {
        cancel_rest();
        return Status::FailedPrecondition("cancelled");
      }
      v1::SubmitRequest request;
      *request.mutable_job() = job;
      request.set_mode(v1::COLLECTION_MODE_SYNC);
      request.set_client(client_name_);
      ids.push_back(client_.Submit(request));
    }
    std::vector<v1::PlanResult> results;
    results.reserve(jobs.size());
    auto cancelled = [&] { return cancel_ != nullptr && cancel_->load(); };
    for (; collected < ids.size(); ++collected) {
      while (!client_.WaitForEnd(ids[collected], kCancelPoll)) {
        if (cancelled()) break;
      }
      if (cancelled()) {
        cancel_rest();
        return Status::FailedPrecondition("cancelled");
      }
      v1::ResultResponse response = client_.Result(ids[collected]);
      if (response.state() != v1::JOB_STATE_DONE) {
        ++collected;  // this one has ended; cancel the others
        cancel_rest();
        return Status::Internal("job " + ids[collected - 1] + " of the batch ended " +
                                StateName(response.state()) +
                                (response.error().empty() ? "" : ": " + response.error()));
      }
      results.push_back(std::move(*response.mutable_result()));
      if (progress) progress(collected + 1, jobs.size());
    }
    return results;
  } catch (const UsageError& e) {
    cancel_rest();
    return Status::InvalidArgument(e.what());
  } catch (const std::exception& e) {
    cancel_rest();
    return Status::Internal(e.what());
  }
}

}  // namespace tolgrasp::cli
