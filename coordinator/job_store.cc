#include "coordinator/job_store.h"

#include <cstdio>

namespace tolgrasp::coordinator {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  request BLOB NOT NULL,
  mode TEXT NOT NULL,
  state INTEGER NOT NULL,
  part_name TEXT NOT NULL,
  submitted REAL NOT NULL,
  started REAL NOT NULL DEFAULT 0,
  finished REAL NOT NULL DEFAULT 0,
  error TEXT NOT NULL DEFAULT '',
  q_star REAL NOT NULL DEFAULT 0,
  result BLOB
);
CREATE TABLE IF NOT EXISTS shards (
  job TEXT NOT NULL,
  unit INTEGER NOT NULL,
  round INTEGER NOT NULL,
  range_begin INTEGER NOT NULL,
  range_end INTEGER NOT NULL,
  counts BLOB NOT NULL,
  worker TEXT NOT NULL,
  compute_seconds REAL NOT NULL,
  PRIMARY KEY (job, unit, range_begin)
);
)sql";

std::string EncodeCounts(const ShardCounts& counts) {
  v1::ShardResponse message;
  message.mutable_successes()->Assign(counts.successes.begin(), counts.successes.end());
  message.set_evaluated(counts.evaluated);
  message.set_rejected(counts.rejected);
  return message.SerializeAsString();
}

}  // namespace

std::string DatabaseWriteError(const Status& status) {
  std::string message = status.message();
  if (message.starts_with("sqlite: ")) message.erase(0, 8);
  if (const std::size_t sql = message.find(" in: "); sql != std::string::npos) message.resize(sql);
  return "database write failed: " + message;
}

namespace {

// Reads the marker and the table names, changing nothing; OK if the file is (or may become)
// a tolgrasp database.
Status CheckMarker(Database& db, const std::string& path) {
  Result<Statement> id = db.Prepare("PRAGMA application_id;");
  if (!id.ok()) {
    return Status::InvalidArgument("--db: cannot use " + path +
                                   " (not an SQLite database, or in use by another "
                                   "coordinator?): " +
                                   id.status().message());
  }
  Result<bool> id_row = id.value().Step();
  if (!id_row.ok()) {
    return Status::InvalidArgument("--db: cannot use " + path +
                                   " (not an SQLite database, or in use by another "
                                   "coordinator?): " +
                                   id_row.status().message());
  }
  const std::int64_t application_id = id_row.value() ? id.value().Int(0) : 0;
  if (application_id == JobStore::kApplicationId) return Status::Ok();
  Result<Statement> tables =
      db.Prepare("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name;");
  if (!tables.ok()) return Status::InvalidArgument("--db: " + tables.status().message());
  std::string names;
  bool foreign = application_id != 0;
  for (;;) {
    Result<bool> row = tables.value().Step();
    if (!row.ok()) return Status::InvalidArgument("--db: " + row.status().message());
    if (!row.value()) break;
    const std::string name = tables.value().Text(0);
    if (!names.empty()) names.append(", ");
    names.append(name);
    if (name != "jobs" && name != "shards" && name != "sqlite_sequence") foreign = true;
  }
  if (!foreign) return Status::Ok();  // new, or an unmarked tolgrasp database
  return Status::InvalidArgument("--db: " + path + " is not a tolgrasp database (application_id " +
                                 std::to_string(application_id) +
                                 ", tables: " + (names.empty() ? "none" : names) +
                                 "); refusing to use it, nothing was changed");
}

}  // namespace

Result<std::unique_ptr<JobStore>> JobStore::Open(const std::string& path) {
  Result<std::unique_ptr<Database>> db = Database::Open(path);
  if (!db.ok()) return db.status();
  if (Status s = CheckMarker(*db.value(), path); !s.ok()) return s;
  for (const char* pragma : {"PRAGMA locking_mode=EXCLUSIVE;", "PRAGMA journal_mode=WAL;",
                             "PRAGMA synchronous=NORMAL;"}) {
    if (Status s = db.value()->Exec(pragma); !s.ok()) {
      return Status::InvalidArgument("--db: cannot use " + path +
                                     " (in use by another coordinator?): " + s.message());
    }
  }
  if (Status s = db.value()->Exec(kSchema); !s.ok()) {
    return Status::InvalidArgument("--db: " + path +
                                   " is not a tolgrasp database or is in use by another "
                                   "coordinator: " +
                                   s.message());
  }
  if (Status s =
          db.value()->Exec("PRAGMA application_id = " + std::to_string(kApplicationId) + ";");
      !s.ok()) {
    return Status::InvalidArgument("--db: " + path + ": " + s.message());
  }
  return std::unique_ptr<JobStore>(new JobStore(std::move(db).value()));
}

