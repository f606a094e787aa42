#!/usr/bin/python3
"""docs/observer.md's figures: what the spec's extended-state observer buys and costs, one
`hofa sim` (10 s at 1 kHz) per figure, steady RMS of x over the second half. Standard library
only; run from the repository root after building:

    /usr/bin/python3 bench/observer.py [--hofa build/derive/hofa] [--out DIR]

writes DIR/observer.md (the tables) and DIR/observer.png (gnuplot: x - x_ref over time in the
first two measurements), DIR defaulting to docs/figures. The measurements:
1. positions measured with noise 1e-3 (seed 1), the aggressive model: the exact law on the full
   noisy state, on backward differences of q, through the observer, and the PID on the state and
   through the same observer;
2. a constant wind of 0.5 m/s^2 on x and the plant's mass 10% above the law's, the aggressive
   scenario in raw thrust (models/planar_quadrotor_forces.yaml with the aggressive x reference):
   the exact law without the observer (the state measured) and through it, estimating d alone
   (derivatives: 0) and with two derivatives (the model's); each cause alone; the PID;
3. `hofa sweep` of the aggressive model, 200 trials with g within +-10%, noise 1e-3 and spread
   starts: success rate and p95 steady RMS of x, the state against the observer;
4. the 6-DOF model: noise 1e-3 with the state, by differences and through the observer, and a
   wind of 0.5 on x and -0.3 on z.
"""
import argparse
import json
import math
import os
import subprocess
import tempfile

import figures

AGGRESSIVE = "models/planar_quadrotor_aggressive.yaml"
SIX_DOF = "models/quadrotor_6dof.yaml"


def forces_spec(derivatives):
    """The raw-thrust model with the aggressive x reference and the observer's derivatives."""
    with open("models/planar_quadrotor_forces.yaml") as f:
        text = f.read()
    lines = [line for line in text.splitlines(keepends=True) if not line.startswith("  x: {characteristic")]
    at = lines.index("control:\n") + 1
    lines.insert(at, "  x: {characteristic: (s+6)^4, reference: 2*sin(2*t)}\n")
    text = "".join(lines).replace("name: planar_quadrotor_forces", "name: observer_forces_%d" % derivatives)
    return text.replace("derivatives: 2}", "derivatives: %d}" % derivatives)


def sim(hofa, spec, options, csv=None):
    """{controller: steady RMS of x (inf: diverged)} and the JSON of the run."""
    command = [hofa, "sim", spec, "--json", "-"] + options + (["--csv", csv] if csv else [])
    run = subprocess.run(command, capture_output=True, text=True)
    if run.returncode not in (0, 2):
        raise SystemExit(run.stderr)
    report = json.loads(run.stdout[run.stdout.index("{"):])
    runs = {"hofa": report}
    if "baseline" in report:
        runs["pid"] = report["baseline"]
    return {name: math.inf if "diverged_at" in r else r["outputs"]["x"]["steady_rms_error"] for name, r in runs.items()}


def sweep(hofa, spec, options):
    run = subprocess.run([hofa, "sweep", spec, "--trials", "200", "--mismatch", "g=0.1", "--noise", "1e-3", "--jobs", "2",
                          "--json", "-"] + options, capture_output=True, text=True, check=True)
    summary = json.loads(run.stdout[run.stdout.index("{"):])["controllers"]["hofa"]
    return summary["success_rate"], summary["steady_rms"]["x"]["p95"]


