#!/usr/bin/python3
"""B1 scaling: cost per particle-step on a ~5,000 and a ~20,000 sphere packing made by the sscm
generator (scaling/sample_5k.toml, scaling/sample_20k.toml: B1's size distribution and porosity),
B1 physics with the box scaled to the packing. Runs alternate; medians are reported.
Usage (from the repository root): cases/bench/b1/scaling.py [--steps N] [--repeats R] [--threads T] [--out DIR]"""
import argparse
import json
import os
import statistics
import subprocess
import sys

root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--steps", type=int, default=5000)
ap.add_argument("--repeats", type=int, default=3)
ap.add_argument("--threads", type=int, default=1)
ap.add_argument("--out", default="/tmp/sscm-b1-scaling")
args = ap.parse_args()
rve = os.path.join(root, "build", "bin", "sscm-rve")
bench = os.path.join(root, "build", "bin", "sscm-bench")
for exe in (rve, bench):
    if not os.path.exists(exe):
        sys.exit(f"scaling.py: {exe} not found; build first (README.md)")
cases = {"5k": 1.0, "20k": 1.653}
for name, scale in cases.items():
    pk = os.path.join(args.out, "pack_" + name)
    if not os.path.exists(os.path.join(pk, "packing.txt")):
        subprocess.run([rve, "pack", os.path.join(root, "cases/bench/b1/scaling/sample_%s.toml" % name),
                        "--out", pk, "--quiet"], check=True)
cost = {n: [] for n in cases}
summ = {}
for r in range(args.repeats):
    for name, scale in cases.items():
        d = os.path.join(args.out, "run_%s_%d" % (name, r))
        subprocess.run([bench, "b1", "--packing", os.path.join(args.out, "pack_" + name, "packing.txt"),
                        "--steps", str(args.steps), "--out", d, "--threads", str(args.threads),
                        "--box-scale", str(scale)], check=True, stdout=subprocess.DEVNULL)
        s = json.load(open(os.path.join(d, "summary.json")))
        cost[name].append(1e9 / s["particle_steps_per_second"])
        summ[name] = s
res = {n: {"particles": summ[n]["particles"], "final_pp_contacts": summ[n]["contacts"],
           "contacts_per_particle": summ[n]["contacts"] / summ[n]["particles"],
           "median_ns_per_particle_step": statistics.median(cost[n]), "all_ns": cost[n]} for n in cases}
ratio = res["20k"]["median_ns_per_particle_step"] / res["5k"]["median_ns_per_particle_step"]
print(f"{'packing':>8} {'spheres':>8} {'contacts/sphere':>16} {'ns/particle-step (median)':>26}")
for n in cases:
    print(f"{n:>8} {res[n]['particles']:>8} {res[n]['contacts_per_particle']:>16.2f} {res[n]['median_ns_per_particle_step']:>26.1f}")
print(f"cost ratio 20k / 5k = {ratio:.3f}  ({args.threads} thread(s), {args.steps} steps, {args.repeats} repeats)")
json.dump({"threads": args.threads, "steps": args.steps, "repeats": args.repeats, "cases": res, "ratio_20k_over_5k": ratio},
          open(os.path.join(args.out, "scaling.json"), "w"), indent=2)
