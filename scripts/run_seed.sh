#!/usr/bin/env bash
# Quick start, first command: set up, then run the main job on the seed model.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
build/derive/hofa check models/planar_quadrotor.yaml
build/derive/hofa derive models/planar_quadrotor.yaml -o generated
