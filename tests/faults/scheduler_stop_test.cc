// Scheduler::Stop when its one write fails (a full disk at shutdown): the shards reduced since
// the last group commit are dropped, not turned into a FAILED job -- the jobs stay RUNNING so a
// restart resumes them (and evaluates those shards again). A real worker process, the real gRPC
// transport, a real SQLite store on a small tmpfs (needs root to mount, skipped otherwise); the
// scheduler runs without its ticker, so nothing is written before Stop but by Stop.
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "coordinator/job_store.h"
#include "coordinator/scheduler.h"
#include "coordinator/shard_transport.h"
#include "coordinator/worker_pool.h"
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

using coordinator::JobStore;
using coordinator::Scheduler;
using coordinator::StoredJob;

TEST(SchedulerStop, AWriteThatFailsAtShutdownLeavesTheJobRunning) {
  if (geteuid() != 0) GTEST_SKIP() << "not root: cannot mount a tmpfs";
  TempDir dir;
  const std::string disk = dir.File("tmpfs");
  fs::create_directories(disk);
  if (mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=4m") != 0) {
    GTEST_SKIP() << "mount -t tmpfs failed: " << std::strerror(errno);
  }
  struct Unmount {
    std::string path;
    ~Unmount() { umount2(path.c_str(), MNT_DETACH); }
  } unmount{disk};

  Process worker({kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"},
                 dir.File("worker.log"));
  const std::string address = worker.WaitForAddress();
  coordinator::WorkerPoolOptions pool_options;
  pool_options.targets = {address};
  pool_options.health_interval = std::chrono::milliseconds(100);
  pool_options.slots_override = 1;
  coordinator::WorkerPool pool(pool_options, nullptr);
  pool.Start();
  ASSERT_TRUE(WaitUntil([&] { return pool.FreeSlots() > 0; }, 20s));

  Result<std::unique_ptr<JobStore>> store = JobStore::Open(disk + "/c.db");
  ASSERT_TRUE(store.ok()) << store.status().message();
  coordinator::GrpcShardTransport transport;
  coordinator::SchedulerOptions options;
  options.max_shards_per_call = 1;  // one shard per call: the unit is far from done at Stop
  auto scheduler = std::make_unique<Scheduler>(pool, *store.value(), options, transport,
                                               coordinator::RealClock());

  Result<std::string> text = ReadTextFile(ExamplePart("l_bracket"));
  ASSERT_TRUE(text.ok());
  StoredJob job;
  *job.request.mutable_job()->mutable_part() = ParsePartJson(text.value(), "l_bracket").value();
  job.request.mutable_job()->add_perturbations_per_round(4000);
  job.request.mutable_job()->mutable_candidates()->set_density(4);
  job.request.set_shard_size(10);  // 400 shards: the unit cannot complete before Stop
  Result<ResolvedJob> resolved = ResolveJob(job.request.job());
  ASSERT_TRUE(resolved.ok()) << resolved.status().message();
  ASSERT_TRUE(store.value()->InsertNewJob(&job).ok());
  Scheduler::Reservation slot = scheduler->Reserve(10);
  ASSERT_TRUE(slot);
  scheduler->Add(job, std::make_shared<const ResolvedJob>(std::move(resolved).value()),
                 std::move(slot));
  scheduler->Kick();
  ASSERT_TRUE(WaitUntil([&] { return scheduler->Progress(job.id)->shards_done() >= 3; }, 60s));
  ASSERT_LT(scheduler->Progress(job.id)->shards_done(), 400u);

  {  // The disk fills up.
    std::ofstream filler(disk + "/filler", std::ios::binary);
    const std::string block(64 * 1024, 'x');
    while (filler.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
  }
  scheduler->Stop();
  const std::optional<v1::ProgressEvent> progress = scheduler->Progress(job.id);
  ASSERT_TRUE(progress.has_value());
  EXPECT_EQ(progress->state(), v1::JOB_STATE_RUNNING);
  scheduler.reset();
  pool.Stop();
  store.value().reset();
  fs::remove(disk + "/filler");
  // What the store holds is what a restart resumes: the job RUNNING.
  Result<std::unique_ptr<JobStore>> reopened = JobStore::Open(disk + "/c.db");
  ASSERT_TRUE(reopened.ok()) << reopened.status().message();
  Result<std::optional<StoredJob>> stored = reopened.value()->LoadJob(job.id);
  ASSERT_TRUE(stored.ok() && stored.value().has_value());
  EXPECT_EQ(stored.value()->state, v1::JOB_STATE_RUNNING);
}

}  // namespace
}  // namespace tolgrasp::e2e
