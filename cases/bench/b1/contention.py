#!/usr/bin/env python3
"""B1 (the linear law, 8000 steps) on one and two threads, on a quiet machine and while a busy
loop holds one core: two threads with the thread governor (the default), two threads kept fixed
(`--fixed-threads`) under libgomp's default wait policy and under OMP_WAIT_POLICY=PASSIVE. Each
configuration runs `--repeats` times, all configurations alternating; the table gives the median
loop seconds, the median of the steps run on fewer threads, and the final mean wall stress
(the same for every two-thread row: the governor changes which threads run the slices, not the
sums). Writes cases/bench/b1/contention.csv.

    python3 cases/bench/b1/contention.py [--repeats 3]     (about 2 min; run on an otherwise idle machine)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "cases", "study"))
from study_tools import code_version  # noqa: E402

CONFIGS = [  # threads, mode, wait policy
    (1, "-", "default"),
    (2, "governor", "default"),
    (2, "fixed", "default"),
    (2, "fixed", "PASSIVE"),
]


def run_b1(threads, mode, wait, out):
    cmd = [os.path.join(ROOT, "build/bin/sscm-bench"), "b1", "--packing", os.path.join(HERE, "packing_5k.txt"),
           "--steps", "8000", "--out", out, "--threads", str(threads)]
    if mode == "fixed":
        cmd.append("--fixed-threads")
    env = dict(os.environ)
    env.pop("OMP_WAIT_POLICY", None)
    if wait != "default":
        env["OMP_WAIT_POLICY"] = wait
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    version = code_version()  # before contention.csv is rewritten (which would make it "-dirty")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for machine in ("quiet", "busy"):
            busy = None
            if machine == "busy":
                busy = subprocess.Popen(["sh", "-c", "while :; do :; done"])
                time.sleep(0.3)
            try:
                for _ in range(args.repeats):
                    for threads, mode, wait in CONFIGS:
                        s = run_b1(threads, mode, wait, os.path.join(tmp, "b1"))
                        results.setdefault((threads, mode, machine, wait), []).append(s)
            finally:
                if busy:
                    busy.kill()
                    busy.wait()
    out = os.path.join(HERE, "contention.csv")
    with open(out, "w") as f:
        f.write("# cases/bench/b1/contention.py: sscm-bench b1 (linear law, 8000 steps), median over %d runs "
                "each, configurations alternating\n" % args.repeats)
        f.write("# caption: B1 on 1 and 2 threads, quiet and with one core held by a busy loop; "
                "median of %d runs. %s, code %s, %s.\n" % (args.repeats, results[CONFIGS[0][:1] + ("-", "quiet", "default")][0]["cpu"], version,
                                                         time.strftime("%Y-%m-%d")))
        f.write("threads,threads_mode,machine,wait_policy,loop_s,steps_on_fewer_threads,mean_wall_stress_MPa\n")
        for machine in ("quiet", "busy"):
            for threads, mode, wait in CONFIGS:
                runs = results[(threads, mode, machine, wait)]
                f.write("%d,%s,%s,%s,%.2f,%d,%.15g\n" % (
                    threads, mode, machine, wait, statistics.median(r["loop_seconds"] for r in runs),
                    statistics.median(r["steps_on_fewer_threads"] for r in runs), runs[0]["mean_wall_stress_MPa"]))
    print(open(out).read())


if __name__ == "__main__":
    main()
