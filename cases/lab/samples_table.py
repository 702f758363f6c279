#!/usr/bin/python3
"""Prints a Markdown table of the generated samples next to the paper's (section 3.1, Fig. 3).
Usage: samples_table.py OUTDIR_LAB (holding phi134/, phi215/, phi264/ from `sscm-rve pack`)."""
import csv
import json
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
paper = {}
csv_path = os.path.join(here, "paper_samples.csv")  # the paper's section 3.1 counts, transcribed
if os.path.exists(csv_path):
    with open(csv_path) as f:
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            paper[f"phi{round(float(row['porosity']) * 1000):03d}"] = row
else:
    print(f"(paper values not found at {csv_path})", file=sys.stderr)
print("| sample | particles (paper) | contacts (paper) | coordination, walls counted (paper) | pp only | max force after gaps (N) |")
print("|---|---|---|---|---|---|")
for name in ("phi134", "phi215", "phi264"):
    path = os.path.join(sys.argv[1], name, "summary.json")
    if not os.path.exists(path):
        continue
    s = json.load(open(path))
    p = paper.get(name)

    def vs(ours, key, fmt):
        if p is None:
            return format(ours, fmt)
        return f"{format(ours, fmt)} ({p[key]}, {100 * (ours / float(p[key]) - 1):+.1f} %)"

    print(f"| {name} | {vs(s['particles'], 'particles', 'd')} | {vs(s['contacts'], 'contacts', 'd')} "
          f"| {vs(s['coordination_number'], 'coordination_number', '.2f')} "
          f"| {s['coordination_number_particles_only']:.2f} | {s['max_contact_force_N']:.2g} |")
