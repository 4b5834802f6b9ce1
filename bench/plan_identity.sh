#!/usr/bin/env bash
# Whole-plan identity check for issue 9 section 2 (boundary boxes for f_C and the push): plans every example
# part (examples/parts/*.json and examples/parts/extra/*.json) at configurations 1 and 3
# (examples/jobs/config1.json, config3.json), with --model default and --model paper, with a
# reference binary (e.g. main's build) and a candidate binary, and compares the successes and
# trials of every candidate, the evaluations and the rejected count. The example parts have
# fewer than 24 vertices (BoundaryBoxes::kMinVertices: the walks run), so MPEG-7-like
# silhouettes of 40, 100, 250 and 1,000 vertices (the generator of bench/mechanics_bench.cc,
# sigma 0.2% of r_max) are planned too. Prints one line per plan and exits 1 on any difference.
# Usage: bench/plan_identity.sh REFERENCE_TOLGRASP CANDIDATE_TOLGRASP [THREADS]
set -euo pipefail
cd "$(dirname "$0")/.."
ref="$1"
new="$2"
threads="${3:-2}"
[ -d examples/parts/extra ] || python3 bench/make_extra_parts.py examples/parts/extra
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
python3 - "$out" <<'PY'
import json, math, random, sys
for n in (40, 100, 250, 1000):
    rng = random.Random(1009 * n)
    amp = {k: (0.05 + 0.25 * rng.random()) / k for k in range(2, 7)}
    phase = {k: 2 * math.pi * rng.random() for k in range(2, 7)}
    v = []
    for i in range(n):
        t = 2 * math.pi * (i + 0.3 * rng.random()) / n
        r = 50 * (1 + sum(amp[k] * math.cos(k * t + phase[k]) for k in amp)) * (1 + 0.01 * (rng.random() - 0.5))
        v.append({"x": r * math.cos(t), "y": r * math.sin(t)})
    part = {"name": f"silhouette_{n}", "unit": "mm", "vertices": v,
            "tolerance": {"vertex_sigma": 0.1, "com_sigma": 0.1}}
    json.dump(part, open(f"{sys.argv[1]}/silhouette_{n}.json", "w"))
PY
status=0
for part in examples/parts/*.json examples/parts/extra/*.json "$out"/silhouette_*.json; do
  name=$(basename "$part" .json)
  for config in config1 config3; do
    for model in default paper; do
      "$ref" plan "$part" --job "examples/jobs/$config.json" --model "$model" \
        --threads "$threads" --quiet --out "$out/ref.json" > /dev/null
      "$new" plan "$part" --job "examples/jobs/$config.json" --model "$model" \
        --threads "$threads" --quiet --out "$out/new.json" > /dev/null
      if ! python3 - "$out/ref.json" "$out/new.json" "$name" "$config" "$model" <<'PY'
import json, sys
ref, new = (json.load(open(p)) for p in sys.argv[1:3])
label = " ".join(sys.argv[3:6])
def counts(r):
    return [(c.get("successes", "0"), c.get("trials", "0")) for c in r["candidates"]]
same = (counts(ref) == counts(new) and ref.get("evaluations") == new.get("evaluations")
        and ref.get("perturbations_rejected") == new.get("perturbations_rejected"))
print(f"{'same' if same else 'DIFFERENT'}: {label}: {len(ref['candidates'])} candidates, "
      f"{ref.get('evaluations')} evaluations, Q* {ref.get('q_star')} / {new.get('q_star')}")
sys.exit(0 if same else 1)
PY
      then
        status=1
      fi
    done
  done
done
exit $status
