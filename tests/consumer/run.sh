#!/usr/bin/env bash
# The consumer test: install hofa into a temporary prefix, build this project against it
# with find_package(hofa), run it, edit the spec, and check that the next build re-derives;
# then the C-only project of tests/consumer_c (the float C law).
# Usage: run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
mkdir "$work/project"
cp "$source/tests/consumer/CMakeLists.txt" "$source/tests/consumer/main.cpp" "$work/project/"
cp "$source/models/planar_quadrotor.yaml" "$work/project/"
cmake -S "$work/project" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/flight" | tee "$work/first.txt"
header="$work/build/quadrotor_law_generated/planar_quadrotor/planar_quadrotor.h"
grep -q "kDefaultGains\[\] = {1296.0, 864.0, 216.0, 24.0" "$header"
# Edit the spec: other poles for x. The next build must re-derive.
sed -i 's|characteristic: (s+6)^4, transfer: 36/(s+6)^2|characteristic: (s+5)^4, transfer: 25/(s+5)^2|' \
  "$work/project/planar_quadrotor.yaml"
cmake --build "$work/build" >"$work/rebuild.log"
grep -q "hofa: deriving planar_quadrotor" "$work/rebuild.log"
grep -q "kDefaultGains\[\] = {625.0, 500.0, 150.0, 20.0" "$header"  # (s+5)^4
"$work/build/flight" | tee "$work/second.txt"
if cmp -s "$work/first.txt" "$work/second.txt"; then echo "the edited spec changed nothing" >&2; exit 1; fi
# The C target from the installed package: a C-only project builds the float law and runs it.
mkdir "$work/project_c"
cp "$source/tests/consumer_c/CMakeLists.txt" "$source/tests/consumer_c/main.c" "$source/models/planar_quadrotor.yaml" \
  "$work/project_c/"
cmake -S "$work/project_c" -B "$work/build_c" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build_c" >/dev/null
"$work/build_c/controller" | tee "$work/c.txt"
grep -q "^u at rest: u1 = 17.8000, u2 = " "$work/c.txt"
echo "consumer: installed package, hofa_add_controller (C++ and C), hofa::runtime and re-derivation all work"
