"""hofa.simulate: the numbers of `hofa sim --json` and `--csv` to the last digit printed, and a
closed loop integrated in Python by scipy around law.exact_law agreeing with the continuous run."""
import csv
import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hofa
from conftest import MODELS, SEED, SOURCE, cli_json, hofa_cli

# (spec, CLI options, simulate's keywords), one case per condition the CLI has.
CASES = {
    "ideal": (SEED, [], {}),
    "conditions": (SEED, ["--noise", "1e-3", "--seed", "3", "--delay", "0.002", "--plant", "g=10",
                          "--disturbance", "x=0.5*sin(3*t)"],
                   dict(noise=1e-3, seed=3, delay=0.002, plant={"g": 10}, disturbance={"x": "0.5*sin(3*t)"})),
    "noise_by_name": (SEED, ["--noise", "theta=1e-3", "--noise", "x=2e-3", "--rate", "500"],
                      dict(noise={"theta": 1e-3, "x": 2e-3}, rate=500)),
    "observer": (SEED, ["--observer", "--noise", "1e-4"], dict(observer=True, noise=1e-4)),
    "differences": (SEED, ["--measure", "coordinates", "--duration", "4"], dict(measure="coordinates", duration=4)),
    "continuous": (SEED, ["--continuous"], dict(continuous=True)),
    # a margin above u1 (about g): every sample clips det L (4002 guard activations in 2 s)
    "guard_margin": (SEED, ["--guard-margin", "10", "--duration", "2"], dict(guard_margin=10, duration=2)),
    "largest_seed": (SEED, ["--noise", "1e-3", "--seed", "18446744073709551615", "--duration", "2"],
                     dict(noise=1e-3, seed=2 ** 64 - 1, duration=2)),
    "diverged": (MODELS / "planar_quadrotor_aggressive.yaml", ["--rate", "10"], dict(rate=10)),
    "six_dof": (MODELS / "quadrotor_6dof.yaml", ["--duration", "3"], dict(duration=3)),
    # rotors at their limits: the allocated law (the default) and u_z1 held with the input clipped
    "allocated": (SOURCE / "docs/figures/bicopter_tight.yaml", ["--duration", "4"], dict(duration=4)),
    "saturated": (SOURCE / "docs/figures/bicopter_tight.yaml", ["--duration", "4", "--limits", "saturate"],
                  dict(duration=4, limits="saturate")),
}


def without_wall(metrics):
    return {k: v for k, v in metrics.items() if k not in ("wall_seconds", "controller")}


@pytest.mark.parametrize("case", CASES)
def test_metrics_are_hofa_sim_json(tmp_path, case):
    spec, options, keywords = CASES[case]
    expected = cli_json("sim", spec, *options, tmp_path=tmp_path)
    run = hofa.simulate(hofa.compile(spec), **keywords)
    assert without_wall(run.metrics) == without_wall(expected)
    assert (run.diverged_at is not None) == (case == "diverged")
    if case in ("allocated", "saturated"):  # where the limits took the loops' authority, and for how long
        lost = run.metrics["authority_lost"]
        assert lost["z1"]["loops"] == ["x"] and lost["z2"]["loops"] == ["z", "theta"]
        assert lost["z1"]["fraction"] > 0.01
        assert (lost["clipped"]["fraction"] > 0) == (case == "saturated")


@pytest.mark.parametrize("controller, option, entry", [
    ("pid", ["--baseline", "pid"], "baseline"), ("linear", ["--baseline", "linear"], "baseline"),
    ("paper", ["--paper-form"], "paper_form")])
def test_another_controller_is_the_clis_second_run(tmp_path, seed_law, controller, option, entry):
    expected = cli_json("sim", SEED, *option, "--noise", "1e-4", tmp_path=tmp_path)[entry]
    run = hofa.simulate(seed_law, controller=controller, noise=1e-4)
    for key in expected.keys() - {"controller", "wall_seconds"}:
        assert run.metrics[key] == expected[key], key


