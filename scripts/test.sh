#!/usr/bin/env bash
# Runs the whole test suite: the Release build (scripts/setup.sh makes it)
# and a build with AddressSanitizer + UndefinedBehaviorSanitizer (C++ only:
# an instrumented extension cannot load into an uninstrumented Python).
# Both suites run whatever the first one says, and both are reported; the
# script fails if either does.
set -uo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash scripts/setup.sh || exit 1
echo "== tests: Release build"
ctest --test-dir build --output-on-failure -j "$jobs"
release=$?

echo "== tests: AddressSanitizer + UndefinedBehaviorSanitizer build"
sanitize=1
if cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASPLMI_SANITIZE=ON -DGRASPLMI_BUILD_BENCH=OFF \
     -DGRASPLMI_BUILD_PYTHON=OFF -DGRASPLMI_BUILD_EXAMPLES=OFF > /dev/null &&
   cmake --build build-sanitize -j "$jobs"; then
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize --output-on-failure -j "$jobs"
  sanitize=$?
fi

echo "== summary: Release $([ $release -eq 0 ] && echo passed || echo FAILED)," \
     "sanitizers $([ $sanitize -eq 0 ] && echo passed || echo FAILED)"
[ $release -eq 0 ] && [ $sanitize -eq 0 ]
