#!/usr/bin/env bash
# Runs a test executable built for x86-64-v4 (AVX-512) where the CPU can run it; exit 77
# (skipped) where it cannot, decided by edmd's own CPU test (include/edmd/isa_dispatch.hpp).
# Usage: run_if_v4.sh EDMD_BINARY TEST_BINARY [ARGS...]
set -euo pipefail
EDMD=${1:?usage: $0 EDMD_BINARY TEST_BINARY [ARGS...]}
TEST=${2:?usage: $0 EDMD_BINARY TEST_BINARY [ARGS...]}
shift 2
case "$(EDMD_ISA=x86-64-v4 "$EDMD" --help 2>&1 || true)" in
  *"this CPU lacks"*) echo "skip: this CPU lacks x86-64-v4"; exit 77 ;;
esac
exec "$TEST" "$@"
