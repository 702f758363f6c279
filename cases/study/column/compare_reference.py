#!/usr/bin/env python3
"""A column run against the full-size reference (one size-1.0 DEM sample per block), block by block.

    /usr/bin/python3 cases/study/column/compare_reference.py RUN [REFERENCE] [--out FILE]

RUN and REFERENCE are sscm-column output folders (REFERENCE defaults to
cases/study/column/results/reference_full). Writes, per block, both window rates (strain per bar
over the DSS window), both cumulative strains at the window's end, their relative differences and
the grains the reference's sample broke, the window-rate difference over the sum of the two runs'
solver bounds (strain_per_bar_uncertainty: within 1, the two agree within what their solvers
resolve), then a summary (RMS, largest, mean of each difference;
the total compaction of both) as comment lines; default FILE: reference_errors.csv beside this
script. Prints the summary.
"""
import argparse
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from study_tools import column_run  # noqa: E402


def load(folder):
    return column_run(folder, "compare_reference.py")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("reference", nargs="?", default=os.path.join(HERE, "results", "reference_full"))
    ap.add_argument("--out", default=os.path.join(HERE, "reference_errors.csv"))
    a = ap.parse_args()
    run, run_summary = load(a.run)
    ref, ref_summary = load(a.reference)
    if [r["block"] for r in run] != [r["block"] for r in ref]:
        sys.exit("compare_reference.py: the two runs have different blocks")
    out = []
    for r, q in zip(run, ref):
        rate, rate_ref = float(r["strain_per_bar"]), float(q["strain_per_bar"])
        strain, strain_ref = float(r["strain_at_window_end"]), float(q["strain_at_window_end"])
        out.append(dict(block=int(r["block"]), porosity=float(r["porosity"]), strain_per_bar=rate,
                        strain_per_bar_reference=rate_ref, rate_error_pct=100 * (rate / rate_ref - 1),
                        strain_2016=strain, strain_2016_reference=strain_ref,
                        strain_error_pct=100 * (strain / strain_ref - 1),
                        reference_broken_grains=int(float(q["broken_grains"])),
                        rate_difference_over_solver_bounds=(rate - rate_ref) / (
                            float(r["strain_per_bar_uncertainty"]) + float(q["strain_per_bar_uncertainty"]))))

    def stats(key):
        v = [o[key] for o in out]
        return math.sqrt(sum(x * x for x in v) / len(v)), max(v, key=abs), sum(v) / len(v)

    lines = []
    for key, what in (("rate_error_pct", "window rate"), ("strain_error_pct", "strain at the window's end")):
        rms, worst, mean = stats(key)
        lines.append(f"{what}: RMS {rms:.1f} %, largest {worst:+.1f} %, mean {mean:+.1f} %")
    worst_bound = max((o["rate_difference_over_solver_bounds"] for o in out), key=abs)
    lines.append(f"largest window-rate difference over the two runs' solver bounds {worst_bound:+.2f}")
    total, total_ref = run_summary["total_compaction_m"], ref_summary["total_compaction_m"]
    lines.append(f"total compaction {total:.4f} m against {total_ref:.4f} m ({100 * (total / total_ref - 1):+.1f} %)")
    root = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
    name = lambda p: os.path.relpath(os.path.abspath(p), root)
    with open(a.out, "w", newline="") as f:
        f.write(f"# compare_reference.py: {name(a.run)} (code {run_summary['version']}) against {name(a.reference)} "
                f"(code {ref_summary['version']}, {ref_summary['cpu']})\n")
        for line in lines:
            f.write(f"# {line}\n")
        f.write("# caption: " + "; ".join(lines) + ".\n")
        w = csv.DictWriter(f, fieldnames=list(out[0].keys()), lineterminator="\n")
        w.writeheader()
        for o in out:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in o.items()})
    print("\n".join(lines))
    print("->", a.out)


if __name__ == "__main__":
    main()
