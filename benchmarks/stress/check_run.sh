#!/usr/bin/env bash
# Wrapper: benchmarks/stress/check_run.sh RUN.h5  (see check_run.py)
exec python3 "$(cd "$(dirname "$0")" && pwd)/check_run.py" "$@"
