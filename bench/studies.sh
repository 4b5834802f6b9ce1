#!/usr/bin/env bash
# Reproduces every study table and figure of docs/results.md ("The paper's analyses"): on every
# example part at the paper's configuration 1 (examples/jobs/config1.json: d_C 0, rho 1.5,
# |Phi| 5, N 500) it runs
#   tolgrasp bound --best --quality 0.9   (tolerance bounds at rho 4 as in the paper's Fig. 11;
#                                          Fig. 12 plots for the Fig. 11 parts)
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
  # The paper's tolerance tests (Fig. 11) use rho = 4 with d_C = 0 and |Phi| = 5.
  "$bin" bound "$f" --job "$job" --density 4 --quality 0.9 --best --quiet --out "$out/bound_$p.json" \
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

print("\n### Tolerance bounds (Q >= 0.9 for g*; d_C 0, rho 4, |Phi| 5, N 500)\n")
print("| part | g* | Q at own | near_edge max sigma (x own) | other | com | all | all, re-planned | plans | evaluations | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for p in parts:
    r = load("bound", p)
    cells = {}
    for g in r["groups"]:
        own = g["own_sigma"]
        s = f(g["max_sigma"]) + ("+" if not g["reached"] else "")
        cells[g["group"]] = f"{s} ({g['max_sigma'] / own:.2f}x)" if own > 0 else s
        if not g["attainable"]:
            cells[g["group"]] = "n/a" if g["note"].startswith("not applicable") else "below at 0"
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

# Table I of the paper (parts A-L of its Fig. 7, MATLAB R2013a on 4 cores at 3.4 GHz):
# (part, Q*, runtime s, d_C, rho, |Phi|).
paper = [l.split() for l in """A 86.0 47.6 0.03 1.5 5|A 91.3 102.9 0.03 5 5|A 92.3 569.4 0 20 9|A 92.7 48.8 0 1.5 5|B 65.9 19.4 0.09 1.5 5|B 80.6 32.7 0.03 1.5 5|B 80.6 38.3 0.09 3 5|B 85.7 34.8 0 1.5 5|C 76.6 40.4 0.06 1.5 5|C 85.0 31.5 0.09 1.5 5|C 89.1 110.8 0.09 7.5 5|C 90.0 156.5 0 5 5|D 93.2 27.3 0.09 1.5 5|D 97.3 40.9 0.09 3 5|D 98.2 75.8 0.03 7.5 5|D 98.3 219.6 0.06 15 9|E 88.4 28.1 0.09 1.5 5|E 95.6 42.4 0.06 1.5 5|E 98.1 47.4 0.03 1.5 5|E 100.0 71.4 0 3 5|F 94.9 83.0 0 3 5|F 97.3 37.2 0.09 1.5 5|F 98.2 55.2 0.03 1.5 5|F 99.0 281.5 0.03 7.5 9|G 5.2 15.5 0.09 1.5 5|G 7.8 16.8 0.06 1.5 5|G 9.5 32.5 0.09 3 5|G 12.2 61.7 0 3 5|G 12.4 98.8 0.06 5 9|G 15.2 102.2 0.09 7.5 9|G 17.1 184.6 0.06 15 9|H 77.8 30.3 0.09 1.5 5|H 93.2 78.5 0.03 5 5|H 94.0 236.7 0.06 15 9|I 81.1 35.9 0.09 1.5 5|I 98.0 57.5 0.06 1.5 5|I 99.0 118.4 0 1.5 5|I 99.0 1550.4 0 20 9|J 100.0 14.7 0 1.5 5|J 100.0 125.3 0.03 20 9|K 52.0 12.6 0 1.5 5|K 72.2 12.1 0.09 1.5 5|K 83.6 21.9 0 3 5|K 99.0 37.0 0.09 7.5 5|K 99.5 99.9 0.06 15 9|K 100.0 123.4 0 20 9|L 90.6 16.6 0.09 1.5 5|L 90.9 35.5 0 5 5|L 91.0 146.2 0 20 9|L 95.2 17.0 0 1.5 5""".split("|")]
configs = sorted({(float(r[3]), float(r[4]), int(r[5])) for r in paper})
print("\n### Table I configurations: the paper's MATLAB times next to ours (means over parts)\n")
print("| d_C | rho | \\|Phi\\| | paper: rows | paper: mean Q* | paper: mean runtime (s) | ours: parts | ours: mean Q* | ours: mean runtime (s) | speed-up |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (dc, rho, phi) in configs:
    rows = [r for r in paper if (float(r[3]), float(r[4]), int(r[5])) == (dc, rho, phi)]
    pq = sum(float(r[1]) for r in rows) / len(rows)
    pt = sum(float(r[2]) for r in rows) / len(rows)
    ours = [r for p in parts for r in load("sweep", p)["rows"]
            if abs(r["filter"] - dc) < 1e-12 and abs(r["density"] - rho) < 1e-12 and r["angles"] == phi]
    oq = sum(r["q_star"] for r in ours) / len(ours)
    ot = sum(r["wall_time_seconds"] for r in ours) / len(ours)
    print(f"| {dc:g} | {rho:g} | {phi} | {len(rows)} | {pq:.1f} | {pt:.1f} | {len(ours)} | {100*oq:.1f} | {ot:.4f} | {pt/ot:,.0f}x |")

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
