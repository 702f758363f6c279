#!/usr/bin/env bash
# B1 (the linear law, 8000 steps) on 1 and 2 OpenMP threads, on a quiet machine and while another
# process keeps one core busy, under libgomp's default wait policy and OMP_WAIT_POLICY=PASSIVE:
# what a second thread costs when its core is taken. Writes cases/bench/b1/contention.csv.
#   cases/bench/b1/contention.sh      (about 40 s; run on an otherwise idle machine)
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=cases/bench/b1/contention.csv
cpu="$(lscpu | sed -n 's/^Model name: *//p') (family $(lscpu | sed -n 's/^CPU family: *//p'), model $(lscpu | sed -n 's/^Model: *//p'))"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{
  echo "# cases/bench/b1/contention.sh: sscm-bench b1 (linear law, 8000 steps), wall seconds of one run each"
  echo "# caption: B1 on 1 and 2 threads, quiet and with one core held by a busy loop. $cpu, code $(git describe --always --dirty), $(date +%F)."
  echo "threads,machine,wait_policy,wall_s"
  for cfg in "1 quiet default" "2 quiet default" "2 quiet PASSIVE" "1 busy default" "2 busy default" "2 busy PASSIVE"; do
    set -- $cfg
    busy=""
    if [ "$2" = busy ]; then (timeout 120 sh -c 'while :; do :; done') & busy=$!; sleep 0.2; fi
    t0=$(date +%s.%N)
    if [ "$3" = default ]; then
      build/bin/sscm-bench b1 --packing cases/bench/b1/packing_5k.txt --steps 8000 --out "$tmp/b1" --threads "$1" > /dev/null
    else
      OMP_WAIT_POLICY=$3 build/bin/sscm-bench b1 --packing cases/bench/b1/packing_5k.txt --steps 8000 --out "$tmp/b1" --threads "$1" > /dev/null
    fi
    t1=$(date +%s.%N)
    [ -n "$busy" ] && kill "$busy" 2> /dev/null || true
    echo "$1,$2,$3,$(python3 -c "print('%.2f' % ($t1 - $t0))")"
  done
} > "$out"
cat "$out"
