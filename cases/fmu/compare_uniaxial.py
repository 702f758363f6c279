#!/usr/bin/env python3
"""The sscm_rve FMU stepped through a uniaxial-strain depletion path against `sscm-rve run`.

1. `build/bin/sscm-rve run CASE` (default cases/lab/phi215/uniaxial_depletion.toml): consolidation
   to the in-situ state, then sigma_z' raised in 1 MPa stress-servoed increments at zero lateral
   strain; each increment ends in an equilibrium whose axial strain is recorded.
2. `build/bin/sscm-fmu-run build/fmu/sscm_rve.fmu` with the FMU parameters of the same sample
   (porosity, grain sizes, size factor, seed, Table 1 parameters, in-situ stresses): the FMU
   consolidates the same sample (same generator, same seed: the in-situ states agree bitwise), and
   is then stepped through the strains that sscm-rve reached, as eps_zz targets (strain-controlled).
3. The stresses of the two equilibria at each strain are compared: they are reached along
   different control paths (stress servo vs strain control) from consolidations under different
   controls, so they are not bitwise equal; summary.json says whether they agree within the
   case's stress tolerance (within_tolerance; exit status 2 when not).

Writes OUT/comparison.csv, OUT/comparison.png and OUT/summary.json. Run from the repository root:

  /usr/bin/python3 cases/fmu/compare_uniaxial.py                  # about 6 min on one core
  /usr/bin/python3 cases/fmu/compare_uniaxial.py --reuse          # keep an existing sscm-rve run
"""
import argparse
import csv
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def read_curves(path: Path):
    rows = [l for l in path.read_text().splitlines() if l and not l.startswith("#")]
    reader = csv.DictReader(rows)
    return [{k: float(v) for k, v in r.items()} for r in reader]


