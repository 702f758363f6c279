#!/usr/bin/python3
"""Section 5 of Mehranpour et al. (2021), the initial-horizontal-stress sensitivity: compaction rate
(axial strain per bar, sigma1' 35 -> 67 MPa at zero lateral strain) against the in-situ sigma_h',
for a high- and a low-porosity sample. Runs that did not reach the in-situ state, broke down or
were not quasi-static are marked with their status, not plotted as if valid.
Usage: plot.py SWEEP_RUNS REFERENCE_RUNS
  SWEEP_RUNS      holds phi265_sh18/, phi13_sh10/, ... (`cases/lab/run_all.sh cases/lab/sigma_h_sweep/*.toml`)
  REFERENCE_RUNS  holds the 22 MPa runs phi265/ and phi13/ (out/lab_runs/uniaxial_sweep)
Writes SWEEP_RUNS/sigma_h_sweep.png and SWEEP_RUNS/sigma_h_sweep.csv, and prints the table."""
import csv
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

SAMPLES = {"phi265": ("26.5 % (high group)", "tab:red"), "phi13": ("13 % (low group)", "tab:blue")}


def load(path):
    s = json.load(open(path))
    case = os.path.basename(os.path.dirname(path))
    sample = case.split("_sh")[0]
    r = s["results"]
    sh = r.get("sigma3_MPa", [None])[0] if s["status"] == "ok" else None
    return {
        "case": case,
        "sample": sample,
        "sigma_h_MPa": float(case.split("_sh")[1]) if "_sh" in case else 22.0,
        "sigma_h_reached_MPa": sh,
        "status": s["status"],
        "failed_stage": s.get("failed_stage", ""),
        "rate": r.get("compaction_rate_per_bar") if s["status"] == "ok" else None,
        "tangent": r.get("compaction_rate_per_bar_tangent") if s["status"] == "ok" else None,
        "broken_grains": r.get("broken_grains", s.get("broken_grains")),
        "reached_MPa": r.get("depletion_reached_MPa"),
        "sigma1_MPa": r.get("sigma1_MPa", []),
        # The stages' targets: equal across runs (the measured sigma1_MPa differ within the stress
        # tolerance; older summary.json files stored the targets in sigma1_MPa).
        "sigma1_target_MPa": r.get("sigma1_target_MPa", r.get("sigma1_MPa", [])),
        "strain": r.get("axial_strain_from_in_situ", []),
        "wall_s": s["wall_seconds"],
    }


