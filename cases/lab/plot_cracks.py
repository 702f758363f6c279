#!/usr/bin/python3
"""Fig. 11 analogue: crack statistics of the failed grains of one or more `sscm-rve run` outputs
(results.h5 /failed_grains): (a) the angle between the two critical cracks of each failed grain,
(b) the acute angle between each critical crack (grain centre -> contact) and the axial (z)
direction. Mehranpour et al. (2021) report that raising P_c from 20 to 40 MPa shifts (a) toward
acute angles and (b) toward cracks from contacts normal to the axis.
Usage: plot_cracks.py OUT.png RUNDIR [RUNDIR ...]"""
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def angles(run):
    with h5py.File(os.path.join(run, "results.h5"), "r") as f:
        a = f["failed_grains/crack_a"][:].reshape(-1, 3)
        b = f["failed_grains/crack_b"][:].reshape(-1, 3)
    between = np.degrees(np.arccos(np.clip(np.sum(a * b, axis=1), -1, 1)))
    both = np.vstack([a, b])
    to_axis = np.degrees(np.arccos(np.clip(np.abs(both[:, 2]), 0, 1)))
    return between, to_axis


def main(png, runs):
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for run in runs:
        between, to_axis = angles(run)
        label = f"{os.path.basename(os.path.normpath(run))} ({len(between)} grains)"
        ax[0].hist(between, bins=np.arange(0, 181, 15), histtype="step", density=True, label=label)
        ax[1].hist(to_axis, bins=np.arange(0, 91, 10), histtype="step", density=True, label=label)
    ax[0].set_xlabel("angle between the two critical cracks (°)")
    ax[1].set_xlabel("acute angle between a critical crack and the axial direction (°)")
    for a in ax:
        a.set_ylabel("probability density (1/°)")
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print("wrote", png)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
