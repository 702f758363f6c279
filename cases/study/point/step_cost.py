#!/usr/bin/env python3
"""What a strain step of the RVE point costs, and what its control buys.

Runs the sscm_rve FMU (build/fmu/sscm_rve.fmu, through build/bin/sscm-fmu-run) from the in-situ
state (21.5 %, 35 / 22 MPa, correlated material) to eps_zz = 1e-3 in steps of 2.5e-5, 5e-5 and
1e-4, at sample sizes 0.6 and 1.0, with several strain-step controls (the wall ramp and the
unbalanced ratio that ends a step), and a tight control (ramp 1000, unbalanced 3e-6) as the
reference of each step size. Per run: the time steps and wall seconds per strain step (medians),
and the stress at 5e-4 and 1e-3 against the reference's (kPa). Writes step_cost.csv beside
this file (with the CPU model) unless --out says otherwise.

    /usr/bin/python3 cases/study/point/step_cost.py [--out FILE] [--sizes 0.6,1.0]
    /usr/bin/python3 cases/study/point/step_cost.py --time-step [--out FILE]

--time-step instead compares the point's time_step_safety 0.7 with the lab's 0.35 (each its own
consolidation) on 0.6 samples at 13.5, 21.5 and 26.4 %: 60 steps of 5e-5 from 35 / 22 MPa, the
time steps of the consolidation and of a strain step, the stress change over the first 10 steps
and the whole path, and the tangent over its second half (time_step.csv).

The consolidation is cached (~/.cache/sscm), so only the first run of each size pays it.
Not a test: the figures depend on the machine.
"""
import argparse
import csv
import datetime
import os
import statistics
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

# (label, wall_ramp_steps, step_equilibrium_unbalanced_ratio)
CONTROLS = [
    ("ramp 1000, unbalanced 1e-5", 1000, 1e-5),
    ("ramp 500, unbalanced 1e-5", 500, 1e-5),
    ("ramp 500, unbalanced 3e-5 (the default)", 500, 3e-5),
    ("ramp 300, unbalanced 1e-5", 300, 1e-5),
    ("ramp 300, unbalanced 3e-5", 300, 3e-5),
    ("ramp 100, unbalanced 3e-5", 100, 3e-5),
]
REFERENCE = ("reference: ramp 1000, unbalanced 3e-6", 1000, 3e-6)
STEPS = [2.5e-5, 5e-5, 1e-4]
END = 1e-3

sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import code_version, cpu_model, run_rve_fmu  # noqa: E402


