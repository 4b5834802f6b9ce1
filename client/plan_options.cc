// Job flags -> v1::JobSpec: job file, then part file, then flags (the highest precedence).
#include "client/plan_options.h"

#include <algorithm>
#include <iostream>
#include <limits>
#include <thread>

#include "client/commands.h"
#include "core/format.h"

namespace tolgrasp::cli {
namespace {

v1::Part ReadPart(const std::string& path, const DxfFlags& dxf, bool verbose) {
  if (IsDxfPath(path)) {
    DxfPart imported = ImportDxfPart(path, dxf);
    if (verbose) {
      for (const std::string& note : imported.notes) std::cerr << "tolgrasp: note: " << note << "\n";
    }
    return imported.part;
  }
  if (dxf.any()) {
    const char* flag = !dxf.layer.empty()      ? "--layer"
                       : dxf.chord_tolerance   ? "--chord-tolerance"
                       : dxf.join_tolerance    ? "--join-tolerance"
                                               : "--unit";
    throw UsageError(std::string(flag) + ": applies to a .dxf PART only, got " + path);
  }
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) throw UsageError(text.status().message());
  Result<v1::Part> part = ParsePartJson(*text, path);
  if (!part.ok()) throw UsageError(part.status().message());
  return *part;
}

v1::JobSpec ReadJob(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) throw UsageError(text.status().message());
  Result<v1::JobSpec> job = ParseJobJson(*text, path);
  if (!job.ok()) throw UsageError(job.status().message());
  return *job;
}

}  // namespace

