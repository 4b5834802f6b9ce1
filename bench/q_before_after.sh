#!/bin/sh
# Q before and after a rule change on the example parts, for both models (issue 7, docs/model.md
# "Rule 2b"): Q* and the mean Q over the candidates, per part and job.
#   bench/q_before_after.sh BEFORE AFTER [N] [OUTDIR]
# BEFORE, AFTER: tolgrasp binaries; N perturbations (default 200); jobs config1 and config3.
set -eu
before=$1
after=$2
n=${3:-200}
out=${4:-out/q_before_after}
mkdir -p "$out"
for job in config1 config3; do
  for part in examples/parts/*.json; do
    name=$(basename "$part" .json)
    for model in default paper; do
      "$before" plan "$part" --job "examples/jobs/$job.json" --model "$model" -n "$n" -q \
        --out "$out/$name.$job.$model.before.json"
      "$after" plan "$part" --job "examples/jobs/$job.json" --model "$model" -n "$n" -q \
        --out "$out/$name.$job.$model.after.json"
    done
  done
done
python3 - "$out" "$n" <<'PY'
import json, sys, glob, os
out, n = sys.argv[1], int(sys.argv[2])
def load(name, job, model, when):
    r = json.load(open(os.path.join(out, f"{name}.{job}.{model}.{when}.json")))
    q = [float(c.get("q", 0)) for c in r["candidates"]]
    return r.get("q_star", 0), sum(q) / max(len(q), 1), q
parts = sorted({os.path.basename(f).split(".")[0] for f in glob.glob(os.path.join(out, "*.json"))})
for job in ("config1", "config3"):
    print(f"\n{job} ({n} perturbations): Q* and mean Q over the candidates, before -> after")
    print("| part | candidates | default Q* | default mean Q | changed | paper Q* | paper mean Q | changed |")
    print("|---|---|---|---|---|---|---|---|")
    for p in parts:
        cells = []
        for model in ("default", "paper"):
            bs, bm, bq = load(p, job, model, "before")
            as_, am, aq = load(p, job, model, "after")
            ch = sum(1 for x, y in zip(bq, aq) if x != y)
            cells += [f"{bs:.3f} -> {as_:.3f}", f"{bm:.3f} -> {am:.3f}", str(ch)]
        print(f"| {p} | {len(bq)} | " + " | ".join(cells) + " |")
PY
