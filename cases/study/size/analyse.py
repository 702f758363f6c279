#!/usr/bin/env python3
"""The size study's tables and figure, from size_study.csv (run.py).

Per porosity and size factor (size_convergence.csv): the mean over the seeds of the cumulative
strain by 2016-11-01 and of the DSS-window strain per bar, the seed scatter of one sample (the
sample standard deviation, % of the mean), and the mean's difference from the largest size's
mean (%, with the standard error of that difference). The error of one sample against the largest
size's mean is then rms = sqrt(bias^2 + scatter^2): what a column that takes one sample per block
at that size gets wrong, on average, in a block, if the largest size is converged (the study
cannot see beyond its largest size). size_needed.csv gives, per quantity and stated accuracy, the
smallest size whose rms is within it at every porosity. size_study.png shows both quantities
against the size, each seed and the mean with its scatter, relative to the largest size's mean.

    /usr/bin/python3 cases/study/size/analyse.py [--csv size_study.csv] [--out-dir DIR]
"""
import argparse
import csv
import math
import os
import statistics

HERE = os.path.dirname(os.path.abspath(__file__))
QUANTITIES = [("cumulative_strain_2016", "cumulative strain to 2016-11"),
              ("strain_per_bar", "DSS-window strain per bar"),
              ("strain_per_bar_wide", "strain per bar 2015-01 to 2017-07")]
ACCURACIES = [2.0, 5.0, 10.0, 20.0]


def read(path):
    with open(path) as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#")) if r["status"] == "ok"]
    cpu = sorted({r["cpu"] for r in rows})
    return rows, cpu


def groups(rows):
    g = {}
    for r in rows:
        g.setdefault((float(r["porosity"]), float(r["size_factor"])), []).append(r)
    return g


def stats(values):
    m = statistics.fmean(values)
    sd = statistics.stdev(values) if len(values) > 1 else float("nan")
    return m, sd, sd / math.sqrt(len(values)) if len(values) > 1 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv", default=os.path.join(HERE, "size_study.csv"))
    ap.add_argument("--out-dir", default=HERE)
    args = ap.parse_args()
    rows, cpu = read(args.csv)
    g = groups(rows)
    porosities = sorted({p for p, _ in g})
    sizes = sorted({s for _, s in g})
    largest = sizes[-1]
    table, rms = [], {}
    for p in porosities:
        if (p, largest) not in g:
            continue
        for s in sizes:
            if (p, s) not in g:
                continue
            runs = g[(p, s)]
            row = dict(porosity="%.3f" % p, size_factor="%.1f" % s, grains=runs[0]["grains"], seeds=len(runs),
                       broken_in_window=sum(int(r["broken_in_window"]) for r in runs),
                       broken_beside=sum(int(r["broken_year_before"]) + int(r["broken_after"]) for r in runs),
                       wall_s="%.0f" % statistics.median(float(r["wall_s"]) for r in runs))
            for q, _ in QUANTITIES:
                m, sd, se = stats([float(r[q]) for r in runs])
                ml, _, sel = stats([float(r[q]) for r in g[(p, largest)]])
                bias = 100.0 * (m / ml - 1.0)
                scatter = 100.0 * sd / m
                se_bias = 100.0 * math.hypot(se / ml, m * sel / ml ** 2) if s != largest else 0.0
                one = math.hypot(bias, scatter)
                rms[(q, p, s)] = one
                row[q] = "%.4g" % m
                row[q + "_scatter_pct"] = "%.1f" % scatter
                row[q + "_vs_largest_pct"] = "%+.1f ± %.1f" % (bias, se_bias) if s != largest else "0"
                row[q + "_one_sample_rms_pct"] = "%.1f" % one
            table.append(row)
    cols = ["porosity", "size_factor", "grains", "seeds"]
    for q, _ in QUANTITIES:
        cols += [q, q + "_scatter_pct", q + "_vs_largest_pct", q + "_one_sample_rms_pct"]
    cols += ["broken_in_window", "broken_beside", "wall_s"]
    out = os.path.join(args.out_dir, "size_convergence.csv")
    with open(out, "w", newline="") as f:
        f.write("# cases/study/size/analyse.py from size_study.csv (%s). Means over the seeds; *_scatter_pct: "
                "one sample's standard deviation over the seeds (%% of the mean); *_vs_largest_pct: the mean "
                "against size %.1f's mean, with the standard error of the difference; *_one_sample_rms_pct: "
                "sqrt(bias^2 + scatter^2), one sample's error if size %.1f is converged; broken_*: grains "
                "broken over the seeds in the window and in the year before plus the 8 months after; wall_s: "
                "median run on one core\n" % ("; ".join(cpu), largest, largest))
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in table:
            w.writerow(r)
    needed = []
    for q, label in QUANTITIES:
        for a in ACCURACIES:
            fit = [s for s in sizes if s != largest and all(rms.get((q, p, s), math.inf) <= a for p in porosities)]
            needed.append(dict(quantity=label, accuracy_pct="%g" % a,
                               smallest_size=("%.1f" % fit[0]) if fit else
                               "none below %.1f (one sample there: %.1f %% at most)" % (
                                   largest, max(rms.get((q, p, largest), math.nan) for p in porosities))))
    out2 = os.path.join(args.out_dir, "size_needed.csv")
    with open(out2, "w", newline="") as f:
        f.write("# cases/study/size/analyse.py: the smallest size factor whose one-sample rms error "
                "(size_convergence.csv) is within the accuracy at every porosity, against size %.1f's mean\n"
                % largest)
        w = csv.DictWriter(f, fieldnames=["quantity", "accuracy_pct", "smallest_size"])
        w.writeheader()
        for r in needed:
            w.writerow(r)
    sigma_h_effect(g, os.path.join(os.path.dirname(args.csv), "sigma_h_study.csv"), args.out_dir)
    plot(rows, g, porosities, sizes, largest, os.path.join(args.out_dir, "size_study.png"), cpu)
    print("-> %s, %s, size_study.png" % (out, out2))


