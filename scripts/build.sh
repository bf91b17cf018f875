#!/usr/bin/env bash
# Configures and builds the Release preset (engine, CLI, tests).
set -euo pipefail
cd "$(dirname "$0")/.."
# A build directory configured with another compiler (GCC, before the presets chose Clang):
# CMake would wipe its cache on the compiler change and drop the preset's variables with it for
# that one configure, so start it afresh instead.
cache=build/release/CMakeCache.txt
if [ -f "$cache" ] && ! grep -Eq '^CMAKE_CXX_COMPILER:[A-Z]+=(.*/)?clang\+\+(-[0-9]+)?$' "$cache"; then
  echo "build.sh: build/release was configured with $(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$cache"); reconfiguring with the preset's clang++" >&2
  cmake --fresh --preset release >/dev/null
else
  cmake --preset release >/dev/null
fi
cmake --build --preset release -j "$(nproc)"
