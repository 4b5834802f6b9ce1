#include "coordinator/worker_pool.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>

#include "proto/log.h"

namespace tolgrasp::coordinator {
namespace {

constexpr std::string_view kDnsPrefix = "dns:///";
constexpr std::string_view kFilePrefix = "file:";
// Reconnect backoff for worker channels: gRPC's default grows to 120 s, which would keep a
// restarted worker idle for minutes; 1 s caps the delay before it is used again.
constexpr int kMaxReconnectBackoffMs = 1000;
constexpr int kMinReconnectBackoffMs = 100;

bool SplitHostPort(std::string_view target, std::string* host, std::string* port) {
  const std::size_t colon = target.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == target.size()) return false;
  *host = std::string(target.substr(0, colon));
  *port = std::string(target.substr(colon + 1));
  if (host->size() > 2 && host->front() == '[' && host->back() == ']') {
    *host = host->substr(1, host->size() - 2);
  }
  return std::all_of(port->begin(), port->end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Appends instead of operator+ chains, which trip GCC 12's false -Wrestrict at -O3.
std::string Concat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) out.append(p);
  return out;
}

std::vector<std::string> ResolveDns(const std::string& name_port) {
  std::string host, port;
  if (!SplitHostPort(name_port, &host, &port)) return {};
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* result = nullptr;
  if (getaddrinfo(host.c_str(), port.c_str(), &hints, &result) != 0) return {};
  std::set<std::string> addresses;
  for (addrinfo* ai = result; ai != nullptr; ai = ai->ai_next) {
    char text[INET6_ADDRSTRLEN] = {};
    if (ai->ai_family == AF_INET) {
      inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(ai->ai_addr)->sin_addr, text,
                sizeof(text));
      addresses.insert(Concat({text, ":", port}));
    } else if (ai->ai_family == AF_INET6) {
      inet_ntop(AF_INET6, &reinterpret_cast<sockaddr_in6*>(ai->ai_addr)->sin6_addr, text,
                sizeof(text));
      addresses.insert(Concat({"[", text, "]:", port}));
    }
  }
  freeaddrinfo(result);
  return {addresses.begin(), addresses.end()};
}

// The workers a file: target names now. PATH is a file of "host:port" lines, or a directory
// whose regular files each hold such lines (one file per worker: how a Slurm job array's tasks
// register, each adding its own file and removing it when it ends). Blank lines and '#'
// comments are skipped; a malformed line names nothing (logged). A directory or file that cannot
// be read gives nullopt (logged): the caller keeps the workers it named last time, so a listing
// error on a shared file system does not empty the pool for a resolve interval.
std::optional<std::vector<std::string>> ResolveFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  std::error_code error;
  const bool directory = fs::is_directory(path, error);
  if (directory) {
    // The non-throwing iteration: a readdir error (NFS's ESTALE while tasks come and go) must
    // not end the pool's thread; the listing is then treated as unreadable.
    fs::directory_iterator it(path, error);
    for (; !error && it != fs::directory_iterator(); it.increment(error)) {
      std::error_code type_error;
      // Dot files are the writers' temporaries (written, then renamed into place).
      if (it->is_regular_file(type_error) && !it->path().filename().string().starts_with(".")) {
        files.push_back(it->path());
      }
    }
    if (error) {
      log::Event("coordinator", "worker directory unreadable",
                 {{"dir", path}, {"error", error.message()}});
      return std::nullopt;
    }
  } else {
    files.emplace_back(path);
  }
  std::set<std::string> addresses;
  for (const fs::path& file : files) {
    std::ifstream in(file);
    if (!in) {
      if (!directory) {
        log::Event("coordinator", "worker list unreadable", {{"file", file.string()}});
        return std::nullopt;
      }
      // In a directory, a worker's file removed between the listing and the read: it has left.
      if (fs::exists(file, error)) {
        log::Event("coordinator", "worker list unreadable", {{"file", file.string()}});
      }
      continue;
    }
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      const auto not_space = [](char c) { return c != ' ' && c != '\t' && c != '\r'; };
      line.erase(line.begin(), std::find_if(line.begin(), line.end(), not_space));
      line.erase(std::find_if(line.rbegin(), line.rend(), not_space).base(), line.end());
      if (line.empty()) continue;
      std::string host, port;
      if (!SplitHostPort(line, &host, &port)) {
        log::Event("coordinator", "worker list line is not host:port",
                   {{"file", file.string()}, {"line", line}});
        continue;
      }
      addresses.insert(line);
    }
  }
  return std::vector<std::string>(addresses.begin(), addresses.end());
}

