// coordinator/job_store.h: what is written is read back the same (jobs, shards in unit/index
// order, results), state changes persist across reopening, and a second opener of a database in
// use is refused with a message naming --db.
#include "coordinator/job_store.h"
#include "coordinator/shard_counts_codec.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <set>
#include <thread>
#include <vector>

namespace tolgrasp::coordinator {
namespace {

class JobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("tolgrasp-store-" + std::to_string(getpid()) + "-" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db"))
                .string();
    Remove();
  }
  void TearDown() override { Remove(); }
  void Remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  std::string path_;
};

StoredJob MakeJob(const std::string& id) {
  StoredJob job;
  job.id = id;
  job.request.mutable_job()->mutable_part()->set_name("bracket");
  job.request.set_mode(v1::COLLECTION_MODE_FIRST_K);
  job.request.set_shards(10);
  job.request.set_first(2);
  job.submitted_unix = 1000.5;
  job.part_name = "bracket";
  job.mode = "first-k";
  return job;
}

TEST_F(JobStoreTest, RoundTripsJobsShardsAndResults) {
  std::string first_id;
  {
    auto store = JobStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status().message();
    JobStore& s = *store.value();
    Result<std::string> id = s.NextJobId();
    ASSERT_TRUE(id.ok());
    // 128 random bits, hex: not guessable, not sequential.
    EXPECT_TRUE(std::regex_match(id.value(), std::regex("job-[0-9a-f]{32}"))) << id.value();
    first_id = id.value();
    ASSERT_TRUE(s.InsertJob(MakeJob(id.value())).ok());
    EXPECT_NE(s.NextJobId().value(), id.value());
    ASSERT_TRUE(s.SetRunning(id.value(), 1001.0).ok());
    // Out of order on purpose: loading sorts by unit, then range begin.
    for (auto [unit, begin] : {std::pair<int, int>{1, 50}, {0, 10}, {1, 0}, {0, 0}}) {
      StoredShard shard;
      shard.unit = static_cast<std::uint64_t>(unit);
      shard.round = static_cast<std::uint32_t>(unit);
      shard.range = {static_cast<std::uint64_t>(begin), static_cast<std::uint64_t>(begin + 10)};
      shard.counts.successes = {static_cast<std::uint64_t>(begin), 3, 0};
      shard.counts.evaluated = 10;
      shard.counts.rejected = 1;
      shard.worker = "w:1";
      shard.compute_seconds = 0.25;
      ASSERT_TRUE(s.InsertShard(id.value(), shard).ok());
    }
  }
  auto store = JobStore::Open(path_);  // reopened: everything persisted
  ASSERT_TRUE(store.ok()) << store.status().message();
  JobStore& s = *store.value();
  Result<std::optional<StoredJob>> job = s.LoadJob(first_id);
  ASSERT_TRUE(job.ok() && job.value().has_value());
  EXPECT_EQ(job.value()->state, v1::JOB_STATE_RUNNING);
  EXPECT_EQ(job.value()->started_unix, 1001.0);
  EXPECT_EQ(job.value()->request.first(), 2u);
  EXPECT_EQ(job.value()->mode, "first-k");

  Result<std::vector<StoredShard>> shards = s.LoadShards(first_id);
  ASSERT_TRUE(shards.ok());
  ASSERT_EQ(shards.value().size(), 4u);
  const std::vector<std::pair<std::uint64_t, std::uint64_t>> order = {
      {0, 0}, {0, 10}, {1, 0}, {1, 50}};
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(shards.value()[i].unit, order[i].first);
    EXPECT_EQ(shards.value()[i].range.begin, order[i].second);
    EXPECT_EQ(shards.value()[i].counts.successes[0], order[i].second);
    EXPECT_EQ(shards.value()[i].counts.rejected, 1u);
  }

  EXPECT_FALSE(s.LoadResult(first_id).value().has_value());
  v1::PlanResult result;
  result.set_q_star(0.75);
  result.set_part_name("bracket");
  ASSERT_TRUE(s.StoreResult(first_id, result, 1002.0).ok());
  Result<std::optional<v1::PlanResult>> loaded = s.LoadResult(first_id);
  ASSERT_TRUE(loaded.ok() && loaded.value().has_value());
  EXPECT_EQ(loaded.value()->SerializeAsString(), result.SerializeAsString());
  EXPECT_EQ(s.LoadJob(first_id).value()->state, v1::JOB_STATE_DONE);
  EXPECT_EQ(s.LoadJob(first_id).value()->q_star, 0.75);

