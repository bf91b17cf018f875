#!/bin/sh
# Release results equal Debug results: build edmd_events in both configurations, dump the first
# K collisions (default 100000) of each test system and compare the dumps byte for byte (pairs,
# times in hexadecimal floating point, and a hash of the final state). Exit 1 on any difference.
# Built with the compiler of the release preset (Clang) unless CXX and CC name another.
#   benchmarks/compare_builds.sh [K]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
k=${1:-100000}
cxx=${CXX:-clang++}
cc=${CC:-clang}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for t in Debug Release; do
  # One directory per compiler: changing the compiler of a configured directory would reset it.
  d="$root/build/events-${cxx##*/}-$(echo "$t" | tr 'A-Z' 'a-z')"
  cmake -S "$root" -B "$d" -DCMAKE_BUILD_TYPE="$t" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" \
    -DEDMD_BUILD_TESTS=OFF -DEDMD_BUILD_BENCHMARKS=ON > /dev/null
  cmake --build "$d" -j1 --target edmd_events > /dev/null
done
status=0
for c in periodic sheared dilute-sheared; do
  "$root/build/events-${cxx##*/}-debug/benchmarks/edmd_events" --case "$c" --events "$k" > "$out/debug-$c.txt"
  "$root/build/events-${cxx##*/}-release/benchmarks/edmd_events" --case "$c" --events "$k" > "$out/release-$c.txt"
  if cmp -s "$out/debug-$c.txt" "$out/release-$c.txt"; then
    echo "$c: Debug and Release ($cxx) identical over $k collisions ($(tail -n 1 "$out/release-$c.txt" | cut -c3-))"
  else
    echo "$c: Debug and Release DIFFER:"
    cmp "$out/debug-$c.txt" "$out/release-$c.txt" || true
    status=1
  fi
done
exit $status
