#!/usr/bin/python3
"""B1 side by side: LIGGGHTS 3.8 (serial) vs sscm-bench (serial and --threads T).

Builds the inputs, then alternates, for --repeats R rounds: a LIGGGHTS serial run, an sscm serial run and an
sscm T-thread run (default T = 2), so that machine noise hits all three alike. Prints a table of
  - final mean wall stress (MPa) of both codes and their relative difference,
  - particle-particle contacts of both and their relative difference,
  - the max over the 1000-step outputs of the relative difference of the mean wall stress,
  - median particle-steps/s of LIGGGHTS serial, sscm serial, sscm T threads and the ratios
    sscm_serial / liggghts_serial and sscm_Tthreads / sscm_serial,
and writes every figure to OUT/compare.json.

sscm-bench interface: `sscm-bench b1 --packing PACKING --steps N --out DIR [--threads T]` writing
DIR/summary.json (particles, steps, loop_seconds, particle_steps_per_second, mean_wall_stress_MPa, contacts,
threads) and DIR/b1_series.csv (step,time_s,mean_wall_stress_MPa,pp_contacts every 1000 steps).

Python 3 + numpy only. Paths: repository root = ../../.. from this file; the packing is packing_5k.txt
beside this file unless --packing names another.
"""
import argparse
import csv
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import time

try:
    import numpy as np
except ImportError:  # e.g. a pyenv python without numpy: retry with the system interpreter
    if os.path.exists('/usr/bin/python3') and os.path.realpath(sys.executable) != os.path.realpath('/usr/bin/python3') \
            and not os.environ.get('SSCM_COMPARE_REEXEC'):
        os.environ['SSCM_COMPARE_REEXEC'] = '1'
        os.execv('/usr/bin/python3', ['/usr/bin/python3'] + sys.argv)
    sys.exit('compare.py needs numpy (apt-get install python3-numpy)')

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, '..', '..', '..'))
sys.dont_write_bytecode = True  # keep the case folder free of __pycache__
sys.path.insert(0, HERE)
from make_inputs import PACKING, make_inputs  # noqa: E402

STRESS_KEYS = ('sxlo', 'sxhi', 'sylo', 'syhi', 'szlo', 'szhi')


class RunError(RuntimeError):
    pass


# ----------------------------------------------------------------------------------------------- LIGGGHTS
def parse_liggghts_log(text):
    """Thermo rows of the main run, its loop time / atoms / steps and the B1_CONTACTS line."""
    m = re.search(r'Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms', text)
    if not m:
        raise RunError('LIGGGHTS log has no "Loop time" line (run failed?)')
    main = text[:m.start()]
    rows, hdr = [], None
    for line in main.splitlines():
        tok = line.split()
        if tok and tok[0] == 'Step':
            hdr = tok
            continue
        if hdr and len(tok) == len(hdr) and tok[0].isdigit():
            try:
                rows.append({k: float(v) for k, v in zip(hdr, tok)})
            except ValueError:
                pass
    if not rows:
        raise RunError('no thermo rows found in the LIGGGHTS log')
    c = re.search(r'B1_CONTACTS pp=([0-9.]+)', text)
    series = []
    for r in rows:
        series.append({
            'step': int(r['Step']),
            'time_s': r['t'],
            **{k + '_MPa': r[k] * 1e-6 for k in STRESS_KEYS},
            'mean_wall_stress_MPa': r['smean'] * 1e-6,
            'pp_contacts': int(round(r['npp'])),
        })
    loop = float(m.group(1))
    nproc, steps, atoms = int(m.group(2)), int(m.group(3)), int(m.group(4))
    return {
        'loop_seconds': loop, 'procs': nproc, 'steps': steps, 'particles': atoms,
        'particle_steps_per_second': atoms * steps / loop if loop > 0 else float('nan'),
        'contacts': int(float(c.group(1))) if c else series[-1]['pp_contacts'],
        'mean_wall_stress_MPa': series[-1]['mean_wall_stress_MPa'],
        'series': series,
    }


