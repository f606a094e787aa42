"""examples/seed_in_python.py, as docs/python.md shows it: under 30 lines, and it runs."""
import os
import subprocess
import sys

from conftest import SEED, SOURCE


def test_the_example_derives_simulates_and_plots(tmp_path):
    example = SOURCE / "examples" / "seed_in_python.py"
    assert len(example.read_text().splitlines()) < 30
    done = subprocess.run([sys.executable, example, SEED], cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ, MPLBACKEND="Agg"))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("modified HOFA (Sec. III, Assumption 2) | psi (30) = ")
    assert lines[1].startswith("x: rms error 2.3") and lines[2].startswith("z: rms error 8.5")
    assert (tmp_path / "build/example/planar_quadrotor/planar_quadrotor.h").read_bytes() == \
        (SOURCE / "generated/planar_quadrotor/planar_quadrotor.h").read_bytes()
    png = (tmp_path / "seed_in_python.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000


def test_the_python_page_shows_the_example_as_it_is():
    page = (SOURCE / "docs" / "python.md").read_text()
    assert "```python\n" + (SOURCE / "examples" / "seed_in_python.py").read_text() + "```\n" in page
