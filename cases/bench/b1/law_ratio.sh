#!/usr/bin/env bash
# The SSCM law's throughput against the linear law's on the B1 problem: B1 and B1-SSCM
# (sscm-bench b1 --law sscm: the same packing, walls, schedule, time step and skin with Table 1's
# 21.5 % SSCM law; dem/bench/b1.hpp) run side by side, one core each (taskset), swapping the cores
# every repeat, so that both see the same machine load. Prints each run's particle-steps per second,
# the median of each law and their ratio, the same ratio core by core (with two or more repeats),
# and the CPU.
#   cases/bench/b1/law_ratio.sh [REPEATS] [STEPS]      (defaults 3, 20000; from the repository root)
# Env: SSCM_BENCH (build/bin/sscm-bench), SSCM_B1_PACKING (cases/bench/b1/packing_5k.txt).
set -euo pipefail
cd "$(dirname "$0")/../../.."
repeats=${1:-3}
steps=${2:-20000}
bench=${SSCM_BENCH:-build/bin/sscm-bench}
packing=${SSCM_B1_PACKING:-cases/bench/b1/packing_5k.txt}
out=$(mktemp -d /tmp/sscm-law-ratio.XXXXXX)
cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)
echo "CPU: ${cpu:-unknown} (family $(lscpu | sed -n 's/^CPU family: *//p'), model $(lscpu | sed -n 's/^Model: *//p')), $(nproc) cores; $(date -u +%F)"
for k in $(seq "$repeats"); do
  a=$(( (k + 1) % 2 )); b=$(( k % 2 ))
  OMP_NUM_THREADS=1 taskset -c $a "$bench" b1 --packing "$packing" --steps "$steps" --out "$out/linear_$k" --law linear > /dev/null &
  p=$!
  OMP_NUM_THREADS=1 taskset -c $b "$bench" b1 --packing "$packing" --steps "$steps" --out "$out/sscm_$k" --law sscm > /dev/null &
  q=$!
  wait $p; wait $q
done
/usr/bin/python3 - "$out" "$repeats" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
rate = {law: [json.load(open(f"{out}/{law}_{k}/summary.json"))["particle_steps_per_second"] for k in range(1, n + 1)]
        for law in ("linear", "sscm")}
for law, r in rate.items():
    print(f"{law}: " + ", ".join(f"{x:.4g}" for x in r) + f" particle-steps/s, median {statistics.median(r):.4g}")
print(f"SSCM / linear (medians): {statistics.median(rate['sscm']) / statistics.median(rate['linear']):.3f}")
# The two cores of a virtual machine need not run at the same speed (10-15 % apart on a 2-core
# AMD EPYC), and the medians above mix them. The same-core ratio compares runs on one core only:
# repeat k put linear on core (k+1) % 2 and SSCM on core k % 2.
core = {law: [((k + 1) % 2 if law == "linear" else k % 2) for k in range(1, n + 1)] for law in rate}
same = []
for c in (0, 1):
    lin = [r for r, cc in zip(rate["linear"], core["linear"]) if cc == c]
    ssc = [r for r, cc in zip(rate["sscm"], core["sscm"]) if cc == c]
    if lin and ssc:
        same.append(statistics.median(ssc) / statistics.median(lin))
        print(f"core {c}: linear median {statistics.median(lin):.4g}, SSCM median {statistics.median(ssc):.4g}, "
              f"SSCM / linear {same[-1]:.3f}")
if len(same) == 2:
    print(f"SSCM / linear, same core (geometric mean of the two cores): {(same[0] * same[1]) ** 0.5:.3f}")
PY
