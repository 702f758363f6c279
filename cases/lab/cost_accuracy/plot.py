#!/usr/bin/python3
"""Cost against accuracy for the 21.5 % uniaxial-depletion case: the control variants' total time
steps against their compaction rate's change from the walls-only reference control (floor
0.5 MPa, no mass scaling, no affine flow), with a cost goal of 1.1e8 particle-steps (about 19,700
steps of the sample's 5,596 grains) and a 1 % band on the rate. Reads phi215_variants.csv beside
this file, writes phi215_variants.png there.
Usage: /usr/bin/python3 cases/lab/cost_accuracy/plot.py"""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(line for line in open(os.path.join(here, "phi215_variants.csv")) if not line.startswith("#")))
control = next(float(r["rate_per_bar"]) for r in rows if "reference control" in r["change"])
grains = 5596  # the sample's grains (summary.json grains_initial)
target_steps = 1.1e8 / grains

fig, (ax, key) = plt.subplots(1, 2, figsize=(11, 5.5), gridspec_kw={"width_ratios": [2.3, 1]})
ax.axhspan(-1.0, 1.0, color="0.92", zorder=0, label="rate within 1 % of the reference control")
ax.axvline(target_steps, color="tab:red", ls="--", lw=1, label=f"1.1e8 particle-steps ({target_steps:,.0f} steps)")
style = {"kept": ("tab:green", "o"), "key": ("tab:blue", "s"), "temporary": ("tab:orange", "^")}
for kind, (colour, marker) in style.items():
    sel = [r for r in rows if r["kind"] == kind]
    x = [int(r["total_steps"]) for r in sel]
    y = [100.0 * (float(r["rate_per_bar"]) / control - 1.0) for r in sel]
    label = {"kept": "the default", "key": "case key", "temporary": "temporary patch (not kept)"}[kind]
    ax.scatter(x, y, color=colour, marker=marker, s=40, zorder=3, label=label)
    for r, xi, yi in zip(sel, x, y):
        ax.annotate(str(rows.index(r) + 1), (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=8)
ax.set_xlabel("time steps of the whole run (consolidation and 32 MPa of depletion)")
ax.set_ylabel("compaction rate change from the reference control (%)")
ax.set_title("21.5 % uniaxial depletion, seed 1: cost against rate", fontsize=10)
ax.set_xlim(15000, 52000)
secondary = ax.secondary_xaxis("top", functions=(lambda s: s * grains / 1e8, lambda p: p * 1e8 / grains))
secondary.set_xlabel(f"particle-steps (1e8), about: steps x {grains:,} grains")
ax.grid(alpha=0.3)
ax.legend(fontsize=7, loc="lower left")
key.axis("off")
lines = [f"{k + 1:2d}  {r['change']}  ({r['lever']})" for k, r in enumerate(rows)]
key.text(0.0, 1.0, "\n".join(lines), va="top", ha="left", fontsize=7.5, family="monospace", transform=key.transAxes)
fig.tight_layout()
fig.savefig(os.path.join(here, "phi215_variants.png"), dpi=130)
print("wrote", os.path.join(here, "phi215_variants.png"))
