#!/usr/bin/python3
"""docs/robustness.md's curves: steady RMS of x (second half of 10 s at 1 kHz) and the
largest departure of x from its assigned linear loop, for the exact law (hofa), the paper form
(paper) and the PID baseline (pid), on the seed and the aggressive scenario, against sensor
noise, mass mismatch, delay and a thrust limit, one `hofa sim` per point. Standard library only; run from the repository root after building:

    /usr/bin/python3 bench/robustness.py [--hofa build/derive/hofa] [--out DIR]

writes DIR/robustness.md (the tables) and DIR/robustness.png (gnuplot), DIR defaulting to
docs/figures. Both scenarios are written in raw thrust and torque (F = m u1, tau = I u2, as
models/planar_quadrotor_forces.yaml), so that the mass is a parameter the plant can get wrong;
the laws and loops are the seed's and the aggressive model's.
"""
import argparse
import json
import math
import os
import subprocess
import tempfile

import figures

SCENARIOS = {
    "seed": "  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}\n",
    "aggressive": "  x: {characteristic: (s+6)^4, reference: 2*sin(2*t)}\n",
}
NOISE = [0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2]          # sigma on every state entry
MASS = [-0.3, -0.2, -0.1, 0, 0.1, 0.2, 0.3]        # plant mass / law mass - 1
DELAY = [0, 0.002, 0.005, 0.01, 0.02]              # seconds
THRUST = [1.2, 1.5, 2, 3, 5]                       # upper thrust limit / (m g), lower 0.1 m g
CONTROLLERS = ["hofa", "paper", "pid"]


def spec(scenario, limit=None):
    with open("models/planar_quadrotor_forces.yaml") as f:
        text = f.read()
    lines = [line for line in text.splitlines(keepends=True) if not line.startswith("  x: {characteristic")]
    at = lines.index("control:\n") + 1
    lines.insert(at, SCENARIOS[scenario])
    text = "".join(lines).replace("name: planar_quadrotor_forces", "name: robustness_" + scenario)
    if limit is not None:
        text += "limits: {F: [0.1*m*g, %r*m*g]}\n" % limit
    return text


def steady_x(hofa, spec_path, options):
    """(steady RMS of x, max |x - x_linear|) per controller, inf where the controller diverged."""
    run = subprocess.run([hofa, "sim", spec_path, "--baseline", "pid", "--paper-form", "--json", "-"] + options,
                         capture_output=True, text=True)
    if run.returncode not in (0, 2):
        raise SystemExit(run.stderr)
    report = json.loads(run.stdout[run.stdout.index("{"):])
    runs = {"hofa": report, "pid": report["baseline"], "paper": report["paper_form"]}
    return {name: ((math.inf, math.inf) if "diverged_at" in r else
                   (r["outputs"]["x"]["steady_rms_error"], r["outputs"]["x"]["max_deviation_from_linear"]))
            for name, r in runs.items()}


def curves(hofa, directory):
    results = {}
    for scenario in SCENARIOS:
        path = os.path.join(directory, scenario + ".yaml")
        with open(path, "w") as f:
            f.write(spec(scenario))
        r = results[scenario] = {}
        r["noise"] = [(s, steady_x(hofa, path, ["--noise", repr(s), "--seed", "1"] if s else [])) for s in NOISE]
        r["mass"] = [(d, steady_x(hofa, path, ["--plant", "m=%r" % (1.5 * (1 + d))])) for d in MASS]
        r["delay"] = [(d, steady_x(hofa, path, ["--delay", repr(d)])) for d in DELAY]
        r["thrust"] = []
        for limit in THRUST:
            limited = os.path.join(directory, "%s_%r.yaml" % (scenario, limit))
            with open(limited, "w") as f:
                f.write(spec(scenario, limit))
            r["thrust"].append((limit, steady_x(hofa, limited, [])))
    return results


AXES = {"noise": "noise sigma", "mass": "mass mismatch", "delay": "delay [s]", "thrust": "thrust limit [m g]"}


def table(results):
    out = []
    for scenario, by_effect in results.items():
        out.append("**%s scenario**: steady RMS of x / max departure of x from its assigned loop"
                   " (inf: diverged)\n" % scenario)
        for effect, points in by_effect.items():
            out.append("| %s | %s |" % (AXES[effect], " | ".join(CONTROLLERS)))
            out.append("| --- |" + " --- |" * len(CONTROLLERS))
            for value, steady in points:
                out.append("| %g | %s |" % (value, " | ".join("%.3g / %.2g" % steady[c] for c in CONTROLLERS)))
            out.append("")
    return "\n".join(out) + "\n"


def plot(results, path):
    script = []
    for scenario, by_effect in results.items():
        for effect, points in by_effect.items():
            script.append("$%s_%s << EOD" % (scenario, effect))
            for value, steady in points:  # the seed by its departure (its steady RMS is its lag's)
                metric = 1 if scenario == "seed" else 0
                script.append(" ".join([repr(value)] + [repr(min(steady[c][metric], 1e3)) for c in CONTROLLERS]))
            script.append("EOD")
    script += ["set terminal pngcairo size 1600,800 font 'Sans,10'", "set output",
               "set multiplot layout 2,4 title 'seed: max departure of x from its assigned loop; aggressive: steady RMS of x"
               " (1 kHz, 10 s; 1e3: diverged)'",
               "set grid", "set logscale y", "set format y '%g'", "set key top left opaque box"]
    styles = {"hofa": "lw 2 lc rgb '#1f77b4'", "paper": "lw 1.5 dt 3 lc rgb '#2ca02c'", "pid": "lw 1.5 lc rgb '#d62728'"}
    for scenario in results:
        for effect in AXES:
            script.append("set title '%s: %s'" % (scenario, AXES[effect]))
            script.append("set xlabel '%s'" % AXES[effect])
            script.append("plot " + ", ".join("$%s_%s using 1:%d with linespoints %s title '%s'" %
                                              (scenario, effect, i + 2, styles[c], c) for i, c in enumerate(CONTROLLERS)))
    script.append("unset multiplot")
    figures.write_png(script, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hofa", default="build/derive/hofa")
    parser.add_argument("--out", default="docs/figures")
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as directory:
        results = curves(os.path.abspath(arguments.hofa), directory)
    with open(os.path.join(arguments.out, "robustness.md"), "w") as f:
        f.write(table(results))
    plot(results, os.path.join(arguments.out, "robustness.png"))
    print(table(results))


if __name__ == "__main__":
    main()
