#!/usr/bin/env bash
# Fewer evaluations for the same answer (issue 9 section 6; docs/results.md, "Bandit
# schedules"): on the 10 example parts and 10 generated star-shaped outlines, 5 seeds each,
# at configuration 1 (examples/jobs/config1.json: rho 1.5, |Phi| 5, N = 500):
#   1. the full run (every candidate on [0, N)) gives every candidate's full-run Q and Q*;
#   2. every setting of each schedule (the paper's rounds/keep-fraction grid; lucb and
#      top-two with the relative stopping rule at 3% on full-run bounds, union or heuristic
#      exploration, over warm-up / block / batch / delta; thompson with a budget) is run on the
#      same job and seed; its g*'s full-run Q over Q* is its quality;
#   3. per schedule, the best setting is the one of fewest mean evaluations whose worst-case
#      quality over all instances is >= 0.97 (within 3% of Q*);
#   4. "anytime": per run, the evaluations after which g* so far stays within 3% of Q* to the
#      end of the run (Laskey et al. 2015's measure: it needs Q*, so no schedule can stop there).
# Steps 1-2 use build/.../bench/bandit_replay: one full run per instance (the outcome matrix),
# then every setting drives the real AdaptivePlan on counts summed from it. Step 5 checks the
# replay against the CLI: `tolgrasp plan --confirm 0` with each schedule's best setting (and
# the full run) on every instance must give the same evaluations and g* (exit 1 otherwise).
# Evaluations are the selection's (the confirmation, the same C x top for every adaptive
# schedule, is off). Usage: bench/bandit.sh [BUILD_DIR] [CONFIG]  (default build/release,
# examples/jobs/config1.json). SEEDS=6,7,8,9,10 STAR0=10 measure a second, disjoint set (seeds
# and outlines); CHECK=0 skips the CLI check. Writes out/bandit/ (runs.csv, table.md).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
config="${2:-examples/jobs/config1.json}"
out="${OUT:-out/bandit}"
mkdir -p "$out/parts" "$out/runs"
exec python3 - "$build" "$config" "$out" "${SEEDS:-1,2,3,4,5}" "${STAR0:-0}" "${CHECK:-1}" <<'PY'
import csv, json, math, os, random, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

build, config, out, seeds, star0, check = sys.argv[1:7]
seeds = [int(s) for s in seeds.split(",")]
star0 = int(star0)

parts = [f"examples/parts/{p}.json" for p in
         ["rectangle", "convex_vertex", "three_vertex", "thin_rectangle", "l_bracket",
          "t_bracket", "u_channel", "z_bracket", "gusseted_bracket", "notched_plate"]]
# 10 other outlines: star-shaped polygons r(theta) = 1 + sum_k a_k cos(k theta + phi_k),
# 12-36 vertices, 60 mm across, the example parts' tolerances. Seeded: the same every run.
for i in range(star0, star0 + 10):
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

# Settings as bandit_replay words; cli() turns them into `tolgrasp plan` flags.
settings = ["rounds=500"]
for r in ["10,490", "20,480", "30,470", "50,450", "100,400", "5,45,450", "10,40,450",
          "20,80,400", "50,150,300"]:
    for k in [0.02, 0.05, 0.1, 0.2]:
        settings.append(f"rounds={r} keep={k}")
for m in [5, 12, 20]:
    settings.append(f"schedule=thompson max={m}x")
rel = "bound=full-run epsilon-relative=0.03 epsilon=0"
for s in ["lucb", "top-two"]:
    settings.append(f"schedule={s} {rel} delta=0.05 exploration=union warmup=5 block=10 batch=1")
    settings.append(f"schedule={s} {rel} delta=0.5 exploration=union warmup=5 block=10 batch=1")
    for d in [0.05, 0.1, 0.2, 0.3]:
        for w, b, bt in [(3, 5, 2), (3, 5, 4), (3, 5, 8), (5, 10, 4)]:
            settings.append(f"schedule={s} {rel} delta={d} exploration=heuristic "
                            f"warmup={w} block={b} batch={bt}")

def method(setting):
    return "full" if setting == "rounds=500" else (
        "rounds" if setting.startswith("rounds=") else setting.split()[0].split("=")[1])

def cli(setting, k):
    flags = {"rounds": "--rounds", "keep": "--keep-fraction", "schedule": "--schedule",
             "warmup": "--warmup", "max": "--max-evaluations"}
    args = []
    for word in setting.split():
        key, value = word.split("=")
        if key == "max": value = str(int(value[:-1]) * k)
        args += [flags.get(key, "--" + key), value]
    return args

