#!/usr/bin/env bash
# Timed `tolgrasp plan` on every example part at the paper's configurations 1 and 3
# (examples/jobs/config1.json, config3.json; 500 perturbations each), on all local cores.
# Prints one Markdown table row per (part, configuration): candidates, grasp evaluations,
# the plan's own wall time (Monte Carlo only), the whole process's wall time (start-up, file
# parsing, candidate generation and output included), evaluations per second per core, Q*.
# Usage: bench/plan_timing.sh [BUILD_DIR] [THREADS]   (defaults: build/release, nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
threads="${2:-$(nproc)}"
bin="$build/client/tolgrasp"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| part | config | vertices | candidates | evaluations | plan wall (s) | process wall (s) | evals/s/core | Q* |"
echo "|---|---|---|---|---|---|---|---|---|"
for part in examples/parts/*.json; do
  name=$(basename "$part" .json)
  for config in config1 config3; do
    start=$(date +%s.%N)
    "$bin" plan "$part" --job "examples/jobs/$config.json" --threads "$threads" --quiet \
      --out "$out/r.json" > /dev/null
    end=$(date +%s.%N)
    python3 - "$out/r.json" "$name" "$config" "$start" "$end" "$threads" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
name, config, start, end, threads = sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
ev = int(r["evaluations"])
wall = r["wall_time_seconds"]
verts = len(r["job"]["part"]["vertices"])
print(f"| {name} | {config[-1]} | {verts} | {len(r['candidates'])} | {ev:,} | {wall:.3f} | "
      f"{end - start:.3f} | {ev / wall / threads / 1e6:.1f} M | {r['q_star']:.3f} |")
PY
  done
done
