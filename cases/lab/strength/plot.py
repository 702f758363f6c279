#!/usr/bin/python3
"""Strength of the 21.5 % sample against the removed-grain fraction.

Reads the runs of this folder's cases (RUNS/<case>/curves.csv and summary.json; default
out/lab_runs/strength) and draws q = sigma_z' - (sigma_x' + sigma_y')/2 against the fraction of
the grains removed (failed with two critical cracks, eq. 6 of Mehranpour et al. 2021) and against
the axial strain, at P_c = 20 and 40 MPa. A run with a removed-grain limit L stops at the first
control check where more than L of the grains are gone; nothing before depends on L, so the
runs with limits of 5 and 10 % are the 20 % run cut there (marked on the curves). The
quasi-static variant (hold_after_removal) is drawn through its equilibria only: the states
after each removal hold, when the forces are balanced again.
Prints the table of README.md (markdown). Usage: plot.py [RUNS] [OUT.png]"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
runs = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "..", "out", "lab_runs", "strength")
png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "q_vs_removed.png")
CASES = {"pc20_limit20": ("P_c = 20 MPa", "tab:blue", False), "pc40_limit20": ("P_c = 40 MPa", "tab:red", False),
         "pc20_hold": ("P_c = 20 MPa, hold after removal", "tab:cyan", True),
         "pc40_hold": ("P_c = 40 MPa, hold after removal", "tab:orange", True)}
LIMITS = (0.05, 0.10, 0.20)


def load(case):
    d = os.path.join(runs, case)
    if not os.path.exists(os.path.join(d, "summary.json")):
        return None
    rows = list(csv.reader(l for l in open(os.path.join(d, "curves.csv")) if not l.startswith("#")))
    c = {h: np.array([float(r[k]) for r in rows[1:]]) for k, h in enumerate(rows[0])}
    s = json.load(open(os.path.join(d, "summary.json")))
    loading = c["stage"] >= 1  # stage 0: the hydrostatic consolidation
    eps0 = c["eps_z"][c["stage"] == 0][-1]
    return dict(s=s, q=c["differential_stress_MPa"][loading], eps=c["eps_z"][loading] - eps0,
                removed=c["broken_grains"][loading] / s["grains_initial"], eq=c["equilibrium"][loading] > 0.5)


def at_limit(run, limit):
    """q, strain and largest q before where a run with this removed-grain limit would stop (the
    first sampled state past the limit; the run's own last state for its own limit)."""
    past = np.nonzero(run["removed"] > limit)[0]
    if len(past) == 0:
        return None
    k = past[0]
    return dict(q=run["q"][k], eps=run["eps"][k], q_max=run["q"][: k + 1].max(), removed=run["removed"][k])


def main():
    data = {c: load(c) for c in CASES}
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5))
    table = ["| case | grains with one critical crack after consolidation | limit | q at the limit (MPa) "
             "| axial strain there | largest q before (MPa) | peak before the limit | status, wall s |",
             "|---|---|---|---|---|---|---|---|"]
    for case, (label, color, hold) in CASES.items():
        run = data[case]
        if run is None:
            continue
        s, r = run["s"], run["s"]["results"]
        sel = run["eq"] if hold else np.ones_like(run["eq"])
        style = "o-" if hold else "-"
        a1.plot(100 * run["removed"][sel], run["q"][sel], style, color=color, ms=2, lw=1, label=label)
        a2.plot(run["eps"][sel], run["q"][sel], style, color=color, ms=2, lw=1, label=label)
        k = int(np.argmax(run["q"][sel])) if sel.any() else 0
        crack1 = r.get("grains_with_one_critical_crack_after_consolidation", "?")
        table.append(f"| {case} | {crack1} | largest q ({100 * run['removed'][sel][k]:.1f} % removed) "
                     f"| {run['q'][sel][k]:.1f} | {run['eps'][sel][k]:.4f} | | | |")
        for limit in LIMITS:
            hit = at_limit(run, limit)
            if hit is None:
                continue
            a1.plot(100 * hit["removed"], hit["q"], "kx", ms=7)
            a2.plot(hit["eps"], hit["q"], "kx", ms=7)
            # A peak before the limit: q had fallen 5 % below its maximum by then.
            peak = "yes" if hit["q"] < 0.95 * hit["q_max"] else "no (q still near its maximum)"
            table.append(f"| {case} | {r.get('grains_with_one_critical_crack_after_consolidation', '?')} | {100 * limit:g} % "
                         f"| {hit['q']:.1f} | {hit['eps']:.4f} | {hit['q_max']:.1f} | {peak} "
                         f"| {s['status']}, {s['wall_seconds']:.0f} s |")
        if s["status"] != "breakdown":
            table.append(f"| {case} | {r.get('grains_with_one_critical_crack_after_consolidation', '?')} | (ended: {s['status']}) "
                         f"| {run['q'][-1]:.1f} | {run['eps'][-1]:.4f} | {run['q'].max():.1f} | "
                         f"{'yes' if r.get('past_peak') else 'no'} | {s['status']}, {s['wall_seconds']:.0f} s |")
    for limit in LIMITS:
        a1.axvline(100 * limit, color="0.6", ls="--", lw=0.8)
    a1.set_xlabel("removed grains (% of the initial grains)")
    a1.set_ylabel("differential stress q (MPa)")
    a1.set_title("21.5 % sample: q against removed grains (x: where a 5 / 10 / 20 % limit stops)", fontsize=10)
    a2.set_xlabel("axial strain from P_c")
    a2.set_ylabel("differential stress q (MPa)")
    a2.set_title("q against axial strain (hold variant: its equilibria)", fontsize=10)
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print("\n".join(table))
    print("wrote", png)


main()
