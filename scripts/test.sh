#!/usr/bin/env bash
# The test command: dependencies, build, every engine test (ctest), the unit tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer, cppcheck over the engine, the install-and-use
# test, the quick workflow with its checks, and (as root, which it needs for apt-get and the
# daemons) the quick workflow on a real single-node SLURM cluster. EDMD_TEST_SLURM=0 skips the
# latter.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
ctest --preset release
cmake --preset asan >/dev/null
cmake --build --preset asan -j2
ctest --preset asan
./scripts/lint.sh --cppcheck-only
./scripts/test-install.sh
if [ -x workflow/tests/test_workflow.sh ]; then
  workflow/tests/test_workflow.sh
fi
if [ "${EDMD_TEST_SLURM:-1}" != 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    tests/slurm/test_slurm_workflow.sh
  else
    echo "SLURM test skipped: it needs root (apt-get, munged/slurmctld/slurmd); run tests/slurm/test_slurm_workflow.sh as root"
  fi
fi
