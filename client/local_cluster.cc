#include "client/local_cluster.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "client/commands.h"

namespace tolgrasp::cli {
namespace {

// Time a child gets to bind and print its address: generous for a loaded 2-core machine.
constexpr std::chrono::seconds kStartTimeout{20};
constexpr std::chrono::milliseconds kStopGrace{3000};

std::string Join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const std::string& item : items) {
    if (!out.empty()) out += separator;
    out += item;
  }
  return out;
}

}  // namespace

ChildProcess::~ChildProcess() { Stop(kStopGrace); }

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_),
      stdout_fd_(other.stdout_fd_),
      reaped_(other.reaped_),
      buffer_(std::move(other.buffer_)) {
  other.pid_ = -1;
  other.stdout_fd_ = -1;
}

ChildProcess ChildProcess::Spawn(const std::vector<std::string>& argv,
                                 const std::string& stderr_path) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    throw RuntimeFailure(std::string("pipe: ") + std::strerror(errno));
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw RuntimeFailure(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(pipe_fds[1], STDOUT_FILENO);
    if (!stderr_path.empty()) {
      const int fd = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) dup2(fd, STDERR_FILENO);
    }
    execv(args[0], args.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  ChildProcess child;
  child.pid_ = pid;
  child.stdout_fd_ = pipe_fds[0];
  return child;
}

std::string ChildProcess::WaitForWord(const std::string& marker,
                                      std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const std::size_t at = buffer_.find(marker);
    if (at != std::string::npos) {
      const std::size_t begin = at + marker.size();
      const std::size_t end = buffer_.find_first_of(" \n", begin);
      if (end != std::string::npos) return buffer_.substr(begin, end - begin);
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      throw RuntimeFailure("child " + std::to_string(pid_) + " did not print '" + marker +
                           "' within " + std::to_string(timeout.count() / 1000) + " s");
    }
    pollfd pfd{stdout_fd_, POLLIN, 0};
    if (poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[512];
    const ssize_t n = read(stdout_fd_, chunk, sizeof(chunk));
    if (n <= 0) {
      throw RuntimeFailure("child " + std::to_string(pid_) +
                           " exited before it was ready (see its messages above)");
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

bool ChildProcess::Exited() {
  if (pid_ <= 0 || reaped_) return true;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) reaped_ = true;
  return reaped_;
}

void ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (pid_ > 0 && !reaped_) {
    kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (!Exited() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!Exited()) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
      reaped_ = true;
    }
  }
  if (stdout_fd_ >= 0) close(stdout_fd_);
  stdout_fd_ = -1;
}

std::string FindSiblingBinary(const std::string& name, const std::string& build_subdir,
                              const char* env_override) {
  namespace fs = std::filesystem;
  std::vector<std::string> looked;
  const auto usable = [&](const fs::path& p) {
    looked.push_back(p.string());
    std::error_code ec;
    return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
  };
  if (const char* env = std::getenv(env_override); env != nullptr && *env != '\0') {
    if (usable(env)) return env;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = self.parent_path();
    if (usable(dir / name)) return (dir / name).string();
    if (usable(dir / ".." / build_subdir / name)) {
      return fs::weakly_canonical(dir / ".." / build_subdir / name).string();
    }
  }
  if (const char* path = std::getenv("PATH")) {
    std::string list = path;
    std::size_t start = 0;
    while (start <= list.size()) {
      std::size_t colon = list.find(':', start);
      if (colon == std::string::npos) colon = list.size();
      const fs::path candidate = fs::path(list.substr(start, colon - start)) / name;
      if (colon > start && usable(candidate)) return candidate.string();
      start = colon + 1;
    }
  }
  throw RuntimeFailure("cannot find " + name + " (set $" + env_override + "); looked at " +
                       Join(looked, ", "));
}

void LocalCluster::Start() {
  const std::string worker_bin =
      FindSiblingBinary("tolgrasp-worker", "worker", "TOLGRASP_WORKER_BIN");
  const std::string coordinator_bin =
      FindSiblingBinary("tolgrasp-coordinator", "coordinator", "TOLGRASP_COORDINATOR_BIN");
  const auto log = [&](const std::string& name) {
    if (options_.silent) return std::string("/dev/null");
    return options_.log_dir.empty() ? std::string() : options_.log_dir + "/" + name + ".log";
  };
  std::vector<std::string> tls;
  if (!options_.tls_dir.empty()) {
    for (const char* file : {"node.pem", "node.key", "ca.pem"}) {
      const std::string path = options_.tls_dir + "/" + file;
      if (!std::filesystem::exists(path)) {
        throw RuntimeFailure("--tls: no " + path + " (make it with scripts/dev-certs " +
                             options_.tls_dir + ")");
      }
    }
    tls = {"--tls-cert", options_.tls_dir + "/node.pem", "--tls-key",
           options_.tls_dir + "/node.key", "--tls-ca", options_.tls_dir + "/ca.pem"};
  }
  for (int i = 0; i < options_.workers; ++i) {
    std::vector<std::string> argv = {worker_bin, "--listen", "127.0.0.1:0", "--threads",
                                     std::to_string(options_.threads_per_worker)};
    argv.insert(argv.end(), tls.begin(), tls.end());
    workers_.push_back(ChildProcess::Spawn(argv, log("worker-" + std::to_string(i))));
  }
  for (ChildProcess& worker : workers_) {
    worker_addresses_.push_back(worker.WaitForWord("listening on ", kStartTimeout));
  }
  std::string db = options_.db_path;
  if (db.empty()) {
    temp_db_ =
        (std::filesystem::temp_directory_path() /
         ("tolgrasp-cluster-" + std::to_string(getpid()) + "-" +
          std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + ".db"))
            .string();
    db = temp_db_;
  }
  std::vector<std::string> argv = {coordinator_bin,
                                   "--listen",
                                   "127.0.0.1:" + std::to_string(options_.coordinator_port),
                                   "--workers",
                                   Join(worker_addresses_, ","),
                                   "--db",
                                   db};
  argv.insert(argv.end(), tls.begin(), tls.end());
  argv.insert(argv.end(), options_.coordinator_args.begin(), options_.coordinator_args.end());
  coordinator_.push_back(ChildProcess::Spawn(argv, log("coordinator")));
  coordinator_address_ = coordinator_.front().WaitForWord("listening on ", kStartTimeout);
}

std::string LocalCluster::DeadChild() {
  for (ChildProcess& c : coordinator_) {
    if (c.Exited()) return "coordinator (pid " + std::to_string(c.pid()) + ")";
  }
  for (std::size_t i = 0; i < workers_.size(); ++i) {
    if (workers_[i].Exited()) {
      return "worker " + worker_addresses_.at(i) + " (pid " + std::to_string(workers_[i].pid()) +
             ")";
    }
  }
  return "";
}

void LocalCluster::Stop() {
  for (ChildProcess& c : coordinator_) c.Stop(kStopGrace);
  coordinator_.clear();
  for (ChildProcess& w : workers_) w.Stop(kStopGrace);
  workers_.clear();
  if (!temp_db_.empty()) {
    std::error_code ec;
    for (const char* suffix : {"", "-wal", "-shm"}) {
      std::filesystem::remove(temp_db_ + suffix, ec);
    }
    temp_db_.clear();
  }
}

}  // namespace tolgrasp::cli
