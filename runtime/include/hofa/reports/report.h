// What `hofa sim` shows of a run: the metrics table, CSV, JSON (docs/design.md §4) and gnuplot plots.
// Files are written by write_output (output_file.h).
#pragma once

#include <string>
#include <vector>

#include "hofa/law/law.h"
#include "hofa/simulation/simulation.h"

namespace hofa {

struct Run {
  std::string controller;  // "hofa", "pid", "paper"
  Trajectory trajectory;
  std::vector<OutputMetrics> metrics;
  // With an MJCF plant, per recorded sample (row) and actuator (column) its control as the mixer
  // computed it, and per actuator the samples at which MuJoCo clamped it; empty otherwise.
  Eigen::MatrixXd controls;
  std::vector<long> clamped_samples;
};

struct RunReport {
  std::string model;
  double duration = 0;
  std::string mode;  // "sampled at 1000 Hz (zero-order hold, ...)" or "continuous (Dormand-Prince 5(4), ...)"
  std::string plant;  // "": the spec's model; "mujoco": its MJCF model; "spec": its plant: section (flown_plant.h)
  std::vector<std::string> output_names;
  std::vector<std::string> units;  // per output, "" if unknown
  std::vector<std::string> input_names;
  std::vector<std::string> actuator_names;  // with an MJCF plant, its actuators (Run::controls)
  std::vector<double> actuator_lower, actuator_upper;  // their ctrlrange (-+inf: none)
  std::vector<bool> actuator_clamps;  // whether MuJoCo clamps each (a ctrlrange or a forcerange)
  bool limited = false;            // the inputs have limits: report their saturation, plot them
  bool actuators_allocated = false;  // the law allocates within an MJCF model's actuator ranges
  std::vector<double> input_lower, input_upper;  // with limits, per input
  // The partition's loops (z = Q q: z1, then z2) where the law has u_z1: with limits, which of
  // them lost authority to the limits and for how long (Trajectory::allocation_samples).
  std::vector<std::string> z1_names, z2_names;
  std::string estimator;            // "": the state is read; "differences" or "observer": q only
  std::vector<std::string> state_names, coordinate_names;
  std::vector<std::string> coordinate_units, input_units;  // per coordinate, per input: "" if unknown
  std::vector<double> observer_bandwidth;  // per coordinate, with the observer
  std::vector<Run> runs;           // HOFA first
  // The waypoints to pass: each row t, then the value of each of waypoint_outputs at t. The plot
  // marks them on those outputs' tracking and on the path.
  std::vector<std::string> waypoint_outputs;
  std::vector<std::vector<double>> waypoints;
};

// The metrics per output and controller, then a line per run that diverged or saturated.
[[nodiscard]] std::string metrics_table(const RunReport& report);
// CSV of the first run: t, the state by name, the inputs (as applied), <output>_ref, then
// <output>_linear (the assigned linear loop), then with an MJCF plant <actuator>_control.
void write_csv(const std::string& path, const Law& law, const Run& run, const std::vector<std::string>& actuators = {});
// JSON of docs/design.md §4; the second run, if any, is `baseline`, a paper-form run `paper_form`;
// "plant": "mujoco" where the plant was the MJCF model.
// A run that diverged has "diverged_at" and "smallest_divisor": {NAME: value}; one that left the
// envelope "diverged_at" and "left_envelope": {"t", "name", "value"}; one an MJCF plant stopped at
// a contact "diverged_at" and "contact": {"t", "bodies": [NAME...]}; with limits,
// "saturated_fraction": {INPUT: fraction}; with an MJCF plant "actuators": {NAME: {"peak" (the
// control of largest size, signed), "clamped_fraction"}}; and where the law has u_z1, "authority_lost":
// {"z1": {"loops": [NAME...], "fraction", "seconds"}, "z2": {...}, "clipped": {"fraction", "seconds"}}:
// the z1 loops lost it where u_z1 was held or moved (or u_z2 scaled, or the input clipped), the
// z2 loops where u_z2 was scaled (or clipped).
[[nodiscard]] std::string metrics_json(const RunReport& report);
// The gnuplot script of write_plot: the runs (and the waypoints) as inline data blocks at 17
// significant digits, then a PNG on gnuplot's stdout of these panels, two a row: per output its
// tracking (the waypoints marked) and its tracking error; every coordinate that is no output;
// every input as applied, its limits dotted inside the panel's y-range; then across the width,
// at equal scale, the path: z against x for a model with coordinates x and z (no y), y against
// x (seen from above) for one with x, y and z, the reference path dashed where both are outputs,
// the waypoints marked. Each axis carries its unit where the report has one.
[[nodiscard]] std::string plot_script(const RunReport& report);
// plot_script's PNG, through gnuplot (no shell, no temporary file).
void write_plot(const std::string& path, const RunReport& report);

}  // namespace hofa
