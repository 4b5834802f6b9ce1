#include "client/explain.h"

#include <iostream>
#include <memory>
#include <string>

#include "client/commands.h"
#include "client/plan_options.h"
#include "client/result_output.h"
#include "core/grasp_evaluator.h"
#include "core/perturbation.h"

namespace tolgrasp::cli {
namespace {

struct ExplainCommand {
  JobFlags job;
  std::uint32_t grasp = 0;
  std::uint64_t perturbation = 0;
  bool grasp_given = false;
  bool nominal = false;
  std::string out_path;
};

void RunExplain(const ExplainCommand& command) {
  const ResolvedJob job = ResolveOrThrow(BuildJobSpec(command.job));
  const std::size_t count = job.model.candidates.size();
  if (command.grasp >= count) {
    throw UsageError("--grasp: out of range (the job has " + std::to_string(count) +
                     " candidates, indexed from 0), got " + std::to_string(command.grasp));
  }
  PerturbedPart part;
  PerturbationStatus status = PerturbationStatus::kValid;
  if (command.nominal) {
    part.v_P = job.model.part.outline.vertices();
    part.p_PC = job.model.part.p_PC;
  } else {
    const PerturbationSampler sampler(job.model.part, job.model.tolerance, job.model.seed);
    status = sampler.Sample(command.perturbation, &part);
  }
  const Grasp& grasp = job.model.candidates[command.grasp];
  v1::GraspExplanation explanation;
  if (status == PerturbationStatus::kValid) {
    const GraspTrace trace = ExplainGrasp(part, grasp, job.model.gripper);
    explanation = MakeGraspExplanation(job, command.grasp, command.perturbation, command.nominal,
                                       status, part, &trace);
  } else {
    explanation = MakeGraspExplanation(job, command.grasp, command.perturbation, command.nominal,
                                       status, part, nullptr);
  }
  const std::string json = ToJson(explanation);
  if (command.out_path.empty()) {
    std::cout << json;
  } else {
    WriteTextFile(command.out_path, json);
    std::cerr << "tolgrasp explain: " << explanation.verdict() << "\n";
  }
}

}  // namespace

void AddExplainCommand(CLI::App& app) {
  auto command = std::make_shared<ExplainCommand>();
  CLI::App* explain = app.add_subcommand(
      "explain",
      "Explain one grasp on one perturbation (JSON)");
  explain->footer(
      "Prints what happened to candidate --grasp on perturbation --perturbation: the perturbed "
      "polygon and C, first contact, push outcome and aligned range, jaw-2 contact, closure "
      "mode or failure reason. Takes the same job options as plan, so candidate indices and "
      "perturbations are those of the matching plan.\n"
      "Example: tolgrasp explain examples/parts/l_bracket.json --grasp 3 --perturbation 7");
  AddJobFlags(explain, &command->job);
  explain->add_option("--grasp,-g", command->grasp, "Candidate index (as in plan's table)")
      ->required();
  explain->add_option("--perturbation,-k", command->perturbation,
                      "Perturbation index k (a pure function of seed and k)");
  explain->add_flag("--nominal", command->nominal,
                    "Use the nominal part instead of a perturbation");
  explain->add_option("--out,-o", command->out_path, "Write the JSON to this file instead");
  explain->callback([command] { RunExplain(*command); });
}

}  // namespace tolgrasp::cli
