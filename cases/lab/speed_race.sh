#!/usr/bin/env bash
# Two sscm-rve binaries side by side on one case, one core each (taskset -c 0 and -c 1), so that
# both see the same machine load: the way speed ratios are measured here. Prints wall seconds,
# particle-steps and the compaction rate of each. Both consolidate (--no-cache, for builds that
# have the cache): a cached state would make a rerun look faster. Usage (from the repository root):
#   cases/lab/speed_race.sh OLD_BIN NEW_BIN [CASE.toml] [OUT]
# e.g. git worktree add /tmp/old OLD_COMMIT && cmake -S /tmp/old -B /tmp/old/build -DCMAKE_BUILD_TYPE=Release \
#      && cmake --build /tmp/old/build --target sscm-rve && cases/lab/speed_race.sh /tmp/old/build/bin/sscm-rve build/bin/sscm-rve
set -euo pipefail
cd "$(dirname "$0")/../.."
[ $# -ge 2 ] || { sed -n 2,8p "$0"; exit 2; }
old=$1 new=$2
case_file=${3:-cases/lab/phi215/uniaxial_depletion.toml}
out=${4:-out/speed_race}
for b in "$old" "$new"; do [ -x "$b" ] || { echo "speed_race.sh: $b is not an executable"; exit 2; }; done
mkdir -p "$out"
# --no-cache for a build that has the consolidated-state cache (older builds have neither).
no_cache() { if "$1" run --help 2>/dev/null | grep -q -- --no-cache; then echo --no-cache; fi; }
old_flags=$(no_cache "$old") new_flags=$(no_cache "$new")
# The machine, for the figures below (a ratio holds for one machine; absolute speeds differ 2-4x).
cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)
family=$(lscpu 2>/dev/null | sed -n 's/^CPU family: *//p' | head -1)
model=$(lscpu 2>/dev/null | sed -n 's/^Model: *//p' | head -1)
echo "CPU: ${cpu:-unknown} (family ${family:-?}, model ${model:-?}), $(nproc) cores; $(date -u +%F)"
OMP_NUM_THREADS=1 taskset -c 0 "$old" run "$case_file" --out "$out/old" --quiet --no-plot $old_flags > "$out/old.log" 2>&1 &
a=$!
OMP_NUM_THREADS=1 taskset -c 1 "$new" run "$case_file" --out "$out/new" --quiet --no-plot $new_flags > "$out/new.log" 2>&1 &
b=$!
wait $a; wait $b
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
rows = {}
for k in ("old", "new"):
    d = json.load(open(f"{out}/{k}/summary.json"))
    r = d.get("results", {})
    rows[k] = d
    print(f"{k}: {d['status']}, {d['wall_seconds']:.1f} s, {d['particle_steps']:.4g} particle-steps, "
          f"{d['particle_steps_per_second']:.3g} /s, compaction_rate_per_bar {r.get('compaction_rate_per_bar')}")
print(f"speed-up (old wall / new wall): {rows['old']['wall_seconds'] / rows['new']['wall_seconds']:.2f}x")
PY
