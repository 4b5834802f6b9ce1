#!/usr/bin/env python3
"""Writes examples/parts/extra/*.json: 12 outlines for `tolgrasp validate` (bench/validate.sh)
besides the example parts, varied on purpose: convex and non-convex, chamfers, reflex vertices,
acute tips, thin arms. Units mm, sigma 0.5 mm on vertices and 1.0 mm on C."""
import json, math, os, sys

def poly(name, desc, pts):
    return {"name": name, "unit": "mm", "description": desc,
            "vertices": [{"x": round(x, 4), "y": round(y, 4)} for x, y in pts],
            "tolerance": {"vertex_sigma": 0.5, "com_sigma": 1.0}}

def regular(n, r, phase=0.0):
    return [(r * math.cos(phase + 2 * math.pi * k / n) + r, r * math.sin(phase + 2 * math.pi * k / n) + r) for k in range(n)]

parts = [
    poly("hexagon", "convex regular hexagon", regular(6, 30)),
    poly("triangle_acute", "convex acute triangle", [(0, 0), (70, 0), (20, 45)]),
    poly("trapezoid", "convex trapezoid with 60-degree flanks", [(0, 0), (80, 0), (60, 34.64), (20, 34.64)]),
    poly("chamfered_plate", "rectangle with four 45-degree chamfers", [(8, 0), (72, 0), (80, 8), (80, 42), (72, 50), (8, 50), (0, 42), (0, 8)]),
    poly("cross", "plus-shaped plate, four reflex vertices", [(20, 0), (40, 0), (40, 20), (60, 20), (60, 40), (40, 40), (40, 60), (20, 60), (20, 40), (0, 40), (0, 20), (20, 20)]),
    poly("e_shape", "E-shaped plate, three arms", [(0, 0), (60, 0), (60, 12), (14, 12), (14, 24), (45, 24), (45, 36), (14, 36), (14, 48), (60, 48), (60, 60), (0, 60)]),
    poly("arrow", "arrow head with reflex barbs", [(0, 15), (40, 15), (40, 0), (70, 25), (40, 50), (40, 35), (0, 35)]),
    poly("chamfered_angle", "angle bracket with a chamfered inner corner", [(0, 0), (70, 0), (70, 12), (22, 12), (12, 22), (12, 60), (0, 60)]),
    poly("step_block", "stepped block with a 30-degree ramp", [(0, 0), (80, 0), (80, 20), (55, 20), (38.68, 30), (0, 30)]),
    poly("notched_triangle", "triangle with a V notch in its base", [(0, 0), (30, 0), (40, 12), (50, 0), (80, 0), (40, 55)]),
    poly("star5", "five-pointed star, five reflex vertices",
         [(40 + (35 if k % 2 == 0 else 15) * math.cos(math.pi / 2 + k * math.pi / 5),
           40 + (35 if k % 2 == 0 else 15) * math.sin(math.pi / 2 + k * math.pi / 5)) for k in range(10)]),
    poly("hook", "J hook: long arm, short return", [(0, 0), (50, 0), (50, 30), (38, 30), (38, 12), (12, 12), (12, 70), (0, 70)]),
]

out = sys.argv[1] if len(sys.argv) > 1 else "examples/parts/extra"
os.makedirs(out, exist_ok=True)
for p in parts:
    with open(os.path.join(out, p["name"] + ".json"), "w") as f:
        json.dump(p, f, indent=1)
        f.write("\n")
print(f"wrote {len(parts)} parts to {out}")
