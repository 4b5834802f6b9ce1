#!/usr/bin/env bash
# Reproduces every study table and figure of docs/results.md ("The paper's analyses"): on every
# example part at the paper's configuration 1 (examples/jobs/config1.json: d_C 0, rho 1.5,
# |Phi| 5, N 500) it runs
#   tolgrasp bound --best --quality 0.9   (tolerance bounds, Fig. 12 plots for the Fig. 11 parts)
#   tolgrasp compare                      (nominal vs toleranced)
#   tolgrasp sweep                        (Table I grid: d_C 0..0.09, rho 1.5..20, |Phi| 5, 9, 15)
#   tolgrasp tradeoff                     (Figs. 14-15 on every part, 3 seeds)
# and prints the Markdown tables. Results go to out/studies/, the figures the docs show to
# docs/images/. Usage: bench/studies.sh [BUILD_DIR] [--coordinator ADDR]
# (default build/release; with --coordinator every study's jobs run on that cluster).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
shift || true
remote=("$@")
bin="$build/client/tolgrasp"
out=out/studies
mkdir -p "$out" docs/images
job=examples/jobs/config1.json
parts=(rectangle convex_vertex three_vertex thin_rectangle l_bracket t_bracket u_channel
       z_bracket gusseted_bracket notched_plate)
fig11=" rectangle convex_vertex three_vertex thin_rectangle "

for p in "${parts[@]}"; do
  f=examples/parts/$p.json
  plot=()
  if [[ "$fig11" == *" $p "* ]]; then plot=(--png "docs/images/bound_$p.png"); fi
  "$bin" bound "$f" --job "$job" --quality 0.9 --best --quiet --out "$out/bound_$p.json" \
    --csv "$out/bound_$p.csv" --svg "$out/bound_$p.svg" "${plot[@]}" "${remote[@]}"
  "$bin" compare "$f" --job "$job" --quiet --out "$out/compare_$p.json" \
    --csv "$out/compare_$p.csv" --svg "$out/compare_$p.svg" "${remote[@]}"
  "$bin" sweep "$f" --job "$job" --filter 0,0.03,0.06,0.09 --density 1.5,3,5,7.5,10,15,20 \
    --angles 5,9,15 --quiet --out "$out/sweep_$p.json" --csv "$out/sweep_$p.csv" \
    --svg "$out/sweep_$p.svg" "${remote[@]}"
  "$bin" tradeoff "$f" --job "$job" --first-round 1,2,5,10,20 \
    --keep-fraction 0.0015,0.01,0.05,0.1,0.2 --seeds 3 --quiet --out "$out/tradeoff_$p.json" \
    --csv "$out/tradeoff_$p.csv" --svg "$out/tradeoff_$p.svg" "${remote[@]}"
done
"$bin" compare examples/parts/u_channel.json --job "$job" --quiet --png docs/images/compare_u_channel.png "${remote[@]}"
"$bin" sweep examples/parts/l_bracket.json --job "$job" --filter 0,0.03,0.06,0.09 \
  --density 1.5,3,5,7.5,10,15,20 --angles 5,9,15 --quiet --png docs/images/sweep_l_bracket.png "${remote[@]}"
"$bin" tradeoff examples/parts/t_bracket.json --job "$job" --seeds 3 --quiet \
  --png docs/images/tradeoff_t_bracket.png "${remote[@]}"

python3 - "$out" "${parts[@]}" <<'PY'
import json, sys
out, parts = sys.argv[1], sys.argv[2:]
load = lambda kind, p: json.load(open(f"{out}/{kind}_{p}.json"))
f = lambda x, d=3: f"{x:.{d}f}"

