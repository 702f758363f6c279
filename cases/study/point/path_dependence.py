#!/usr/bin/env python3
"""Path dependence of the DEM material point: from one consolidated in-situ state,
the same axial strain (uniaxial strain, lateral walls fixed) applied in N equal steps, for each
N and each control setting, through `sscm-fmu-run` and the sscm_rve FMU. Prints one row per
(setting, N): the stress change, its deviation from the reference row, the time steps and the
wall time, and writes them to OUT/path_dependence.csv.

  cases/study/point/path_dependence.py [--size 0.4] [--strain 2e-4] [--steps 1,10,100]
      [--setting NAME:KEY=V,KEY=V ...] [--reference NAME] [--out DIR]

Each --setting is a label and FMU parameters (`--set` of sscm-fmu-run); the consolidation is
shared by settings that differ only in step_* and wall_ramp_steps (it is cached under
SSCM_RVE_CACHE_DIR, default OUT/cache). The reference is the first setting's largest N unless
--reference names a setting (then its largest N). The FMU's strain steps run with the affine
flow by default (step_affine_flow): a walls-only setting needs step_affine_flow=0."""
import argparse
import csv
import os
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", "..", ".."))

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--size", type=float, default=0.4, help="size_factor of the sample (1: the paper's)")
ap.add_argument("--strain", type=float, default=2e-4, help="axial strain from the in-situ state")
ap.add_argument("--steps", default="1,10,100", help="comma-separated step counts")
ap.add_argument("--setting", action="append", default=[], help="LABEL:KEY=V,KEY=V (FMU parameters)")
ap.add_argument("--reference", default=None, help="label of the reference setting")
ap.add_argument("--porosity", type=float, default=None, help="sample porosity (FMU default 0.215)")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--out", default=os.path.join(root, "out", "study_point"))
ap.add_argument("--bin", default=os.path.join(root, "build", "bin", "sscm-fmu-run"))
ap.add_argument("--fmu", default=os.path.join(root, "build", "fmu", "sscm_rve.fmu"))
a = ap.parse_args()

steps = [int(s) for s in a.steps.split(",")]
if any(n < 1 for n in steps):
    sys.exit("path_dependence.py: --steps must be positive integers; got " + a.steps)
if not (0 < a.strain < 0.05):
    sys.exit(f"path_dependence.py: --strain must be in (0, 0.05); got {a.strain}")
settings = []
for s in a.setting or ["default:"]:
    if ":" not in s:
        sys.exit(f"path_dependence.py: --setting needs LABEL:KEY=V,...; got '{s}'")
    label, kv = s.split(":", 1)
    settings.append((label, [p for p in kv.split(",") if p]))
os.makedirs(a.out, exist_ok=True)
env = dict(os.environ)
env.setdefault("SSCM_RVE_CACHE_DIR", os.path.join(a.out, "cache"))


def run(label, params, n):
    eps = ",".join(f"{a.strain * (i + 1) / n:.17g}" for i in range(n))
    out = os.path.join(a.out, f"{label}_n{n}.csv")
    cmd = [a.bin, a.fmu, "--set", f"size_factor={a.size}", "--set", f"seed={a.seed}"]
    if a.porosity is not None:
        cmd += ["--set", f"porosity={a.porosity}"]
    for p in params:
        cmd += ["--set", p]
    cmd += ["--eps", eps, "--out", out]
    t0 = time.time()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"path_dependence.py: {' '.join(cmd[:6])} ... failed:\n{r.stdout}{r.stderr}")
    with open(out) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    first, last = rows[0], rows[-1]
    grains = int(last["grains"])
    return {
        "setting": label,
        "params": " ".join(params),
        "steps": n,
        "sigma_zz_in_situ_MPa": float(first["sigma_zz_MPa"]),
        "dsigma_zz_MPa": float(last["sigma_zz_MPa"]) - float(first["sigma_zz_MPa"]),
        "dsigma_xx_MPa": float(last["sigma_xx_MPa"]) - float(first["sigma_xx_MPa"]),
        "time_steps": (int(last["particle_steps"]) - int(first["particle_steps"])) / grains,
        "grains": grains,
        "broken_grains": int(last["broken_grains"]),
        "wall_s_steps": sum(float(r["wall_seconds"]) for r in rows[1:]),
        "wall_s_total": time.time() - t0,
    }


results = []
for label, params in settings:
    for n in steps:
        r = run(label, params, n)
        results.append(r)
        print(f"{label:>14} N={n:<4} dsigma_zz = {r['dsigma_zz_MPa']:.5f} MPa  {r['time_steps']:8.0f} steps "
              f"{r['wall_s_steps']:7.1f} s", flush=True)
ref_label = a.reference or settings[0][0]
ref = [r for r in results if r["setting"] == ref_label and r["steps"] == max(steps)]
if not ref:
    sys.exit(f"path_dependence.py: no reference setting '{ref_label}'")
ref = ref[0]["dsigma_zz_MPa"]
for r in results:
    r["deviation_from_reference"] = r["dsigma_zz_MPa"] / ref - 1.0
path = os.path.join(a.out, "path_dependence.csv")
with open(path, "w", newline="") as f:
    f.write(f"# path_dependence.py: size_factor {a.size}, strain {a.strain:g} from the in-situ state, seed {a.seed}; "
            f"reference {ref_label} N={max(steps)} (dsigma_zz {ref:.6f} MPa); stresses MPa, time steps per point\n")
    w = csv.DictWriter(f, fieldnames=list(results[0].keys()))
    w.writeheader()
    w.writerows(results)
print("| setting | parameters | N | dsigma_zz (MPa) | vs reference | time steps | wall s |")
print("|---|---|---|---|---|---|---|")
for r in results:
    print(f"| {r['setting']} | {r['params']} | {r['steps']} | {r['dsigma_zz_MPa']:.4f} | "
          f"{100 * r['deviation_from_reference']:+.2f} % | {r['time_steps']:.0f} | {r['wall_s_steps']:.1f} |")
print("->", path)
