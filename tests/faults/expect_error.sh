#!/bin/sh
# expect_error.sh TEXT COMMAND [ARG...]: runs COMMAND and passes only if it exits non-zero (and
# not by a signal: 128 + N) and prints exactly one line on stderr, holding TEXT.
text=$1
shift
err=$("$@" 2>&1 >/dev/null)
rc=$?
if [ "$rc" -eq 0 ]; then
  echo "expected a non-zero exit; got 0 (stderr: $err)"
  exit 1
fi
if [ "$rc" -gt 128 ]; then
  echo "killed by signal $((rc - 128)) (stderr: $err)"
  exit 1
fi
lines=$(printf '%s\n' "$err" | wc -l)
if [ "$lines" -ne 1 ]; then
  echo "expected one line on stderr; got $lines:"
  printf '%s\n' "$err"
  exit 1
fi
case "$err" in
  *"$text"*) echo "ok (exit $rc): $err" ;;
  *)
    echo "stderr does not hold '$text': $err"
    exit 1
    ;;
esac
