// The coordinator implementation of analysis::JobRunner: a study's batch is submitted at once
// (synchronous collection, so every result equals `tolgrasp plan` bit for bit), the cluster
// runs the jobs concurrently, and the results are collected in order. If one job fails or the
// client cannot go on, the batch's other unfinished jobs are cancelled (best effort) and the
// error returned: INVALID_ARGUMENT with the coordinator's field-named message for a job it
// rejects, INTERNAL with the reason otherwise.
#pragma once

#include <string>
#include <vector>

#include "analysis/job_runner.h"
#include "client/remote_client.h"

namespace tolgrasp::cli {

class CoordinatorJobRunner final : public analysis::JobRunner {
 public:
  CoordinatorJobRunner(const RemoteFlags& flags, std::string client_name);

  Result<std::vector<v1::PlanResult>> Run(const std::vector<v1::JobSpec>& jobs,
                                          const analysis::BatchProgress& progress) override;
  std::string name() const override { return "coordinator " + client_.address(); }

 private:
  CoordinatorClient client_;
  std::string client_name_;
};

}  // namespace tolgrasp::cli
