#!/usr/bin/env python3
"""The column study's chart: the error of every strategy's 2016 log against its cost.

    analyse.py [OUT]      (OUT: out/study_column, the folders run.sh wrote; or results/ here, the
                           committed copies of every run's compaction_log.csv, summary.json and
                           time_series.csv, which the first form refreshes)

Reference: OUT/reference_full, one full-size DEM sample per block (cases/zeerijp3a/column_reference.toml),
else OUT/dem_w0, one sample of the case's size (0.6) per block.
For every run folder with a compaction_log.csv:
  - window_rms, window_max: the RMS and the largest relative difference, over the 31 blocks, of
    the strain per bar over the DSS window (April-November 2016) from the reference's;
  - strain_2016_rms: the same for the cumulative strain at the window's end (November 2016);
  - total_error: the relative difference of the total compaction by 2017;
  - cost: wall seconds, the trials' seconds summed over every point (trials_all_points_s), the
    consolidation, Newton iterations (or decoupled iterations), material-point steps (trials).
Writes study_column.csv and study_column.png beside this script and prints the table (README).
"""
import csv
import datetime
import json
import math
import pathlib
import shutil
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent

LABELS = {
    'reference_full': 'DEM, one full-size sample per block (reference)',
    'reference_full_fresh_trials': 'DEM, one full-size sample per block, no continued trials',
    'dem_w0': 'DEM, one 0.6 sample per block',
    'dem_w002': 'DEM, 2 % classes',
    'dem_w004': 'DEM, 4 % classes, unscaled',
    'dem_w008': 'DEM, 8 % classes',
    'dem_w004_fd': 'DEM 4 %, Newton with FD tangents',
    'dem_w004_qn': 'DEM 4 %, quasi-Newton (L-BFGS), first 30 steps',
    'dem_w004_newton': 'DEM 4 %, Newton (the others: the decoupled update)',
    'dem_w004_scaled': 'DEM 4 %, cells scaled by the window-tangent fit (the main job)',
    'dem_w008_scaled': 'DEM 8 %, cells scaled by the window-tangent fit',
    'dem_w004_size1_scaled': 'DEM 4 %, full-size samples, cells scaled',
    'dem_w008_size1_scaled': 'DEM 8 %, full-size samples, cells scaled',
    'dem_w004_atol02': 'DEM 4 %, residual 0.2 kPa',
    'dem_w004_unb3e6': 'DEM 4 %, steps end at unbalanced 3e-6',
    'dem_w004_s2': 'DEM 4 %, sample seed 2',
    'dem_w004_s3': 'DEM 4 %, sample seed 3',
    'linear_case': 'linear, C_m = 1e-5 /bar (the case)',
    'linear_field_average': 'linear, field-average C_m (fitted)',
    'linear_secant': 'linear, C_m(phi) secant fit',
    'linear_window': 'linear, C_m(phi) window-tangent fit',
    'rticm_case': 'RTiCM, NAM 2021, C_m = 1e-5 /bar',
    'rticm_nam_shape': 'RTiCM, NAM factors, C_m(phi) fit',
    'rticm_fit': 'RTiCM, c_md, c_mref, b fitted',
    'rticm_fit_fd': 'RTiCM fit, FD tangents',
    'rticm_fit_qn': 'RTiCM fit, quasi-Newton',
    'rticm_fit_decoupled': 'RTiCM fit, decoupled',
}


def read_log(folder):
    with open(folder / 'compaction_log.csv') as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def zeerijp_make_log():
    """cases/zeerijp3a/make_log.py as a module (its centred_rates measures the rate at the window)."""
    sys.path.insert(0, str(HERE.parent.parent / 'zeerijp3a'))
    import make_log
    return make_log


def centred(folder):
    """Each block's strain per bar over ±5 bar about the DSS window's centre (make_log.py), or None."""
    c = zeerijp_make_log().centred_rates(folder, 5.0)
    return None if c is None else c['rate']


def rel_errors(rows, ref, key):
    return [float(a[key]) / float(b[key]) - 1.0 for a, b in zip(rows, ref)]


