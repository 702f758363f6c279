#!/usr/bin/env python3
"""The full-size reference as an ensemble over sample seeds: per block, the window rate (strain per
bar over the DSS window) and the cumulative strain at the window's end of each seed's reference
run, their mean, median and standard deviation (the mean holds the grain failures a block's
samples meet in the window, the median the rate between them), the grains each seed's sample broke in the window, and a
run's error against the ensemble mean next to its error against the seed-1 reference alone.

    /usr/bin/python3 cases/study/column/ensemble.py REF_SEED1 REF_SEED2 [REF_SEED3 ...] --run RUN [--out FILE]

Each REF is an sscm-column output folder of cases/zeerijp3a/column_reference.toml with another
material.rve.seed (REF_SEED1: results/reference_full); RUN is the run to measure (default
results/main_job). Writes ensemble_reference.csv beside this script unless --out says otherwise,
with a summary as '#' lines: the RMS of the run's window-rate error against the seed-1 reference
and against the ensemble mean, the blocks' seed scatter (the event noise of one full-size sample),
and the same for the cumulative strain. Prints the summary.
"""
import argparse
import csv
import math
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import column_run, cpu_model  # noqa: E402


def load(folder):
    return column_run(folder, "ensemble.py")


def window_broken(folder, n):
    """Grains each block's sample broke in the DSS window (make_log.window_failures), or None."""
    sys.path.insert(0, os.path.join(ROOT, "cases", "zeerijp3a"))
    import make_log
    from pathlib import Path
    f = make_log.window_failures(Path(folder))
    return f["window"] if f else [float("nan")] * n


def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("refs", nargs="+")
    ap.add_argument("--run", default=os.path.join(HERE, "results", "main_job"))
    ap.add_argument("--out", default=os.path.join(HERE, "ensemble_reference.csv"))
    a = ap.parse_args()
    if len(a.refs) < 2:
        raise SystemExit("ensemble.py: an ensemble needs at least two reference runs")
    refs = [load(r) for r in a.refs]
    run, run_summary = load(a.run)
    blocks = [r["block"] for r in refs[0][0]]
    for rows, _ in refs[1:] + [(run, run_summary)]:
        if [r["block"] for r in rows] != blocks or any(p["porosity"] != q["porosity"] for p, q in zip(rows, refs[0][0])):
            raise SystemExit("ensemble.py: the runs are not of the same blocks")
    n = len(blocks)
    broken = [window_broken(r, n) for r in a.refs]
    out_rows, err1, errm, errmed, scat, serr1, serrm, sscat = [], [], [], [], [], [], [], []
    for i in range(n):
        rates = [float(rows[i]["strain_per_bar"]) for rows, _ in refs]
        strains = [float(rows[i]["strain_at_window_end"]) for rows, _ in refs]
        mean, sd, median = statistics.fmean(rates), statistics.stdev(rates), statistics.median(rates)
        smean, ssd = statistics.fmean(strains), statistics.stdev(strains)
        rate, strain = float(run[i]["strain_per_bar"]), float(run[i]["strain_at_window_end"])
        err1.append(rate / rates[0] - 1.0)
        errm.append(rate / mean - 1.0)
        errmed.append(rate / median - 1.0)
        scat.append(sd / mean)
        serr1.append(strain / strains[0] - 1.0)
        serrm.append(strain / smean - 1.0)
        sscat.append(ssd / smean)
        out_rows.append([blocks[i], refs[0][0][i]["porosity"]] + ["%.5g" % r for r in rates] +
                        ["%.5g" % mean, "%.5g" % median, "%.3f" % (100 * sd / mean)] + [int(b[i]) if b[i] == b[i] else "nan" for b in broken] +
                        ["%.5g" % rate, "%.3f" % (100 * err1[-1]), "%.3f" % (100 * errm[-1]),
                         "%.3f" % (100 * errmed[-1]), "%.3f" % (100 * serr1[-1]), "%.3f" % (100 * serrm[-1])])
    seeds = len(refs)
    lines = [
        f"window rate: the run against the seed-1 reference RMS {100 * rms(err1):.1f} %, against the {seeds}-seed mean "
        f"RMS {100 * rms(errm):.1f} % (largest {100 * max(errm, key=abs):+.1f} %, mean {100 * statistics.fmean(errm):+.1f} %), "
        f"against the {seeds}-seed median RMS {100 * rms(errmed):.1f} % (largest {100 * max(errmed, key=abs):+.1f} %, "
        f"mean {100 * statistics.fmean(errmed):+.1f} %)",
        f"window rate: one full-size sample's seed scatter per block, median {100 * statistics.median(scat):.1f} %, "
        f"largest {100 * max(scat):.1f} %; the {seeds}-seed mean's standard error median "
        f"{100 * statistics.median(scat) / math.sqrt(seeds):.1f} %",
        f"strain at the window's end: against the seed-1 reference RMS {100 * rms(serr1):.2f} %, against the mean "
        f"RMS {100 * rms(serrm):.2f} %; seed scatter per block median {100 * statistics.median(sscat):.2f} %",
    ]
    with open(a.out, "w", newline="") as f:
        f.write(f"# ensemble.py: the full-size reference over {seeds} sample seeds "
                f"({', '.join(os.path.relpath(r, ROOT) for r in a.refs)}; code "
                f"{', '.join(s['version'] for _, s in refs)}) and the run {os.path.relpath(a.run, ROOT)} "
                f"(code {run_summary['version']}) against it; rates in 1/bar, *_pct per cent\n")
        for line in lines:
            f.write("# " + line + "\n")
        f.write(f"# caption: {'; '.join(lines)}. {cpu_model()}, reference wall times "
                f"{', '.join('%.0f s' % s['wall_seconds'] for _, s in refs)}.\n")
        w = csv.writer(f)
        w.writerow(["block", "porosity"] + [f"rate_seed{k + 1}" for k in range(seeds)] +
                   ["rate_mean", "rate_median", "rate_scatter_pct"] + [f"broken_in_window_seed{k + 1}" for k in range(seeds)] +
                   ["run_rate", "run_error_vs_seed1_pct", "run_error_vs_mean_pct", "run_error_vs_median_pct",
                    "run_strain_error_vs_seed1_pct",
                    "run_strain_error_vs_mean_pct"])
        w.writerows(out_rows)
    for line in lines:
        print(line)
    print("->", a.out)


if __name__ == "__main__":
    main()
