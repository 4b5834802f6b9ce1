#!/usr/bin/env python3
"""Q (model) against the simulated success rate with its 95% Clopper-Pearson interval, one
point per validated grasp, from bench/validate.sh's JSON files. Plain SVG, no dependencies.
Usage: bench/validate_plot.py OUT.svg RESULT.json..."""
import json, sys

out, files = sys.argv[1], sys.argv[2:]
pts = []
for f in files:
    r = json.load(open(f))
    for g in r.get("grasps", []):
        if g.get("sim_trials", 0) > 0:
            pts.append((g["q"], g["sim_rate"], g["sim_lower"], g["sim_upper"], g["q_within"], r["part_name"]))
W, H, m = 520, 520, 60
X = lambda q: m + q * (W - 2 * m)
Y = lambda s: H - m - s * (H - 2 * m)
s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
     '<rect width="100%" height="100%" fill="white"/>',
     f'<line x1="{X(0)}" y1="{Y(0)}" x2="{X(1)}" y2="{Y(1)}" stroke="#999" stroke-dasharray="5,4"/>',
     f'<rect x="{X(0)}" y="{Y(1)}" width="{X(1)-X(0)}" height="{Y(0)-Y(1)}" fill="none" stroke="black"/>']
for t in [0, 0.25, 0.5, 0.75, 1]:
    s.append(f'<text x="{X(t)}" y="{Y(0)+18}" text-anchor="middle">{t}</text>')
    s.append(f'<text x="{X(0)-8}" y="{Y(t)+4}" text-anchor="end">{t}</text>')
s.append(f'<text x="{W/2}" y="{H-15}" text-anchor="middle">Q (model, 200 perturbations)</text>')
s.append(f'<text x="15" y="{H/2}" transform="rotate(-90 15 {H/2})" text-anchor="middle">simulated success rate (95% CP interval)</text>')
ok = sum(p[4] for p in pts)
s.append(f'<text x="{W/2}" y="25" text-anchor="middle">{len(pts)} grasps on {len(files)} parts: Q within the interval for {ok}</text>')
for i, (q, r, lo, hi, within, name) in enumerate(pts):
    x = X(q) + ((i % 5) - 2) * 1.5  # small jitter so equal points stay visible
    col = "#0072B2" if within else "#D55E00"
    s.append(f'<line x1="{x}" y1="{Y(lo)}" x2="{x}" y2="{Y(hi)}" stroke="{col}" stroke-opacity="0.6"/>')
    s.append(f'<circle cx="{x}" cy="{Y(r)}" r="3.5" fill="{col}"><title>{name} Q={q:.3f} sim={r:.2f}</title></circle>')
s.append('</svg>')
open(out, "w").write("\n".join(s) + "\n")
print(f"{out}: {len(pts)} grasps, {ok} within")
