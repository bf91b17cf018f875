#!/usr/bin/env bash
# Strong-inelasticity stress test (issue 7): e = 0.5 and e = 0.3 at nu = 0.55 (box 10x10x20,
# N = 2101), short relaxation (5 strain units), each bounded by timeout 240; then the TC model
# (--tc-time) at several values with --observe tcoll (tc_elastic_fraction).
# Logs and run files in $OUT (default /tmp/edmd-stress); results in RESULTS.md.
#   benchmarks/stress/inelastic.sh [CASE...]     default: the cases of RESULTS.md
#   (CASE = e<E>[_tc<TC>], or e0.3_from_tc1e-6: e = 0.3 without TC from the tc = 1e-6 steady state)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cases=${*:-e0.5 e0.3 e0.5_tc1e-5 e0.5_tc1e-4 e0.5_tc1e-3 e0.3_tc1e-7 e0.3_tc1e-6 e0.3_tc1e-5 e0.3_tc1e-4 e0.3_tc1e-3 e0.3_from_tc1e-6}
common=(--nu 0.55 --box 10,10,20 --seed 1 --relax 5 --collisions-per-particle 20000
        --observe tcoll,profile --no-checkpoint)
for c in $cases; do
  if [[ $c == e0.3_from_tc1e-6 ]]; then
    # TC off again, continuing from the TC steady state (run e0.3_tc1e-6 first).
    "$here/bounded_run.sh" "inel_$c" 240 "${common[@]}" --e 0.3 --from "${OUT:-/tmp/edmd-stress}/inel_e0.3_tc1e-6.h5"
    continue
  fi
  e=${c#e}; e=${e%%_*}
  tc=0
  [[ $c == *_tc* ]] && tc=${c##*_tc}
  "$here/bounded_run.sh" "inel_$c" 240 "${common[@]}" --e "$e" --tc-time "$tc"
done
