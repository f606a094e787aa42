#!/usr/bin/env bash
# The tuning loop's latencies (issue: a gain edit answers without compiling, a new model compiles
# in a fraction of the Eigen header's time): the whole `hofa sim SPEC --duration 1`, for the
# seed and the 6-DOF, on an empty cache (cold), cached, after a gain edit and after a reference
# edit, with a loop's design given on the command line (--characteristic, --bandwidth: no edit),
# beside compiling an empty unit that includes <Eigen/Core> with the old law's flags; and the
# bicopter's mission cached and after a waypoint edit.
# Medians of 5 rounds, the measurements interleaved within each round.
# Usage: bench/jit_latency.sh [BUILD_DIR]   (default build/); prints a Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
hofa=$PWD/$build/derive/hofa
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
eigen=$(pkg-config --cflags-only-I eigen3 | sed 's/^-I//; s/ *$//')
echo '#include <Eigen/Core>' >"$work/empty.cc"

now() { date +%s.%N; }
# seconds COMMAND...: the wall time of one run, its output discarded (its stderr kept in
# $work/stderr, for expect).
seconds() {
  local start end
  start=$(now)
  "$@" >/dev/null 2>"$work/stderr"
  end=$(now)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.4f\n", b - a }'
}
# expect TEXT: the last timed run said TEXT on stderr (it was the case it is timed as).
expect() { grep -qF "$1" "$work/stderr" || { echo "jit_latency: expected '$1', got: $(cat "$work/stderr")" >&2; exit 1; }; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

declare -A gain=(
  [planar_quadrotor]='s|characteristic: (s+6)^4, transfer: 36/(s+6)^2|characteristic: (s+5)^4, transfer: 25/(s+5)^2|'
  [quadrotor_6dof]='s|x: {characteristic: (s+3)^4|x: {characteristic: (s+4)^4|')
declare -A override=(
  [planar_quadrotor]='--characteristic x=(s+5)^2*(s+6)^2'
  [quadrotor_6dof]='--bandwidth x=4')
declare -A reference=([planar_quadrotor]='reference: sin(t)' [quadrotor_6dof]='reference: sin(0\.5\*t)')
models=(planar_quadrotor quadrotor_6dof)
for round in 1 2 3 4 5; do
  seconds "${CXX:-c++}" -std=c++17 -O2 -shared -fPIC -isystem "$eigen" -o "$work/empty.so" "$work/empty.cc" >>"$work/eigen"
  for model in "${models[@]}"; do
    dir=$work/$model
    mkdir -p "$dir"
    cp "models/$model.yaml" "$dir/$model.yaml"
    rm -rf "$dir/cache"
    export HOFA_CACHE_DIR=$dir/cache
    seconds "$hofa" sim "$dir/$model.yaml" --duration 1 >>"$work/$model.cold"
    # The compile step alone, as a second cold run's stderr reports it.
    rm -rf "$dir/cache"
    "$hofa" sim "$dir/$model.yaml" --duration 1 2>&1 >/dev/null | sed -n 's/^hofa: compiled law .* in \([0-9.e-]*\) s$/\1/p' \
      >>"$work/$model.compile"
    seconds "$hofa" sim "$dir/$model.yaml" --duration 1 >>"$work/$model.cached"
    # shellcheck disable=SC2086  # the option and its value, split
    seconds "$hofa" sim "$dir/$model.yaml" --duration 1 ${override[$model]} >>"$work/$model.override"
    expect "hofa: law from cache "
    edit() {  # edit SED_SCRIPT: applies it to the spec, which must change
      cp "$dir/$model.yaml" "$dir/before.yaml"
      sed -i "$1" "$dir/$model.yaml"
      ! cmp -s "$dir/$model.yaml" "$dir/before.yaml" || { echo "jit_latency: $1 changed nothing" >&2; exit 1; }
    }
    edit "${gain[$model]}"
    seconds "$hofa" sim "$dir/$model.yaml" --duration 1 >>"$work/$model.gain"
    expect "hofa: law from cache "
    # A reference no earlier round used: its unit is compiled, the law's code comes from the cache.
    edit "s|${reference[$model]}|& + 0.0$round|"
    seconds "$hofa" sim "$dir/$model.yaml" --duration 1 >>"$work/$model.reference"
    expect "(the references; the code from cache)"
  done
  # A mission's waypoint moved (a value no earlier round used): the path is data, nothing compiles.
  dir=$work/mission
  mkdir -p "$dir"
  cp models/bicopter_mission.yaml "$dir/mission.yaml"
  export HOFA_CACHE_DIR=$dir/cache
  "$hofa" sim "$dir/mission.yaml" --duration 1 >/dev/null 2>&1  # compiled once (the first round) or cached
  seconds "$hofa" sim "$dir/mission.yaml" --duration 1 >>"$work/mission.cached"
  cp "$dir/mission.yaml" "$dir/before.yaml"
  sed -i "s|- {t: 4, x: 2, z: 1.5}|- {t: 4, x: 2.0$round, z: 1.5}|" "$dir/mission.yaml"
  ! cmp -s "$dir/mission.yaml" "$dir/before.yaml" || { echo "jit_latency: the waypoint edit changed nothing" >&2; exit 1; }
  seconds "$hofa" sim "$dir/mission.yaml" --duration 1 >>"$work/mission.waypoint"
  expect "hofa: law from cache "
  cp "$dir/before.yaml" "$dir/mission.yaml"
done

e=$(median <"$work/eigen")
printf '| model | cold: the whole run (its compile step) | cached | gain edit | design option | reference edit | `#include <Eigen/Core>` alone |\n'
printf '| --- | --- | --- | --- | --- | --- | --- |\n'
for model in "${models[@]}"; do
  cold=$(median <"$work/$model.cold") cached=$(median <"$work/$model.cached") compile=$(median <"$work/$model.compile")
  g=$(median <"$work/$model.gain") o=$(median <"$work/$model.override") r=$(median <"$work/$model.reference")
  awk -v m="$model" -v c="$cold" -v p="$compile" -v k="$cached" -v g="$g" -v o="$o" -v r="$r" -v e="$e" 'BEGIN {
    printf "| %s | %.3f s, %.2fx Eigen (%.3f s, %.2fx) | %.3f s | %.3f s, %.2fx cached | %.3f s, %.2fx cached | %.3f s, %.2fx Eigen | %.3f s |\n",
           m, c, c / e, p, p / e, k, g, g / k, o, o / k, r, r / e, e }'
done
k=$(median <"$work/mission.cached") w=$(median <"$work/mission.waypoint")
printf '\n| mission | cached | waypoint edit |\n| --- | --- | --- |\n'
awk -v k="$k" -v w="$w" 'BEGIN { printf "| bicopter_mission | %.3f s | %.3f s, %.2fx cached |\n", k, w, w / k }'
