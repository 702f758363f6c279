#!/usr/bin/python3
"""Fig. 14 of Mehranpour et al. (2021) from our runs: compaction rate (axial strain per bar of
effective-stress increase, 35 -> 67 MPa under zero lateral strain) against porosity, for the
seven correlated-parameter samples of this folder; runs that broke down or were not
quasi-static are marked, not plotted as if valid.
Usage: plot.py RUNS_DIR [MORE_SEED_DIRS ...] -> RUNS_DIR/fig14.png
  RUNS_DIR holds phi10/, phi13/, ... from `sscm-rve run` (seed 1). Further folders of the same
  layout (other seeds, run_seeds.sh) add their points and the seed mean +- 1 sigma, and
  RUNS_DIR/fig14_seeds.csv (rate per seed, mean, std). Prints the table."""
import csv
import glob
import json
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def load_dir(d):
    rows = {}
    for f in sorted(glob.glob(os.path.join(d, "*", "summary.json"))):
        rows[os.path.basename(os.path.dirname(f))] = json.load(open(f))
    return rows


def main(dirs):
    runs = [load_dir(d) for d in dirs]
    names = sorted(runs[0], key=lambda k: runs[0][k]["porosity"])
    fig, ax = plt.subplots(figsize=(7, 5))
    table = []
    for name in names:
        phi = 100 * runs[0][name]["porosity"]
        rates, tangents, statuses = [], [], []
        for r in runs:
            s = r.get(name)
            if s is None:
                statuses.append("missing")
                continue
            res = s["results"]
            statuses.append(s["status"])
            if s["status"] == "ok" and "compaction_rate_per_bar" in res:
                rates.append(res["compaction_rate_per_bar"])
                tangents.append(res["compaction_rate_per_bar_tangent"])
            else:
                reached = res.get("depletion_reached_MPa", float("nan"))
                ax.axvline(phi, color="red", ls=":", lw=1)
                ax.text(phi, 0.02, f"{s['status']}\nat σ1' = {reached:g} MPa", color="red", rotation=90,
                        transform=ax.get_xaxis_transform(), fontsize=8, ha="right")
        ax.plot([phi] * len(rates), rates, "o", color="0.6", ms=4)
        ax.plot([phi] * len(tangents), tangents, "^", color="0.6", mfc="none", ms=4)
        mean = statistics.fmean(rates) if rates else None
        std = statistics.stdev(rates) if len(rates) > 1 else None
        if mean is not None:
            ax.errorbar(phi, mean, yerr=std if std else None, fmt="ko", capsize=3)
            ax.plot(phi, statistics.fmean(tangents), "k^", mfc="none")
        table.append({"case": name, "porosity": runs[0][name]["porosity"], "statuses": ";".join(statuses),
                      "rates_per_bar": ";".join(f"{x:.6g}" for x in rates),
                      "mean_rate_per_bar": mean, "std_rate_per_bar": std,
                      "mean_tangent_per_bar": statistics.fmean(tangents) if tangents else None})
    ax.plot([], [], "ko", label=f"mean rate 35→67 MPa (total strain / 320 bar), {len(dirs)} seed(s)"
            + (", ±1σ" if len(dirs) > 1 else ""))
    ax.plot([], [], "k^", mfc="none", label="tangent rate at 67 MPa")
    if len(dirs) > 1:
        ax.plot([], [], "o", color="0.6", ms=4, label="single seeds")
    ax.set_xlabel("porosity (%)")
    ax.set_ylabel("compaction rate (axial strain per bar)")
    ax.set_title("Uniaxial-strain depletion, correlated SSCM parameters (Fig. 14 analogue)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(dirs[0], "fig14.png")
    fig.savefig(png, dpi=120)
    if len(dirs) > 1:
        with open(os.path.join(dirs[0], "fig14_seeds.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
            w.writeheader()
            w.writerows(table)
    print("| case | porosity | statuses | rate per seed (1/bar) | mean | seed scatter (1 σ) |")
    print("|---|---|---|---|---|---|")
    for t in table:
        m, s = t["mean_rate_per_bar"], t["std_rate_per_bar"]
        scatter = f"{100 * s / m:.1f} %" if (m and s) else "—"
        print(f"| {t['case']} | {t['porosity']:g} | {t['statuses'].replace(';', ', ')} | "
              f"{t['rates_per_bar'].replace(';', ', ') or '—'} | {f'{m:.3g}' if m else '—'} | {scatter} |")
    print("wrote", png)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