// Waits for a set of asynchronous callbacks.
class Latch {
 public:
  explicit Latch(std::size_t count) : count_(count) {}
  void CountDown() {
    std::lock_guard lock(mu_);
    if (--count_ == 0) cv_.notify_all();
  }
  void Wait() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [this] { return count_ == 0; });
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::size_t count_;
};

}  // namespace

Result<std::vector<std::string>> ParseWorkerTargets(const std::string& list) {
  std::vector<std::string> targets;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t comma = list.find(',', start);
    if (comma == std::string::npos) comma = list.size();
    std::string item = list.substr(start, comma - start);
    start = comma + 1;
    if (item.empty()) continue;
    std::string host, port;
    std::string_view hp = item;
    if (hp.starts_with(kFilePrefix)) {
      if (hp.size() == kFilePrefix.size()) {
        return Status::InvalidArgument("--workers: file: needs a path, got '" + item + "'");
      }
      targets.push_back(item);
      continue;
    }
    if (hp.starts_with(kDnsPrefix)) hp.remove_prefix(kDnsPrefix.size());
    if (!SplitHostPort(hp, &host, &port)) {
      return Status::InvalidArgument(
          "--workers: expected host:port, dns:///name:port or file:PATH, got '" + item + "'");
    }
    targets.push_back(item);
  }
  if (targets.empty()) {
    return Status::InvalidArgument("--workers: no worker addresses given, got '" + list + "'");
  }
  return targets;
}

WorkerPool::WorkerPool(WorkerPoolOptions options, std::function<void()> on_change)
    : options_(std::move(options)), on_change_(std::move(on_change)) {}

WorkerPool::~WorkerPool() { Stop(); }

std::shared_ptr<WorkerPool::Worker> WorkerPool::MakeWorker(const std::string& address) const {
  auto worker = std::make_shared<Worker>();
  worker->address = address;
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, kMaxReconnectBackoffMs);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, kMinReconnectBackoffMs);
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, kMinReconnectBackoffMs);
  worker->channel = grpc::CreateCustomChannel(
      address,
      options_.credentials ? options_.credentials : grpc::InsecureChannelCredentials(), args);
  worker->stub = v1::Worker::NewStub(worker->channel);
  worker->generic = std::make_unique<grpc::GenericStub>(worker->channel);
  return worker;
}

void WorkerPool::AddStatic(const std::string& address, std::uint32_t threads) {
  auto worker = std::make_shared<Worker>();
  worker->address = address;
  worker->healthy = true;
  worker->info_known = true;
  worker->cores = worker->threads = std::max(1u, threads);
  worker->limit = options_.slots_override > 0 ? options_.slots_override : worker->threads;
  worker->version = "static";
  worker->max_batch_shards.store(1u << 20, std::memory_order_relaxed);  // its transport's
  std::lock_guard lock(mu_);
  workers_.push_back(std::move(worker));
}

void WorkerPool::Start() {
  Resolve();
  ProbeAll();
  thread_ = std::thread([this] { Run(); });
}

void WorkerPool::Stop() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void WorkerPool::Run() {
  auto next_resolve = std::chrono::steady_clock::now() + options_.resolve_interval;
  std::unique_lock lock(mu_);
  while (!stop_) {
    cv_.wait_for(lock, options_.health_interval, [this] { return stop_; });
    if (stop_) break;
    lock.unlock();
    if (std::chrono::steady_clock::now() >= next_resolve) {
      Resolve();
      next_resolve = std::chrono::steady_clock::now() + options_.resolve_interval;
    }
    ProbeAll();
    lock.lock();
  }
}

void WorkerPool::Resolve() {
  std::set<std::string> wanted;
  for (const std::string& target : options_.targets) {
    if (target.starts_with(kDnsPrefix)) {
      for (std::string& address : ResolveDns(target.substr(kDnsPrefix.size()))) {
        wanted.insert(std::move(address));
      }
    } else if (target.starts_with(kFilePrefix)) {
      std::optional<std::vector<std::string>> listed = ResolveFile(target.substr(kFilePrefix.size()));
      if (listed) {
        file_targets_[target] = std::move(*listed);
      }  // else unreadable: keep what it named last time (empty if it never was readable)
      for (const std::string& address : file_targets_[target]) wanted.insert(address);
    } else {
      wanted.insert(target);
    }
  }
  std::vector<std::shared_ptr<Worker>> fresh;
  {
    std::lock_guard lock(mu_);
    std::set<std::string> known;
    for (auto& worker : workers_) {
      known.insert(worker->address);
      worker->gone = !wanted.contains(worker->address);
    }
    // A worker that left DNS is dropped once nothing runs on it.
    std::erase_if(workers_, [](const auto& w) { return w->gone && w->in_flight == 0; });
    for (const std::string& address : wanted) {
      if (!known.contains(address)) fresh.push_back(MakeWorker(address));
    }
    for (auto& worker : fresh) workers_.push_back(worker);
  }
  for (auto& worker : fresh) log::Event("coordinator", "worker added", {{"worker", worker->address}});
}

