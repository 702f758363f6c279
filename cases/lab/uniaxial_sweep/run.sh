#!/usr/bin/env bash
# The Fig. 14 analogue in one command: runs the seven sweep cases (cases/lab/run_all.sh, two at a
# time, one thread each) into OUT/uniaxial_sweep/ and makes OUT/uniaxial_sweep/fig14.png
# (~6 min on 2 cores). With --seeds, also seeds 2 and 3 (run_seeds.sh, ~12 min more) and the
# figure with the seed means. Usage: cases/lab/uniaxial_sweep/run.sh [--seeds]
# Env: SSCM_OUT (out/lab_runs) and the rest as run_all.sh.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${SSCM_OUT:-out/lab_runs}
case "${1:-}" in
  "") seeds=0 ;;
  --seeds) seeds=1 ;;
  *) echo "run.sh: unknown option '$1' (only --seeds)"; exit 2 ;;
esac
SSCM_OUT="$out" bash cases/lab/run_all.sh cases/lab/uniaxial_sweep/*.toml
dirs=("$out/uniaxial_sweep")
if [ $seeds = 1 ]; then
  SSCM_OUT="$out" bash cases/lab/uniaxial_sweep/run_seeds.sh 2 3
  dirs+=("$out/uniaxial_sweep_s2" "$out/uniaxial_sweep_s3")
fi
/usr/bin/python3 cases/lab/uniaxial_sweep/plot.py "${dirs[@]}"
