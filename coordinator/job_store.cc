#include "coordinator/job_store.h"

#include <sys/random.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "coordinator/metrics.h"
#include "coordinator/shard_counts_codec.h"

namespace tolgrasp::coordinator {
namespace {

// Records a database write's latency and outcome (coordinator/metrics.h) and passes it on.
class WriteTimer {
 public:
  Status Done(Status s) const {
    metrics::DbWrite(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(),
                     s.ok());
    return s;
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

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
  result BLOB,
  owner TEXT NOT NULL DEFAULT '',
  client TEXT NOT NULL DEFAULT ''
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
  std::unique_ptr<JobStore> store(new JobStore(std::move(db).value()));
  if (Status s = store->Migrate(); !s.ok()) {
    return Status::InvalidArgument("--db: cannot upgrade " + path + ": " + s.message());
  }
  return store;
}

Status JobStore::Migrate() {
  Result<Statement> st = db_->Prepare("PRAGMA table_info(jobs)");
  if (!st.ok()) return st.status();
  bool has_owner = false, has_client = false;
  for (;;) {
    Result<bool> row = st.value().Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    const std::string column = st.value().Text(1);
    has_owner = has_owner || column == "owner";
    has_client = has_client || column == "client";
  }
  // Jobs from before authentication belong to nobody: only an admin sees them.
  if (!has_owner) {
    if (Status s = db_->Exec("ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT ''");
        !s.ok()) {
      return s;
    }
  }
  if (!has_client) {
    if (Status s = db_->Exec("ALTER TABLE jobs ADD COLUMN client TEXT NOT NULL DEFAULT ''");
        !s.ok()) {
      return s;
    }
  }
  return db_->Exec("CREATE INDEX IF NOT EXISTS jobs_owner ON jobs (owner, seq)");
}

std::string JobStore::RandomJobId() {
  unsigned char bytes[16];
  std::size_t got = 0;
  while (got < sizeof(bytes)) {
    const ssize_t n = getrandom(bytes + got, sizeof(bytes) - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("getrandom failed");  // no entropy source: nothing to serve
    }
    got += static_cast<std::size_t>(n);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id = "job-";
  for (unsigned char b : bytes) {
    id.push_back(kHex[b >> 4]);
    id.push_back(kHex[b & 15]);
  }
  return id;
}

Result<std::string> JobStore::NextJobId() {
  std::lock_guard lock(mu_);
  return NextJobIdLocked();
}

Result<std::string> JobStore::NextJobIdLocked() {
  // 2^-128 per pair makes a collision practically impossible; checked all the same.
  for (int attempt = 0; attempt < 8; ++attempt) {
    std::string id = RandomJobId();
    Result<Statement> st = db_->Prepare("SELECT 1 FROM jobs WHERE id = ?");
    if (!st.ok()) return st.status();
    st.value().Bind(1, id);
    Result<bool> row = st.value().Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return id;
  }
  return Status::Internal("database: no unused job id after 8 random draws");
}

Status JobStore::InsertJob(const StoredJob& job) {
  std::lock_guard lock(mu_);
  return InsertJobLocked(job);
}

Status JobStore::InsertNewJob(StoredJob* job) {
  std::lock_guard lock(mu_);
  const WriteTimer timer;
  Result<std::string> id = NextJobIdLocked();
  if (!id.ok()) return timer.Done(id.status());
  job->id = std::move(id).value();
  return timer.Done(InsertJobLocked(*job));
}

Result<std::map<v1::JobState, std::uint64_t>> JobStore::CountByState() {
  std::lock_guard lock(mu_);
  Result<Statement> st = db_->Prepare("SELECT state, COUNT(*) FROM jobs GROUP BY state");
  if (!st.ok()) return st.status();
  std::map<v1::JobState, std::uint64_t> counts;
  for (;;) {
    Result<bool> row = st.value().Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    counts[static_cast<v1::JobState>(st.value().Int(0))] =
        static_cast<std::uint64_t>(st.value().Int(1));
  }
  return counts;
}

Status JobStore::InsertJobLocked(const StoredJob& job) {
  Result<Statement> st = db_->Prepare(
      "INSERT INTO jobs (id, request, mode, state, part_name, submitted, owner, client) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  if (!st.ok()) return st.status();
  return st.value()
      .Bind(1, job.id)
      .BindBlob(2, job.request.SerializeAsString())
      .Bind(3, job.mode)
      .Bind(4, static_cast<std::int64_t>(job.state))
      .Bind(5, job.part_name)
      .Bind(6, job.submitted_unix)
      .Bind(7, job.owner)
      .Bind(8, job.client.empty() ? job.request.client() : job.client)
      .Run();
}

Status JobStore::SetRunning(const std::string& id, double started_unix) {
  std::lock_guard lock(mu_);
  const WriteTimer timer;
  Result<Statement> st = db_->Prepare(
      "UPDATE jobs SET state = ?, started = CASE WHEN started = 0 THEN ? ELSE started END "
      "WHERE id = ?");
  if (!st.ok()) return st.status();
  return timer.Done(st.value()
      .Bind(1, static_cast<std::int64_t>(v1::JOB_STATE_RUNNING))
      .Bind(2, started_unix)
      .Bind(3, id)
      .Run());
}

Status JobStore::SetEnded(const std::string& id, v1::JobState state, double finished_unix,
                          const std::string& error) {
  std::lock_guard lock(mu_);
  const WriteTimer timer;
  Result<Statement> st =
      db_->Prepare("UPDATE jobs SET state = ?, finished = ?, error = ? WHERE id = ?");
  if (!st.ok()) return st.status();
  return timer.Done(st.value()
      .Bind(1, static_cast<std::int64_t>(state))
      .Bind(2, finished_unix)
      .Bind(3, error)
      .Bind(4, id)
      .Run());
}

Status JobStore::InsertShard(const std::string& id, const StoredShard& shard) {
  return InsertShards({ShardRow{id, shard}});
}

Status JobStore::InsertShards(const std::vector<ShardRow>& rows) {
  std::lock_guard lock(mu_);
  const WriteTimer timer;
  if (rows.empty()) return timer.Done(Status::Ok());
  if (!insert_shard_) {
    Result<Statement> st = db_->Prepare(
        "INSERT OR REPLACE INTO shards (job, unit, round, range_begin, range_end, counts, "
        "worker, compute_seconds) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    if (!st.ok()) return st.status();
    insert_shard_.emplace(std::move(st).value());
  }
  if (Status s = db_->Exec("BEGIN"); !s.ok()) return timer.Done(s);
  for (const ShardRow& row : rows) {
    const StoredShard& shard = row.shard;
    insert_shard_->Reset();
    const Status s = insert_shard_->Bind(1, row.job)
                         .Bind(2, static_cast<std::int64_t>(shard.unit))
                         .Bind(3, static_cast<std::int64_t>(shard.round))
                         .Bind(4, static_cast<std::int64_t>(shard.range.begin))
                         .Bind(5, static_cast<std::int64_t>(shard.range.end))
                         .BindBlob(6, EncodeShardCounts(shard.counts))
                         .Bind(7, shard.worker)
                         .Bind(8, shard.compute_seconds)
                         .Run();
    if (!s.ok()) {
      insert_shard_->Reset();
      (void)db_->Exec("ROLLBACK");
      return timer.Done(s);
    }
  }
  insert_shard_->Reset();
  if (Status s = db_->Exec("COMMIT"); !s.ok()) {
    (void)db_->Exec("ROLLBACK");
    return timer.Done(s);
  }
  return timer.Done(Status::Ok());
}

Status JobStore::StoreResult(const std::string& id, const v1::PlanResult& result,
                             double finished_unix) {
  std::lock_guard lock(mu_);
  const WriteTimer timer;
  Result<Statement> st = db_->Prepare(
      "UPDATE jobs SET state = ?, finished = ?, q_star = ?, result = ?, error = '' WHERE id = ?");
  if (!st.ok()) return st.status();
  return timer.Done(st.value()
      .Bind(1, static_cast<std::int64_t>(v1::JOB_STATE_DONE))
      .Bind(2, finished_unix)
      .Bind(3, result.q_star())
      .BindBlob(4, result.SerializeAsString())
      .Bind(5, id)
      .Run());
}

Result<std::vector<StoredJob>> JobStore::QueryJobs(const std::string& where,
                                                   const std::string& id) {
  Result<Statement> st = db_->Prepare(
      "SELECT id, request, mode, state, part_name, submitted, started, finished, error, q_star, "
      "owner, client FROM jobs " +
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
    job.owner = q.Text(10);
    job.client = q.Text(11);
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

Result<std::vector<JobRow>> JobStore::ListJobs(std::int64_t after_seq, std::size_t limit,
                                               bool all_owners, const std::string& owner) {
  std::lock_guard lock(mu_);
  Result<Statement> st = db_->Prepare(
      std::string("SELECT seq, id, mode, state, part_name, submitted, started, finished, error, "
                  "q_star, owner, client FROM jobs WHERE seq > ?") +
      (all_owners ? "" : " AND owner = ?") + " ORDER BY seq LIMIT ?");
  if (!st.ok()) return st.status();
  Statement& q = st.value();
  int index = 1;
  q.Bind(index++, after_seq);
  if (!all_owners) q.Bind(index++, owner);
  q.Bind(index, static_cast<std::int64_t>(limit));
  std::vector<JobRow> rows;
  for (;;) {
    Result<bool> row = q.Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    JobRow& r = rows.emplace_back();
    r.seq = q.Int(0);
    r.job.id = q.Text(1);
    r.job.mode = q.Text(2);
    r.job.state = static_cast<v1::JobState>(q.Int(3));
    r.job.part_name = q.Text(4);
    r.job.submitted_unix = q.Real(5);
    r.job.started_unix = q.Real(6);
    r.job.finished_unix = q.Real(7);
    r.job.error = q.Text(8);
    r.job.q_star = q.Real(9);
    r.job.owner = q.Text(10);
    r.job.client = q.Text(11);
  }
  return rows;
}

Result<std::optional<std::string>> JobStore::Owner(const std::string& id) {
  std::lock_guard lock(mu_);
  Result<Statement> st = db_->Prepare("SELECT owner FROM jobs WHERE id = ?");
  if (!st.ok()) return st.status();
  st.value().Bind(1, id);
  Result<bool> row = st.value().Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<std::string>();
  return std::optional<std::string>(st.value().Text(0));
}

Result<bool> JobStore::DeleteJob(const std::string& id) {
  std::lock_guard lock(mu_);
  if (Status s = db_->Exec("BEGIN"); !s.ok()) return s;
  Result<Statement> shards = db_->Prepare("DELETE FROM shards WHERE job = ?");
  Result<Statement> job = db_->Prepare("DELETE FROM jobs WHERE id = ?");
  Status s = !shards.ok() ? shards.status() : !job.ok() ? job.status() : Status::Ok();
  if (s.ok()) s = shards.value().Bind(1, id).Run();
  if (s.ok()) s = job.value().Bind(1, id).Run();
  if (!s.ok()) {
    (void)db_->Exec("ROLLBACK");
    return s;
  }
  Result<Statement> changes = db_->Prepare("SELECT changes()");
  bool deleted = false;
  if (changes.ok() && changes.value().Step().ok()) deleted = changes.value().Int(0) > 0;
  if (Status c = db_->Exec("COMMIT"); !c.ok()) return c;
  return deleted;
}

Result<std::size_t> JobStore::DeleteEndedBefore(double cutoff_unix) {
  std::lock_guard lock(mu_);
  const std::string ended = "state IN (" + std::to_string(v1::JOB_STATE_DONE) + ", " +
                            std::to_string(v1::JOB_STATE_FAILED) + ", " +
                            std::to_string(v1::JOB_STATE_CANCELLED) +
                            ") AND finished > 0 AND finished < ?";
  if (Status s = db_->Exec("BEGIN"); !s.ok()) return s;
  Result<Statement> shards =
      db_->Prepare("DELETE FROM shards WHERE job IN (SELECT id FROM jobs WHERE " + ended + ")");
  Result<Statement> jobs = db_->Prepare("DELETE FROM jobs WHERE " + ended);
  Status s = !shards.ok() ? shards.status() : !jobs.ok() ? jobs.status() : Status::Ok();
  if (s.ok()) s = shards.value().Bind(1, cutoff_unix).Run();
  if (s.ok()) s = jobs.value().Bind(1, cutoff_unix).Run();
  if (!s.ok()) {
    (void)db_->Exec("ROLLBACK");
    return s;
  }
  Result<Statement> changes = db_->Prepare("SELECT changes()");
  std::size_t count = 0;
  if (changes.ok() && changes.value().Step().ok()) {
    count = static_cast<std::size_t>(changes.value().Int(0));
  }
  if (Status c = db_->Exec("COMMIT"); !c.ok()) return c;
  return count;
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
    // Either layout: rows written before the compact one still restore.
    Result<ShardCounts> counts = DecodeShardCounts(q.Blob(4));
    if (!counts.ok()) {
      return Status::Internal("database: job " + id + " has unreadable shard counts: " +
                              counts.status().message());
    }
    shard.counts = std::move(counts).value();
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
