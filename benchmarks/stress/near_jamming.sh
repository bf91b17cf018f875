#!/usr/bin/env bash
# Near-jamming stress test (issue 7): Lubachevsky-Stillinger compression to nu = 0.63 and
# shear there at e = 0.92 (relax 10, timeout 900) and e = 0.70 (relax 2, timeout 600), box
# 10x10x20, N = 2406.
# 'compress' times the compression alone (no relaxation, 1 collision per particle); 'fast' and
# 'fast10' compress at --compression-rate 1 and 10, looking for the 'compression jammed'
# diagnosis. Logs and run files in $OUT (default /tmp/edmd-stress); results in RESULTS.md.
#   benchmarks/stress/near_jamming.sh [CASE...]     cases: compress e0.92 e0.70 fast fast10
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cases=${*:-compress e0.92 e0.70 fast fast10}
common=(--nu 0.63 --box 10,10,20 --seed 1 --observe tcoll,rdf,profile --no-checkpoint)
for c in $cases; do
  case $c in
    e0.92) "$here/bounded_run.sh" jam_e0.92_nu0.63 900 "${common[@]}" --e 0.92 --relax 10 --collisions-per-particle 2000 ;;
    e0.70) "$here/bounded_run.sh" jam_e0.70_nu0.63 600 "${common[@]}" --e 0.70 --relax 2 --collisions-per-particle 2000 ;;
    compress) "$here/bounded_run.sh" jam_compress_nu0.63 300 "${common[@]}" --e 0.92 --relax 0 --collisions-per-particle 1 ;;
    fast)  "$here/bounded_run.sh" jam_fast_nu0.63 300 "${common[@]}" --e 0.92 --relax 1 --collisions-per-particle 100 --compression-rate 1 ;;
    fast10) "$here/bounded_run.sh" jam_fast10_nu0.63 300 "${common[@]}" --e 0.92 --relax 0 --collisions-per-particle 10 --compression-rate 10 ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done
