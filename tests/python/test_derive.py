"""hofa.check and hofa.derive: the CLI's summary and files, and its errors as exceptions."""
import os
import re

import pytest

import hofa
from conftest import MODELS, SEED, SOURCE, hofa_cli


def without_budget(text):
    return [line for line in text.splitlines() if not line.startswith("budget:")]  # the time varies


@pytest.mark.parametrize("model", sorted(p.name for p in MODELS.glob("*.yaml")))
def test_check_is_the_cli_summary_as_data(model):
    summary = hofa.check(MODELS / model)
    _, out, _ = hofa_cli("check", MODELS / model)
    assert without_budget(summary["text"]) == without_budget(out)
    # The data are the text's: the partition, psi and each function's operation count.
    p = summary["partition"]
    assert f"partition: z1 = [{', '.join(p['z1'])}], z2 = [{', '.join(p['z2'])}]" in out
    for i, psi in enumerate(summary["psi"]):
        assert f"psi[{i}]  (30) = {psi}\n" in out
    for name, count in summary["operations"].items():
        assert f"  {name}: {count}\n" in out
    assert summary["model"] == model[:-5] and summary["method"] in out


def test_the_seed_summary_holds_the_design():
    s = hofa.check(SEED)
    assert s["coordinates"] == ["x", "z", "theta"] and s["inputs"] == ["u1", "u2"] and s["order"] == 2
    assert s["zeta"] == [["0", "cos(theta)*u1"]]  # eq. (30) for the seed
    assert s["singularities"]["det_L"]["measure"] == "cos(theta)"
    x, z = s["loops"]
    assert x["characteristic"] == [1296, 864, 216, 24] and x["numerator"] == [1296, 432, 36]  # (s+6)^4, 36 (s+6)^2
    assert z["characteristic"] == [64, 16] and z["numerator"] == [64, 8]


@pytest.mark.parametrize("target, precision, committed", [
    ("cpp", "double", "generated/planar_quadrotor"),
    ("c", "double", "generated/c/planar_quadrotor"),
    ("c", "float", "generated/c_float/planar_quadrotor")])
def test_derive_writes_the_committed_files(tmp_path, target, precision, committed):
    summary = hofa.derive(SEED, tmp_path, target=target, precision=precision)
    assert summary["written"] == f"{tmp_path}/planar_quadrotor/"
    written = sorted(p.name for p in (tmp_path / "planar_quadrotor").iterdir())
    expected = sorted(p.name for p in (SOURCE / committed).iterdir())
    assert written == expected
    for name in written:
        assert (tmp_path / "planar_quadrotor" / name).read_bytes() == (SOURCE / committed / name).read_bytes(), name


def test_derive_names_the_files(tmp_path):
    hofa.derive(SEED, tmp_path, target="c", name="pq")
    assert sorted(p.name for p in (tmp_path / "pq").iterdir()) == ["pq.c", "pq.h"]


