// What an operator sees of a coordinator (docs/operations.md): Prometheus metrics over HTTP,
// JSON logs with one object per line, retention of finished jobs, `tolgrasp delete` and
// ListJobs pages.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <regex>

#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

const std::vector<std::string> kJob = {ExamplePart("t_bracket"), "--perturbations", "200",
                                       "--density", "4"};

// GET http://127.0.0.1:port/path with a plain socket: the body, or "" on failure.
std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return "";
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: localhost\r\n\r\n";
  if (write(fd, request.data(), request.size()) < 0) {
    close(fd);
    return "";
  }
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = read(fd, buffer, sizeof(buffer))) > 0;) {
    response.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  const std::size_t body = response.find("\r\n\r\n");
  return body == std::string::npos ? "" : response.substr(body + 4);
}

// The value of the sample line starting with `name` (labels included), or -1.
double Sample(const std::string& text, const std::string& name) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  }
  return -1;
}

class OperatedCluster : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> extra) {
    worker_ = std::make_unique<Process>(
        std::vector<std::string>{kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"},
        dir_.File("worker.log"));
    worker_address_ = worker_->WaitForAddress();
    std::vector<std::string> argv = {kCoordinatorBin,   "--listen",          "127.0.0.1:0",
                                     "--workers",       worker_address_,     "--db",
                                     dir_.File("c.db"), "--health-interval", "0.2"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    coordinator_ = std::make_unique<Process>(argv, dir_.File("coordinator.log"));
    address_ = coordinator_->WaitForAddress();
    stub_ =
        v1::Coordinator::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }
  std::string Submit(bool wait) {
    std::vector<std::string> args = {"submit"};
    args.insert(args.end(), kJob.begin(), kJob.end());
    args.insert(args.end(), {"-c", address_});
    const CliResult r = RunCli(args, dir_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string id = Trim(r.out);
    if (wait) {
      const CliResult w = RunCli({"watch", id, "-c", address_, "-q"}, dir_);
      EXPECT_EQ(w.exit_code, 0) << w.err;
    }
    return id;
  }
  std::string Log() const { return ReadFile(dir_.File("coordinator.log")); }

  TempDir dir_;
  std::unique_ptr<Process> worker_, coordinator_;
  std::string worker_address_, address_;
  std::unique_ptr<v1::Coordinator::Stub> stub_;
};

TEST_F(OperatedCluster, MetricsAreScrapedOverHttp) {
  Start({"--metrics-listen", "127.0.0.1:0", "--shard-size", "20"});
  const std::string printed = coordinator_->WaitForAddress(20s, "metrics on ");
  const int port = std::stoi(printed.substr(printed.rfind(':') + 1));
  ASSERT_GT(port, 0);
  Submit(true);
  const std::string text = HttpGet(port, "/metrics");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(Sample(text, "tolgrasp_jobs{state=\"done\"}"), 1) << text;
  EXPECT_EQ(Sample(text, "tolgrasp_jobs{state=\"running\"}"), 0) << text;
  // 200 perturbations in shards of 20, every one evaluated once (no failures).
  EXPECT_GE(Sample(text, "tolgrasp_shards_completed_total"), 10) << text;
  EXPECT_GE(Sample(text, "tolgrasp_shards_dispatched_total"),
            Sample(text, "tolgrasp_shards_completed_total"));
  EXPECT_EQ(Sample(text, "tolgrasp_shards_retried_total"), 0) << text;
  EXPECT_GE(Sample(text, "tolgrasp_shard_seconds_count"), 10) << text;
  EXPECT_GT(Sample(text, "tolgrasp_grasp_evaluations_total"), 0) << text;
  // The job, its shards (written in groups: at least one transaction), its end and result.
  EXPECT_GE(Sample(text, "tolgrasp_db_write_seconds_count"), 3) << text;
  EXPECT_EQ(Sample(text, "tolgrasp_db_write_errors_total"), 0) << text;
  EXPECT_EQ(Sample(text, "tolgrasp_worker_healthy{worker=\"" + worker_address_ + "\"}"), 1) << text;
  EXPECT_EQ(Sample(text, "tolgrasp_worker_in_flight{worker=\"" + worker_address_ + "\"}"), 0)
      << text;
}

TEST_F(OperatedCluster, JsonLogsAreOneObjectPerLineWithTheJobId) {
  Start({"--log-format", "json"});
  const std::string job = Submit(true);
  std::istringstream lines(Log());
  int with_job = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.rfind("tolgrasp-coordinator:", 0) == 0) continue;  // start-up
    EXPECT_EQ(line.front(), '{') << line;
    EXPECT_EQ(line.back(), '}') << line;
    with_job += line.find("\"job\":\"" + job + "\"") != std::string::npos;
  }
  EXPECT_GE(with_job, 2) << Log();  // accepted, done
}

TEST_F(OperatedCluster, FinishedJobsAreDeletedAfterTheRetentionTime) {
  Start({"--retain", "1s"});
  const std::string job = Submit(true);
  EXPECT_TRUE(WaitUntil(
      [&] {
        return RunCli({"jobs", "-c", address_}, dir_).out.find(job) == std::string::npos;
      },
      10s, 200ms))
      << Log();
  EXPECT_NE(Log().find("retention: deleted finished jobs"), std::string::npos) << Log();
  EXPECT_EQ(RunCli({"result", job, "-c", address_}, dir_).exit_code, 2);  // NOT_FOUND
}

TEST_F(OperatedCluster, DeleteAndPagedListJobs) {
  Start({"--retain", "0", "--max-running-jobs", "1"});
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(Submit(i == 4));
  // Paged by two: 2 + 2 + 1, in submission order, every job once.
  std::vector<std::string> listed;
  v1::ListJobsRequest request;
  request.set_page_size(2);
  int pages = 0;
  for (;;) {
    grpc::ClientContext context;
    v1::ListJobsResponse page;
    ASSERT_TRUE(stub_->ListJobs(&context, request, &page).ok());
    ++pages;
    for (const v1::JobSummary& j : page.jobs()) listed.push_back(j.job_id());
    if (page.next_page_token().empty()) break;
    request.set_page_token(page.next_page_token());
  }
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(listed, ids);
  request.set_page_token("x'; DROP TABLE jobs; --");
  grpc::ClientContext bad;
  v1::ListJobsResponse ignored;
  EXPECT_EQ(stub_->ListJobs(&bad, request, &ignored).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  const CliResult deleted = RunCli({"delete", ids[4], "-c", address_}, dir_);
  EXPECT_EQ(deleted.exit_code, 0) << deleted.err;
  EXPECT_NE(deleted.out.find("deleted (was DONE)"), std::string::npos) << deleted.out;
  EXPECT_EQ(RunCli({"jobs", "-c", address_}, dir_).out.find(ids[4]), std::string::npos);
  EXPECT_EQ(RunCli({"delete", ids[4], "-c", address_}, dir_).exit_code, 2);  // gone
}

}  // namespace
}  // namespace tolgrasp::e2e
