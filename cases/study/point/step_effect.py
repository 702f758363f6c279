#!/usr/bin/env python3
"""The step effect on the DEM material point (does a step read the size of the one before it?),
through `sscm-fmu-run` and the sscm_rve FMU: from one consolidated in-situ state, the modulus
d sigma_zz / d eps_zz of a seventh axial step of D after six equal ones, against the same step
after five equal ones and one of 2.2 D (uniaxial strain, as
RvePoint.AStepDoesNotFeelTheSizeOfTheOneBefore). Prints one line per call: both moduli, their
ratio (1: no effect), the stress change of the equal path and
the time steps of both paths.

  cases/study/point/step_effect.py LABEL [--porosity 0.215] [--seed 1] [--size 0.6] [--step 5e-6]
      [--set KEY=V ...] [--out DIR]

Defaults are the Zeerijp column's samples: size 0.6, SSCM parameters from the porosity
(correlated_material), 35 / 22 MPa. --set passes FMU parameters (e.g. step_affine_flow=0,
wall_ramp_steps=0). The consolidation is cached under SSCM_RVE_CACHE_DIR (default OUT/cache)."""
import argparse
import csv
import os
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", "..", ".."))

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("label", help="name of this setting (the output files' prefix)")
ap.add_argument("--porosity", type=float, default=0.215)
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--size", type=float, default=0.6, help="size_factor of the sample")
ap.add_argument("--step", type=float, default=5e-6, help="the small step D (axial strain)")
ap.add_argument("--set", action="append", default=[], help="FMU parameter KEY=V (repeatable)")
ap.add_argument("--out", default=os.path.join(root, "out", "study_point_step_effect"))
ap.add_argument("--bin", default=os.path.join(root, "build", "bin", "sscm-fmu-run"))
ap.add_argument("--fmu", default=os.path.join(root, "build", "fmu", "sscm_rve.fmu"))
a = ap.parse_args()
if not (0 < a.step < 1e-3):
    sys.exit(f"step_effect.py: --step must be in (0, 1e-3); got {a.step}")
os.makedirs(a.out, exist_ok=True)
env = dict(os.environ)
env.setdefault("SSCM_RVE_CACHE_DIR", os.path.join(a.out, "cache"))

d = a.step
paths = {"equal": [d] * 7, "after_big": [d] * 5 + [2.2 * d, d]}
res = {}
for name, increments in paths.items():
    eps, e = [], 0.0
    for x in increments:
        e += x
        eps.append(f"{e:.17g}")
    out = os.path.join(a.out, f"{a.label}_{a.porosity}_{a.seed}_{name}.csv")
    cmd = [a.bin, a.fmu, "--set", f"size_factor={a.size}", "--set", f"porosity={a.porosity}",
           "--set", f"seed={a.seed}", "--set", "correlated_material=1", "--set", "sigma_v0_MPa=35",
           "--set", "sigma_h0_MPa=22", "--eps", ",".join(eps), "--out", out]
    for s in a.set:
        cmd += ["--set", s]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"step_effect.py: {' '.join(cmd[:4])} ... failed:\n{r.stdout}{r.stderr}")
    with open(out) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    prev, last = rows[-2], rows[-1]
    modulus = (float(last["sigma_zz_MPa"]) - float(prev["sigma_zz_MPa"])) / (
        float(last["eps_zz_actual"]) - float(prev["eps_zz_actual"]))
    steps = (float(last["particle_steps"]) - float(rows[0]["particle_steps"])) / float(last["grains"])
    res[name] = (modulus, steps, float(last["sigma_zz_MPa"]) - float(rows[0]["sigma_zz_MPa"]))
print(f"{a.label} phi={a.porosity} seed={a.seed}: M_equal {res['equal'][0]:.1f} MPa, M_after_big "
      f"{res['after_big'][0]:.1f} MPa, ratio {res['after_big'][0] / res['equal'][0]:.4f}; dsigma_equal "
      f"{res['equal'][2] * 1e3:.2f} kPa; time steps {res['equal'][1]:.0f} / {res['after_big'][1]:.0f}", flush=True)
