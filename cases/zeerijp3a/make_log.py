#!/usr/bin/python3
"""The Zeerijp-3a compaction log with its uncertainty: python3 cases/zeerijp3a/make_log.py OUT

Reads the runs under OUT (run.sh: OUT/dem, OUT/linear, OUT/rticm, and OUT/dem_s<k> when
SSCM_SEEDS was given) and writes OUT/zeerijp3a_log.csv, one row per block: the DEM strain per bar
over the DSS window with its uncertainty, the cumulative strain by November 2016, and the linear
and RTiCM values beside them.

The DEM rate's uncertainty budget, one column per part (1/bar; how each is obtained is written
in the file's header):
  - u_solver: the column solver's part, a bound (strain_per_bar_uncertainty of the DEM log: every
    block's stress within residual_atol of equilibrium at both ends of the window);
  - u_seed: the scatter of one packing draw over sqrt(seeds). With seed runs under OUT
    (dem_s<k>) u_sample is the standard deviation over the seeds of each block's rate, and the
    rate is their mean; without them it is the relative standard deviation measured by the
    column study's seed runs (cases/zeerijp3a/seed_scatter.csv), interpolated in the sample
    porosity and held at its ends;
  - u_size: |the rate - the full-size reference's| (cases/study/column/results/reference_full:
    one size-1.0 sample per block; with reference_full_s2, _s3, ... of other sample seeds, the
    median over the seeds, which leaves out one seed's grain failures in the window), so the
    sample size and the class sharing together (u_class is then NaN);
  - u_pressure: |the rate on the continuous pressure estimate - on the joined series| (runs in
    cases/study/column/results/);
  - u_biot: a bound of the grains' own expansion that alpha = 1 leaves out, dp / (3 K_s) per bar;
  - u_label: the porosity label, the difference between labelling a block by the sample's
    generation porosity (the case's choice) and by its in-situ porosity, read from the run's own
    samples (NaN where that needs a sample outside them; the blocks whose sample broke a grain in
    the window are left out of the rate curve);
  - u_sigma_h: the rate's change from sigma_h' = 22 MPa to 15 MPa, from one-block columns
    (cases/study/size/sigma_h_effect.csv), interpolated in the sample porosity.
u_size and u_pressure are measured for the main job's 31 blocks; a run of other blocks gets NaN
there. u_total is the root sum of squares of the parts that are numbers, also as a fraction of
the rate; the header gives each part's mean share and whether every block is below 10 %.

dem_strain_per_bar_centred is the same rate measured over a wider window centred on the DSS
window's state (the converged steps nearest to its centre pressure -/+ 5 bar, about 8 bar), with
its uncertainty u_total_centred from the solver and seed parts: the DSS window is a single column step
of about 1.3 bar, and a strain step whose walls start and stop at full speed reads the size of
the step before it (the wall ramp removes that: cases/study/point/README.md);
window_step_effect, the relative difference, is the check that the window's step reads its
state (within 0.6 % on the main job).
"""
import csv
import math
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def read(path):
    lines = Path(path).read_text().splitlines()
    return [l for l in lines if l.startswith('#')], list(csv.DictReader(l for l in lines if l and not l.startswith('#')))


def interp(x, xs, ys):
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    for i in range(1, len(xs)):
        if x <= xs[i]:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return ys[-1]


def rate_window_days(case_text, day):
    """The run's rate window ([pressure] rate_window of its case text) in days from 1970-01-01; the
    run's first and last step without one (the column's default)."""
    import datetime
    import tomllib
    window = tomllib.loads(case_text).get('pressure', {}).get('rate_window')
    if not window:
        return float(day[0]), float(day[-1])
    epoch = datetime.date(1970, 1, 1)
    return tuple(float((datetime.date.fromisoformat(d) - epoch).days) for d in window)


def window_steps(day, case_text):
    """The indices of the converged steps nearest to the rate window's ends (rate_window_days)."""
    import numpy as np
    d0, d1 = rate_window_days(case_text.decode() if isinstance(case_text, bytes) else str(case_text), day)
    return int(np.argmin(abs(day - d0))), int(np.argmin(abs(day - d1)))


