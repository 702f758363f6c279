#!/usr/bin/env python3
"""What a continued trial costs and what it changes (coupling/material_point.hpp, continue_trials).

Runs the sscm_rve FMU (build/fmu/sscm_rve.fmu through build/bin/sscm-fmu-run; 21.5 %, 35 / 22
MPa, correlated material, one thread) along two paths from the in-situ state, at sizes 0.6 and
1.0:
  fresh:     20 steps of 5.5e-5 (each a step from the state before, as a fresh trial from the
             committed state is);
  continued: each of those steps in two parts, to 2.75e-7 short of its end and then on to it
             (the second part is what a continued trial does: it goes on from the live state).
Per size: the median time steps of a whole step and of a continued part, and the stress of the
continued path less the fresh one's at each step's end (kPa), against the step's stress change.
Writes continued_trial.csv beside this file (with the CPU model) unless --out says otherwise.

    /usr/bin/python3 cases/study/point/continued_trial.py [--out FILE]      # about 3 min
    /usr/bin/python3 cases/study/point/continued_trial.py --reuse DIR       # from runs in DIR

--reuse reads DIR/fresh_SIZE.csv and DIR/continued_SIZE.csv (sscm-fmu-run outputs) instead of
running them, with --code and --date saying what made them (the CPU is this machine's). The consolidation is cached (~/.cache/sscm). Not a test: timings depend on the machine.
"""
import argparse
import csv
import datetime
import os
import statistics
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
STEP, PART_LEFT, STEPS = 5.5e-5, 2.75e-7, 20
SIZES = (0.6, 1.0)

sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import code_version, cpu_model, csv_rows, run_rve_fmu  # noqa: E402


def paths():
    fresh = [STEP * k for k in range(1, STEPS + 1)]
    continued = []
    for e in fresh:
        continued += [e - PART_LEFT, e]
    return fresh, continued


def run(size, eps, out):
    run_rve_fmu(["size_factor=%g" % size, "porosity=0.215", "correlated_material=1", "sigma_v0_MPa=35",
                 "sigma_h0_MPa=22", "threads=1"], eps, out)


def analyse(size, fresh_file, continued_file):
    a, b = csv_rows(fresh_file), csv_rows(continued_file)
    grains = float(a[-1]["grains"])
    steps = lambda r: [(float(r[k]["particle_steps"]) - float(r[k - 1]["particle_steps"])) / grains
                       for k in range(1, len(r))]
    ta, tb = steps(a), steps(b)
    sa = [float(r["sigma_zz_MPa"]) for r in a[1:]]
    sb = [float(r["sigma_zz_MPa"]) for r in b[2::2]]  # the continued path at each step's end
    diff = [(y - x) * 1e3 for x, y in zip(sa, sb)]
    change = statistics.median((sa[k] - sa[k - 1]) * 1e3 for k in range(1, len(sa)))
    return dict(size_factor=size, grains=int(grains), step_strain=STEP, continued_part_strain=PART_LEFT,
                time_steps_per_step=statistics.median(ta[1:]), time_steps_per_continued_part=statistics.median(tb[1::2]),
                dsigma_first_step_kPa=diff[0], dsigma_min_kPa=min(diff[1:]), dsigma_max_kPa=max(diff[1:]),
                dsigma_last_kPa=diff[-1], step_stress_change_kPa=change)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "continued_trial.csv"))
    ap.add_argument("--reuse", help="folder with fresh_SIZE.csv and continued_SIZE.csv")
    ap.add_argument("--code", help="with --reuse: the code version the reused runs were made with")
    ap.add_argument("--date", help="with --reuse: the day they were run (yyyy-mm-dd)")
    a = ap.parse_args()
    fresh, continued = paths()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in SIZES:
            folder = a.reuse or tmp
            f, c = (os.path.join(folder, f"{name}_{size:g}.csv") for name in ("fresh", "continued"))
            if not a.reuse:
                run(size, fresh, f)
                run(size, continued, c)
            results.append(analyse(size, f, c))
    version = a.code or code_version()
    day = a.date or datetime.date.today().isoformat()
    with open(a.out, "w", newline="") as out:
        out.write("# cases/study/point/continued_trial.py: a step of 5.5e-5 in one part against two (2.75e-7 "
                  "left for the second, what a continued trial does), 20 steps from 35 / 22 MPa, 21.5 %; "
                  "dsigma: the two-part path's stress less the one-part path's at each step's end, first step "
                  "and the range over the other 19\n")
        out.write(f"# caption: time steps of a whole step and of a continued part, stress offset of the two-part "
                  f"path (kPa). {cpu_model()}, code {version}, run {day}.\n")
        w = csv.DictWriter(out, fieldnames=list(results[0].keys()), lineterminator="\n")
        w.writeheader()
        for r in results:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})
    print("->", a.out)


if __name__ == "__main__":
    main()
