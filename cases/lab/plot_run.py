#!/usr/bin/python3
"""Figure of one `sscm-rve run` output folder: the stress-strain path of the protocol, grain
failure, and the quasi-static indicators (unbalanced-force ratio, inertial number). A run that
did not end with status ok is marked as such (breakdown, not_quasi_static, ...).
Usage: plot_run.py OUTDIR  ->  OUTDIR/curves.png"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def load(out):
    rows = [r for r in csv.reader(l for l in open(os.path.join(out, "curves.csv")) if not l.startswith("#"))]
    head, data = rows[0], np.array(rows[1:], float)
    return {h: data[:, k] for k, h in enumerate(head)}


def main(out):
    s = json.load(open(os.path.join(out, "summary.json")))
    c = load(out)
    res = s["results"]
    eq = c["equilibrium"] > 0.5
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    a = ax[0]
    if "sigma1_MPa" in res:  # uniaxial-strain depletion
        st = int(c["stage"][eq][1]) if eq.sum() > 1 else 0
        a.plot(c["eps_z"], c["sigma_z_MPa"], "-", color="0.7", lw=0.8, label="path")
        eps = np.array(res["axial_strain_from_in_situ"]) + c["eps_z"][eq][1] if eq.sum() > 1 else []
        a.plot(np.array(res["axial_strain_from_in_situ"]) + (c["eps_z"][eq][1] if eq.sum() > 1 else 0),
               res["sigma1_MPa"], "ko", ms=3, label="σ1' (equilibria)")
        a.plot(np.array(res["axial_strain_from_in_situ"]) + (c["eps_z"][eq][1] if eq.sum() > 1 else 0),
               res["sigma3_MPa"], "s", color="tab:blue", ms=3, label="σ3' (zero lateral strain)")
        a.set_xlabel("axial strain ε_z")
        a.set_ylabel("effective stress (MPa)")
        rate = res.get("compaction_rate_per_bar")
        if rate is not None:
            a.set_title(f"uniaxial strain: {rate:.3g} /bar (mean), {res['compaction_rate_per_bar_tangent']:.3g} /bar (tangent)")
        del st
    elif "confining_MPa" in res:  # triaxial
        a.plot(c["eps_z"], c["differential_stress_MPa"], "k-", lw=1)
        a.set_xlabel("axial strain ε_z")
        a.set_ylabel("differential stress q (MPa)")
        # A peak only past a maximum; a breakdown run ends with q at breakdown.
        if res.get("past_peak") and "peak_differential_stress_MPa" in res:
            what = f"peak q = {res['peak_differential_stress_MPa']:.1f} MPa"
        elif "breakdown_differential_stress_MPa" in res:
            what = f"q at breakdown = {res['breakdown_differential_stress_MPa']:.1f} MPa (no peak)"
        else:
            what = f"largest q = {res.get('max_differential_stress_MPa', res.get('peak_differential_stress_MPa', 0)):.1f} MPa (no peak)"
        a.set_title(f"triaxial P_c = {res['confining_MPa']:g} MPa: {what}")
    else:  # hydrostatic
        a.plot(c["eps_vol"], c["mean_stress_MPa"], "k-", lw=1)
        a.plot(c["eps_vol"][eq], c["mean_stress_MPa"][eq], "ko", ms=3)
        a.set_xlabel("volumetric strain")
        a.set_ylabel("mean effective stress (MPa)")
        if "permanent_volumetric_strain" in res:
            perm = ", ".join(f"{100 * x:.2f}" for x in res["permanent_volumetric_strain"])
            a.set_title(f"hydrostatic cycles\npermanent ε_v (%): {perm}", fontsize=10)
    a = ax[1]
    hydro = "permanent_volumetric_strain" in res
    a.plot(c["eps_vol"] if hydro else c["eps_z"], c["broken_grains"], "r-")
    a.set_xlabel("volumetric strain" if hydro else "axial strain ε_z")
    a.set_ylabel("broken (removed) grains")
    a.set_title(f"{s['broken_grains']} of {s['grains_initial']} grains failed")
    a = ax[2]
    a.semilogy(c["step"], np.maximum(c["unbalanced_force_ratio"], 1e-12), label="unbalanced-force ratio")
    a.semilogy(c["step"], np.maximum(c["inertial_number"], 1e-12), label="inertial number")
    a.axhline(s["equilibrium_unbalanced_ratio"], color="tab:blue", ls=":", lw=0.8)
    a.axhline(s["max_inertial_number"], color="tab:orange", ls=":", lw=0.8)
    a.set_xlabel("step")
    a.legend(fontsize=8)
    a.set_title("quasi-static indicators (dotted: thresholds)")
    status = s["status"]
    title = f"{s['case']}: status {status}, {s['wall_seconds']:.0f} s"
    fig.suptitle(title, color="k" if status == "ok" else "red")
    if status != "ok":
        for a in ax[:2]:
            a.text(0.5, 0.5, status.upper() + "\n(in: " + s.get("failed_stage", "") + ")", transform=a.transAxes,
                   ha="center", va="center", color="red", alpha=0.5, fontsize=14)
    fig.tight_layout()
    png = os.path.join(out, "curves.png")
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