def spec_with(tmp_path, old, new):
    text = SEED.read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new", [
    ("x: u1*sin(theta)", "x: u1*sin(thetq)"),           # an unknown symbol
    ("z2: [z, theta]", "z2: [z, z]"),                    # a partition the method refuses
    ("reference: sin(t)}", "reference: sin(t}"),         # a YAML error
])
def test_a_spec_error_is_the_cli_diagnostic_with_its_place(tmp_path, old, new):
    path = spec_with(tmp_path, old, new)
    status, _, err = hofa_cli("check", path, check=False)
    assert status == 1
    with pytest.raises(hofa.SpecError) as raised:
        hofa.check(path)
    e = raised.value
    assert str(e) == err.strip()
    where = re.match(r"(.*?):(\d+):(\d+): error: (.*)", err.strip(), re.S)
    assert where, err
    assert (e.file, e.line, e.column, e.message) == (where[1], int(where[2]), int(where[3]), where[4])
    assert e.file == str(path) and e.line > 0
    with pytest.raises(hofa.SpecError):  # derive refuses it too, and writes nothing
        hofa.derive(path, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_missing_spec_is_a_spec_error_of_the_whole_file(tmp_path):
    with pytest.raises(hofa.SpecError) as raised:
        hofa.check(tmp_path / "none.yaml")
    assert (raised.value.file, raised.value.line, raised.value.message) == (str(tmp_path / "none.yaml"), 0,
                                                                            "cannot open spec file")


@pytest.mark.parametrize("keywords, message", [
    (dict(target="rust"), "hofa derive: target must be cpp or c, got 'rust'"),
    (dict(precision="float"), "hofa derive: precision float needs target c"),
    (dict(target="c", name="9lives"), "hofa derive: name '9lives' is not an identifier"),
])
def test_bad_derive_options_are_option_errors(tmp_path, keywords, message):
    with pytest.raises(hofa.OptionError) as raised:
        hofa.derive(SEED, tmp_path, **keywords)
    assert raised.value.message == message and isinstance(raised.value, ValueError)
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("keywords, message", [
    (dict(time_limit=float("nan")), "time_limit must be a positive finite number of seconds, at most 1e+06, got nan"),
    (dict(time_limit=float("inf")), "time_limit must be a positive finite number of seconds, at most 1e+06, got inf"),
    (dict(time_limit=0), "time_limit must be a positive finite number of seconds, at most 1e+06, got 0"),
    (dict(size_limit=float("nan")), "size_limit must be a whole number from 1 to 1000000000, got nan"),
])
def test_budget_limits_must_be_finite(tmp_path, keywords, message):
    # NaN or inf seconds would disable the budget and its watchdog: refused before any work.
    for call in (lambda: hofa.check(SEED, **keywords), lambda: hofa.derive(SEED, tmp_path, **keywords),
                 lambda: hofa.compile(SEED, **keywords)):
        with pytest.raises(hofa.OptionError) as raised:
            call()
        assert raised.value.message == message
    assert not any(tmp_path.iterdir())


def test_a_yaml_alias_bomb_is_a_spec_error(tmp_path):
    # Ten levels of lists of ten aliases stand for 10^10 nodes: refused at the first anchor, as a
    # SpecError the caller catches (the watchdog once ended the interpreter instead).
    bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"a{level}: &a{level} [" + ", ".join([f"*a{level - 1}"] * 10) + "]\n" for level in range(1, 10))
    path = tmp_path / "bomb.yaml"
    path.write_text(bomb + SEED.read_text())
    for call in (hofa.check, hofa.compile):
        with pytest.raises(hofa.SpecError) as raised:
            call(path)
        assert (raised.value.file, raised.value.line, raised.value.column, raised.value.message) == (
            str(path), 1, 5, "a YAML anchor (&a0): a spec writes each value out where it is used")


def test_the_hosts_alarm_survives_a_derivation():
    # The derivation's watchdog borrows SIGALRM and the real-time timer; Python's come back, the
    # timer less the time the derivation took.
    import signal
    import time
    fired = []
    previous = signal.signal(signal.SIGALRM, lambda *_: fired.append(time.monotonic()))
    try:
        signal.setitimer(signal.ITIMER_REAL, 5.0)
        began = time.monotonic()
        hofa.check(SEED)
        left = signal.getitimer(signal.ITIMER_REAL)[0]
        assert 0 < left <= 5.0 - (time.monotonic() - began) + 0.05
        signal.setitimer(signal.ITIMER_REAL, 0.05)  # and it still fires
        time.sleep(0.3)
        assert len(fired) == 1
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@pytest.mark.parametrize("model", ["planar_quadrotor", "quadrotor_6dof_rigid"])
def test_check_against_mujoco_is_the_clis(model):
    spec = MODELS / (model + ".yaml")
    if not hofa.has_mujoco:  # a build without libmujoco-dev says so
        with pytest.raises(hofa.SpecError) as raised:
            hofa.check(spec, plant="mujoco")
        assert "built without MuJoCo" in raised.value.message
        return
    _, out, _ = hofa_cli("check", spec, "--plant", "mujoco")
    mujoco = hofa.check(spec, plant="mujoco")
    assert mujoco["text"] == out
    assert 0 < mujoco["largest_relative_difference"] < 1e-10
    assert f"({mujoco['acceleration']} at " in out and mujoco["acceleration"].endswith("''")
    assert mujoco["state"].shape == (len(hofa.compile(spec).state_names),)