def solvers_first_steps(out):
    """The four solvers on the DEM column over its first 30 steps (1960-1978), each from a fresh
    consolidation: iterations, material-point steps (trials), the trials' seconds, wall seconds and
    the largest difference of the column's mean strain (total compaction over the column's
    thickness) from the tangent run's, over the dates both converged (a solver that cuts a step
    ends its 30 steps at another date, so the last states do not compare)."""
    names = [('dem_w004_30', 'Newton, trial tangents'), ('dem_w004_fd', 'Newton, finite-difference tangents'),
             ('dem_w004_qn', 'quasi-Newton (L-BFGS)'), ('dem_w004_decoupled_30', 'decoupled per-cell update')]
    have = [(n, l) for n, l in names if (out / n / 'summary.json').exists()]
    if not have or have[0][0] != 'dem_w004_30':
        return
    base = read_log(out / 'dem_w004_30')
    thickness = sum(float(r['depth_bottom_m']) - float(r['depth_top_m']) for r in base)

    def compaction_by_day(folder):
        with open(folder / 'time_series.csv') as f:
            return {r['day']: float(r['total_compaction_m']) for r in csv.DictReader(l for l in f if not l.startswith('#'))}

    base_series = compaction_by_day(out / 'dem_w004_30')
    print('| solver (DEM, 4 % classes, first 30 steps) | status | iterations | material-point steps | trials, all points (s) '
          '| wall (s) | largest mean-strain difference from Newton-tangent |')
    print('|---|---|---|---|---|---|---|')
    rows = []
    for n, l in have:
        s = json.loads((out / n / 'summary.json').read_text())
        series = compaction_by_day(out / n)
        common = [d for d in series if d in base_series]
        diff = max(abs(series[d] - base_series[d]) for d in common) / thickness
        rows.append((n, l, s['status'], s['steps'], s['newton_iterations'], s['material_point_steps'],
                     s['time_split']['trials_all_points_s'], s['wall_seconds'], diff))
        print(f"| {l} | {s['status']} ({s['steps']} steps) | {s['newton_iterations']} | {s['material_point_steps']} | "
              f"{s['time_split']['trials_all_points_s']:.0f} | {s['wall_seconds']:.0f} | {diff:.2e} |")
    with open(HERE / 'study_solvers.csv', 'w') as f:
        f.write('# analyse.py: the solvers on the DEM column (4 % classes) over its first 30 steps; strain_difference: '
                'the largest |mean strain of the column - the Newton-tangent run\'s| over the dates both converged\n')
        f.write(f'# caption: the first 30 steps (1960-1978) of the 4 % classes, unscaled; code {s["version"]}, '
                f'{s["cpu"]}, {s["ranks"]} rank(s), analysed {datetime.date.today()}.\n')
        w = csv.writer(f, lineterminator='\n')
        w.writerow(['run', 'solver', 'status', 'steps', 'iterations', 'material_point_steps', 'trials_all_points_s',
                    'wall_s', 'strain_difference'])
        for r in rows:
            w.writerow([f'{x:.3g}' if isinstance(x, float) else x for x in r])


def seed_scatter(out):
    """cases/zeerijp3a/seed_scatter.csv from the main job's classes under seeds 1-3 (dem_w004, _s2, _s3):
    per class, the rates of its first block and their relative standard deviation (make_log.py reads it)."""
    names = ['dem_w004', 'dem_w004_s2', 'dem_w004_s3']
    if not all((out / n / 'compaction_log.csv').exists() for n in names):
        return
    logs = [read_log(out / n) for n in names]
    if any(json.loads((out / n / 'summary.json').read_text())['status'] != 'ok' for n in names):
        print('seed_scatter: a seed run did not finish; seed_scatter.csv not written')
        return
    rows, seen = [], set()
    for i, r in enumerate(logs[0]):
        if r['point'] in seen:
            continue
        seen.add(r['point'])
        rates = [float(l[i]['strain_per_bar']) for l in logs]
        mean = sum(rates) / len(rates)
        std = math.sqrt(sum((x - mean) ** 2 for x in rates) / (len(rates) - 1))
        rows.append((float(r['sample_porosity']), rates, std / mean))
    rows.sort()
    path = HERE.parent.parent / 'zeerijp3a' / 'seed_scatter.csv'
    with open(path, 'w') as f:
        f.write('# the window strain per bar of the main job\'s classes (cases/zeerijp3a/column.toml) under sample seeds '
                '1, 2, 3: written by cases/study/column/analyse.py from run.sh\'s dem_w004, dem_w004_s2, dem_w004_s3\n')
        s = json.loads((out / names[0] / 'summary.json').read_text())
        f.write(f'# code {s["version"]}, {s["cpu"]}, {s["ranks"]} ranks, analysed {datetime.date.today()}\n')
        f.write('sample_porosity,rate_seed1,rate_seed2,rate_seed3,relative_std\n')
        for phi, rates, rel in rows:
            f.write(f'{phi:.6f},' + ','.join(f'{x:.6e}' for x in rates) + f',{rel:.6f}\n')
    print('| class (sample porosity) | rate, seeds 1 / 2 / 3 (1e-5 /bar) | relative std |')
    print('|---|---|---|')
    for phi, rates, rel in rows:
        print(f'| {100 * phi:.2f} % | ' + ' / '.join(f'{1e5 * x:.4f}' for x in rates) + f' | {100 * rel:.2f} % |')
    print(f'seed_scatter: -> {path}')