  ASSERT_TRUE(s.SetEnded(first_id, v1::JOB_STATE_FAILED, 1003.0, "boom").ok());
  EXPECT_EQ(s.LoadJob(first_id).value()->error, "boom");
  EXPECT_FALSE(s.LoadJob("job-000404").value().has_value());
}

// Results are stored as the binary PlanResult (never a JSON copy): a 70,000-candidate
// result survives closing and reopening the file unchanged, and its row is exactly the
// serialized message.
TEST_F(JobStoreTest, LargeResultsAreStoredAsBinaryAndReadBackAfterReopening) {
  v1::PlanResult result;
  result.set_part_name("gear40");
  result.set_valid_evaluations(123456789012345ull);
  for (std::uint32_t i = 0; i < 70'000; ++i) {
    v1::CandidateResult* c = result.add_candidates();
    c->mutable_pose()->set_index(i);
    c->mutable_pose()->mutable_contact()->set_x(0.1 * i);
    c->set_q(1.0 / (i + 1));
    c->set_trials(500);
  }
  {
    auto store = JobStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status().message();
    ASSERT_TRUE(store.value()->InsertJob(MakeJob("job-000001")).ok());
    ASSERT_TRUE(store.value()->StoreResult("job-000001", result, 1002.0).ok());
  }
  {
    auto db = Database::Open(path_);
    ASSERT_TRUE(db.ok()) << db.status().message();
    auto st = db.value()->Prepare("SELECT result FROM jobs WHERE id = 'job-000001'");
    ASSERT_TRUE(st.ok()) << st.status().message();
    ASSERT_TRUE(st.value().Step().value());
    EXPECT_EQ(st.value().Blob(0), result.SerializeAsString());
  }
  auto store = JobStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status().message();
  Result<std::optional<v1::PlanResult>> loaded = store.value()->LoadResult("job-000001");
  ASSERT_TRUE(loaded.ok() && loaded.value().has_value());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(result, *loaded.value()));
}

TEST_F(JobStoreTest, ASecondCoordinatorOnTheSameFileIsRefused) {
  auto first = JobStore::Open(path_);
  ASSERT_TRUE(first.ok()) << first.status().message();
  ASSERT_TRUE(first.value()->InsertJob(MakeJob("job-000001")).ok());
  auto second = JobStore::Open(path_);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("--db"), std::string::npos) << second.status().message();
}

TEST_F(JobStoreTest, AFileThatIsNotADatabaseIsRefused) {
  {
    std::FILE* f = std::fopen(path_.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("this is not sqlite, just text that is long enough to have a header......\n", f);
    std::fclose(f);
  }
  auto store = JobStore::Open(path_);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.status().message().find("--db"), std::string::npos) << store.status().message();
}

TEST_F(JobStoreTest, ConcurrentInsertsOfNewJobsNeverShareAnId) {
  // Found by CI: two Submits at once took the same NextJobId and the second insert failed
  // (UNIQUE constraint), rejecting an accepted job. InsertNewJob allocates and inserts
  // atomically.
  auto store = JobStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status().message();
  constexpr int kThreads = 8, kPerThread = 25;
  std::vector<std::vector<std::string>> ids(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kPerThread; ++i) {
        StoredJob job = MakeJob("");
        const Status s = store.value()->InsertNewJob(&job);
        EXPECT_TRUE(s.ok()) << s.message();
        ids[static_cast<std::size_t>(t)].push_back(job.id);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  std::set<std::string> unique;
  for (const auto& list : ids) unique.insert(list.begin(), list.end());
  EXPECT_EQ(unique.size(), static_cast<std::size_t>(kThreads * kPerThread));
  for (const std::string& id : unique) EXPECT_TRUE(store.value()->LoadJob(id).value().has_value()) << id;
}

// Databases written before authentication get the owner and client columns on open; their
// jobs keep working and belong to nobody (only an admin sees them).
TEST_F(JobStoreTest, OldDatabasesAreMigratedAndListedWithoutTheirRequests) {
  {
    auto db = Database::Open(path_);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(db.value()
                    ->Exec("CREATE TABLE jobs (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT "
                           "NULL UNIQUE, request BLOB NOT NULL, mode TEXT NOT NULL, state INTEGER "
                           "NOT NULL, part_name TEXT NOT NULL, submitted REAL NOT NULL, started "
                           "REAL NOT NULL DEFAULT 0, finished REAL NOT NULL DEFAULT 0, error TEXT "
                           "NOT NULL DEFAULT '', q_star REAL NOT NULL DEFAULT 0, result BLOB);"
                           "INSERT INTO jobs (id, request, mode, state, part_name, submitted, "
                           "finished) VALUES ('job-000001', x'', 'sync', 3, 'old', 1.0, 2.0);")
                    .ok());
  }
  auto store = JobStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status().message();
  JobStore& s = *store.value();
  EXPECT_EQ(s.Owner("job-000001").value(), std::optional<std::string>(""));
  for (int i = 0; i < 5; ++i) {
    StoredJob job = MakeJob("");
    job.owner = i % 2 == 0 ? "alice" : "bob";
    ASSERT_TRUE(s.InsertNewJob(&job).ok());
  }
  // Pages of two, everybody's: 6 jobs in submission order, the old one first.
  std::vector<std::string> seen;
  std::int64_t after = 0;
  for (;;) {
    Result<std::vector<JobRow>> page = s.ListJobs(after, 2, true, "");
    ASSERT_TRUE(page.ok()) << page.status().message();
    if (page.value().empty()) break;
    for (const JobRow& r : page.value()) seen.push_back(r.job.owner);
    after = page.value().back().seq;
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"", "alice", "bob", "alice", "bob", "alice"}));
  EXPECT_EQ(s.ListJobs(0, 100, false, "bob").value().size(), 2u);
  // Retention: only jobs that ended before the cutoff go (the old DONE one at t = 2).
  EXPECT_EQ(s.DeleteEndedBefore(1.5).value(), 0u);
  EXPECT_EQ(s.DeleteEndedBefore(3.0).value(), 1u);
  EXPECT_FALSE(s.Owner("job-000001").value().has_value());
  EXPECT_EQ(s.CountByState().value().at(v1::JOB_STATE_QUEUED), 5u);
}

