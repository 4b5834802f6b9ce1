// tolgrasp: the one CLI. Builds the CLI11 app, lets every command file register its
// subcommands (client/commands.h), runs the chosen one and maps failures to exit codes:
// 0 ok, 1 runtime failure, 2 bad input -- always one line "tolgrasp: <message>" on stderr.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "client/commands.h"

namespace {

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

// One line: newlines inside a message (protobuf's parser can produce them) become spaces.
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "tolgrasp: robust push-grasp planning for toleranced parts by Monte Carlo over part "
      "perturbations (Kehoe et al.). Run `tolgrasp COMMAND --help` for a command's options.",
      "tolgrasp");
  app.require_subcommand(1);
  app.set_version_flag("--version", "tolgrasp 0.1.0");
  try {
    tolgrasp::cli::AddLocalCommands(app);
    tolgrasp::cli::AddRemoteCommands(app);
    tolgrasp::cli::AddStudyCommands(app);
    tolgrasp::cli::AddImportCommand(app);
    tolgrasp::cli::AddValidateCommand(app);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "tolgrasp: " << OneLine(e.what()) << " (see tolgrasp --help)\n";
    return kExitUsage;
  } catch (const tolgrasp::cli::UsageError& e) {
    std::cerr << "tolgrasp: " << OneLine(e.what()) << "\n";
    return kExitUsage;
  } catch (const tolgrasp::cli::RuntimeFailure& e) {
    std::cerr << "tolgrasp: " << OneLine(e.what()) << "\n";
    return kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << "tolgrasp: internal error: " << OneLine(e.what()) << "\n";
    return kExitRuntime;
  }
  return 0;
}
