// How the `tolgrasp` subcommands are registered. main.cc builds the CLI11 app, calls every
// Add*Commands, parses, and maps errors to the exit code: 0 ok, 1 runtime failure,
// 2 bad input (one line on stderr naming the field and the value).
#pragma once

#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace tolgrasp::cli {

// Thrown by a command for bad input: main prints "tolgrasp: <message>" and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Thrown for a failure that is not the user's input (RPC unavailable, I/O): exit 1.
struct RuntimeFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// plan, explain, render (client/local_commands.cc).
void AddLocalCommands(CLI::App& app);
// submit, watch, result, cancel, jobs, workers, cluster, bench (client/remote_commands.cc,
// client/cluster_command.cc, client/bench_command.cc).
void AddRemoteCommands(CLI::App& app);
// bound, compare, sweep, tradeoff: the paper's analyses (client/study_commands.cc, analysis/).
void AddStudyCommands(CLI::App& app);
// import: a DXF drawing -> a part file (client/import_command.cc, import/).
void AddImportCommand(CLI::App& app);
// validate: the model against a MuJoCo simulation (client/validate_command.cc, sim/).
void AddValidateCommand(CLI::App& app);

}  // namespace tolgrasp::cli
