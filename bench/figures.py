"""What the figure scripts of bench/ share: a gnuplot script rendered to a PNG file, no shell."""
import subprocess


def write_png(script, path):
    """Runs gnuplot on the lines of `script` (which set a pngcairo terminal and `set output`) and
    writes what it prints to `path`."""
    png = subprocess.run(["gnuplot"], input="\n".join(script).encode(), capture_output=True, check=True).stdout
    with open(path, "wb") as f:
        f.write(png)
