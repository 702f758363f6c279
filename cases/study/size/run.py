#!/usr/bin/env python3
"""Sample-size convergence of the DEM point at the column's conditions.

One-block columns of the main job's case (cases/zeerijp3a/column.toml): a 7 m block whose middle
lies at the reference depth (2,970 m: in situ sigma_v' = 35 MPa, sigma_h' = 22 MPa), NAM's
pressure history, the main job's point settings (correlated material, affine flow in the strain
steps, the decoupled update within 1 kPa), one DEM sample at size factor 0.6, 1.0 and 1.5 of the
paper's 2.5 x 2.5 x 6.25 mm, porosity 13.5, 21.5 and 26.4 %, seeds 1-3: 27 runs. Each run is one
rank and one thread; --jobs of them run at once (default 2). --sigma-h runs the same with another
in-situ sigma_h' (sigma_h_study.csv: 15 MPa at size 0.6, the sensitivity make_log.py's u_sigma_h
takes). Every run consolidates its sample
(its own cache folder), so wall_s is the whole run's.

Per run, one row of size_study.csv beside this file (--out another): the cumulative strain by
2016-11-01 and the strain per bar over the DSS window (2016-04-01 to 2016-11-01), the wider rate
over 2015-01-01 to 2017-07-06 (centred on the window within ~3 months), the grains the sample
broke in the window, in the year before it and after it, and the run's wall time and CPU. Rows
already in the file (same size, porosity, seed, status ok) are kept and not run again, so an
interrupted study continues where it stopped. analyse.py makes the figure and the tables.

    /usr/bin/python3 cases/study/size/run.py [--jobs 2] [--sizes 0.6,1.0,1.5] [--out FILE]

Not a test: hours of CPU at size 1.5 (a 1.5 run is ~19,000 grains).
"""
import argparse
import concurrent.futures
import csv
import datetime
import json
import os
import shutil
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))

POROSITIES = [0.135, 0.215, 0.264]
SEEDS = [1, 2, 3]
COLUMNS = ["size_factor", "porosity", "seed", "grains", "cumulative_strain_2016", "strain_per_bar", "wall_s", "cpu",
           "strain_per_bar_wide", "broken_in_window", "broken_year_before", "broken_after", "trials", "steps",
           "status", "version"]
WINDOW = ("2016-04-01", "2016-11-01")
WIDE = ("2015-01-01", "2017-07-06")
YEAR_BEFORE = "2015-04-01"

CASE = """# One block of the main job's case (cases/study/size/run.py writes it)
[column]
top_depth_m = 2966.5
blocks = 1
block_thickness_m = 7.0
porosity = {porosity}
grain_density_kg_m3 = 2650.0
biot = 1.0

[stress]
reference_depth_m = 2970.0
sigma_v_eff_MPa = 35.0
sigma_h_eff_MPa = {sigma_h}

[pressure]
history = "{history}"
reference_depth_m = 2970.0
fluid = "gas"
fluid_density_kg_m3 = 200.0
start_date = "1960-04-01"
end_date = "2017-07-06"
max_step_bar = 5.0
output_dates = ["2015-01-01", "{year_before}"]
rate_window = ["{w0}", "{w1}"]

[material]
kind = "rve"
class_porosity_width = 0.0

[material.rve]
size_factor = {size}
step_affine_flow = true
step_max_inertial_number = 3e-4
seed = {seed}
correlated_material = true

[solver]
residual_atol_kPa = 1.0
method = "decoupled"
"""


def day_of(date):
    return (datetime.date.fromisoformat(date) - datetime.date(1970, 1, 1)).days


def key(size, porosity, seed):
    return ("%.2f" % float(size), "%.3f" % float(porosity), str(int(seed)))


def analyse_run(folder):
    import h5py  # Debian's python3-h5py (the README's /usr/bin/python3)
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(folder, "compaction_log.csv")) as f:
        row = next(csv.DictReader(line for line in f if not line.startswith("#")))
    with h5py.File(os.path.join(folder, "column.h5"), "r") as h:
        days = list(h["steps/day"][:])
        strain = h["steps/strain"][:, 0]
        pressure = h["steps/pore_pressure"][:, 0]
        broken = h["steps/point_broken_grains"][:, 0]

    def at(date):
        d = day_of(date)
        if d not in days:
            raise RuntimeError("%s: no step on %s" % (folder, date))
        return days.index(d)

    w0, w1, a, b, y = at(WINDOW[0]), at(WINDOW[1]), at(WIDE[0]), at(WIDE[1]), at(YEAR_BEFORE)
    wide = (strain[b] - strain[a]) / ((pressure[a] - pressure[b]) * 1e-5)
    return dict(grains=int(summary["points"]["grains"][0]), cumulative_strain_2016=float(row["strain_at_window_end"]),
                strain_per_bar=float(row["strain_per_bar"]), strain_per_bar_wide=float(wide),
                broken_in_window=int(broken[w1] - broken[w0]), broken_year_before=int(broken[w0] - broken[y]),
                broken_after=int(broken[b] - broken[w1]), trials=int(summary["material_point_steps"]),
                steps=int(summary["steps"]), status=summary["status"], version=summary["version"], cpu=summary["cpu"],
                wall_s=float(summary["wall_seconds"]))


