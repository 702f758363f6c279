#!/usr/bin/python3
"""Figures of the Zeerijp-3a column: python3 cases/zeerijp3a/plot.py OUT [--field FIELD.csv] [--field-porosity LOG.csv]

OUT holds one sscm-column run per material point: OUT/dem, OUT/linear, OUT/rticm (run.sh makes them;
any may be missing), and DEM runs of other sample seeds as OUT/dem_s<k> (run.sh with SSCM_SEEDS), drawn
dotted beside seed 1. Writes OUT/compaction_log.png (depth against porosity, cumulative strain at the
end of the DSS window and strain per bar over it), OUT/rate_vs_porosity.png (strain per bar against
porosity, with the lab-path rates of cases/lab/uniaxial_sweep/) and OUT/compaction_time.png (mean
vertical strain of the column against time, with NAM's levelling-matched reservoir model at the
Zeerijp cell). A field CSV (depth_top_m, depth_bottom_m, strain_per_bar[, strain_per_bar_uncertainty])
and a field porosity log (depth_top_m, depth_bottom_m, porosity) are drawn when given.
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
# NAM reservoir model at the Zeerijp cell (Bourne & Oates data package; README.md): compaction over a
# gross thickness of 265.95 m.
NAM_MODEL = [(2015.0, 0.2843), (2016.0, 0.2874), (2017.0, 0.2903)]
NAM_THICKNESS = 265.95
STYLE = {"dem": ("C0", "DEM (SSCM digital sandstone)"), "linear": ("C1", "linear C_m"), "rticm": ("C2", "RTiCM (NAM 2021)")}


def read(path):
    lines = open(path).read().splitlines()
    comments = [l[1:].strip() for l in lines if l.startswith("#")]
    rows = list(csv.DictReader(l for l in lines if l and not l.startswith("#")))
    return comments, rows


def col(rows, key):
    return [float(r[key]) for r in rows]


def steps(top, bottom, values):
    x, y = [], []
    for t, b, v in zip(top, bottom, values):
        x += [v, v]
        y += [t, b]
    return x, y


def main():
    out = Path(sys.argv[1])
    field = sys.argv[sys.argv.index("--field") + 1] if "--field" in sys.argv else None
    field_phi = sys.argv[sys.argv.index("--field-porosity") + 1] if "--field-porosity" in sys.argv else None
    style = dict(STYLE)
    for d in sorted(out.glob("dem_s*")):
        if d.name[len("dem_s"):].isdigit():
            style[d.name] = ("C0", f"DEM, sample seed {d.name[len('dem_s'):]}")
    dash = {k: (":" if k.startswith("dem_s") else "-") for k in style}
    runs = {k: read(out / k / "compaction_log.csv") for k in style if (out / k / "compaction_log.csv").exists()}
    # A run that stopped before the window's end has no window rate: its "strain per bar" is over
    # the steps it took, and its label says so.
    names = {k: style[k][1] + ("" if not any("window not reached" in c for c in runs[k][0]) else
                               " (stopped before the window: mean rate of the run)") for k in runs}
    series = {k: read(out / k / "time_series.csv")[1] for k in runs}
    if not runs:
        sys.exit(f"plot.py: no runs under {out}")
    first = next(iter(runs.values()))
    source = next((c for c in first[0] if c.startswith("porosity from")), "")
    illustrative = "reconstructed" in source
    label = ("ILLUSTRATIVE porosity log (not the measured Zeerijp-3a log)" if illustrative
             else "measured ZRP-3A core-plug porosity, blocks by position in the cored interval")
    rows0 = first[1]
    top, bottom = col(rows0, "depth_top_m"), col(rows0, "depth_bottom_m")

    # --- compaction log
    fig, ax = plt.subplots(1, 3, figsize=(13, 7), sharey=True)
    x, y = steps(top, bottom, col(rows0, "porosity"))
    ax[0].plot(x, y, color="k", label="block porosity")
    if "dem" in runs:
        x, y = steps(top, bottom, col(runs["dem"][1], "sample_porosity_in_situ"))
        ax[0].plot(x, y, color="C0", ls="--", label="DEM sample at in-situ stress")
    if field_phi:
        _, fr = read(field_phi)
        x, y = steps(col(fr, "depth_top_m"), col(fr, "depth_bottom_m"), col(fr, "porosity"))
        ax[0].plot(x, y, color="C3", label="field porosity log")
    ax[0].set_xlabel("porosity (-)")
    ax[0].set_ylabel("depth (m TVD)")
    for k, (c, r) in runs.items():
        color, name = style[k][0], names[k]
        x, y = steps(top, bottom, [100 * v for v in col(r, "strain_at_window_end")])
        ax[1].plot(x, y, color=color, ls=dash[k], label=name)
        x, y = steps(top, bottom, [1e5 * v for v in col(r, "strain_per_bar")])
        ax[2].plot(x, y, color=color, ls=dash[k], label=name)
        if k == "dem" and (out / "zeerijp3a_log.csv").exists():
            # The DEM rate at the window's state over +-5 bar with its solver and seed parts
            # (make_log.py); the one-step window rate is the line above.
            _, lg = read(out / "zeerijp3a_log.csv")
            mid = [(a + b) / 2 for a, b in zip(col(lg, "depth_top_m"), col(lg, "depth_bottom_m"))]
            centred = col(lg, "dem_strain_per_bar_centred")
            if all(v == v for v in centred):
                x, y = steps(top, bottom, [1e5 * v for v in centred])
                ax[2].plot(x, y, color="C4", lw=1.2, label="DEM at the window's state, +-5 bar (zeerijp3a_log.csv)")
                ax[2].errorbar([1e5 * v for v in centred], mid, xerr=[1e5 * v for v in col(lg, "u_total_centred")],
                               fmt="none", ecolor="C4", elinewidth=0.8, capsize=1.5,
                               label="its solver and seed parts (1 sd)")
            # The one-step window rate with the whole budget (u_total: solver, seed, size, Biot,
            # pressure; the parts not quantified are not in it).
            ax[2].errorbar([1e5 * v for v in col(lg, "dem_strain_per_bar")], mid,
                           xerr=[1e5 * v for v in col(lg, "u_total")], fmt="none", ecolor=color, elinewidth=0.8,
                           capsize=1.5, label="DEM uncertainty budget u_total (zeerijp3a_log.csv)")
        bad = [r2 for r2 in r if r2["status"] not in ("0", "0.0")]
        for r2 in bad:
            ax[2].axhspan(float(r2["depth_top_m"]), float(r2["depth_bottom_m"]), color=color, alpha=0.15)
    ax[1].axvspan(0.1, 0.2, color="0.85", label="field centre 0.1-0.2 % (NAM 2013)")
    nam = NAM_MODEL[1][1] / NAM_THICKNESS * 100
    ax[1].axvline(nam, color="C3", ls=":", label=f"NAM reservoir model 2016 mean ({nam:.3f} %)")
    ax[1].set_xlabel("cumulative vertical strain, Nov 2016 (%)")
    if field:
        _, fr = read(field)
        mid = [(a + b) / 2 for a, b in zip(col(fr, "depth_top_m"), col(fr, "depth_bottom_m"))]
        err = [1e5 * float(r.get("strain_per_bar_uncertainty") or 0) for r in fr]
        ax[2].errorbar([1e5 * v for v in col(fr, "strain_per_bar")], mid, xerr=err, fmt="s", color="C3", ms=3,
                       label="field (DSS)")
    ax[2].axvline(0.42, color="C3", ls=":", label="NAM model secant since 1960, ~4.2e-6 /bar (README)")
    ax[2].set_xlabel("strain per bar, Apr-Nov 2016 (1e-5 /bar)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="lower left")
    ax[0].invert_yaxis()
    fig.suptitle(f"Zeerijp-3a column — {label}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "compaction_log.png", dpi=110)

    # --- strain per bar against porosity
    fig, a = plt.subplots(figsize=(7, 5))
    for k, (c, r) in runs.items():
        color, name = style[k][0], names[k]
        a.plot(col(r, "porosity"), [1e5 * v for v in col(r, "strain_per_bar")], "o" if dash[k] == "-" else "x",
               color=color, ms=4, label=name)
    _, lab = read(HERE / "lab_path_rates.csv")
    a.errorbar(col(lab, "porosity"), [1e5 * v for v in col(lab, "strain_per_bar")],
               yerr=[1e5 * float(r["strain_per_bar"]) * float(r["scatter_fraction"]) for r in lab], fmt="s-", color="k",
               mfc="none", label="DEM, lab path 35-67 MPa (uniaxial_sweep)")
    if field:
        _, fr = read(field)
        if field_phi:
            _, pr = read(field_phi)
            a.plot(col(pr, "porosity"), [1e5 * v for v in col(fr, "strain_per_bar")], "s", color="C3", ms=3,
                   label="field (DSS)")
    a.set_xlabel("porosity (-)")
    a.set_ylabel("strain per bar (1e-5 /bar)")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
    a.set_title(f"strain per bar, Apr-Nov 2016 — {label}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "rate_vs_porosity.png", dpi=110)

    # --- compaction through time
    fig, a = plt.subplots(figsize=(8, 5))
    thickness = bottom[-1] - top[0]
    for k, ts in series.items():
        color, name = style[k]
        a.plot(col(ts, "decimal_year"), [100 * v / thickness for v in col(ts, "total_compaction_m")], color=color,
               ls=dash[k],
               label=f"{name}: {series[k][-1]['total_compaction_m'][:6]} m over {thickness:.0f} m")
    a.plot([t for t, _ in NAM_MODEL], [100 * c / NAM_THICKNESS for _, c in NAM_MODEL], "o", color="C3",
           label="NAM reservoir model, Zeerijp cell (levelling-matched)")
    a.axhspan(0.1, 0.2, color="0.85", label="field centre 0.1-0.2 %")
    a.set_xlabel("year")
    a.set_ylabel("mean vertical strain of the column (%)")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
    a.set_title(f"Zeerijp-3a column — {label}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "compaction_time.png", dpi=110)
    print(f"-> {out}/compaction_log.png, rate_vs_porosity.png, compaction_time.png")


if __name__ == "__main__":
    main()
