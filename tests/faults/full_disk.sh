#!/bin/sh
# full_disk.sh SIZE DISK STALE COMMAND [ARG...]: mounts a tmpfs of SIZE (e.g. 40k) on the folder
# DISK, places a finished-looking stale file at DISK/STALE (unless STALE is "-"), runs COMMAND
# (whose outputs go under DISK) and passes only if it exits non-zero without a signal, prints
# one line on stderr naming "No space left on device", removed the stale file, and left no
# temporary file (".NAME.tmp.*") behind. Exit 77 (skipped) where a tmpfs cannot be mounted
# (mounting needs root or CAP_SYS_ADMIN).
size=$1
disk=$2
stale=$3
shift 3
mkdir -p "$disk"
umount "$disk" 2>/dev/null
if ! mount -t tmpfs -o "size=$size" tmpfs "$disk" 2>/dev/null; then
  echo "SKIP: cannot mount a tmpfs on $disk (needs root or CAP_SYS_ADMIN)"
  exit 77
fi
if [ "$stale" != "-" ]; then
  mkdir -p "$(dirname "$disk/$stale")"
  echo '{"status": "ok", "note": "from an earlier run"}' >"$disk/$stale"
fi
err=$("$@" 2>&1 >/dev/null)
rc=$?
problem=""
if [ "$rc" -eq 0 ]; then
  problem="expected a non-zero exit on a full disk; got 0"
elif [ "$rc" -gt 128 ]; then
  problem="killed by signal $((rc - 128))"
elif [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ]; then
  problem="expected one line on stderr"
else
  case "$err" in
    *"No space left on device"*) ;;
    *) problem="stderr does not name the full disk" ;;
  esac
fi
if [ -z "$problem" ] && [ "$stale" != "-" ] && [ -e "$disk/$stale" ]; then
  problem="the stale $stale is still there: the folder looks finished"
fi
temporaries=$(find "$disk" -name '.*.tmp.*')
if [ -z "$problem" ] && [ -n "$temporaries" ]; then
  problem="temporary files left behind: $temporaries"
fi
listing=$(ls -lAR "$disk")
umount "$disk"
if [ -n "$problem" ]; then
  echo "$problem (exit $rc)"
  printf 'stderr:\n%s\nfiles:\n%s\n' "$err" "$listing"
  exit 1
fi
echo "ok (exit $rc): $err"
