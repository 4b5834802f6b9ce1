#include "client/coordinator_runner.h"

#include <exception>
#include <optional>
#include <utility>

#include "client/commands.h"

namespace tolgrasp::cli {

CoordinatorJobRunner::CoordinatorJobRunner(const RemoteFlags& flags, std::string client_name,
                                           const std::atomic<bool>* cancel)
    : client_(flags), client_name_(std::move(client_name)), cancel_(cancel) {}

Result<std::vector<v1::PlanResult>> CoordinatorJobRunner::Run(
    const std::vector<v1::JobSpec>& jobs, const analysis::BatchProgress& progress) {
  std::vector<std::string> ids;
  std::vector<std::optional<v1::PlanResult>> results(jobs.size());
  std::size_t done = 0;
  // Cancels every job of the batch that has not delivered its result; never throws (the error
  // being reported matters more).
  auto cancel_rest = [&] {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (results[i]) continue;
      try {
        client_.Cancel(ids[i]);
      } catch (const std::exception&) {
      }
    }
  };
  auto cancelled = [&] { return cancel_ != nullptr && cancel_->load(); };
  try {
    for (const v1::JobSpec& job : jobs) {
      if (cancelled()) {
        cancel_rest();
        return Status::FailedPrecondition("cancelled");
      }
      v1::SubmitRequest request;
      *request.mutable_job() = job;
      request.set_mode(v1::COLLECTION_MODE_SYNC);
      request.set_client(client_name_);
      ids.push_back(client_.Submit(request));
    }
    // Every job of the batch is watched, not just the next in order: a job that fails or is
    // cancelled elsewhere stops the batch at once, whatever its position.
    while (done < ids.size()) {
      for (std::size_t i = 0; i < ids.size(); ++i) {
        if (results[i]) continue;
        v1::ResultResponse response = client_.Result(ids[i]);
        if (response.state() == v1::JOB_STATE_DONE) {
          results[i] = std::move(*response.mutable_result());
          ++done;
          if (progress) progress(done, jobs.size());
        } else if (IsTerminal(response.state())) {
          results[i] = v1::PlanResult();  // ended: nothing to cancel
          cancel_rest();
          return Status::Internal("job " + ids[i] + " of the batch ended " +
                                  StateName(response.state()) +
                                  (response.error().empty() ? "" : ": " + response.error()));
        }
      }
      if (done == ids.size()) break;
      // Sleep until the first unfinished job ends or kCancelPoll passes, then look again.
      for (std::size_t i = 0; i < ids.size(); ++i) {
        if (!results[i]) {
          client_.WaitForEnd(ids[i], kCancelPoll);
          break;
        }
      }
      if (cancelled()) {
        cancel_rest();
        return Status::FailedPrecondition("cancelled");
      }
    }
    std::vector<v1::PlanResult> out;
    out.reserve(jobs.size());
    for (std::optional<v1::PlanResult>& r : results) out.push_back(std::move(*r));
    return out;
  } catch (const UsageError& e) {
    cancel_rest();
    return Status::InvalidArgument(e.what());
  } catch (const std::exception& e) {
    cancel_rest();
    return Status::Internal(e.what());
  }
}

}  // namespace tolgrasp::cli
