#!/usr/bin/env python3
"""Surrogates fitted per porosity to the DEM data bank (dem_data_bank.csv, make_data_bank.py).

    fit_surrogates.py        (numpy and matplotlib only; about a minute)

Per porosity of the lab sweep, over the stress range of the Zeerijp column (from the in-situ
state to the largest sigma_v' the NAM history reaches at the reference depth, 61.3 MPa), with
every seed's stages pooled:
  - fit_linear_secant.csv: C_m of the linear law, the least-squares secant eps = C_m (sigma - sigma_0)
    over that range (what total compaction needs); its header carries the field average, the mean
    of C_m over the 31 blocks of the column's porosity log (interpolated as the column does);
  - fit_linear_window.csv: C_m as the DEM's tangent at the DSS window's stress, the least-squares
    slope (with intercept) over 56-63 MPa (what the window's strain per bar needs);
  - fit_rticm_nam_shape.csv: RTiCM with NAM's (2021) factors and C_m alone fitted (the strain is
    proportional to C_m at fixed factors, so this is one projection);
  - fit_rticm.csv: RTiCM (coupling/surrogates/rticm) with C_m = the secant, fitted cmd_factor,
    cmref_factor and b: the RTiCM strain along the column's own loading history (sigma_v' from the
    NAM pressures in time, as the column loads it; sigmadot_ref 3.16e-5 MPa/yr, the column's
    default) against the DEM strain at the DEM's stresses, least squares, by a grid over the three
    parameters and a finer grid around its best point. The RTiCM here is integrated by implicit
    Euler in steps of 0.05 yr (the column uses CVODE); the column runs are the judge.
A porosity none of whose runs reaches the range's end is left out (printed). Writes the three
tables, fit_surrogates.png (fits and residuals) and prints the fit table (README).
"""
import csv
import datetime
import pathlib

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ZEERIJP = HERE.parent.parent / 'zeerijp3a'
SIGMA_REF = 35.0           # MPa, in-situ sigma_v' at the reference depth (column.toml)
WINDOW = (56.0, 63.0)      # MPa, stresses around the DSS window (2016: about 59.5 MPa)
RATE_REF = 3.16e-5         # MPa/yr, RTiCM sigmadot_ref (the column's default, NAM 2021)
DT_YR = 0.05


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def stress_history():
    """sigma_v'(t) at the reference depth from the NAM pressures: 35 MPa + (p0 - p)/10 (bar -> MPa)."""
    t, p = [], []
    for r in read_rows(ZEERIJP / 'pressure_history.csv'):
        d = datetime.date.fromisoformat(r['date'])
        t.append(d.year + (d.timetuple().tm_yday - 1) / 365.25)
        p.append(float(r['pressure_bar']))
    t, p = np.array(t), np.array(p)
    grid = np.arange(t[0], t[-1] + 1e-9, DT_YR)
    return grid, SIGMA_REF + (p[0] - np.interp(grid, t, p)) / 10.0


def rticm_strain(sig, c_md, c_mref, b):
    """Strain (shortening +) along sig[t] for arrays of parameters, implicit Euler on eps_i.

    deps_i/dt = q (c_m - c_md) (c_m / c_mref)^(-1/b), c_m = (c_md (sigma - s_r) + eps_i + c_mref s_r) / sigma.
    The right side falls with eps_i, so the step's root lies between eps_i(n) and eps_i(n) + dt f(eps_i(n))
    when f > 0 (and between that and eps_i(n) when f < 0): bisection, vectorised over the parameters.
    """
    s_r = sig[0]
    ei = np.zeros_like(c_md)
    out = np.empty((len(sig), len(c_md)))
    out[0] = 0.0

    def rate(x, s):
        cm = (c_md * (s - s_r) + x + c_mref * s_r) / s
        d = cm - c_md
        with np.errstate(over='ignore', invalid='ignore', divide='ignore'):
            log_pow = np.clip(-np.log(np.maximum(cm, 1e-300) / c_mref) / b, -700, 700)
            return RATE_REF * np.sign(d) * np.exp(np.log(np.maximum(np.abs(d), 1e-300)) + log_pow)

    for n in range(1, len(sig)):
        s = sig[n]
        f0 = rate(ei, s)
        lo, hi = ei, ei + DT_YR * f0
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            g = mid - ei - DT_YR * rate(mid, s)
            up = g > 0
            hi = np.where(up, mid, hi)
            lo = np.where(up, lo, mid)
        ei = 0.5 * (lo + hi)
        out[n] = c_md * (s - s_r) + ei
    return out


def strain_at(sig_path, eps_path, targets):
    """eps where the loading first reaches each target stress (the path's running maximum)."""
    env = np.maximum.accumulate(sig_path)
    idx = np.searchsorted(env, targets)
    idx = np.clip(idx, 1, len(env) - 1)
    s0, s1 = env[idx - 1], env[idx]
    w = np.where(s1 > s0, (targets - s0) / np.where(s1 > s0, s1 - s0, 1.0), 1.0)
    return eps_path[idx - 1] * (1 - w[:, None]) + eps_path[idx] * w[:, None]


