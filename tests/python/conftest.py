"""Shared fixtures of the Python tests: the source tree, the vgdr executable the module starts (the
same the CLI tests run) and a helper that runs it."""

import subprocess
from pathlib import Path

import pytest

import vgdr

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
TINY = DATA / "tiny_gdr.toml"


def run_cli(*args, check=True):
    """Runs `vgdr ARGS...`; returns the CompletedProcess (stdout and stderr as text)."""
    cmd = [vgdr.executable(), *[str(a) for a in args]]
    result = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if check and result.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} exited with {result.returncode}:\n{result.stdout}{result.stderr}")
    return result


@pytest.fixture(scope="session")
def demo_recordings(tmp_path_factory):
    """Four 30 s demonstration recordings (`vgdr demo-recording`) at 5, 10, 15 and 20 rpm."""
    folder = tmp_path_factory.mktemp("demo")
    files = []
    for rpm in (5, 10, 15, 20):
        f = folder / f"demo_{rpm:02d}rpm.csv"
        run_cli("demo-recording", f, "--rpm", rpm, "--duration-s", 30, "--seed", rpm)
        files.append(f)
    return files
