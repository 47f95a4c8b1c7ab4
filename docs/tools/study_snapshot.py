#!/usr/bin/env python3
"""Keeps what a long study has finished through the loss of the machine it runs on.

A study of the run farm (sweep, calibrate, hopper-matrix) reads nothing of a finished run but its
summary.json: a run folder with summary.json is finished (and is never run again), one without it, or
a staging folder's ".<run>.tmp-*" folder, is started again. So a study's whole progress is its request,
its finished runs' summary.json and its study-level outputs: a few hundred kB where the run folders
(records, filtered signals, plots, frames, checkpoints) hold gigabytes. `save` writes that part of a
results tree into one deterministic .tar.xz (same tree, same bytes: sorted, no times or owners), to be
committed; `restore` unpacks it where the study will look for it, and the study's own --resume then
runs only what is missing. Restore to the root it was saved from: a study's request names its scenario
file by its absolute path (issue 28's scenarios live in its results tree), and --resume refuses another.

    study_snapshot.py save --root /work/val-results --out docs/study-state/val-results.tar.xz [--exclude-suffix .png]
    study_snapshot.py restore --archive docs/study-state/val-results.tar.xz --root /work/val-results

A filter study (vgdr filter-study) reads more of a finished run: its analysis, which the study keeps
in the run's filter_evaluation.json (scenarios/studies/filter_run_evaluation.h) once it or
--report-finished has evaluated the run; kept here too, it stands for the record, which is not. A
finished filter-study run without that file is restored without anything to report it from (the study
then says so and names the run): run --report-finished before saving (docs/tools/save_study_state.sh).

    study_snapshot.py save --root /work/filter-results --out docs/study-state/filter-results.tar.xz --exclude-dir so-far
"""

import argparse
import io
import lzma
import sys
import tarfile
from pathlib import Path

RUN_MARKER = "summary.json"  # a run folder holding it is finished
# Inside a finished run folder only these are kept (what a study reads, and where a reused run came from).
RUN_KEEP = {"summary.json", "reused_from.txt", "filter_evaluation.json"}
# Folders never kept: frames, checkpoints of unfinished runs.
SKIP_DIR_SUFFIXES = (".checkpoint",)
SKIP_DIR_NAMES = {"vtk"}
# Files never kept: locks (held by a running study), and anything this large outside run folders.
SKIP_FILE_SUFFIXES = (".lock",)
MAX_FILE_BYTES = 2 * 1024 * 1024
MANIFEST = "SNAPSHOT.txt"


class InputError(Exception):
    pass


def skipped_dir(d: Path) -> bool:
    """An unfinished run (".<name>.tmp-<pid>-<n>"), its checkpoint, or VTK frames."""
    return (d.name in SKIP_DIR_NAMES or d.name.endswith(SKIP_DIR_SUFFIXES) or
            (d.name.startswith(".") and ".tmp-" in d.name))


def select(root: Path, exclude_suffixes=(), exclude_dirs=()):
    """The files of `root` a snapshot keeps, relative to it and sorted, and (count, bytes) left out;
    files ending in one of `exclude_suffixes`, and the folders at the paths `exclude_dirs` (relative to
    `root`), are left out too."""
    excluded = {Path(d) for d in exclude_dirs}
    kept, left_out, left_bytes = [], 0, 0

    def walk(d: Path, in_run: bool):
        nonlocal left_out, left_bytes
        in_run = in_run or (d / RUN_MARKER).is_file()
        for entry in sorted(d.iterdir(), key=lambda p: p.name):
            if entry.is_symlink():
                continue
            if entry.is_dir():
                if skipped_dir(entry) or entry.relative_to(root) in excluded:
                    left_out += 1
                    left_bytes += sum(f.stat().st_size for f in entry.rglob("*") if f.is_file())
                else:
                    walk(entry, in_run)
                continue
            size = entry.stat().st_size
            keep = (entry.name in RUN_KEEP) if in_run else (
                not entry.name.endswith(SKIP_FILE_SUFFIXES + tuple(exclude_suffixes)) and size <= MAX_FILE_BYTES)
            if keep:
                kept.append(entry.relative_to(root))
            else:
                left_out += 1
                left_bytes += size

    walk(root, False)
    return kept, left_out, left_bytes


def add_bytes(tar: tarfile.TarFile, name: str, data: bytes):
    info = tarfile.TarInfo(name)
    info.size = len(data)
    info.mode = 0o644
    info.mtime = 0
    tar.addfile(info, io.BytesIO(data))


def save(root: Path, out: Path, exclude_suffixes=(), exclude_dirs=()):
    if not root.is_dir():
        raise InputError(f"--root {root}: not a folder")
    for d in exclude_dirs:
        if Path(d).is_absolute() or ".." in Path(d).parts:
            raise InputError(f"--exclude-dir {d}: give a folder relative to --root")
    kept, left_out, left_bytes = select(root, exclude_suffixes, exclude_dirs)
    kept_bytes = sum((root / f).stat().st_size for f in kept)
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w", format=tarfile.PAX_FORMAT) as tar:
        add_bytes(tar, MANIFEST, (f"root = {root}\nfiles = {len(kept)}\nbytes = {kept_bytes}\n"
                                  f"left_out = {left_out}\nleft_out_bytes = {left_bytes}\n").encode())
        for f in kept:
            add_bytes(tar, f.as_posix(), (root / f).read_bytes())
    data = lzma.compress(buf.getvalue(), preset=9)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name("." + out.name + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(out)  # atomic: an interrupted save leaves the previous snapshot
    print(f"{out}: {len(kept)} files ({kept_bytes} B, {len(data)} B compressed) of {root}; "
          f"left out {left_out} entries ({left_bytes} B: records, plots, frames, unfinished runs)")


def restore(archive: Path, root: Path):
    if not archive.is_file():
        raise InputError(f"--archive {archive}: no such file")
    with tarfile.open(archive, mode="r:xz") as tar:
        members = tar.getmembers()
        for m in members:
            p = Path(m.name)
            if not m.isfile() or p.is_absolute() or ".." in p.parts:
                raise InputError(f"{archive}: member {m.name!r} is not a plain relative file")
        existing = [m.name for m in members if m.name != MANIFEST and (root / m.name).exists()]
        if existing:
            raise InputError(f"--root {root}: {len(existing)} of the archive's files exist already "
                             f"(e.g. {existing[0]}); restore into a missing or empty folder")
        for m in members:
            if m.name == MANIFEST:
                continue
            dest = root / m.name
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_bytes(tar.extractfile(m).read())
    print(f"{root}: restored {len(members) - 1} files from {archive}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("save")
    s.add_argument("--root", type=Path, required=True)
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--exclude-suffix", action="append", default=[], help="leave out files ending so (repeatable)")
    s.add_argument("--exclude-dir", action="append", default=[],
                   help="leave out this folder, relative to --root (repeatable)")
    r = sub.add_parser("restore")
    r.add_argument("--archive", type=Path, required=True)
    r.add_argument("--root", type=Path, required=True)
    a = ap.parse_args(argv)
    try:
        save(a.root, a.out, a.exclude_suffix, a.exclude_dir) if a.cmd == "save" else restore(a.archive, a.root)
    except InputError as e:
        print(f"study_snapshot.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
