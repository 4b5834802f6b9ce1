#!/usr/bin/env bash
# Issue 10 section 6: speedup to hundreds of nodes (docs/results.md, "Simulated speedup to 500
# nodes"). Three steps, each printed as it runs:
#   1. measured: bench scale --local on 1 and 2 single-threaded workers (this machine has 2 cores)
#   2. validation: bench simulate of the same runs (this machine's parameters: no added
#      straggler tail, no start-up, no backups, as bench scale --local runs its coordinator),
#      --compare against step 1's CSV: the prediction error per (nodes, mode)
#   2b. the same for 3, 4 and 8 workers on 2 cores, simulated with time dilation (--cores 2)
#   3. prediction: bench simulate to 500 nodes with the cloud parameters (Table II straggler
#      fit, 41.6 s start-up): the paper's regime (its workload, its compute per perturbation),
#      with the paper's start-up spread, and this code's own speed on a 400 times larger job;
#      CSV into OUT_DIR, SVG into docs/images/.
# Usage: bench/simulate.sh [BUILD_DIR] [OUT_DIR]   (defaults: build/ci, a temp dir)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/ci}"
out="${2:-$(mktemp -d)}"
bin="$build/client/tolgrasp"
mkdir -p "$out"
job=(examples/parts/l_bracket.json --perturbations 30000 --density 20 --angles 15)

echo "== 1. measured (bench scale --local, 1 and 2 workers)"
"$bin" bench scale --local --nodes 1,2 --mode both --shards-per-node 4 "${job[@]}" \
  --repeats 3 --quiet --csv "$out/scale.csv"

echo "== 2. simulated, same runs, compared"
"$bin" bench simulate --nodes 2 --mode both --shards-per-node 4 "${job[@]}" --repeats 3 \
  --straggler none --no-backups --startup-s 0 --quiet --compare "$out/scale.csv" \
  --out "$out/validate.csv" 2> "$out/validate.log"

echo "== 2b. time dilation: 3, 4 and 8 single-threaded workers on this machine's 2 cores"
"$bin" bench scale --local --nodes 3,4,8 --mode sync --shards-per-node 4 "${job[@]}" \
  --repeats 3 --quiet --csv "$out/scale_dilated.csv"
"$bin" bench simulate --nodes 3,4,8 --mode sync --shards-per-node 4 "${job[@]}" --repeats 3 \
  --straggler none --no-backups --startup-s 0 --cores 2 --quiet \
  --compare "$out/scale_dilated.csv" --out "$out/validate_dilated.csv" 2> "$out/validate_dilated.log"

echo "== 3a. predicted to 500 nodes, the paper's regime: Table II's workload (config 3, 500"
echo "   perturbations) with the compute scaled to the paper's MATLAB 20.48 s per perturbation"
echo "   (Table II, config 3, 10 nodes: 1023.9 s for 50), no backups (the paper had none)"
"$bin" bench simulate --nodes 10,25,50,100,250,500 --mode sync,first-k \
  examples/parts/l_bracket.json --job examples/jobs/config3.json \
  --seconds-per-perturbation 20.48 --rpc-timeout-s 1000000 --no-backups --quiet \
  --out "$out/simulate_paper.csv" --svg docs/images/simulate_paper_regime.svg 2> "$out/sim_a.log"

echo "== 3b. the same with the start-up spread the paper saw (41.6 s to 133 s)"
"$bin" bench simulate --nodes 10,25,50,100,250,500 --mode sync,first-k \
  examples/parts/l_bracket.json --job examples/jobs/config3.json \
  --seconds-per-perturbation 20.48 --rpc-timeout-s 1000000 --no-backups --startup-spread-s 91.4 \
  --quiet --out "$out/simulate_paper_spread.csv" 2> "$out/sim_b.log"

echo "== 3c. predicted to 500 nodes at this code's own speed: 200 000 perturbations (config 3),"
echo "   the coordinator's defaults (backups on)"
"$bin" bench simulate --nodes 10,25,50,100,250,500 --mode sync,first-k \
  examples/parts/l_bracket.json --job examples/jobs/config3.json --perturbations 200000 \
  --quiet --out "$out/simulate_200k.csv" --svg docs/images/simulate_200k.svg 2> "$out/sim_c.log"
echo "outputs in $out"