def run(size, step, ramp, unbalanced, tmp):
    n = int(round(END / step))
    rows = run_rve_fmu(["size_factor=%g" % size, "porosity=0.215", "correlated_material=1", "sigma_v0_MPa=35",
                        "sigma_h0_MPa=22", "wall_ramp_steps=%d" % ramp,
                        "step_equilibrium_unbalanced_ratio=%g" % unbalanced],
                       [step * k for k in range(1, n + 1)], os.path.join(tmp, "run.csv"))
    grains = float(rows[-1]["grains"])
    steps = [(float(rows[k]["particle_steps"]) - float(rows[k - 1]["particle_steps"])) / grains
             for k in range(1, len(rows))]
    walls = [float(r["wall_seconds"]) for r in rows[1:]]
    sigma = {round(float(r["eps_zz_target"]) / step): float(r["sigma_zz_MPa"]) for r in rows}
    return dict(grains=int(grains), time_steps=statistics.median(steps), wall_s=statistics.median(walls),
                sigma_half=sigma[n // 2], sigma_end=sigma[n])


def time_step_study(out_file, cpu, version):
    rows = []
    eps = [5e-5 * k for k in range(1, 61)]
    with tempfile.TemporaryDirectory() as tmp:
        for porosity in (0.135, 0.215, 0.264):
            for safety in (0.35, 0.7):
                d = run_rve_fmu(["size_factor=0.6", "porosity=%g" % porosity, "correlated_material=1",
                                 "sigma_v0_MPa=35", "sigma_h0_MPa=22", "time_step_safety=%g" % safety], eps,
                                os.path.join(tmp, "run.csv"))
                grains = float(d[-1]["grains"])
                ps = [float(x["particle_steps"]) / grains for x in d]
                s = [float(x["sigma_zz_MPa"]) for x in d]
                e = [float(x["eps_zz_actual"]) for x in d]
                row = dict(porosity=porosity, time_step_safety=safety, grains=int(grains),
                           consolidation_time_steps=round(ps[0]), consolidation_wall_s=float(d[0]["wall_seconds"]),
                           time_steps_per_step=round(statistics.median(ps[k] - ps[k - 1] for k in range(1, len(ps)))),
                           wall_s_per_step=statistics.median(float(x["wall_seconds"]) for x in d[1:]),
                           dsigma_first_10_MPa=s[10] - s[0], dsigma_path_MPa=s[-1] - s[0],
                           tangent_second_half_MPa=(s[-1] - s[30]) / (e[-1] - e[30]), broken_grains=d[-1]["broken_grains"])
                rows.append(row)
                print(row, flush=True)
    with open(out_file, "w", newline="") as f:
        f.write("# cases/study/point/step_cost.py --time-step: the point's time_step_safety against the lab's, "
                "0.6 samples, correlated material, 60 steps of 5e-5 from 35 / 22 MPa; each safety its own "
                "consolidation (so its own packing after the consolidation's dynamics)\n")
        f.write("# caption: time steps and wall seconds of the consolidation and per strain step; stress change "
                "over the first 10 steps and the path (MPa); tangent over the path's second half (MPa). "
                "%s, code %s, run %s.\n" % (cpu, version, datetime.date.today().isoformat()))
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("%.5g" % v if isinstance(v, float) else v) for k, v in row.items()})
    print("->", out_file)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out")
    ap.add_argument("--sizes", default="0.6,1.0")
    ap.add_argument("--time-step", action="store_true", help="the time_step_safety comparison instead")
    a = ap.parse_args()
    sizes = [float(x) for x in a.sizes.split(",")]
    cpu = cpu_model()
    version = code_version()
    if a.time_step:
        return time_step_study(a.out or os.path.join(HERE, "time_step.csv"), cpu, version)
    a.out = a.out or os.path.join(HERE, "step_cost.csv")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            for step in STEPS:
                ref = run(size, step, REFERENCE[1], REFERENCE[2], tmp)
                for label, ramp, unb in [REFERENCE] + CONTROLS:
                    r = ref if label == REFERENCE[0] else run(size, step, ramp, unb, tmp)
                    row = dict(size_factor=size, grains=r["grains"], step_strain=step, control=label,
                               wall_ramp_steps=ramp, unbalanced_ratio=unb,
                               time_steps_per_step=round(r["time_steps"]), wall_s_per_step=r["wall_s"],
                               dsigma_5e4_kPa=(r["sigma_half"] - ref["sigma_half"]) * 1e3,
                               dsigma_1e3_kPa=(r["sigma_end"] - ref["sigma_end"]) * 1e3,
                               sigma_1e3_MPa=r["sigma_end"])
                    rows.append(row)
                    print("size %.1f step %.1e %-40s %5d time steps %.3f s  d_sigma(1e-3) %+.2f kPa" %
                          (size, step, label, row["time_steps_per_step"], r["wall_s"], row["dsigma_1e3_kPa"]),
                          flush=True)
    with open(a.out, "w", newline="") as f:
        f.write("# cases/study/point/step_cost.py: cost and error of a strain step of the RVE point, 21.5 %, "
                "35 / 22 MPa, from the in-situ state to eps_zz = 1e-3; medians over the steps; "
                "d_sigma against the reference control at the same step size\n")
        f.write("# caption: time steps and wall seconds per strain step, stress error at 5e-4 and 1e-3 (kPa). "
                "%s, code %s, run %s.\n" % (cpu, version, datetime.date.today().isoformat()))
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("%.4g" % v if isinstance(v, float) else v) for k, v in row.items()})
    print("->", a.out)


if __name__ == "__main__":
    sys.exit(main())