def run_liggghts(exe, inp, data, mdir, steps, rundir, timeout):
    os.makedirs(rundir, exist_ok=True)
    cmd = [exe, '-in', inp, '-var', 'data', data, '-var', 'mdir', mdir,
           '-var', 'out', os.path.join(rundir, 'b1'), '-var', 'nsteps', str(steps),
           '-log', os.path.join(rundir, 'log.liggghts')]
    env = dict(os.environ, OMP_NUM_THREADS='1')
    t0 = time.time()
    with open(os.path.join(rundir, 'stdout.txt'), 'w') as out:
        p = subprocess.run(cmd, cwd=rundir, stdout=out, stderr=subprocess.STDOUT, env=env, timeout=timeout)
    wall = time.time() - t0
    text = open(os.path.join(rundir, 'stdout.txt')).read()
    if p.returncode != 0:
        raise RunError('LIGGGHTS exited with %d; see %s/stdout.txt\n%s' % (p.returncode, rundir, text[-2000:]))
    res = parse_liggghts_log(text)
    if res['steps'] != steps:
        raise RunError('LIGGGHTS ran %d steps, expected %d' % (res['steps'], steps))
    res.update({'code': 'liggghts', 'threads': 1, 'wall_seconds': wall, 'dir': rundir, 'command': cmd})
    return res


def read_reference_csv(path):
    """cases/bench/b1/liggghts_reference.csv (stored 20000-step serial run)."""
    series, contacts, loop = [], None, None
    with open(path) as f:
        lines = f.readlines()
    for line in lines:
        if line.startswith('#'):
            m = re.search(r'pp=(\d+)', line)
            if m:
                contacts = int(m.group(1))
            m = re.search(r'loop time: ([0-9.]+) s', line)
            if m:
                loop = float(m.group(1))
    for r in csv.DictReader(l for l in lines if not l.startswith('#')):
        series.append({'step': int(r['step']), 'time_s': float(r['time_s']),
                       **{k + '_MPa': float(r[k + '_MPa']) for k in STRESS_KEYS},
                       'mean_wall_stress_MPa': float(r['smean_MPa']), 'pp_contacts': int(r['pp_contacts'])})
    return {'code': 'liggghts', 'source': path, 'series': series, 'steps': series[-1]['step'],
            'contacts': contacts if contacts is not None else series[-1]['pp_contacts'],
            'mean_wall_stress_MPa': series[-1]['mean_wall_stress_MPa'], 'loop_seconds': loop}


# ----------------------------------------------------------------------------------------------- sscm
def check_sscm(exe):
    path = exe if os.path.isabs(exe) else os.path.join(REPO, exe)
    if not os.path.exists(path):
        path2 = shutil.which(exe)
        if path2:
            return path2
        raise RunError('sscm-bench not found at %s\n  build it first (cmake -S %s -B %s/build && cmake --build %s/build '
                       '--target sscm-bench), pass --sscm PATH, or use --liggghts-only' % (path, REPO, REPO, REPO))
    if not os.access(path, os.X_OK):
        raise RunError('%s is not executable' % path)
    return path


def read_sscm_series(path):
    series = []
    with open(path) as f:
        for r in csv.DictReader(l for l in f if not l.startswith('#')):
            series.append({'step': int(float(r['step'])), 'time_s': float(r['time_s']),
                           'mean_wall_stress_MPa': float(r['mean_wall_stress_MPa']),
                           'pp_contacts': int(float(r['pp_contacts']))})
    return series


