"""The examples in examples/ run on tiny inputs: four 30 s demonstration recordings for the RSD-vs-rpm
analysis, and the tiny coupled scenario at two Bond numbers for the K sweep."""

import subprocess
import sys

import pytest

from conftest import ROOT, TINY

pytest.importorskip("matplotlib")


def run_example(name, *args):
    result = subprocess.run([sys.executable, str(ROOT / "examples" / name), *[str(a) for a in args]],
                            capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def test_rsd_vs_rpm_of_four_recordings(tmp_path, demo_recordings):
    plot = tmp_path / "rsd_vs_rpm.png"
    out = run_example("rsd_vs_rpm.py", *demo_recordings, "--bed-mass-kg", "0.5", "--out", plot)
    assert "flow index" in out and out.count(" rpm: RSD ") == 4
    assert plot.stat().st_size > 0


def test_k_sweep_of_the_tiny_scenario(tmp_path):
    out = run_example("k_sweep.py", TINY, "--k", "0", "10", "--jobs", "2", "--out", tmp_path / "k")
    assert "K = 0:" in out and "K = 10:" in out
    assert (tmp_path / "k" / "k_sweep_python.png").stat().st_size > 0