def main(sweep, ref):
    rows = [load(f) for f in sorted(glob.glob(os.path.join(sweep, "*_sh*", "summary.json")))]
    rows += [load(os.path.join(ref, k, "summary.json")) for k in SAMPLES if os.path.exists(os.path.join(ref, k, "summary.json"))]
    rows.sort(key=lambda x: (x["sample"], -x["sigma_h_MPa"]))
    # A run that broke down during the depletion still has equilibrated states up to its last
    # completed stage. Compare every run of a sample over the range all of them completed:
    # secant rate 35 MPa -> that common sigma1'.
    for sample in SAMPLES:
        mine = [x for x in rows if x["sample"] == sample and len(x["sigma1_MPa"]) > 1]
        if not mine:
            continue
        common = min(x["sigma1_target_MPa"][-1] for x in mine)
        for x in mine:
            k = x["sigma1_target_MPa"].index(common)
            x["common_MPa"] = common
            # Per bar of the measured stress change.
            x["rate_common"] = x["strain"][k] / ((x["sigma1_MPa"][k] - x["sigma1_MPa"][0]) * 10.0)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    for sample, (label, color) in SAMPLES.items():
        mine = [x for x in rows if x["sample"] == sample and "rate_common" in x]
        if mine:
            ax2.plot([x["sigma_h_MPa"] for x in mine], [x["rate_common"] for x in mine], "o-", color=color,
                     label=f"{label}: 35→{mine[0]['common_MPa']:g} MPa")
            for x in rows:
                if x["sample"] == sample and "rate_common" not in x:
                    ax2.axvline(x["sigma_h_MPa"], color=color, ls=":", lw=1)
                    ax2.text(x["sigma_h_MPa"], 0.03, f"{sample}: {x['status']} before the in-situ state", color=color,
                             rotation=90, transform=ax2.get_xaxis_transform(), fontsize=7, ha="right")
            for x in mine:
                if x["status"] != "ok":
                    ax2.annotate(f"{x['status']} at {x['reached_MPa'] + 1:g} MPa", (x["sigma_h_MPa"], x["rate_common"]),
                                 textcoords="offset points", xytext=(4, 6), fontsize=7, color=color)
        ok = [x for x in rows if x["sample"] == sample and x["rate"] is not None]
        ax.plot([x["sigma_h_MPa"] for x in ok], [x["rate"] for x in ok], "o-", color=color, label=f"{label}: mean rate 35→67 MPa")
        ax.plot([x["sigma_h_MPa"] for x in ok], [x["tangent"] for x in ok], "^--", color=color, mfc="none", label=f"{label}: tangent at 67 MPa")
        for x in rows:
            if x["sample"] == sample and x["rate"] is None:
                where = f"in stage {x['failed_stage']}" if x["failed_stage"] else ""
                ax.axvline(x["sigma_h_MPa"], color=color, ls=":", lw=1)
                ax.text(x["sigma_h_MPa"], 0.03, f"{sample}: {x['status']} {where}", color=color, rotation=90,
                        transform=ax.get_xaxis_transform(), fontsize=7, ha="right")
    ax.set_xlabel("initial horizontal effective stress σh' (MPa)  (σ1' = 35 MPa in situ)")
    ax.set_ylabel("compaction rate (axial strain per bar)")
    ax.set_title("Uniaxial-strain depletion from a lower σh' (section 5 sensitivity)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax2.set_xlabel("initial horizontal effective stress σh' (MPa)")
    ax2.set_ylabel("secant compaction rate (axial strain per bar)")
    ax2.set_title("over the range every run of the sample completed")
    ax2.set_ylim(bottom=0)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(sweep, "sigma_h_sweep.png")
    fig.savefig(png, dpi=120)
    with open(os.path.join(sweep, "sigma_h_sweep.csv"), "w", newline="") as f:
        keys = [k for k in rows[0] if k not in ("sigma1_MPa", "sigma1_target_MPa", "strain")] + ["common_MPa", "rate_common"]
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    print("| case | σh' (MPa) | status | rate 35→67 (1/bar) | vs 22 MPa | secant rate over the common range (1/bar) | vs 22 MPa | tangent at 67 (1/bar) | broken grains | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    base = {x["sample"]: x["rate"] for x in rows if x["sigma_h_MPa"] == 22.0}
    base_common = {x["sample"]: x.get("rate_common") for x in rows if x["sigma_h_MPa"] == 22.0}
    for x in rows:
        rel = f"{100 * (x['rate'] / base[x['sample']] - 1):+.0f} %" if x["rate"] and base.get(x["sample"]) else "—"
        status = x["status"] if x["status"] == "ok" else f"**{x['status']}**" + (f" in {x['failed_stage']}" if x["failed_stage"] else "")
        fmt = lambda v: f"{v:.3g}" if v is not None else "—"
        rc, bc = x.get("rate_common"), base_common.get(x["sample"])
        common = f"{rc:.3g} (35→{x['common_MPa']:g})" if rc else "—"
        rel_c = f"{100 * (rc / bc - 1):+.0f} %" if (rc and bc) else "—"
        print(f"| {x['case']} | {x['sigma_h_MPa']:g} | {status} | {fmt(x['rate'])} | {rel} | {common} | {rel_c} | {fmt(x['tangent'])} | {x['broken_grains']} | {x['wall_s']:.0f} |")
    print("wrote", png)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
