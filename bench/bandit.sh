#!/usr/bin/env bash
# Fewer evaluations for the same answer (issue 9 section 6; docs/results.md, "Bandit
# schedules"): on the 10 example parts and 10 generated star-shaped outlines, 5 seeds each,
# at configuration 1 (examples/jobs/config1.json: rho 1.5, |Phi| 5, N = 500):
#   1. the full run (every candidate on [0, N)) gives every candidate's full-run Q and Q*;
#   2. every setting of each schedule (the paper's rounds/keep-fraction grid, thompson with an
#      evaluation budget of m x |G_1|, lucb at an absolute epsilon, and lucb / thompson /
#      top-two with the relative stopping rule at 3%) is planned on the same job and seed; its
#      g*'s full-run Q over Q* is its quality;
#   3. per schedule, the best setting is the one of fewest mean evaluations whose worst-case
#      quality over all 100 instances is >= 0.97 (within 3% of Q*).
# Evaluations are the selection's (the confirmation, identical for every adaptive schedule,
# is off: --confirm 0). Usage: bench/bandit.sh [BUILD_DIR] [CONFIG]  (default build/release,
# examples/jobs/config1.json). Writes out/bandit/ (runs.csv, table.md). ~30 min on 2 cores.
# OUT=dir and PERTURBATIONS=N (default: the job's) override the output and N.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
config="${2:-examples/jobs/config1.json}"
out="${OUT:-out/bandit}"
mkdir -p "$out/parts" "$out/runs"
exec python3 - "$build/client/tolgrasp" "$config" "$out" "${PERTURBATIONS:-}" <<'PY'
import csv, json, math, os, random, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

bin, config, out, n_override = sys.argv[1:5]
seeds = [1, 2, 3, 4, 5]

parts = [f"examples/parts/{p}.json" for p in
         ["rectangle", "convex_vertex", "three_vertex", "thin_rectangle", "l_bracket",
          "t_bracket", "u_channel", "z_bracket", "gusseted_bracket", "notched_plate"]]
# 10 other outlines: star-shaped polygons r(theta) = 1 + sum_k a_k cos(k theta + phi_k),
# 12-36 vertices, 60 mm across, the example parts' tolerances. Seeded: the same every run.
for i in range(10):
    rng = random.Random(1000 + i)
    n = rng.randint(12, 36)
    harmonics = [(k, rng.uniform(0, 0.35 / k ** 0.5), rng.uniform(0, 2 * math.pi))
                 for k in range(2, 7)]
    pts = []
    for j in range(n):
        th = 2 * math.pi * j / n
        r = 1 + sum(a * math.cos(k * th + ph) for k, a, ph in harmonics)
        r = max(r, 0.3)
        pts.append({"x": round(30 * r * math.cos(th), 4), "y": round(30 * r * math.sin(th), 4)})
    path = f"{out}/parts/star_{i}.json"
    json.dump({"name": f"star_{i}", "unit": "mm", "vertices": pts,
               "tolerance": {"vertex_sigma": 0.8, "com_sigma": 1.5}}, open(path, "w"))
    parts.append(path)

# The paper's grid at N = 500; with PERTURBATIONS=N every round scales by N / 500.
scale = int(n_override) / 500 if n_override else 1
pruning = [(",".join(str(round(int(m) * scale)) for m in r.split(",")), k)
           for r in ["10,490", "20,480", "50,450", "5,45,450", "10,40,450", "20,80,400"]
           for k in [0.02, 0.05, 0.1, 0.2]]
budgets = [5, 12, 20]          # thompson: max evaluations = m x |G_1|
epsilons = [0.02, 0.15]        # lucb, absolute epsilon on population bounds
# The relative rule on the full run's Q (docs/model.md, "Bandit schedules"): --epsilon 0
# --epsilon-relative 0.03 is exactly the table's criterion (quality >= 0.97) with probability
# >= 1 - delta; (schedule, bound, delta).
relative = [("lucb", "population", 0.05), ("lucb", "full-run", 0.05), ("lucb", "full-run", 0.5),
            ("thompson", "full-run", 0.5), ("top-two", "full-run", 0.05),
            ("top-two", "full-run", 0.5)]

