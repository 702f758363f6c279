#!/usr/bin/env bash
# The Zeerijp-3a column with the DEM point and the two continuum points, then the log with its
# uncertainty (OUT/zeerijp3a_log.csv, make_log.py) and the figures.
#   cases/zeerijp3a/run.sh [CASE.toml] [OUT]     (default: column.toml -> out/zeerijp3a)
# Env: SSCM_COLUMN (build/bin/sscm-column), SSCM_COLUMN_ARGS (extra arguments, e.g. --set ...),
#      SSCM_MPI_RANKS (1; 2 spreads the DEM samples over two ranks with mpiexec),
#      SSCM_SEEDS (more sample seeds for the DEM column, e.g. "2 3": OUT/dem_s2, OUT/dem_s3).
set -euo pipefail
cd "$(dirname "$0")/../.."
case_file=${1:-cases/zeerijp3a/column.toml}
out=${2:-out/zeerijp3a}
bin=${SSCM_COLUMN:-build/bin/sscm-column}
ranks=${SSCM_MPI_RANKS:-1}
extra=${SSCM_COLUMN_ARGS:-}
launch=()
if [ "$ranks" -gt 1 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  launch=(mpiexec --oversubscribe -np "$ranks")
fi
mkdir -p "$out"
start=$(date +%s)
# shellcheck disable=SC2086
"${launch[@]}" "$bin" "$case_file" --out "$out/dem" --no-plot $extra
dem_s=$(date +%s)
for seed in ${SSCM_SEEDS:-}; do
  [[ $seed =~ ^[0-9]+$ ]] || { echo "run.sh: SSCM_SEEDS must be seed numbers; got '$seed'"; exit 2; }
  # shellcheck disable=SC2086
  "${launch[@]}" "$bin" "$case_file" --out "$out/dem_s$seed" --no-plot --set material.rve.seed=$seed $extra
done
for kind in linear rticm; do
  # shellcheck disable=SC2086
  # The continuum points are cheap: every block its own (exact per block; classes are for the DEM).
  "$bin" "$case_file" --out "$out/$kind" --set material.kind=$kind --set material.class_porosity_width=0 --quiet --no-plot $extra
done
/usr/bin/python3 cases/zeerijp3a/make_log.py "$out"
/usr/bin/python3 cases/zeerijp3a/plot.py "$out"
echo "zeerijp3a: $(( $(date +%s) - start )) s (DEM column $(( dem_s - start )) s) on $(lscpu | sed -n 's/^Model name: *//p') -> $out"
