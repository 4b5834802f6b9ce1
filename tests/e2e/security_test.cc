// Security promises of docs/operations.md "Security", each with real processes on loopback:
// TLS (plaintext refused by a TLS coordinator, workers outside the cluster CA never used),
// listeners off loopback need TLS or --insecure, bearer tokens (UNAUTHENTICATED without one,
// PERMISSION_DENIED for another owner's job, admins see all), random job ids, client-supplied
// names escaped in logs and terminal tables, and a worker that returns impossible counts is a
// failed attempt (quarantined) while the job's result stays identical to the local plan.
#include <grpcpp/ext/health_check_service_server_builder_option.h>
#include <openssl/evp.h>

#include <regex>

#include "proto/job_digest.h"
#include "tests/e2e/cluster_harness.h"

namespace tolgrasp::e2e {
namespace {

const std::vector<std::string> kJob = {ExamplePart("t_bracket"), "--perturbations", "300",
                                       "--density", "4"};

std::string Sha256Hex(const std::string& text) {
  unsigned char digest[32];
  unsigned int size = 0;
  EVP_Digest(text.data(), text.size(), digest, &size, EVP_sha256(), nullptr);
  std::string hex;
  char byte[3];
  for (unsigned i = 0; i < size; ++i) {
    std::snprintf(byte, sizeof(byte), "%02x", digest[i]);
    hex += byte;
  }
  return hex;
}

void WriteFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// scripts/dev-certs into dir/name; returns the directory.
std::string MakeCerts(const TempDir& dir, const std::string& name) {
  const std::string out = dir.File(name);
  const std::string command = std::string(TOLGRASP_SOURCE_DIR) + "/scripts/dev-certs " + out +
                              " > " + dir.File(name + ".log") + " 2>&1";
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error("dev-certs failed: " + ReadFile(dir.File(name + ".log")));
  }
  return out;
}

std::vector<std::string> TlsFlags(const std::string& certs) {
  return {"--tls-cert",        certs + "/node.pem", "--tls-key",
          certs + "/node.key", "--tls-ca",          certs + "/ca.pem"};
}

std::unique_ptr<Process> StartWorker(const TempDir& dir, const std::string& name,
                                     std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {kWorkerBin, "--listen", "127.0.0.1:0", "--threads", "1"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File(name + ".log"));
}

std::unique_ptr<Process> StartCoordinator(const TempDir& dir, const std::string& workers,
                                          std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {kCoordinatorBin,
                                   "--listen",
                                   "127.0.0.1:0",
                                   "--workers",
                                   workers,
                                   "--db",
                                   dir.File("coordinator.db"),
                                   "--health-interval",
                                   "0.2"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, dir.File("coordinator.log"));
}

v1::InfoResponse TlsWorkerInfo(const std::string& address, const std::string& certs) {
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = ReadFile(certs + "/ca.pem");
  ssl.pem_cert_chain = ReadFile(certs + "/node.pem");
  ssl.pem_private_key = ReadFile(certs + "/node.key");
  auto stub = v1::Worker::NewStub(grpc::CreateChannel(address, grpc::SslCredentials(ssl)));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::InfoResponse info;
  const grpc::Status status = stub->Info(&context, v1::InfoRequest(), &info);
  if (!status.ok()) throw std::runtime_error("Info on " + address + ": " + status.error_message());
  return info;
}

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Mutual TLS: of three workers, only the one with a certificate of the cluster CA is used; a
// worker of another CA and a plaintext worker serve nothing. The result equals the local plan.
TEST(Security, AWorkerWithoutTheClusterCertificateIsNeverUsed) {
  TempDir dir;
  const std::string cluster = MakeCerts(dir, "cluster"), rogue = MakeCerts(dir, "rogue");
  ASSERT_EQ(PlanLocally(kJob, dir, dir.File("local.json")), 0);
  auto good = StartWorker(dir, "good", TlsFlags(cluster));
  auto other_ca = StartWorker(dir, "other-ca", TlsFlags(rogue));
  auto plaintext = StartWorker(dir, "plaintext");
  const std::string good_addr = good->WaitForAddress(), rogue_addr = other_ca->WaitForAddress(),
                    plain_addr = plaintext->WaitForAddress();
  auto coordinator = StartCoordinator(dir, rogue_addr + "," + plain_addr + "," + good_addr,
                                      With({"--shard-size", "30"}, TlsFlags(cluster)));
  const std::string address = coordinator->WaitForAddress();

  const std::vector<std::string> client = {"-c", address, "--tls-ca", cluster + "/ca.pem"};
  const CliResult run = RunCli(
      With(With(With({"submit"}, kJob), client), {"--wait", "-q", "--out", dir.File("r.json")}),
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.err << ReadFile(dir.File("coordinator.log"));
  EXPECT_EQ(CanonicalResult(dir.File("r.json")), CanonicalResult(dir.File("local.json")));

  EXPECT_GE(TlsWorkerInfo(good_addr, cluster).shards_served(), 10u);
  EXPECT_EQ(TlsWorkerInfo(rogue_addr, rogue).shards_served(), 0u);
  EXPECT_EQ(WorkerInfo(plain_addr).shards_served(), 0u);
  const CliResult workers = RunCli(With({"workers"}, client), dir);
  ASSERT_EQ(workers.exit_code, 0) << workers.err;
  EXPECT_NE(workers.out.find(rogue_addr + " "), std::string::npos);
  EXPECT_EQ(std::count(workers.out.begin(), workers.out.end(), '\n'), 4) << workers.out;
  EXPECT_NE(workers.out.find("DOWN"), std::string::npos) << workers.out;

  // A client of the coordinator that is not the coordinator (no certificate) is refused by a
  // worker: only holders of a cluster certificate may call EvaluateShard.
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = ReadFile(cluster + "/ca.pem");
  auto stub = v1::Worker::NewStub(grpc::CreateChannel(good_addr, grpc::SslCredentials(ssl)));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::InfoResponse info;
  EXPECT_FALSE(stub->Info(&context, v1::InfoRequest(), &info).ok());
}

// A plaintext client of a TLS coordinator fails with exit 1 and says to pass --tls-ca; a TLS
// client trusting another CA fails too.
TEST(Security, APlaintextClientOfATlsCoordinatorFailsClearly) {
  TempDir dir;
  const std::string cluster = MakeCerts(dir, "cluster"), rogue = MakeCerts(dir, "rogue");
  auto worker = StartWorker(dir, "worker", TlsFlags(cluster));
  auto coordinator = StartCoordinator(dir, worker->WaitForAddress(), TlsFlags(cluster));
  const std::string address = coordinator->WaitForAddress();

  const CliResult plain = RunCli({"jobs", "-c", address, "--timeout", "5"}, dir);
  EXPECT_EQ(plain.exit_code, 1) << plain.out;
  EXPECT_NE(plain.err.find("cannot reach the coordinator at " + address), std::string::npos)
      << plain.err;
  EXPECT_NE(plain.err.find("pass --tls-ca"), std::string::npos) << plain.err;

  const CliResult wrong_ca =
      RunCli({"jobs", "-c", address, "--timeout", "5", "--tls-ca", rogue + "/ca.pem"}, dir);
  EXPECT_EQ(wrong_ca.exit_code, 1);
  EXPECT_NE(wrong_ca.err.find("did --tls-ca sign its certificate"), std::string::npos)
      << wrong_ca.err;

  const CliResult good = RunCli({"jobs", "-c", address, "--tls-ca", cluster + "/ca.pem"}, dir);
  EXPECT_EQ(good.exit_code, 0) << good.err;
}

// Off loopback a server needs TLS or an explicit --insecure (and then warns).
TEST(Security, ANonLoopbackListenerNeedsTlsOrInsecure) {
  TempDir dir;
  for (const std::string& bin : {kWorkerBin, kCoordinatorBin}) {
    std::vector<std::string> argv = {bin, "--listen", "0.0.0.0:0"};
    if (bin == kCoordinatorBin) {
      argv = With(argv, {"--workers", "127.0.0.1:1", "--db", dir.File("c.db")});
    }
    {
      Process refused(argv, dir.File("refused.log"));
      EXPECT_THROW(refused.WaitForAddress(10s), std::runtime_error);
      ASSERT_TRUE(refused.Reap(10s));
      EXPECT_EQ(WEXITSTATUS(refused.exit_status()), 2);
      EXPECT_NE(ReadFile(dir.File("refused.log")).find("TLS is required"), std::string::npos)
          << ReadFile(dir.File("refused.log"));
    }
    Process insecure(With(argv, {"--insecure"}), dir.File("insecure.log"));
    EXPECT_NO_THROW(insecure.WaitForAddress());
    EXPECT_NE(ReadFile(dir.File("insecure.log")).find("WARNING: serving plaintext"),
              std::string::npos);
    std::filesystem::remove(dir.File("refused.log"));
    std::filesystem::remove(dir.File("insecure.log"));
  }
}

class TokenCluster : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteFile(dir_.File("tokens"),
              "# name sha256 [admin]\n"
              "alice " +
                  Sha256Hex("alice-secret") +
                  "\n"
                  "bob " +
                  Sha256Hex("bob-secret") +
                  "\n"
                  "root " +
                  Sha256Hex("root-secret") + " admin\n");
    for (const char* who : {"alice", "bob", "root"}) {
      WriteFile(dir_.File(std::string(who) + ".token"), std::string(who) + "-secret\n");
    }
    WriteFile(dir_.File("forged.token"), "guess\n");
    worker_ = StartWorker(dir_, "worker");
    coordinator_ =
        StartCoordinator(dir_, worker_->WaitForAddress(), {"--tokens", dir_.File("tokens")});
    address_ = coordinator_->WaitForAddress();
  }
  CliResult As(const std::string& who, std::vector<std::string> args) {
    args = With(args, {"-c", address_});
    if (!who.empty()) args = With(args, {"--token-file", dir_.File(who + ".token")});
    return RunCli(args, dir_);
  }