Result<std::string> JobStore::NextJobId() {
  std::lock_guard lock(mu_);
  return NextJobIdLocked();
}

Result<std::string> JobStore::NextJobIdLocked() {
  Result<Statement> st = db_->Prepare("SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs");
  if (!st.ok()) return st.status();
  Result<bool> row = st.value().Step();
  if (!row.ok()) return row.status();
  char id[32];
  std::snprintf(id, sizeof(id), "job-%06lld", static_cast<long long>(st.value().Int(0)));
  return std::string(id);
}

Status JobStore::InsertJob(const StoredJob& job) {
  std::lock_guard lock(mu_);
  return InsertJobLocked(job);
}

Status JobStore::InsertNewJob(StoredJob* job) {
  std::lock_guard lock(mu_);
  Result<std::string> id = NextJobIdLocked();
  if (!id.ok()) return id.status();
  job->id = std::move(id).value();
  return InsertJobLocked(*job);
}

Status JobStore::InsertJobLocked(const StoredJob& job) {
  Result<Statement> st = db_->Prepare(
      "INSERT INTO jobs (id, request, mode, state, part_name, submitted) "
      "VALUES (?, ?, ?, ?, ?, ?)");
  if (!st.ok()) return st.status();
  return st.value()
      .Bind(1, job.id)
      .BindBlob(2, job.request.SerializeAsString())
      .Bind(3, job.mode)
      .Bind(4, static_cast<std::int64_t>(job.state))
      .Bind(5, job.part_name)
      .Bind(6, job.submitted_unix)
      .Run();
}

Status JobStore::SetRunning(const std::string& id, double started_unix) {
  std::lock_guard lock(mu_);
  Result<Statement> st = db_->Prepare(
      "UPDATE jobs SET state = ?, started = CASE WHEN started = 0 THEN ? ELSE started END "
      "WHERE id = ?");
  if (!st.ok()) return st.status();
  return st.value()
      .Bind(1, static_cast<std::int64_t>(v1::JOB_STATE_RUNNING))
      .Bind(2, started_unix)
      .Bind(3, id)
      .Run();
}

Status JobStore::SetEnded(const std::string& id, v1::JobState state, double finished_unix,
                          const std::string& error) {
  std::lock_guard lock(mu_);
  Result<Statement> st =
      db_->Prepare("UPDATE jobs SET state = ?, finished = ?, error = ? WHERE id = ?");
  if (!st.ok()) return st.status();
  return st.value()
      .Bind(1, static_cast<std::int64_t>(state))
      .Bind(2, finished_unix)
      .Bind(3, error)
      .Bind(4, id)
      .Run();
}

