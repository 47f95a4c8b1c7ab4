"""vgdr.run: the tiny coupled scenario (tests/data/tiny_gdr.toml) run from Python gives the CLI's record
byte for byte, releases the GIL while it runs, and stops cleanly at Ctrl-C with a checkpoint."""

import os
import re
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import vgdr
from conftest import ROOT, TINY


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The tiny run by the CLI (in a child process, meanwhile) and from Python, with a thread that counts
    while the Python run goes on and the progress it reported."""
    tmp = tmp_path_factory.mktemp("runs")
    cli = subprocess.Popen([vgdr.executable(), "run", str(TINY), "--quiet", "--out", str(tmp / "cli")],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ticks, progress, done = [0], [], threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        result = vgdr.run(TINY, out=tmp / "py", progress=lambda t, end: progress.append((t, end, ticks[0])))
    finally:
        done.set()
        counter.join()
    output, _ = cli.communicate()
    assert cli.returncode == 0, output
    return {"tmp": tmp, "result": result, "progress": progress, "ticks": ticks[0]}


def test_record_equals_the_cli_record_byte_for_byte(runs):
    tmp, result = runs["tmp"], runs["result"]
    cli_record = (tmp / "cli" / "record.csv").read_bytes()
    assert (tmp / "py" / "record.csv").read_bytes() == cli_record
    result.record.write_csv(tmp / "written.csv")
    assert (tmp / "written.csv").read_bytes() == cli_record
    assert result.folder == tmp / "py"
    assert result.summary["rsd_percent"] > 0
    cols = result.record.columns
    assert cols[:2] == ["time_s", "load_N"] and "truth_com_x_m" in cols
    assert all(len(result.record[c]) == len(result.record) for c in cols)
    frame = result.dataframe
    try:
        import pandas  # noqa: F401
    except ImportError:
        assert frame is None
    else:
        assert list(frame.columns) == cols and np.array_equal(frame["load_N"].to_numpy(), result.record["load_N"])


def test_the_gil_is_released_while_the_run_goes_on(runs):
    progress = runs["progress"]
    assert len(progress) >= 2
    times = [t for t, _, _ in progress]
    assert times == sorted(times) and progress[-1][0] == pytest.approx(progress[-1][1])
    # The counting thread kept running between the progress calls of the run.
    assert progress[-1][2] - progress[0][2] > 10


def test_final_bed_is_the_bed_final_csv_with_velocities(runs):
    tmp, bed = runs["tmp"], runs["result"].bed
    assert len(bed) == runs["result"].summary["bed"]["particles"]
    assert bed.positions_m.shape == (len(bed), 3) and bed.velocities_m_s.shape == (len(bed), 3)
    assert np.all(bed.radius_m > 0) and not bed.x_m.flags.writeable
    assert np.any(bed.vx_m_s != 0)
    from_file = vgdr.read_bed(tmp / "cli")  # written with 10 significant digits
    assert np.allclose(from_file.positions_m, bed.positions_m, rtol=1e-9, atol=1e-12)
    assert np.allclose(from_file.radius_m, bed.radius_m, rtol=1e-9, atol=0)


def test_ctrl_c_stops_with_a_checkpoint_and_resume_finishes_it_identically(runs):
    tmp = runs["tmp"]
    sc = vgdr.Scenario(TINY)
    sc["output.checkpoint_interval_s"] = 10.0  # checkpointing on (none is due in this short run)
    out = tmp / "interrupted"
    with pytest.raises(KeyboardInterrupt):
        vgdr.run(sc, out=out, progress=lambda t, end: os.kill(os.getpid(), signal.SIGINT))
    assert not out.exists()
    assert (tmp / "interrupted.checkpoint" / "run.json").is_file()
    resumed = vgdr.run(sc, out=out, resume=True)
    assert (resumed.folder / "record.csv").read_bytes() == (tmp / "cli" / "record.csv").read_bytes()
    assert not (tmp / "interrupted.checkpoint").exists()


def test_a_run_whose_bed_blows_up_raises_run_failure_and_bad_input_scenario_error(tmp_path):
    """An unsafe time step let through on purpose: a grain escapes during the fill (vgdr.RunFailure, the
    CLI's exit 1, nothing written); one the coupling cannot use is bad input (vgdr.ScenarioError)."""
    sc = vgdr.Scenario(TINY)
    sc["dem.allow_unsafe_timestep"] = True
    sc["dem.timestep_s"] = 5e-4
    with pytest.raises(vgdr.RunFailure, match="escaped the domain box"):
        vgdr.run(sc, out=tmp_path / "res")
    assert not (tmp_path / "res").exists()
    with pytest.raises(vgdr.ScenarioError, match="whole number of DEM steps"):
        sc["dem.timestep_s"] = 1e-3
        vgdr.run(sc, out=tmp_path / "res")
    assert issubclass(vgdr.HopperRunFailure, vgdr.RunFailure)  # one failed-run type to catch


def test_a_results_folder_refused_before_any_work_is_a_runtime_error_not_a_run_failure(tmp_path):
    """A results folder that cannot be made (its parent is a file): refused before the run starts, a
    RuntimeError naming it that is not a RunFailure (the CLI's exit 2, bad input), for run and hopper."""
    (tmp_path / "a_file").write_text("not a folder")
    refused = tmp_path / "a_file" / "res"
    hopper_file = ROOT / "bench" / "identity" / "hopper_lattice.toml"
    for call in (lambda: vgdr.run(TINY, out=refused), lambda: vgdr.hopper(hopper_file, out=refused)):
        with pytest.raises(RuntimeError, match=re.escape(str(refused))) as caught:
            call()
        assert not isinstance(caught.value, vgdr.RunFailure)
