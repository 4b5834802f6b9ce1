// The cluster client commands: submit, watch, result, cancel, jobs, workers (plus cluster and
// bench, registered from their own files). Every call has a deadline (--timeout); an
// unreachable coordinator exits 1 with "cannot reach the coordinator at ...", a job the
// coordinator rejects exits 2 with its INVALID_ARGUMENT message naming the field.
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <string>

#include "client/commands.h"
#include "client/plan_options.h"
#include "client/remote_client.h"
#include "client/result_output.h"
#include "proto/log.h"

namespace tolgrasp::cli {
namespace {

struct SubmitCommand {
  JobFlags job;
  OutputFlags output;
  RemoteFlags remote;
  std::string mode = "sync";
  std::uint32_t shards = 0, first = 0, shard_size = 0;
  bool wait = false;
  std::string client;
};

std::string DefaultClientName() {
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  const char* user = std::getenv("USER");
  return std::string(user ? user : "user") + "@" + host;
}

std::string TimeText(double unix_seconds) {
  if (unix_seconds <= 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%d %H:%M:%S", &tm);
  return buffer;
}

// Prints and writes a finished job's result; throws for a job that did not finish.
void DeliverResult(CoordinatorClient& client, const std::string& job_id,
                   const OutputFlags& output) {
  const v1::ResultResponse response = client.Result(job_id);
  switch (response.state()) {
    case v1::JOB_STATE_DONE:
      break;
    case v1::JOB_STATE_FAILED:
      throw RuntimeFailure(job_id + " FAILED: " + response.error());
    case v1::JOB_STATE_CANCELLED:
      throw RuntimeFailure(job_id + " was cancelled" +
                           (response.error().empty() ? "" : ": " + response.error()));
    default:
      throw RuntimeFailure(job_id + " is " + StateName(response.state()) +
                           ", no result yet (tolgrasp watch " + job_id + ")");
  }
  if (!output.quiet) PrintResultTable(std::cout, response.result(), output.top);
  WriteResultFiles(output, response.result());
}

void RunSubmit(const SubmitCommand& command) {
  v1::SubmitRequest request;
  JobFlags job = command.job;
  job.trace = job.trace || !command.output.trace_path.empty();  // --trace FILE records it
  *request.mutable_job() = BuildJobSpec(job);
  if (command.mode == "sync") {
    request.set_mode(v1::COLLECTION_MODE_SYNC);
  } else if (command.mode == "first-k") {
    request.set_mode(v1::COLLECTION_MODE_FIRST_K);
  } else {
    throw UsageError("--mode: expected sync or first-k, got '" + command.mode + "'");
  }
  request.set_shards(command.shards);
  request.set_first(command.first);
  request.set_shard_size(command.shard_size);
  request.set_client(command.client.empty() ? DefaultClientName() : command.client);

  CoordinatorClient client(command.remote);
  const std::string job_id = client.Submit(request);
  if (!command.wait) {
    std::cout << job_id << std::endl;
    return;
  }
  if (!command.output.quiet) std::cerr << "tolgrasp submit: " << job_id << std::endl;
  client.Watch(job_id, command.output.quiet);
  DeliverResult(client, job_id, command.output);
}

}  // namespace

void AddRemoteCommands(CLI::App& app) {
  {
    auto command = std::make_shared<SubmitCommand>();
    CLI::App* submit = app.add_subcommand(
        "submit",
        "Send a job to a coordinator; prints the job id (or, with --wait, the result).\n"
        "Example: tolgrasp submit part.json -c localhost:50050 --perturbations 2000 --wait");
    AddJobFlags(submit, &command->job);
    AddRemoteFlags(submit, &command->remote);
    AddOutputFlags(submit, &command->output);
    submit
        ->add_option("--mode", command->mode,
                     "sync (every shard; identical to `plan`) or first-k (the first K of N "
                     "shards per round, the rest cancelled)")
        ->capture_default_str();
    submit->add_option("--shards", command->shards,
                       "first-k: N shards per round; sync: shard count per round (0: automatic)");
    submit->add_option("--first", command->first, "first-k: K, the shards reduced per round");
    submit->add_option("--shard-size", command->shard_size,
                       "sync: perturbations per shard (0: automatic)");
    submit->add_flag("--wait,-w", command->wait,
                     "Watch with a progress bar until the job ends, then print and write the "
                     "result");
    submit->add_option("--client", command->client,
                       "Name recorded with the job (default USER@HOST)");
    submit->callback([command] { RunSubmit(*command); });
  }
  {
    auto remote = std::make_shared<RemoteFlags>();
    auto job_id = std::make_shared<std::string>();
    auto quiet = std::make_shared<bool>(false);
    CLI::App* watch = app.add_subcommand(
        "watch", "Show a job's progress until it ends (exit 0 if DONE, 1 otherwise)");
    watch->add_option("job", *job_id, "Job id printed by submit")->required();
    AddRemoteFlags(watch, remote.get());
    watch->add_flag("--quiet,-q", *quiet, "No progress bar; only the final line");
    watch->callback([remote, job_id, quiet] {
      CoordinatorClient client(*remote);
      const v1::ProgressEvent last = client.Watch(*job_id, *quiet);
      std::cout << *job_id << " " << StateName(last.state())
                << (last.message().empty() ? "" : ": " + last.message()) << std::endl;
      if (last.state() != v1::JOB_STATE_DONE) {
        throw RuntimeFailure(*job_id + " ended " + StateName(last.state()));
      }
    });
  }
  {
    auto remote = std::make_shared<RemoteFlags>();
    auto output = std::make_shared<OutputFlags>();
    auto job_id = std::make_shared<std::string>();
    CLI::App* result = app.add_subcommand(
        "result", "Print a finished job's result and write it (--out/--csv/--svg)");
    result->add_option("job", *job_id, "Job id")->required();
    AddRemoteFlags(result, remote.get());
    AddOutputFlags(result, output.get());
    result->callback([remote, output, job_id] {
      CoordinatorClient client(*remote);
      DeliverResult(client, *job_id, *output);
    });
  }
  {
    auto remote = std::make_shared<RemoteFlags>();
    auto job_id = std::make_shared<std::string>();
    CLI::App* cancel = app.add_subcommand("cancel", "Cancel a queued or running job");
    cancel->add_option("job", *job_id, "Job id")->required();
    AddRemoteFlags(cancel, remote.get());
    cancel->callback([remote, job_id] {
      CoordinatorClient client(*remote);
      std::cout << *job_id << " " << StateName(client.Cancel(*job_id)) << std::endl;
    });
  }
  {
    auto remote = std::make_shared<RemoteFlags>();
    CLI::App* jobs = app.add_subcommand("jobs", "List the coordinator's jobs");
    AddRemoteFlags(jobs, remote.get());
    jobs->callback([remote] {
      CoordinatorClient client(*remote);
      const v1::ListJobsResponse response = client.ListJobs();
      std::printf("%-36s %-9s %-7s %-20s %-19s %-19s %7s  %-10s %s\n", "job", "state", "mode",
                  "part", "submitted (UTC)", "finished (UTC)", "Q*", "owner", "client / error");
      // Names and errors come from other clients: control characters (ANSI escapes, newlines)
      // are shown as '?' so no name can rewrite the terminal or forge a row.
      for (const v1::JobSummary& j : response.jobs()) {
        const std::string part = log::TerminalSafe(j.part_name());
        const std::string tail = log::TerminalSafe(j.error().empty() ? j.client() : j.error());
        const std::string owner = log::TerminalSafe(j.owner().empty() ? "-" : j.owner());
        std::printf("%-36s %-9s %-7s %-20.20s %-19s %-19s %7.4f  %-10s %s\n",
                    log::TerminalSafe(j.job_id()).c_str(), StateName(j.state()).c_str(),
                    log::TerminalSafe(j.mode()).c_str(), part.c_str(),
                    TimeText(j.submitted_unix()).c_str(), TimeText(j.finished_unix()).c_str(),
                    j.q_star(), owner.c_str(), tail.c_str());
      }
    });
  }
  {
    auto remote = std::make_shared<RemoteFlags>();
    auto job_id = std::make_shared<std::string>();
    CLI::App* remove = app.add_subcommand(
        "delete", "Delete a finished job with its shards and result from the coordinator");
    remove->add_option("job", *job_id, "Job id")->required();
    AddRemoteFlags(remove, remote.get());
    remove->callback([remote, job_id] {
      CoordinatorClient client(*remote);
      std::cout << *job_id << " deleted (was " << StateName(client.Delete(*job_id)) << ")"
                << std::endl;
    });
  }
  {
    auto remote = std::make_shared<RemoteFlags>();
    CLI::App* workers = app.add_subcommand("workers", "List the coordinator's workers");
    AddRemoteFlags(workers, remote.get());
    workers->callback([remote] {
      CoordinatorClient client(*remote);
      const v1::ListWorkersResponse response = client.ListWorkers();
      std::printf("%-28s %-9s %5s %9s %10s %8s  %s\n", "worker", "health", "cores", "in flight",
                  "shards ok", "failed", "version");
      for (const v1::WorkerStatus& w : response.workers()) {
        const std::string load = std::to_string(w.in_flight()) + "/" + std::to_string(w.limit());
        std::printf("%-28s %-9s %5u %9s %10llu %8llu  %s\n", w.address().c_str(),
                    w.healthy() ? "healthy" : "DOWN", w.cores(), load.c_str(),
                    static_cast<unsigned long long>(w.shards_done()),
                    static_cast<unsigned long long>(w.shards_failed()), w.version().c_str());
      }
    });
  }
  AddClusterCommand(app);
  AddBenchCommand(app);
  AddHealthCommand(app);
}

}  // namespace tolgrasp::cli
