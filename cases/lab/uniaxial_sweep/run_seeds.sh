#!/usr/bin/env bash
# Seeds 2 and 3 of the seven-sample sweep (seed-to-seed scatter of Fig. 14): writes copies of the
# case files with [sample].seed changed into OUT/lab_cases/uniaxial_sweep_s<k>/ and runs them with
# cases/lab/run_all.sh into OUT/lab_runs/uniaxial_sweep_s<k>/ (~12 min on 2 cores). Then
#   /usr/bin/python3 cases/lab/uniaxial_sweep/plot.py out/lab_runs/uniaxial_sweep \
#       out/lab_runs/uniaxial_sweep_s2 out/lab_runs/uniaxial_sweep_s3
# Usage: cases/lab/uniaxial_sweep/run_seeds.sh [SEED ...]   (default 2 3); env as run_all.sh.
set -euo pipefail
cd "$(dirname "$0")/../../.."
root=${SSCM_OUT_ROOT:-out}
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(2 3)
cases=()
for s in "${seeds[@]}"; do
  [[ $s =~ ^[0-9]+$ ]] || { echo "run_seeds.sh: seed must be a positive integer; got '$s'"; exit 2; }
  d="$root/lab_cases/uniaxial_sweep_s$s"
  mkdir -p "$d"
  for f in cases/lab/uniaxial_sweep/*.toml; do
    grep -q '^seed = 1$' "$f" || { echo "run_seeds.sh: $f has no 'seed = 1' line to change"; exit 2; }
    sed "s/^seed = 1\$/seed = $s  # run_seeds.sh/" "$f" > "$d/$(basename "$f")"
    cases+=("$d/$(basename "$f")")
  done
done
SSCM_OUT="${SSCM_OUT:-$root/lab_runs}" bash cases/lab/run_all.sh "${cases[@]}"