@pytest.mark.parametrize("case", ["ideal", "conditions", "diverged"])
def test_the_arrays_are_hofa_sim_csv(tmp_path, case):
    spec, options, keywords = CASES[case]
    hofa_cli("sim", spec, *options, "--csv", tmp_path / "run.csv")
    with open(tmp_path / "run.csv") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    run = hofa.simulate(hofa.compile(spec), **keywords)
    law = hofa.compile(spec)
    n, r, o = len(law.state_names), len(law.input_names), len(law.output_names)
    assert header[1:1 + n] == law.state_names
    assert values.shape[0] == len(run.t)
    # Printed with 17 digits, so read back exactly.
    assert np.array_equal(values[:, 0], run.t)
    assert np.array_equal(values[:, 1:1 + n], run.state)
    assert np.array_equal(values[:, 1 + n:1 + n + r], run.input)
    assert np.array_equal(values[:, 1 + n + r:1 + n + r + o], run.reference)
    assert np.array_equal(values[:, 1 + n + r + o:], run.linear_output)
    assert np.array_equal(run.output, np.array([law.outputs_of(s) for s in run.state]))


def test_bad_options_are_option_errors_naming_the_keyword(seed_law):
    for keywords, message in [
            (dict(rate=0), "rate must be a positive finite number, got 0"),
            (dict(duration=float("nan")), "duration must be a positive finite number, got nan"),
            (dict(guard_margin=-1), "guard_margin must be a positive finite number, got -1"),
            (dict(duration=0.0105), "the sample period 1/1000 s does not divide the duration 0.0105 s"),
            (dict(noise=1e-3, continuous=True), "noise acts at the samples of a sampled loop, not with continuous"),
            (dict(delay=0.001, continuous=True), "delay acts at the samples of a sampled loop, not with continuous"),
            (dict(controller="lqr"), "unknown controller 'lqr' (hofa, paper, pid, linear)"),
            (dict(rate=True), "rate must be a number, got True"),
            (dict(rate="fast"), "rate must be a number, got 'fast'"),
            (dict(plant={"g": "x"}), "plant must be a number, got 'x'"),
            (dict(plant="moon"), 'plant must be a dict of parameter values, or "mujoco"'),
            (dict(disturbance={"x": 0.5}), "a value in disturbance must be text, got 0.5"),
            (dict(measure="coordinate"), "measure must be state or coordinates, got 'coordinate'"),
            (dict(seed=2 ** 64), "seed must be a whole number from 0 to 18446744073709551615, got 18446744073709551616"),
            (dict(seed=-1), "seed must be a whole number from 0 to 18446744073709551615, got -1"),
            (dict(seed=1.5), "seed must be a whole number from 0 to 18446744073709551615, got 1.5"),
            (dict(seed="7"), "seed must be a whole number from 0 to 18446744073709551615, got '7'"),
            (dict(continuous=1), "continuous must be True or False")]:
        with pytest.raises(hofa.OptionError) as raised:
            hofa.simulate(seed_law, **keywords)
        assert raised.value.message == message


def test_a_disturbance_that_does_not_parse_is_an_option_error_at_its_column(seed_law):
    status, _, err = hofa_cli("sim", SEED, "--disturbance", "x=sin(t", check=False)
    assert status == 1 and err.startswith("--disturbance:1:")
    with pytest.raises(hofa.OptionError) as raised:
        hofa.simulate(seed_law, disturbance={"x": "sin(t"})
    assert str(raised.value) == err.strip().replace("--disturbance", "disturbance")
    assert raised.value.file == "" and raised.value.message.startswith("disturbance:1:")


