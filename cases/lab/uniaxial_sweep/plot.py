#!/usr/bin/python3
"""Fig. 14 of Mehranpour et al. (2021) from our runs: compaction rate (axial strain per bar of
effective-stress increase, 35 -> 67 MPa under zero lateral strain) against porosity, for the
seven correlated-parameter samples of this folder; runs that broke down or were not
quasi-static are marked, not plotted as if valid.
Usage: plot.py RUNS_DIR (holding phi10/, phi13/, ... from `sscm-rve run`) -> RUNS_DIR/fig14.png"""
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(d):
    rows = []
    for f in sorted(glob.glob(os.path.join(d, "*", "summary.json"))):
        s = json.load(open(f))
        rows.append(s)
    rows.sort(key=lambda s: s["porosity"])
    fig, ax = plt.subplots(figsize=(7, 5))
    for s in rows:
        r = s["results"]
        phi = 100 * s["porosity"]
        if s["status"] == "ok" and "compaction_rate_per_bar" in r:
            ax.plot(phi, r["compaction_rate_per_bar"], "ko")
            ax.plot(phi, r["compaction_rate_per_bar_tangent"], "k^", mfc="none")
        else:
            ax.axvline(phi, color="red", ls=":", lw=1)
            ax.text(phi, 0.02, f"{s['status']}\nat σ1' = {r.get('depletion_reached_MPa', float('nan')):g} MPa",
                    color="red", rotation=90, transform=ax.get_xaxis_transform(), fontsize=8, ha="right")
    ax.plot([], [], "ko", label="mean rate 35→67 MPa (total strain / 320 bar)")
    ax.plot([], [], "k^", mfc="none", label="tangent rate at 67 MPa")
    ax.set_xlabel("porosity (%)")
    ax.set_ylabel("compaction rate (axial strain per bar)")
    ax.set_title("Uniaxial-strain depletion, correlated SSCM parameters (Fig. 14 analogue)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(d, "fig14.png")
    fig.savefig(png, dpi=120)
    print("wrote", png)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