def measure(hofa, directory):
    noisy = ["--noise", "1e-3", "--seed", "1"]
    m = {}
    csv = {name: os.path.join(directory, name + ".csv") for name in ("state", "observer", "ignored", "cancelled")}
    m["noise"] = [
        ("exact law, the noisy state", sim(hofa, AGGRESSIVE, noisy, csv["state"])["hofa"]),
        ("exact law, backward differences of q", sim(hofa, AGGRESSIVE, noisy + ["--measure", "coordinates"])["hofa"]),
        ("exact law, through the observer", sim(hofa, AGGRESSIVE, noisy + ["--observer"], csv["observer"])["hofa"]),
        ("PID, the noisy state", sim(hofa, AGGRESSIVE, noisy + ["--baseline", "pid"])["pid"]),
        ("PID, through the observer", sim(hofa, AGGRESSIVE, noisy + ["--observer", "--baseline", "pid"])["pid"]),
        ("exact law, the state without noise", sim(hofa, AGGRESSIVE, [])["hofa"]),
        ("exact law, through the observer without noise", sim(hofa, AGGRESSIVE, ["--observer"])["hofa"]),
    ]
    specs = {}
    for derivatives in (0, 2):
        specs[derivatives] = os.path.join(directory, "forces_%d.yaml" % derivatives)
        with open(specs[derivatives], "w") as f:
            f.write(forces_spec(derivatives))
    wind, mass = ["--disturbance", "x=0.5"], ["--plant", "m=1.65"]
    m["disturbance"] = [
        ("exact law, no observer", sim(hofa, specs[2], wind + mass, csv["ignored"])["hofa"]),
        ("exact law, observer of d", sim(hofa, specs[0], wind + mass + ["--observer"])["hofa"]),
        ("exact law, observer of d, d', d''", sim(hofa, specs[2], wind + mass + ["--observer"], csv["cancelled"])["hofa"]),
        ("PID, no observer", sim(hofa, specs[2], wind + mass + ["--baseline", "pid"])["pid"]),
        ("PID, observer of d, d', d''", sim(hofa, specs[2], wind + mass + ["--observer", "--baseline", "pid"])["pid"]),
        ("wind alone: no observer / observer of d", (sim(hofa, specs[0], wind)["hofa"],
                                                    sim(hofa, specs[0], wind + ["--observer"])["hofa"])),
        ("mass alone: no observer / observer of d / of d, d', d''",
         (sim(hofa, specs[0], mass)["hofa"], sim(hofa, specs[0], mass + ["--observer"])["hofa"],
          sim(hofa, specs[2], mass + ["--observer"])["hofa"])),
        ("noise 1e-3 on q: observer of d / of d, d', d''",
         (sim(hofa, specs[0], noisy + ["--observer"])["hofa"], sim(hofa, specs[2], noisy + ["--observer"])["hofa"])),
    ]
    m["sweep"] = [("the state", sweep(hofa, AGGRESSIVE, [])), ("through the observer", sweep(hofa, AGGRESSIVE, ["--observer"]))]
    winds = ["--disturbance", "x=0.5", "--disturbance", "z=-0.3"]
    m["6dof"] = [
        ("noise 1e-3: the state", sim(hofa, SIX_DOF, noisy)["hofa"]),
        ("noise 1e-3: backward differences", sim(hofa, SIX_DOF, noisy + ["--measure", "coordinates"])["hofa"]),
        ("noise 1e-3: the observer", sim(hofa, SIX_DOF, noisy + ["--observer"])["hofa"]),
        ("wind: no observer", sim(hofa, SIX_DOF, winds)["hofa"]),
        ("wind: the observer", sim(hofa, SIX_DOF, winds + ["--observer"])["hofa"]),
    ]
    return m, csv


def figure(value):
    if isinstance(value, tuple):
        return " / ".join(figure(v) for v in value)
    return "diverges" if math.isinf(value) else "%.2g" % value


def table(m):
    titles = {"noise": "**Positions only, noise 1e-3** (aggressive model): steady RMS of x",
              "disturbance": "**Wind 0.5 m/s^2 on x and 10% more mass** (aggressive scenario in raw thrust): steady RMS of x",
              "6dof": "**6-DOF model**: steady RMS of x"}
    out = []
    for key in ("noise", "disturbance", "6dof"):
        out += [titles[key] + "\n", "| run | steady RMS of x |", "| --- | --- |"]
        out += ["| %s | %s |" % (name, figure(value)) for name, value in m[key]]
        out.append("")
    out += ["**Sweep** (aggressive model, 200 trials, g within +-10%, noise 1e-3, spread starts)\n",
            "| the law reads | success | p95 steady RMS of x |", "| --- | --- | --- |"]
    out += ["| %s | %.0f%% | %.2g |" % (name, 100 * rate, p95) for name, (rate, p95) in m["sweep"]]
    return "\n".join(out) + "\n"


def plot(csv, path):
    script = []
    for name, file in csv.items():
        script.append("$%s << EOD" % name)
        with open(file) as f:
            header = f.readline().strip().split(",")
            x, reference = header.index("x"), header.index("x_ref")
            for line in f:
                cells = line.strip().split(",")
                script.append("%s %r" % (cells[0], float(cells[x]) - float(cells[reference])))
        script.append("EOD")
    script += ["set terminal pngcairo size 1400,500 font 'Sans,10' noenhanced", "set output", "set multiplot layout 1,2",
               "set grid", "set xlabel 't [s]'", "set ylabel 'x - x_ref [m]'", "set key top right opaque box",
               "set title 'positions only, noise 1e-3 (aggressive)'", "set yrange [-0.002:0.002]",
               "plot $state using 1:2 with lines lw 1 lc rgb '#999999' title 'exact law, noisy state', "
               "$observer using 1:2 with lines lw 1.5 lc rgb '#1f77b4' title 'exact law, observer'",
               "set title 'wind 0.5 on x, 10% more mass (raw thrust)'", "set yrange [-0.2:0.2]",
               "plot $ignored using 1:2 with lines lw 1.5 lc rgb '#d62728' title 'no observer', "
               "$cancelled using 1:2 with lines lw 1.5 lc rgb '#1f77b4' title 'observer of d and two derivatives'",
               "unset multiplot"]
    figures.write_png(script, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hofa", default="build/derive/hofa")
    parser.add_argument("--out", default="docs/figures")
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as directory:
        m, csv = measure(os.path.abspath(arguments.hofa), directory)
        plot(csv, os.path.join(arguments.out, "observer.png"))
    with open(os.path.join(arguments.out, "observer.md"), "w") as f:
        f.write(table(m))
    print(table(m))


if __name__ == "__main__":
    main()
