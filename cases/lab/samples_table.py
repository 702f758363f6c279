#!/usr/bin/python3
"""Prints a Markdown table of the generated samples next to the paper's (section 3.1, Fig. 3).
Usage: samples_table.py OUTDIR_LAB (holding phi134/, phi215/, phi264/ from `sscm-rve pack`)."""
import csv
import json
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
shared = os.environ.get("SSCM_SHARED", os.path.join(here, "..", "..", "..", "shared"))
paper = {}
with open(os.path.join(shared, "data", "lab", "paper_samples.csv")) as f:
    for row in csv.DictReader(line for line in f if not line.startswith("#")):
        paper[f"phi{round(float(row['porosity']) * 1000):03d}"] = row
print("| sample | particles (paper) | contacts (paper) | coordination, walls counted (paper) | pp only | max force after gaps (N) |")
print("|---|---|---|---|---|---|")
for name in ("phi134", "phi215", "phi264"):
    path = os.path.join(sys.argv[1], name, "summary.json")
    if not os.path.exists(path):
        continue
    s = json.load(open(path))
    p = paper[name]
    dn = 100 * (s["particles"] / float(p["particles"]) - 1)
    dc = 100 * (s["contacts"] / float(p["contacts"]) - 1)
    dz = 100 * (s["coordination_number"] / float(p["coordination_number"]) - 1)
    print(f"| {name} | {s['particles']} ({p['particles']}, {dn:+.1f} %) | {s['contacts']} ({p['contacts']}, {dc:+.1f} %) "
          f"| {s['coordination_number']:.2f} ({p['coordination_number']}, {dz:+.1f} %) "
          f"| {s['coordination_number_particles_only']:.2f} | {s['max_contact_force_N']:.2g} |")
