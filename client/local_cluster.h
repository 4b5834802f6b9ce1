// A coordinator and N workers on loopback as child processes, for `tolgrasp cluster`,
// `tolgrasp bench scale --local` and trying things out. Every child binds port 0 (or the
// requested coordinator port) and prints "... listening on HOST:PORT"; the parent reads that
// line, so no port is ever guessed. Children get SIGTERM if the parent dies (PR_SET_PDEATHSIG)
// and are always stopped (SIGTERM, then SIGKILL after a grace period) by Stop()/the destructor.
//
// The binaries are found, in order: $TOLGRASP_WORKER_BIN / $TOLGRASP_COORDINATOR_BIN; next to
// this executable (an installed tree); ../worker/ and ../coordinator/ relative to it (the
// build tree: build/client/tolgrasp); then $PATH.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace tolgrasp::cli {

// A child process whose stdout is a pipe to us; stderr goes to `stderr_path` ("" = inherited).
class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Throws RuntimeFailure if it cannot be started.
  static ChildProcess Spawn(const std::vector<std::string>& argv, const std::string& stderr_path);
  // Reads stdout until a line containing `marker`; returns the word after it. Throws
  // RuntimeFailure on timeout or if the child exits first.
  std::string WaitForWord(const std::string& marker, std::chrono::milliseconds timeout);
  // SIGTERM, wait up to `grace`, then SIGKILL. Idempotent.
  void Stop(std::chrono::milliseconds grace);
  // True if the process has exited (reaps it).
  bool Exited();
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  bool reaped_ = false;
  std::string buffer_;
};

// Absolute path of a sibling binary (see the file comment); throws RuntimeFailure listing the
// places looked at.
std::string FindSiblingBinary(const std::string& name, const std::string& build_subdir,
                              const char* env_override);

struct LocalClusterOptions {
  int workers = 2;
  int threads_per_worker = 1;
  int coordinator_port = 0;                   // 0: any free port
  std::string db_path;                        // "": a temporary file, removed by Stop()
  std::vector<std::string> coordinator_args;  // extra flags
  std::string log_dir;                        // "": children's stderr inherited
  bool silent = false;                        // children's stderr to /dev/null (wins over log_dir)
  // "": plaintext. Otherwise a directory made by scripts/dev-certs: every child runs with
  // --tls-cert DIR/node.pem --tls-key DIR/node.key --tls-ca DIR/ca.pem (mutual TLS).
  std::string tls_dir;
};

class LocalCluster {
 public:
  explicit LocalCluster(LocalClusterOptions options) : options_(std::move(options)) {}
  ~LocalCluster() { Stop(); }
  LocalCluster(const LocalCluster&) = delete;
  LocalCluster& operator=(const LocalCluster&) = delete;

  // Starts the workers, then the coordinator pointed at them. Throws RuntimeFailure.
  void Start();
  void Stop();

  const std::string& coordinator_address() const { return coordinator_address_; }
  const std::vector<std::string>& worker_addresses() const { return worker_addresses_; }
  // The child that exited, if any ("" if all run).
  std::string DeadChild();

 private:
  LocalClusterOptions options_;
  std::vector<ChildProcess> workers_;
  std::vector<ChildProcess> coordinator_;  // zero or one
  std::vector<std::string> worker_addresses_;
  std::string coordinator_address_;
  std::string temp_db_;
};

}  // namespace tolgrasp::cli
