#!/usr/bin/env python3
"""How well the column's step predictor guesses a DEM point's next secant.

Runs the sscm_rve FMU (build/bin/sscm-fmu-run) from the in-situ state (21.5 %, 35 / 22 MPa,
correlated material) in 20 equal steps of 5e-5 at sizes 0.6 and 1.0, and compares each step's
secant T_k with what the predictor of reservoir/solver.cpp assumes: the last step's (first order,
T_{k-1}) and the trend of the last two (second order, 2 T_{k-1} - T_{k-2}, equal steps). The first
two steps (the consolidated state's stiff start) are left out. Writes predictor.csv beside this
file: per size, the median, 90th percentile and largest relative error of each predictor, and the
stress error each leaves on a 5 bar step (0.5 MPa) at the median.

    /usr/bin/python3 cases/study/point/predictor.py [--out FILE]
"""
import argparse
import csv
import datetime
import os
import statistics
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))


def cpu_model():
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    get = lambda key: next((l.split(":", 1)[1].strip() for l in out.splitlines() if l.startswith(key)), "?")
    return f"{get('Model name:')} (family {get('CPU family:')}, model {get('Model:')})"


def secants(size, tmp):
    out = os.path.join(tmp, "run.csv")
    eps = ",".join("%.10g" % (5e-5 * k) for k in range(1, 21))
    subprocess.run([os.path.join(ROOT, "build/bin/sscm-fmu-run"), os.path.join(ROOT, "build/fmu/sscm_rve.fmu"),
                    "--set", f"size_factor={size}", "--set", "porosity=0.215", "--set", "correlated_material=1",
                    "--set", "sigma_v0_MPa=35", "--set", "sigma_h0_MPa=22", "--eps", eps, "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return [float(r["tangent_zz_MPa"]) for r in rows[1:]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "predictor.csv"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in (0.6, 1.0):
            T = secants(size, tmp)[2:]
            first = sorted(abs(T[k] / T[k - 1] - 1) for k in range(1, len(T)))
            trend = sorted(abs(T[k] / (2 * T[k - 1] - T[k - 2]) - 1) for k in range(2, len(T)))
            for name, e in (("first order", first), ("trend", trend)):
                rows.append(dict(size_factor=size, predictor=name, steps=len(e),
                                 median_pct=100 * statistics.median(e), p90_pct=100 * e[int(0.9 * len(e))],
                                 max_pct=100 * e[-1], median_kPa_of_5_bar=500 * statistics.median(e)))
    with open(a.out, "w", newline="") as f:
        f.write("# cases/study/point/predictor.py: relative error of the predicted secant of a 5e-5 step, 21.5 %, "
                "35 / 22 MPa, steps 3-20 from the in-situ state\n")
        f.write(f"# caption: the step predictor's error, first order against the trend. {cpu_model()}, "
                f"run {datetime.date.today().isoformat()}.\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.3g}" if isinstance(v, float) else v) for k, v in r.items()})
    for r in rows:
        print(r)
    print("->", a.out)


if __name__ == "__main__":
    main()