def plan(args, name):
    path = f"{out}/runs/{name}.json"
    if not os.path.exists(path):
        extra = ["--perturbations", n_override] if n_override and "--rounds" not in args else []
        subprocess.run(["nice", "-n", "10", bin, "plan", *args, *extra, "--job", config,
                        "--confirm", "0", "--quiet",
                        "--threads", "1", "--out", path + ".tmp"], check=True)
        os.replace(path + ".tmp", path)
    r = json.load(open(path))
    return int(r["best"]), int(r["evaluations"]), r

def instance(part, seed):
    stem = os.path.splitext(os.path.basename(part))[0]
    base = [part, "--seed", str(seed)]
    _, full_evals, full = plan(base, f"{stem}_{seed}_full")
    q = [float(c["q"]) for c in full["candidates"]]
    k = len(q)
    q_star = max(q)
    rows = [("full", f"N={n_override or 500}", full_evals, 1.0)]
    def add(method, setting, args, name):
        best, evals, _ = plan(base + args, f"{stem}_{seed}_{name}")
        rows.append((method, setting, evals, q[best] / q_star if q_star > 0 else 1.0))
    for r, keep in pruning:
        add("rounds", f"--rounds {r} --keep-fraction {keep}", ["--rounds", r, "--keep-fraction", str(keep)],
            f"rounds_{r.replace(',', '-')}_{keep}")
    for m in budgets:
        add("thompson", f"--max-evaluations {m}x|G_1|",
            ["--schedule", "thompson", "--max-evaluations", str(m * k)], f"thompson_{m}")
    for e in epsilons:
        add("lucb", f"--delta 0.05 --epsilon {e}", ["--schedule", "lucb", "--epsilon", str(e)],
            f"lucb_{e}")
    for sched, bound, delta in relative:
        add(sched, f"--bound {bound} --epsilon-relative 0.03 --epsilon 0 --delta {delta}",
            ["--schedule", sched, "--bound", bound, "--epsilon-relative", "0.03", "--epsilon", "0",
             "--delta", str(delta)], f"{sched}_rel_{bound}_{delta}")
    return [(stem, seed, k, q_star) + row for row in rows]

jobs = [(p, s) for p in parts for s in seeds]
with ThreadPoolExecutor(max_workers=2) as pool:
    results = [row for rows in pool.map(lambda a: instance(*a), jobs) for row in rows]

with open(f"{out}/runs.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["part", "seed", "candidates", "q_star_full", "method", "setting", "evaluations",
                "quality"])
    w.writerows(results)

# Instances with Q* = 0 (no grasp ever holds) say nothing about selection.
valid = {(r[0], r[1]) for r in results if r[3] > 0}
settings = {}
for part, seed, k, qs, method, setting, evals, quality in results:
    if (part, seed) in valid:
        settings.setdefault((method, setting), []).append((evals, quality))
summary = []
for (method, setting), v in settings.items():
    summary.append((method, setting, sum(e for e, _ in v) / len(v), min(q for _, q in v),
                    sum(q for _, q in v) / len(v), len(v)))
best = {}
for s in summary:
    ok = s[3] >= 0.97
    cur = best.get(s[0])
    key = (not ok, s[2] if ok else -s[3])
    if cur is None or key < cur[0]:
        best[s[0]] = (key, s)
prune = best["rounds"][1][2]
with open(f"{out}/table.md", "w") as f:
    f.write(f"{len(valid)} instances ({len(parts)} outlines x {len(seeds)} seeds, Q* > 0), {config}\n\n")
    f.write("| schedule | best setting | mean evaluations | vs rounds | worst quality | mean quality |\n")
    f.write("|---|---|---:|---:|---:|---:|\n")
    for m in ["full", "rounds", "thompson", "lucb", "top-two"]:
        s = best[m][1]
        f.write(f"| {m} | `{s[1]}` | {s[2]:.0f} | {s[2] / prune:.3f} | {s[3]:.3f} | {s[4]:.4f} |\n")
    f.write("\nEvery setting:\n\n| schedule | setting | mean evaluations | worst quality | mean quality |\n|---|---|---:|---:|---:|\n")
    for s in sorted(summary, key=lambda s: (s[0], s[2])):
        f.write(f"| {s[0]} | `{s[1]}` | {s[2]:.0f} | {s[3]:.3f} | {s[4]:.4f} |\n")
print(open(f"{out}/table.md").read())
PY