def fmu_parameters(case_path: Path):
    """FMU parameter values that describe the case's sample, material and in-situ state."""
    case = tomllib.loads(case_path.read_text())
    sample = case.get("sample")
    if isinstance(sample, str):
        sample = tomllib.loads((case_path.parent / sample).read_text())["sample"]
    p = {"porosity": sample["porosity"], "d_min_um": sample["d_min_um"], "d_max_um": sample["d_max_um"],
         "size_factor": sample.get("size_factor", 1.0), "seed": sample.get("seed", 1)}
    if tuple(sample.get("box_mm", [2.5, 2.5, 6.25])) != (2.5, 2.5, 6.25):
        sys.exit(f"{case_path}: the FMU's box is 2.5 x 2.5 x 6.25 mm (times size_factor); this case has {sample['box_mm']}")
    mat = case.get("material", {})
    if mat.get("correlated", False):
        p["correlated_material"] = 1
    else:
        for k in ("E_g_GPa", "R_r", "C_el", "delta_c_um", "k_r", "gamma", "T_c_um", "K_IC_MPa_sqrt_m", "kappa", "mu"):
            p[k] = mat[k]
    prot = case["protocol"]
    if prot.get("type") != "uniaxial_depletion":
        sys.exit(f"{case_path}: protocol type must be uniaxial_depletion")
    p["sigma_v0_MPa"] = prot.get("initial_axial_MPa", 35.0)
    p["sigma_h0_MPa"] = prot.get("initial_lateral_MPa", 22.0)
    num = case.get("numerics", {})
    for k in ("time_step_safety", "density_scaling", "strain_rate_per_s", "max_inertial_number",
              "equilibrium_unbalanced_ratio", "breakdown_removed_fraction", "threads"):
        if k in num:
            p[k] = num[k]
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="cases/lab/phi215/uniaxial_depletion.toml")
    ap.add_argument("--out", default="out/fmu_compare")
    ap.add_argument("--reuse", action="store_true", help="reuse OUT/rve if it holds a finished run")
    ap.add_argument("--no-cache", action="store_true", help="FMU consolidates even if a cached state exists")
    args = ap.parse_args()
    case = (REPO / args.case).resolve()
    out = (REPO / args.out).resolve()
    rve_dir = out / "rve"
    out.mkdir(parents=True, exist_ok=True)
    bin_rve, bin_fmu, fmu = REPO / "build/bin/sscm-rve", REPO / "build/bin/sscm-fmu-run", REPO / "build/fmu/sscm_rve.fmu"
    for f in (bin_rve, bin_fmu, fmu):
        if not f.exists():
            sys.exit(f"{f} not built: cmake --build build")

    if not (args.reuse and (rve_dir / "summary.json").exists()):
        print(f"[1/3] sscm-rve run {case.relative_to(REPO)}", flush=True)
        subprocess.run([str(bin_rve), "run", str(case), "--out", str(rve_dir), "--threads", "1", "--no-plot"],
                       check=True, cwd=REPO)
    summary = json.loads((rve_dir / "summary.json").read_text())
    if summary["status"] != "ok":
        sys.exit(f"sscm-rve run ended with status {summary['status']}: nothing to compare")
    curves = read_curves(rve_dir / "curves.csv")
    # The equilibrium that ends each stage (stage 0: consolidation to the in-situ state).
    last = {}
    for r in curves:
        if r["equilibrium"] == 1.0 and r["stage"] >= 0:
            last[int(r["stage"])] = r
    ends = [last[k] for k in sorted(last)]
    if len(ends) != len(summary["results"]["sigma1_MPa"]):
        sys.exit(f"{rve_dir}: {len(ends)} equilibrium stages in curves.csv, "
                 f"{len(summary['results']['sigma1_MPa'])} in summary.json")
    eps_is = ends[0]["eps_z"]
    # The FMU's strains are from the in-situ length: (L_is - L) / L_is = (e - e_is) / (1 - e_is).
    targets = [(r["eps_z"] - eps_is) / (1.0 - eps_is) for r in ends[1:]]
    eps_file = out / "eps_targets.csv"
    eps_file.write_text("eps_zz\n" + "".join(f"{e:.17g}\n" for e in targets))

    params = fmu_parameters(case)
    if args.no_cache:
        params["use_cache"] = 0
    cmd = [str(bin_fmu), str(fmu), "--eps-file", str(eps_file), "--out", str(out / "fmu_run.csv")]
    for k, v in params.items():
        cmd += ["--set", f"{k}={v}"]
    print(f"[2/3] sscm-fmu-run through {len(targets)} strain targets", flush=True)
    subprocess.run(cmd, check=True, cwd=REPO)
    fmu_rows = read_curves(out / "fmu_run.csv")

    print("[3/3] comparison", flush=True)
    rows = []
    for k, (r, f) in enumerate(zip(ends, fmu_rows)):
        rows.append(dict(stage=k, eps_zz=(r["eps_z"] - eps_is) / (1.0 - eps_is),
                         sigma_zz_rve_MPa=r["sigma_z_MPa"], sigma_zz_fmu_MPa=f["sigma_zz_MPa"],
                         sigma_xx_rve_MPa=r["sigma_x_MPa"], sigma_xx_fmu_MPa=f["sigma_xx_MPa"],
                         broken_rve=r["broken_grains"], broken_fmu=f["broken_grains"]))
    for r in rows:
        r["rel_diff_zz"] = (r["sigma_zz_fmu_MPa"] - r["sigma_zz_rve_MPa"]) / r["sigma_zz_rve_MPa"]
        r["rel_diff_xx"] = (r["sigma_xx_fmu_MPa"] - r["sigma_xx_rve_MPa"]) / r["sigma_xx_rve_MPa"]
    with open(out / "comparison.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    tol = summary["equilibrium_stress_tolerance"]
    dzz = [abs(r["rel_diff_zz"]) for r in rows[1:]]
    dxx = [abs(r["rel_diff_xx"]) for r in rows[1:]]
    res = dict(case=str(case.relative_to(REPO)), stages=len(rows) - 1,
               # curves.csv keeps 10 significant digits: equal to those is equal as far as it shows
               in_situ_same_to_csv_precision=abs(rows[0]["rel_diff_zz"]) < 1e-9 and abs(rows[0]["rel_diff_xx"]) < 1e-9,
               in_situ_rel_diff_sigma_zz=rows[0]["rel_diff_zz"],
               max_rel_diff_sigma_zz=max(dzz), median_rel_diff_sigma_zz=sorted(dzz)[len(dzz) // 2],
               max_rel_diff_sigma_xx=max(dxx), equilibrium_stress_tolerance=tol,
               within_tolerance=max(dzz) <= tol,
               broken_grains_rve=int(rows[-1]["broken_rve"]), broken_grains_fmu=int(rows[-1]["broken_fmu"]),
               rve_wall_seconds=summary["wall_seconds"],
               fmu_wall_seconds=sum(f["wall_seconds"] for f in fmu_rows))
    (out / "summary.json").write_text(json.dumps(res, indent=2) + "\n")
    print(json.dumps(res, indent=2))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    e = [100 * r["eps_zz"] for r in rows]
    a.plot(e, [r["sigma_zz_rve_MPa"] for r in rows], "o", mfc="none", label="sscm-rve run: $\\sigma_{zz}'$ (stress servo)")
    a.plot(e, [r["sigma_zz_fmu_MPa"] for r in rows], "-", label="FMU: $\\sigma_{zz}'$ (strain steps)")
    a.plot(e, [r["sigma_xx_rve_MPa"] for r in rows], "s", mfc="none", label="sscm-rve run: $\\sigma_{xx}'$")
    a.plot(e, [r["sigma_xx_fmu_MPa"] for r in rows], "--", label="FMU: $\\sigma_{xx}'$")
    a.set_xlabel("axial strain from the in-situ state (%)")
    a.set_ylabel("effective stress (MPa)")
    a.legend(fontsize=8)
    a.set_title("uniaxial-strain depletion, " + case.parent.name)
    b.plot(e[1:], [100 * r["rel_diff_zz"] for r in rows[1:]], "o-", label="$\\sigma_{zz}'$")
    b.plot(e[1:], [100 * r["rel_diff_xx"] for r in rows[1:]], "s-", label="$\\sigma_{xx}'$")
    for s in (-1, 1):
        b.axhline(100 * s * tol, color="k", lw=0.8, ls=":")
    b.set_xlabel("axial strain from the in-situ state (%)")
    b.set_ylabel("FMU - sscm-rve (% of sscm-rve)")
    b.legend(fontsize=8)
    b.set_title(f"dotted: equilibrium stress tolerance ({100 * tol:g} %)")
    fig.tight_layout()
    fig.savefig(out / "comparison.png", dpi=130)
    print(f"-> {out / 'comparison.png'}")
    return 0 if res["within_tolerance"] else 2


if __name__ == "__main__":
    sys.exit(main())
