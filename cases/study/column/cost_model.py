#!/usr/bin/env python3
"""The column's cost model checked against runs on 1, 2, 4 and 8 ranks.

    /usr/bin/python3 cases/study/column/cost_model.py RUN_1 RUN_2 RUN_4 RUN_8 [--cores 2] [--out FILE]

Each RUN is an sscm-column output folder of the same case on that many ranks (one thread each;
more ranks than cores is oversubscription). From the one-rank run's summary.json the model takes
each point's consolidation and trial seconds (C_k, W_k) and the solver and I/O time S; for a run
on P ranks it predicts, with the points on the ranks that run gave them to (summary.json's
points.rank) and L_r the sum of C_k + W_k over rank r's points,

    T = max(max_r L_r, sum_k (C_k + W_k) / cores) + S

(on fewer ranks than cores the slowest rank sets the time; on more, the cores are shared). Writes
the measured and predicted wall times (cost_model_check.csv beside this script by default).
"""
import argparse
import csv
import datetime
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(HERE, "cost_model_check.csv"))
    a = ap.parse_args()
    runs = [summary(r) for r in a.runs]
    base = min(runs, key=lambda s: s["ranks"])
    if base["ranks"] != 1:
        raise SystemExit("cost_model.py: one of the runs must be on one rank")
    C = base["points"]["consolidation_s"]
    W = base["points"]["trial_s"]
    S = base["time_split"]["solver_and_io_s"]
    work = sum(C) + sum(W)
    rows = []
    for s in sorted(runs, key=lambda s: s["ranks"]):
        P = s["ranks"]
        load = [0.0] * P
        for k, r in enumerate(s["points"]["rank"]):
            load[int(r)] += C[k] + W[k]
        predicted = max(max(load), work / a.cores) + S
        rows.append(dict(ranks=P, cores=a.cores, oversubscription=f"{P / a.cores:g}x" if P > a.cores else "none",
                         measured_wall_s=round(s["wall_seconds"], 1), predicted_wall_s=round(predicted, 1),
                         error_pct=round(100 * (predicted / s["wall_seconds"] - 1), 1),
                         slowest_rank_over_mean=round(max(load) / (sum(load) / P), 3)))
    with open(a.out, "w", newline="") as f:
        f.write(f"# cost_model.py: T = max(max_r L_r, W / cores) + S, W = {work:.1f} core-s and S = {S:.1f} s from the "
                f"one-rank run; case {base['case']}, {base['blocks']} blocks, {base['material_points']} points\n")
        f.write(f"# caption: the cost model against runs of {base['steps']} steps of the reference case at size 0.45 "
                f"on 1-8 ranks of {a.cores} cores. {base['cpu']}, code {base['version']}, "
                f"run {datetime.date.today().isoformat()}.\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(r)
    print("->", a.out)


if __name__ == "__main__":
    main()
