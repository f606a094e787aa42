"""hofa.simulate and hofa.sweep with bandwidth= and characteristic=: a loop's design at run time,
the spec edited to it to the bit, from the law already compiled."""
import os
import pathlib

import numpy as np
import pytest

import hofa
from conftest import SEED


def specs(tmp_path):
    """The seed without its transfers, and the same with x at (s+3)^4 and z at (s+5)^2."""
    a = SEED.read_text().replace(", transfer: 36/(s+6)^2", "").replace(", transfer: 8/(s+8)", "")
    b = a.replace("(s+6)^4", "(s+3)^4").replace("s^2+16*s+64", "(s+5)^2")
    (tmp_path / "a.yaml").write_text(a)
    (tmp_path / "b.yaml").write_text(b)
    return tmp_path / "a.yaml", tmp_path / "b.yaml"


def cache_files():
    return sorted(p for p in pathlib.Path(os.environ["HOFA_CACHE_DIR"]).rglob("*") if p.is_file())


def test_a_design_at_run_time_is_the_spec_edited_and_compiles_nothing(tmp_path):
    a, b = specs(tmp_path)
    law = hofa.compile(a)
    before = cache_files()
    overridden = hofa.simulate(law, characteristic={"x": "(s+3)^4"}, bandwidth={"z": 5})
    assert cache_files() == before
    edited = hofa.simulate(hofa.compile(b))
    for entry in ("t", "state", "input", "output", "linear_output", "reference"):
        assert np.array_equal(getattr(overridden, entry), getattr(edited, entry)), entry
    assert not np.array_equal(hofa.simulate(law).state, overridden.state)
    options = dict(trials=6, noise=1e-4)
    assert hofa.sweep(a, characteristic={"x": "(s+3)^4"}, bandwidth={"z": 5}, **options) == hofa.sweep(b, **options)


def test_a_design_given_wrong_is_refused(tmp_path, seed_law):
    a, _ = specs(tmp_path)
    with pytest.raises(hofa.Error, match=r"the characteristic polynomial of 'x' has degree 3; the law's loop has degree 4"):
        hofa.simulate(hofa.compile(a), characteristic={"x": "(s+6)^3"})
    with pytest.raises(hofa.Error, match=r"'y' is not a controlled output \(x, z\)"):
        hofa.simulate(seed_law, bandwidth={"y": 3})
    with pytest.raises(hofa.Error, match=r"bandwidth must be a dict"):
        hofa.simulate(seed_law, bandwidth=3)
