"""The pytest suite of the hofa package: run by ctest (tests/CMakeLists.txt) with the build's
package on PYTHONPATH, the hofa CLI in HOFA_BINARY and the sources in HOFA_SOURCE_DIR."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("HOFA_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
MODELS = SOURCE / "models"
SEED = MODELS / "planar_quadrotor.yaml"


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory):
    """A law cache of the session's own, as hofa sim would use: the package and the CLI share it."""
    cache = tmp_path_factory.mktemp("cache")
    os.environ["HOFA_CACHE_DIR"] = str(cache)
    yield cache


def hofa_cli(*arguments, check=True):
    """The hofa CLI's run: (exit status, stdout, stderr)."""
    done = subprocess.run([os.environ["HOFA_BINARY"], *map(str, arguments)], capture_output=True, text=True)
    if check and done.returncode not in (0, 2):
        raise AssertionError(f"hofa {' '.join(map(str, arguments))} failed: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def cli_json(*arguments, tmp_path):
    """The JSON that `hofa ARGUMENTS --json FILE` writes, parsed."""
    path = tmp_path / "out.json"
    hofa_cli(*arguments, "--json", path)
    return json.loads(path.read_text())


@pytest.fixture(scope="session")
def seed_law():
    import hofa
    return hofa.compile(SEED)
