#!/usr/bin/env python3
"""The main job's uncertainty budget (cases/zeerijp3a/make_log.py) on the main job's kept run
(cases/study/column/results/main_job): every part has its column; the parts measured for these
blocks (u_solver, u_seed, u_size, u_biot, u_pressure) are finite and positive in every block, the
ones not quantified (u_class, u_label, u_sigma_h) are NaN and the header says why; u_total is their
root sum of squares; a run of other blocks gets NaN for u_size and u_pressure, and says so.
Exit 1 naming the first failure."""
import csv
import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PARTS = ['u_solver', 'u_seed', 'u_class', 'u_size', 'u_label', 'u_sigma_h', 'u_biot', 'u_pressure']
MEASURED = ['u_solver', 'u_seed', 'u_size', 'u_biot', 'u_pressure']


def fail(message):
    print('make_log_budget: ' + message)
    sys.exit(1)


def make_log(run_dir, tmp, name, edit=None):
    out = Path(tmp) / name
    (out / 'dem').mkdir(parents=True)
    text = (run_dir / 'compaction_log.csv').read_text()
    (out / 'dem' / 'compaction_log.csv').write_text(edit(text) if edit else text)
    subprocess.run([sys.executable, str(ROOT / 'cases/zeerijp3a/make_log.py'), str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    lines = (out / 'zeerijp3a_log.csv').read_text().splitlines()
    header = [l for l in lines if l.startswith('#')]
    rows = list(csv.DictReader(l for l in lines if not l.startswith('#')))
    return header, rows


def main():
    run = ROOT / 'cases/study/column/results/main_job'
    with tempfile.TemporaryDirectory() as tmp:
        header, rows = make_log(run, tmp, 'main')
        if len(rows) != 31:
            fail(f'{len(rows)} blocks, 31 expected')
        for part in PARTS + ['u_total']:
            if part not in rows[0]:
                fail(f'no column {part}')
        for r in rows:
            for part in MEASURED:
                v = float(r[part])
                if not (math.isfinite(v) and v > 0.0):
                    fail(f'block {r["block"]}: {part} = {r[part]}, not a positive number')
            for part in ('u_class', 'u_label', 'u_sigma_h'):
                if not math.isnan(float(r[part])):
                    fail(f'block {r["block"]}: {part} = {r[part]}, expected NaN (not quantified)')
            total = math.sqrt(sum(float(r[p]) ** 2 for p in MEASURED))
            if abs(float(r['u_total']) - total) > 1e-5 * total:
                fail(f'block {r["block"]}: u_total {r["u_total"]} is not the root sum of squares {total:.6g}')
        text = '\n'.join(header)
        for said in ('u_label: NaN, not quantified', 'u_sigma_h: NaN, not quantified', 'u_class: NaN',
                     'the largest parts:'):
            if said not in text:
                fail(f'the header does not say "{said}"')
        # Other blocks (the porosity of block 1 changed): no measured size or pressure part.
        _, other = make_log(run, tmp, 'other', lambda t: t.replace('\n1,2940,2947,0.2369', '\n1,2940,2947,0.2469', 1))
        if not math.isnan(float(other[0]['u_size'])) or not math.isnan(float(other[0]['u_pressure'])):
            fail('a run of other blocks got a measured u_size or u_pressure')
    print('make_log_budget: every part present; measured ones finite, the others NaN and said so')


if __name__ == '__main__':
    main()