def window_widths(out):
    """The strain per bar of each class over windows centred on the DSS window's centre, wider than it:
    the records (steps of at most 5 bar) nearest to centre -/+ half a width (make_log.centred_rates),
    for the first block of each class. study_window.csv."""
    make_log = zeerijp_make_log()
    rows = []
    for name in ('dem_w004', 'dem_w0'):
        if not (out / name / 'column.h5').exists():
            continue
        log = read_log(out / name)
        first = {}  # class (0-based) -> its first block's row index; and the class's mean porosity
        phis = {}
        for i, r in enumerate(log):
            k = int(r['point']) - 1
            first.setdefault(k, i)
            phis.setdefault(k, []).append(float(r['porosity']))
        for half in (None, 2.5, 5.0, 10.0, 20.0):
            c = make_log.centred_rates(out / name, half)
            for k in sorted(first):
                rows.append((name, k, float(np.mean(phis[k])), 'DSS window' if half is None else f'+-{half:g} bar',
                             c['width'], float(c['rate'][first[k]])))
    if not rows:
        return
    with open(HERE / 'study_window.csv', 'w') as f:
        f.write('# analyse.py: strain per bar of the first block of each class over windows centred on the DSS '
                'window (width: the reservoir-pressure drop over it, bar)\n')
        f.write('run,class,porosity,window,width_bar,strain_per_bar\n')
        for r in rows:
            f.write(f'{r[0]},{r[1]},{r[2]:.4f},{r[3]},{r[4]:.3f},{r[5]:.6e}\n')
    print('| run | class porosity | ' + ' | '.join(w for w in dict.fromkeys(r[3] for r in rows)) + ' |')
    by = {}
    for r in rows:
        by.setdefault((r[0], r[1], r[2]), []).append(r)
    print('|---|---|' + '---|' * len(dict.fromkeys(r[3] for r in rows)))
    for (name, k, phi), rs in by.items():
        if name == 'dem_w0' and k % 4:
            continue  # one block in four of the reference
        base = rs[0][5]
        cells = [f'{1e5 * rs[0][5]:.4f} ({rs[0][4]:.2f} bar)'] + [
            f'{100 * (r[5] / base - 1):+.1f} % ({r[4]:.1f} bar)' for r in rs[1:]]
        print(f'| {name} | {100 * phi:.2f} % | ' + ' | '.join(cells) + ' |')


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else 'out/study_column')
    ref_name = 'reference_full' if (out / 'reference_full' / 'compaction_log.csv').exists() else 'dem_w0'
    ref_dir = out / ref_name
    ref = read_log(ref_dir) if (ref_dir / 'compaction_log.csv').exists() else None
    ref_total = json.loads((ref_dir / 'summary.json').read_text())['total_compaction_m'] if ref else None
    results = []
    for name in LABELS:
        d = out / name
        if not (d / 'compaction_log.csv').exists():
            continue
        s = json.loads((d / 'summary.json').read_text())
        rows = read_log(d)
        r = dict(name=name, label=LABELS[name], status=s['status'], wall_s=s['wall_seconds'],
                 consolidation_s=s['time_split']['consolidation_s'], trials_cpu_s=s['time_split']['trials_all_points_s'],
                 points=s['material_points'], steps=s['steps'], iterations=s['newton_iterations'],
                 point_steps=s['material_point_steps'], total_m=s['total_compaction_m'], cpu=s['cpu'],
                 ranks=s['ranks'])
        if ref and s['status'] == 'ok':
            # the rate at the window's state over ±5 bar (make_log.py's dem_strain_per_bar_centred)
            cr, cref = centred(d), centred(ref_dir)
            if cr is not None and cref is not None:
                ce = [a / b - 1.0 for a, b in zip(cr, cref)]
                r.update(centred_rms=math.sqrt(sum(x * x for x in ce) / len(ce)), centred_max=max(abs(x) for x in ce))
            w = rel_errors(rows, ref, 'strain_per_bar')
            c = rel_errors(rows, ref, 'strain_at_window_end')
            r.update(window_rms=math.sqrt(sum(x * x for x in w) / len(w)), window_max=max(abs(x) for x in w),
                     strain_2016_rms=math.sqrt(sum(x * x for x in c) / len(c)), total_error=r['total_m'] / ref_total - 1.0)
        results.append(r)
    if not results:
        sys.exit(f'analyse.py: no runs under {out}')
    errors = ['window_rms', 'window_max', 'centred_rms', 'centred_max', 'strain_2016_rms', 'total_error']
    cols = ['name', 'label', 'status', 'wall_s', 'consolidation_s', 'trials_cpu_s', 'points', 'steps', 'iterations',
            'point_steps', 'total_m'] + [e + '_pct' for e in errors] + ['ranks', 'cpu']
    ref_summary = json.loads((ref_dir / 'summary.json').read_text()) if ref else {}
    with open(HERE / 'study_column.csv', 'w', newline='') as f:
        f.write(f'# cases/study/column/analyse.py over {out}; *_pct: errors relative to {ref_name} '
                f'({LABELS[ref_name]}), per cent; wall_s etc. in seconds on the CPU named\n')
        f.write(f'# caption: errors against {LABELS[ref_name]} over the 31 blocks; code '
                f'{ref_summary.get("version", "?")}, {ref_summary.get("cpu", "?")}, analysed {datetime.date.today()}.\n')
        w = csv.DictWriter(f, fieldnames=cols, extrasaction='ignore')
        w.writeheader()
        for r in results:
            row = {k: (f'{v:.6g}' if isinstance(v, float) else v) for k, v in r.items()}
            row.update({e + '_pct': f'{100 * r[e]:.2f}' for e in errors if e in r})
            w.writerow(row)

    def pct(r, k):
        return f'{100 * r[k]:+.2f} %' if k in r else '-'

    print('| strategy | points | wall (s) | trials, all points (s) | iterations | point steps | window rate: RMS / max error '
          '| rate at the window, ±5 bar: RMS / max | strain Nov 2016: RMS error | total compaction (m), error |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for r in results:
        win = f"{100 * r['window_rms']:.2f} / {100 * r['window_max']:.2f} %" if 'window_rms' in r else '-'
        cen = f"{100 * r['centred_rms']:.2f} / {100 * r['centred_max']:.2f} %" if 'centred_rms' in r else '-'
        c16 = f"{100 * r['strain_2016_rms']:.2f} %" if 'strain_2016_rms' in r else '-'
        print(f"| {r['label']} | {r['points']} | {r['wall_s']:.3g} | {r['trials_cpu_s']:.3g} | {r['iterations']} | "
              f"{r['point_steps']} | {win} | {cen} | {c16} | {r['total_m']:.4f}, {pct(r, 'total_error')} |")
    print(f"CPU: {results[0]['cpu']}")

    seed_scatter(out)
    window_widths(out)
    solvers_first_steps(out)
    # The runs' logs and summaries, committed beside the chart (results/), so that the numbers
    # here can be checked without rerunning: analyse.py results/ reads them back the same way.
    res = HERE / 'results'
    if out.resolve() != res.resolve():
        res.mkdir(exist_ok=True)
        for r in results:
            (res / r['name']).mkdir(exist_ok=True)
            for f in ('compaction_log.csv', 'summary.json', 'time_series.csv', 'column.h5'):
                if f == 'column.h5' and r['name'] != ref_name:
                    continue  # the reference's per-step records (make_log.py reads its grain failures)
                if (out / r['name'] / f).exists():
                    shutil.copyfile(out / r['name'] / f, res / r['name'] / f)

    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(18, 5.6))
    for r in results:
        if 'window_rms' not in r or r['name'] == ref_name:
            continue
        dem = r['name'].startswith('dem')
        marker = 'o' if dem else ('s' if r['name'].startswith('linear') else '^')
        for a, key in ((ax[0], 'window_rms'), (ax[1], 'centred_rms'), (ax[2], 'total_error')):
            if key not in r:
                continue
            y = max(abs(r[key]) * 100, 1e-3)
            a.loglog(r['wall_s'], y, marker, ms=7, color='C0' if dem else 'C1')
            a.annotate(r['label'], (r['wall_s'], y), fontsize=6.5, xytext=(4, 2), textcoords='offset points')
    ref_wall = next((r['wall_s'] for r in results if r['name'] == ref_name), None)
    for a, title in ((ax[0], 'strain per bar over the DSS window (one step): RMS error over the blocks (%)'),
                     (ax[1], 'strain per bar at the window, +-5 bar: RMS error over the blocks (%)'),
                     (ax[2], 'total compaction by 2017: |error| (%)')):
        if ref_wall:
            a.axvline(ref_wall, color='grey', ls=':', lw=1)
            a.text(ref_wall, a.get_ylim()[1], ' reference', fontsize=7, va='top', color='grey')
        a.set_xlabel(f"wall time (s), {results[0]['cpu']}")
        a.set_title(title, fontsize=10)
        a.grid(True, which='both', alpha=0.3)
    fig.suptitle(f'Zeerijp-3a column (ILLUSTRATIVE porosity log): error against {LABELS[ref_name]} vs cost',
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(HERE / 'study_column.png', dpi=110)
    print(f'analyse.py: {len(results)} runs -> {HERE / "study_column.csv"}, study_column.png')


if __name__ == '__main__':
    main()
