#!/usr/bin/python3
"""Fig. 9 of Mehranpour et al. (2021): the five SSCM porosity correlations against Table 1.

Usage: plot.py CORRELATIONS.csv [OUT.png]

CORRELATIONS.csv has the columns porosity,C_el_table,T_c_um,kappa,delta_c_um,mu (one row per
porosity, as written by the sscm correlations command from dem/contact/correlations.cpp). Nothing
is refitted here: the curves are the C++ fits, the markers Table 1 read from
cases/lab/sscm_table1.csv (the paper's Table 1, transcribed).
OUT.png defaults to correlations.png beside the input CSV.
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[3]


def read_csv(path):
    """Columns of a CSV (lines starting with '#' skipped) as float arrays keyed by header name."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.lstrip().startswith("#")))
    if not rows:
        sys.exit(f"{path}: no data rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    fit_path = Path(sys.argv[1])
    out = Path(sys.argv[2]) if len(sys.argv) == 3 else fit_path.with_name("correlations.png")
    table_path = REPO / "cases" / "lab" / "sscm_table1.csv"

    fit = read_csv(fit_path)
    missing = {"porosity", "C_el_table", "T_c_um", "kappa", "delta_c_um", "mu"} - fit.keys()
    if missing:
        sys.exit(f"{fit_path}: missing columns {sorted(missing)}")
    if not table_path.is_file():
        sys.exit(f"{table_path}: Table 1 not found")
    table = read_csv(table_path)
    order = np.argsort(fit["porosity"])
    fit = {k: v[order] for k, v in fit.items()}

    # (x column in fit, x column in Table 1, x label, y column in fit, y column in Table 1, y label)
    panels = [
        ("porosity", "porosity", "porosity (%)", "C_el_table", "C_el_e-3", r"$C_{el}$ ($\times10^{-3}$ m)"),
        ("porosity", "porosity", "porosity (%)", "T_c_um", "T_c_um", r"$T_c$ (µm)"),
        ("C_el_table", "C_el_e-3", r"$C_{el}$ ($\times10^{-3}$ m)", "kappa", "kappa", r"$\kappa$"),
        ("T_c_um", "T_c_um", r"$T_c$ (µm)", "delta_c_um", "delta_c_um", r"$\delta_c$ (µm)"),
        ("T_c_um", "T_c_um", r"$T_c$ (µm)", "mu", "mu", r"$\mu$"),
    ]
    fig, axes = plt.subplots(1, 5, figsize=(17, 3.4), constrained_layout=True)
    for ax, (xf, xt, xl, yf, yt, yl) in zip(axes, panels):
        scale = 100.0 if xf == "porosity" else 1.0  # porosity shown in %
        x = fit[xf] * scale
        idx = np.argsort(x)
        ax.plot(x[idx], fit[yf][idx], "-", color="C0", label="fit (10–30 %)")
        ax.plot(table[xt] * scale, table[yt], "o", color="C3", label="Table 1")
        for phi, xv, yv in zip(table["porosity"], table[xt] * scale, table[yt]):
            ax.annotate(f"{100 * phi:.1f} %", (xv, yv), textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("SSCM porosity correlations (Mehranpour et al. 2021, Fig. 9) through Table 1")
    fig.savefig(out, dpi=150)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
