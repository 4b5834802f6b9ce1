// `tolgrasp explain`: what happened to one candidate grasp on one perturbation (or on the
// nominal part), printed as JSON (v1::GraspExplanation).
#pragma once

#include <CLI/CLI.hpp>

namespace tolgrasp::cli {

void AddExplainCommand(CLI::App& app);

}  // namespace tolgrasp::cli
