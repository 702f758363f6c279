#!/usr/bin/env python3
"""The affine flow beyond the stresses: the contact microstate along the paths of affine_lateral.py
(the sscm_rve FMU, correlated material, 35 / 22 MPa, size 0.6, seed 1, steps of 1e-4: to 3e-3 at
21.5 %, to 1e-2 at 26.4 and 30 %), with the strain steps' affine flow at the default speed (flow)
against walls alone at step_max_inertial_number 1e-5 (walls).

The point logs its microstate after every step (log_microstate, dem/rve/microstate.hpp): over the
touching grain pairs the deciles of F_max / F_n, dT / T_c and crack length / indented radius, the
share reloading below F_max, the broken grains and their distance to the nearest wall in mean
grain diameters, beside the same distance of every grain present. Writes, at strains 1e-3, 3e-3, 6.8e-3 and
6.9e-3 (the last step before the 26.4 % sample's first cascade of grain failures under the walls and
under the flow) and 8.6e-3 (the 30 % sample's peak, the same step under both)
and at each path's last step, the 10, 50 and 90 % deciles to affine_microstate.csv beside this
file (with the CPU).

    /usr/bin/python3 cases/study/point/affine_microstate.py     # about 6 min
"""
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import rve_fmu_command, write_results  # noqa: E402
from affine_lateral import CONTROLS, POROSITIES, path, point_settings  # noqa: E402

REPORTED = (1e-3, 3e-3, 6.8e-3, 6.9e-3, 8.6e-3)  # the steps before the cascades at 26.4 and 30 % (affine_lateral.py)
STEP_LINE = re.compile(r"^\[(\d+)/\d+\] eps_zz = (\S+): sigma_zz = (\S+) MPa")


def parse_microstate(line):
    """The numbers of one 'microstate:' log line, by name (deciles as lists)."""
    body = line.split("microstate:", 1)[1].split("[fmi2", 1)[0]  # a refusal's log may follow on the line
    out = {}
    for part in body.split(","):
        words = part.split()
        values = [float(w) for w in words[1:]]
        out[words[0]] = values if len(values) > 1 else values[0]
    return out


def microstate_steps(text):
    """(eps_zz, sigma_zz in MPa, microstate) of each step in an sscm-fmu-run --verbose log of a
    point with log_microstate on."""
    steps, last = [], None
    for line in text.splitlines():
        if "microstate:" in line:
            last = parse_microstate(line)
        m = STEP_LINE.match(line)
        if m and last is not None:
            steps.append((float(m.group(2)), float(m.group(3)), last))
    return steps


def run(porosity, control, tmp):
    cmd = rve_fmu_command(point_settings(porosity, control) + ["log_microstate=1"], path(porosity),
                          os.path.join(tmp, "out.csv")) + ["--verbose"]
    # A path that breaks the sample down ends at the refused step (exit status non-zero).
    text = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
    return microstate_steps(text)


def main():
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for phi in POROSITIES:
            for control in CONTROLS:
                steps = run(phi, control, tmp)
                print("porosity %g, %s: %d steps" % (phi, control, len(steps)), flush=True)
                for k, (eps, szz, m) in enumerate(steps):
                    if not (any(abs(eps - r) < 1e-12 for r in REPORTED) or k == len(steps) - 1):
                        continue
                    d = m["broken_wall_distance_d"]
                    rows.append([phi, control, "%.4g" % eps, "%.4f" % szz, int(m["contacts"]), "%.4f" % m["reloading"],
                                 *("%.5g" % m["fmax_over_fn"][i] for i in (0, 4, 8)),
                                 *("%.4f" % m["dT_over_Tc"][i] for i in (0, 4, 8)),
                                 *("%.4f" % m["crack_over_radius"][i] for i in (0, 4, 8)),
                                 int(m["broken"]), "" if d[4] != d[4] else "%.3g" % d[4],
                                 "%.3g" % m["grain_wall_distance_d"][4]])
    out = os.path.join(HERE, "affine_microstate.csv")
    write_results(out, "cases/study/point/affine_microstate.py: the contact microstate along the paths of "
                  "affine_lateral.py (size 0.6, seed 1, 35 / 22 MPa), the affine flow (flow) against walls alone at "
                  "step_max_inertial_number 1e-5 (walls); deciles 10 / 50 / 90 % over the touching grain pairs; "
                  "reloading: the share with F_n < 0.99 F_max; broken_wall_d50: the median distance of the broken "
                  "grains to the nearest wall, in mean grain diameters; grain_wall_d50: the same of every grain present",
                  "the contact microstate, the affine flow against walls alone",
                  ["porosity", "control", "eps_zz", "sigma_zz_MPa", "contacts", "reloading", "fmax_over_fn_d10",
                   "fmax_over_fn_d50", "fmax_over_fn_d90", "dT_over_Tc_d10", "dT_over_Tc_d50", "dT_over_Tc_d90",
                   "crack_over_radius_d10", "crack_over_radius_d50", "crack_over_radius_d90", "broken",
                   "broken_wall_d50", "grain_wall_d50"], rows)
    print(open(out).read())


if __name__ == "__main__":
    main()
