#!/usr/bin/env python3
"""The consolidation's control: walls alone against the affine flow, and how fast.

Runs the sscm_rve FMU (build/fmu/sscm_rve.fmu through build/bin/sscm-fmu-run; 35 / 22 MPa,
correlated material, one thread, a cold cache of its own) for each consolidation control below, at
size 0.6, porosities 13.5, 21.5 and 26.4 % and seeds 1-3 (the slowest walls-only control on seed 1
only), and at size 1.0 on the 21.5 % sample seed 1. From each consolidated state it takes one
strain step of 2.5e-5 and, from the same state, 20 steps of 1e-4 (the strain steps' default
control); it writes per run the consolidation's time steps and wall time, the in-situ stresses, the
first-step ratio (the 2.5e-5 step's secant over the first 1e-4 step's), the tangent over the
path's 1e-3..2e-3 and the lateral stress ratio over the path, to consolidation.csv beside this file
(with the CPU model) unless --out says otherwise.

    /usr/bin/python3 cases/study/point/consolidation.py [--jobs 2] [--out FILE]   # about 15 min on one core

Not a test: the first-step test is RvePoint.FirstStepFromTheConsolidatedStateIsNotStiff (size 0.4).
"""
import argparse
import concurrent.futures
import csv
import os
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import csv_rows, run_rve_fmu, write_results  # noqa: E402

# name: the consolidation's settings (every one given, whatever the point's defaults)
CONTROLS = {
    "walls, I 3e-4": ["affine_flow=0", "max_inertial_number=3e-4", "strain_rate_per_s=10"],
    "walls, I 1e-4": ["affine_flow=0", "max_inertial_number=1e-4", "strain_rate_per_s=10"],
    "walls, I 3e-5": ["affine_flow=0", "max_inertial_number=3e-5", "strain_rate_per_s=10"],
    "flow, I 3e-4": ["affine_flow=1", "max_inertial_number=3e-4", "strain_rate_per_s=10"],
    "flow, I 1e-3 (the default)": ["affine_flow=1", "max_inertial_number=1e-3", "strain_rate_per_s=30"],
    "flow, I 3e-3": ["affine_flow=1", "max_inertial_number=3e-3", "strain_rate_per_s=100"],
}
SLOWEST = "walls, I 3e-5"
SMALL, LARGE, STEPS = 2.5e-5, 1e-4, 20


def runs():
    out = []
    for porosity in (0.135, 0.215, 0.264):
        for seed in (1, 2, 3):
            for control in CONTROLS:
                if control != SLOWEST or seed == 1:
                    out.append((0.6, porosity, seed, control))
    for control in ("walls, I 3e-4", "flow, I 1e-3 (the default)"):
        out.append((1.0, 0.215, 1, control))
    return out


