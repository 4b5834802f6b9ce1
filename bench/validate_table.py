#!/usr/bin/env python3
"""Markdown tables from bench/validate.sh's ValidateResult files: per part, per stratum over all
parts, and every optimistic pair. Usage: bench/validate_table.py RESULT.json..."""
import json, sys
from collections import defaultdict

rs = [json.load(open(f)) for f in sys.argv[1:]]
print("| part | pairs | model successes | optimistic | optimistic_rate | model failures | pessimistic | pessimistic_rate | grasps Q within | optimistic, 0.01 mu F | pessimistic, 0.01 mu F | grasps within, 0.01 mu F |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
tot = defaultdict(int)
gw = gn = gws = 0
for r in rs:
    t = r["total"]
    g = r.get("grasps", [])
    w = sum(x["q_within"] for x in g)
    ws = sum(x.get("q_within_small_wrench", False) for x in g)
    gw += w; gn += len(g); gws += ws
    tot["os"] += r.get("optimistic_small_wrench", 0); tot["ps"] += r.get("pessimistic_small_wrench", 0)
    for k in ("model_success_sim_success", "model_success_sim_failure", "model_failure_sim_success", "model_failure_sim_failure"):
        tot[k] += t.get(k, 0)
    print(f'| {r["part_name"]} | {r["pairs"]} | {r["model_successes"]} | {t.get("model_success_sim_failure",0)} | {r["optimistic_rate"]:.3f} | {r["model_failures"]} | {t.get("model_failure_sim_success",0)} | {r["pessimistic_rate"]:.3f} | {w}/{len(g)} | {r.get("optimistic_small_wrench",0)} | {r.get("pessimistic_small_wrench",0)} | {ws}/{len(g)} |')
ms = tot["model_success_sim_success"] + tot["model_success_sim_failure"]
mf = tot["model_failure_sim_success"] + tot["model_failure_sim_failure"]
print(f'| **all {len(rs)} parts** | {ms+mf} | {ms} | {tot["model_success_sim_failure"]} | {tot["model_success_sim_failure"]/max(ms,1):.3f} | {mf} | {tot["model_failure_sim_success"]} | {tot["model_failure_sim_success"]/max(mf,1):.3f} | {gw}/{gn} | {tot["os"]} ({tot["os"]/max(ms,1):.3f}) | {tot["ps"]} ({tot["ps"]/max(mf,1):.3f}) | {gws}/{gn} |')
print()
print("| stratum (model) | pairs | model ok, sim ok | model ok, sim fails (optimistic) | model fails, sim ok (pessimistic) | model fails, sim fails |")
print("|---|---|---|---|---|---|")
by = defaultdict(lambda: defaultdict(int))
for r in rs:
    for c in r.get("by_stratum", []):
        for k in ("model_success_sim_success", "model_success_sim_failure", "model_failure_sim_success", "model_failure_sim_failure"):
            by[c["stratum"]][k] += c.get(k, 0)
for s in sorted(by):
    c = by[s]
    n = sum(c.values())
    print(f'| {s} | {n} | {c["model_success_sim_success"]} | {c["model_success_sim_failure"]} | {c["model_failure_sim_success"]} | {c["model_failure_sim_failure"]} |')
print()
print("| part | candidate | perturbation | model | simulation (0.05 mu F test; the 0.01 mu F test) |")
print("|---|---|---|---|---|")
for r in rs:
    for p in r["pair_results"]:
        if p["model_success"] and not p["sim_success"]:
            small = "held" if p.get("sim_success_small_wrench") else "not held"
            print(f'| {r["part_name"]} | {p["candidate"]} | {p["perturbation"]} | {p["model_verdict"]} | {p["sim_reason"]} (push turned {p.get("sim_push_rotation_deg",0):.1f} deg, close turned {p.get("sim_close_turn_deg",0):.1f} deg, test moved {p.get("sim_test_displacement",0):.2f}); 0.01 mu F: {small} |')
