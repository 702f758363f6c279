#!/usr/bin/env bash
# A column run killed with SIGKILL part way, then continued with --restart from the checkpoint it
# left, writes the same compaction log and time series, bitwise, as a run that was never stopped.
#   kill_restart.sh EXE CASE WORK [--set KEY=VALUE ...]
# The run is killed once its checkpoint exists and a little later; if it ends before the kill
# (a machine much faster than this case was sized for) the test fails, saying so.
set -u
exe=$1 case_file=$2 work=$3
shift 3
rm -rf "$work"
mkdir -p "$work"
"$exe" "$case_file" --out "$work/whole" --quiet --no-plot "$@" || { echo "kill_restart: the whole run failed"; exit 1; }
"$exe" "$case_file" --out "$work/killed" --quiet --no-plot "$@" &
pid=$!
for _ in $(seq 1 1000); do
  [ -f "$work/killed/checkpoint.h5" ] && break
  sleep 0.01
done
sleep 0.5
kill -9 "$pid" 2>/dev/null
wait "$pid"
rc=$?
if [ "$rc" -ne 137 ]; then
  echo "kill_restart: the run ended (exit $rc) before it was killed; give the case more steps"
  exit 1
fi
[ -f "$work/killed/checkpoint.h5" ] || { echo "kill_restart: no checkpoint left by the killed run"; exit 1; }
# The checkpoint the kill left is part way: some steps done, not all (h5py where it is installed).
if /usr/bin/python3 -c "import h5py" 2>/dev/null; then
  done_steps=$(/usr/bin/python3 -c "import h5py,sys; print(int(h5py.File(sys.argv[1], 'r').attrs['steps_done']))" \
               "$work/killed/checkpoint.h5")
  total_steps=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps'])" "$work/whole/summary.json")
  if [ "$done_steps" -le 0 ] || [ "$done_steps" -ge "$total_steps" ]; then
    echo "kill_restart: the killed run's checkpoint holds $done_steps of $total_steps steps; expected part way"
    exit 1
  fi
  echo "kill_restart: killed after $done_steps of $total_steps steps"
fi
"$exe" "$case_file" --out "$work/killed" --restart "$work/killed" --quiet --no-plot "$@" \
  || { echo "kill_restart: the restart failed"; exit 1; }
for f in compaction_log.csv time_series.csv; do
  if ! cmp -s <(grep -v '^#' "$work/whole/$f") <(grep -v '^#' "$work/killed/$f"); then
    echo "kill_restart: $f of the restarted run differs from the whole run's"
    exit 1
  fi
done
ls "$work/killed" | grep -q '\.tmp' && { echo "kill_restart: a temporary file is left: $(ls "$work/killed")"; exit 1; }
echo "kill_restart: killed (SIGKILL), restarted, logs bitwise those of the whole run"
