// The coordinator's --db file against real coordinator processes (issue 8, defect 6):
//   - one unparsable row in the jobs table fails that job ("unreadable") and the others are
//     served, instead of the coordinator refusing to start;
//   - a --db that is another program's SQLite file is refused after reading the schema marker
//     (PRAGMA application_id) and its tables, touching nothing: same bytes, no tolgrasp table,
//     no switch to WAL.
#include <sqlite3.h>

#include "coordinator/job_store.h"
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

void Sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error != nullptr ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

std::string SqlText(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return "open failed";
  std::string out;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(st, 0);
      if (!out.empty()) out.push_back(',');
      out.append(text ? reinterpret_cast<const char*>(text) : "");
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(DatabaseFile, AnUnreadableJobRowFailsThatJobAndTheOthersAreServed) {
  TempDir dir;
  Cluster cluster(dir, 1, 1);
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    const CliResult done = RunCli({"submit", ExamplePart("t_bracket"), "--perturbations", "100",
                                   "-c", cluster.coordinator(), "--wait", "--quiet"},
                                  dir);
    ASSERT_EQ(done.exit_code, 0) << done.err;
  }
  const CliResult before = RunCli({"jobs", "-c", cluster.coordinator()}, dir);
  ASSERT_EQ(before.exit_code, 0);
  cluster.KillCoordinator();
  // Damage the second job's stored request (what a bad disk block or a hand edit does).
  Sql(dir.File("coordinator.db"), "UPDATE jobs SET request = x'ffffffff0f' WHERE seq = 2;");
  const std::string damaged =
      SqlText(dir.File("coordinator.db"), "SELECT id FROM jobs WHERE seq = 2");
  const std::string first =
      SqlText(dir.File("coordinator.db"), "SELECT id FROM jobs WHERE seq = 1");
  ASSERT_FALSE(damaged.empty());
  ASSERT_FALSE(first.empty());

  cluster.StartCoordinator();
  const CliResult bad = RunCli({"result", damaged, "-c", cluster.coordinator(), "-q"}, dir);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find(damaged + " FAILED: unreadable"), std::string::npos) << bad.err;
  const CliResult good = RunCli(
      {"result", first, "-c", cluster.coordinator(), "-q", "--out", dir.File("first.json")}, dir);
  EXPECT_EQ(good.exit_code, 0) << good.err;
  const CliResult jobs = RunCli({"jobs", "-c", cluster.coordinator()}, dir);
  EXPECT_EQ(jobs.exit_code, 0) << jobs.err;
  EXPECT_NE(jobs.out.find("unreadable"), std::string::npos) << jobs.out;
  // The mark is stored: it is FAILED in the file itself now.
  cluster.KillCoordinator();
  EXPECT_EQ(SqlText(dir.File("coordinator.db"), "SELECT state FROM jobs WHERE seq = 2"),
            std::to_string(v1::JOB_STATE_FAILED));
}

TEST(DatabaseFile, AnotherProgramsSqliteFileIsRefusedUntouched) {
  TempDir dir;
  const std::string path = dir.File("other.db");
  Sql(path,
      "CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT); "
      "INSERT INTO notes (text) VALUES ('keep me');");
  const std::string bytes = ReadFile(path);
  Process coordinator(
      {kCoordinatorBin, "--listen", "127.0.0.1:0", "--workers", "127.0.0.1:1", "--db", path},
      dir.File("coordinator.log"));
  ASSERT_TRUE(coordinator.Reap(20s));
  EXPECT_TRUE(WIFEXITED(coordinator.exit_status()) && WEXITSTATUS(coordinator.exit_status()) == 2);
  const std::string log = ReadFile(coordinator.log_path());
  EXPECT_NE(log.find("is not a tolgrasp database"), std::string::npos) << log;
  EXPECT_NE(log.find("tables: notes"), std::string::npos) << log;
  EXPECT_EQ(ReadFile(path), bytes) << "the file was changed";
  EXPECT_FALSE(fs::exists(path + "-wal"));
  EXPECT_EQ(SqlText(path, "SELECT name FROM sqlite_master WHERE type = 'table'"), "notes");
  EXPECT_EQ(SqlText(path, "PRAGMA journal_mode"), "delete");
}

TEST(DatabaseFile, ADatabaseOfAnEarlierVersionWithoutTheMarkerIsStillOpened) {
  TempDir dir;
  const std::string path = dir.File("old.db");
  {
    auto store = coordinator::JobStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().message();
  }
  Sql(path, "PRAGMA application_id = 0;");  // as written before the marker existed
  auto reopened = coordinator::JobStore::Open(path);
  ASSERT_TRUE(reopened.ok()) << reopened.status().message();
  reopened.value().reset();
  EXPECT_EQ(SqlText(path, "PRAGMA application_id"),
            std::to_string(coordinator::JobStore::kApplicationId));
}

}  // namespace
}  // namespace tolgrasp::e2e
