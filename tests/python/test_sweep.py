"""hofa.sweep: the summary of `hofa sweep --json`, the same for any number of threads, and the
same again when its shards run on a dask.distributed cluster."""
import os
import signal
import subprocess
import sys
import time

import pytest

import hofa
from conftest import MODELS, SEED, cli_json

TRIALS = dict(trials=8, mismatch={"g": 0.1}, noise=1e-3, delay=0.001, baseline="pid", seed=5, duration=2)
CLI = ["--trials", "8", "--mismatch", "g=0.1", "--noise", "1e-3", "--delay", "0.001", "--baseline", "pid", "--seed", "5",
       "--duration", "2"]


@pytest.fixture(scope="module")
def local():
    return hofa.sweep(SEED, **TRIALS)


def test_the_summary_is_hofa_sweep_json(tmp_path, local):
    assert local == cli_json("sweep", SEED, *CLI, tmp_path=tmp_path)
    assert local["trials"] == 8 and set(local["controllers"]) == {"hofa", "pid"}
    assert 0 < local["controllers"]["hofa"]["steady_rms"]["x"]["median"] < 1


def test_threads_change_nothing(local):
    assert hofa.sweep(SEED, **TRIALS, jobs=3) == local


@pytest.mark.skipif(not hofa.has_mujoco, reason="this build has no MuJoCo")
def test_a_sweep_in_mujoco_is_the_clis(tmp_path):
    """plant="mujoco" is `hofa sweep --plant mujoco`: the own plant's trials in the MJCF model."""
    keywords = dict(trials=4, noise=1e-3, duration=2, seed=3)
    in_mujoco = hofa.sweep(SEED, plant="mujoco", **keywords)
    assert in_mujoco == cli_json("sweep", SEED, "--trials", "4", "--noise", "1e-3", "--duration", "2", "--seed", "3",
                                 "--plant", "mujoco", tmp_path=tmp_path)
    own = hofa.sweep(SEED, **keywords)["controllers"]["hofa"]["steady_rms"]["x"]
    assert in_mujoco["controllers"]["hofa"]["steady_rms"]["x"] == pytest.approx(own, rel=1e-9)


def test_the_observer_and_a_tolerance_are_the_clis(tmp_path):
    keywords = dict(trials=3, noise=1e-4, observer=True, tolerance=0.5, duration=1, seed=2)
    expected = cli_json("sweep", MODELS / "planar_quadrotor.yaml", "--trials", "3", "--noise", "1e-4", "--observer",
                        "--tolerance", "0.5", "--duration", "1", "--seed", "2", tmp_path=tmp_path)
    assert hofa.sweep(SEED, **keywords) == expected


def test_the_start_is_the_clis(tmp_path):
    """A start apart from the noise (its sigma defaults to the noise's) reaches the trials."""
    keywords = dict(trials=3, noise=1e-4, start=0.05, duration=1, seed=2)
    expected = cli_json("sweep", SEED, "--trials", "3", "--noise", "1e-4", "--start", "0.05", "--duration", "1",
                        "--seed", "2", tmp_path=tmp_path)
    assert hofa.sweep(SEED, **keywords) == expected
    assert hofa.sweep(SEED, **dict(keywords, start=None)) != expected


@pytest.mark.parametrize("keywords, message", [
    (dict(trials=0), "trials must be a whole number from 1 to 1000000000, got 0"),
    (dict(trials=10.0), "trials must be a whole number from 1 to 1000000000, got 10.0"),
    (dict(mismatch=1), "mismatch must be a fraction in [0, 1), got '1'"),
    (dict(noise=True), "noise must be a number, got True"),
    (dict(jobs=0), "jobs must be a whole number from 1 to 1024, got 0"),
    (dict(seed=-1), "seed must be a whole number from 0 to 18446744073709551615, got -1"),
    (dict(seed=2 ** 64), "seed must be a whole number from 0 to 18446744073709551615, got 18446744073709551616"),
    (dict(seed=1.5), "seed must be a whole number from 0 to 18446744073709551615, got 1.5"),
    (dict(seed=1e3), "seed must be a whole number from 0 to 18446744073709551615, got 1000.0"),
    (dict(seed="1e3"), "seed must be a whole number from 0 to 18446744073709551615, got '1e3'"),
    (dict(seed=True), "seed must be a whole number from 0 to 18446744073709551615, got True"),
    (dict(baseline="hofa"), "baseline must be pid or linear, got 'hofa'"),
    (dict(measure="x"), "measure must be state or coordinates, got 'x'"),
    (dict(observer="yes"), "observer must be True or False"),
    (dict(duration=1e-4), "duration times rate must be a whole number of samples, 2 to 1e7, got 0.1"),
])
def test_bad_options_are_option_errors(keywords, message):
    with pytest.raises(hofa.OptionError) as raised:
        hofa.sweep(SEED, **keywords)
    assert raised.value.message == message


def test_the_largest_seed_is_the_clis(tmp_path):
    largest = 2 ** 64 - 1
    expected = cli_json("sweep", SEED, "--trials", "2", "--noise", "1e-3", "--duration", "1", "--seed", str(largest),
                        tmp_path=tmp_path)
    assert hofa.sweep(SEED, trials=2, noise=1e-3, duration=1, seed=largest) == expected
    assert hofa.sweep(SEED, trials=2, noise=1e-3, duration=1, seed=largest - 1) != expected


def test_a_dask_cluster_runs_the_shards_and_merges_the_local_summary(local):
    import distributed  # Debian python3-distributed, which scripts/setup.sh installs
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        assert hofa.sweep(SEED, **TRIALS, client=client, chunks=3) == local
        assert hofa.sweep(SEED, **TRIALS, client=client) == local  # 4 chunks per worker: 8, one trial each


