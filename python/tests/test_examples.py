"""The examples run and write their PNGs."""

import pathlib
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


def run_example(name, tmp_path, *args):
    subprocess.run([sys.executable, str(EXAMPLES / name), str(tmp_path), *args], check=True)
    png = tmp_path / name.replace(".py", ".png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_domain_of_attraction(tmp_path):
    run_example("domain_of_attraction.py", tmp_path, "--spacing", "0.2")


def test_stream_course(tmp_path):
    run_example("stream_course.py", tmp_path, "--length", "25")
