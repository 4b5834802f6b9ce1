// tolgrasp cluster: a coordinator and N workers on this machine, for trying the cluster
// commands out. Runs until Ctrl-C / SIGTERM, then stops every child.
#include <signal.h>

#include <ctime>
#include <iostream>
#include <memory>
#include <string>

#include "client/commands.h"
#include "client/local_cluster.h"
#include "client/remote_client.h"

namespace tolgrasp::cli {
namespace {

struct ClusterCommand {
  LocalClusterOptions options;
};

void RunCluster(ClusterCommand& command) {
  if (command.options.workers < 1) {
    throw UsageError("--workers: need at least 1, got " + std::to_string(command.options.workers));
  }
  // Block the stop signals before any child exists, then wait for them synchronously
  // (children unblock them before exec).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigprocmask(SIG_BLOCK, &stop_signals, nullptr);

  LocalCluster cluster(command.options);
  cluster.Start();
  std::cout << "coordinator " << cluster.coordinator_address() << "\n";
  for (const std::string& w : cluster.worker_addresses()) std::cout << "worker " << w << "\n";
  std::cout << "try: tolgrasp submit PART.json --coordinator " << cluster.coordinator_address()
            << (command.options.tls_dir.empty()
                    ? std::string()
                    : " --tls-ca " + command.options.tls_dir + "/ca.pem")
            << " --wait\n"
            << "Ctrl-C stops the cluster." << std::endl;

  for (;;) {
    timespec wait{1, 0};
    const int signal = sigtimedwait(&stop_signals, nullptr, &wait);
    if (signal == SIGINT || signal == SIGTERM) {
      std::cerr << "tolgrasp cluster: stopping" << std::endl;
      break;
    }
    if (const std::string dead = cluster.DeadChild(); !dead.empty()) {
      cluster.Stop();
      throw RuntimeFailure("cluster: " + dead + " exited; stopped the others");
    }
  }
  cluster.Stop();
}

}  // namespace

void AddClusterCommand(CLI::App& app) {
  auto command = std::make_shared<ClusterCommand>();
  CLI::App* cluster = app.add_subcommand(
      "cluster",
      "Start a coordinator and N workers on loopback (child processes) until Ctrl-C.\n"
      "The binaries are looked up in $TOLGRASP_WORKER_BIN/$TOLGRASP_COORDINATOR_BIN, next to "
      "tolgrasp, in ../worker and ../coordinator (build tree), then $PATH.");
  cluster->add_option("--workers,-n", command->options.workers, "Number of workers (default 2)");
  cluster
      ->add_option("--threads-per-worker", command->options.threads_per_worker,
                   "Evaluation threads per worker (default 1)")
      ->check(CLI::Range(1, 4096));
  cluster
      ->add_option("--port,-p", command->options.coordinator_port,
                   "Coordinator port on 127.0.0.1 (default 0: any free port, printed)")
      ->check(CLI::Range(0, 65535));
  cluster->add_option("--db", command->options.db_path,
                      "Coordinator database (default: a temporary file, deleted on exit)");
  cluster->add_option("--log-dir", command->options.log_dir,
                      "Write each child's messages to DIR/NAME.log instead of this terminal");
  cluster->add_option("--tls", command->options.tls_dir,
                      "Mutual TLS between every process, with the certificates scripts/dev-certs "
                      "wrote to DIR (ca.pem, node.pem, node.key)");
  cluster->callback([command] { RunCluster(*command); });
}

}  // namespace tolgrasp::cli