def centred_rates(run, half_bar):
    """Per block, from the run's column.h5: the strain per bar over the window centred on the rate
    window's (the DSS window's) centre pressure, between the converged steps nearest to centre +
    half_bar and centre - half_bar, or over the rate window itself when half_bar is None ('rate'),
    the block's pore-pressure drop over it ('dp', bar), the reservoir-pressure drop ('width', bar)
    and the block's drop over the rate window itself ('dp_window'); None without column.h5."""
    path = run / 'column.h5'
    if not path.exists():
        return None
    import h5py
    import numpy as np
    with h5py.File(path, 'r') as f:
        day = f['/steps/day'][:]
        p = f['/steps/reservoir_pressure'][:] * 1e-5
        eps = f['/steps/strain'][:]
        pp = f['/steps/pore_pressure'][:] * 1e-5
        text = f.attrs['case_text']
    i0, i1 = window_steps(day, text)
    if half_bar is None:
        a, b = i0, i1
    else:
        centre = 0.5 * (p[i0] + p[i1])
        a = int(np.argmin(abs(p - (centre + half_bar))))
        b = int(np.argmin(abs(p - (centre - half_bar))))
    dp = pp[a] - pp[b]
    return {'rate': list((eps[b] - eps[a]) / dp), 'dp': list(dp), 'width': float(p[a] - p[b]),
            'dp_window': list(pp[i0] - pp[i1]), 'dates': (float(day[a]), float(day[b]))}


def mean_by(xs, ys):
    """The (x, mean y) pairs of equal x, in increasing x."""
    groups = {}
    for x, y in zip(xs, ys):
        groups.setdefault(x, []).append(y)
    keys = sorted(groups)
    return keys, [statistics.fmean(groups[k]) for k in keys]


def label_effects(dem, broken_in_window=None):
    """Per block, |the rate of a sample whose in-situ porosity is the block's - the rate of the
    sample generated at the block's porosity| (1/bar), both read from this run: its samples'
    in-situ porosity against their generation porosity, and its blocks' rates against their
    porosity, interpolated linearly; NaN where the sample needed lies outside the run's samples or
    blocks (no extrapolation). The rate curve leaves out the blocks whose sample broke a grain in
    the window (broken_in_window, per block): such a rate is an event's (several times its
    neighbours'), not the porosity trend the label moves along."""
    gen, ins = mean_by([float(r['sample_porosity']) for r in dem], [float(r['sample_porosity_in_situ']) for r in dem])
    calm = [r for i, r in enumerate(dem) if not (broken_in_window and broken_in_window[i] > 0)]
    phi, rate = mean_by([float(r['porosity']) for r in calm], [float(r['strain_per_bar']) for r in calm])
    nan = float('nan')
    if len(gen) < 2 or len(phi) < 2 or any(b <= a for a, b in zip(ins, ins[1:])):
        return [nan] * len(dem)
    out = []
    for r in dem:
        target = float(r['porosity'])
        if not ins[0] <= target <= ins[-1]:
            out.append(nan)
            continue
        needed = interp(target, ins, gen)  # the generation porosity whose in-situ porosity is the block's
        if not phi[0] <= needed <= phi[-1]:
            out.append(nan)
            continue
        out.append(abs(interp(needed, phi, rate) - float(r['strain_per_bar'])))
    return out


def window_failures(run):
    """Per block, from the run's column.h5: the grains its point broke in the rate window (the DSS
    window), in the year before it, and from its end to the run's last step ('window', 'before',
    'after'; the converged steps nearest to those dates); None without column.h5."""
    path = run / 'column.h5'
    if not path.exists():
        return None
    import h5py
    import numpy as np
    with h5py.File(path, 'r') as f:
        day = f['/steps/day'][:]
        broken = f['/steps/point_broken_grains'][:]
        point_class = f['/cells/point_class'][:].astype(int)
        text = f.attrs['case_text']
    i0, i1 = window_steps(day, text)
    y = int(np.argmin(abs(day - (day[i0] - 365.0))))
    by_class = {'window': broken[i1] - broken[i0], 'before': broken[i0] - broken[y], 'after': broken[-1] - broken[i1]}
    return {k: [int(v[c]) for c in point_class] for k, v in by_class.items()}