void WorkerPool::ProbeAll() {
  std::vector<std::shared_ptr<Worker>> workers;
  {
    std::lock_guard lock(mu_);
    workers = workers_;
  }
  if (workers.empty()) return;

  // Phase 1: grpc.health.v1.Health/Check on every worker at once, each with a deadline.
  struct Probe {
    grpc::ClientContext context;
    grpc::ByteBuffer request, response;  // HealthCheckRequest{service=""} is zero bytes
    grpc::Status status;
  };
  std::vector<std::unique_ptr<Probe>> probes;
  Latch health_done(workers.size());
  for (auto& worker : workers) {
    auto& probe = probes.emplace_back(std::make_unique<Probe>());
    probe->context.set_deadline(std::chrono::system_clock::now() + options_.health_timeout);
    grpc::Slice empty;
    probe->request = grpc::ByteBuffer(&empty, 1);
    Probe* p = probe.get();
    worker->generic->UnaryCall(&p->context, "/grpc.health.v1.Health/Check", grpc::StubOptions(),
                               &p->request, &p->response, [p, &health_done](grpc::Status s) {
                                 p->status = std::move(s);
                                 health_done.CountDown();
                               });
  }
  health_done.Wait();

  std::vector<bool> serving(workers.size());
  for (std::size_t i = 0; i < workers.size(); ++i) {
    if (!probes[i]->status.ok()) continue;
    std::vector<grpc::Slice> slices;
    std::string bytes;
    if (probes[i]->response.Dump(&slices).ok()) {
      for (const auto& slice : slices) {
        bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
      }
    }
    // HealthCheckResponse{status = SERVING (1)}: field 1, varint 1.
    serving[i] = bytes == std::string("\x08\x01", 2);
  }

  // Phase 2: Info from every serving worker (version, threads -> in-flight limit).
  struct InfoCall {
    grpc::ClientContext context;
    v1::InfoRequest request;
    v1::InfoResponse response;
    grpc::Status status;
  };
  std::vector<std::unique_ptr<InfoCall>> infos(workers.size());
  std::size_t info_count =
      static_cast<std::size_t>(std::count(serving.begin(), serving.end(), true));
  Latch info_done(info_count);
  for (std::size_t i = 0; i < workers.size(); ++i) {
    if (!serving[i]) continue;
    infos[i] = std::make_unique<InfoCall>();
    InfoCall* call = infos[i].get();
    call->context.set_deadline(std::chrono::system_clock::now() + options_.health_timeout);
    workers[i]->stub->async()->Info(&call->context, &call->request, &call->response,
                                    [call, &info_done](grpc::Status s) {
                                      call->status = std::move(s);
                                      info_done.CountDown();
                                    });
  }
  if (info_count > 0) info_done.Wait();

  bool changed = false;
  {
    std::lock_guard lock(mu_);
    for (std::size_t i = 0; i < workers.size(); ++i) {
      Worker& w = *workers[i];
      const bool ok = serving[i] && infos[i] && infos[i]->status.ok();
      if (ok) {
        const v1::InfoResponse& info = infos[i]->response;
        w.info_known = true;
        w.cores = info.cores();
        w.threads = std::max(1u, info.threads());
        w.version = info.version();
        w.limit = options_.slots_override > 0 ? options_.slots_override : w.threads;
        if (w.max_batch_shards.exchange(info.max_batch_shards(), std::memory_order_relaxed) <= 1 &&
            info.max_batch_shards() > 1) {
          w.batch_epoch.fetch_add(1, std::memory_order_relaxed);
        }
        w.max_message_bytes.store(info.max_message_bytes(), std::memory_order_relaxed);
        w.caches_no_job.store(info.job_cache_disabled(), std::memory_order_relaxed);
      }
      // Unreachable: what it takes is unknown until a probe answers again (it may come back
      // as another version at the same address).
      if (!serving[i]) w.max_batch_shards.store(0, std::memory_order_relaxed);
      const bool healthy = ok && !w.quarantined;
      if (healthy != w.healthy) {
        changed = true;
        // The probe's error says why (e.g. a TLS handshake refused: not of the cluster's CA).
        std::string why;
        if (!probes[i]->status.ok()) why = probes[i]->status.error_message();
        log::Event("coordinator", healthy ? "worker healthy" : "worker unhealthy",
                   {{"worker", w.address}, {"error", why}});
      }
      w.healthy = healthy;
    }
  }
  if (changed && on_change_) on_change_();
}

