#!/usr/bin/env python3
"""Markdown table of bench/slip_sweep runs (docs/model.md "Rule 2b"): per (geometry, mu), the
simulated outcome at every steep alpha (alpha > atan mu): H held, n not held; and the counts
inside and beyond the old limit 2 atan(mu). Usage: bench/slip_sweep_table.py LABEL=FILE.tsv..."""
import csv, math, sys

alphas = None
rows = []
tot = {"inside": [0, 0], "beyond": [0, 0], "near": [0, 0]}
for arg in sys.argv[1:]:
    label, path = arg.split("=", 1)
    data = list(csv.DictReader(open(path), delimiter="\t"))
    for mu in sorted({float(r["mu"]) for r in data}):
        cells, held = [], {}
        for r in data:
            if float(r["mu"]) != mu:
                continue
            a = float(r["alpha_deg"])
            phi = math.degrees(math.atan(mu))
            if a <= phi:
                continue
            ok = r["sim"] == "1"
            held[a] = ok
            key = "inside" if a <= 2 * phi else "beyond"
            tot[key][0 if ok else 1] += 1
            if a - phi <= 6:
                tot["near"][0 if ok else 1] += 1
        rows.append((label, mu, held))
all_a = sorted({a for _, _, h in rows for a in h})
print("| geometry | mu | atan mu | " + " | ".join(f"{a:.0f}" for a in all_a) + " |")
print("|---|---|---|" + "---|" * len(all_a))
for label, mu, held in rows:
    phi = math.degrees(math.atan(mu))
    cells = []
    for a in all_a:
        if a not in held:
            cells.append("")
        else:
            c = "H" if held[a] else "**n**"
            cells.append(c + ("" if a <= 2 * phi else "'"))
    print(f"| {label} | {mu} | {phi:.1f} | " + " | ".join(cells) + " |")
print()
for k, (h, n) in tot.items():
    what = {"inside": "atan mu < alpha <= 2 atan mu", "beyond": "alpha > 2 atan mu",
            "near": "alpha - atan mu <= 6 deg"}[k]
    print(f"- {what}: {h} held, {n} not held")
