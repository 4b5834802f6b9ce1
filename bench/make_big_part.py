#!/usr/bin/env python3
"""Prints a part of N vertices (default 4096) for bench/shard_overhead.sh: a gear-like outline,
radius 50 mm with 64 teeth of 2 mm, sampled at N points; sigma 0.05 mm on vertices, 0.2 mm on C.
The overhead figures need a large part, not a particular one."""
import json, math, sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
pts = []
for k in range(n):
    t = 2 * math.pi * k / n
    r = 50 + 2 * math.sin(64 * t)
    pts.append({"x": round(r * math.cos(t) + 60, 6), "y": round(r * math.sin(t) + 60, 6)})
print(json.dumps({"name": f"big_{n}", "unit": "mm", "description": f"{n}-vertex gear-like outline",
                  "vertices": pts, "tolerance": {"vertex_sigma": 0.05, "com_sigma": 0.2}}))
