#!/usr/bin/env bash
# Quick start, first command: set up, then run the main job on the seed model: derive,
# compile and simulate the exact HOFA law beside the cascaded PID baseline, print the
# tracking table and plot it.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
build/derive/hofa sim models/planar_quadrotor.yaml --baseline pid --plot build/planar_quadrotor.png
echo "plot: build/planar_quadrotor.png"
