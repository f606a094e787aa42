#!/usr/bin/env bash
# docs/design.md's allocation figure and table: the bicopter on rotors of 0..FMAX N along tanh
# steps (docs/figures/bicopter_tight.yaml, its fmax rewritten), flown by the allocated law and by
# the saturated law clipped behind it (--limits saturate). Per FMAX and way: a sweep of 64 trials
# (every parameter the dynamics read within +-5%, noise 1e-4 on the state read), its success rate
# and x's and z's p95 steady RMS error, and the share of samples at which the x loop lost
# authority (the sweep's mean).
# Usage: bench/allocation.sh [BUILD_DIR] [PNG]   (default build/, docs/figures/allocation.png);
# prints a Markdown table, draws the figure with gnuplot.
set -euo pipefail
cd "$(dirname "$0")/.."
hofa=$PWD/${1:-build}/derive/hofa
png=${2:-docs/figures/allocation.png}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sweep=(--trials 64 --mismatch 0.05 --noise 1e-4 --jobs 2)

echo "| rotors | success, allocated | x p95 | z p95 | x without authority | success, clipped | x p95 | z p95 | every loop without authority |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
: >"$work/figure.dat"
for fmax in 6.5 6.75 7 7.25 7.5 7.75 8 9 10; do
  sed "s/fmax: 7}/fmax: $fmax}/" docs/figures/bicopter_tight.yaml >"$work/bicopter_$fmax.yaml"
  grep -q "fmax: $fmax}" "$work/bicopter_$fmax.yaml"
  for way in allocate saturate; do
    "$hofa" sweep "$work/bicopter_$fmax.yaml" "${sweep[@]}" --limits "$way" --json "$work/$way.json" >/dev/null 2>&1
  done
  /usr/bin/python3 - "$fmax" "$work" <<'PY'
import json, sys
fmax, work = sys.argv[1], sys.argv[2]
cells, data = [], [fmax]
for way, lost in (("allocate", "z1"), ("saturate", "clipped")):
    hofa = json.load(open(f"{work}/{way}.json"))["controllers"]["hofa"]
    p95 = [hofa["steady_rms"][o]["p95"] for o in ("x", "z")]
    cells += ["%.0f%%" % (100 * hofa["success_rate"])] + ["-" if v is None else "%.3g" % v for v in p95]
    cells += ["%.1f%%" % (100 * hofa["authority_lost"][lost])]
    data += ["%g" % hofa["success_rate"]] + ["NaN" if v is None else "%.17g" % v for v in p95]
print("| 0..%s N | %s |" % (fmax, " | ".join(cells)))
open(f"{work}/figure.dat", "a").write(" ".join(data) + "\n")
PY
done
gnuplot <<GP
set terminal pngcairo size 900,420 font ',10'
set output '$png'
set multiplot layout 1,2 title "The bicopter on limited rotors (64 trials, parameters within 5%, noise 1e-4)"
set xlabel 'rotor limit [N]'
set ylabel 'success rate [%]'
set yrange [-5:105]
set key bottom right
plot '$work/figure.dat' using 1:(100*\$2) with linespoints title 'allocated, attitude first', \
     '' using 1:(100*\$5) with linespoints title 'saturated, clipped behind the law'
set ylabel 'x steady RMS error, p95 [m]'
set logscale y
set autoscale y
set key top right
plot '$work/figure.dat' using 1:3 with linespoints title 'allocated, attitude first', \
     '' using 1:6 with linespoints title 'saturated, clipped behind the law'
unset multiplot
GP
