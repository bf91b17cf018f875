#!/usr/bin/env bash
# The x86-64-v4 build of the engine against the baseline build (engine/CMakeLists.txt,
# include/edmd/isa_dispatch.hpp):
#   1. its machine code holds no fused multiply-add (the compiler may form them even under
#      -ffp-contract=off, e.g. from complex products; one would change the bits of a result);
#   2. on a CPU that has x86-64-v4: the same runs (sheared with every observer, elastic periodic)
#      give the same files bit for bit under EDMD_ISA=x86-64 and EDMD_ISA=x86-64-v4 (only the
#      recorded build and the wall times differ), and `edmd` picks the v4 build by itself;
#   3. a bad EDMD_ISA is a one-line error with exit status 2 and no output.
# Exit 77 (skipped) for part 2 only when the CPU lacks x86-64-v4; parts 1 and 3 always run.
# Usage: isa_variant_test.sh EDMD_BINARY EDMD_V4_BINARY
set -euo pipefail
EDMD=${1:?usage: $0 EDMD_BINARY EDMD_V4_BINARY}
V4=${2:?usage: $0 EDMD_BINARY EDMD_V4_BINARY}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. No FMA instruction (VEX or EVEX, scalar or packed) anywhere in the v4 binary's own code.
fma=$(objdump -d --no-show-raw-insn "$V4" | grep -cE $'\tvf(n)?m(add|sub|addsub|subadd)[0-9]{3}' || true)
[ "$fma" = "0" ] || fail "$fma fused multiply-add instructions in $V4"
echo "ok: no fused multiply-add in $(basename "$V4")"

# 3. Bad selections.
for bad in foo x86-64-v9; do
  set +e
  msg=$(cd "$W" && EDMD_ISA=$bad "$EDMD" run --nu 0.3 --e 0.9 --collisions-per-particle 1 --out bad.h5 2>&1)
  rc=$?
  set -e
  [ "$rc" = "2" ] || fail "EDMD_ISA=$bad: exit $rc, expected 2"
  [ "$(printf '%s\n' "$msg" | wc -l)" = "1" ] || fail "EDMD_ISA=$bad: not a one-line message: $msg"
  [ ! -e "$W/bad.h5" ] || fail "EDMD_ISA=$bad left an output file"
done
echo "ok: bad EDMD_ISA refused"

# 2. Same bits.
# Whether the CPU can run the v4 build, decided by edmd's own test (isa_dispatch.hpp).
if ! probe=$(EDMD_ISA=x86-64-v4 "$EDMD" --help 2>&1 >/dev/null); then
  case $probe in
    *"this CPU lacks"*) echo "skip: this CPU lacks x86-64-v4 (the baseline runs everywhere; nothing to compare)"; exit 77 ;;
    *) fail "EDMD_ISA=x86-64-v4 edmd --help: $probe" ;;
  esac
fi
isa_of() { h5dump -a /parameters/engine_isa "$1" | sed -n 's/.*(0): "\(.*\)".*/\1/p'; }
# Everything but the recorded build and the wall-clock diagnostics must agree.
same() {
  local out
  out=$(h5diff -c "$1" "$2" | grep -vE 'engine_isa|wall_seconds|collisions_per_second|^[0-9]+ differences? found$' || true)
  [ -z "$out" ] || { printf '%s\n' "$out" | head -20 >&2; return 1; }
}
run_both() {
  local name=$1
  shift
  mkdir -p "$W/base" "$W/v4" "$W/auto"
  (cd "$W/base" && EDMD_ISA=x86-64 "$EDMD" run "$@" --out "$name.h5" --quiet --no-checkpoint)
  (cd "$W/v4" && EDMD_ISA=x86-64-v4 "$EDMD" run "$@" --out "$name.h5" --quiet --no-checkpoint)
  (cd "$W/auto" && env -u EDMD_ISA "$EDMD" run "$@" --out "$name.h5" --quiet --no-checkpoint)
  [ "$(isa_of "$W/base/$name.h5")" = "x86-64" ] || fail "$name: EDMD_ISA=x86-64 did not run the baseline"
  [ "$(isa_of "$W/v4/$name.h5")" = "x86-64-v4" ] || fail "$name: EDMD_ISA=x86-64-v4 did not run the v4 build"
  [ "$(isa_of "$W/auto/$name.h5")" = "x86-64-v4" ] || fail "$name: edmd did not pick the v4 build by itself"
  same "$W/base/$name.h5" "$W/v4/$name.h5" || fail "$name: the v4 build differs from the baseline"
  echo "ok: $name bit for bit"
}
run_both sheared --nu 0.45 --e 0.80 --box 8,6,10 --relax 3 --collisions-per-particle 60 \
  --observe cn,tcoll,rdf,corr,profile
run_both elastic --nu 0.50 --e 1 --shear-rate 0 --box 8,8,8 --relax 2 --collisions-per-particle 60
