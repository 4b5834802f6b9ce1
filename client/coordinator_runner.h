// The coordinator implementation of analysis::JobRunner: a study's batch is submitted at once
// (synchronous collection, so every result equals `tolgrasp plan` bit for bit), the cluster
// runs the jobs concurrently, and the results are collected as they finish (returned in
// order). Every job of the batch is watched: if any one fails or is cancelled, or the client
// cannot go on, the batch's other unfinished jobs are cancelled (best effort) and the error is
// returned within about kCancelPoll: INVALID_ARGUMENT with the coordinator's field-named
// message for a job it rejects, INTERNAL with the reason otherwise.
#pragma once

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

#include "analysis/job_runner.h"
#include "client/remote_client.h"

namespace tolgrasp::cli {

// How often a waiting batch checks its cancel flag.
inline constexpr std::chrono::milliseconds kCancelPoll{200};

class CoordinatorJobRunner final : public analysis::JobRunner {
 public:
  // `cancel`, if given, is polled while waiting for jobs (every kCancelPoll): once set, the
  // batch's unfinished jobs are cancelled on the coordinator and Run returns
  // FAILED_PRECONDITION "cancelled".
  CoordinatorJobRunner(const RemoteFlags& flags, std::string client_name,
                       const std::atomic<bool>* cancel = nullptr);

  Result<std::vector<v1::PlanResult>> Run(const std::vector<v1::JobSpec>& jobs,
                                          const analysis::BatchProgress& progress) override;
  std::string name() const override { return "coordinator " + client_.address(); }

 private:
  CoordinatorClient client_;
  std::string client_name_;
  const std::atomic<bool>* cancel_;
};

}  // namespace tolgrasp::cli
