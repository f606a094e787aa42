#!/usr/bin/env bash
# docs/tuning.md's table: hofa tune on the bicopter's mission (10% mismatch of its parameters,
# 50 trials, binomial designs, two passes over x and z on wide grids) under one condition a row:
# the sample rate, the delay, the noise, the rotors' limit. Per loop the bandwidths whose designs
# succeed in at least 95% of the trials in the last pass (the other loop at its chosen design),
# and the one the tune keeps.
# Usage: bench/tuning_guide.sh [BUILD_DIR]   (default build/); prints a Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
hofa=$PWD/${1:-build}/derive/hofa
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
spec=models/bicopter_mission.yaml
sed 's/fmax: 7}/fmax: 6.5}/' "$spec" >"$work/limited.yaml"

echo "| condition | success: spec's design / tuned | x: >= 95% from .. to (rad/s), kept | z: >= 95% from .. to (rad/s), kept |"
echo "| --- | --- | --- | --- |"
row() {  # row LABEL SPEC OPTIONS...
  local label=$1 file=$2
  shift 2
  "$hofa" tune "$file" --trials 50 --mismatch 0.1 --jobs 2 --shapes binomial --passes 2 \
    --bandwidths x=0.75:48:13 --bandwidths z=1:64:13 "$@" --json "$work/tune.json" >/dev/null 2>&1
  /usr/bin/python3 - "$label" "$work/tune.json" <<'PY'
import json, sys
label, report = sys.argv[1], json.load(open(sys.argv[2]))
designs = report["designs"]
spec = designs[0]["success_rate"]
cells = []
best = spec
for loop in ("x", "z"):
    rows = [d for d in designs if d["loop"] == loop][-13:]  # the last pass
    good = [d["bandwidth"] for d in rows if d["success_rate"] >= 0.95]
    kept = [d for d in designs if d["loop"] == loop and d["chosen"]]
    span = f"{min(good):.3g} .. {max(good):.3g}" if good else "none"
    cells.append(f"{span}, {kept[0]['bandwidth']:.3g}" if kept else f"{span}, the spec's")
    best = max([best] + [d["success_rate"] for d in kept])
print(f"| {label} | {100 * spec:.0f}% / {100 * best:.0f}% | {cells[0]} | {cells[1]} |")
PY
}
row "1 kHz, noise 1e-3" "$spec" --noise 1e-3
row "1 kHz, noise 1e-3, delay 20 ms" "$spec" --noise 1e-3 --delay 0.02
row "1 kHz, noise 1e-3, delay 50 ms" "$spec" --noise 1e-3 --delay 0.05
row "1 kHz, noise 1e-3, delay 100 ms" "$spec" --noise 1e-3 --delay 0.1
row "100 Hz, noise 1e-3" "$spec" --noise 1e-3 --rate 100
row "50 Hz, noise 1e-3" "$spec" --noise 1e-3 --rate 50
row "1 kHz, noise 1e-2" "$spec" --noise 1e-2
row "1 kHz, noise 1e-3, rotors 0..6.5 N (not 7)" "$work/limited.yaml" --noise 1e-3
