"""hofa.tune: `hofa tune`'s JSON, its designs' trials here or on a dask cluster."""

import pytest

import hofa
from conftest import MODELS, cli_json

BICOPTER = MODELS / "bicopter_mission.yaml"
OPTIONS = dict(trials=6, mismatch=0.1, noise=1e-3, delay=0.02, duration=4, shapes=["binomial", "butterworth"],
               bandwidths={"x": (3, 3, 1), "z": (2, 8, 3)}, passes=1)
CLI = ["--trials", "6", "--mismatch", "0.1", "--noise", "1e-3", "--delay", "0.02", "--duration", "4",
       "--shapes", "binomial,butterworth", "--bandwidths", "x=3:3:1", "--bandwidths", "z=2:8:3", "--passes", "1"]


@pytest.fixture(scope="module")
def local():
    return hofa.tune(BICOPTER, **OPTIONS)


def test_the_designs_and_the_choice_are_the_clis(local, tmp_path):
    assert local == cli_json("tune", BICOPTER, *CLI, tmp_path=tmp_path)
    assert len(local["designs"]) == 1 + 2 * (1 + 3)  # the spec's, then x's and z's per shape
    assert local["designs"][0]["loop"] is None
    assert local["control"].startswith("control:\n  x: {")
    assert sum(d["chosen"] for d in local["designs"]) >= 1


def test_a_dask_cluster_runs_each_designs_shards_to_the_same_result(local):
    import distributed  # Debian python3-distributed, which scripts/setup.sh installs
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert hofa.tune(BICOPTER, **OPTIONS, client=client, chunks=3) == local


def test_bad_options_are_option_errors():
    with pytest.raises(hofa.OptionError) as raised:
        hofa.tune(BICOPTER, **dict(OPTIONS, shapes=["chebyshev"]))
    assert raised.value.message == "shapes: 'chebyshev' is not a shape (binomial, butterworth, bessel, itae)"
    with pytest.raises(hofa.OptionError) as raised:
        hofa.tune(BICOPTER, **dict(OPTIONS, bandwidths={"x": (3, 3)}))
    assert raised.value.message == "bandwidths of x must be (low, high, count)"
