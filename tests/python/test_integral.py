"""A law with integral action from Python: its reference arrays have a last column of integrals,
which the laws read, and hofa.simulate flies the loop that keeps them as hofa sim does."""
import numpy as np

import hofa
from conftest import MODELS, hofa_cli

INTEGRAL = MODELS / "planar_quadrotor_integral.yaml"


def test_the_laws_read_the_integrals_after_the_reference_jets():
    law = hofa.compile(INTEGRAL)
    r = law.reference_jets(2.0)
    assert r.shape[0] == 2 and np.all(r[:, -1] == 0)  # the integrals' column, 0 from reference_jets
    state = np.full(6, 0.1)
    u = law.exact_law(state, r)
    r[1, -1] = 0.01  # z's integral: the thrust it holds
    shifted = law.exact_law(state, r)
    assert shifted[0] != u[0]
    # y^(d) = ... - a_0 xi: the z loop's thrust moves by m a_z_0 xi_z (a_z_0 = 64 of (s+4)^3, m = 1.5)
    assert abs((u[0] - shifted[0]) - 1.5 * 64 * 0.01 / np.cos(0.1)) < 1e-9 * abs(u[0])


def test_simulate_under_mass_error_and_wind_is_hofa_sims_run(tmp_path):
    law = hofa.compile(INTEGRAL)
    run = hofa.simulate(law, duration=20, plant={"m": 1.65}, disturbance={"x": "0.5"})
    assert run.metrics["outputs"]["x"]["steady_rms_error"] < 1e-6
    assert run.metrics["outputs"]["z"]["steady_rms_error"] < 1e-6
    _, out, _ = hofa_cli("sim", INTEGRAL, "--duration", 20, "--plant", "m=1.65", "--disturbance", "x=0.5", "--csv", "-")
    rows = np.array([[float(v) for v in line.split(",")] for line in out.splitlines()[1:]])
    assert np.array_equal(rows[:, 7:9], run.input)  # F, tau as applied, to the bit
