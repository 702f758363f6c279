#!/usr/bin/python3
"""The figure of a column run: python3 reservoir/plot_column.py OUT [--field FIELD.csv] [--label TEXT]

Reads OUT/compaction_log.csv and OUT/time_series.csv (written by sscm-column) and writes
OUT/column.png: depth against porosity, cumulative strain and strain per bar, and the total
compaction against time. A field CSV (depth_top_m, depth_bottom_m, strain_per_bar[,
strain_per_bar_uncertainty]) is drawn on the strain-per-bar panel when given.
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        comments = []
        rows = []
        for line in f:
            if line.startswith("#"):
                comments.append(line[1:].strip())
            else:
                rows.append(line)
    table = list(csv.DictReader(rows))
    return comments, {k: [float(r[k]) for r in table] for k in table[0]} if table else {}


def steps(top, bottom, values):
    """Block values as a staircase in depth."""
    y, x = [], []
    for t, b, v in zip(top, bottom, values):
        y += [t, b]
        x += [v, v]
    return x, y


def main():
    out = Path(sys.argv[1])
    field = None
    if "--field" in sys.argv:
        field = sys.argv[sys.argv.index("--field") + 1]
    comments, log = read(out / "compaction_log.csv")
    _, ts = read(out / "time_series.csv")
    status = next((c for c in comments if c.startswith("status")), "status ?")
    fig, ax = plt.subplots(1, 4, figsize=(15, 6), gridspec_kw={"width_ratios": [1, 1, 1, 1.6]})
    top, bottom = log["depth_top_m"], log["depth_bottom_m"]
    for a, key, label, scale in [(ax[0], "porosity", "porosity (-)", 1.0),
                                 (ax[1], "cumulative_strain", "cumulative vertical strain (%)", 100.0),
                                 (ax[2], "strain_per_bar", "strain per bar (1e-5 / bar)", 1e5)]:
        x, y = steps(top, bottom, [v * scale for v in log[key]])
        a.plot(x, y, "-", color="C0", label="sscm-column")
        a.set_xlabel(label)
        a.invert_yaxis()
        a.grid(alpha=0.3)
    ax[0].set_ylabel("depth (m TVD)")
    if field:
        _, fd = read(field)
        mid = [(t + b) / 2 for t, b in zip(fd["depth_top_m"], fd["depth_bottom_m"])]
        err = [u * 1e5 for u in fd.get("strain_per_bar_uncertainty", [0.0] * len(mid))]
        ax[2].errorbar([v * 1e5 for v in fd["strain_per_bar"]], mid, xerr=err, fmt="o", color="C3", ms=3, label="field")
        ax[2].legend(fontsize=8)
    ax[3].plot(ts["decimal_year"], [c * 100.0 for c in ts["total_compaction_m"]], "-", color="C0")
    ax[3].set_xlabel("year")
    ax[3].set_ylabel("total compaction (cm)")
    ax[3].grid(alpha=0.3)
    a2 = ax[3].twinx()
    a2.plot(ts["decimal_year"], ts["reservoir_pressure_bar"], "--", color="C2")
    a2.set_ylabel("reservoir pressure (bar)", color="C2")
    fig.suptitle(f"{out.name}: {status}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "column.png", dpi=110)


if __name__ == "__main__":
    main()
