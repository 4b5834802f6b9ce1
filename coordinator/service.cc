#include "coordinator/service.h"

#include <algorithm>
#include <iostream>

#include "coordinator/admission.h"
#include "proto/grpc_server.h"
#include "proto/log.h"

namespace tolgrasp::coordinator {
namespace {

double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

bool Terminal(v1::JobState state) {
  return state == v1::JOB_STATE_DONE || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

grpc::Status NotFound(const std::string& id) {
  return {grpc::StatusCode::NOT_FOUND, "job_id: no job '" + id + "' on this coordinator"};
}

v1::ProgressEvent EventFor(const StoredJob& job) {
  v1::ProgressEvent event;
  event.set_job_id(job.id);
  event.set_state(job.state);
  event.set_q_star(job.q_star);
  event.set_message(job.error);
  return event;
}

constexpr std::uint32_t kDefaultPageSize = 1000;
constexpr std::uint32_t kMaxPageSize = 10000;

// A failure of the job store as clients see it: UNAVAILABLE with SQLite's own message and
// never the SQL text (issue 8: no SQL in client errors); other statuses as they are.
grpc::Status StoreStatus(const Status& status, bool write) {
  if (!status.message().starts_with("sqlite: ")) return ToGrpcStatus(status);
  std::string message = DatabaseWriteError(status);
  if (!write) message.replace(0, std::string("database write").size(), "database read");
  return {grpc::StatusCode::UNAVAILABLE, message};
}

}  // namespace

grpc::Status CoordinatorService::Authorize(const grpc::ServerContextBase& context,
                                           const std::string& id) const {
  Caller caller;
  if (grpc::Status s = options_.auth.Authenticate(context, &caller); !s.ok()) return s;
  tolgrasp::Result<std::optional<std::string>> owner = store_.Owner(id);
  if (!owner.ok()) return StoreStatus(owner.status(), /*write=*/false);
  if (!owner.value()) return NotFound(id);
  if (!Authenticator::MayAccess(caller, *owner.value())) {
    return {grpc::StatusCode::PERMISSION_DENIED,
            "job_id: " + id + " belongs to another client (token '" + caller.name + "')"};
  }
  return grpc::Status::OK;
}

CoordinatorService::CoordinatorService(Scheduler& scheduler, JobStore& store, WorkerPool& pool,
                                       ServiceOptions options)
    : scheduler_(scheduler),
      store_(store),
      pool_(pool),
      options_(std::move(options)),
      watch_hub_(
          scheduler_, [this](const std::string& id) { return NextWatchEvent(id); },
          options_.watch_min_period, options_.watch_heartbeat) {}

grpc::Status CoordinatorService::Submit(grpc::ServerContext* context,
                                        const v1::SubmitRequest* request,
                                        v1::SubmitResponse* response) {
  Caller caller;
  if (grpc::Status s = options_.auth.Authenticate(*context, &caller); !s.ok()) return s;
  if (!request->has_job()) {
    return {grpc::StatusCode::INVALID_ARGUMENT, "job: missing (SubmitRequest.job)"};
  }
  tolgrasp::Result<ResolvedJob> resolved = ResolveJob(request->job(), options_.limits);
  if (!resolved.ok()) return ToGrpcStatus(resolved.status());
  if (grpc::Status s = CheckCollection(*request, resolved->schedule, options_.max_shards);
      !s.ok()) {
    return s;
  }
  if (grpc::Status s = CheckShardCounts(*request, resolved->schedule, options_.admission);
      !s.ok()) {
    return s;
  }
  if (grpc::Status s =
          CheckMessageSize(*request, resolved->model.candidates.size(), options_.admission);
      !s.ok()) {
    return s;
  }
  // Checked and counted atomically: concurrent Submits never accept more than --max-jobs.
  Scheduler::Reservation slot = scheduler_.Reserve(options_.max_jobs);
  if (!slot) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "max_jobs: " + std::to_string(options_.max_jobs) +
                " unfinished jobs already accepted (coordinator --max-jobs); retry later"};
  }
  StoredJob job;
  job.request = *request;
  job.state = v1::JOB_STATE_QUEUED;
  job.submitted_unix = NowUnix();
  job.part_name = request->job().part().name();
  job.mode = request->mode() == v1::COLLECTION_MODE_FIRST_K ? "first-k" : "sync";
  job.owner = caller.name;
  job.client = request->client();
  if (Status s = store_.InsertNewJob(&job); !s.ok()) {
    // The database refuses writes (disk full, read-only, I/O error): nothing was accepted.
    return {grpc::StatusCode::UNAVAILABLE,
            DatabaseWriteError(s) +
                " (new jobs are refused until the coordinator's --db accepts "
                "writes again; retry later)"};
  }
  log::Event("coordinator", "accepted",
             {{"job", job.id},
              {"mode", job.mode},
              {"part", job.part_name},
              {"candidates", std::to_string(resolved->model.candidates.size())},
              {"owner", job.owner},
              {"client", request->client()}});
  scheduler_.Add(job, std::make_shared<const ResolvedJob>(std::move(resolved).value()),
                 std::move(slot));
  response->set_job_id(job.id);
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::ProgressEvent>* CoordinatorService::Watch(
    grpc::CallbackServerContext* context, const v1::JobRef* request) {
  return watch_hub_.Open(request->job_id(), Authorize(*context, request->job_id()));
}

WatchHub::Next CoordinatorService::NextWatchEvent(const std::string& job_id) {
  if (std::optional<v1::ProgressEvent> event = scheduler_.Progress(job_id)) return {event, {}};
  tolgrasp::Result<std::optional<StoredJob>> stored = store_.LoadJob(job_id);
  if (!stored.ok()) return {std::nullopt, StoreStatus(stored.status(), /*write=*/false)};
  if (!stored.value()) return {std::nullopt, NotFound(job_id)};
  // Finished (or ended while we looked): the outcome; a DONE event carries the totals.
  v1::ProgressEvent last = EventFor(*stored.value());
  if (last.state() == v1::JOB_STATE_DONE) {
    tolgrasp::Result<std::optional<v1::PlanResult>> result = store_.LoadResult(job_id);
    if (result.ok() && result.value()) {
      last.set_perturbations_done(result.value()->perturbations_evaluated());
      last.set_perturbations_total(result.value()->perturbations_evaluated());
      last.set_rounds(result.value()->rounds());
      last.set_round(last.rounds());
    }
  }
  return {last, {}};
}

grpc::Status CoordinatorService::Result(grpc::ServerContext* context, const v1::JobRef* request,
                                        v1::ResultResponse* response) {
  if (grpc::Status s = Authorize(*context, request->job_id()); !s.ok()) return s;
  tolgrasp::Result<std::optional<StoredJob>> stored = store_.LoadJob(request->job_id());
  if (!stored.ok()) return StoreStatus(stored.status(), /*write=*/false);
  if (!stored.value()) return NotFound(request->job_id());
  const StoredJob& job = *stored.value();
  std::optional<v1::ProgressEvent> live = scheduler_.Progress(job.id);
  const v1::JobState state = live ? live->state() : job.state;
  response->set_state(state);
  // An end the database has not taken yet (scheduler.h) is reported as it is.
  response->set_error(live && Terminal(state) ? live->message() : job.error);
  if (state == v1::JOB_STATE_DONE) {
    if (std::optional<v1::PlanResult> unstored = scheduler_.UnpersistedResult(job.id)) {
      *response->mutable_result() = std::move(*unstored);
    } else {
      tolgrasp::Result<std::optional<v1::PlanResult>> result = store_.LoadResult(job.id);
      if (!result.ok()) return StoreStatus(result.status(), /*write=*/false);
      if (result.value()) *response->mutable_result() = std::move(*result.value());
    }
  }
  tolgrasp::Result<std::vector<StoredShard>> shards = store_.LoadShards(job.id);
  if (!shards.ok()) return StoreStatus(shards.status(), /*write=*/false);
  for (const StoredShard& s : shards.value()) {
    v1::ShardTiming* timing = response->add_shards();
    timing->set_unit(static_cast<std::uint32_t>(s.unit));
    timing->set_round(s.round);
    timing->mutable_range()->set_begin(s.range.begin);
    timing->mutable_range()->set_end(s.range.end);
    timing->set_worker(s.worker);
    timing->set_compute_seconds(s.compute_seconds);
  }
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::Cancel(grpc::ServerContext* context, const v1::JobRef* request,
                                        v1::CancelResponse* response) {
  if (grpc::Status s = Authorize(*context, request->job_id()); !s.ok()) return s;
  if (std::optional<v1::JobState> state = scheduler_.Cancel(request->job_id())) {
    response->set_state(*state);
    return grpc::Status::OK;
  }
  tolgrasp::Result<std::optional<StoredJob>> stored = store_.LoadJob(request->job_id());
  if (!stored.ok()) return StoreStatus(stored.status(), /*write=*/false);
  if (!stored.value()) return NotFound(request->job_id());
  response->set_state(stored.value()->state);  // already ended: cancelling changes nothing
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::ListJobs(grpc::ServerContext* context,
                                          const v1::ListJobsRequest* request,
                                          v1::ListJobsResponse* response) {
  Caller caller;
  if (grpc::Status s = options_.auth.Authenticate(*context, &caller); !s.ok()) return s;
  const std::uint32_t page_size =
      request->page_size() == 0 ? kDefaultPageSize : std::min(request->page_size(), kMaxPageSize);
  std::int64_t after = 0;
  if (!request->page_token().empty()) {
    const std::string& token = request->page_token();
    const bool digits = token.size() <= 18 && std::all_of(token.begin(), token.end(), [](char c) {
                          return c >= '0' && c <= '9';
                        });
    if (!digits) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "page_token: not a token from ListJobsResponse.next_page_token, got '" +
                  log::Escape(token) + "'"};
    }
    after = std::stoll(token);
  }
  // One row more than the page tells whether another page follows.
  tolgrasp::Result<std::vector<JobRow>> rows =
      store_.ListJobs(after, page_size + 1, caller.admin, caller.name);
  if (!rows.ok()) return StoreStatus(rows.status(), /*write=*/false);
  if (rows.value().size() > page_size) {
    rows.value().resize(page_size);
    response->set_next_page_token(std::to_string(rows.value().back().seq));
  }
  for (const JobRow& row : rows.value()) {
    const StoredJob& job = row.job;
    v1::JobSummary* s = response->add_jobs();
    s->set_job_id(job.id);
    s->set_part_name(job.part_name);
    s->set_mode(job.mode);
    s->set_submitted_unix(job.submitted_unix);
    s->set_finished_unix(job.finished_unix);
    s->set_client(job.client);
    s->set_owner(job.owner);
    std::optional<v1::ProgressEvent> live = scheduler_.Progress(job.id);
    s->set_state(live ? live->state() : job.state);
    s->set_error(live && Terminal(live->state()) ? live->message() : job.error);
    s->set_q_star(live ? live->q_star() : job.q_star);
  }
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::ListWorkers(grpc::ServerContext* context,
                                             const v1::ListWorkersRequest* /*request*/,
                                             v1::ListWorkersResponse* response) {
  Caller caller;
  if (grpc::Status s = options_.auth.Authenticate(*context, &caller); !s.ok()) return s;
  for (v1::WorkerStatus& w : pool_.Status()) *response->add_workers() = std::move(w);
  return grpc::Status::OK;
}

grpc::Status CoordinatorService::Delete(grpc::ServerContext* context, const v1::JobRef* request,
                                        v1::DeleteResponse* response) {
  if (grpc::Status s = Authorize(*context, request->job_id()); !s.ok()) return s;
  if (std::optional<v1::ProgressEvent> live = scheduler_.Progress(request->job_id())) {
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "job_id: " + request->job_id() + " is still " +
                (live->state() == v1::JOB_STATE_QUEUED ? "QUEUED" : "RUNNING") +
                "; cancel it first (tolgrasp cancel " + request->job_id() + ")"};
  }
  tolgrasp::Result<std::optional<StoredJob>> stored = store_.LoadJob(request->job_id());
  if (!stored.ok()) return StoreStatus(stored.status(), /*write=*/false);
  if (!stored.value()) return NotFound(request->job_id());
  tolgrasp::Result<bool> deleted = store_.DeleteJob(request->job_id());
  if (!deleted.ok()) return StoreStatus(deleted.status(), /*write=*/true);
  if (!deleted.value()) return NotFound(request->job_id());
  response->set_state(stored.value()->state);
  log::Event("coordinator", "deleted", {{"job", request->job_id()}});
  return grpc::Status::OK;
}

}  // namespace tolgrasp::coordinator
