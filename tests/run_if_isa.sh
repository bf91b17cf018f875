#!/usr/bin/env bash
# Runs a test executable built for an instruction-set level (x86-64-v3: AVX2, x86-64-v4: AVX-512)
# where the CPU can run it; exit 77 (skipped) where it cannot, decided by edmd's own CPU test
# (include/edmd/isa_dispatch.hpp).
# Usage: run_if_isa.sh LEVEL EDMD_BINARY TEST_BINARY [ARGS...]
set -euo pipefail
LEVEL=${1:?usage: $0 LEVEL EDMD_BINARY TEST_BINARY [ARGS...]}
EDMD=${2:?usage: $0 LEVEL EDMD_BINARY TEST_BINARY [ARGS...]}
TEST=${3:?usage: $0 LEVEL EDMD_BINARY TEST_BINARY [ARGS...]}
shift 3
case "$(EDMD_ISA=$LEVEL "$EDMD" --help 2>&1 || true)" in
  *"this CPU lacks"*) echo "skip: this CPU lacks $LEVEL"; exit 77 ;;
esac
exec "$TEST" "$@"
