"""docs/tools/study_snapshot.py: what a snapshot of a study's results keeps (the finished runs'
summary.json and the study-level files, never records, frames, checkpoints, locks or unfinished runs),
that it is the same bytes for the same tree, that restore refuses to overwrite and unsafe members, and
that a calibration restored from a snapshot with runs missing resumes to the same result."""

import importlib.util
import io
import json
import tarfile
from pathlib import Path

import pytest

from conftest import DATA, ROOT, run_cli

SPEC = importlib.util.spec_from_file_location("study_snapshot", ROOT / "docs/tools/study_snapshot.py")
snap = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(snap)


def write(p: Path, text="x"):
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)


def study_tree(root: Path):
    """A calibration half done: one finished run, one under way with its checkpoint, a lock."""
    staging = root / "cal" / ".P.partial"
    write(staging / "calibration_request.json", '{"k": 1}')
    write(staging / "calibration.lock", "")
    write(staging / "K1_rpm10_seed1" / "summary.json", '{"rsd": 2.5}')
    write(staging / "K1_rpm10_seed1" / "record.csv", "t,load\n" * 1000)
    write(staging / "K1_rpm10_seed1" / "vtk" / "frame_0.vtp", "frame")
    write(staging / "K1_rpm10_seed1.log", "done")
    write(staging / ".K2_rpm10_seed1.tmp-12-34" / "record.csv", "partial")
    write(staging / "K2_rpm10_seed1.checkpoint" / "state.bin", "state")
    write(root / "cal" / "Q" / "calibration.json", '{"fitted": 1}')
    write(root / "cal" / "Q" / "rsd_vs_K.png", "png")


def test_keeps_finished_runs_summaries_and_study_files_only(tmp_path):
    study_tree(tmp_path / "res")
    kept, left_out, left_bytes = snap.select(tmp_path / "res")
    assert [p.as_posix() for p in kept] == [
        "cal/.P.partial/K1_rpm10_seed1/summary.json",
        "cal/.P.partial/K1_rpm10_seed1.log",
        "cal/.P.partial/calibration_request.json",
        "cal/Q/calibration.json",
        "cal/Q/rsd_vs_K.png",
    ]
    # the record, the frames folder, the unfinished run, the checkpoint and the lock
    assert left_out == 5
    assert left_bytes == 7000 + len("frame") + len("partial") + len("state")
    kept_no_png, _, _ = snap.select(tmp_path / "res", (".png",))
    assert [p.as_posix() for p in kept_no_png] == [p.as_posix() for p in kept if p.suffix != ".png"]


def test_same_tree_same_bytes_and_restore_gives_the_kept_files(tmp_path):
    study_tree(tmp_path / "res")
    a, b = tmp_path / "a.tar.xz", tmp_path / "b.tar.xz"
    snap.save(tmp_path / "res", a)
    (tmp_path / "res" / "cal" / "Q" / "calibration.json").touch()  # a newer time changes nothing
    snap.save(tmp_path / "res", b)
    assert a.read_bytes() == b.read_bytes()
    snap.restore(a, tmp_path / "back")
    restored = sorted(p.relative_to(tmp_path / "back").as_posix() for p in (tmp_path / "back").rglob("*") if p.is_file())
    assert restored == sorted(p.as_posix() for p in snap.select(tmp_path / "res")[0])
    assert (tmp_path / "back/cal/.P.partial/K1_rpm10_seed1/summary.json").read_text() == '{"rsd": 2.5}'


def test_restore_refuses_to_overwrite_and_unsafe_members(tmp_path):
    study_tree(tmp_path / "res")
    a = tmp_path / "a.tar.xz"
    snap.save(tmp_path / "res", a)
    with pytest.raises(snap.InputError, match="exist already"):
        snap.restore(a, tmp_path / "res")
    bad = tmp_path / "bad.tar.xz"
    with tarfile.open(bad, "w:xz") as tar:
        info = tarfile.TarInfo("../outside.txt")
        info.size = 1
        tar.addfile(info, io.BytesIO(b"x"))
    with pytest.raises(snap.InputError, match="not a plain relative file"):
        snap.restore(bad, tmp_path / "back")
    assert not (tmp_path / "outside.txt").exists()
    assert snap.main(["save", "--root", str(tmp_path / "missing"), "--out", str(tmp_path / "m.tar.xz")]) == 2


def test_a_restored_calibration_resumes_to_the_same_fit(tmp_path):
    scenario = DATA / "tiny_calibration.toml"
    args = ["calibrate", scenario, "--target-rsd", "10:2,20:3.5", "--k-range", "1:12", "--design-points", 3,
            "--refine-points", 0, "--seeds", 1, "--jobs", 2, "--quiet"]
    run_cli(*args, "--out", tmp_path / "res" / "k")
    snap.save(tmp_path / "res", tmp_path / "s.tar.xz")
    snap.restore(tmp_path / "s.tar.xz", tmp_path / "back")
    # as if the machine had been lost with the study half done: the runs left are run again
    staging = tmp_path / "back" / ".k.partial"
    (tmp_path / "back" / "k").rename(staging)
    for run in ("K12_rpm10.0_seed5", "K1_rpm20.0_seed5"):
        (staging / run / "summary.json").unlink()
        (staging / run).rmdir()
    out = run_cli(*args, "--resume", "--out", tmp_path / "back" / "k")
    before = json.loads((tmp_path / "res/k/calibration.json").read_text())
    after = json.loads((tmp_path / "back/k/calibration.json").read_text())
    before.pop("command")
    after.pop("command")
    assert after == before, out.stdout


def test_keeps_a_filter_study_runs_evaluation_and_leaves_out_excluded_folders(tmp_path):
    root = tmp_path / "filt"
    run = root / ".default-scale.partial" / "runs" / "regular_lactose_rpm5_seed1"
    write(root / ".default-scale.partial" / "filter_study_request.json", "{}")
    write(run / "summary.json", "{}")
    write(run / "filter_evaluation.json", '{"key": {}}')
    write(run / "record.csv", "t,load\n" * 100)
    write(root / "so-far" / "seeds.md", "report")
    kept, _, _ = snap.select(root, (), ("so-far",))
    assert [p.as_posix() for p in kept] == [
        ".default-scale.partial/filter_study_request.json",
        ".default-scale.partial/runs/regular_lactose_rpm5_seed1/filter_evaluation.json",
        ".default-scale.partial/runs/regular_lactose_rpm5_seed1/summary.json",
    ]
    assert "so-far/seeds.md" in [p.as_posix() for p in snap.select(root)[0]]
    assert snap.main(["save", "--root", str(root), "--out", str(tmp_path / "f.tar.xz"), "--exclude-dir", "/abs"]) == 2
