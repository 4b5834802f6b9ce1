// Shared by the end-to-end tests: real tolgrasp-worker / tolgrasp-coordinator / tolgrasp
// processes on loopback. Every server binds port 0 and the test parses the address it prints,
// so tests never collide on ports; every process is SIGKILLed and reaped in teardown (and gets
// SIGKILL if the test binary dies: PR_SET_PDEATHSIG); every wait is bounded.
#pragma once

#include <fcntl.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "proto/convert.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace tolgrasp::e2e {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline std::string BinaryPath(const char* relative) {
  return std::string(TOLGRASP_BINARY_DIR) + "/" + relative;
}
inline const std::string kWorkerBin = BinaryPath("worker/tolgrasp-worker");
inline const std::string kCoordinatorBin = BinaryPath("coordinator/tolgrasp-coordinator");
inline const std::string kCliBin = BinaryPath("client/tolgrasp");
inline std::string ExamplePart(const char* name) {
  return std::string(TOLGRASP_SOURCE_DIR) + "/examples/parts/" + name + ".json";
}

// A fresh directory under /tmp, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "tolgrasp-e2e-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string File(const std::string& name) const { return (fs::path(path_) / name).string(); }

 private:
  std::string path_;
};

// grpc.health.v1.Health/Check for `service` by hand (no health proto in the build): returns
// 1 SERVING, 2 NOT_SERVING, -code on an RPC error (NOT_FOUND: service name not registered).
inline int HealthStatus(const std::string& address, const std::string& service) {
  grpc::GenericStub stub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  std::string request;
  if (!service.empty()) {  // HealthCheckRequest{service = 1}
    request.push_back('\x0a');
    request.push_back(static_cast<char>(service.size()));
    request += service;
  }
  grpc::Slice slice(request);
  grpc::ByteBuffer in(&slice, 1), out;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  grpc::Status status;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &in, &out,
                 [&](grpc::Status s) {
                   std::lock_guard lock(mu);
                   status = std::move(s);
                   done = true;
                   cv.notify_all();
                 });
  std::unique_lock lock(mu);
  cv.wait(lock, [&] { return done; });
  if (!status.ok()) return -static_cast<int>(status.error_code());
  std::vector<grpc::Slice> slices;
  std::string bytes;
  if (out.Dump(&slices).ok()) {
    for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  return bytes.size() == 2 && bytes[0] == '\x08' ? bytes[1] : 0;  // {status = 1}; "" = UNKNOWN
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A child process; stdout is a pipe read for the "listening on" line, stderr goes to a log.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log_path) : log_(log_path) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      dup2(fds[1], STDOUT_FILENO);
      const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (log >= 0) dup2(log, STDERR_FILENO);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    stdout_fd_ = fds[0];
  }
  ~Process() {
    Signal(SIGKILL);
    Reap(5s);
    if (stdout_fd_ >= 0) close(stdout_fd_);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // The word after `marker` on stdout (default: a server's "listening on "). Throws on
  // timeout or if the process exits first.
  std::string WaitForAddress(std::chrono::milliseconds timeout = 20s,
                             const std::string& marker = "listening on ") {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const std::size_t at = buffer_.find(marker);
      if (at != std::string::npos) {
        const std::size_t end = buffer_.find_first_of(" \n", at + marker.size());
        if (end != std::string::npos) {
          return buffer_.substr(at + marker.size(), end - at - marker.size());
        }
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        throw std::runtime_error("no address printed; log: " + ReadFile(log_));
      }
      pollfd pfd{stdout_fd_, POLLIN, 0};
      if (poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[256];
      const ssize_t n = read(stdout_fd_, chunk, sizeof(chunk));
      if (n <= 0) throw std::runtime_error("process exited early; log: " + ReadFile(log_));
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  void Signal(int signal) {
    if (pid_ > 0 && !reaped_) kill(pid_, signal);
  }
  // Waits for exit; true if it exited within `timeout`.
  bool Reap(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0 && !reaped_) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        exit_status_ = status;
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
  int exit_status() const { return exit_status_; }
  pid_t pid() const { return pid_; }
  const std::string& log_path() const { return log_; }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  bool reaped_ = false;
  int exit_status_ = 0;
  std::string buffer_;
  std::string log_;
};

struct CliResult {
  int exit_code = -1;  // -1: killed after the timeout
  std::string out, err;
};

// Runs `tolgrasp ARGS...` to completion (bounded by `timeout`).
inline CliResult RunCli(const std::vector<std::string>& args, const TempDir& dir,
                        std::chrono::seconds timeout = 90s) {
  static int counter = 0;
  const std::string tag = std::to_string(++counter);
  const std::string out_path = dir.File("cli-" + tag + ".out");
  const std::string err_path = dir.File("cli-" + tag + ".err");
  std::vector<std::string> argv = {kCliBin};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargs;
  for (const std::string& a : argv) cargs.push_back(const_cast<char*>(a.c_str()));
  cargs.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    execv(cargs[0], cargs.data());
    _exit(127);
  }
  CliResult result;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(5ms);
  }
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  return result;
}

// Runs `tolgrasp plan JOB_ARGS... --quiet --threads 2 --out OUT`: the local reference a
// cluster result must equal bit for bit. Returns the exit code (0 expected).
inline int PlanLocally(const std::vector<std::string>& job_args, const TempDir& dir,
                       const std::string& out, std::chrono::seconds timeout = 90s) {
  std::vector<std::string> plan = {"plan"};
  plan.insert(plan.end(), job_args.begin(), job_args.end());
  plan.insert(plan.end(), {"--quiet", "--threads", "2", "--out", out});
  return RunCli(plan, dir, timeout).exit_code;
}