void AddJobFlags(CLI::App* command, JobFlags* flags) {
  command->add_option("part", flags->part_path,
                      "Part file (JSON, docs/formats.md) or a DXF drawing (.dxf, imported as "
                      "`tolgrasp import` does); may be omitted if --job has a part");
  AddDxfFlags(command, &flags->dxf);
  command->add_option("--job", flags->job_path,
                      "Job file (JSON JobSpec); flags override its fields, PART its part");
  command->add_option("--perturbations,-n", flags->perturbations,
                      "N: part perturbations to sample (default 500); replaces the job's rounds");
  command->add_option("--seed", flags->seed, "Seed of the perturbation stream (default 1)");
  command->add_option("--density", flags->density,
                      "rho: contact points per mean edge length (default 1.5)");
  command->add_option("--angles", flags->angle_count,
                      "|Phi|: number of approach angles, odd (default 5)");
  command->add_option("--angle-range", flags->angle_range,
                      "Phi spans [-R, R] degrees (default 15)");
  command->add_option("--filter", flags->filter,
                      "d_C: RDP filter distance as a fraction of r_max, in [0, 1) (default 0)");
  command->add_option("--gripper-width", flags->gripper_width,
                      "Jaw width in part units (default 25% of the part diameter)");
  command->add_option("--friction", flags->friction,
                      "Coulomb friction coefficient mu (default 0.7)");
  command->add_option("--model", flags->model,
                      "Mechanics model: default (conservative) or paper (the paper's rules as "
                      "written; docs/model.md)");
  command->add_option("--vertex-sigma", flags->vertex_sigma,
                      "Isotropic vertex standard deviation, part units (replaces the part's "
                      "vertex tolerance and any preset)");
  command->add_option("--com-sigma", flags->com_sigma,
                      "Isotropic centre-of-mass standard deviation, part units");
  command->add_option("--tolerance-preset", flags->tolerance_preset,
                      "paper (the paper's variances 0.2 r_max / 0.7 r_max) or none (zero)");
  command->add_option("--sigma-scale", flags->sigma_scale,
                      "Tolerance scale: every standard deviation times this factor (replaces "
                      "a job file's scale; default 1)");
  command->add_option("--iso2768", flags->iso2768,
                      "ISO 2768-1 general tolerance class f, m, c or v: every vertex gets sigma "
                      "= (Table 1 deviation for the part's diameter) / 3; needs the part's unit");
  command->add_option("--profile-tolerance", flags->profile_tolerance,
                      "Profile tolerance zone width T (part units): every vertex moves along its "
                      "normal with sigma T/6");
  command->add_flag("--com-at-centroid", flags->com_at_centroid,
                    "Centre of mass of each perturbation = its own area centroid");
  command->add_option("--rounds", flags->rounds,
                      "Adaptive schedule M, comma separated (e.g. 20,480); sum = N")
      ->delimiter(',');
  command->add_option("--keep-fraction", flags->keep_fraction,
                      "Fraction of candidates kept after each round, (0, 1] (default 0.1)");
  command->add_option("--confidence", flags->confidence,
                      "One-sided confidence of q_lower, (0.5, 1) (default 0.95)");
  command->add_flag("--converge", flags->converge,
                    "Stop early once Q* moves less than --converge-tolerance over the window");
  command->add_option("--converge-window", flags->converge_window,
                      "Convergence window in perturbations (default 50; implies --converge)");
  command->add_option("--converge-tolerance", flags->converge_tolerance,
                      "Convergence tolerance on Q* (default 0.01; implies --converge)");
  command->add_option("--check-every", flags->check_every,
                      "Block size in perturbations of convergence checks and of --trace "
                      "(default 10; does not imply --converge)");
  command->add_option("--confirm", flags->confirm,
                      "Held-out confirmation after an adaptive or early-stopped plan: C fresh "
                      "perturbations for g* and the top K; its Q is the reported Q* (default "
                      "500; 0 disables)");
  command->add_option("--confirm-top", flags->confirm_top,
                      "K: candidates confirmed, by selection rank, g* first (default 5)");
  command->add_option("--schedule", flags->schedule,
                      "Selection schedule: rounds (the paper's --rounds / --keep-fraction, "
                      "default), thompson, lucb or top-two (bandits: docs/model.md)");
  command->add_option("--batch", flags->bandit_batch,
                      "Bandit: candidates evaluated per step (default 8)");
  command->add_option("--block", flags->bandit_block,
                      "Bandit: perturbations per candidate per step after the warm-up "
                      "(default 10)");
  command->add_option("--warmup", flags->bandit_initial,
                      "Bandit: every candidate is first evaluated on perturbations [0, W) "
                      "(default 2)");
  command->add_option("--delta", flags->bandit_delta,
                      "Bandit stopping rule: stop when g* is epsilon-best with probability >= "
                      "1 - delta (default 0.05)");
  command->add_option("--epsilon", flags->bandit_epsilon,
                      "Bandit stopping rule: tolerance on Q, absolute (default 0.02)");
  command->add_option("--epsilon-relative", flags->bandit_epsilon_relative,
                      "Bandit stopping rule: tolerance relative to the challenger's Q, added "
                      "to --epsilon: stop when (1 - r) U_a - epsilon <= L_g* (default 0)");
  command->add_option("--bound", flags->bandit_bound,
                      "Bandit stopping rule: what the bounds bound: population (each grasp's "
                      "success probability, default) or full-run (the Q the full run on all N "
                      "perturbations gives it; exact at N)");
  command->add_option("--exploration", flags->bandit_exploration,
                      "Bandit bounds' exploration rate: union (log(2 K j (j + 1) / delta), "
                      "guaranteed, default) or heuristic (log((1 + log t) / delta), narrower, "
                      "no guarantee)");
  command->add_option("--max-evaluations", flags->bandit_max_evaluations,
                      "Bandit: stop the selection after this many grasp evaluations (default "
                      "0: no budget but N)");
  command->add_flag("--verbose", flags->verbose,
                    "Notes on stderr about what was done to the inputs (closing duplicate "
                    "dropped, collinear vertices merged, DXF holes ignored)");
}