def run_sscm(exe, packing, steps, threads, rundir, timeout):
    if os.path.isdir(rundir):
        shutil.rmtree(rundir)
    os.makedirs(rundir)
    cmd = [exe, 'b1', '--packing', packing, '--steps', str(steps), '--out', rundir]
    if threads is not None:
        cmd += ['--threads', str(threads)]
    env = dict(os.environ)
    if threads is not None:
        env['OMP_NUM_THREADS'] = str(threads)
    t0 = time.time()
    with open(os.path.join(rundir, 'stdout.txt'), 'w') as out:
        p = subprocess.run(cmd, cwd=rundir, stdout=out, stderr=subprocess.STDOUT, env=env, timeout=timeout)
    wall = time.time() - t0
    if p.returncode != 0:
        tail = open(os.path.join(rundir, 'stdout.txt')).read()[-2000:]
        raise RunError('sscm-bench exited with %d; see %s/stdout.txt\n%s' % (p.returncode, rundir, tail))
    sj = os.path.join(rundir, 'summary.json')
    if not os.path.exists(sj):
        raise RunError('sscm-bench wrote no %s' % sj)
    with open(sj) as f:
        summ = json.load(f)
    missing = [k for k in ('particles', 'steps', 'loop_seconds', 'particle_steps_per_second',
                           'mean_wall_stress_MPa', 'contacts', 'threads') if k not in summ]
    if missing:
        raise RunError('%s lacks keys %s' % (sj, missing))
    if int(summ['steps']) != steps:
        raise RunError('sscm-bench ran %s steps, expected %d' % (summ['steps'], steps))
    ser = os.path.join(rundir, 'b1_series.csv')
    res = dict(summ)
    res.update({'code': 'sscm', 'wall_seconds': wall, 'dir': rundir, 'command': cmd,
                'series': read_sscm_series(ser) if os.path.exists(ser) else []})
    if not res['series']:
        print('warning: %s missing or empty; only final values compared' % ser, file=sys.stderr)
    return res


# ----------------------------------------------------------------------------------------------- comparison
def rel(a, b):
    """relative difference of a against the reference b"""
    return (a - b) / abs(b) if b != 0 else float('nan')


def compare_physics(ref, other):
    out = {
        'final_mean_wall_stress_MPa': {'liggghts': ref['mean_wall_stress_MPa'], 'sscm': other['mean_wall_stress_MPa'],
                                       'rel_diff': rel(other['mean_wall_stress_MPa'], ref['mean_wall_stress_MPa'])},
        'pp_contacts': {'liggghts': ref['contacts'], 'sscm': other['contacts'],
                        'rel_diff': rel(float(other['contacts']), float(ref['contacts']))},
    }
    rs = {r['step']: r for r in ref['series']}
    per_step = []
    for r in other.get('series', []):
        q = rs.get(r['step'])
        if q is None or q['mean_wall_stress_MPa'] == 0.0:  # LIGGGHTS prints 0 at step 0 (no wall sum in setup)
            continue
        per_step.append({'step': r['step'], 'liggghts_MPa': q['mean_wall_stress_MPa'],
                         'sscm_MPa': r['mean_wall_stress_MPa'],
                         'rel_diff': rel(r['mean_wall_stress_MPa'], q['mean_wall_stress_MPa']),
                         'liggghts_pp': q['pp_contacts'], 'sscm_pp': r['pp_contacts']})
    out['per_step'] = per_step
    if per_step:
        worst = max(per_step, key=lambda d: abs(d['rel_diff']))
        out['max_abs_rel_diff_mean_stress'] = abs(worst['rel_diff'])
        out['max_abs_rel_diff_step'] = worst['step']
        out['n_steps_compared'] = len(per_step)
    else:
        out['max_abs_rel_diff_mean_stress'] = None
    return out


def median(xs):
    xs = [x for x in xs if x is not None and x == x]
    return float(np.median(xs)) if xs else None


