"""hofa.simulate(reference={output: (t, values)}): a reference as samples in numpy arrays, the
spline a CSV reference of the same numbers gives, read by the compiled law at run time."""
import os
import pathlib

import numpy as np
import pytest

import hofa
from conftest import MODELS, SEED

T = np.arange(1101) * 0.01  # sin t at 100 Hz over 11 s, as tests/test_mission.cc samples it
SINE = {"x": (T, np.sin(T))}


def cache_files():
    return sorted(p for p in pathlib.Path(os.environ["HOFA_CACHE_DIR"]).rglob("*") if p.is_file())


def test_sin_t_sampled_flies_as_the_seeds_closed_form(seed_law):
    closed, sampled = hofa.simulate(seed_law), hofa.simulate(seed_law, reference=SINE)
    for name, metrics in closed.metrics["outputs"].items():
        for key in ("rms_error", "max_error", "max_deviation_from_linear"):
            assert sampled.metrics["outputs"][name][key] == pytest.approx(metrics[key], abs=1e-9), (name, key)
    # The spline passes through the samples; z keeps the spec's 0.5 sin(2t) to the bit.
    assert np.max(np.abs(sampled.reference[::10, 0] - np.sin(sampled.t[::10]))) < 1e-15  # every 10th: a sample's t
    assert np.max(np.abs(sampled.reference[:, 0] - closed.reference[:, 0])) < 1e-9
    assert np.array_equal(sampled.reference[:, 1], closed.reference[:, 1])


def test_the_arrays_are_the_csv_reference_of_the_same_numbers(tmp_path, seed_law):
    with open(tmp_path / "ref.csv", "w") as f:
        f.write("t,x_ref\n" + "".join(f"{t!r},{x!r}\n" for t, x in zip(*SINE["x"])))  # repr: every bit
    spec = tmp_path / "seed.yaml"
    spec.write_text(SEED.read_text().replace("reference: sin(t)}", "reference: {csv: ref.csv, column: x_ref}}"))
    law = hofa.compile(spec)
    from_file, from_arrays = hofa.simulate(law), hofa.simulate(law, reference=SINE)
    for entry in ("t", "state", "input", "output", "linear_output", "reference"):
        assert np.array_equal(getattr(from_file, entry), getattr(from_arrays, entry)), entry
    assert from_arrays.metrics == from_file.metrics | {"wall_seconds": from_arrays.metrics["wall_seconds"]}
    # The seed's law (x: sin t compiled in) given the arrays flies the same path for x, to the bit;
    # z's 0.5 sin(2t) is each law's own compiled code, the same to an ulp or so.
    seed_run = hofa.simulate(seed_law, reference=SINE)
    assert np.array_equal(seed_run.reference[:, 0], from_file.reference[:, 0])
    assert np.max(np.abs(seed_run.reference[:, 1] - from_file.reference[:, 1])) < 1e-15
    assert np.max(np.abs(seed_run.state - from_file.state)) < 1e-12


def test_an_output_not_named_keeps_its_mission_path():
    law = hofa.compile(MODELS / "bicopter_mission.yaml")
    mission = hofa.simulate(law, duration=2)
    t = np.linspace(0, 14, 141)
    run = hofa.simulate(law, duration=2, reference={"z": (t, 1 + 0.1 * np.sin(t))})
    assert np.array_equal(run.reference[:, 0], mission.reference[:, 0])  # x: the mission's path
    assert np.max(np.abs(run.reference[:, 1] - (1 + 0.1 * np.sin(run.t)))) < 1e-6  # z: the samples'
    assert not np.array_equal(run.reference[:, 1], mission.reference[:, 1])


def test_a_reference_compiles_nothing(tmp_path, capfd):
    """The law of hofa.compile is the one flown: a new path is data, the cache is left as it was
    and the law keeps the spec's reference once the run is over."""
    spec = tmp_path / "fresh.yaml"
    spec.write_text(SEED.read_text().replace("{g: 9.8}", "{g: 9.8, unused_by_reference: 3}"))
    law = hofa.compile(spec)
    assert not law.from_cache
    files = cache_files()
    before = law.reference_jets(2.0)
    for scale in (1.0, 0.5, 2.0):
        run = hofa.simulate(law, duration=2, reference={"x": (T, scale * np.sin(T)), "z": (T, scale * T / 11)})
        assert run.reference[-1, 0] == pytest.approx(scale * np.sin(2.0), abs=1e-12)
    assert cache_files() == files
    assert np.array_equal(law.reference_jets(2.0), before)
    assert hofa.compile(spec).from_cache
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""


@pytest.mark.parametrize("reference, message", [
    ({"y": SINE["x"]}, "reference: 'y' is not a controlled output (x, z)"),
    ({"x": (T, np.sin(T[:-1]))}, "reference['x']: t has 1101 samples and the values 1100: they must be as many"),
    ({"x": (T[:3], np.sin(T[:3]))}, "reference['x']: a sampled reference needs 4 samples or more (it has 3)"),
    ({"x": (np.array([0, 0.1, 0.1, 0.3]), np.zeros(4))},
     "reference['x']: t[2] = 0.10000000000000001 does not follow t[1] = 0.10000000000000001: the times must increase"),
    ({"x": (np.array([0, 2, 1, 3]), np.zeros(4))},  # docs/python.md's
     "reference['x']: t[2] = 1 does not follow t[1] = 2: the times must increase"),
    ({"x": (T, np.where(T == 0.5, np.nan, np.sin(T)))}, "reference['x']: values[50] = nan is not a finite number"),
    ({"x": (np.array([0, 1, np.inf, 3]), np.zeros(4))}, "reference['x']: t[2] = inf is not a finite number"),
    ({"z": (T, np.where(T == 1, -np.inf, T))}, "reference['z']: values[100] = -inf is not a finite number"),
    ({"x": np.sin(T)}, "reference['x'] must be a pair (t, values) of 1-D arrays"),
    ({"x": (np.zeros((4, 2)), np.zeros(4))}, "reference['x']'s t must be a 1-D array, got shape (4, 2)"),
    ({"x": (T, "sin(t)")}, "reference['x']'s values must be a 1-D array of numbers"),
    ([SINE["x"]], "reference must be a dict of output: (t, values)"),
])
def test_each_refusal_is_an_option_error(seed_law, reference, message):
    with pytest.raises(hofa.OptionError) as raised:
        hofa.simulate(seed_law, duration=1, reference=reference)
    assert raised.value.message == message
    assert str(raised.value) == "error: " + message
