#!/usr/bin/env python3
"""The main job's uncertainty budget (cases/zeerijp3a/make_log.py) on the main job's kept run
(cases/study/column/results/main_job): every part has its column; the parts measured for these
blocks (u_solver, u_seed, u_size, u_biot, u_pressure, u_sigma_h) are finite and positive in every
block, u_label wherever the sample it needs lies inside the run's samples (NaN elsewhere), u_class
is NaN (it is in u_size) and the header says so; u_total is the root sum of squares of the finite
parts; a run of other blocks gets NaN for u_size and u_pressure. u_label against its closed form:
on a log whose rate is linear in the porosity, b + a phi, and whose samples lose 0.03 of porosity
consolidating, every block inside the range gets a * 0.03.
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
MEASURED = ['u_solver', 'u_seed', 'u_size', 'u_biot', 'u_pressure', 'u_sigma_h']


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
            if not math.isnan(float(r['u_class'])):
                fail(f'block {r["block"]}: u_class = {r["u_class"]}, expected NaN (it is in u_size)')
            label = float(r['u_label'])
            if not (math.isnan(label) or (math.isfinite(label) and label >= 0.0)):
                fail(f'block {r["block"]}: u_label = {r["u_label"]}, neither NaN nor a number >= 0')
            finite = [float(r[p]) for p in MEASURED + ['u_label'] if not math.isnan(float(r[p]))]
            total = math.sqrt(sum(v * v for v in finite))
            if abs(float(r['u_total']) - total) > 1e-5 * total:
                fail(f'block {r["block"]}: u_total {r["u_total"]} is not the root sum of squares {total:.6g}')
        # u_size against the median over the kept reference seeds.
        results = ROOT / 'cases/study/column/results'
        seeds = [p for p in sorted(results.glob('reference_full*')) if p.name == 'reference_full' or
                 p.name[len('reference_full_s'):].isdigit() and p.name.startswith('reference_full_s')]
        ref = [list(csv.DictReader(l for l in (p / 'compaction_log.csv').read_text().splitlines()
                                   if not l.startswith('#'))) for p in seeds]
        mine = list(csv.DictReader(l for l in (run / 'compaction_log.csv').read_text().splitlines()
                                   if not l.startswith('#')))
        import statistics
        for i, r in enumerate(rows):
            median = statistics.median(float(q[i]['strain_per_bar']) for q in ref)
            expected = abs(float(mine[i]['strain_per_bar']) - median)
            if not abs(float(r['u_size']) - expected) <= 1e-5 * max(expected, 1e-12):
                fail(f'block {r["block"]}: u_size {r["u_size"]}, |rate - median of {len(ref)} reference seeds| {expected:.6g}')
        if sum(not math.isnan(float(r['u_label'])) for r in rows) < 20:
            fail('u_label is a number in fewer than 20 of the 31 blocks')
        text = '\n'.join(header)
        for said in ('u_label: the porosity label', 'u_sigma_h: |the rate', 'u_class: NaN', 'the largest parts:'):
            if said not in text:
                fail(f'the header does not say "{said}"')
        # The closed form of u_label: rate = b + a phi, in-situ porosity = generation - 0.03.
        a, b = 5e-5, 1e-6

        def linear(t):
            lines = t.splitlines()
            head = [l for l in lines if l.startswith('#')]
            body = list(csv.DictReader(l for l in lines if not l.startswith('#')))
            for q in body:
                phi = float(q['porosity'])
                q['sample_porosity'] = repr(phi)
                q['sample_porosity_in_situ'] = repr(phi - 0.03)
                q['strain_per_bar'] = repr(b + a * phi)
            import io
            buf = io.StringIO()
            w = csv.DictWriter(buf, fieldnames=list(body[0].keys()), lineterminator='\n')
            w.writeheader()
            w.writerows(body)
            return '\n'.join(head) + '\n' + buf.getvalue()
        _, lin = make_log(run, tmp, 'linear', linear)
        phis = [float(q['porosity']) for q in lin]
        for q in lin:
            phi, label = float(q['porosity']), float(q['u_label'])
            inside = min(phis) - 0.03 <= phi <= max(phis) - 0.03 and phi + 0.03 <= max(phis)
            if inside and not abs(label - a * 0.03) <= 1e-9 * a * 0.03:
                fail(f'linear log, block {q["block"]} (porosity {phi}): u_label {label:.9g}, closed form {a * 0.03:.9g}')
            if not inside and not math.isnan(label):
                fail(f'linear log, block {q["block"]} (porosity {phi}): u_label {label} outside the samples, not NaN')
        # An event in the window: a block's rate 10x (a grain broken in the window). Left in the
        # rate curve it moves the u_label of the blocks that interpolate next to it; left out (its
        # sample broke a grain in the window), every other block keeps the closed form.
        sys.path.insert(0, str(ROOT / 'cases/zeerijp3a'))
        import make_log as ml
        base = list(csv.DictReader(l for l in linear((run / 'compaction_log.csv').read_text()).splitlines()
                                   if not l.startswith('#')))

        def off_closed_form(labels, event):
            return [i for i, u in enumerate(labels) if i != event and u == u and not abs(u - a * 0.03) <= 1e-9 * a * 0.03]
        seen = 0
        for event in range(len(base)):
            dem = [dict(q) for q in base]
            dem[event]['strain_per_bar'] = repr(10.0 * float(dem[event]['strain_per_bar']))
            if not off_closed_form(ml.label_effects(dem), event):
                continue  # no block interpolates next to this one
            seen += 1
            off = off_closed_form(ml.label_effects(dem, [1 if i == event else 0 for i in range(len(dem))]), event)
            if off:
                fail(f'an event in block {dem[event]["block"]} moves the u_label of block {dem[off[0]]["block"]}')
        if seen == 0:
            fail('no event block moves another block\'s u_label even when left in the curve: the check cannot fail')
        # Other blocks (the porosity of block 1 changed): no measured size or pressure part.
        _, other = make_log(run, tmp, 'other', lambda t: t.replace('\n1,2940,2947,0.2369', '\n1,2940,2947,0.2469', 1))
        if not math.isnan(float(other[0]['u_size'])) or not math.isnan(float(other[0]['u_pressure'])):
            fail('a run of other blocks got a measured u_size or u_pressure')
    print('make_log_budget: every part present and obtained as the header says; u_label meets its closed form')


if __name__ == '__main__':
    main()