@pytest.mark.parametrize("chunks", [0, 9, 2.5, True])
def test_chunks_are_checked_before_anything_is_sent(chunks):
    with pytest.raises(hofa.OptionError) as raised:
        hofa.sweep(SEED, **TRIALS, client=object(), chunks=chunks)  # a client never used
    assert raised.value.message == f"chunks must be a whole number from 1 to trials (8), got {chunks!r}"


def test_options_are_checked_before_a_cluster_is_used():
    with pytest.raises(hofa.OptionError) as raised:
        hofa.sweep(SEED, trials=0, client=object())
    assert raised.value.message.startswith("trials must be")


def test_a_spec_error_of_a_sweep_is_a_spec_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SEED.read_text().replace("order: 2", "order: 7"))
    with pytest.raises(hofa.SpecError) as raised:
        hofa.sweep(bad, trials=2)
    assert (raised.value.file, raised.value.line, raised.value.message) == (str(bad), 4, "order must be between 1 and 4, got 7")


def test_a_shard_of_another_sweep_is_refused():
    first = hofa._hofa.sweep(str(SEED), dict(hofa_sweep_options(trials=4)), "1/2")
    other = hofa._hofa.sweep(str(SEED), dict(hofa_sweep_options(trials=4, seed=1)), "2/2")
    with pytest.raises(hofa.SpecError) as raised:
        hofa._hofa.merge([("a", first), ("b", other)])
    assert raised.value.file == "b" and raised.value.message.startswith("a shard of another sweep")


def hofa_sweep_options(**changes):
    options = dict(trials=4, mismatch=0.0, noise=0.0, start=None, delay=0.0, measure="", observer=False, baseline="",
                   seed=0, jobs=1, tolerance=None, relative_tolerance=10, window="", rate=1000, duration=1.0,
                   guard_margin=hofa.default_guard_margin,
                   time_limit=None, size_limit=None, bandwidth={}, characteristic={}, plant={}, limits="")
    options.update(changes)
    return options


def test_numpy_numbers_are_numbers(local):
    import numpy as np
    assert hofa.sweep(SEED, **dict(TRIALS, trials=np.int64(8), mismatch={"g": np.float64(0.1)}, seed=np.uint8(5))) == local
    with pytest.raises(hofa.OptionError):
        hofa.sweep(SEED, **dict(TRIALS, noise=np.bool_(True)))


def test_ctrl_c_stops_a_sweep_at_once(tmp_path):
    """SIGINT during hofa.sweep's trials raises KeyboardInterrupt in the caller at once, not when a
    sweep of minutes would have ended."""
    script = tmp_path / "long_sweep.py"
    script.write_text(
        "import sys, hofa\n"
        f"hofa.sweep({str(SEED)!r}, trials=2000)\n"  # the fused law of long sweeps, compiled before the signal
        "print('ready', flush=True)\n"
        "try:\n"
        f"    hofa.sweep({str(SEED)!r}, trials=1_000_000)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(3)\n"
    )
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=dict(os.environ))
    assert child.stdout.readline() == "ready\n"
    time.sleep(0.5)
    child.send_signal(signal.SIGINT)
    try:
        out, err = child.communicate(timeout=20)  # the million trials would take about ten minutes
    except subprocess.TimeoutExpired:
        child.kill()
        raise AssertionError("hofa.sweep went on after Ctrl-C")
    assert (child.returncode, out) == (3, "interrupted\n"), err


def test_ctrl_c_stops_a_sweeps_compile(tmp_path):
    """SIGINT while hofa.sweep compiles its law stops the compiler at once: KeyboardInterrupt, and
    no law published in the cache (the compile once ran to its end, seconds on)."""
    cache = tmp_path / "cache"
    script = tmp_path / "compile.py"
    script.write_text(
        "import sys, hofa\n"
        "try:\n"
        f"    hofa.sweep({str(MODELS / 'quadrotor_6dof_rigid.yaml')!r}, trials=2000)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(3)\n"
    )
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=dict(os.environ, HOFA_CACHE_DIR=str(cache)))
    for _ in range(600):  # the compile has started once its staging directory holds the source
        if any((d / "plugin.cc").exists() for d in cache.glob(".law.staging-*") if d.is_dir()):
            break
        time.sleep(0.05)
    time.sleep(0.3)
    child.send_signal(signal.SIGINT)
    try:
        out, err = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        child.kill()
        raise AssertionError("hofa.sweep went on after Ctrl-C")
    assert (child.returncode, out) == (3, "interrupted\n"), err
    assert sorted(p.name for p in cache.iterdir()) in ([], ["objects"]), "a law was published after Ctrl-C"


def test_the_tolerances_and_the_window_are_the_commands():
    # --tolerance, --relative-tolerance and --window as keywords: the same summary as hofa sweep's.
    windowed = hofa.sweep(SEED, trials=2, duration=2, window="0.5:1.5", tolerance=0.3, relative_tolerance=2)
    plain = hofa.sweep(SEED, trials=2, duration=2)
    x = windowed["controllers"]["hofa"]
    assert x["tolerance"] == {"x": 0.3, "z": 0.3}
    assert x["relative_tolerance"]["x"] == pytest.approx(2 * x["steady_rms"]["x"]["median"] + 1e-3, rel=1e-12)
    assert x["success_rate"] == 1 and x["relative_success_rate"] == 1
    assert abs(x["steady_rms"]["x"]["median"] - plain["controllers"]["hofa"]["steady_rms"]["x"]["median"]) > 1e-3
    with pytest.raises(hofa.OptionError) as raised:
        hofa.sweep(SEED, trials=2, duration=2, window="2:1")
    assert raised.value.message.startswith("window needs START:END")
