#!/usr/bin/python3
"""Figure of a generated digital sample (output folder of `sscm-rve pack`):
(a) diameter distribution against the uniform-by-number target, (b) contacts per particle,
(c) generation overlaps (cancelled by reference gaps), (d) a slice through the sample.
Usage: plot_packing.py OUTDIR  ->  OUTDIR/packing.png"""
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle


def main(out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    with h5py.File(os.path.join(out, "packing.h5"), "r") as f:
        snap = f["snapshots/000000"]
        pos = snap["position"][:]
        rad = snap["radius"][:]
        pairs = f["packing/pair_index"][:]
        ref = f["packing/pair_reference_overlap"][:]
    d_um = 2e6 * rad
    fig, ax = plt.subplots(2, 2, figsize=(11, 9))
    a = ax[0, 0]
    a.hist(d_um, bins=30, density=True, color="0.6", label="generated")
    lo, hi = summary["d_min_um"], summary["d_max_um"]
    a.plot([lo, lo, hi, hi], [0, 1 / (hi - lo), 1 / (hi - lo), 0], "k-", label="uniform by number")
    a.set_xlabel("diameter (µm)")
    a.set_ylabel("probability density (1/µm)")
    a.set_title(f"(a) {summary['particles']} spheres, porosity {summary['porosity']:.3f}")
    a.legend()
    a = ax[0, 1]
    z = np.bincount(pairs.ravel(), minlength=len(rad))
    a.hist(z, bins=np.arange(z.max() + 2) - 0.5, color="0.6")
    a.set_xlabel("particle-particle contacts per sphere")
    a.set_ylabel("spheres")
    a.set_title(f"(b) {summary['contacts']} contacts, coordination {summary['coordination_number']:.2f} (walls counted)")
    a = ax[1, 0]
    rel = ref / (rad[pairs[:, 0]] + rad[pairs[:, 1]])
    a.hist(100 * rel, bins=40, color="0.6")
    a.set_xlabel("generation overlap / (r_i + r_j) (%)")
    a.set_ylabel("contacts")
    a.set_title(f"(c) overlaps cancelled by reference gaps; max force {summary['max_contact_force_N']:.2g} N")
    a = ax[1, 1]
    box = summary["box_mm"]
    yc = 0.5 * box[1] * 1e-3
    cut = np.abs(pos[:, 1] - yc) < rad
    r_cut = np.sqrt(np.maximum(rad[cut] ** 2 - (pos[cut, 1] - yc) ** 2, 0))
    circles = [Circle((1e3 * x, 1e3 * zz), 1e3 * r) for x, zz, r in zip(pos[cut, 0], pos[cut, 2], r_cut)]
    a.add_collection(PatchCollection(circles, facecolor="0.7", edgecolor="k", linewidth=0.3))
    a.set_xlim(0, box[0])
    a.set_ylim(0, box[2])
    a.set_aspect("equal")
    a.set_xlabel("x (mm)")
    a.set_ylabel("z (mm)")
    a.set_title("(d) section y = L/2")
    fig.suptitle(f"Digital sample {summary['case']} (seed {summary['seed']}), Mehranpour et al. (2021) recipe")
    fig.tight_layout()
    png = os.path.join(out, "packing.png")
    fig.savefig(png, dpi=120)
    print("wrote", png)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