def run_one(size, porosity, seed, work, exe, sigma_h):
    name = "s%.1f_p%.3f_seed%d%s" % (size, porosity, seed, "" if sigma_h == 22.0 else "_sh%g" % sigma_h)
    folder = os.path.join(work, name)
    os.makedirs(folder, exist_ok=True)
    case = os.path.join(folder, "column.toml")
    with open(case, "w") as f:
        f.write(CASE.format(porosity=porosity, size=size, seed=seed, sigma_h=sigma_h, year_before=YEAR_BEFORE, w0=WINDOW[0],
                            w1=WINDOW[1], history=os.path.join(ROOT, "cases", "zeerijp3a", "pressure_history.csv")))
    env = dict(os.environ, SSCM_RVE_CACHE_DIR=os.path.join(folder, "cache"), OMP_NUM_THREADS="1")
    out = os.path.join(folder, "out")
    with open(os.path.join(folder, "log.txt"), "w") as log:
        rc = subprocess.run([exe, case, "--out", out, "--threads", "1", "--no-plot"], stdout=log,
                            stderr=subprocess.STDOUT, env=env).returncode
    shutil.rmtree(os.path.join(folder, "cache"), ignore_errors=True)
    if rc != 0:
        with open(os.path.join(folder, "log.txt")) as f:
            tail = f.read().strip().splitlines()[-1:]
        return dict(size_factor=size, porosity=porosity, seed=seed, status="failed: " + " ".join(tail))
    r = analyse_run(out)
    r.update(size_factor=size, porosity=porosity, seed=seed)
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(HERE, "size_study.csv"))
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "size_study"), help="run folders")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--sizes", default="0.6,1.0,1.5")
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "bin", "sscm-column"))
    ap.add_argument("--sigma-h", type=float, default=22.0,
                    help="in-situ sigma_h' (MPa) at 2,970 m; the main job's is 22 (sigma_h_study.csv: 15)")
    args = ap.parse_args()
    sizes = [float(s) for s in args.sizes.split(",")]
    rows = {}
    if os.path.exists(args.out):
        with open(args.out) as f:
            for r in csv.DictReader(line for line in f if not line.startswith("#")):
                if r["status"] == "ok":
                    rows[key(r["size_factor"], r["porosity"], r["seed"])] = r
    todo = [(s, p, n) for s in sorted(sizes, reverse=True) for p in POROSITIES for n in SEEDS
            if key(s, p, n) not in rows]
    print("size study: %d runs to do, %d kept from %s" % (len(todo), len(rows), args.out), flush=True)

    def write():
        ordered = sorted(rows.values(), key=lambda r: (float(r["size_factor"]), float(r["porosity"]), int(r["seed"])))
        tmp = args.out + ".tmp"
        with open(tmp, "w", newline="") as f:
            f.write("# cases/study/size/run.py: one-block columns of the main job's case at 2,970 m (35 / %g MPa in "
                    "situ), NAM's history, one DEM sample each; %s\n" % (args.sigma_h, datetime.date.today().isoformat()))
            f.write("# cumulative_strain_2016: vertical strain 1960-04-01 to 2016-11-01 (1); strain_per_bar: over "
                    "2016-04-01 to 2016-11-01 per bar of the block's pressure drop (1/bar); strain_per_bar_wide: "
                    "the same over 2015-01-01 to 2017-07-06; broken_*: grains broken in the window, in the year "
                    "before it, and from its end to 2017-07-06; trials: material-point steps computed; wall_s: the "
                    "whole run on one core (consolidation included)\n")
            w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
            w.writeheader()
            for r in ordered:
                w.writerow(r)
        os.replace(tmp, args.out)

    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_one, s, p, n, args.work, args.exe, args.sigma_h): (s, p, n) for s, p, n in todo}
        for k, fut in enumerate(concurrent.futures.as_completed(futures), 1):
            s, p, n = futures[fut]
            r = fut.result()
            print("[%d/%d] size %.1f, porosity %.3f, seed %d: %s, %.0f s" %
                  (k, len(todo), s, p, n, r["status"], r.get("wall_s", 0.0)), flush=True)
            rows[key(s, p, n)] = r  # a failed run is a result too (and is tried again next time)
            write()
    print("-> %s" % args.out)


if __name__ == "__main__":
    main()
