#!/usr/bin/env python3
"""Where the contacts sit after the consolidation: how far below the largest normal force they
carried, walls-only against the affine flow (consolidation.py's controls).

Runs the sscm_rve FMU (build/fmu/sscm_rve.fmu through build/bin/sscm-fmu-run; 21.5 %, 35 / 22
MPa, correlated material, seed 1, one thread, a cold cache of its own, log_microstate on) at
sizes 0.6 and 1.0 for the walls-only consolidation at the lab's control and the point's default
with the flow; from the in-situ state it takes a step of 1e-9 (the in-situ state settled to the
strain steps' tolerance), then steps to 2.5e-5 and 1e-4. After each it writes the share of the
touching grain pairs reloading (F_n < 0.99 F_max) and the deciles of F_max / F_n
(dem/rve/microstate.hpp) to first_step_contacts.csv beside this file (with the CPU model) unless
--out says otherwise.

    /usr/bin/python3 cases/study/point/first_step_contacts.py [--out FILE]    # about 2 min
"""
import argparse
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import rve_fmu_command, write_results  # noqa: E402
from affine_microstate import microstate_steps  # noqa: E402
from consolidation import CONTROLS  # noqa: E402

RUN_CONTROLS = ("walls, I 3e-4", "flow, I 1e-3 (the default)")
STRAINS = (1e-9, 2.5e-5, 1e-4)


def run(size, control, tmp):
    os.environ["SSCM_RVE_CACHE_DIR"] = os.path.join(tmp, "cache_%g_%s" % (size, control[:5]))
    settings = ["size_factor=%g" % size, "porosity=0.215", "seed=1", "correlated_material=1", "sigma_v0_MPa=35",
                "sigma_h0_MPa=22", "threads=1", "log_microstate=1"] + CONTROLS[control]
    cmd = rve_fmu_command(settings, STRAINS, os.path.join(tmp, "out.csv")) + ["--verbose"]
    text = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=True).stdout
    return [(eps, m) for eps, _, m in microstate_steps(text)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "first_step_contacts.csv"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in (0.6, 1.0):
            for control in RUN_CONTROLS:
                for eps, m in run(size, control, tmp):
                    d = m["fmax_over_fn"]
                    rows.append([size, control, "%g" % eps, int(m["contacts"]), "%.4f" % m["reloading"]]
                                + ["%.6f" % d[k] for k in (0, 2, 4, 6, 8)])
                    print(rows[-1], flush=True)
    write_results(a.out, "cases/study/point/first_step_contacts.py: the touching grain pairs after the consolidation "
                  "(walls-only at the lab's control, or the point's default with the affine flow) and after the "
                  "first steps; 21.5 %, 35 / 22 MPa, seed 1; reloading_share: F_n < 0.99 F_max; fmax_over_fn_dK: "
                  "the K-th percentile of F_max / F_n (1: on the loading curve)",
                  "how far below their largest force the contacts sit, by the consolidation's control",
                  ["size_factor", "control", "strain", "contacts", "reloading_share", "fmax_over_fn_d10",
                   "fmax_over_fn_d30", "fmax_over_fn_d50", "fmax_over_fn_d70", "fmax_over_fn_d90"], rows)
    print("->", a.out)


if __name__ == "__main__":
    main()