std::shared_ptr<WorkerPool::Worker> WorkerPool::Acquire(const std::vector<std::string>& avoid,
                                                        Avoid policy) {
  std::lock_guard lock(mu_);
  const auto avoided_address = [&](const std::string& address) {
    return std::find(avoid.begin(), avoid.end(), address) != avoid.end();
  };
  bool strict = policy == Avoid::kStrict;
  if (policy == Avoid::kUnlessOnly && !avoid.empty()) {
    // Wait for another healthy worker's slot rather than retry where the shard just failed.
    strict = std::any_of(workers_.begin(), workers_.end(), [&](const auto& w) {
      return w->healthy && !w->gone && !avoided_address(w->address);
    });
  }
  std::shared_ptr<Worker> best;
  bool best_avoided = true;
  double best_load = 0;
  for (auto& w : workers_) {
    if (!w->healthy || w->gone || w->quarantined || w->in_flight >= w->limit) continue;
    const bool avoided = std::find(avoid.begin(), avoid.end(), w->address) != avoid.end();
    if (avoided && strict) continue;
    const double load = static_cast<double>(w->in_flight) / static_cast<double>(w->limit);
    if (!best || (best_avoided && !avoided) || (avoided == best_avoided && load < best_load)) {
      best = w;
      best_avoided = avoided;
      best_load = load;
    }
  }
  if (best) ++best->in_flight;
  return best;
}

void WorkerPool::Release(const std::shared_ptr<Worker>& worker, Outcome outcome) {
  Record(worker, outcome, /*release_slot=*/true);
}

void WorkerPool::Record(const std::shared_ptr<Worker>& worker, Outcome outcome, bool release_slot) {
  bool changed = false, quarantined = false;
  {
    std::lock_guard lock(mu_);
    if (release_slot) --worker->in_flight;
    switch (outcome) {
      case Outcome::kOk:
        ++worker->done;
        break;
      case Outcome::kCancelled:
      case Outcome::kJobUnknown:
        break;
      case Outcome::kFailed:
        ++worker->failed;
        break;
      case Outcome::kUnavailable:
      case Outcome::kDraining:  // not a failure of the shard: not counted in `failed`
        if (outcome == Outcome::kUnavailable) ++worker->failed;
        changed = worker->healthy;
        worker->healthy = false;
        break;
      case Outcome::kImplausible:
        ++worker->failed;
        quarantined = !worker->quarantined;
        worker->quarantined = true;
        worker->healthy = false;
        break;
    }
  }
  if (changed) {
    log::Event("coordinator",
               outcome == Outcome::kDraining ? "worker draining: out of the pool until it serves again"
                                             : "worker unavailable",
               {{"worker", worker->address}});
  }
  if (quarantined) {
    log::Event("coordinator", "worker quarantined: it returned impossible counts",
               {{"worker", worker->address}});
  }
}

std::uint32_t WorkerPool::TotalSlots() const {
  std::lock_guard lock(mu_);
  std::uint32_t slots = 0;
  for (const auto& w : workers_) {
    if (w->healthy && !w->gone) slots += w->limit;
  }
  return slots;
}

std::uint32_t WorkerPool::FreeSlots() const {
  std::lock_guard lock(mu_);
  std::uint32_t slots = 0;
  for (const auto& w : workers_) {
    if (w->healthy && !w->gone && w->in_flight < w->limit) slots += w->limit - w->in_flight;
  }
  return slots;
}

std::uint32_t WorkerPool::HealthyCount() const {
  std::lock_guard lock(mu_);
  return static_cast<std::uint32_t>(
      std::count_if(workers_.begin(), workers_.end(), [](const auto& w) { return w->healthy; }));
}

std::vector<v1::WorkerStatus> WorkerPool::Status() const {
  std::lock_guard lock(mu_);
  std::vector<v1::WorkerStatus> out;
  for (const auto& w : workers_) {
    v1::WorkerStatus& s = out.emplace_back();
    s.set_address(w->address);
    s.set_healthy(w->healthy);
    s.set_cores(w->cores);
    s.set_in_flight(w->in_flight);
    s.set_limit(w->limit);
    s.set_shards_done(w->done);
    s.set_shards_failed(w->failed);
    s.set_version(w->version);
  }
  return out;
}

std::uint32_t WorkerPool::ThreadsOf(const std::vector<std::string>& addresses) const {
  std::lock_guard lock(mu_);
  std::uint32_t threads = 0;
  for (const auto& w : workers_) {
    if (std::find(addresses.begin(), addresses.end(), w->address) != addresses.end()) {
      threads += w->threads;
    }
  }
  return threads;
}

}  // namespace tolgrasp::coordinator
