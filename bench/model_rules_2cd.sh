#!/bin/sh
# Effect of rules 2c (tilted sticking) and 2d (two-support pivot end) of issue 7 on the
# example parts, for config 1 and config 3: Q* and the Q of the top 3 grasps (by the BEFORE
# ranking) for the code before the change (BEFORE, a tolgrasp binary built from main), the
# default model and the paper model (AFTER), and the number of candidates whose success count
# changes. Prints the table of docs/results.md ("Rules 2c and 2d").
#   bench/model_rules_2cd.sh BEFORE AFTER [OUTDIR]
# A BEFORE result already in OUTDIR is reused (delete OUTDIR to recompute it).
set -eu
before=$1
after=$2
out=${3:-out/model_rules_2cd}
for job in config1 config3; do
  mkdir -p "$out/$job"
  for part in examples/parts/*.json; do
    name=$(basename "$part" .json)
    for model in default paper; do
      f="$out/$job/$name.before_$model.json"
      [ -s "$f" ] || "$before" plan "$part" --job "examples/jobs/$job.json" --model "$model" --out "$f" -q
      "$after" plan "$part" --job "examples/jobs/$job.json" --model "$model" --out "$out/$job/$name.after_$model.json" -q
    done
  done
done
python3 - "$out" <<'PY'
import json, sys, glob, os
out = sys.argv[1]
def load(path):
    r = json.load(open(path))
    s = [int(c.get("successes", 0)) for c in r["candidates"]]
    t = [int(c.get("trials", 0)) for c in r["candidates"]]
    return r, s, t
print("| job | part | model | Q* before | Q* after | top-3 Q before | top-3 Q after | candidates changed |")
print("|---|---|---|---|---|---|---|---|")
for job in ("config1", "config3"):
    for f in sorted(glob.glob(os.path.join(out, job, "*.before_default.json"))):
        name = os.path.basename(f)[:-len(".before_default.json")]
        for model in ("default", "paper"):
            rb, sb, tb = load(os.path.join(out, job, f"{name}.before_{model}.json"))
            ra, sa, ta = load(os.path.join(out, job, f"{name}.after_{model}.json"))
            top = sorted(range(len(sb)), key=lambda i: (-sb[i], i))[:3]
            q = lambda s, t, i: s[i] / t[i] if t[i] else 0.0
            qb = " ".join(f"{q(sb, tb, i):.3f}" for i in top)
            qa = " ".join(f"{q(sa, ta, i):.3f}" for i in top)
            changed = sum(1 for x, y in zip(sb, sa) if x != y)
            print(f"| {job} | {name} | {model} | {rb['q_star']:.3f} | {ra['q_star']:.3f} | "
                  f"{qb} | {qa} | {changed} of {len(sb)} |")
PY