  TempDir dir_;
  std::unique_ptr<Process> worker_, coordinator_;
  std::string address_;
};

TEST_F(TokenCluster, NoOrAForgedTokenIsUnauthenticated) {
  for (const std::string& who : {std::string(), std::string("forged")}) {
    const CliResult jobs = As(who, {"jobs"});
    EXPECT_EQ(jobs.exit_code, 1);
    EXPECT_NE(jobs.err.find("refused the credentials"), std::string::npos) << jobs.err;
    const CliResult submit = As(who, With({"submit"}, kJob));
    EXPECT_EQ(submit.exit_code, 1);
    EXPECT_NE(submit.err.find(who.empty() ? "no bearer token" : "not valid"), std::string::npos)
        << submit.err;
  }
}

// Each job is its submitter's: another client gets PERMISSION_DENIED for result, watch, cancel
// and delete and does not see it in `jobs`; an admin sees and may cancel it.
TEST_F(TokenCluster, AnotherOwnersJobIsPermissionDenied) {
  const CliResult submitted = As("alice", With({"submit"}, kJob));
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = Trim(submitted.out);
  EXPECT_TRUE(std::regex_match(job, std::regex("job-[0-9a-f]{32}"))) << job;

  for (const std::vector<std::string>& command : std::vector<std::vector<std::string>>{
           {"result", job}, {"watch", job, "-q"}, {"cancel", job}, {"delete", job}}) {
    const CliResult denied = As("bob", command);
    EXPECT_EQ(denied.exit_code, 1) << command[0];
    EXPECT_NE(denied.err.find("permission denied"), std::string::npos)
        << command[0] << ": " << denied.err;
  }
  EXPECT_EQ(As("bob", {"jobs"}).out.find(job), std::string::npos);
  const CliResult alice_jobs = As("alice", {"jobs"});
  EXPECT_NE(alice_jobs.out.find(job), std::string::npos) << alice_jobs.out;
  EXPECT_NE(alice_jobs.out.find("alice"), std::string::npos) << alice_jobs.out;
  EXPECT_NE(As("root", {"jobs"}).out.find(job), std::string::npos);

  const CliResult watched = As("alice", {"watch", job, "-q"});
  EXPECT_EQ(watched.exit_code, 0) << watched.err;
  // Deleting is the owner's (or an admin's); afterwards the job is gone for everyone.
  const CliResult deleted = As("root", {"delete", job});
  EXPECT_EQ(deleted.exit_code, 0) << deleted.err;
  EXPECT_EQ(As("root", {"jobs"}).out.find(job), std::string::npos);
  EXPECT_EQ(As("alice", {"result", job}).exit_code, 2);  // NOT_FOUND: usage error
}

