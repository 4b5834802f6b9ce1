// The flags shared by every command that describes a job (plan, explain, submit, bench, ...):
// they are read into a JobFlags, then merged over the job file and the part file into one
// v1::JobSpec. Precedence: flag > job file > part file (a part on the command line replaces the
// job file's part). Validation happens later, in ResolveJob (proto/convert.h), so every command
// reports the same field-named errors.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "client/dxf_part.h"
#include "proto/convert.h"

namespace tolgrasp::cli {

struct JobFlags {
  std::string part_path;  // PART.json or PART.dxf (positional); empty: the job file's part
  DxfFlags dxf;           // --layer, --chord-tolerance, --join-tolerance, --unit (.dxf PART)
  std::string job_path;   // --job JOB.json

  std::optional<std::uint64_t> perturbations;  // --perturbations N (clears the job's schedule)
  std::optional<std::uint64_t> seed;           // --seed
  std::optional<double> density;               // --density rho
  std::optional<std::uint32_t> angle_count;    // --angles |Phi|
  std::optional<double> angle_range;           // --angle-range degrees
  std::optional<double> filter;                // --filter d_C (fraction of r_max)
  std::optional<double> gripper_width;         // --gripper-width (part units)
  std::optional<double> friction;              // --friction mu
  std::string model;                           // --model default|paper (JobSpec.model)
  std::optional<double> vertex_sigma;          // --vertex-sigma (part units)
  std::optional<double> com_sigma;             // --com-sigma (part units)
  std::string tolerance_preset;                // --tolerance-preset paper|none
  std::optional<double> sigma_scale;           // --sigma-scale (Tolerance.scale)
  std::string iso2768;                         // --iso2768 f|m|c|v (Tolerance.iso2768)
  std::optional<double> profile_tolerance;     // --profile-tolerance T (part units)
  bool com_at_centroid = false;                // --com-at-centroid
  std::vector<std::uint64_t> rounds;           // --rounds 20,480 (perturbations_per_round)
  std::optional<double> keep_fraction;         // --keep-fraction
  std::optional<double> confidence;            // --confidence
  bool converge = false;                       // --converge
  std::optional<std::uint32_t> converge_window;     // --converge-window
  std::optional<double> converge_tolerance;         // --converge-tolerance
  // Signed so that a negative value is reported with its field name, not as a parse error.
  std::optional<std::int64_t> check_every;     // --check-every (convergence.check_every)
  std::optional<std::int64_t> confirm;         // --confirm C (confirmation.perturbations)
  std::optional<std::int64_t> confirm_top;     // --confirm-top K (confirmation.top)
  // Bandit schedules (JobSpec.bandit): --schedule rounds|thompson|lucb|top-two and its options.
  std::string schedule;                        // --schedule
  std::optional<std::int64_t> bandit_batch;    // --batch (bandit.batch)
  std::optional<std::int64_t> bandit_block;    // --block (bandit.block)
  std::optional<std::int64_t> bandit_initial;  // --warmup (bandit.initial)
  std::optional<double> bandit_delta;          // --delta (bandit.delta)
  std::optional<double> bandit_epsilon;        // --epsilon (bandit.epsilon)
  std::optional<double> bandit_epsilon_relative;  // --epsilon-relative (bandit.epsilon_relative)
  std::string bandit_bound;                    // --bound (bandit.bound)
  std::string bandit_exploration;              // --exploration (bandit.exploration)
  std::optional<std::uint64_t> bandit_max_evaluations;  // --max-evaluations
  bool trace = false;  // set by commands whose --trace FILE asks for JobSpec.trace
  // --verbose: BuildJobSpec prints what it did to the inputs (a closing duplicate dropped,
  // collinear vertices merged, a DXF's holes ignored) as "tolgrasp: note: ..." on stderr.
  bool verbose = false;
};

// Registers PART (positional, optional) and every job flag above on `command`.
// `flags` must outlive parsing.
void AddJobFlags(CLI::App* command, JobFlags* flags);

// Reads the files named in `flags` and applies the flags. Throws UsageError (exit 2) with
// "<path or field>: <problem>, got <value>" for an unreadable file, bad JSON, a missing part,
// or an unknown --tolerance-preset. Does not validate values (ResolveJob does). With
// `flags.verbose`, prints PartNotes (proto/convert.h) to stderr.
v1::JobSpec BuildJobSpec(const JobFlags& flags);

// ResolveJob, throwing UsageError with its message on any error.
ResolvedJob ResolveOrThrow(const v1::JobSpec& spec, const JobLimits& limits = {});

// Number of threads for local work: `requested` if > 0, else hardware_concurrency (>= 1).
int LocalThreads(int requested);

}  // namespace tolgrasp::cli