v1::JobSpec BuildJobSpec(const JobFlags& flags) {
  v1::JobSpec spec;
  if (!flags.job_path.empty()) spec = ReadJob(flags.job_path);
  if (!flags.part_path.empty()) {
    *spec.mutable_part() = ReadPart(flags.part_path, flags.dxf, flags.verbose);
  } else if (flags.dxf.any()) {
    throw UsageError(std::string(!flags.dxf.layer.empty() ? "--layer" : "--chord-tolerance") +
                     ": applies to a .dxf PART only, got no PART");
  } else if (spec.part().vertices_size() == 0) {
    throw UsageError(flags.job_path.empty()
                         ? "PART: a part file is required, got none"
                         : "PART: a part file is required (the job file has no part), got none");
  }

  if (flags.perturbations) {
    if (*flags.perturbations > std::numeric_limits<std::uint32_t>::max()) {
      throw UsageError("perturbations: exceeds the limit of " +
                       std::to_string(JobLimits{}.max_perturbations) + ", got " +
                       std::to_string(*flags.perturbations));
    }
    spec.set_perturbations(static_cast<std::uint32_t>(*flags.perturbations));
    spec.clear_perturbations_per_round();
  }
  if (!flags.rounds.empty()) {
    spec.clear_perturbations_per_round();
    for (std::size_t i = 0; i < flags.rounds.size(); ++i) {
      if (flags.rounds[i] > std::numeric_limits<std::uint32_t>::max()) {
        throw UsageError("perturbations_per_round[" + std::to_string(i) +
                         "]: exceeds the limit of " +
                         std::to_string(JobLimits{}.max_perturbations) + ", got " +
                         std::to_string(flags.rounds[i]));
      }
      spec.add_perturbations_per_round(static_cast<std::uint32_t>(flags.rounds[i]));
    }
    if (!flags.perturbations) spec.clear_perturbations();
  }
  if (flags.seed) spec.set_seed(*flags.seed);

  v1::CandidateOptions* candidates = spec.mutable_candidates();
  if (flags.density) candidates->set_density(*flags.density);
  if (flags.angle_count) {
    candidates->set_angle_count(*flags.angle_count);
    candidates->clear_angles();
  }
  if (flags.angle_range) {
    candidates->set_angle_range(*flags.angle_range);
    candidates->clear_angles();
  }
  if (flags.filter) candidates->set_filter(*flags.filter);

  if (flags.gripper_width) spec.mutable_gripper()->set_width(*flags.gripper_width);
  if (flags.friction) spec.mutable_gripper()->set_friction(*flags.friction);
  if (!flags.model.empty()) {
    if (flags.model != "default" && flags.model != "paper") {
      throw UsageError("--model: must be default or paper, got " + flags.model);
    }
    spec.set_model(flags.model);
  }

  v1::Tolerance* tolerance = spec.mutable_part()->mutable_tolerance();
  if (!flags.tolerance_preset.empty()) {
    v1::Tolerance::Preset preset;
    if (flags.tolerance_preset == "paper") {
      preset = v1::Tolerance::PRESET_PAPER;
    } else if (flags.tolerance_preset == "none") {
      preset = v1::Tolerance::PRESET_NONE;
    } else {
      throw UsageError("--tolerance-preset: must be paper or none, got " + flags.tolerance_preset);
    }
    tolerance->set_preset(preset);
    tolerance->clear_iso2768();
    tolerance->clear_profile_tolerance();
    tolerance->clear_vertex_sigma();
    tolerance->clear_vertex_covariance();
    tolerance->clear_com_sigma();
    tolerance->clear_com_covariance();
  }
  if (flags.vertex_sigma || flags.com_sigma) {
    if (!flags.tolerance_preset.empty()) {
      throw UsageError(std::string(flags.vertex_sigma ? "--vertex-sigma" : "--com-sigma") +
                       ": cannot be combined with --tolerance-preset, got " +
                       flags.tolerance_preset);
    }
    tolerance->set_preset(v1::Tolerance::PRESET_UNSPECIFIED);
  }
  if (!flags.iso2768.empty() || flags.profile_tolerance) {
    const char* flag = !flags.iso2768.empty() ? "--iso2768" : "--profile-tolerance";
    const std::string value =
        !flags.iso2768.empty() ? flags.iso2768 : FormatDouble(*flags.profile_tolerance);
    if (!flags.iso2768.empty() && flags.profile_tolerance) {
      throw UsageError("--profile-tolerance: cannot be combined with --iso2768, got " +
                       FormatDouble(*flags.profile_tolerance));
    }
    if (!flags.tolerance_preset.empty() || flags.vertex_sigma) {
      throw UsageError(std::string(flag) + ": cannot be combined with " +
                       (flags.vertex_sigma ? "--vertex-sigma" : "--tolerance-preset") +
                       ", got " + value);
    }
    // The flag replaces the part file's vertex tolerance, as --vertex-sigma does.
    tolerance->set_preset(v1::Tolerance::PRESET_UNSPECIFIED);
    tolerance->clear_vertex_sigma();
    tolerance->clear_vertex_covariance();
    tolerance->clear_iso2768();
    tolerance->clear_profile_tolerance();
    if (flags.profile_tolerance) {
      tolerance->set_profile_tolerance(*flags.profile_tolerance);
    } else if (flags.iso2768 == "f") {
      tolerance->set_iso2768(v1::Tolerance::ISO2768_F);
    } else if (flags.iso2768 == "m") {
      tolerance->set_iso2768(v1::Tolerance::ISO2768_M);
    } else if (flags.iso2768 == "c") {
      tolerance->set_iso2768(v1::Tolerance::ISO2768_C);
    } else if (flags.iso2768 == "v") {
      tolerance->set_iso2768(v1::Tolerance::ISO2768_V);
    } else {
      throw UsageError("--iso2768: must be f, m, c or v (ISO 2768-1 class), got " +
                       flags.iso2768);
    }
  }
  if (flags.vertex_sigma) {
    tolerance->clear_iso2768();
    tolerance->clear_profile_tolerance();
    tolerance->set_vertex_sigma(*flags.vertex_sigma);
    tolerance->clear_vertex_covariance();
  }
  if (flags.com_sigma) {
    tolerance->set_com_sigma(*flags.com_sigma);
    tolerance->clear_com_covariance();
  }
  if (flags.com_at_centroid) {
    tolerance->set_com_at_centroid(true);
    tolerance->clear_com_sigma();
    tolerance->clear_com_covariance();
  }
  // Explicit zero sigmas mean "no tolerance", not "no tolerance given" (which is the paper's
  // preset, see ResolveJob).
  if ((flags.vertex_sigma || flags.com_sigma) &&
      tolerance->preset() == v1::Tolerance::PRESET_UNSPECIFIED && tolerance->vertex_sigma() == 0 &&
      !tolerance->has_vertex_covariance() && tolerance->com_sigma() == 0 &&
      !tolerance->has_com_covariance() && tolerance->vertex_overrides_size() == 0 &&
      tolerance->iso2768() == v1::Tolerance::ISO2768_UNSPECIFIED &&
      !tolerance->has_profile_tolerance()) {
    tolerance->set_preset(v1::Tolerance::PRESET_NONE);
  }

  if (flags.sigma_scale) tolerance->set_scale(*flags.sigma_scale);

  if (flags.keep_fraction) spec.set_keep_fraction(*flags.keep_fraction);
  if (flags.confidence) spec.set_confidence(*flags.confidence);
  v1::Convergence* convergence = spec.mutable_convergence();
  if (flags.converge || flags.converge_window || flags.converge_tolerance) {
    convergence->set_enabled(true);
  }
  if (flags.converge_window) convergence->set_window(*flags.converge_window);
  if (flags.converge_tolerance) convergence->set_tolerance(*flags.converge_tolerance);
  // Range checks here only for what a uint32 field cannot carry; ResolveJob checks the rest.
  auto uint32_flag = [](std::int64_t value, const char* field, std::int64_t min,
                        const char* problem) {
    if (value < min || value > std::numeric_limits<std::uint32_t>::max()) {
      throw UsageError(std::string(field) + ": " + problem + ", got " + std::to_string(value));
    }
    return static_cast<std::uint32_t>(value);
  };
  if (flags.check_every) {
    convergence->set_check_every(uint32_flag(*flags.check_every, "convergence.check_every", 1,
                                             "must be >= 1 perturbation (--check-every)"));
  }
  if (flags.confirm) {
    spec.mutable_confirmation()->set_perturbations(
        uint32_flag(*flags.confirm, "confirmation.perturbations", 0,
                    "must be >= 0 perturbations, 0 disables (--confirm)"));
  }
  if (flags.confirm_top) {
    spec.mutable_confirmation()->set_top(uint32_flag(
        *flags.confirm_top, "confirmation.top", 1, "must be >= 1 candidate (--confirm-top)"));
  }
  const bool bandit_flag = flags.bandit_batch || flags.bandit_block || flags.bandit_initial ||
                           flags.bandit_delta || flags.bandit_epsilon ||
                           flags.bandit_epsilon_relative || !flags.bandit_bound.empty() ||
                           !flags.bandit_exploration.empty() || flags.bandit_max_evaluations;
  if (!flags.schedule.empty() || bandit_flag) {
    v1::BanditSchedule* bandit = spec.mutable_bandit();
    if (!flags.schedule.empty()) bandit->set_schedule(flags.schedule);
    if (flags.bandit_batch) {
      bandit->set_batch(uint32_flag(*flags.bandit_batch, "bandit.batch", 1,
                                    "must be >= 1 candidate (--batch)"));
    }
    if (flags.bandit_block) {
      bandit->set_block(uint32_flag(*flags.bandit_block, "bandit.block", 1,
                                    "must be >= 1 perturbation (--block)"));
    }
    if (flags.bandit_initial) {
      bandit->set_initial(uint32_flag(*flags.bandit_initial, "bandit.initial", 1,
                                      "must be >= 1 perturbation (--warmup)"));
    }
    if (flags.bandit_delta) bandit->set_delta(*flags.bandit_delta);
    if (flags.bandit_epsilon) bandit->set_epsilon(*flags.bandit_epsilon);
    if (flags.bandit_epsilon_relative) bandit->set_epsilon_relative(*flags.bandit_epsilon_relative);
    if (!flags.bandit_bound.empty()) bandit->set_bound(flags.bandit_bound);
    if (!flags.bandit_exploration.empty()) bandit->set_exploration(flags.bandit_exploration);
    if (flags.bandit_max_evaluations) bandit->set_max_evaluations(*flags.bandit_max_evaluations);
    if (bandit_flag && bandit->schedule() != "thompson" && bandit->schedule() != "lucb" &&
        bandit->schedule() != "top-two") {
      throw UsageError("--schedule: --batch, --block, --warmup, --delta, --epsilon, "
                       "--epsilon-relative, --bound, --exploration and --max-evaluations need --schedule "
                       "thompson, lucb or top-two, got " +
                       (bandit->schedule().empty() ? std::string("no --schedule")
                                                   : "\"" + bandit->schedule() + "\""));
    }
  }
  if (flags.trace) spec.set_trace(true);
  if (flags.verbose) {
    for (const std::string& note : PartNotes(spec.part())) {
      std::cerr << "tolgrasp: note: " << note << "\n";
    }
  }
  return spec;
}

ResolvedJob ResolveOrThrow(const v1::JobSpec& spec, const JobLimits& limits) {
  Result<ResolvedJob> job = ResolveJob(spec, limits);
  if (!job.ok()) throw UsageError(job.status().message());
  return std::move(job).value();
}

int LocalThreads(int requested) {
  if (requested > 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : static_cast<int>(hardware);
}

}  // namespace tolgrasp::cli
