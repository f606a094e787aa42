#!/usr/bin/env bash
# The seed paper's Figs. 3-6 (Sec. V) as hofa flies them (docs/paper_figures.md): the HOFA design
# of eq. (44) against a poorly tuned cascaded PID (Figs. 3-4, tracking and errors), and the HOFA
# designs of eq. (44) and eq. (45) against a well-tuned one (Figs. 5-6). Draws
# docs/figures/paper_fig{3,4,5,6}.png and prints the Markdown table of docs/paper_figures.md (with
# two rows no figure draws: the exact law of the poorly tuned design, the PID of eq. (45)).
#
#   scripts/paper_figures.sh [BUILD_DIR]    (default: build)
#
# The exact laws' trajectories come from `hofa sim --csv`, every controller's figures from
# `hofa sim --baseline pid --json`. `--csv` writes the exact law's run alone, so the PID's
# trajectory comes from the Python package built beside hofa (BUILD_DIR/python, Debian's
# /usr/bin/python3 with numpy): hofa.simulate(law, controller="pid") runs the same C++, and the
# script stops unless its figures are the --json's to the last bit.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
hofa="$build/derive/hofa"
[ -x "$hofa" ] || { echo "paper_figures.sh: no $hofa (build first, or pass the build directory)" >&2; exit 1; }
[ -d "$build/python/hofa" ] || { echo "paper_figures.sh: no $build/python/hofa (the Python package: pybind11-dev, python3-dev)" >&2; exit 1; }
out=docs/figures
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# The runs: name, spec. eq44's PID is the well-tuned one (its linearization at hover is eq. (44)'s
# loop, poles and transfer); poor's PID is the poorly tuned one (every pole three times slower).
runs=(eq44:models/planar_quadrotor.yaml eq45:docs/figures/paper_eq45.yaml poor:docs/figures/paper_poorly_tuned.yaml)
for run in "${runs[@]}"; do
  "$hofa" sim "${run#*:}" --baseline pid --csv "$work/${run%%:*}.csv" --json "$work/${run%%:*}.json" >&2
done

# The PIDs' trajectories (t, outputs, references at 17 significant digits), and the table.
PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}" /usr/bin/python3 - "$work" "${runs[@]}" <<'PYTHON'
import json
import sys

import numpy as np

import hofa

work, runs = sys.argv[1], dict(run.split(":", 1) for run in sys.argv[2:])
metrics = {}
for name, spec in runs.items():
    with open(f"{work}/{name}.json") as f:
        metrics[name] = json.load(f)
    law = hofa.compile(spec)
    pid = hofa.simulate(law, controller="pid")
    if pid.metrics["outputs"] != metrics[name]["baseline"]["outputs"]:
        sys.exit(f"paper_figures.sh: {spec}: the Python package's PID run is not hofa sim's")
    names = list(law.output_names)
    np.savetxt(f"{work}/{name}_pid.csv", np.column_stack([pid.t, pid.output, pid.reference]), fmt="%.17g",
               delimiter=",", header=",".join(["t"] + names + [o + "_ref" for o in names]), comments="")

rows = [  # controller, its curve in the figures, run, section of the run's --json
    ("HOFA, eq. (44)", "{} in Figs. 3-6", "eq44", None),
    ("PID, poorly tuned", "{}_h in Figs. 3-4", "poor", "baseline"),
    ("HOFA, eq. (45)", "{}_a in Figs. 5-6", "eq45", None),
    ("PID, well tuned", "{}_h in Figs. 5-6", "eq44", "baseline"),
    ("HOFA, the poorly tuned PID's design", "not drawn", "poor", None),
    ("PID, tuned to eq. (45)", "not drawn", "eq45", "baseline"),
]
print("| output | controller | curve | RMS error [m] | steady RMS, t >= 5 s [m] | max error [m] |")
print("| --- | --- | --- | --- | --- | --- |")
for output in ("x", "z"):
    for controller, curve, name, section in rows:
        m = (metrics[name][section] if section else metrics[name])["outputs"][output]
        cells = [f"{m[key]:.3e}" for key in ("rms_error", "steady_rms_error", "max_error")]
        print("| " + " | ".join([output, controller, curve.format(output)] + cells) + " |")
PYTHON

# The four figures: per output a panel, x above z, the reference dashed black, the PIDs dashed
# (drawn last: the well-tuned PID's z is eq. (44)'s z, its altitude loop being eq. (41)).
plot() {  # FILE TITLE ERRORS(0|1) CURVES... (each "file|suffix|label|colour|dash type")
  local file="$1" title="$2" errors="$3"
  shift 3
  {
    echo "set terminal pngcairo size 1100,800 font 'Sans,11'"
    echo "set output '$out/$file'"
    echo "set datafile separator ','"
    echo "set key outside right top box Left reverse"
    echo "set grid"
    echo "set offsets 0, 0, graph 0.08, graph 0.08"
    echo "set xlabel 'time t [s]'"
    echo "set xrange [0:10]"
    echo "set lmargin at screen 0.08"  # the same frame in every figure, the key to its right
    echo "set rmargin at screen 0.66"
    echo "set multiplot layout 2,1 title '$title'"
    for y in x z; do
      if [ "$errors" = 1 ]; then
        echo "set title 'tracking error of $y'"
        echo "set ylabel 'e_$y = $y - ${y}_{ref} [m]'"
        printf "plot 0 with lines lc rgb 'gray' dt 3 notitle"
      else
        echo "set title 'tracking of $y'"
        echo "set ylabel '$y [m]'"
        printf "plot '%s' using 1:'%s_ref' with lines lw 2 dt 2 lc rgb 'black' title '%s_{ref}'" "$work/eq44.csv" "$y" "$y"
      fi
      for curve in "$@"; do
        IFS='|' read -r data suffix label colour dash <<<"$curve"
        if [ "$errors" = 1 ]; then
          printf ", '%s' using 1:(column('%s')-column('%s_ref')) with lines lw 2 lc rgb '%s' dt %s title '%s'" \
            "$work/$data" "$y" "$y" "$colour" "$dash" "$y$suffix - ${y}_{ref}: $label"
        else
          printf ", '%s' using 1:'%s' with lines lw 2 lc rgb '%s' dt %s title '%s'" \
            "$work/$data" "$y" "$colour" "$dash" "$y$suffix: $label"
        fi
      done
      echo
    done
    echo "unset multiplot"
  } | gnuplot
}
hofa44="eq44.csv||HOFA, eq. (44)|#0060ad|1"
hofa45="eq45.csv|_a|HOFA, eq. (45)|#00a060|1"
poor="poor_pid.csv|_h|PID, poorly tuned|#dd181f|(16,10)"
well="eq44_pid.csv|_h|PID, well tuned|#dd181f|(16,10)"
plot paper_fig3.png 'Fig. 3: tracking, HOFA eq. (44) against a poorly tuned PID' 0 "$hofa44" "$poor"
plot paper_fig4.png 'Fig. 4: tracking errors, HOFA eq. (44) against a poorly tuned PID' 1 "$hofa44" "$poor"
plot paper_fig5.png 'Fig. 5: tracking, HOFA eq. (44) and eq. (45) against a well-tuned PID' 0 "$hofa44" "$hofa45" "$well"
plot paper_fig6.png 'Fig. 6: tracking errors, HOFA eq. (44) and eq. (45) against a well-tuned PID' 1 "$hofa44" "$hofa45" "$well"
echo "wrote $out/paper_fig3.png $out/paper_fig4.png $out/paper_fig5.png $out/paper_fig6.png" >&2
