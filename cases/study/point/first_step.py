#!/usr/bin/env python3
"""The first step from a walls-only consolidated state, with and without the conditioning
shortening (coupling/rve_fmu/rve_point.hpp, parameter::condition_strain).

Runs the sscm_rve FMU (build/fmu/sscm_rve.fmu through build/bin/sscm-fmu-run; 21.5 %, 35 / 22
MPa, correlated material, one thread; the consolidation walls-only at the lab's control,
affine_flow 0, max_inertial_number 3e-4, up to 10 /s: the point's default, with the flow, needs
no conditioning, consolidation.py) at sizes 0.5 and 1.0 and conditioning strains 0, 5e-6,
1e-5 and 2.5e-5: one step of 2.5e-5 and, from the same in-situ state, one of 1e-4; writes each
step's secant, their ratio and the in-situ sigma_zz to first_step.csv beside this file (with the
CPU model) unless --out says otherwise. The consolidations are cached (~/.cache/sscm), so the
second step of each pair starts from the same state.

    /usr/bin/python3 cases/study/point/first_step.py [--out FILE]      # about 4 min, cold cache

Not a test: the ratio's test is RvePoint.FirstStepFromTheConsolidatedStateIsNotStiff (size 0.4).
"""
import argparse
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SIZES = (0.5, 1.0)
CONDITIONS = (0.0, 5e-6, 1e-5, 2.5e-5)
STEPS = (2.5e-5, 1e-4)

sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import run_rve_fmu, write_results  # noqa: E402
from consolidation import CONTROLS  # noqa: E402

WALLS = "walls, I 3e-4"  # the lab's consolidation control (consolidation.py)


def step(size, condition, eps, out):
    rows = run_rve_fmu(["size_factor=%g" % size, "porosity=0.215", "correlated_material=1", "sigma_v0_MPa=35",
                        "sigma_h0_MPa=22", "threads=1", "condition_strain=%g" % condition] + CONTROLS[WALLS],
                       [eps], out)
    s0, s1 = float(rows[0]["sigma_zz_MPa"]), float(rows[-1]["sigma_zz_MPa"])
    return s0, (s1 - s0) / eps


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "first_step.csv"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in SIZES:
            for c in CONDITIONS:
                s0, small = step(size, c, STEPS[0], os.path.join(tmp, "a.csv"))
                _, large = step(size, c, STEPS[1], os.path.join(tmp, "b.csv"))
                rows.append([size, c, "%.4f" % s0, "%.0f" % small, "%.0f" % large, "%.3f" % (small / large)])
                print("size %g, conditioning %g: in-situ sigma_zz %.4f MPa, secants %.0f / %.0f MPa, ratio %.3f"
                      % (size, c, s0, small, large, small / large))
    write_results(a.out, "cases/study/point/first_step.py: the secant of a 2.5e-5 step over that of a 1e-4 step from "
                  "the in-situ state, by the conditioning shortening after the consolidation; 21.5 %, 35 / 22 MPa, "
                  "correlated material; sigma_zz_in_situ_MPa: the in-situ state's axial stress",
                  "the first step's stiffness against the conditioning",
                  ["size_factor", "condition_strain", "sigma_zz_in_situ_MPa", "secant_2.5e-5_MPa", "secant_1e-4_MPa",
                   "ratio"], rows)
    print("->", a.out)


if __name__ == "__main__":
    main()
