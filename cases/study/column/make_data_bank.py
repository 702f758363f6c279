#!/usr/bin/env python3
"""The DEM data bank of the column study: the digital lab's uniaxial-strain depletions of the
porosity sweep (cases/lab/uniaxial_sweep/, seven porosities, seeds 1-3), one row per depletion
stage, from the runs' summary.json and curves.csv.

    make_data_bank.py [RUNS]      (RUNS: out/lab_runs; reads RUNS/uniaxial_sweep{,_s2,_s3}/phi*/)

Writes cases/study/column/dem_data_bank.csv. The stresses are the measured stage-end stresses
(not the targets); eps_zz is the axial strain from the in-situ state relative to the in-situ
length (shortening positive; the column's and the FMU's strain; the lab's, from the generated
length, is eps_zz_lab);
porosity is the generation porosity (what labels a sample in the paper and in the column);
porosity_in_situ the sample's after consolidation to 35/22 MPa. A run that broke down keeps its
stages up to the last completed one.
"""
import csv
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent


def in_situ_state(curves):
    """The porosity and the axial strain (from the generated length) at the last row of the
    consolidation stage (stage 0) of curves.csv."""
    phi = eps = None
    with open(curves) as f:
        rows = csv.reader(line for line in f if not line.startswith('#'))
        head = next(rows)
        i_stage, i_phi, i_eps = head.index('stage'), head.index('porosity'), head.index('eps_z')
        for r in rows:
            if r[i_stage] == '0':
                phi, eps = float(r[i_phi]), float(r[i_eps])
    return phi, eps


def main():
    runs = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else 'out/lab_runs')
    rows = []
    for seed, folder in ((1, 'uniaxial_sweep'), (2, 'uniaxial_sweep_s2'), (3, 'uniaxial_sweep_s3')):
        for summary in sorted((runs / folder).glob('phi*/summary.json')):
            j = json.loads(summary.read_text())
            r = j['results']
            phi_situ, eps_situ = in_situ_state(summary.parent / 'curves.csv')
            for k, (s1, s3, e) in enumerate(zip(r['sigma1_MPa'], r['sigma3_MPa'], r['axial_strain_from_in_situ'])):
                # The lab's strain is from the generated length L0; a block's (and the column's, the
                # FMU's) from the in-situ length L0 (1 - e_is): divide by 1 - e_is.
                rows.append([j['sample'], seed, j['porosity'], phi_situ, k, s1, s3, e / (1.0 - eps_situ), e, eps_situ,
                             j['status'], j['sscm_version']])
    if not rows:
        sys.exit(f'make_data_bank.py: no uniaxial sweep runs under {runs} (cases/lab/uniaxial_sweep/run_seeds.sh makes them)')
    out = HERE / 'dem_data_bank.csv'
    with open(out, 'w', newline='') as f:
        f.write('# The digital lab\'s uniaxial-strain depletions (cases/lab/uniaxial_sweep/, full-size samples, '
                'incremental shear spring), one row per stage: written by make_data_bank.py from the runs\' '
                'summary.json\n')
        f.write('# sigma_zz_MPa, sigma_xx_MPa: measured stage-end effective stresses; eps_zz: axial strain from '
                'the in-situ state relative to the in-situ length (shortening +; a block\'s strain, as the column and '
                'the FMU count it); eps_zz_lab: the same relative to the generated length (the lab\'s '
                'axial_strain_from_in_situ, eps_zz (1 - eps_zz_in_situ)); eps_zz_in_situ: the consolidation\'s axial '
                'strain; porosity: generation; porosity_in_situ: after consolidation\n')
        w = csv.writer(f)
        w.writerow(['sample', 'seed', 'porosity', 'porosity_in_situ', 'stage', 'sigma_zz_MPa', 'sigma_xx_MPa', 'eps_zz',
                    'eps_zz_lab', 'eps_zz_in_situ', 'run_status', 'sscm_version'])
        for r in rows:
            w.writerow([r[0], r[1], r[2], f'{r[3]:.6f}', r[4], f'{r[5]:.6f}', f'{r[6]:.6f}', f'{r[7]:.9e}', f'{r[8]:.9e}',
                        f'{r[9]:.6e}', r[10], r[11]])
    print(f'make_data_bank.py: {len(rows)} stages of {len({(r[0], r[1]) for r in rows})} runs -> {out}')
    lab_path_rates(rows)


def lab_path_rates(rows):
    """cases/zeerijp3a/lab_path_rates.csv (drawn by its plot.py beside the column's rates): per porosity,
    the secant strain per bar of the lab path 35 -> 67 MPa (measured stresses, strain from the in-situ
    length), the mean over the seeds that reached 67 MPa and their relative standard deviation."""
    import statistics
    runs = {}
    for r in rows:
        runs.setdefault((r[2], r[1]), []).append(r)
    by_phi = {}
    for (phi, seed), st in sorted(runs.items()):
        if st[-1][5] < 66.5:
            continue  # broke down before the path's end
        by_phi.setdefault(phi, []).append((st[-1][7] - st[0][7]) / ((st[-1][5] - st[0][5]) * 10.0))
    out = HERE.parent.parent / 'zeerijp3a' / 'lab_path_rates.csv'
    with open(out, 'w') as f:
        f.write('# Strain per bar of the digital samples on the lab path (sigma1\' 35 -> 67 MPa at zero lateral strain, '
                'sigma3\' 22 MPa in situ): the secant over the measured stresses, strain from the in-situ length, mean '
                'over the seeds (1-3) that reached 67 MPa and its relative standard deviation (0 for one seed)\n')
        f.write('# written by cases/study/column/make_data_bank.py from the lab\'s sweep runs (incremental shear '
                'spring); a porosity none of whose seeds reached 67 MPa is left out\n')
        f.write('porosity,strain_per_bar,scatter_fraction,seeds\n')
        for phi, rates in sorted(by_phi.items()):
            m = statistics.fmean(rates)
            sd = statistics.stdev(rates) / m if len(rates) > 1 else 0.0
            f.write(f'{phi:.3f},{m:.4e},{sd:.4f},{len(rates)}\n')
    print(f'make_data_bank.py: lab-path rates of {len(by_phi)} porosities -> {out}')


if __name__ == '__main__':
    main()
