#!/usr/bin/env bash
# Fig. 10 and the winner's curse, on every example part (docs/results.md, "Convergence" and
# "Honest statistics after selection"):
#   1. tolgrasp plan --trace at configuration 1 (N = 500, blocks of 10): Q* and g* after every
#      block; where g* settles; Q* at 100 against 500. Figures for the Fig. 11 parts.
#   2. The adaptive schedule of examples/jobs/adaptive.json (rho 5, |Phi| 9, rounds 20,480,
#      keep 0.1) on 20 seeds per part: the selection-time Q* and the confirmed Q* (500 fresh
#      perturbations) of g*, each against g*'s "true" Q estimated on 20 000 further
#      perturbations of another seed.
# Usage: bench/selection.sh [BUILD_DIR]   (default build/release). Writes out/selection/.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
bin="$build/client/tolgrasp"
out=out/selection
mkdir -p "$out" docs/images
parts=(rectangle convex_vertex three_vertex thin_rectangle l_bracket t_bracket u_channel
       z_bracket gusseted_bracket notched_plate)
for p in "${parts[@]}"; do
  "$bin" plan "examples/parts/$p.json" --job examples/jobs/config1.json --trace "$out/trace_$p.csv" \
    --out "$out/trace_$p.json" --quiet
done
for p in rectangle thin_rectangle; do
  "$bin" render "$out/trace_$p.json" --trace --png "docs/images/trace_$p.png"
done
for p in "${parts[@]}"; do
  for seed in $(seq 1 20); do
    "$bin" plan "examples/parts/$p.json" --job examples/jobs/adaptive.json --seed "$seed" \
      --out "$out/adaptive_${p}_$seed.json" --quiet
    # g* alone on 20 000 perturbations of an unrelated seed: its Q to within +-0.005.
    python3 - "$out/adaptive_${p}_$seed.json" "$out/truth_job_${p}_$seed.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
job = r["job"]
job["grasps"] = [r["candidates"][int(r["best"])]["pose"]]
job.pop("perturbations_per_round", None)
job["perturbations"] = 20000
job["seed"] = str(1000003 + int(job["seed"]))
json.dump(job, open(sys.argv[2], "w"))
PY
    "$bin" plan --job "$out/truth_job_${p}_$seed.json" --out "$out/truth_${p}_$seed.json" --quiet
  done
done

python3 - "$out" "${parts[@]}" <<'PY'
import json, sys
out, parts = sys.argv[1], sys.argv[2:]
print("\n### Convergence of Q* (Fig. 10; config 1, N = 500, blocks of 10)\n")
print("| part | g* settles after | g* | Q* at 100 | Q* at 500 | \\|Q*(100) - Q*(500)\\| / Q*(500) | max over n >= 100 of \\|Q*(n) - Q*(500)\\| / Q*(500) |")
print("|---|---|---|---|---|---|---|")
for p in parts:
    r = json.load(open(f"{out}/trace_{p}.json"))
    t = {int(x["perturbations"]): x for x in r["trace"]}
    last = t[500]["q_star"]
    rel = lambda q: abs(q - last) / last if last > 0 else 0.0
    worst = max(rel(x["q_star"]) for n, x in t.items() if n >= 100)
    print(f"| {p} | {r['settled_at']} | {r['best']} | {t[100]['q_star']:.3f} | {last:.3f} | {100*rel(t[100]['q_star']):.1f}% | {100*worst:.1f}% |")

print("\n### Selection bias of the adaptive schedule and its confirmation (20 seeds per part)\n")
print("| part | mean selection Q* / true Q | max | mean confirmed Q* / true Q | max | min | worst true Q of g* / best true Q over seeds |")
print("|---|---|---|---|---|---|---|")
all_sel, all_conf = [], []
for p in parts:
    sel, conf, truth = [], [], []
    for seed in range(1, 21):
        r = json.load(open(f"{out}/adaptive_{p}_{seed}.json"))
        q = json.load(open(f"{out}/truth_{p}_{seed}.json"))["candidates"][0]["q"]
        truth.append(q)
        if q > 0:
            sel.append(r["q_star_selection"] / q); conf.append(r["q_star"] / q)
    all_sel += sel; all_conf += conf
    m = lambda xs: sum(xs) / len(xs) if xs else float("nan")
    print(f"| {p} | {m(sel):.3f} | {max(sel):.3f} | {m(conf):.3f} | {max(conf):.3f} | {min(conf):.3f} | {min(truth)/max(truth):.3f} |")
m = lambda xs: sum(xs) / len(xs)
print(f"| **all** | **{m(all_sel):.3f}** | {max(all_sel):.3f} | **{m(all_conf):.3f}** | {max(all_conf):.3f} | {min(all_conf):.3f} | |")
PY
