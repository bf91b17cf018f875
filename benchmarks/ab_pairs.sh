#!/bin/bash
# Two engines compared at the same time: A on core 0 and B on core 1, then the cores swapped;
# each run `BENCH --repeat 1 --cpp CPP --case CASE` of edmd_bench. Both runs of a half see the same
# phase of a machine whose speed drifts (on the 2-vCPU EPYC of the README by 10-30% within an
# hour), and the swap cancels a difference between the cores: the geometric mean of the two B/A
# ratios of a round is the comparison. A/A (the same binary twice) shows the round-to-round
# scatter of the machine.
#   benchmarks/ab_pairs.sh [-r ROUNDS] [-p CPP] CASE "BENCH_A [ARGS]" "BENCH_B [ARGS]"
#   e.g. benchmarks/ab_pairs.sh -r 3 "elastic periodic nu=0.40" /tmp/old/edmd_bench-x86-64-v4 \
#          build/bench/benchmarks/edmd_bench-x86-64-v4
# Prints per round the M collisions/s (CPU) of A and B on cores 0 and 1, the ratios and their
# geometric mean.
set -eu
rounds=3
cpp=200
while getopts "r:p:" o; do
  case $o in
    r) rounds=$OPTARG ;;
    p) cpp=$OPTARG ;;
    *) echo "usage: $0 [-r ROUNDS] [-p CPP] CASE BENCH_A BENCH_B" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
if [ $# -ne 3 ]; then
  echo "usage: $0 [-r ROUNDS] [-p CPP] CASE BENCH_A BENCH_B" >&2
  exit 2
fi
case_name=$1
read -r -a bench_a <<< "$2"
read -r -a bench_b <<< "$3"
command -v taskset > /dev/null || { echo "ab_pairs: taskset (util-linux) is needed" >&2; exit 2; }
[ "$(nproc)" -ge 2 ] || { echo "ab_pairs: needs two cores" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# rate FILE: the CPU rate column of the case's row.
rate() {
  local r
  r=$(awk -F'|' '/^\| (sheared|elastic)/ {gsub(/ /, "", $4); print $4; exit}' "$1")
  [ -n "$r" ] || { echo "ab_pairs: no result for case '$case_name' in:" >&2; cat "$1" >&2; exit 1; }
  echo "$r"
}
# half CORE_A CORE_B: A and B at the same time.
half() {
  taskset -c "$1" "${bench_a[@]}" --repeat 1 --cpp "$cpp" --case "$case_name" > "$out/a" 2>&1 &
  local pid=$!
  taskset -c "$2" "${bench_b[@]}" --repeat 1 --cpp "$cpp" --case "$case_name" > "$out/b" 2>&1
  wait "$pid"
}

echo "case '$case_name', $cpp collisions per particle timed; M collisions/s (CPU)"
for r in $(seq "$rounds"); do
  half 0 1
  a0=$(rate "$out/a"); b1=$(rate "$out/b")
  half 1 0
  a1=$(rate "$out/a"); b0=$(rate "$out/b")
  echo "$r $a0 $a1 $b0 $b1" | awk '{
    r1 = $5 / $2; r2 = $4 / $3
    printf "round %d: A %s (core 0) %s (core 1), B %s (core 0) %s (core 1); B/A %.3f %.3f, geometric mean %.4f\n",
           $1, $2, $3, $4, $5, r1, r2, sqrt(r1 * r2)
  }'
done
