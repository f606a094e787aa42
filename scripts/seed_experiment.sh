#!/usr/bin/env bash
# The seed experiment of docs/seed_experiment.md: two scenarios, sampled at 1 kHz and continuous, three
# controllers (exact HOFA, paper form with backward differences, cascaded PID).
set -euo pipefail
cd "$(dirname "$0")/.."
for spec in models/planar_quadrotor.yaml models/planar_quadrotor_aggressive.yaml; do
  for mode in "--rate 1000" "--continuous"; do
    build/derive/hofa sim "$spec" $mode --baseline pid --paper-form 2>/dev/null
    echo
  done
done
