#!/usr/bin/env python3
"""The affine flow beyond sigma_zz: the lateral stress (K0) and the broken grains along a uniaxial
depletion path, with the strain steps' affine flow at the default speed against walls alone slow
enough to be a reference.

Runs the sscm_rve FMU (build/fmu/sscm_rve.fmu through build/bin/sscm-fmu-run; correlated material,
35 / 22 MPa, size 0.6, seed 1, one thread) at 21.5 and 26.4 % porosity along 30 steps of 1e-4
(3e-3 from the in-situ state, about 35 to 57 MPa), and the 26.4 and 30 % samples along 100 (1e-2,
through grain failure), under two controls:
  flow:  the point's default (step_affine_flow on, step_max_inertial_number 3e-4);
  walls: walls alone (step_affine_flow off) at step_max_inertial_number 1e-5 (the point study's
         walls-only reference speed, cases/study/point/README.md).
Writes per porosity, control and step: sigma_zz, sigma_xx, sigma_yy (MPa), the broken grains and
the time steps; and a summary per porosity (the two controls' sigma_zz and sigma_xx at the path's
end, their K0 = d sigma_xx / d sigma_zz over the path, their broken grains) to affine_lateral.csv
beside this file (with the CPU) unless --out says otherwise.

    /usr/bin/python3 cases/study/point/affine_lateral.py [--out FILE]     # about 5 min
"""
import argparse
import csv
import datetime
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
POROSITIES = (0.215, 0.264, 0.30)
# Per porosity the path's length in steps of STEP: the 26.4 and 30 % samples far enough to break grains.
PATH_STEPS = {0.215: 30, 0.264: 100, 0.30: 100}
CONTROLS = {"flow": ["step_affine_flow=1", "step_max_inertial_number=3e-4"],
            "walls": ["step_affine_flow=0", "step_max_inertial_number=1e-5"]}
STEP = 1e-4

sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import code_version, cpu_model, run_rve_fmu, write_results  # noqa: E402


def path(porosity):
    """The eps_zz targets of the path at `porosity`."""
    return [STEP * k for k in range(1, PATH_STEPS[porosity] + 1)]


def point_settings(porosity, control):
    """The FMU's settings of the sample at `porosity` under `control` (a key of CONTROLS)."""
    return ["size_factor=0.6", "porosity=%g" % porosity, "correlated_material=1", "sigma_v0_MPa=35",
            "sigma_h0_MPa=22", "threads=1"] + CONTROLS[control]


def run(porosity, control, out):
    # A path that breaks the sample down ends early (the master stops at the refused step).
    return run_rve_fmu(point_settings(porosity, control), path(porosity), out, check=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "affine_lateral.csv"))
    a = ap.parse_args()
    steps, summary = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for phi in POROSITIES:
            ends = {}
            for control in CONTROLS:
                rows = run(phi, control, os.path.join(tmp, "%s_%g.csv" % (control, phi)))
                first, last = rows[0], rows[-1]
                for r in rows:
                    steps.append([phi, control, r["eps_zz_target"], r["sigma_zz_MPa"], r["sigma_xx_MPa"],
                                  r["sigma_yy_MPa"], r["broken_grains"], r["particle_steps"]])
                szz = float(last["sigma_zz_MPa"]) - float(first["sigma_zz_MPa"])
                sxx = 0.5 * (float(last["sigma_xx_MPa"]) + float(last["sigma_yy_MPa"]) -
                             float(first["sigma_xx_MPa"]) - float(first["sigma_yy_MPa"]))
                grains = int(float(first["grains"]))
                work = (float(last["particle_steps"]) - float(first["particle_steps"])) / grains
                ends[control] = (float(last["sigma_zz_MPa"]), 0.5 * (float(last["sigma_xx_MPa"]) +
                                 float(last["sigma_yy_MPa"])), sxx / szz, int(float(last["broken_grains"])), work)
                ends[control] = ends[control] + (float(last["eps_zz_target"]),)
                print("porosity %g, %s: sigma_zz %.3f MPa, sigma_h %.3f MPa, K0 %.4f, broken %d, %.0f time steps, to %g"
                      % ((phi, control) + ends[control]))
            f, w = ends["flow"], ends["walls"]
            summary.append([phi, "%.4f" % f[0], "%.4f" % w[0], "%.3f" % (100 * (f[0] / w[0] - 1)),
                            "%.4f" % f[1], "%.4f" % w[1], "%.3f" % (100 * (f[1] / w[1] - 1)),
                            "%.4f" % f[2], "%.4f" % w[2], f[3], w[3], "%.0f" % f[4], "%.0f" % w[4], f[5], w[5]])
    write_results(a.out, "cases/study/point/affine_lateral.py: the end of a uniaxial path (steps of 1e-4 from 35 / 22 "
                  "MPa: 30 at 21.5 %, 100 at 26.4 and 30 %, or to the step the sample refused), size 0.6, seed 1, with "
                  "the affine flow (flow) against walls alone at step_max_inertial_number 1e-5 (walls); sigma_h: the "
                  "mean of sigma_xx and sigma_yy; K0: d sigma_h / d sigma_zz over the path; time_steps: over the path",
                  "the affine flow against a slow walls-only reference beyond sigma_zz",
                  ["porosity", "sigma_zz_flow_MPa", "sigma_zz_walls_MPa", "sigma_zz_diff_pct", "sigma_h_flow_MPa",
                   "sigma_h_walls_MPa", "sigma_h_diff_pct", "K0_flow", "K0_walls", "broken_flow", "broken_walls",
                   "time_steps_flow", "time_steps_walls", "eps_end_flow", "eps_end_walls"], summary)
    steps_file = os.path.splitext(a.out)[0] + "_steps.csv"
    with open(steps_file, "w", newline="") as fo:
        fo.write("# cases/study/point/affine_lateral.py: every step of both paths (MPa; broken grains; cumulative "
                 "particle-steps). %s, code %s, run %s.\n" % (cpu_model(), code_version(), datetime.date.today().isoformat()))
        wr = csv.writer(fo)
        wr.writerow(["porosity", "control", "eps_zz", "sigma_zz_MPa", "sigma_xx_MPa", "sigma_yy_MPa", "broken_grains",
                     "particle_steps"])
        wr.writerows(steps)
    print("->", a.out, steps_file)


if __name__ == "__main__":
    main()