Status JobStore::InsertShard(const std::string& id, const StoredShard& shard) {
  std::lock_guard lock(mu_);
  if (!insert_shard_) {
    Result<Statement> st = db_->Prepare(
        "INSERT OR REPLACE INTO shards (job, unit, round, range_begin, range_end, counts, "
        "worker, compute_seconds) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    if (!st.ok()) return st.status();
    insert_shard_.emplace(std::move(st).value());
  }
  insert_shard_->Reset();
  return insert_shard_->Bind(1, id)
      .Bind(2, static_cast<std::int64_t>(shard.unit))
      .Bind(3, static_cast<std::int64_t>(shard.round))
      .Bind(4, static_cast<std::int64_t>(shard.range.begin))
      .Bind(5, static_cast<std::int64_t>(shard.range.end))
      .BindBlob(6, EncodeCounts(shard.counts))
      .Bind(7, shard.worker)
      .Bind(8, shard.compute_seconds)
      .Run();
}

Status JobStore::StoreResult(const std::string& id, const v1::PlanResult& result,
                             double finished_unix) {
  std::lock_guard lock(mu_);
  Result<Statement> st = db_->Prepare(
      "UPDATE jobs SET state = ?, finished = ?, q_star = ?, result = ?, error = '' WHERE id = ?");
  if (!st.ok()) return st.status();
  return st.value()
      .Bind(1, static_cast<std::int64_t>(v1::JOB_STATE_DONE))
      .Bind(2, finished_unix)
      .Bind(3, result.q_star())
      .BindBlob(4, result.SerializeAsString())
      .Bind(5, id)
      .Run();
}

Result<std::vector<StoredJob>> JobStore::QueryJobs(const std::string& where,
                                                   const std::string& id) {
  Result<Statement> st = db_->Prepare(
      "SELECT id, request, mode, state, part_name, submitted, started, finished, error, q_star "
      "FROM jobs " +
      where + " ORDER BY seq");
  if (!st.ok()) return st.status();
  Statement& q = st.value();
  if (!id.empty()) q.Bind(1, id);
  std::vector<StoredJob> jobs;
  for (;;) {
    Result<bool> row = q.Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    StoredJob job;
    job.id = q.Text(0);
    const bool readable = job.request.ParseFromString(q.Blob(1));
    job.mode = q.Text(2);
    job.state = static_cast<v1::JobState>(q.Int(3));
    job.part_name = q.Text(4);
    job.submitted_unix = q.Real(5);
    job.started_unix = q.Real(6);
    job.finished_unix = q.Real(7);
    job.error = q.Text(8);
    job.q_star = q.Real(9);
    const std::int64_t raw_state = q.Int(3);
    const bool state_ok =
        raw_state >= 0 && raw_state < 1000 && v1::JobState_IsValid(static_cast<int>(raw_state));
    if (!readable || !state_ok) {
      // One damaged row fails that job, not the coordinator: the others are served.
      job.request.Clear();
      job.unreadable_unmarked = job.state != v1::JOB_STATE_FAILED;
      job.state = v1::JOB_STATE_FAILED;
      if (job.error.empty() || job.unreadable_unmarked) {
        job.error = "unreadable: the stored job does not parse (damaged database row)";
      }
    }
    jobs.push_back(std::move(job));
  }
  return jobs;
}

Result<std::vector<StoredJob>> JobStore::LoadJobs() {
  std::lock_guard lock(mu_);
  return QueryJobs("", "");
}

Result<std::optional<StoredJob>> JobStore::LoadJob(const std::string& id) {
  std::lock_guard lock(mu_);
  Result<std::vector<StoredJob>> jobs = QueryJobs("WHERE id = ?", id);
  if (!jobs.ok()) return jobs.status();
  if (jobs.value().empty()) return std::optional<StoredJob>();
  return std::optional<StoredJob>(std::move(jobs.value().front()));
}

Result<std::vector<StoredShard>> JobStore::LoadShards(const std::string& id) {
  std::lock_guard lock(mu_);
  Result<Statement> st = db_->Prepare(
      "SELECT unit, round, range_begin, range_end, counts, worker, compute_seconds FROM shards "
      "WHERE job = ? ORDER BY unit, range_begin");
  if (!st.ok()) return st.status();
  Statement& q = st.value();
  q.Bind(1, id);
  std::vector<StoredShard> shards;
  for (;;) {
    Result<bool> row = q.Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    StoredShard shard;
    shard.unit = static_cast<std::uint64_t>(q.Int(0));
    shard.round = static_cast<std::uint32_t>(q.Int(1));
    shard.range = {static_cast<std::uint64_t>(q.Int(2)), static_cast<std::uint64_t>(q.Int(3))};
    v1::ShardResponse counts;
    if (!counts.ParseFromString(q.Blob(4))) {
      return Status::Internal("database: job " + id + " has unreadable shard counts");
    }
    shard.counts.successes.assign(counts.successes().begin(), counts.successes().end());
    shard.counts.evaluated = counts.evaluated();
    shard.counts.rejected = counts.rejected();
    shard.worker = q.Text(5);
    shard.compute_seconds = q.Real(6);
    shards.push_back(std::move(shard));
  }
  return shards;
}

Result<std::optional<v1::PlanResult>> JobStore::LoadResult(const std::string& id) {
  std::lock_guard lock(mu_);
  Result<Statement> st =
      db_->Prepare("SELECT result FROM jobs WHERE id = ? AND result IS NOT NULL");
  if (!st.ok()) return st.status();
  st.value().Bind(1, id);
  Result<bool> row = st.value().Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<v1::PlanResult>();
  v1::PlanResult result;
  if (!result.ParseFromString(st.value().Blob(0))) {
    return Status::Internal("database: job " + id + " has an unreadable result");
  }
  return std::optional<v1::PlanResult>(std::move(result));
}

}  // namespace tolgrasp::coordinator
