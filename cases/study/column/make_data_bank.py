#!/usr/bin/env python3
"""The DEM data bank of the column study: the digital lab's uniaxial-strain depletions of the
porosity sweep (cases/lab/uniaxial_sweep/, seven porosities, seeds 1-3), one row per depletion
stage, from the runs' summary.json and curves.csv.

    make_data_bank.py [RUNS]      (RUNS: out/lab_runs; reads RUNS/uniaxial_sweep{,_s2,_s3}/phi*/)

Writes cases/study/column/dem_data_bank.csv. The stresses are the measured stage-end stresses
(not the targets); eps_zz is the axial strain from the in-situ state (shortening positive);
porosity is the generation porosity (what labels a sample in the paper and in the column);
porosity_in_situ the sample's after consolidation to 35/22 MPa. A run that broke down keeps its
stages up to the last completed one.
"""
import csv
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent


def in_situ_porosity(curves):
    """The porosity at the last row of the consolidation stage (stage 0) of curves.csv."""
    phi = None
    with open(curves) as f:
        rows = csv.reader(line for line in f if not line.startswith('#'))
        head = next(rows)
        i_stage, i_phi = head.index('stage'), head.index('porosity')
        for r in rows:
            if r[i_stage] == '0':
                phi = float(r[i_phi])
    return phi


def main():
    runs = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else 'out/lab_runs')
    rows = []
    for seed, folder in ((1, 'uniaxial_sweep'), (2, 'uniaxial_sweep_s2'), (3, 'uniaxial_sweep_s3')):
        for summary in sorted((runs / folder).glob('phi*/summary.json')):
            j = json.loads(summary.read_text())
            r = j['results']
            phi_situ = in_situ_porosity(summary.parent / 'curves.csv')
            for k, (s1, s3, e) in enumerate(zip(r['sigma1_MPa'], r['sigma3_MPa'], r['axial_strain_from_in_situ'])):
                rows.append([j['sample'], seed, j['porosity'], phi_situ, k, s1, s3, e, j['status'], j['sscm_version']])
    if not rows:
        sys.exit(f'make_data_bank.py: no uniaxial sweep runs under {runs} (cases/lab/uniaxial_sweep/run_seeds.sh makes them)')
    out = HERE / 'dem_data_bank.csv'
    with open(out, 'w', newline='') as f:
        f.write('# The digital lab\'s uniaxial-strain depletions (cases/lab/uniaxial_sweep/, full-size samples, '
                'incremental shear spring), one row per stage: written by make_data_bank.py from the runs\' '
                'summary.json\n')
        f.write('# sigma_zz_MPa, sigma_xx_MPa: measured stage-end effective stresses; eps_zz: axial strain from '
                'the in-situ state (shortening +); porosity: generation; porosity_in_situ: after consolidation\n')
        w = csv.writer(f)
        w.writerow(['sample', 'seed', 'porosity', 'porosity_in_situ', 'stage', 'sigma_zz_MPa', 'sigma_xx_MPa', 'eps_zz',
                    'run_status', 'sscm_version'])
        for r in rows:
            w.writerow([r[0], r[1], r[2], f'{r[3]:.6f}', r[4], f'{r[5]:.6f}', f'{r[6]:.6f}', f'{r[7]:.9e}', r[8], r[9]])
    print(f'make_data_bank.py: {len(rows)} stages of {len({(r[0], r[1]) for r in rows})} runs -> {out}')


if __name__ == '__main__':
    main()