print("\n### Tolerance bounds (Q >= 0.9 for g*, config 1)\n")
print("| part | g* | Q at own | near_edge max sigma (x own) | other | com | all | all, re-planned | plans | evaluations | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for p in parts:
    r = load("bound", p)
    cells = {}
    for g in r["groups"]:
        own = g["own_sigma"]
        s = f(g["max_sigma"]) + ("+" if not g["reached"] else "")
        cells[g["group"]] = f"{s} ({g['max_sigma'] / own:.2f}x)" if own > 0 else s
        if g["group"] == "all" and "replanned_max_sigma" in g:
            cells["re"] = f"{f(g['replanned_max_sigma'])} ({g['replanned_max_sigma'] / own:.2f}x)"
    print(f"| {p} | {r['grasp']} | {f(r['q_own'])} | {cells.get('near_edge','-')} | {cells.get('other','-')} | "
          f"{cells.get('com','-')} | {cells.get('all','-')} | {cells.get('re','-')} | {r['jobs']} | {r['evaluations']} | {r['wall_time_seconds']:.2f} |")

print("\n### Nominal vs toleranced planning (config 1, N = 500)\n")
print("| part | vertices | tied on nominal | nominal g* Q | Q* | drop | median tied Q (drop) | worst tied Q (drop) | nominal g* = robust g* | tied that are a robust best |")
print("|---|---|---|---|---|---|---|---|---|---|")
drops, medians, fracs, same, ratio = [], [], [], [], []
for p in parts:
    r = load("compare", p)
    drops.append(r["drop"]); medians.append(r["drop_median"]); fracs.append(r["tied_robust_best_fraction"])
    same.append(1 if r["nominal_best_is_robust_best"] else 0)
    ratio.append(r["tied_mean_q"] / r["robust_best"]["q"] if r["robust_best"]["q"] > 0 else 1)
    print(f"| {p} | {len(r['job']['part']['vertices'])} | {r['tied']} | {f(r['nominal_best']['q'])} | {f(r['robust_best']['q'])} | "
          f"{100*r['drop']:.1f}% | {f(r['tied_median_q'])} ({100*r['drop_median']:.1f}%) | {f(r['tied_worst_q'])} ({100*r['drop_worst']:.1f}%) | "
          f"{'yes' if r['nominal_best_is_robust_best'] else 'no'} | {100*r['tied_robust_best_fraction']:.0f}% |")
m = lambda xs: sum(xs) / len(xs)
print(f"| **mean** | | | | | **{100*m(drops):.1f}%** | ({100*m(medians):.1f}%) | | {100*m(same):.0f}% | **{100*m(fracs):.0f}%** |")
print(f"\nMean Q of the tied set as a fraction of Q*: {100*m(ratio):.0f}% (the paper: 58%).")

print("\n### Sensitivity sweep, Table I layout (config 1 base; 84 plans per part)\n")
print("| part | Q* | runtime (s) | d_C | rho | \\|Phi\\| | candidates |")
print("|---|---|---|---|---|---|---|")
for p in parts:
    rows = load("sweep", p)["rows"]
    picks = []
    base = [r for r in rows if r["filter"] == 0 and r["density"] == 1.5 and r["angles"] == 5][0]
    best = max(rows, key=lambda r: (r["q_star"], -r["wall_time_seconds"]))
    fastest_best = min([r for r in rows if r["q_star"] >= best["q_star"] - 1e-12], key=lambda r: r["wall_time_seconds"])
    worst = min(rows, key=lambda r: (r["q_star"], r["wall_time_seconds"]))
    slowest = max(rows, key=lambda r: r["wall_time_seconds"])
    for r in [worst, base, fastest_best, slowest]:
        if r not in picks: picks.append(r)
    for r in picks:
        print(f"| {p} | {100*r['q_star']:.1f} | {r['wall_time_seconds']:.3f} | {r['filter']:g} | {r['density']:g} | {r['angles']} | {r['candidates']} |")

print("\n### Adaptive trade-off (config 1, N = 500, 3 seeds; M_1 in {1,2,5,10,20}, R in {0.0015,0.01,0.05,0.1,0.2})\n")
print("| part | candidates | smallest eta_hat with expected Q_hat >= 0.9 (M_1, R) | smallest eta_hat with worst Q_hat = 1 (M_1, R) | worst Q_hat at M_1 = 1, R = 0.0015 |")
print("|---|---|---|---|---|")
for p in parts:
    r = load("tradeoff", p)
    cells = r["cells"]
    def smallest(pred):
        ok = [c for c in cells if pred(c)]
        if not ok: return "-"
        c = min(ok, key=lambda c: c["eta_hat_mean"])
        return f"{100*c['eta_hat_mean']:.1f}% ({c['first_round']}, {c['keep_fraction']:g})"
    corner = [c for c in cells if c["first_round"] == 1 and abs(c["keep_fraction"] - 0.0015) < 1e-12]
    print(f"| {p} | {r['candidates']} | {smallest(lambda c: c['q_hat_expected'] >= 0.9)} | {smallest(lambda c: c['q_hat_worst'] >= 1 - 1e-12)} | "
          f"{f(corner[0]['q_hat_worst']) if corner else '-'} |")
PY