inline std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

inline v1::InfoResponse WorkerInfo(const std::string& address) {
  auto stub = v1::Worker::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 5s);
  v1::InfoResponse info;
  const grpc::Status status = stub->Info(&context, v1::InfoRequest(), &info);
  if (!status.ok()) throw std::runtime_error("Info on " + address + ": " + status.error_message());
  return info;
}

// A result file with the fields that legitimately differ between executors cleared (wall
// time and the rates derived from it, threads, workers, the collection label), as JSON.
inline std::string CanonicalResult(const std::string& path) {
  const std::string text = ReadFile(path);
  Result<v1::PlanResult> parsed = ParseResultJson(text, path);
  if (!parsed.ok()) throw std::runtime_error(path + ": " + parsed.status().message());
  v1::PlanResult result = parsed.value();
  result.clear_wall_time_seconds();
  result.clear_grasp_evaluations_per_second();
  result.clear_valid_evaluations_per_second();
  result.clear_threads();
  result.clear_workers();
  result.clear_collection();
  return ToJson(result);
}

// Workers and a coordinator; processes are killed when this goes away.
class Cluster {
 public:
  Cluster(const TempDir& dir, int workers, int threads_per_worker,
          std::vector<std::string> coordinator_args = {}, std::string db = "")
      : dir_(dir),
        threads_(threads_per_worker),
        coordinator_args_(std::move(coordinator_args)),
        db_(db.empty() ? dir.File("coordinator.db") : std::move(db)) {
    for (int i = 0; i < workers; ++i) StartWorker();
    StartCoordinator();
  }

  void StartWorker() {
    const std::size_t i = workers_.size();
    workers_.push_back(
        std::make_unique<Process>(std::vector<std::string>{kWorkerBin, "--listen", "127.0.0.1:0",
                                                           "--threads", std::to_string(threads_)},
                                  dir_.File("worker-" + std::to_string(i) + ".log")));
    worker_addresses_.push_back(workers_.back()->WaitForAddress());
  }

  // A new worker process on worker i's old address (after KillWorker(i)).
  void RestartWorker(std::size_t i) {
    workers_.at(i) = std::make_unique<Process>(
        std::vector<std::string>{kWorkerBin, "--listen", worker_addresses_.at(i), "--threads",
                                 std::to_string(threads_)},
        dir_.File("worker-" + std::to_string(i) + "-restarted.log"));
    workers_.at(i)->WaitForAddress();
  }

  // `listen`: "127.0.0.1:0" picks a port; coordinator() is then the address it printed.
  void StartCoordinator(const std::string& listen = "127.0.0.1:0") {
    std::string list;
    for (const std::string& a : worker_addresses_) list += (list.empty() ? "" : ",") + a;
    std::vector<std::string> argv = {
        kCoordinatorBin,     "--listen", listen, "--workers", list, "--db", db_,
        "--health-interval", "0.2"};
    argv.insert(argv.end(), coordinator_args_.begin(), coordinator_args_.end());
    coordinator_ = std::make_unique<Process>(
        argv, dir_.File("coordinator-" + std::to_string(++coordinator_starts_) + ".log"));
    coordinator_address_ = coordinator_->WaitForAddress();
  }

  // A new coordinator process on the old one's address and database (after KillCoordinator).
  void RestartCoordinatorOnItsAddress() { StartCoordinator(coordinator_address_); }

  void KillCoordinator() {
    coordinator_->Signal(SIGKILL);
    coordinator_->Reap(5s);
  }
  void SignalWorker(std::size_t i, int signal) { workers_.at(i)->Signal(signal); }
  // SIGTERM (a graceful drain) and waits for the exit; false if it did not exit in time.
  bool TerminateWorker(std::size_t i, std::chrono::milliseconds timeout = 15s) {
    workers_.at(i)->Signal(SIGTERM);
    return workers_.at(i)->Reap(timeout);
  }
  pid_t coordinator_pid() const { return coordinator_->pid(); }
  void KillWorker(std::size_t i) {
    workers_.at(i)->Signal(SIGKILL);
    workers_.at(i)->Reap(5s);
  }

  std::uint64_t TotalServed(bool skip_dead = true) const {
    std::uint64_t total = 0;
    for (const std::string& a : worker_addresses_) {
      try {
        total += WorkerInfo(a).shards_served();
      } catch (const std::exception&) {
        if (!skip_dead) throw;
      }
    }
    return total;
  }
  std::uint64_t TotalCancelled() const {
    std::uint64_t total = 0;
    for (const std::string& a : worker_addresses_) total += WorkerInfo(a).shards_cancelled();
    return total;
  }

  const std::string& coordinator() const { return coordinator_address_; }
  const std::vector<std::string>& workers() const { return worker_addresses_; }
  std::string coordinator_log() const { return ReadFile(coordinator_->log_path()); }

 private:
  const TempDir& dir_;
  int threads_;
  std::vector<std::string> coordinator_args_;
  std::string db_;
  std::vector<std::unique_ptr<Process>> workers_;
  std::vector<std::string> worker_addresses_;
  std::unique_ptr<Process> coordinator_;
  std::string coordinator_address_;
  int coordinator_starts_ = 0;
};

// Waits until `predicate` holds, polling; false on timeout.
template <typename Predicate>
bool WaitUntil(Predicate predicate, std::chrono::milliseconds timeout,
               std::chrono::milliseconds period = 20ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    std::this_thread::sleep_for(period);
  }
  return predicate();
}

}  // namespace tolgrasp::e2e
