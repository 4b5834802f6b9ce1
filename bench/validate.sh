#!/usr/bin/env bash
# Physics-engine validation of the model on the example parts and the extra outlines
# (docs/results.md "Validation in MuJoCo"). Usage:
#   bench/validate.sh [OUT_DIR] [PAIRS] [GRASPS] [TRIALS] [MODEL] [SUCCESS_PAIRS]
# (SUCCESS_PAIRS: extra pairs drawn from the model's successes only, validate --success-pairs;
# VALIDATE_FLAGS: extra validate options, e.g. "--sim-segments 40" for a fidelity probe.)
# Writes OUT_DIR/<part>.json (ValidateResult) and OUT_DIR/summary.tsv; prints the table.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/validate}
pairs=${2:-24}
grasps=${3:-2}
trials=${4:-5}
model=${5:-default}
success_pairs=${6:-0}
bin=${TOLGRASP:-build/ci/client/tolgrasp}
mkdir -p "$out"
python3 bench/make_extra_parts.py examples/parts/extra >/dev/null
printf "part\tpairs\tmodel_succ\toptimistic\toptimistic_rate\tmodel_fail\tpessimistic\tpessimistic_rate\tgrasps_within\n" > "$out/summary.tsv"
for part in examples/parts/*.json examples/parts/extra/*.json; do
  name=$(basename "$part" .json)
  "$bin" validate "$part" --model "$model" --pairs "$pairs" --success-pairs "$success_pairs" --grasps "$grasps" --grasp-trials "$trials" \
    --sample-perturbations 50 --q-perturbations 200 --quiet ${VALIDATE_FLAGS:-} -o "$out/$name.json"
  python3 - "$out/$name.json" "$name" >> "$out/summary.tsv" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); t = r["total"]
g = r.get("grasps", [])
print("\t".join(map(str, [sys.argv[2], r["pairs"], r["model_successes"], t["model_success_sim_failure"],
      round(r["optimistic_rate"], 3), r["model_failures"], t["model_failure_sim_success"],
      round(r["pessimistic_rate"], 3), f'{sum(x["q_within"] for x in g)}/{len(g)}'])))
PY
done
column -t "$out/summary.tsv"