def instance(part, seed):
    r = subprocess.run(["nice", "-n", "10", f"{build}/bench/bandit_replay", part, config, str(seed)],
                       input="\n".join(settings) + "\n", capture_output=True, text=True, check=True)
    stem = os.path.splitext(os.path.basename(part))[0]
    rows = []
    for line in r.stdout.splitlines():
        setting, evals, best, q, q_star, k, anytime = line.split("\t")
        rows.append([stem, seed, int(k), float(q_star), method(setting), setting, int(evals),
                     float(q) / float(q_star) if float(q_star) > 0 else 1.0, int(anytime),
                     int(best), part])
    return rows

jobs = [(p, s) for p in parts for s in seeds]
with ThreadPoolExecutor(max_workers=2) as pool:
    results = [row for rows in pool.map(lambda a: instance(*a), jobs) for row in rows]
with open(f"{out}/runs.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["part", "seed", "candidates", "q_star_full", "method", "setting", "evaluations",
                "quality", "anytime", "best", "path"])
    w.writerows(results)

# Instances with Q* = 0 (no grasp ever holds) say nothing about selection.
valid = {(r[0], r[1]) for r in results if r[3] > 0}
by = {}
for r in results:
    if (r[0], r[1]) in valid:
        by.setdefault((r[4], r[5]), []).append(r)
summary = []
for (m, setting), v in by.items():
    summary.append((m, setting, sum(r[6] for r in v) / len(v), max(r[6] for r in v),
                    min(r[7] for r in v), sum(r[7] for r in v) / len(v),
                    sum(r[8] for r in v) / len(v), len(v)))
best = {}
for s in summary:
    ok = s[4] >= 0.97
    key = (not ok, s[2] if ok else -s[4])
    if s[0] not in best or key < best[s[0]][0]:
        best[s[0]] = (key, s)
prune = best["rounds"][1]

# The CLI check: the best setting of each schedule and the full run, on every instance.
mismatches = 0
if check != "0":
    def verify(r):
        part, seed, k, setting, evals, g = r[10], r[1], r[2], r[5], r[6], r[9]
        path = f"{out}/runs/{r[0]}_{seed}_{abs(hash(setting)) % 10**8}.json"
        subprocess.run(["nice", "-n", "10", f"{build}/client/tolgrasp", "plan", part, "--job",
                        config, "--seed", str(seed), *cli(setting, k), "--confirm", "0",
                        "--quiet", "--threads", "1", "--out", path], check=True)
        res = json.load(open(path))
        os.remove(path)
        same = int(res["evaluations"]) == evals and int(res["best"]) == g
        if not same: print("MISMATCH", r[0], seed, setting, res["evaluations"], evals, res["best"], g)
        return same
    chosen = {b[1][1] for b in best.values()}
    to_check = [r for r in results if r[5] in chosen]
    with ThreadPoolExecutor(max_workers=2) as pool:
        mismatches = sum(1 for ok in pool.map(verify, to_check) if not ok)
    print(f"CLI check: {len(to_check)} runs, {mismatches} mismatches")

with open(f"{out}/table.md", "w") as f:
    f.write(f"{len(valid)} instances ({len(parts)} outlines x seeds {','.join(map(str, seeds))}, "
            f"Q* > 0), {config}\n\n")
    f.write("| schedule | best setting | mean evaluations | worst | vs rounds | worst quality "
            "| mean quality | anytime mean | anytime vs rounds |\n")
    f.write("|---|---|---:|---:|---:|---:|---:|---:|---:|\n")
    for m in ["full", "rounds", "thompson", "lucb", "top-two"]:
        s = best[m][1]
        f.write(f"| {m} | `{s[1]}` | {s[2]:.0f} | {s[3]} | {s[2] / prune[2]:.3f} | {s[4]:.3f} "
                f"| {s[5]:.4f} | {s[6]:.0f} | {s[6] / prune[6]:.3f} |\n")
    f.write("\nEvery setting:\n\n| schedule | setting | mean evaluations | worst quality "
            "| mean quality | anytime mean |\n|---|---|---:|---:|---:|---:|\n")
    for s in sorted(summary, key=lambda s: (s[0], s[2])):
        f.write(f"| {s[0]} | `{s[1]}` | {s[2]:.0f} | {s[4]:.3f} | {s[5]:.4f} | {s[6]:.0f} |\n")
print(open(f"{out}/table.md").read())
sys.exit(1 if mismatches else 0)
PY
