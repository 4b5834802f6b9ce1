// The coordinator's durable state in one SQLite file: every accepted job (its SubmitRequest
// bytes, state, timestamps, error), every reduced shard (job, unit, round, index range, counts
// bytes) and every finished result. A coordinator restarted on the same file rebuilds each
// unfinished job by replaying its shards in unit order (see Scheduler::Restore), so no shard
// whose counts were stored is evaluated again.
//
// Schema marker: a tolgrasp database carries PRAGMA application_id = kApplicationId. Open()
// reads it (and the table names) before changing anything, and refuses a file that is some
// other program's SQLite database without creating a table or switching its journal mode. A
// file without the marker is taken only if it is empty or holds exactly tolgrasp's tables
// (a database of an earlier version), and then gets the marker.
//
// One coordinator per file: the database is opened in exclusive locking mode, so a second
// coordinator on the same --db fails at startup instead of corrupting the first one's state
// (and no per-transaction file locks are taken).
//
// Durability: WAL journal with synchronous=NORMAL -- a commit survives the coordinator process
// being killed (SIGKILL), which is the failure this store is for; a power loss may lose the
// last commits, which then are simply recomputed.
//
// Thread safety: every method may be called from any thread (one internal mutex).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/sqlite.h"
#include "core/shard.h"
#include "proto/tolgrasp.pb.h"

namespace tolgrasp::coordinator {

namespace v1 = ::tolgrasp::v1;

struct StoredJob {
  std::string id;
  v1::SubmitRequest request;  // as accepted (job spec, mode, shards, first, shard size)
  v1::JobState state = v1::JOB_STATE_QUEUED;
  double submitted_unix = 0;
  double started_unix = 0;   // 0 until it first runs
  double finished_unix = 0;  // 0 until it ends
  std::string error;         // FAILED / CANCELLED reason
  std::string part_name;
  std::string mode;  // "sync" or "first-k"
  double q_star = 0;
  // Its stored request does not parse (a damaged row): reported FAILED "unreadable: ...", and
  // `unreadable_unmarked` until that state has been written (see JobStore::Open's caller).
  bool unreadable_unmarked = false;
  std::string owner;   // token name of the submitter ("" without authentication)
  std::string client;  // SubmitRequest.client, kept in its own column for ListJobs
};

// What ListJobs shows of a job: every column except the stored request and result.
struct JobRow {
  std::int64_t seq = 0;  // insertion order, the paging key
  StoredJob job;         // request left empty
};

struct StoredShard {
  std::uint64_t unit = 0;  // 0-based index of the AdaptivePlan work unit
  std::uint32_t round = 0;
  IndexRange range;
  ShardCounts counts;
  std::string worker;
  double compute_seconds = 0;
};

// A shard of the job `job`, for a batch write.
struct ShardRow {
  std::string job;
  StoredShard shard;
};

// "database write failed: <SQLite's own message>" (e.g. "database or disk is full"), without
// the SQL: what clients are told when a write of the store fails.
std::string DatabaseWriteError(const Status& status);

class JobStore {
 public:
  static constexpr std::int32_t kApplicationId = 0x74677370;  // "tgsp"
  static Result<std::unique_ptr<JobStore>> Open(const std::string& path);

  // A fresh random id: "job-" and 32 hex digits (128 bits from the OS's CSPRNG), so ids can
  // be neither guessed nor enumerated.
  static std::string RandomJobId();
  // A fresh id, unique within this database, if nothing is inserted in between.
  Result<std::string> NextJobId();
  Status InsertJob(const StoredJob& job);
  // Gives `job` a fresh id and inserts it, atomically: concurrent Submits never share an id.
  Status InsertNewJob(StoredJob* job);
  Status SetRunning(const std::string& id, double started_unix);
  // Terminal states other than DONE (which StoreResult sets).
  Status SetEnded(const std::string& id, v1::JobState state, double finished_unix,
                  const std::string& error);
  Status InsertShard(const std::string& id, const StoredShard& shard);
  // Every row in one transaction: all are stored or none (the scheduler's group commit: one
  // commit per tick instead of one per shard).
  Status InsertShards(const std::vector<ShardRow>& rows);
  // DONE with its result, in one transaction.
  Status StoreResult(const std::string& id, const v1::PlanResult& result, double finished_unix);

  Result<std::vector<StoredJob>> LoadJobs();
  // One page of jobs in submission order with seq > after_seq, at most `limit`, only those of
  // `owner` unless all_owners; never reads the stored requests or results.
  Result<std::vector<JobRow>> ListJobs(std::int64_t after_seq, std::size_t limit,
                                       bool all_owners, const std::string& owner);
  // How many jobs are in each state (for the metrics).
  Result<std::map<v1::JobState, std::uint64_t>> CountByState();
  // The job's owner, nullopt if there is no such job.
  Result<std::optional<std::string>> Owner(const std::string& id);
  // Deletes a job with its shards and result; false if there was none.
  Result<bool> DeleteJob(const std::string& id);
  // Deletes every job that ended (DONE, FAILED, CANCELLED) before `cutoff_unix`, with its
  // shards; returns how many.
  Result<std::size_t> DeleteEndedBefore(double cutoff_unix);
  Result<std::optional<StoredJob>> LoadJob(const std::string& id);
  // Ordered by unit, then range begin.
  Result<std::vector<StoredShard>> LoadShards(const std::string& id);
  Result<std::optional<v1::PlanResult>> LoadResult(const std::string& id);

 private:
  explicit JobStore(std::unique_ptr<Database> db) : db_(std::move(db)) {}
  // Adds the columns newer versions keep (owner, client) to an existing database.
  Status Migrate();
  Result<std::vector<StoredJob>> QueryJobs(const std::string& where, const std::string& id);

  Result<std::string> NextJobIdLocked();          // REQUIRES: mu_ held
  Status InsertJobLocked(const StoredJob& job);   // REQUIRES: mu_ held
  std::mutex mu_;
  std::unique_ptr<Database> db_;  // guarded by mu_
  // InsertShard runs once per shard (thousands a second): prepared once. Guarded by mu_.
  std::optional<Statement> insert_shard_;
};

}  // namespace tolgrasp::coordinator
