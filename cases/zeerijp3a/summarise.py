#!/usr/bin/python3
"""The results tables of cases/zeerijp3a/README.md from a run of run.sh:

    python3 cases/zeerijp3a/summarise.py OUT [--date YYYY-MM-DD] [--tag TAG]
    python3 cases/tables.py                      # then fills the README's tables from them

Reads OUT/dem, OUT/linear and OUT/rticm (compaction_log.csv, time_series.csv, summary.json) and
writes beside this script:
  - results_classes.csv: one row per material point of the DEM column (a porosity class): its
    sample's porosity (generation and in situ), its blocks, their porosity range, their strain per
    bar over the DSS window and their cumulative strain at the window's end (November 2016), and
    the sample's broken grains;
  - results_columns.csv: one row per point kind: total compaction by 2015-01-01 and by the end of
    the history, the blocks' window rates, the run's cost.
Each file starts with '#' lines naming the run's code version, CPU, ranks and date (--date: the
day the run was made; default today). --tag TAG writes results_TAG_classes.csv and
results_TAG_columns.csv instead (the core-plug case: --tag core).
"""
import csv
import datetime
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def rows_of(path):
    with open(path) as f:
        return list(csv.DictReader(l for l in f if l.strip() and not l.startswith('#')))


def compaction_at(series, year):
    """Total compaction linearly interpolated at a decimal year."""
    pts = [(float(r['decimal_year']), float(r['total_compaction_m'])) for r in series]
    for (y0, c0), (y1, c1) in zip(pts, pts[1:]):
        if y0 <= year <= y1:
            return c0 + (c1 - c0) * (year - y0) / (y1 - y0) if y1 > y0 else c1
    return float('nan')


def header(f, summary, date, caption):
    f.write(f"# written by cases/zeerijp3a/summarise.py from a run of {summary['case']}\n")
    f.write(f"# code {summary['version']}, CPU {summary['cpu']}, {summary['ranks']} rank(s), run on {date}\n")
    f.write(f"# caption: {caption}. Code {summary['version']}, {summary['cpu']}, {summary['ranks']} rank(s), {date}.\n")


def main():
    args = sys.argv[1:]
    date = datetime.date.today().isoformat()
    if '--date' in args:
        i = args.index('--date')
        date = args[i + 1]
        del args[i:i + 2]
    tag = ''
    if '--tag' in args:
        i = args.index('--tag')
        tag = args[i + 1] + '_'
        del args[i:i + 2]
    if len(args) != 1:
        sys.exit(__doc__)
    out = Path(args[0])
    runs = {k: (rows_of(out / k / 'compaction_log.csv'), rows_of(out / k / 'time_series.csv'),
                json.loads((out / k / 'summary.json').read_text())) for k in ('dem', 'linear', 'rticm')}

    log, _, summary = runs['dem']
    classes = {}
    for r in log:
        classes.setdefault(int(r['point']), []).append(r)
    with open(HERE / f'results_{tag}classes.csv', 'w') as f:
        header(f, summary, date, f"the DEM column's porosity classes (one sample each, size factor of the case), "
               f"{len(log)} blocks; rates and strains are the range over the class's blocks")
        f.write('point,sample_porosity,sample_porosity_in_situ,blocks,block_porosity,strain_per_bar,'
                'strain_nov2016_percent,broken_grains\n')
        for p in sorted(classes, key=lambda k: float(classes[k][0]['sample_porosity'])):
            rs = classes[p]
            phi = [float(r['porosity']) for r in rs]
            rate = [float(r['strain_per_bar']) for r in rs]
            eps = [100 * float(r['strain_at_window_end']) for r in rs]
            f.write(f"{p},{float(rs[0]['sample_porosity']):.4f},{float(rs[0]['sample_porosity_in_situ']):.4f},{len(rs)},"
                    f"{min(phi):.3f} to {max(phi):.3f},{min(rate):.3e} to {max(rate):.3e},{min(eps):.3f} to {max(eps):.3f},"
                    f"{rs[0]['broken_grains']}\n")

    with open(HERE / f'results_{tag}columns.csv', 'w') as f:
        header(f, summary, date, 'the three columns of run.sh on the same blocks and pressure history; '
               'the continuum columns on one rank')
        f.write('point,points,compaction_2015_m,compaction_end_m,strain_per_bar,newton_iterations,wall_s\n')
        names = {'dem': 'DEM (SSCM), porosity classes', 'linear': 'linear, C_m = 1e-5 /bar',
                 'rticm': 'RTiCM, NAM 2021 factors'}
        for k, (lg, ts, s) in runs.items():
            rate = [float(r['strain_per_bar']) for r in lg]
            f.write(f"\"{names[k]}\",{s['material_points']},{compaction_at(ts, 2015.0):.4f},"
                    f"{s['total_compaction_m']:.4f},{min(rate):.3e} to {max(rate):.3e},{s['newton_iterations']},"
                    f"{s['wall_seconds']:.3g}\n")
    print(f'summarise.py: {HERE / f"results_{tag}classes.csv"}, {HERE / f"results_{tag}columns.csv"}')


if __name__ == '__main__':
    main()
