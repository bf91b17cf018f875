#!/usr/bin/env bash
# Long-run stress test (issue 7): 10^9 production collisions at a dense sheared state point,
# then the checks of check_run.sh (no NaN, no overlap > 1e-9 sigma in the final configuration,
# S*gammadot = Gamma within errors, collisions/s).
#
#   benchmarks/stress/long_runs.sh E NU [COLLISIONS] [RELAX]
#   e.g. benchmarks/stress/long_runs.sh 0.92 0.58          # 1e9 collisions, relax 20
#
# Box 20x10x40, gammadot = 1, seed 1, --observe profile (uniformity verdict).
# Output: $OUT/long_e<E>_nu<NU>.h5 and .log (OUT defaults to /tmp/edmd-stress).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
E=${EDMD:-$root/build/release/engine/edmd}
e=$1; nu=$2; ncoll=${3:-1e9}; relax=${4:-20}
out=${OUT:-/tmp/edmd-stress}; mkdir -p "$out"
f=$out/long_e${e}_nu${nu}.h5
# N is fixed by nu and the box: N = round(nu V / (pi/6)).
N=$(python3 -c "import math; print(round($nu*20*10*40/(math.pi/6)))")
C=$(python3 -c "print(2*$ncoll/$N)")
echo "N = $N, --collisions-per-particle $C (= 2*$ncoll/N)"
cmd=("$E" run --nu "$nu" --e "$e" --box 20,10,40 --shear-rate 1 --seed 1 --relax "$relax"
     --collisions-per-particle "$C" --observe profile --out "$f")
echo "${cmd[*]}" | tee "$out/long_e${e}_nu${nu}.log"
set +e
/usr/bin/time -f "wall %e s  user %U s  sys %S s  maxrss %M kB" "${cmd[@]}" 2>&1 \
  | grep -v ' s left$' | tee -a "$out/long_e${e}_nu${nu}.log"
rc=${PIPESTATUS[0]}
set -e
echo "exit code $rc" | tee -a "$out/long_e${e}_nu${nu}.log"
[ "$rc" -eq 0 ] || exit "$rc"
"$here/check_run.sh" "$f" | tee -a "$out/long_e${e}_nu${nu}.log"
