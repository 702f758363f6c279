#!/usr/bin/env python3
"""Numbers behind cases/lab/README.md, "Interpretation choices".

Usage: compare.py RUNDIR...   (run folders of `sscm-rve run`, made by run.sh)
Prints, per run, what its protocol measures:
  triaxial:  peak q (summary.json), the volumetric strain of the shear stage at the peak, its
             largest value before the peak (where compaction turns to dilation), and the
             dilatancy rate -d eps_v / d eps_z over the last 0.002 of axial strain before the peak;
  hydrostatic cycles: permanent eps_v per cycle, and the reloading secant bulk modulus
             K = (p_prev_peak - 5 MPa) / (eps_v(p_prev_peak) - eps_v(5 MPa)) of each reload,
             plus the axial and lateral strains from the 5 MPa state to each peak (the compliances);
  uniaxial depletion: the compaction rates and the lateral stress path d sigma_x / d sigma_z.
Every run also prints film_resets (contacts whose compacted clay film was erased).
"""
import csv
import json
import sys


def rows_of(run):
    with open(f"{run}/curves.csv") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(l for l in f if not l.startswith("#"))]


def at_stress(rows, key, p):
    """eps (key) where mean stress first reaches p along rows, linear interpolation."""
    for a, b in zip(rows, rows[1:]):
        if (a["mean_stress_MPa"] - p) * (b["mean_stress_MPa"] - p) <= 0 and a["mean_stress_MPa"] != b["mean_stress_MPa"]:
            t = (p - a["mean_stress_MPa"]) / (b["mean_stress_MPa"] - a["mean_stress_MPa"])
            return a[key] + t * (b[key] - a[key])
    return float("nan")


def triaxial(run, d, rows):
    stages = d["stages"]
    shear = [r for r in rows if r["stage"] >= 0 and "axial" in stages[str(int(r["stage"]))]]
    ez0, ev0 = shear[0]["eps_z"], shear[0]["eps_vol"]
    ez = [r["eps_z"] - ez0 for r in shear]
    ev = [r["eps_vol"] - ev0 for r in shear]
    q = [r["differential_stress_MPa"] for r in shear]
    k = max(range(len(q)), key=lambda i: q[i])
    j = min(range(k + 1), key=lambda i: abs(ez[i] - (ez[k] - 0.002)))
    rate = -(ev[k] - ev[j]) / (ez[k] - ez[j])
    res = d["results"]
    return (f"peak q {res['peak_differential_stress_MPa']:.3f} MPa at eps_z {res['axial_strain_at_peak']:.5f}; "
            f"shear-stage eps_v at peak {ev[k]:.4e}, largest {max(ev[:k + 1]):.4e}; "
            f"-deps_v/deps_z before peak {rate:.4f}")


def cycles(run, d, rows):
    res = d["results"]
    peaks = res["peaks_MPa"]
    base = res["reference_state_MPa"]
    out = ["permanent eps_v " + " ".join(f"{x:.4e}" for x in res["permanent_volumetric_strain"])]
    stages = d["stages"]
    ks = []
    for n in range(1, len(peaks)):
        name = f"load to {peaks[n]:g} MPa"
        idx = [int(k) for k, v in stages.items() if v == name]
        if not idx:
            continue
        seg = [r for r in rows if int(r["stage"]) == idx[0]]
        prev_unload = [r for r in rows if int(r["stage"]) == idx[0] - 1]
        seg = prev_unload[-1:] + seg
        e0 = seg[0]["eps_vol"]
        e1 = at_stress(seg, "eps_vol", peaks[n - 1])
        ks.append((peaks[n - 1] - base) / (e1 - e0) * 1e-3)
    out.append("reload K (GPa, 5 MPa -> previous peak) " + " ".join(f"{k:.3f}" for k in ks))
    comp = []
    ref = [r for r in rows if r["equilibrium"] == 1 and int(r["stage"]) == 0][-1]  # consolidated to 5 MPa
    for n, p in enumerate(peaks):
        seg = [r for r in rows if r["equilibrium"] == 1 and abs(r["mean_stress_MPa"] - p) < 0.02 * p]
        if seg:
            r = seg[0]
            ex = 0.5 * (r["eps_x"] + r["eps_y"] - ref["eps_x"] - ref["eps_y"])
            comp.append(f"{p:g}: eps_z {r['eps_z'] - ref['eps_z']:.4e} eps_x {ex:.4e}")
    out.append("strains from 5 MPa at peaks " + "; ".join(comp))
    return " | ".join(out)


def uniaxial(run, d, rows):
    res = d["results"]
    eq = [r for r in rows if r["equilibrium"] == 1 and r["sigma_z_MPa"] > 34]
    a, b = eq[0], eq[-1]
    path = (a["sigma_x_MPa"] + a["sigma_y_MPa"] - b["sigma_x_MPa"] - b["sigma_y_MPa"]) / 2 / (a["sigma_z_MPa"] - b["sigma_z_MPa"])
    keys = [k for k in res if "rate" in k or "per_bar" in k]
    return "; ".join(f"{k} {res[k]:.4e}" for k in keys if isinstance(res[k], float)) + f"; dsigma_x/dsigma_z {path:.4f}; eps_z end {b['eps_z']:.4e}"


for run in sys.argv[1:]:
    try:
        d = json.load(open(f"{run}/summary.json"))
    except FileNotFoundError:
        continue  # not a run folder (e.g. out/interpretation/cases/)
    rows = rows_of(run)
    stages = " ".join(d["stages"].values())
    kind = triaxial if "axial loading" in stages else cycles if "unload from" in stages else uniaxial
    try:
        what = kind(run, d, rows)
    except (KeyError, ValueError, IndexError, ZeroDivisionError) as error:
        what = f"(could not read: {error!r})"
    print(f"{run.rstrip('/').split('/')[-1]} [{d['status']}, {d['grains_initial']} grains, film_resets {d['film_resets']}, "
          f"broken {d['broken_grains']}, {d['wall_seconds']:.0f} s]: {what}")