def one(run, tmp):
    size, porosity, seed, control = run
    name = "s%g_p%g_%d_%s" % (size, porosity, seed, control.split(" (")[0].replace(", ", "_").replace(" ", ""))
    env_cache = os.path.join(tmp, name)
    os.environ["SSCM_RVE_CACHE_DIR"] = env_cache  # cold for the first run, shared by the second
    settings = ["size_factor=%g" % size, "porosity=%g" % porosity, "seed=%d" % seed, "correlated_material=1",
                "sigma_v0_MPa=35", "sigma_h0_MPa=22", "threads=1"] + CONTROLS[control]
    t0 = time.time()
    first = run_rve_fmu(settings, [SMALL], os.path.join(tmp, name + "_a.csv"))
    consolidation_s = float(first[0]["wall_seconds"])
    path = run_rve_fmu(settings, [LARGE * (k + 1) for k in range(STEPS)], os.path.join(tmp, name + "_b.csv"))
    wall = time.time() - t0
    s0 = float(first[0]["sigma_zz_MPa"])
    sz = [float(r["sigma_zz_MPa"]) for r in path]
    sx = [0.5 * (float(r["sigma_xx_MPa"]) + float(r["sigma_yy_MPa"])) for r in path]
    small = (float(first[1]["sigma_zz_MPa"]) - s0) / SMALL
    large = (sz[1] - sz[0]) / LARGE
    half = STEPS // 2
    row = [size, porosity, seed, control, int(first[0]["grains"]),
           "%.0f" % (float(first[0]["particle_steps"]) / float(first[0]["grains"])), "%.2f" % consolidation_s,
           "%.4f" % s0, "%.4f" % sx[0], "%.4f" % (small / large),
           "%.1f" % ((sz[STEPS] - sz[half]) / (LARGE * (STEPS - half))),
           "%.4f" % ((sx[STEPS] - sx[0]) / (sz[STEPS] - sz[0])), path[-1]["broken_grains"]]
    print("%s: %s (%.0f s)" % (name, row[5:], wall), flush=True)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "consolidation.csv"))
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (each on one thread)")
    ap.add_argument("--summarise", action="store_true",
                    help="only write the summary (consolidation_summary.csv) from the runs' CSV")
    a = ap.parse_args()
    summary = os.path.join(os.path.dirname(a.out), "consolidation_summary.csv")
    if a.summarise:
        summarise(a.out, summary)
        return
    todo = runs()
    with tempfile.TemporaryDirectory() as tmp:
        # One process per run (the cache folder is an environment variable of its FMU run).
        with concurrent.futures.ProcessPoolExecutor(max_workers=a.jobs) as pool:
            rows = list(pool.map(one, todo, [tmp] * len(todo)))
    write_results(a.out, "cases/study/point/consolidation.py: the consolidation's control (walls alone or the affine "
                  "flow, at a largest inertial number I and wall strain rate) against what the point reads after it; "
                  "35 / 22 MPa, correlated material; then the strain steps' default control. consolidation_time_steps: "
                  "particle-steps / grains (the packing's relaxation not counted); consolidation_s: wall time of the "
                  "generation and the consolidation; first_step_ratio: secant of 2.5e-5 over that of 1e-4 from the "
                  "in-situ state; tangent_1e-3_2e-3_MPa: d sigma_zz / d eps_zz over that part of 20 steps of 1e-4; "
                  "dK0_path: d sigma_h / d sigma_zz over them",
                  "the consolidation's control and what the point reads after it",
                  ["size_factor", "porosity", "seed", "control", "grains", "consolidation_time_steps",
                   "consolidation_s", "sigma_zz_in_situ_MPa", "sigma_h_in_situ_MPa", "first_step_ratio",
                   "tangent_1e-3_2e-3_MPa", "dK0_path", "broken_grains"], rows)
    print("->", a.out)
    summarise(a.out, summary)


def summarise(runs_csv, out):
    """Per size, porosity and control, over the seeds: the consolidation's time steps, the
    first-step ratio, and the tangent against the default control's on the same sample."""
    with open(runs_csv) as f:
        header = [l for l in f if l.startswith("#")]
    rows = csv_rows(runs_csv)
    default = [c for c in CONTROLS if "default" in c][0]
    tangent = {(r["size_factor"], r["porosity"], r["seed"]): float(r["tangent_1e-3_2e-3_MPa"])
               for r in rows if r["control"] == default}
    groups = {}
    for r in rows:
        groups.setdefault((r["size_factor"], r["porosity"], r["control"]), []).append(r)
    out_rows = []
    for (size, porosity, control), rs in groups.items():
        ratios = [float(r["first_step_ratio"]) for r in rs]
        dt = [100.0 * (float(r["tangent_1e-3_2e-3_MPa"]) / tangent[(size, porosity, r["seed"])] - 1.0) for r in rs]
        out_rows.append([size, porosity, control, len(rs),
                         "%.0f" % statistics.mean(float(r["consolidation_time_steps"]) for r in rs),
                         "%.3f" % statistics.mean(ratios), "%.3f" % min(ratios), "%.3f" % max(ratios),
                         "%+.3f" % statistics.mean(dt), "%.4f" % statistics.mean(float(r["sigma_zz_in_situ_MPa"]) for r in rs)])
    with open(out, "w", newline="") as f:
        f.write("# cases/study/point/consolidation.py --summarise: consolidation.csv per size, porosity and control, "
                "means over the seeds; tangent_vs_default_pct: the tangent over 1e-3..2e-3 against the default "
                "control's on the same sample\n")
        f.write(header[-1].replace("the consolidation's control and what the point reads after it",
                                   "the consolidation's control and what the point reads after it, by porosity (means over the seeds)"))
        w = csv.writer(f)
        w.writerow(["size_factor", "porosity", "control", "seeds", "consolidation_time_steps", "first_step_ratio",
                    "first_step_ratio_min", "first_step_ratio_max", "tangent_vs_default_pct", "sigma_zz_in_situ_MPa"])
        w.writerows(out_rows)
    print("->", out)


if __name__ == "__main__":
    main()