@pytest.mark.skipif(not hofa.has_mujoco, reason="a build without libmujoco-dev (tested above)")
def test_a_check_against_mujoco_that_fails_is_the_clis_error(tmp_path):
    (tmp_path / "planar_quadrotor.xml").write_text((MODELS / "planar_quadrotor.xml").read_text())
    bad = tmp_path / "bad.yaml"
    bad.write_text(SEED.read_text().replace("theta: pitch}", "theta: {joint: pitch, sign: -1}}"))
    status, _, err = hofa_cli("check", bad, "--plant", "mujoco", check=False)
    assert status == 1
    with pytest.raises(hofa.SpecError) as raised:
        hofa.check(bad, plant="mujoco")
    assert str(raised.value) == err.strip().splitlines()[-1]
    assert (raised.value.line, raised.value.column) == (30, 41)
    assert raised.value.message.startswith("the spec's theta'' is not the MJCF model's")
    with pytest.raises(hofa.OptionError) as refused:
        hofa.check(SEED, plant="own")
    assert refused.value.message == "plant must be None or \"mujoco\", got 'own'"


@pytest.mark.skipif(not hofa.has_mujoco, reason="a build without libmujoco-dev (tested above)")
def test_a_hostile_mjcf_bundle_is_an_error_in_this_process(tmp_path):
    # A chain of 5000 includes (MuJoCo's loader overflows its stack on it) and a mesh that is
    # /dev/zero: each a SpecError at the model's entry, and this process goes on.
    model = (MODELS / "planar_quadrotor.xml").read_text()
    (tmp_path / "bad.yaml").write_text(SEED.read_text())
    (tmp_path / "planar_quadrotor.xml").write_text(model.replace("<worldbody>", '<include file="i1.xml"/><worldbody>'))
    for k in range(1, 5001):
        (tmp_path / f"i{k}.xml").write_text(f'<mujoco><include file="i{k + 1}.xml"/></mujoco>' if k < 5000 else "<mujoco/>")
    with pytest.raises(hofa.SpecError) as raised:
        hofa.check(tmp_path / "bad.yaml", plant="mujoco")
    assert (raised.value.line, raised.value.column) == (29, 10)
    assert raised.value.message == (f"the include '{tmp_path}/i10.xml' of the MJCF model '{tmp_path}/planar_quadrotor.xml' "
                                    "includes 'i11.xml' more than 10 files deep (an include in an included file counts one "
                                    "deeper)")
    (tmp_path / "planar_quadrotor.xml").write_text(
        model.replace("<worldbody>", '<asset><mesh name="m" file="m.obj"/></asset><worldbody>'))
    (tmp_path / "m.obj").symlink_to("/dev/zero")
    with pytest.raises(hofa.SpecError) as raised:
        hofa.check(tmp_path / "bad.yaml", plant="mujoco")
    assert raised.value.message == (f"the mesh '{tmp_path}/m.obj' of the MJCF model '{tmp_path}/planar_quadrotor.xml' is "
                                    "a character device, not a regular file")
    assert hofa.check(SEED, plant="mujoco")["largest_relative_difference"] < 1e-10


def test_derive_replaces_only_a_directory_it_wrote(tmp_path):
    """hofa.derive(out_dir=) keeps a user's directory of the model's name, as hofa derive -o does."""
    mine = tmp_path / "planar_quadrotor"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    with pytest.raises(hofa.SpecError) as refused:
        hofa.derive(SEED, out_dir=str(tmp_path))
    assert str(refused.value) == (f"{mine}: error: hofa derive replaces only a directory it wrote, and this holds "
                                  "'notes.txt', which hofa does not write; remove it or choose another output directory")
    assert (mine / "notes.txt").read_text() == "mine"


def test_the_build_has_mujoco_where_it_was_configured_with_it():
    """A build configured with MuJoCo (the default, -DHOFA_WITH_MUJOCO=ON) has it, so that its
    MuJoCo tests run rather than skip; only a build configured without it skips them."""
    if "HOFA_WITH_MUJOCO" not in os.environ:
        pytest.skip("run outside ctest: the build's configuration is unknown")
    assert hofa.has_mujoco == (os.environ["HOFA_WITH_MUJOCO"] == "1")
