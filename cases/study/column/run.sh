#!/usr/bin/env bash
# The column study (cases/study/column/README.md): the Zeerijp-3a column (cases/zeerijp3a/column.toml)
# by every strategy of the chart, each run once into OUT/<name> (a run whose summary.json says ok
# is kept; FORCE=1 reruns), then analyse.py draws the chart and writes study_column.csv here.
#   cases/study/column/run.sh [OUT]        (default out/study_column)
# Env: SSCM_COLUMN (build/bin/sscm-column), SSCM_MPI_RANKS (2), SSCM_STUDY_ONLY (names to run, e.g.
#      "dem_w004 linear_secant"; default all), FORCE.
# The reference (reference_full: cases/zeerijp3a/column_reference.toml, one full-size sample per
# block) takes 11-15 min on 2 cores of an AMD EPYC, the other DEM runs together about 10 min;
# the quasi-Newton and finite-difference DEM runs stop after 30 steps (1960-1978): their cost per
# step against the tangent run's first 30 (analyse.py compares them there);
# column.toml's class_scaling_table (the main job's) is switched off for every DEM run but the
# *_scaled ones; every DEM run gets its own consolidation cache (OUT/<name>/cache), so each pays its consolidation.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${1:-out/study_column}
bin=${SSCM_COLUMN:-build/bin/sscm-column}
ranks=${SSCM_MPI_RANKS:-2}
case_file=cases/zeerijp3a/column.toml
here=cases/study/column
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out"

# name | ranks (dem: $ranks, else 1) | overrides
runs=(
  "reference_full|dem|@reference"
  "dem_w0|dem|--set material.class_porosity_width=0"
  "dem_w004|dem|--set material.class_scaling_table=\"\""
  "dem_w004_newton|dem|--set solver.method=\"newton\" --set material.class_scaling_table=\"\""
  "dem_w008|dem|--set material.class_porosity_width=0.08 --set material.class_scaling_table=\"\""
  "dem_w004_s2|dem|--set material.rve.seed=2 --set material.class_scaling_table=\"\""
  "dem_w004_s3|dem|--set material.rve.seed=3 --set material.class_scaling_table=\"\""
  "dem_w002|dem|--set material.class_porosity_width=0.02 --set material.class_scaling_table=\"\""
  "dem_w004_scaled|dem|"
  "dem_w008_scaled|dem|--set material.class_porosity_width=0.08"
  "dem_w004_size1_scaled|dem|--set material.rve.size_factor=1.0"
  "dem_w008_size1_scaled|dem|--set material.rve.size_factor=1.0 --set material.class_porosity_width=0.08"
  "dem_w004_30|dem|--set solver.method=\"newton\" --stop-after-steps 30 --set material.class_scaling_table=\"\""
  "dem_w004_decoupled_30|dem|--set solver.method=\"decoupled\" --stop-after-steps 30 --set material.class_scaling_table=\"\""
  "dem_w004_qn|dem|--set solver.method=\"newton\" --set solver.jacobian=\"qn\" --stop-after-steps 30 --set material.class_scaling_table=\"\""
  # Newton with finite-difference tangents on the DEM is left out: PETSc's perturbation moves a
  # block's stress by about 0.01 Pa, below the 0.04 kPa to which a DEM trial is smooth, and the run
  # converged no step in 11 minutes (README). To try it anyway, with a time limit of your own:
  #   timeout 1800 build/bin/sscm-column cases/zeerijp3a/column.toml --out out/study_column/dem_w004_fd \
  #     --set solver.method='"newton"' --set solver.jacobian='"fd"' --stop-after-steps 30 --set material.class_scaling_table='""'
  "dem_w004_atol02|dem|--set solver.residual_atol_kPa=0.2 --set material.class_scaling_table=\"\""
  "dem_w004_unb3e6|dem|--set material.rve.step_equilibrium_unbalanced_ratio=3e-6 --set material.class_scaling_table=\"\""
  "linear_case|1|--set material.kind=\"linear\" --set material.class_porosity_width=0"
  "linear_field_average|1|--set material.kind=\"linear\" --set material.class_porosity_width=0 --set material.linear.C_m_per_MPa=@field_average"
  "linear_secant|1|--set material.kind=\"linear\" --set material.class_porosity_width=0 --set material.linear.parameter_table=\"../study/column/fit_linear_secant.csv\""
  "linear_window|1|--set material.kind=\"linear\" --set material.class_porosity_width=0 --set material.linear.parameter_table=\"../study/column/fit_linear_window.csv\""
  "rticm_case|1|--set material.kind=\"rticm\" --set material.class_porosity_width=0"
  "rticm_nam_shape|1|--set material.kind=\"rticm\" --set material.class_porosity_width=0 --set material.rticm.parameter_table=\"../study/column/fit_rticm_nam_shape.csv\""
  "rticm_fit|1|--set solver.method=\"newton\" --set material.kind=\"rticm\" --set material.class_porosity_width=0 --set material.rticm.parameter_table=\"../study/column/fit_rticm.csv\""
  "rticm_fit_fd|1|--set material.kind=\"rticm\" --set material.class_porosity_width=0 --set material.rticm.parameter_table=\"../study/column/fit_rticm.csv\" --set solver.method=\"newton\" --set solver.jacobian=\"fd\""
  "rticm_fit_qn|1|--set material.kind=\"rticm\" --set material.class_porosity_width=0 --set material.rticm.parameter_table=\"../study/column/fit_rticm.csv\" --set solver.method=\"newton\" --set solver.jacobian=\"qn\""
  "rticm_fit_decoupled|1|--set material.kind=\"rticm\" --set material.class_porosity_width=0 --set material.rticm.parameter_table=\"../study/column/fit_rticm.csv\" --set solver.method=\"decoupled\""
)
field_average=$(sed -n 's/^# field_average_C_m_per_MPa = //p' $here/fit_linear_secant.csv)
for entry in "${runs[@]}"; do
  IFS='|' read -r name kind overrides <<<"$entry"
  if [ -n "${SSCM_STUDY_ONLY:-}" ] && [[ " $SSCM_STUDY_ONLY " != *" $name "* ]]; then continue; fi
  dir=$out/$name
  if [ -z "${FORCE:-}" ] && [ -f "$dir/summary.json" ] && grep -q '"status": "\(ok\|stopped\)"' "$dir/summary.json"; then
    echo "study: $name done (FORCE=1 reruns)"; continue
  fi
  overrides=${overrides//@field_average/$field_average}
  run_case=$case_file
  if [ "$overrides" = @reference ]; then run_case=cases/zeerijp3a/column_reference.toml; overrides=; fi
  launch=()
  if [ "$kind" = dem ]; then
    [ "$ranks" -gt 1 ] && launch=(mpiexec --oversubscribe -np "$ranks")
    export SSCM_RVE_CACHE_DIR=$dir/cache
  fi
  echo "study: $name ($(date +%H:%M:%S))"
  read -ra args <<<"$overrides"  # words as written: the quotes of TOML strings stay in them
  "${launch[@]}" "$bin" "$run_case" --out "$dir" --no-plot --quiet "${args[@]}" || echo "study: $name stopped (see $dir/summary.json)"
done
/usr/bin/python3 $here/analyse.py "$out"
