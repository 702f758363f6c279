#!/usr/bin/env bash
# Runs lab cases with `sscm-rve run`, two at a time (one thread each), each under a time limit,
# into OUT/<sample>/<case>/ (default out/lab_runs). Usage:
#   cases/lab/run_all.sh [CASE.toml ...]      (default: every case of phi134, phi215, phi264 and uniaxial_sweep)
# Env: SSCM_OUT (out/lab_runs), SSCM_LANES (2), SSCM_TIMEOUT_S (1800), SSCM_BIN (build/bin/sscm-rve;
# a copy keeps long runs safe from a rebuild).
set -uo pipefail
cd "$(dirname "$0")/../.."
out=${SSCM_OUT:-out/lab_runs}
lanes=${SSCM_LANES:-2}
limit=${SSCM_TIMEOUT_S:-1800}
bin=${SSCM_BIN:-build/bin/sscm-rve}
if [ $# -eq 0 ]; then
  set -- cases/lab/phi*/uniaxial_depletion.toml cases/lab/phi*/elastic.toml cases/lab/phi*/cycles.toml \
         cases/lab/phi*/triaxial_pc20.toml cases/lab/uniaxial_sweep/*.toml cases/lab/phi*/triaxial_pc20_cyclic.toml \
         cases/lab/phi*/triaxial_pc40_cyclic.toml cases/lab/phi*/triaxial_pc40.toml cases/lab/phi264/size_1p5.toml
fi
run_one() {
  local c=$1 d
  d="$out/$(basename "$(dirname "$c")")/$(basename "$c" .toml)"
  mkdir -p "$d"
  timeout "$limit" "$bin" run "$c" --out "$d" --quiet > "$d/log.txt" 2>&1
  echo "$(date +%H:%M:%S) rc=$? $c -> $d"
}
export -f run_one
export out limit bin
printf '%s\n' "$@" | xargs -P "$lanes" -I{} bash -c 'run_one {}'