def main():
    bank = read_rows(HERE / 'dem_data_bank.csv')
    t_grid, sig_path = stress_history()
    sig_max = float(sig_path.max())
    by_phi = {}
    for r in bank:
        by_phi.setdefault(float(r['porosity']), {}).setdefault(int(r['seed']), []).append(r)
    rows = []
    curves = {}
    for phi in sorted(by_phi):
        ds, es, ws, we, reached = [], [], [], [], 0
        for seed, stages in sorted(by_phi[phi].items()):
            s = np.array([float(x['sigma_zz_MPa']) for x in stages])
            e = np.array([float(x['eps_zz']) for x in stages])
            if s.max() < sig_max - 0.5:
                continue  # broke down before the column's range ends
            reached += 1
            keep = s <= sig_max + 0.5
            ds.append(s[keep] - s[0])
            es.append(e[keep])
            win = (s >= WINDOW[0]) & (s <= WINDOW[1])
            ws.append(s[win])
            we.append(e[win])
        if not reached:
            print(f'porosity {phi:.3f}: no run reaches {sig_max:.1f} MPa (each broke down before): left out')
            continue
        d, e = np.concatenate(ds), np.concatenate(es)
        c_sec = float(np.sum(d * e) / np.sum(d * d))
        res_sec = e - c_sec * d
        c_win = float(np.polyfit(np.concatenate(ws), np.concatenate(we), 1)[0])
        curves[phi] = (d, e, ds, es)
        rows.append(dict(porosity=phi, seeds=reached, C_sec=c_sec, rms_sec=float(np.sqrt(np.mean(res_sec ** 2))),
                         C_win=c_win))

    # RTiCM: coarse grid, then a fine grid around the best point.
    for row in rows:
        d, e, _, _ = curves[row['porosity']]
        target_sig = SIGMA_REF + d
        C = row['C_sec']

        def search(fd, ratio, bb):
            FD, R, B = np.meshgrid(fd, ratio, bb, indexing='ij')
            FD, R, B = FD.ravel(), R.ravel(), B.ravel()
            ok = FD * R < 10.0
            FD, R, B = FD[ok], R[ok], B[ok]
            path = rticm_strain(sig_path, FD * C, FD * R * C, B)
            model = strain_at(sig_path, path, target_sig)
            sse = np.sum((model - e[:, None]) ** 2, axis=0)
            k = int(np.argmin(sse))
            return FD[k], R[k], B[k], float(np.sqrt(sse[k] / len(e)))

        fd, r, b, rms = search(np.linspace(0.05, 1.5, 24), np.geomspace(1.02, 6.0, 24), np.geomspace(1e-3, 0.3, 18))
        fd, r, b, rms = search(np.linspace(fd * 0.85, fd * 1.15, 11), np.geomspace(max(1.001, r / 1.15), r * 1.15, 11),
                               np.geomspace(max(1e-3, b / 1.5), min(0.5, b * 1.5), 11))
        row.update(cmd=float(fd), cmref=float(fd * r), b=float(b), rms_rticm=rms)
        # NAM's shape (c_md = 0.4 C_m, c_mref = 0.8 C_m, b = 0.021) with C_m alone fitted: the RTiCM
        # strain is proportional to C_m at fixed factors (c_m / c_mref and the rate scale with it),
        # so the least-squares C_m is one projection.
        nam = strain_at(sig_path, rticm_strain(sig_path, np.array([0.4 * C]), np.array([0.8 * C]), np.array([0.021])),
                        target_sig)[:, 0]
        scale = float(np.sum(nam * e) / np.sum(nam * nam))
        row.update(C_nam=C * scale, rms_nam=float(np.sqrt(np.mean((e - scale * nam) ** 2))))
        path = rticm_strain(sig_path, np.array([fd * C]), np.array([fd * r * C]), np.array([b]))
        row['rticm_model'] = strain_at(sig_path, path, target_sig)[:, 0]

    # Field average of the secant C_m over the column's blocks.
    log = read_rows(ZEERIJP / 'porosity_log_reconstructed.csv')
    phis = np.array([row['porosity'] for row in rows])
    block_phi = np.array([float(r['porosity']) for r in log])
    field_avg = float(np.mean(np.interp(block_phi, phis, [row['C_sec'] for row in rows])))

    head = ('# fitted by fit_surrogates.py to dem_data_bank.csv (the digital lab\'s uniaxial sweep, seeds pooled) over '
            f'sigma_v\' {SIGMA_REF:.0f}-{sig_max:.1f} MPa')
    with open(HERE / 'fit_linear_secant.csv', 'w') as f:
        f.write(head + ': C_m the least-squares secant\n')
        f.write(f'# field_average_C_m_per_MPa = {field_avg:.6e}\n')
        f.write('porosity,C_m_per_MPa\n')
        for row in rows:
            f.write(f"{row['porosity']:.4f},{row['C_sec']:.6e}\n")
    with open(HERE / 'fit_linear_window.csv', 'w') as f:
        f.write(head.split(' over ')[0] + f': C_m the DEM tangent over {WINDOW[0]:.0f}-{WINDOW[1]:.0f} MPa (the DSS window)\n')
        f.write('porosity,C_m_per_MPa\n')
        for row in rows:
            f.write(f"{row['porosity']:.4f},{row['C_win']:.6e}\n")
    with open(HERE / 'fit_rticm.csv', 'w') as f:
        f.write(head + ': C_m the secant; cmd_factor, cmref_factor, b least squares along the NAM history\n')
        f.write('porosity,C_m_per_MPa,cmd_factor,cmref_factor,b\n')
        for row in rows:
            f.write(f"{row['porosity']:.4f},{row['C_sec']:.6e},{row['cmd']:.5f},{row['cmref']:.5f},{row['b']:.5f}\n")

    with open(HERE / 'fit_rticm_nam_shape.csv', 'w') as f:
        f.write(head + ': NAM 2021 factors (0.4, 0.8, b 0.021), C_m least squares along the NAM history\n')
        f.write('porosity,C_m_per_MPa\n')
        for row in rows:
            f.write(f"{row['porosity']:.4f},{row['C_nam']:.6e}\n")

    print(f'| porosity | seeds | C_m secant (/MPa) | rms residual | C_m window tangent (/MPa) | RTiCM cmd, cmref, b | '
          f'rms residual | RTiCM NAM shape: C_m (/MPa) | rms residual |')
    print('|---|---|---|---|---|---|---|---|---|')
    for row in rows:
        print(f"| {row['porosity']:.3f} | {row['seeds']} | {row['C_sec']:.3e} | {row['rms_sec']:.1e} | {row['C_win']:.3e} | "
              f"{row['cmd']:.3f}, {row['cmref']:.3f}, {row['b']:.4f} | {row['rms_rticm']:.1e} | {row['C_nam']:.3e} | "
              f"{row['rms_nam']:.1e} |")
    print(f'field average C_m (secant, mean over the 31 blocks) = {field_avg:.4e} /MPa')

    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    ax[0].plot(phis * 100, [r['C_sec'] * 0.1 for r in rows], 'o-', label='secant 35-61 MPa (fit_linear_secant)')
    ax[0].plot(phis * 100, [r['C_win'] * 0.1 for r in rows], 's-', label='tangent 56-63 MPa (fit_linear_window)')
    ax[0].plot(phis * 100, [r['C_nam'] * 0.1 for r in rows], '^-', label='RTiCM C_m, NAM shape (fit_rticm_nam_shape)')
    ax[0].axhline(field_avg * 0.1, color='grey', ls=':', label='field average (secant)')
    ax[0].set_xlabel('generation porosity (%)')
    ax[0].set_ylabel('C_m (1/bar)')
    ax[0].legend(fontsize=8)
    ax[0].set_title('C_m fitted to the DEM')
    ax[1].plot(phis * 100, [r['cmd'] for r in rows], 'o-', label='cmd_factor')
    ax[1].plot(phis * 100, [r['cmref'] for r in rows], 's-', label='cmref_factor')
    ax[1].set_xlabel('generation porosity (%)')
    ax[1].set_ylabel('factor of C_m (secant)')
    a2 = ax[1].twinx()
    a2.semilogy(phis * 100, [r['b'] for r in rows], 'k^--', label='b (right)')
    a2.set_ylabel('b')
    ax[1].legend(loc='upper left', fontsize=8)
    a2.legend(loc='upper right', fontsize=8)
    ax[1].set_title('RTiCM fitted along the NAM history')
    for row in rows:
        d, e, _, _ = curves[row['porosity']]
        o = np.argsort(d)
        line, = ax[2].plot(SIGMA_REF + d[o], (e - row['C_sec'] * d)[o] * 1e3, '.', ms=3,
                           label=f"{row['porosity'] * 100:.1f} %")
        ax[2].plot(SIGMA_REF + d[o], (e - row['rticm_model'])[o] * 1e3, '-', color=line.get_color(), lw=0.8)
    ax[2].axhline(0, color='k', lw=0.5)
    ax[2].set_xlabel("sigma_v' (MPa)")
    ax[2].set_ylabel('DEM - fit (1e-3 strain)')
    ax[2].set_title('residuals: dots linear secant, lines RTiCM')
    ax[2].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(HERE / 'fit_surrogates.png', dpi=110)


if __name__ == '__main__':
    main()
