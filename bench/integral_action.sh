#!/usr/bin/env bash
# docs/design.md §2 "Integral action"'s table: hofa sim (1 kHz, 20 s) on the seed in thrust and
# torque (models/planar_quadrotor_forces.yaml: the seed's sinusoids and transfers) without and
# with integral action on both loops (x: (s+6)^5, z: (s+8)^3, the same transfers), nominal and
# with 10% more mass than the law knows and a 0.5 m/s^2 wind on x; and the held point of
# models/planar_quadrotor_integral.yaml against the same design without integral action.
# Per output: the steady RMS of the tracking error (the second half) and the largest deviation
# from the assigned linear loop.
# Usage: bench/integral_action.sh [BUILD_DIR]   (default build/); prints a Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
hofa=$PWD/${1:-build}/derive/hofa
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e 's/^name: planar_quadrotor_forces/name: seed_integral/' \
    -e 's|x: {characteristic: (s+6)^4,|x: {characteristic: (s+6)^5, integral: true,|' \
    -e 's|z: {characteristic: s^2+16\*s+64,|z: {characteristic: (s+8)^3, integral: true,|' \
    models/planar_quadrotor_forces.yaml >"$work/seed_integral.yaml"
sed -e 's/^name: planar_quadrotor_integral/name: held_point_plain/' \
    -e 's|(s+3)^5, integral: true,|(s+3)^4,|' -e 's|(s+4)^3, integral: true,|(s+4)^2,|' \
    models/planar_quadrotor_integral.yaml >"$work/held_point_plain.yaml"

echo "| references | integral action | plant | x steady RMS | x from its loop | z steady RMS | z from its loop |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
row() {  # row REFERENCES INTEGRAL PLANT SPEC OPTIONS...
  local references=$1 integral=$2 plant=$3 spec=$4
  shift 4
  "$hofa" sim "$spec" --duration 20 "$@" --json "$work/run.json" >/dev/null 2>&1
  /usr/bin/python3 - "$references" "$integral" "$plant" "$work/run.json" <<'PY'
import json, sys
references, integral, plant, report = sys.argv[1], sys.argv[2], sys.argv[3], json.load(open(sys.argv[4]))
cells = []
for output in ("x", "z"):
    o = report["outputs"][output]
    cells += ["%.2g" % o["steady_rms_error"], "%.2g" % o["max_deviation_from_linear"]]
print("| %s | %s | %s | %s |" % (references, integral, plant, " | ".join(cells)))
PY
}
for plant in nominal mismatched; do
  options=()
  [ "$plant" = mismatched ] && options=(--plant m=1.65 --disturbance x=0.5)
  label=$([ "$plant" = mismatched ] && echo "m +10%, wind 0.5 m/s^2" || echo "nominal")
  row "seed's sinusoids" no "$label" models/planar_quadrotor_forces.yaml "${options[@]}"
  row "seed's sinusoids" yes "$label" "$work/seed_integral.yaml" "${options[@]}"
  row "held point" no "$label" "$work/held_point_plain.yaml" "${options[@]}"
  row "held point" yes "$label" models/planar_quadrotor_integral.yaml "${options[@]}"
done
