#!/usr/bin/python3
"""Affine estimate of the elastic hydrostatic response of the digital samples under eq. 1 of the
SSCM (Mehranpour et al. 2021), beside the DEM's elastic case.

  /usr/bin/python3 cases/lab/affine/affine_estimate.py [OUT]   (OUT: out/affine; DEM runs from out/lab_runs)

For each sample (phi134, phi215, phi264) it reads the generated packing (OUT/<sample>/packing.h5,
made by `build/bin/sscm-rve pack cases/lab/<sample>/sample.toml --out OUT/<sample>` when missing)
and the [material] of cases/lab/<sample>/elastic.toml, and imposes an affine isotropic strain on
every contact of the packing: the normal overlap of a pair at branch length d is d eps_v / 3
(the generated overlaps are cancelled by the reference gap, as in the DEM). Each contact carries
eq. 1's force

    F(x) = E_g / L (A_ini x + C_el / 2 max(0, x - delta_c)^2),  A_ini = pi (R_r min(R1, R2))^2, L = R1 + R2,

and the mean stress is the Love-Weber sum p = sum_c F_c d_c / (3 V) over the box volume V. No
relaxation, no new contacts: an upper bound on stiffness in the affine sense, with the SI reading
of eq. 1 in dem/contact/README.md. It prints, per sample, the
volumetric strain between 5 and 40 MPa and the secant bulk moduli K(5-10), K(30-40) with their
ratio, next to the DEM elastic case's (out/lab_runs/<sample>/elastic/summary.json) when present,
and writes OUT/affine_estimate.csv.
"""
import csv
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[3]
SAMPLES = ["phi134", "phi215", "phi264"]


def packing(out, sample):
    h5 = out / sample / "packing.h5"
    if not h5.exists():
        subprocess.run([str(ROOT / "build/bin/sscm-rve"), "pack", str(ROOT / f"cases/lab/{sample}/sample.toml"),
                        "--out", str(out / sample), "--quiet"], check=True)
    with h5py.File(h5) as f:
        x = f["snapshots/000000/position"][...]
        r = f["snapshots/000000/radius"][...]
        pairs = f["packing/pair_index"][...].reshape(-1, 2)
    return x, r, pairs


def material(sample):
    case = tomllib.loads((ROOT / f"cases/lab/{sample}/elastic.toml").read_text())
    m = case["material"]
    s = tomllib.loads((ROOT / f"cases/lab/{sample}/sample.toml").read_text())["sample"]
    box = [b * 1e-3 * s.get("size_factor", 1.0) for b in s["box_mm"]]
    return m["E_g_GPa"] * 1e9, m["R_r"], m["C_el"] * 1e-3, m["delta_c_um"] * 1e-6, box


def affine_curve(sample, out):
    x, r, pairs = packing(out, sample)
    E, R_r, C_el, delta_c, box = material(sample)
    i, j = pairs[:, 0], pairs[:, 1]
    d = np.linalg.norm(x[i] - x[j], axis=1)  # branch length (the box is walled: no periodic images)
    L = r[i] + r[j]
    A = math.pi * (R_r * np.minimum(r[i], r[j])) ** 2
    V = box[0] * box[1] * box[2]

    def p(eps_v):
        xo = d * eps_v / 3.0
        F = E / L * (A * xo + 0.5 * C_el * np.maximum(0.0, xo - delta_c) ** 2)
        return float(np.sum(F * d) / (3.0 * V))

    # eps_v at a mean stress by bisection (p is increasing).
    def eps_at(target):
        lo, hi = 0.0, 0.2
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if p(mid) < target else (lo, mid)
        return 0.5 * (lo + hi)

    e = {s: eps_at(s * 1e6) for s in (5, 10, 30, 40)}
    return {"contacts": len(pairs), "eps_5_40": e[40] - e[5], "K_5_10_GPa": 5e6 / (e[10] - e[5]) * 1e-9,
            "K_30_40_GPa": 10e6 / (e[40] - e[30]) * 1e-9}


def dem(sample):
    import json
    f = ROOT / f"out/lab_runs/{sample}/elastic/summary.json"
    if not f.exists():
        return None
    s = json.loads(f.read_text())
    res = s["results"]
    return res


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out/affine"
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    print("| sample | contacts | affine: eps_v 5->40 MPa | K(5-10) GPa | K(30-40) GPa | ratio |")
    print("|---|---|---|---|---|---|")
    for sample in SAMPLES:
        a = affine_curve(sample, out)
        ratio = a["K_30_40_GPa"] / a["K_5_10_GPa"]
        print(f"| {sample} | {a['contacts']} | {a['eps_5_40']:.3e} | {a['K_5_10_GPa']:.2f} | {a['K_30_40_GPa']:.2f} | "
              f"{ratio:.2f} |")
        rows.append({"sample": sample, **a, "ratio": ratio})
    with open(out / "affine_estimate.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"-> {out / 'affine_estimate.csv'}")


if __name__ == "__main__":
    main()