def main():
    out = Path(sys.argv[1])
    if not (out / 'dem' / 'compaction_log.csv').exists():
        sys.exit(f'make_log.py: no DEM run under {out}/dem')
    comments, dem = read(out / 'dem' / 'compaction_log.csv')
    seed_dirs = [d for d in sorted(out.glob('dem_s*')) if d.name[5:].isdigit() and (d / 'compaction_log.csv').exists()]
    seeds = [read(d / 'compaction_log.csv')[1] for d in seed_dirs]
    others = {k: read(out / k / 'compaction_log.csv')[1] for k in ('linear', 'rticm')
              if (out / k / 'compaction_log.csv').exists()}
    scatter_file = HERE / 'seed_scatter.csv'
    if seeds:
        source = f'the standard deviation over {1 + len(seeds)} sample seeds run here (rate: their mean)'
    elif scatter_file.exists():
        _, sc = read(scatter_file)
        sc_phi = [float(r['sample_porosity']) for r in sc]
        sc_rel = [float(r['relative_std']) for r in sc]
        source = (f'the relative seed scatter of cases/zeerijp3a/seed_scatter.csv ({len(sc)} classes, 3 seeds), '
                  'interpolated in the sample porosity')
    else:
        source = None
    # The strain per bar at the window's state from a wider window centred on it (±5 bar): the
    # DSS window's own 1.26 bar is one column step, and the two agree only if a step does not
    # read the one before it (README: "The DSS window's step effect").
    centred = [centred_rates(d, 5.0) for d in [out / 'dem'] + seed_dirs]
    # Parts measured once for the main job's column (the same 31 blocks), against runs kept in
    # cases/study/column/results/: the full-size reference (one size-1.0 sample per block: the
    # sample size and the class sharing together) and the main job on the continuous pressure
    # estimate (the pressure history). A run of other blocks gets NaN there, and says so.
    results = HERE.parent / 'study' / 'column' / 'results'
    def kept(name):
        path = results / name / 'compaction_log.csv'
        if not path.exists():
            return None
        rows_kept = read(path)[1]
        same = [q['block'] for q in rows_kept] == [r['block'] for r in dem] and all(
            q['porosity'] == r['porosity'] for q, r in zip(rows_kept, dem))
        return rows_kept if same else None
    reference = kept('reference_full')
    # More seeds of the reference: the median over them per block (an event in one seed's window
    # is several times the others' rate; the median is the rate between events).
    reference_seeds = [q for q in [reference] + [kept(d.name) for d in sorted(results.glob('reference_full_s*'))
                                                  if d.name[len('reference_full_s'):].isdigit()] if q]
    reference_rates = ([statistics.median(float(q[i]['strain_per_bar']) for q in reference_seeds)
                        for i in range(len(dem))] if reference else None)
    # Grain failures in and beside the window, per block: the run's own and the reference's.
    failures = window_failures(out / 'dem')
    reference_failures = window_failures(results / 'reference_full') if reference else None
    continuous = kept('main_job_continuous_pressure')
    joined = kept('main_job')
    # The Biot coefficient: alpha = 1 leaves out the grains' own expansion on depletion, of order
    # dp / (3 K_s) per bar of depletion for quartz grains (K_s = 37 GPa): a bound of the omitted
    # term, the same for every block.
    u_biot = 1e5 / (3.0 * 37e9)
    # The porosity label, from this run's own samples; sigma_h', from one-block columns at 15 MPa
    # against 22 (cases/study/size/sigma_h_effect.csv), interpolated in the sample porosity.
    u_labels = label_effects(dem, failures['window'] if failures else None)
    sh_file = HERE.parent / 'study' / 'size' / 'sigma_h_effect.csv'
    if sh_file.exists():
        _, sh = read(sh_file)
        sh_phi = [float(q['porosity']) for q in sh]
        sh_rel = [float(q['strain_per_bar_relative_change']) for q in sh]
    else:
        sh_phi = None
    rows = []
    for i, r in enumerate(dem):
        rates = [float(r['strain_per_bar'])] + [float(s[i]['strain_per_bar']) for s in seeds]
        rate = statistics.fmean(rates)
        u_solver = float(r['strain_per_bar_uncertainty'])
        if seeds:
            u_sample = statistics.stdev(rates)
        elif source:
            u_sample = abs(rate) * interp(float(r['sample_porosity']), sc_phi, sc_rel)
        else:
            u_sample = float('nan')
        u_seed = u_sample / math.sqrt(len(rates))
        nan = float('nan')
        u_size = abs(rate - reference_rates[i]) if reference else nan
        u_pressure = (abs(float(continuous[i]['strain_per_bar']) - float(joined[i]['strain_per_bar']))
                      if continuous and joined else nan)
        u_label = u_labels[i]
        u_sigma_h = abs(rate * interp(float(r['sample_porosity']), sh_phi, sh_rel)) if sh_phi else nan
        quantified = [u_solver, u_seed, u_size, u_biot, u_pressure, u_label, u_sigma_h]
        u_total = math.sqrt(sum(u * u for u in quantified if u == u))
        if all(c is not None for c in centred):
            c_rates = [c['rate'][i] for c in centred]
            c_rate = statistics.fmean(c_rates)
            # The solver's resolution scales with 1/dp: the same two tolerances over the wider drop.
            u_solver_c = u_solver * centred[0]['dp_window'][i] / centred[0]['dp'][i]
            u_sample_c = (statistics.stdev(c_rates) if seeds
                          else abs(c_rate) * u_sample / abs(rate) if source else float('nan'))
            u_total_c = math.hypot(u_solver_c, u_sample_c / math.sqrt(len(c_rates)))
        else:
            c_rate = u_total_c = float('nan')
        row = {'block': r['block'], 'depth_top_m': r['depth_top_m'], 'depth_bottom_m': r['depth_bottom_m'],
               'porosity': r['porosity'], 'sample_porosity': r['sample_porosity'], 'point': r['point'],
               'dem_strain_per_bar': rate, 'u_solver': u_solver, 'u_seed': u_seed, 'u_class': nan,
               'u_size': u_size, 'u_label': u_label, 'u_sigma_h': u_sigma_h, 'u_biot': u_biot,
               'u_pressure': u_pressure,
               'u_total': u_total, 'u_total_relative': u_total / abs(rate), 'u_sample': u_sample,
               'dem_strain_nov2016': statistics.fmean([float(r['strain_at_window_end'])] +
                                                      [float(s[i]['strain_at_window_end']) for s in seeds]),
               'dem_broken_grains': r['broken_grains'],
               'dem_broken_in_window': failures['window'][i] if failures else nan,
               'dem_broken_beside_window': failures['before'][i] + failures['after'][i] if failures else nan,
               'reference_broken_in_window': reference_failures['window'][i] if reference_failures else nan,
               'reference_broken_beside_window': (reference_failures['before'][i] + reference_failures['after'][i]
                                                  if reference_failures else nan),
               'dem_strain_per_bar_centred': c_rate, 'u_total_centred': u_total_c,
               'u_total_centred_relative': u_total_c / abs(c_rate) if c_rate == c_rate else float('nan'),
               'window_step_effect': rate / c_rate - 1.0 if c_rate == c_rate else float('nan')}
        for k, o in others.items():
            row[f'{k}_strain_per_bar'] = float(o[i]['strain_per_bar'])
            row[f'{k}_strain_nov2016'] = float(o[i]['strain_at_window_end'])
        rows.append(row)
    worst = max(r['u_total_relative'] for r in rows)
    path = out / 'zeerijp3a_log.csv'
    with open(path, 'w', newline='') as f:
        for c in comments:
            if c.startswith('# porosity from') or c.startswith('# sscm-column'):
                f.write(c + '\n')
        f.write('# dem_strain_per_bar: DEM strain per bar of the block\'s pore-pressure drop over the DSS window '
                '(1/bar); u_*: one standard deviation of it (1/bar)\n')
        size_how = (f'measured against the median of {len(reference_seeds)} seed(s)' if reference
                    else 'NaN: the run is not of the main job blocks')
        def mean_share(k):
            v = [r[k] / abs(r['dem_strain_per_bar']) for r in rows if r[k] == r[k]]
            return statistics.fmean(v) if v else float('nan')
        share = {k: mean_share(k) for k in ('u_solver', 'u_seed', 'u_size', 'u_biot', 'u_pressure', 'u_label',
                                             'u_sigma_h')}
        label_blocks = sum(1 for r in rows if r['u_label'] == r['u_label'])
        ranked = sorted((v, k) for k, v in share.items() if v == v)[::-1]
        f.write('# the budget, one standard deviation or a bound of each part (1/bar), each obtained so: '
                'u_solver: a bound, the column solver\'s (every block\'s stress within residual_atol of equilibrium, '
                '2 residual_atol / tangent / dp); u_seed: the scatter of one packing draw, from '
                f'{source or "nowhere (no seed runs and no seed_scatter.csv): NaN"}, over sqrt(seeds); '
                'u_class: NaN, measured together with the size in u_size; u_size: |this rate - the full-size '
                'reference\'s| (cases/study/column/results/reference_full and reference_full_s*: one size-1.0 sample '
                'per block and seed, the median over the seeds; so also the class sharing), '
                f'{size_how}; '
                'u_label: the porosity label, |the rate of the sample whose in-situ porosity is the block\'s - that of '
                'the sample generated at the block\'s porosity| (the case labels by generation), both from this run\'s '
                'own samples and blocks interpolated (the blocks whose sample broke a grain in the window left out), '
                'NaN where that needs a sample outside them '
                f'({label_blocks} of {len(rows)} blocks quantified); u_sigma_h: |the rate\'s change from sigma_h\' = '
                '22 MPa (the case) to 15 MPa|, the middle of the literature\'s 8-22 MPa, one-block columns at 2,970 m '
                'at size 0.6 over seeds 1-3 (cases/study/size/sigma_h_effect.csv) interpolated in the sample '
                f'porosity{"" if sh_phi else " (NaN: the file is missing)"}; u_biot: a bound of the grains\' own expansion that '
                'alpha = 1 leaves out, dp / (3 K_s) per bar, K_s = 37 GPa; u_pressure: |the rate on the continuous '
                'estimate - on the joined series| (cases/zeerijp3a/pressure_history_continuous.csv; runs in '
                f'cases/study/column/results/), {"measured" if continuous and joined else "NaN: not of these blocks"}; '
                'u_total: the root sum of squares of the parts that are numbers; u_sample: the per-sample scatter '
                'u_seed is made of\n')
        f.write('# mean share of the rate over the blocks: ' +
                ', '.join(f'{k} {100 * v:.1f} %' for v, k in ranked) +
                f'; the largest parts: {ranked[0][1]} and {ranked[1][1]}; u_class is not in u_total (it is in u_size), '
                'nor a part where its value is NaN\n')
        f.write(f'# largest u_total_relative over the blocks: {100 * worst:.2f} % '
                f'({"below" if worst < 0.10 else "NOT below"} 10 %)\n')
        if rows[0]['dem_strain_per_bar_centred'] == rows[0]['dem_strain_per_bar_centred']:
            worst_c = max(r['u_total_centred_relative'] for r in rows)
            effect = [r['window_step_effect'] for r in rows]
            f.write('# dem_strain_per_bar_centred: the strain per bar at the window\'s state from the converged steps '
                    'nearest to its centre pressure -/+ 5 bar (about 8 bar; column.h5), with u_total_centred the same '
                    f'two parts over that drop: largest {100 * worst_c:.2f} % '
                    f'({"below" if worst_c < 0.10 else "NOT below"} 10 %)\n')
            f.write('# window_step_effect: dem_strain_per_bar / dem_strain_per_bar_centred - 1, from '
                    f'{100 * min(effect):+.1f} to {100 * max(effect):+.1f} %: the DSS window is one column step of '
                    'about 1.3 bar; the two agree when a step does not read the size of the step before it '
                    '(the strain steps\' wall ramp; cases/study/point/README.md)\n')
        f.write('# not in u_total besides u_class: what is left of the sequence effect of unequal '
                'steps with the wall ramp (about 2 % on one step when the steps end at unbalanced ratios of 1e-6 or '
                '1e-7; cases/study/point/README.md)\n')
        f.write('# dem_broken_grains: grains the block\'s sample broke over the run; dem_broken_in_window: in the DSS '
                'window; dem_broken_beside_window: in the year before it and from its end to the last step (the '
                'converged steps nearest those dates; NaN without column.h5); reference_broken_*: the same of the '
                'full-size reference\'s sample of the block. A window rate is the secant of one sample across the '
                'window: where a grain breaks inside it, the rate holds that event, and the seed scatter (u_seed) '
                'is what holds such events\' noise\n')
        f.write('# dem_strain_nov2016: cumulative vertical strain at the window\'s end (shortening +); linear_*, '
                'rticm_*: the continuum columns of the same run\n')
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f'{v:.6g}' if isinstance(v, float) else v) for k, v in r.items()})
    print(f'make_log.py: {len(rows)} blocks, largest relative uncertainty {100 * worst:.2f} % -> {path}')


if __name__ == '__main__':
    main()