def sigma_h_effect(g, path, out_dir):
    """sigma_h_effect.csv: per porosity, the seed-mean window rate and cumulative strain with
    sigma_h' = 15 MPa (sigma_h_study.csv, run.py --sigma-h 15) against the main job's 22 MPa
    (size_study.csv) at the same size and seeds; make_log.py's u_sigma_h."""
    if not os.path.exists(path):
        return
    other, _ = read(path)
    h = groups(other)
    rows = []
    for (p, s), runs in sorted(h.items()):
        if (p, s) not in g:
            continue
        seeds = {r["seed"] for r in runs} & {r["seed"] for r in g[(p, s)]}
        if not seeds:
            continue
        row = dict(porosity="%.3f" % p, size_factor="%.1f" % s, seeds=len(seeds))
        for q in ("strain_per_bar", "cumulative_strain_2016"):
            a = statistics.fmean(float(r[q]) for r in g[(p, s)] if r["seed"] in seeds)
            b = statistics.fmean(float(r[q]) for r in runs if r["seed"] in seeds)
            row[q + "_22"] = "%.5g" % a
            row[q + "_15"] = "%.5g" % b
            row[q + "_relative_change"] = "%.4f" % (b / a - 1.0)
        rows.append(row)
    with open(os.path.join(out_dir, "sigma_h_effect.csv"), "w", newline="") as f:
        f.write("# cases/study/size/analyse.py: one-block columns at 2,970 m, in-situ sigma_h' 15 MPa "
                "(sigma_h_study.csv) against the main job's 22 MPa (size_study.csv), means over the same seeds; "
                "*_relative_change: 15 MPa / 22 MPa - 1\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow(r)


def plot(rows, g, porosities, sizes, largest, path, cpu):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    # The rate panels are clipped: a sample that breaks a grain in the window reads several times
    # the others' rate; such runs are crosses, and a clipped one is written beside the edge.
    clip = {"strain_per_bar": (-40.0, 60.0), "strain_per_bar_wide": (-40.0, 60.0)}
    colours = ["tab:blue", "tab:orange", "tab:red"]
    for ax, (q, label) in zip(axes, QUANTITIES):
        for k, p in enumerate(porosities):
            if (p, largest) not in g:
                continue
            ref = statistics.fmean(float(r[q]) for r in g[(p, largest)])
            xs, ms, sds = [], [], []
            for s in sizes:
                if (p, s) not in g:
                    continue
                v = [100.0 * (float(r[q]) / ref - 1.0) for r in g[(p, s)]]
                x = s * (1.0 + 0.03 * (k - 1))
                for r, y in zip(g[(p, s)], v):
                    event = int(r["broken_in_window"]) > 0
                    lo, hi = clip.get(q, (-math.inf, math.inf))
                    shown = min(max(y, lo), hi)
                    ax.plot([x], [shown], "x" if event else "o", ms=5 if event else 3, alpha=0.7,
                            color=colours[k % 3])
                    if shown != y:
                        ax.annotate("%+.0f %%" % y, (x, shown), fontsize=6.5, xytext=(3, -8 if y > 0 else 3),
                                    textcoords="offset points", color=colours[k % 3])
                xs.append(x)
                ms.append(statistics.fmean(v))
                sds.append(statistics.stdev(v) if len(v) > 1 else 0.0)
            lo, hi = clip.get(q, (-math.inf, math.inf))
            ms = [min(max(m, lo), hi) for m in ms]
            ax.errorbar(xs, ms, yerr=sds, color=colours[k % 3], marker="s", capsize=3, alpha=0.8,
                        label="porosity %.1f %%" % (100 * p))
        if q in clip:
            ax.set_ylim(*clip[q])
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xscale("log")
        ax.set_xticks(sizes)
        ax.set_xticklabels(["%.1f" % s for s in sizes])
        ax.set_xlabel("size factor (1 = the paper's 2.5 x 2.5 x 6.25 mm)")
        ax.set_title(label, fontsize=10)
    axes[0].set_ylabel("against the mean at size %.1f (%%)" % largest)
    axes[0].legend(fontsize=8)
    fig.suptitle("One DEM sample at 2,970 m through NAM's history: seeds (dots; crosses: grains broke in the "
                 "window), their mean and scatter (%s)" % "; ".join(cpu), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