def fmt(x, spec):
    return '-' if x is None or x != x else format(x, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--steps', type=int, default=20000)
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--threads', type=int, default=2, help='thread count of the parallel sscm run (default 2)')
    ap.add_argument('--sscm', default='build/bin/sscm-bench', help='sscm-bench (relative to the repo root)')
    ap.add_argument('--liggghts', default='liggghts')
    ap.add_argument('--packing', default=None, help='default: packing_5k.txt beside this script')
    ap.add_argument('--out', default=None, help='output folder (default /tmp/sscm-b1-compare)')
    ap.add_argument('--skip-liggghts-timing', action='store_true',
                    help='do not time LIGGGHTS: use the stored liggghts_reference.csv for its physics when --steps '
                         'matches it, else run LIGGGHTS once')
    ap.add_argument('--liggghts-only', action='store_true', help='run only the LIGGGHTS half (no sscm needed)')
    ap.add_argument('--reference', default=os.path.join(HERE, 'liggghts_reference.csv'))
    ap.add_argument('--timeout', type=float, default=3600.0, help='per-run timeout in seconds')
    a = ap.parse_args()

    out = os.path.abspath(a.out or '/tmp/sscm-b1-compare')
    os.makedirs(out, exist_ok=True)
    packing = os.path.abspath(a.packing or PACKING)
    if not os.path.exists(packing):
        sys.exit('packing %s not found (--packing names another)' % packing)

    try:
        sscm = None if a.liggghts_only else check_sscm(a.sscm)
        lig_exe = shutil.which(a.liggghts) or (a.liggghts if os.path.exists(a.liggghts) else None)
        use_ref = a.skip_liggghts_timing and os.path.exists(a.reference)
        if use_ref:
            ref_csv = read_reference_csv(a.reference)
            use_ref = ref_csv['steps'] == a.steps
        if not use_ref and not lig_exe:
            raise RunError('LIGGGHTS executable %r not found (apt-get install liggghts)' % a.liggghts)

        inputs = os.path.join(out, 'inputs')
        data, mdir = make_inputs(inputs, packing)
        inp = os.path.join(HERE, 'in.b1.lig')

        runs = {'liggghts_serial': [], 'sscm_serial': [], 'sscm_threads': []}
        lig_ref = ref_csv if use_ref else None
        n_lig = 0 if use_ref else (1 if a.skip_liggghts_timing else a.repeats)
        for rep in range(a.repeats):
            jobs = []
            if rep < n_lig:
                jobs.append('liggghts_serial')
            if sscm:
                jobs += ['sscm_serial', 'sscm_threads']
            if rep % 2 == 1:  # alternate the order between rounds
                jobs.reverse()
            for job in jobs:
                d = os.path.join(out, 'runs', '%s_%d' % (job, rep))
                if job == 'liggghts_serial':
                    r = run_liggghts(lig_exe, inp, data, mdir, a.steps, d, a.timeout)
                    lig_ref = lig_ref or r
                elif job == 'sscm_serial':
                    r = run_sscm(sscm, packing, a.steps, 1, d, a.timeout)
                else:
                    r = run_sscm(sscm, packing, a.steps, a.threads, d, a.timeout)
                runs[job].append(r)
                print('[%d/%d] %-16s loop %8.3f s  %10.4g particle-steps/s  mean stress %.9g MPa  pp %s'
                      % (rep + 1, a.repeats, job, r.get('loop_seconds') or float('nan'),
                         r.get('particle_steps_per_second') or float('nan'), r['mean_wall_stress_MPa'],
                         r['contacts']), flush=True)
            if not jobs:
                break
    except (RunError, subprocess.TimeoutExpired) as e:
        sys.exit('compare.py: error: %s' % e)

    # LIGGGHTS repeat consistency (it is deterministic in serial)
    lig_spread = None
    if len(runs['liggghts_serial']) > 1:
        vals = [r['mean_wall_stress_MPa'] for r in runs['liggghts_serial']]
        lig_spread = (max(vals) - min(vals)) / abs(vals[0]) if vals[0] else None

    phys = {}
    if runs['sscm_serial']:
        phys['sscm_serial_vs_liggghts'] = compare_physics(lig_ref, runs['sscm_serial'][0])
    if runs['sscm_threads']:
        phys['sscm_threads_vs_liggghts'] = compare_physics(lig_ref, runs['sscm_threads'][0])
        if runs['sscm_serial']:
            s0, t0 = runs['sscm_serial'][0], runs['sscm_threads'][0]
            phys['sscm_threads_vs_serial_rel_diff_mean_stress'] = rel(t0['mean_wall_stress_MPa'],
                                                                      s0['mean_wall_stress_MPa'])

    perf = {
        'liggghts_serial': median([r['particle_steps_per_second'] for r in runs['liggghts_serial']]),
        'sscm_serial': median([r['particle_steps_per_second'] for r in runs['sscm_serial']]),
        'sscm_threads': median([r['particle_steps_per_second'] for r in runs['sscm_threads']]),
    }
    perf['ratio_sscm_serial_over_liggghts_serial'] = (perf['sscm_serial'] / perf['liggghts_serial']
                                                      if perf['sscm_serial'] and perf['liggghts_serial'] else None)
    perf['ratio_sscm_threads_over_sscm_serial'] = (perf['sscm_threads'] / perf['sscm_serial']
                                                   if perf['sscm_threads'] and perf['sscm_serial'] else None)

    # ---------------------------------------------------------------------------------------- table
    T = a.threads
    print()
    print('B1, %d steps, %d repeat(s); LIGGGHTS physics from %s' % (
        a.steps, a.repeats, lig_ref.get('source', 'run') if lig_ref else '-'))
    print('%-44s %16s %16s %12s' % ('', 'LIGGGHTS', 'sscm (serial)', 'rel. diff'))
    ps = phys.get('sscm_serial_vs_liggghts')
    print('%-44s %16s %16s %12s' % ('final mean wall stress (MPa)', fmt(lig_ref['mean_wall_stress_MPa'], '.9g'),
                                    fmt(ps and ps['final_mean_wall_stress_MPa']['sscm'], '.9g'),
                                    fmt(ps and ps['final_mean_wall_stress_MPa']['rel_diff'], '+.3e')))
    print('%-44s %16s %16s %12s' % ('particle-particle contacts', lig_ref['contacts'],
                                    ps['pp_contacts']['sscm'] if ps else '-',
                                    fmt(ps and ps['pp_contacts']['rel_diff'], '+.3e')))
    print('%-44s %16s %16s %12s' % ('max |rel diff| mean stress, per 1000 steps', '', '',
                                    fmt(ps and ps['max_abs_rel_diff_mean_stress'], '.3e')))
    pt = phys.get('sscm_threads_vs_liggghts')
    if pt:
        print('%-44s %16s %16s %12s' % ('(%d threads) final mean stress / max per-step' % T, '',
                                        fmt(pt['final_mean_wall_stress_MPa']['sscm'], '.9g'),
                                        fmt(pt['max_abs_rel_diff_mean_stress'], '.3e')))
    print()
    print('%-44s %16s' % ('median particle-steps/s', ''))
    print('%-44s %16s' % ('  LIGGGHTS serial', fmt(perf['liggghts_serial'], '.4g')))
    print('%-44s %16s' % ('  sscm serial', fmt(perf['sscm_serial'], '.4g')))
    print('%-44s %16s' % ('  sscm %d threads' % T, fmt(perf['sscm_threads'], '.4g')))
    print('%-44s %16s' % ('  sscm serial / LIGGGHTS serial', fmt(perf['ratio_sscm_serial_over_liggghts_serial'], '.3f')))
    print('%-44s %16s' % ('  sscm %d threads / sscm serial' % T, fmt(perf['ratio_sscm_threads_over_sscm_serial'], '.3f')))

    def strip(r):
        d = {k: v for k, v in r.items() if k != 'series'}
        d['final_series_row'] = r['series'][-1] if r.get('series') else None
        return d

    result = {
        'benchmark': 'B1', 'steps': a.steps, 'repeats': a.repeats, 'threads': T,
        'host': {'node': platform.node(), 'cpus': os.cpu_count(), 'python': sys.version.split()[0]},
        'packing': packing, 'liggghts_input': inp, 'sscm_bench': sscm,
        'liggghts_reference': {k: v for k, v in lig_ref.items() if k != 'series'} if lig_ref else None,
        'liggghts_reference_series': lig_ref['series'] if lig_ref else None,
        'liggghts_repeat_rel_spread_mean_stress': lig_spread,
        'physics': phys, 'performance': perf,
        'runs': {k: [strip(r) for r in v] for k, v in runs.items()},
    }
    with open(os.path.join(out, 'compare.json'), 'w') as f:
        json.dump(result, f, indent=1, default=str)
    print('\nwrote %s' % os.path.join(out, 'compare.json'))


if __name__ == '__main__':
    main()
