#!/usr/bin/env bash
# Static analysis of the engine: clang-tidy (configuration: .clang-tidy) over engine/src and
# engine/app with the headers of engine/include, and over tests/*.cpp with the bug-finding checks
# of tests/.clang-tidy, then cppcheck (suppressions with reasons: .cppcheck-suppressions) over
# engine/. Exits non-zero on any warning of either.
#   scripts/lint.sh                  (uses 2 jobs; EDMD_LINT_JOBS overrides)
#   scripts/lint.sh --cppcheck-only  (seconds; what CI runs, clang-tidy takes ~11 min on 2 cores)
set -euo pipefail
tidy=1
if [ "${1:-}" = --cppcheck-only ]; then tidy=0; fi
cd "$(dirname "$0")/.."
jobs=${EDMD_LINT_JOBS:-2}
build=build/lint
tools="cppcheck"
[ $tidy = 1 ] && tools="run-clang-tidy clang-tidy cppcheck"
for tool in $tools; do
  command -v "$tool" >/dev/null || { echo "lint: $tool not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
done

status=0
if [ $tidy = 1 ]; then
  # A compile database of the library, the CLI and the tests.
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DEDMD_BUILD_TESTS=ON -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null

  echo "lint: clang-tidy ($(clang-tidy --version | grep -o 'version [0-9.]*'), $jobs jobs)"
  # The file regex keeps engine/src and engine/app (not the generated version.cpp); headers are
  # checked through HeaderFilterRegex in .clang-tidy. WarningsAsErrors makes a warning fail the run.
  if ! run-clang-tidy -p "$build" -j "$jobs" -quiet "$PWD/engine/(src|app)/" >"$build/clang-tidy.log" 2>&1; then
    status=1
  fi
  # The tests with their own configuration (tests/.clang-tidy, found next to each source).
  if ! run-clang-tidy -p "$build" -j "$jobs" -quiet "$PWD/tests/[^/]*\.cpp" >>"$build/clang-tidy.log" 2>&1; then
    status=1
  fi
  # Every diagnostic once (a header's warning is repeated by every file including it).
  sed -r 's/\x1b\[[0-9;]*m//g' "$build/clang-tidy.log" | grep -E '(warning|error): ' | sort -u | sed "s|$PWD/||" || true
  if [ $status -ne 0 ]; then echo "lint: clang-tidy reported problems (full log: $build/clang-tidy.log)" >&2; fi
fi

echo "lint: cppcheck ($(cppcheck --version))"
if ! cppcheck --enable=warning,style,performance,portability --std=c++20 --language=c++ \
  -I engine/include -I engine/src --inline-suppr --suppressions-list=.cppcheck-suppressions \
  --error-exitcode=1 -j "$jobs" --quiet --template='{file}:{line}: {severity}: {message} [{id}]' engine/; then
  status=1
  echo "lint: cppcheck reported problems" >&2
fi

if [ $status -eq 0 ]; then echo "lint: no warnings"; fi
exit $status