// Databases written before the compact shard-count layout hold serialized ShardResponse rows:
// one job with rows of both layouts loads every shard with its exact counts, and what is written
// now is the compact layout.
TEST_F(JobStoreTest, LegacyShardCountRowsStillLoad) {
  const auto shard = [](std::uint64_t begin, std::vector<std::uint64_t> successes) {
    StoredShard s;
    s.range = {begin, begin + 10};
    s.counts.successes = std::move(successes);
    s.counts.evaluated = 10;
    s.counts.rejected = 2;
    s.worker = "w:1";
    s.compute_seconds = 0.5;
    return s;
  };
  const StoredShard compact = shard(0, {0, 0, 8, 3, 8, 0});
  const StoredShard legacy = shard(10, {8, 1, 0, 0, 0, 7});
  {
    auto store = JobStore::Open(path_);
    ASSERT_TRUE(store.ok()) << store.status().message();
    ASSERT_TRUE(store.value()->InsertJob(MakeJob("job-mixed")).ok());
    ASSERT_TRUE(store.value()->InsertShard("job-mixed", compact).ok());
  }
  {
    // The row an earlier version wrote, as it wrote it.
    auto db = Database::Open(path_);
    ASSERT_TRUE(db.ok()) << db.status().message();
    Result<Statement> st = db.value()->Prepare(
        "INSERT INTO shards (job, unit, round, range_begin, range_end, counts, worker, "
        "compute_seconds) VALUES ('job-mixed', 0, 0, 10, 20, ?, 'w:1', 0.5)");
    ASSERT_TRUE(st.ok()) << st.status().message();
    ASSERT_TRUE(st.value().BindBlob(1, EncodeShardCountsLegacy(legacy.counts)).Run().ok());
    Result<Statement> stored =
        db.value()->Prepare("SELECT counts FROM shards WHERE range_begin = 0");
    ASSERT_TRUE(stored.ok());
    ASSERT_TRUE(stored.value().Step().value());
    EXPECT_EQ(stored.value().Blob(0), EncodeShardCounts(compact.counts));
  }
  auto store = JobStore::Open(path_);
  ASSERT_TRUE(store.ok()) << store.status().message();
  Result<std::vector<StoredShard>> shards = store.value()->LoadShards("job-mixed");
  ASSERT_TRUE(shards.ok()) << shards.status().message();
  ASSERT_EQ(shards->size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const StoredShard& want = i == 0 ? compact : legacy;
    EXPECT_EQ(shards.value()[i].range.begin, want.range.begin);
    EXPECT_EQ(shards.value()[i].counts.successes, want.counts.successes);
    EXPECT_EQ(shards.value()[i].counts.evaluated, 10u);
    EXPECT_EQ(shards.value()[i].counts.rejected, 2u);
  }
}

}  // namespace
}  // namespace tolgrasp::coordinator
