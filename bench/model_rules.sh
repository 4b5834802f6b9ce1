#!/bin/sh
# Effect of the rule changes of issue 7 (2a, 2b, 2e) on the example parts: Q* and the number of
# candidates whose Q changes, for the code before the change (BEFORE, a tolgrasp binary built
# from main), the default model and the paper model (AFTER). Prints the table of docs/model.md.
#   bench/model_rules.sh BEFORE AFTER [JOB] [OUTDIR]
set -eu
before=$1
after=$2
job=${3:-examples/jobs/config3.json}
out=${4:-out/model_rules}
mkdir -p "$out"
for part in examples/parts/*.json; do
  name=$(basename "$part" .json)
  "$before" plan "$part" --job "$job" --out "$out/$name.before.json" -q
  "$after" plan "$part" --job "$job" --out "$out/$name.default.json" -q
  "$after" plan "$part" --job "$job" --model paper --out "$out/$name.paper.json" -q
done
python3 - "$out" <<'PY'
import json, sys, glob, os
out = sys.argv[1]
print("| part | Q* before | Q* default | Q* paper | Q changed: default vs before | paper vs before | default vs paper |")
print("|---|---|---|---|---|---|---|")
for f in sorted(glob.glob(os.path.join(out, "*.before.json"))):
    name = os.path.basename(f)[:-len(".before.json")]
    r = {m: json.load(open(os.path.join(out, f"{name}.{m}.json"))) for m in ("before", "default", "paper")}
    q = {m: [c.get("successes", 0) for c in r[m]["candidates"]] for m in r}
    def changed(a, b):
        return sum(1 for x, y in zip(q[a], q[b]) if x != y)
    up = lambda a, b: sum(1 for x, y in zip(q[a], q[b]) if x > y)
    n = len(q["before"])
    print(f"| {name} | {r['before']['q_star']:.3f} | {r['default']['q_star']:.3f} | "
          f"{r['paper']['q_star']:.3f} | {changed('default','before')} ({up('default','before')} up) | "
          f"{changed('paper','before')} ({up('paper','before')} up) | {changed('default','paper')} of {n} |")
PY
