#!/usr/bin/env python3
"""same_result.py A.json B.json: exit 0 when two PlanResult JSON files are the same result.

The same rule as tests/e2e/cluster_harness.h CanonicalResult: only the fields that
legitimately differ between executors are ignored (wall time and the rates derived from it,
threads, workers, the collection label); every other value, candidates and Q included, must be
equal exactly (floats are compared as the text the writer printed, not within a tolerance).
"""
import json
import sys

IGNORED = {"wall_time_seconds", "grasp_evaluations_per_second", "valid_evaluations_per_second",
           "threads", "workers", "collection"}


def canonical(path):
    with open(path) as f:
        result = json.load(f, parse_float=str)  # exact text, no float rounding
    if not isinstance(result, dict) or "candidates" not in result:
        sys.exit(f"same_result: {path} is not a PlanResult JSON (no candidates)")
    return {k: v for k, v in result.items() if k not in IGNORED}


def first_difference(a, b, where=""):
    if type(a) is not type(b):
        return where or "/"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{where}/{k}"
            d = first_difference(a[k], b[k], f"{where}/{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{where} (length {len(a)} vs {len(b)})"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{where}/{i}")
            if d:
                return d
        return None
    return None if a == b else f"{where}: {a!r} vs {b!r}"


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: same_result.py A.json B.json")
    a, b = canonical(sys.argv[1]), canonical(sys.argv[2])
    d = first_difference(a, b)
    if d:
        print(f"same_result: {sys.argv[1]} and {sys.argv[2]} differ at {d}")
        return 1
    print(f"same_result: identical ({len(a['candidates'])} candidates, q_star {a.get('q_star')})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
