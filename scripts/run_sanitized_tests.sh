#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
# Set for the build too: gtest_discover_tests runs the test executables at build time.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# -O1 -g1 (line tables): the sanitizers' reports keep their lines, and the instrumented build of the
# generated laws takes half the time or less that -O2 -g does.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHOFA_SANITIZE=ON -DHOFA_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DHOFA_BUILD_PYTHON=OFF >/dev/null  # an instrumented module needs the sanitizers preloaded into Python
cmake --build build-asan -j "$(nproc)"
ctest --test-dir build-asan --output-on-failure --no-tests=error -j "$(nproc)"