// Part and client names reach the log as one escaped line per event, and `tolgrasp jobs` as
// text without control characters; random ids differ between jobs.
TEST_F(TokenCluster, NamesAreEscapedInLogsAndTables) {
  std::string part = ReadFile(ExamplePart("t_bracket"));
  const std::size_t name = part.find("\"name\": \"t_bracket\"");
  ASSERT_NE(name, std::string::npos);
  part.replace(name, std::string("\"name\": \"t_bracket\"").size(),
               "\"name\": \"evil\\ncoordinator: FAILED job=forged \\u001b[31mred\"");
  WriteFile(dir_.File("evil.json"), part);
  const CliResult a = As("alice", {"submit", dir_.File("evil.json"), "--perturbations", "50",
                                   "--density", "4", "--client", "x\x1b[2Jy"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const CliResult b =
      As("alice", {"submit", dir_.File("evil.json"), "--perturbations", "50", "--density", "4"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(Trim(a.out), Trim(b.out));

  ASSERT_TRUE(WaitUntil(
      [&] {
        return As("alice", {"watch", Trim(a.out), "-q"}).exit_code == 0;
      },
      60s, 200ms));
  const std::string log = ReadFile(dir_.File("coordinator.log"));
  EXPECT_EQ(log.find("\ncoordinator: FAILED job=forged"), std::string::npos) << log;
  EXPECT_EQ(log.find('\x1b'), std::string::npos) << log;
  EXPECT_NE(log.find("part=\"evil\\ncoordinator: FAILED job=forged \\x1b[31mred\""),
            std::string::npos)
      << log;
  const CliResult jobs = As("alice", {"jobs"});
  EXPECT_EQ(jobs.out.find('\x1b'), std::string::npos) << jobs.out;
  EXPECT_NE(jobs.out.find("x?[2Jy"), std::string::npos) << jobs.out;
  EXPECT_EQ(std::count(jobs.out.begin(), jobs.out.end(), '\n'), 3) << jobs.out;  // header + 2
}

// A hostile worker: a real gRPC server in this test binary that answers every shard with more
// successes than perturbations evaluated.
class ImpossibleCountsWorker final : public v1::Worker::Service {
 public:
  grpc::Status EvaluateShard(grpc::ServerContext*, const v1::ShardRequest* request,
                             v1::ShardResponse* response) override {
    const std::uint64_t n = request->range().end() - request->range().begin();
    // As many counts as candidates were sent (so only the counts themselves are wrong).
    std::size_t active = static_cast<std::size_t>(request->active_size());
    if (active == 0) {
      // Keeps no cache: a shard that only names its job is answered as an empty cache answers.
      if (!request->has_job()) {
        return {grpc::StatusCode::FAILED_PRECONDITION,
                "job unknown: " + DigestHex(request->job_hash())};
      }
      Result<ResolvedJob> job = ResolveJob(request->job(), JobLimits{});
      if (!job.ok()) return {grpc::StatusCode::INVALID_ARGUMENT, job.status().message()};
      active = job.value().model.candidates.size();
    }
    ++served;  // answers with counts (not "job unknown")
    for (std::size_t i = 0; i < active; ++i) response->add_successes(n + 1);  // > evaluated
    response->set_evaluated(n);
    response->set_worker("impossible");
    return grpc::Status::OK;
  }
  grpc::Status Info(grpc::ServerContext*, const v1::InfoRequest*,
                    v1::InfoResponse* response) override {
    response->set_version("hostile");
    response->set_threads(4);
    response->set_cores(4);
    return grpc::Status::OK;
  }
  std::atomic<int> served{0};
};

TEST(Security, AWorkerReturningImpossibleCountsFailsItsAttemptAndTheResultStaysCorrect) {
  TempDir dir;
  ASSERT_EQ(PlanLocally(kJob, dir, dir.File("local.json")), 0);
  ImpossibleCountsWorker hostile;
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&hostile);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(port, 0);
  const std::string hostile_addr = "127.0.0.1:" + std::to_string(port);

  auto honest = StartWorker(dir, "honest");
  // The hostile worker comes first and has more slots: it is offered shards first.
  auto coordinator =
      StartCoordinator(dir, hostile_addr + "," + honest->WaitForAddress(), {"--shard-size", "30"});
  const std::string address = coordinator->WaitForAddress();
  const CliResult run = RunCli(
      With(With({"submit"}, kJob), {"-c", address, "--wait", "-q", "--out", dir.File("r.json")}),
      dir);
  const std::string log = ReadFile(dir.File("coordinator.log"));
  ASSERT_EQ(run.exit_code, 0) << run.err << log;
  EXPECT_EQ(CanonicalResult(dir.File("r.json")), CanonicalResult(dir.File("local.json")));
  EXPECT_GE(hostile.served.load(), 1);
  EXPECT_LE(hostile.served.load(), 4);  // quarantined after its first answer (4 slots)
  EXPECT_NE(log.find("implausible counts"), std::string::npos) << log;
  EXPECT_NE(log.find("worker quarantined"), std::string::npos) << log;
  server->Shutdown();
}

}  // namespace
}  // namespace tolgrasp::e2e
