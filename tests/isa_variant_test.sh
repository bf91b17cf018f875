#!/usr/bin/env bash
# The x86-64-v4 (AVX-512) and x86-64-v3 (AVX2) builds of the engine against the baseline build
# (engine/CMakeLists.txt, include/edmd/isa_dispatch.hpp):
#   1. their machine code holds no fused multiply-add (the compiler may form them even under
#      -ffp-contract=off, e.g. from complex products; one would change the bits of a result);
#   2. for each level the CPU has: the same runs (sheared with every observer, elastic periodic)
#      give the same files bit for bit under EDMD_ISA=x86-64 and EDMD_ISA=<level> (only the
#      recorded build and the wall times differ), and `edmd` picks the best level by itself;
#   3. a bad EDMD_ISA is a one-line error with exit status 2 and no output.
# Exit 77 (skipped) for part 2 only when the CPU lacks both levels; parts 1 and 3 always run.
# Usage: isa_variant_test.sh EDMD_BINARY EDMD_V4_BINARY EDMD_V3_BINARY
set -euo pipefail
EDMD=${1:?usage: $0 EDMD_BINARY EDMD_V4_BINARY EDMD_V3_BINARY}
V4=${2:?usage: $0 EDMD_BINARY EDMD_V4_BINARY EDMD_V3_BINARY}
V3=${3:?usage: $0 EDMD_BINARY EDMD_V4_BINARY EDMD_V3_BINARY}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. No FMA instruction (VEX or EVEX, scalar or packed) anywhere in the variants' own code.
for bin in "$V4" "$V3"; do
  fma=$(objdump -d --no-show-raw-insn "$bin" | grep -cE $'\tvf(n)?m(add|sub|addsub|subadd)[0-9]{3}' || true)
  [ "$fma" = "0" ] || fail "$fma fused multiply-add instructions in $bin"
  echo "ok: no fused multiply-add in $(basename "$bin")"
done

# 3. Bad selections.
for bad in foo x86-64-v9 x86-64-v2; do
  set +e
  msg=$(cd "$W" && EDMD_ISA=$bad "$EDMD" run --nu 0.3 --e 0.9 --collisions-per-particle 1 --out bad.h5 2>&1)
  rc=$?
  set -e
  [ "$rc" = "2" ] || fail "EDMD_ISA=$bad: exit $rc, expected 2"
  [ "$(printf '%s\n' "$msg" | wc -l)" = "1" ] || fail "EDMD_ISA=$bad: not a one-line message: $msg"
  [ ! -e "$W/bad.h5" ] || fail "EDMD_ISA=$bad left an output file"
done
echo "ok: bad EDMD_ISA refused"

# 2. Same bits, for each level the CPU can run (decided by edmd's own test, isa_dispatch.hpp).
levels=()
for level in x86-64-v4 x86-64-v3; do
  if probe=$(EDMD_ISA=$level "$EDMD" --help 2>&1 >/dev/null); then
    levels+=("$level")
  else
    case $probe in
      *"this CPU lacks"*) echo "skip: this CPU lacks $level" ;;
      *) fail "EDMD_ISA=$level edmd --help: $probe" ;;
    esac
  fi
done
[ ${#levels[@]} -gt 0 ] || { echo "skip: this CPU lacks x86-64-v3 and x86-64-v4 (the baseline runs everywhere; nothing to compare)"; exit 77; }
best=${levels[0]}  # the first the CPU has, in the order auto tries them
isa_of() { h5dump -a /parameters/engine_isa "$1" | sed -n 's/.*(0): "\(.*\)".*/\1/p'; }
# Everything but the recorded build and the wall-clock diagnostics must agree.
same() {
  local out
  out=$(h5diff -c "$1" "$2" | grep -vE 'engine_isa|wall_seconds|collisions_per_second|^[0-9]+ differences? found$' || true)
  [ -z "$out" ] || { printf '%s\n' "$out" | head -20 >&2; return 1; }
}
run_all() {
  local name=$1
  shift
  mkdir -p "$W/base" "$W/auto"
  (cd "$W/base" && EDMD_ISA=x86-64 "$EDMD" run "$@" --out "$name.h5" --quiet --no-checkpoint)
  (cd "$W/auto" && env -u EDMD_ISA "$EDMD" run "$@" --out "$name.h5" --quiet --no-checkpoint)
  [ "$(isa_of "$W/base/$name.h5")" = "x86-64" ] || fail "$name: EDMD_ISA=x86-64 did not run the baseline"
  [ "$(isa_of "$W/auto/$name.h5")" = "$best" ] || fail "$name: edmd did not pick the $best build by itself"
  for level in "${levels[@]}"; do
    mkdir -p "$W/$level"
    (cd "$W/$level" && EDMD_ISA=$level "$EDMD" run "$@" --out "$name.h5" --quiet --no-checkpoint)
    [ "$(isa_of "$W/$level/$name.h5")" = "$level" ] || fail "$name: EDMD_ISA=$level did not run the $level build"
    same "$W/base/$name.h5" "$W/$level/$name.h5" || fail "$name: the $level build differs from the baseline"
    echo "ok: $name bit for bit ($level)"
  done
}
run_all sheared --nu 0.45 --e 0.80 --box 8,6,10 --relax 3 --collisions-per-particle 60 \
  --observe cn,tcoll,rdf,corr,profile
run_all elastic --nu 0.50 --e 1 --shear-rate 0 --box 8,8,8 --relax 2 --collisions-per-particle 60
