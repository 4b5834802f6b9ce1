#!/usr/bin/env python3
"""How far a sticking corner slides in MuJoCo (docs/model.md "Sticking slide", issue 7).

For each PART:CANDIDATE:PERTURBATION (validate's default job options) runs `tolgrasp explain`
with the paper model (the zero-slip pivot: jaw 1's corner stays at the first contact q), then
bench/sim_one on the same numbers, and prints the corner's slide in the part frame between first
contact and the end of the simulated push, along the aligned edge towards C's foot, in part
units and as a multiple of r x theta (r: C's distance from the aligned edge; theta: the model's
pivot angle in radians). Extra arguments after `--` go to sim_one (fidelity probes, e.g.
`-- --segments 40`, `-- --speed 0.025`, `-- --timestep 0.001`).

Usage: bench/stick_slide.py [--bin DIR] PART:CAND:PERT ... [-- SIM_ONE_OPTIONS]
"""
import json
import math
import subprocess
import sys


def main():
    args = sys.argv[1:]
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    bindir = "build/ci"
    if args and args[0] == "--bin":
        bindir, args = args[1], args[2:]
    if not args:
        print(__doc__, file=sys.stderr)
        return 2
    print("part\tcand\tpert\tfirst_contact\tmodel_pivot_deg\tr\tD_over_mu_r\tslide\tslide_over_r_theta\tsim")
    for spec in args:
        part, cand, pert = spec.rsplit(":", 2)
        ex = json.loads(subprocess.run(
            [f"{bindir}/client/tolgrasp", "explain", part, "--model", "paper", "--grasp", cand,
             "--perturbation", pert], check=True, capture_output=True, text=True).stdout)
        fc = ex["first_contact"]
        push = ex["push"]
        jaw = push.get("jaw", {})
        if fc.get("kind") != "corner-on-edge" or push.get("slip") or jaw.get("edge", -1) < 0:
            print(f"{part}\t{cand}\t{pert}\t{fc.get('kind')}\t-\t-\t-\t-\t-\tnot a sticking corner "
                  f"that ends flush (slip {push.get('slip', False)}, edge {jaw.get('edge', -1)})")
            continue
        mu, w = ex["friction"], ex["gripper_width"]
        pose = ex["pose"]
        c = ex["center_of_mass"]
        cmd = [f"{bindir}/bench/sim_one", repr(mu), repr(w), str(pose.get("side", 1)),
               repr(pose["contact"].get("x", 0.0)), repr(pose["contact"].get("y", 0.0)),
               repr(pose["approach"].get("x", 0.0)), repr(pose["approach"].get("y", 0.0)),
               repr(c.get("x", 0.0)), repr(c.get("y", 0.0))]
        for v in ex["vertices"]:
            cmd += [repr(v.get("x", 0.0)), repr(v.get("y", 0.0))]
        out = subprocess.run(cmd + extra, check=True, capture_output=True, text=True).stdout.split()
        tok = {out[i]: out[i + 1:i + 6] for i in range(len(out))}

        def point(name):
            a, b = tok[name][0], tok[name][1]
            return float(a.strip("(,")), float(b.strip(")"))

        q0 = point("corner_at_contact")
        q1 = point("corner_at_end")
        # Along the aligned edge, positive towards C's foot.
        u = (jaw["direction"].get("x", 0.0), jaw["direction"].get("y", 0.0))
        o = (jaw["origin"].get("x", 0.0), jaw["origin"].get("y", 0.0))
        s0 = (q0[0] - o[0]) * u[0] + (q0[1] - o[1]) * u[1]
        s1 = (q1[0] - o[0]) * u[0] + (q1[1] - o[1]) * u[1]
        foot = push["foot_s"]
        towards = 1.0 if foot > s0 else -1.0
        slide = (s1 - s0) * towards
        r = push["r"]
        theta = math.radians(push["pivot_angle"])
        d_over = abs(foot - s0) / (mu * r)
        sim = f"success {tok['success'][0]} {tok['reason'][0]}"
        print(f"{part}\t{cand}\t{pert}\t{fc['kind']}\t{push['pivot_angle']:.2f}\t{r:.3f}\t"
              f"{d_over:.2f}\t{slide:.3f}\t{slide / (r * theta):.2f}\t{sim}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
