"""hofa.compile: the law's functions on numpy arrays, checked against the seed's equations written
out by hand (eq. 35, 41) at random points, and their shape errors."""
import numpy as np
import pytest

import hofa
from conftest import MODELS


def random_points(law, count=50, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        state = rng.uniform(-1, 1, len(law.state_names))
        yield state, law.reference_jets(rng.uniform(0, 10)), rng.uniform(-1, 1, len(law.input_names))


def test_names_and_values_are_the_specs(seed_law):
    law = seed_law
    assert law.model == "planar_quadrotor" and law.order == 2
    assert law.state_names == ["x", "z", "theta", "x'", "z'", "theta'"]
    assert law.input_names == ["u1", "u2"] and law.output_names == ["x", "z"]
    assert law.coordinate_names == ["x", "z", "theta"]
    assert law.parameter_names == ["g"] and list(law.parameters) == [9.8]
    assert list(law.gains) == [1296, 864, 216, 24, 1296, 432, 36, 64, 16, 64, 8]
    assert law.singularity_names == ["det_L", "det_Gamma"]
    assert law.disturbance_names == ["x", "z", "theta"]
    assert list(law.initial_state) == [0] * 6


def test_the_plant_is_eq_35_and_its_parts(seed_law):
    law = seed_law
    for state, _, u in random_points(law):
        x, z, theta, dx, dz, dtheta = state
        expected = [dx, dz, dtheta, u[0] * np.sin(theta), u[0] * np.cos(theta) - 9.8, u[1]]
        assert np.allclose(law.plant(state, u), expected, rtol=0, atol=1e-14)
        parts = law.plant_parts(state)
        assert parts.shape == (6, 3)
        assert np.allclose(parts[:, 0] + parts[:, 1:] @ u, law.plant(state, u), rtol=0, atol=1e-14)
        assert np.allclose(law.plant(state, u, parameters=[1.6])[4], u[0] * np.cos(theta) - 1.6, rtol=0, atol=1e-14)


def test_the_exact_law_closes_the_z_loop_and_u1_is_alpha(seed_law):
    law = seed_law
    for state, r, _ in random_points(law):
        x, z, theta, dx, dz, dtheta = state
        v = 64 * r[1, 0] + 8 * r[1, 1]  # v = b_0 z_ref + b_1 z_ref'
        alpha = (v + 9.8 - 64 * z - 16 * dz) / np.cos(theta)  # eq. (41) for the seed
        assert law.leftover_law(state, r)[0] == pytest.approx(alpha, rel=1e-13)
        u = law.exact_law(state, r)
        assert u[0] == pytest.approx(alpha, rel=1e-13)
        # z'' of the plant under u is the assigned loop's: z'' = v - a_1 z' - a_0 z.
        assert law.plant(state, u)[4] == pytest.approx(v - 16 * dz - 64 * z, rel=1e-12, abs=1e-12)
        assert law.singularity_measures(state, r)[0] == pytest.approx(np.cos(theta), rel=1e-15)
        assert law.guard_activations == 0


def test_other_gains_are_other_loops(seed_law):
    law = seed_law
    gains = law.gains.copy()
    gains[7:9] = [25, 10]  # z: s^2 + 10 s + 25
    state, r, _ = next(random_points(law))
    u = law.exact_law(state, r, gains=gains)
    v = 64 * r[1, 0] + 8 * r[1, 1]
    assert law.plant(state, u)[4] == pytest.approx(v - 10 * state[4] - 25 * state[1], rel=1e-12)


def test_the_guard_counts_a_singular_divisor(seed_law):
    law = seed_law
    state = np.array([0, 0, np.pi / 2, 0, 0, 0])  # cos(theta) = 0: det L vanishes (Remark 3)
    u = law.exact_law(state, law.reference_jets(0))
    assert np.all(np.isfinite(u)) and law.guard_activations > 0


def test_the_guard_clips_a_small_divisor_to_the_margin(seed_law):
    # A divisor of 1e-4 is clipped to the margin 1e-2 and counted once; without the guard the law
    # would divide by 1e-4 (u1 = 9.8e4, u2 = 4.32e6) and count nothing.
    law = seed_law
    r = np.zeros_like(law.reference_jets(0))
    state = np.array([0, 0, np.arccos(1e-4), 0, 0, 0])  # det L = cos(theta) = 1e-4: u1 = g / det L
    assert law.exact_law(state, r)[0] == pytest.approx(980, rel=1e-9) and law.guard_activations == 1
    r[1, 0] = (1e-4 - 9.8) / 64  # det Gamma = u1 = 64 r_z + g = 1e-4 at theta = 0
    r[0, 1] = 1  # u2 = b_x_1 x_ref' / det Gamma = 432 / det Gamma
    assert law.exact_law(np.zeros(6), r)[1] == pytest.approx(43200, rel=1e-9) and law.guard_activations == 1


def test_the_other_functions_run_at_their_shapes(seed_law):
    law = seed_law
    state, r, u = next(random_points(law))
    assert law.output_jets(state, r).shape == (6,)  # x^(0~3), z^(0~1)
    assert np.allclose(law.output_jets(state, r)[[0, 4]], law.outputs_of(state))
    jets = np.zeros((1, 3))
    jets[0, 0] = law.leftover_law(state, r)[0]
    assert law.paper_law(state, jets, r).shape == (1,)
    assert np.allclose(law.saturated_law(state, r, [-1e9], [1e9]), law.exact_law(state, r))
    assert np.allclose(law.input_map_at(), np.eye(2))
    estimate = np.concatenate([state, np.zeros(3)])  # the state and a lumped disturbance per coordinate
    assert law.observer_step(estimate, state[:3], u, 1e-3).shape == (9,)
    assert np.allclose(law.rejecting_law(state, r, np.zeros(3)), law.exact_law(state, r))


@pytest.mark.parametrize("call, message", [
    (lambda l: l.exact_law(np.zeros(5), l.reference_jets(0)), "state must have shape (6,), got (5,)"),
    (lambda l: l.exact_law(np.zeros(6), np.zeros((2, 3))), "reference must have shape (2, 4), got (2, 3)"),
    (lambda l: l.exact_law(np.zeros(6), l.reference_jets(0), parameters=[1, 2]), "parameters must have shape (1,), got (2,)"),
    (lambda l: l.exact_law(np.zeros(6), l.reference_jets(0), gains=np.zeros(3)), "gains must have shape (11,), got (3,)"),
    (lambda l: l.plant(np.zeros((6, 1)), np.zeros(2)), "state must have shape (6,), got (6, 1)"),
    (lambda l: l.plant(np.zeros(6), np.zeros(3)), "input must have shape (2,), got (3,)"),
    (lambda l: l.paper_law(np.zeros(6), np.zeros(3), l.reference_jets(0)), "uz1_jets must have shape (1, 3), got (3,)"),
    (lambda l: l.exact_law("six", l.reference_jets(0)), "state must be an array of numbers"),
])
def test_a_wrong_shape_is_a_value_error_naming_the_shape(seed_law, call, message):
    with pytest.raises(ValueError) as raised:
        call(seed_law)
    assert str(raised.value) == message


def test_any_array_layout_is_the_same_point(seed_law):
    law = seed_law
    state, r, _ = next(random_points(law))
    u = law.exact_law(state, r)
    assert np.array_equal(law.exact_law(list(state), r.tolist()), u)  # lists
    assert np.array_equal(law.exact_law(state, np.ascontiguousarray(r)), u)  # C order
    wide = np.zeros((2, 8))
    wide[:, ::2] = r
    assert np.array_equal(law.exact_law(state[::-1][::-1], wide[:, ::2]), u)  # strided views
    assert np.array_equal(law.exact_law(state.astype(np.float32).astype(np.float64), r), law.exact_law(
        state.astype(np.float32), r))  # other dtypes converted


@pytest.mark.parametrize("margin", [0, -1, float("nan"), float("inf")])
def test_a_margin_that_is_not_positive_is_refused(seed_law, margin):
    with pytest.raises(hofa.OptionError) as raised:
        seed_law.exact_law(np.zeros(6), seed_law.reference_jets(0), margin=margin)
    assert raised.value.message == f"margin must be a positive finite number, got {margin:g}".replace("inf", "inf")


def test_a_spec_error_of_compile_is_a_spec_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((MODELS / "planar_quadrotor.yaml").read_text().replace("u1*sin(theta)", "u1*sin(theta"))
    with pytest.raises(hofa.SpecError) as raised:
        hofa.compile(bad)
    assert (raised.value.file, raised.value.line, raised.value.column) == (str(bad), 9, 18)  # the x dynamics


def test_two_laws_of_one_process_stay_apart():
    # Each compiled law is loaded through a descriptor of its verified file; a later law whose
    # descriptor reuses an earlier one's number must still be itself (Law::load).
    laws = [hofa.compile(MODELS / name) for name in ("planar_quadrotor.yaml", "two_link_arm.yaml")]
    assert [l.model for l in laws] == ["planar_quadrotor", "two_link_arm"]
    for _ in range(3):
        arm = hofa.compile(MODELS / "two_link_arm.yaml")
        seed = hofa.compile(MODELS / "planar_quadrotor.yaml")
        assert (arm.model, seed.model) == ("two_link_arm", "planar_quadrotor")
        del arm


def test_a_law_without_a_function_says_so():
    law = hofa.compile(MODELS / "flexible_joint.yaml")  # the original method: no u_z1, no leftover law
    with pytest.raises(ValueError) as raised:  # before the arguments are read
        law.leftover_law(np.zeros(1), law.reference_jets(0))
    assert str(raised.value) == "the law of flexible_joint has no leftover_law"


def test_the_package_says_nothing_and_counts_the_cache_hits(tmp_path, capfd):
    """A library prints nothing: the law tells whether it came from the cache (hofa sim says it
    on stderr). The first compile of a fresh copy builds it; every later call is a cache hit."""
    spec = tmp_path / "fresh.yaml"
    spec.write_text((MODELS / "planar_quadrotor.yaml").read_text().replace("{g: 9.8}", "{g: 9.8, unused_here: 2}"))
    first = hofa.compile(spec)
    hits = [hofa.compile(spec).from_cache for _ in range(3)]
    hofa.sweep(spec, trials=2, duration=1)
    assert not first.from_cache and hits == [True, True, True]
    assert first.shared_object.endswith("law.so")
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""
