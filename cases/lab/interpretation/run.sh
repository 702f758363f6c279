#!/usr/bin/env bash
# The comparisons of cases/lab/README.md, "Interpretation choices": phi215
# cases on a reduced sample (size_factor 0.6: a 1.5 x 1.5 x 3.75 mm box, 1209 grains, the full
# sample's porosity and grain sizes), each with one option changed, run one at a time with one
# thread into OUT (default out/interpretation), then compare.py prints the table.
#   cases/lab/interpretation/run.sh [VARIANT ...]   (default: all eleven, ~30 min on one core)
# Env: SSCM_BIN (build/bin/sscm-rve), SSCM_OUT, SSCM_SIZE (0.6; 1.0 runs the full samples),
#      SSCM_SHEAR (a shear form, e.g. total, for the variants that do not set one; default: the case's).
set -euo pipefail
cd "$(dirname "$0")/../../.."
bin=${SSCM_BIN:-build/bin/sscm-rve}
out=${SSCM_OUT:-out/interpretation}
mkdir -p "$out/cases"
size=${SSCM_SIZE:-0.6}
[[ $size =~ ^[0-9]*\.?[0-9]+$ ]] || { echo "run.sh: SSCM_SIZE must be a positive number; got '$size'"; exit 2; }
sed "s/^size_factor = 1.0 .*/size_factor = $size/" cases/lab/phi215/sample.toml > "$out/cases/sample.toml"
grep -q "^size_factor = $size" "$out/cases/sample.toml" || { echo "run.sh: no size_factor line to change in phi215/sample.toml"; exit 2; }
sed 's/^seed = 1/seed = 2/' "$out/cases/sample.toml" > "$out/cases/sample_s2.toml"
# variant NAME CASE "[material] lines;separated;by;semicolons" "[walls] lines"
shear=${SSCM_SHEAR:-}
[[ -z $shear || $shear =~ ^(total|incremental|incremental_scaled)$ ]] || { echo "run.sh: SSCM_SHEAR must be total, incremental or incremental_scaled; got '$shear'"; exit 2; }
variant() {
  local mat=$3
  if [ -n "$shear" ] && [[ $mat != *shear* ]]; then mat="shear = \"$shear\";$mat"; fi
  awk -v mat="$mat" '{print} /^\[material\]/ && mat != "" {n = split(mat, a, ";"); for (i = 1; i <= n; i++) print a[i]}' \
    "cases/lab/phi215/$2.toml" > "$out/cases/$1.toml"
  if [ -n "${4:-}" ]; then printf '\n[walls]\n%s\n' "$4" >> "$out/cases/$1.toml"; fi
}
variant tri_R0    triaxial_pc20 "history_retention_um = 0"
variant tri_Rtc   triaxial_pc20 "history_retention_um = 5.2"
variant tri_inc   triaxial_pc20 'shear = "incremental";history_retention_um = 0'
variant tri_incs  triaxial_pc20 'shear = "incremental_scaled";history_retention_um = 0'
variant cyc_R0    cycles        "history_retention_um = 0"
variant cyc_Rtc   cycles        "history_retention_um = 5.2"
variant uni_wall0 uniaxial_depletion "history_retention_um = 0"
variant uni_wall1 uniaxial_depletion "history_retention_um = 0" "clay_film = true"
variant cyc_wall1 cycles        "history_retention_um = 0" "clay_film = true"
for v in tri_R0 tri_inc; do  # the same on the seed-2 sample
  sed 's/^sample = "sample.toml"/sample = "sample_s2.toml"/' "$out/cases/$v.toml" > "$out/cases/${v}_s2.toml"
done
[ $# -eq 0 ] && set -- tri_R0 tri_Rtc cyc_R0 cyc_Rtc tri_inc tri_incs uni_wall0 uni_wall1 cyc_wall1 tri_R0_s2 tri_inc_s2
for v in "$@"; do
  "$bin" run "$out/cases/$v.toml" --out "$out/$v" --quiet --no-plot > "$out/$v.log" 2>&1 || echo "$v: rc=$?"
done
/usr/bin/python3 cases/lab/interpretation/compare.py "${@/#/$out/}"
