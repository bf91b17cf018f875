#!/usr/bin/env bash
# One bounded edmd run with its diagnosis (issue 7, numerical stress tests).
#
#   benchmarks/stress/bounded_run.sh NAME SECONDS EDMD-RUN-ARGS...     (without --out)
#
# Runs `edmd run ARGS --out $OUT/NAME.h5` under `timeout -k 30 SECONDS` and /usr/bin/time, and
# writes $OUT/NAME.log: the command, the engine's messages prefixed with the elapsed wall time
# (progress lines thinned to the first of each phase and every 10th), wall/CPU time, the exit
# code and what it means, and for a finished run the `edmd summary`, the /diagnostics counters
# and the checks of check_run.py. OUT defaults to /tmp/edmd-stress.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
E=${EDMD:-$root/build/release/engine/edmd}
name=$1; secs=$2; shift 2
out=${OUT:-/tmp/edmd-stress}; mkdir -p "$out"
f=$out/$name.h5; log=$out/$name.log
rm -f "$f"
cmd=("$E" run "$@" --out "$f")
echo "\$ timeout -k 30 $secs ${cmd[*]}" | tee "$log"
/usr/bin/time -f "time: wall %e s  user %U s  sys %S s  maxrss %M kB" \
  timeout -k 30 "$secs" "${cmd[@]}" 2>&1 | awk -v t0="$(date +%s)" '
  / s left$/ { if ($2 == ph && n++ % 10) next; if ($2 != ph) { ph = $2; n = 1 } }
  { printf "[+%4ds] %s\n", systime() - t0, $0; fflush() }' | tee -a "$log"
rc=${PIPESTATUS[0]}
case $rc in
  0) what="finished" ;;
  1) what="runtime failure reported by the engine (e.g. inelastic collapse, compression jammed)" ;;
  2) what="bad input" ;;
  124|143) what="timed out after $secs s (SIGTERM)" ;;
  137) what="killed after $secs + 30 s (did not stop on SIGTERM)" ;;
  *) what="other" ;;
esac
echo "exit code $rc: $what" | tee -a "$log"
if [ "$rc" -eq 0 ] && [ -f "$f" ]; then
  echo "--- edmd summary" | tee -a "$log"
  "$E" summary "$f" | tee -a "$log"
  echo "--- diagnostics" | tee -a "$log"
  h5dump -A -g /diagnostics "$f" | awk '/^   GROUP/ {g=$2"/"} /ATTRIBUTE/ {a=$2} /\(0\):/ {print g a, $2}' | tr -d '"' | tee -a "$log"
  echo "--- checks" | tee -a "$log"
  python3 "$here/check_run.py" "$f" | tee -a "$log"
fi
exit 0