def test_the_mujoco_plant_is_hofa_sim_plant_mujoco(tmp_path, seed_law):
    if not hofa.has_mujoco:  # a build without libmujoco-dev says so
        with pytest.raises(hofa.SpecError) as raised:
            hofa.simulate(seed_law, plant="mujoco")
        assert raised.value.message.startswith("this hofa was built without MuJoCo")
        return
    expected = cli_json("sim", SEED, "--plant", "mujoco", "--noise", "1e-4", tmp_path=tmp_path)
    run = hofa.simulate(seed_law, plant="mujoco", noise=1e-4)
    assert without_wall(run.metrics) == without_wall(expected)
    assert run.metrics["plant"] == "mujoco"
    # Each actuator's control is the spec's mixer (m u1 / 2 -+ J u2 / (2 L)) at each instant, its
    # peak the metrics'.
    m, J, L = 0.5, 0.0025, 0.15
    mixed = np.column_stack([m * run.input[:, 0] / 2 + J * run.input[:, 1] / (2 * L),
                             m * run.input[:, 0] / 2 - J * run.input[:, 1] / (2 * L)])
    assert run.controls.shape == mixed.shape and np.max(np.abs(run.controls - mixed)) < 1e-13
    for a, name in enumerate(["rotor1", "rotor2"]):
        assert run.metrics["actuators"][name]["peak"] == run.controls[np.argmax(np.abs(run.controls[:, a])), a]
        assert run.metrics["actuators"][name]["clamped_fraction"] == 0
    assert hofa.simulate(seed_law, duration=1).controls is None
    # The rigid-body 6-DOF on its free joint, with its computed-torque mixer.
    rigid = MODELS / "quadrotor_6dof_rigid.yaml"
    expected = cli_json("sim", rigid, "--plant", "mujoco", "--duration", "2", tmp_path=tmp_path)
    run = hofa.simulate(hofa.compile(rigid), plant="mujoco", duration=2)
    assert without_wall(run.metrics) == without_wall(expected)
    assert np.all(np.isfinite(run.state)) and abs(run.output[-1, 3] - run.reference[-1, 3]) < 1e-3  # psi tracks


def test_a_bad_condition_is_the_clis_error(seed_law):
    status, _, err = hofa_cli("sim", SEED, "--plant", "mass=2", check=False)
    assert status == 1
    with pytest.raises(hofa.OptionError) as raised:
        hofa.simulate(seed_law, plant={"mass": 2})
    assert str(raised.value) == err.strip().replace("--plant", "plant")


def test_a_closed_loop_by_scipy_around_exact_law_is_the_continuous_run(seed_law):
    law = seed_law
    run = hofa.simulate(law, continuous=True, rate=100)

    def closed_loop(t, state):
        return law.plant(state, law.exact_law(state, law.reference_jets(t)))

    solution = solve_ivp(closed_loop, (0, run.t[-1]), law.initial_state, method="DOP853", t_eval=run.t,
                         rtol=1e-13, atol=1e-13)
    assert solution.success
    deviation = np.max(np.abs(solution.y.T - run.state))
    assert deviation < 1e-8, deviation
    # And the law reads the loop as the linear one assigned: the outputs follow linear_output.
    assert np.max(np.abs(run.output - run.linear_output)) < 1e-6


@pytest.mark.parametrize("command", [["sim", SEED, "--duration", "1", "--json", "-"],
                                     ["sim", SEED, "--duration", "1", "--baseline", "pid", "--json", "-"],
                                     ["sweep", SEED, "--trials", "2", "--duration", "1", "--json", "-"]])
def test_a_json_stream_on_stdout_is_json_alone(command):
    """With --json -, standard output is the JSON stream alone: the table goes to standard error."""
    status, out, err = hofa_cli(*command)
    assert status == 0, err
    parsed = json.loads(out)
    assert parsed["model"] == "planar_quadrotor"
    assert "controller" in err or "rms error" in err, err


def test_a_csv_stream_on_stdout_is_csv_alone():
    status, out, err = hofa_cli("sim", SEED, "--duration", "0.01", "--csv", "-")
    assert status == 0, err
    rows = list(csv.reader(out.splitlines()))
    assert rows[0][:2] == ["t", "x"] and len(rows) == 12
    assert all(len(row) == len(rows[0]) for row in rows)
    float(rows[-1][0])
