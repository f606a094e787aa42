#!/usr/bin/env bash
# docs/plants.md's table and figure: the seed's law (derived without lag) flown with first-order
# lags of time constant tau on both inputs (docs/figures/seed_rotor_lag.yaml, --plant tau=...).
# Per tau, with the state read and with the spec's observer (q read): a sweep of 64 trials (g
# within +-5%, noise 1e-4 on what is read), its success rate and x's p95 steady RMS error, and
# the nominal run's largest deviation of x from its assigned linear loop; then the smallest lag,
# to the millisecond, at which the nominal 10 s run diverges, each way.
# Usage: bench/rotor_lag.sh [BUILD_DIR] [PNG]   (default build/, docs/figures/rotor_lag.png);
# prints a Markdown table, draws the figure with gnuplot.
set -euo pipefail
cd "$(dirname "$0")/.."
hofa=$PWD/${1:-build}/derive/hofa
png=${2:-docs/figures/rotor_lag.png}
spec=docs/figures/seed_rotor_lag.yaml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sweep=(--trials 64 --mismatch g=0.05 --noise 1e-4 --jobs 2)
lag() { printf "0.%03d" "$1"; }  # milliseconds as seconds

echo "| rotor lag | success, state read | x p95 | x from its loop | success, observer | x p95 | x from its loop |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
: >"$work/figure.dat"
for ms in 0 10 20 30 40 60 80 95; do
  for read in state observer; do
    options=()
    [ "$read" = observer ] && options=(--observer)
    "$hofa" sweep "$spec" --plant tau="$(lag "$ms")" "${sweep[@]}" "${options[@]}" --json "$work/$read.json" >/dev/null 2>&1
    rc=0
    "$hofa" sim "$spec" --plant tau="$(lag "$ms")" "${options[@]}" --json "$work/$read.sim.json" >/dev/null 2>&1 || rc=$?
    [ "$rc" -le 2 ] || { echo "hofa sim failed (exit $rc) at $ms ms" >&2; exit 1; }  # 2: diverged, its JSON written
  done
  /usr/bin/python3 - "$ms" "$work" <<'PY'
import json, sys
ms, work = sys.argv[1], sys.argv[2]
cells, data = [], [ms]
for read in ("state", "observer"):
    hofa = json.load(open(f"{work}/{read}.json"))["controllers"]["hofa"]
    p95 = hofa["steady_rms"]["x"]["p95"]
    run = json.load(open(f"{work}/{read}.sim.json"))
    deviation = None if "diverged_at" in run else run["outputs"]["x"]["max_deviation_from_linear"]
    cells += ["%.0f%%" % (100 * hofa["success_rate"]), "-" if p95 is None else "%.3g" % p95,
              "diverged" if deviation is None else "%.2g" % deviation]
    data += ["%g" % hofa["success_rate"], "NaN" if deviation is None else "%.17g" % deviation]
print("| %s ms | %s |" % (ms, " | ".join(cells)))
open(f"{work}/figure.dat", "a").write(" ".join(data) + "\n")
PY
done
onset() {  # the smallest lag in ms (to 200) at which the nominal run diverges, with OPTIONS
  local stable=0 diverging=200 middle
  while [ $((diverging - stable)) -gt 1 ]; do
    middle=$(((stable + diverging) / 2))
    local rc=0
    "$hofa" sim "$spec" --plant tau="$(lag "$middle")" "$@" >/dev/null 2>&1 || rc=$?
    case $rc in
      0) stable=$middle ;;
      2) diverging=$middle ;;
      *) echo "hofa sim failed (exit $rc) at $middle ms" >&2; exit 1 ;;
    esac
  done
  echo "$diverging"
}
echo
echo "The nominal run diverges from a lag of $(onset) ms with the state read, $(onset --observer) ms with the observer."
gnuplot <<GP
set terminal pngcairo size 900,420 font ',10'
set output '$png'
set multiplot layout 1,2 title "The seed's law against rotor lag (64 trials, g within 5%, noise 1e-4)"
set xlabel 'rotor lag tau [ms]'
set ylabel 'success rate [%]'
set yrange [-5:105]
plot '$work/figure.dat' using 1:(100*\$2) with linespoints title 'state read', \
     '' using 1:(100*\$4) with linespoints title 'observer (q read)'
set ylabel 'x from its assigned loop, nominal run [m]'
set logscale y
set autoscale y
plot '$work/figure.dat' using 1:3 with linespoints title 'state read', \
     '' using 1:5 with linespoints title 'observer (q read)'
unset multiplot
GP
