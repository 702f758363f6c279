#!/usr/bin/env python3
"""The main job (cases/zeerijp3a/column.toml, five DEM points, consolidation cached) while a busy
loop holds one of the machine's two cores: one rank with one thread over its points, one rank with
two threads, and two ranks of one thread each, alternating, `--repeats` runs each. Each point runs
on one thread for a whole trial, and the threads take the next point as each finishes; the ranks
meet at every step. Writes held_core.csv beside this file: per run the layout, the wall seconds,
the summed trial seconds and the total compaction (the same in every run: threads and ranks change
no answer).

    /usr/bin/python3 cases/study/column/held_core.py [--repeats 2]     (about 5 min; idle machine)
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "cases", "study"))
from study_tools import code_version  # noqa: E402

LAYOUTS = [("1 rank x 1 thread", 1, 1), ("1 rank x 2 threads", 1, 2), ("2 ranks", 2, 1)]
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def run(ranks, threads, out):
    cmd = [os.path.join(ROOT, "build/bin/sscm-column"), os.path.join(ROOT, "cases/zeerijp3a/column.toml"),
           "--out", out, "--threads", str(threads), "--quiet"]
    if ranks > 1:
        cmd = ["mpiexec", "--oversubscribe", "-np", str(ranks)] + cmd
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env={**os.environ, **MPI_ENV})
    wall = time.monotonic() - t0
    with open(os.path.join(out, "summary.json")) as f:
        return wall, json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    version = code_version()
    rows, cpu = [], "unknown"
    with tempfile.TemporaryDirectory() as tmp:
        run(1, 2, os.path.join(tmp, "warm"))  # fills the consolidation cache, not timed
        busy = subprocess.Popen(["sh", "-c", "while :; do :; done"])
        try:
            time.sleep(0.3)
            for k in range(args.repeats):
                for name, ranks, threads in LAYOUTS:
                    wall, s = run(ranks, threads, os.path.join(tmp, "run"))
                    cpu = s.get("cpu", cpu)
                    rows.append((k + 1, name, wall, s))
        finally:
            busy.kill()
            busy.wait()
    out = os.path.join(HERE, "held_core.csv")
    with open(out, "w") as f:
        f.write("# cases/study/column/held_core.py: the main job (5 DEM points, consolidation cached) while a busy "
                "loop holds one of the two cores, layouts alternating\n")
        f.write("# caption: wall seconds of the main job with one core held by another process (trials summed over the points); %s, code %s, %s.\n"
                % (cpu, version, time.strftime("%Y-%m-%d")))
        f.write("run,layout,wall_s,trials_all_points_s,total_compaction_m\n")
        for k, name, wall, s in rows:
            f.write("%d,%s,%.1f,%.1f,%.9f\n" % (k, name, wall, s["time_split"]["trials_all_points_s"],
                                                s["total_compaction_m"]))
    print(open(out).read())


if __name__ == "__main__":
    main()
