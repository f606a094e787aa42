"""The spec's plant: section from Python: the ball on a beam designed on its approximate model
and flown on the full one (examples/ball_beam.yaml) is the trajectory scipy integrates of the
full equations around hofa.compile's law, held sample by sample."""
import numpy as np
from scipy.integrate import solve_ivp

import hofa
from conftest import SOURCE, cli_json

BALL_BEAM = SOURCE / "examples" / "ball_beam.yaml"


def test_the_full_ball_on_a_beam_under_the_approximate_law_is_its_equations_integrated():
    law = hofa.compile(BALL_BEAM)
    run = hofa.simulate(law, duration=8)
    assert run.metrics["outputs"]["r"]["max_deviation_from_design"] > 1e-6  # the full model is another plant
    g, b, h = 9.81, 0.7143, 1e-3

    def full(t, s, u):  # r, theta, r', theta' under u held
        return [s[2], s[3], b * (s[0] * s[3] ** 2 - g * np.sin(s[1])), u]

    state = np.array(law.initial_state, dtype=float)
    states = [state]
    for k in range(len(run.t) - 1):
        u = law.exact_law(state, law.reference_jets(run.t[k]))[0]
        held = solve_ivp(full, (run.t[k], run.t[k] + h), state, args=(u,), method="DOP853", rtol=1e-13, atol=1e-13)
        assert held.success
        state = held.y[:, -1]
        states.append(state)
    deviation = np.max(np.abs(np.array(states) - run.state))
    assert deviation < 1e-8, deviation


def test_a_sweep_with_the_plants_parameters_is_hofa_sweeps(tmp_path):
    lagged = SOURCE / "docs" / "figures" / "seed_rotor_lag.yaml"
    options = dict(trials=6, duration=2, mismatch={"g": 0.05}, noise=1e-4)
    summary = hofa.sweep(lagged, plant={"tau": 0.03}, **options)
    expected = cli_json("sweep", lagged, "--plant", "tau=0.03", "--trials", "6", "--duration", "2", "--mismatch", "g=0.05",
                        "--noise", "1e-4", tmp_path=tmp_path)
    assert summary == expected
    assert summary != hofa.sweep(lagged, plant={"tau": 0.06}, **options)
