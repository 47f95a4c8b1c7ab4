"""Runs from Python through the functions the ``vgdr`` command calls: one GDR run (``vgdr run``),
the sweeps (``vgdr sweep``, ``vgdr bond-sweep``: child ``vgdr`` processes, see :func:`executable`)
and one hopper discharge (``vgdr hopper``)."""

import json
import os
from pathlib import Path

import numpy as np

from . import _vgdr
from .scenario import Scenario


def executable():
    """The ``vgdr`` executable the sweeps start as their child runs: $VGDR_EXECUTABLE, else the one
    installed in the package (``pip install .``: vgdr/bin/vgdr), else the build tree's."""
    env = os.environ.get("VGDR_EXECUTABLE")
    if env:
        return env
    packaged = Path(__file__).parent / "bin" / "vgdr"
    if packaged.is_file():
        return str(packaged)
    return _vgdr.build_executable


def _scenario(scenario):
    if isinstance(scenario, Scenario):
        return scenario
    return Scenario(scenario)


def _out(out, prefix, file):
    return os.fspath(out) if out is not None else f"results/{prefix}{Path(file).stem}"


def read_csv_columns(path):
    """A CSV results file (header line, '#' comment lines allowed) as {column: numpy array}."""
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2).reshape(-1, len(names))
    return {name: data[:, i].copy() for i, name in enumerate(names)}


def _read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


class Record:
    """A run's record (what its record.csv holds, from memory): the load cell (``load_N``) and every channel as numpy arrays (read-only views).

    ``record["truth_com_x_m"]``, ``record.columns`` (time_s, load_N, the truth channels, in file order),
    ``record.time_s``, ``len(record)``; ``record.to_dataframe()`` gives a pandas DataFrame when pandas
    is installed; ``record.write_csv(path)`` writes it as ``vgdr run`` does; ``record.recording`` is the
    :class:`Recording` (for :func:`analyze`).
    """

    def __init__(self, recording):
        self.recording = recording

    @property
    def columns(self):
        return ["time_s", self.recording.load_column_name] + list(self.recording.channel_names)

    @property
    def time_s(self):
        return self.recording.time_s

    def __getitem__(self, name):
        if name == "time_s":
            return self.recording.time_s
        if name == self.recording.load_column_name:
            return self.recording.load
        return self.recording.channel(name)

    def __len__(self):
        return len(self.recording)

    def to_dict(self):
        """Every column as a numpy array, in file order."""
        return {c: self[c] for c in self.columns}

    def to_dataframe(self):
        """The record as a pandas DataFrame (pandas is optional: ImportError when it is missing)."""
        import pandas  # noqa: PLC0415 -- optional dependency
        return pandas.DataFrame(self.to_dict())

    def write_csv(self, path):
        self.recording.write_csv(os.fspath(path))

    def __repr__(self):
        return f"<Record {len(self)} samples at {self.recording.sample_rate_hz:g} Hz, {len(self.columns)} columns>"


class RunResult:
    """What :func:`run` returns.

    ``folder`` (the results folder, a Path), ``summary`` (summary.json as a dict), ``record`` (a
    :class:`Record`), ``dataframe`` (the record as a pandas DataFrame, or None without pandas),
    ``bed`` (the final bed as a :class:`ParticleState`: ``x_m``, ``vx_m_s``, ``radius_m``, ... as
    zero-copy numpy views, ``positions_m`` and ``velocities_m_s`` as (n, 3) arrays; None for an
    empty-cylinder run), ``exit_code`` (0).
    """

    def __init__(self, folder, exit_code, bed, recording):
        self.folder = Path(folder)
        self.exit_code = exit_code
        self.bed = bed
        self.summary = _read_json(self.folder / "summary.json")
        self.record = Record(recording)

    @property
    def dataframe(self):
        try:
            return self.record.to_dataframe()
        except ImportError:
            return None

    def __repr__(self):
        return f"<RunResult {self.folder}: RSD {self.summary.get('rsd_percent')} %>"


class StudyResult:
    """What :func:`sweep`, :func:`bond_sweep` and :func:`hopper` return: ``folder`` (a Path),
    ``summary`` (the study's JSON as a dict: sweep.json, bond_sweep.json or summary.json; None for a
    sweep stopped at ``stop_at_s``) and ``exit_code`` (0, or 3 when a sweep's runs stopped at
    ``stop_at_s``)."""

    def __init__(self, folder, exit_code, summary_name):
        self.folder = Path(folder)
        self.exit_code = exit_code
        file = self.folder / summary_name
        self.summary = _read_json(file) if exit_code == 0 and file.is_file() else None

    def __repr__(self):
        return f"<StudyResult {self.folder} (exit code {self.exit_code})>"


def run(scenario=None, out=None, progress=None, *, quiet=True, stop_at_s=None, resume=False):
    """Runs one virtual GDR experiment, as ``vgdr run SCENARIO --out OUT`` does (the same C++ run).

    ``scenario``: a :class:`Scenario`, a scenario file, or None (the default experiment); ``out``: the
    results folder (default results/<scenario name>). ``progress(time_s, end_s)`` is called from this
    thread a few times a second with the simulated time [s]; ``quiet=False`` prints the progress line
    on stderr. The GIL is released while the simulation runs (other Python threads go on); Ctrl-C
    (KeyboardInterrupt) or an exception from ``progress`` stops it at the next pass of the time loop
    (during the fill and settle, when the loop starts), writing a checkpoint when the scenario checkpoints (``output.checkpoint_interval_s > 0``), which
    ``resume=True`` (or ``vgdr run --resume OUT``) continues bit-identically; the exception is re-raised.
    ``stop_at_s`` stops at that simulated time with a checkpoint (exit code 3, no results yet: returns
    None). Returns a :class:`RunResult`. A run that fails (the bed's state became invalid, its results
    could not be written) raises :class:`RunFailure`; bad input :class:`ScenarioError` or ValueError; a
    results folder refused before any work (its parent cannot be made or written) RuntimeError.
    """
    sc = _scenario(scenario)
    out = _out(out, "", sc.file)
    stop = None if stop_at_s is None else float(stop_at_s)
    outcome = _vgdr.run(sc._core, out, quiet, stop, resume, progress)
    if outcome.exit_code == _vgdr.RUN_STOPPED_EXIT_CODE:
        return None
    return RunResult(outcome.out_dir, outcome.exit_code, outcome.final_bed, outcome.record)


def _material_list(sc, materials):
    if materials is not None:
        return [str(m) for m in materials]
    return [sc.material] if sc.material else []


def sweep(scenario, rpm=(5, 10, 15, 20), *, seeds=1, materials=None, jobs=0, threads_per_run=0, out=None,
          quiet=True, resume=False, stop_at_s=None):
    """``vgdr sweep``: the scenario at each speed in ``rpm`` (and ``seeds`` seeds, and ``materials``
    presets), RSD per speed and the flow index (sweep.json), each run a child ``vgdr run`` (see
    :func:`executable`) on this machine's run farm: ``jobs`` runs at once (0: the cores /
    ``threads_per_run``), ``threads_per_run`` DEM threads each (0: the scenario's dem.threads). For
    many machines, run ``mpirun -np P vgdr sweep ...`` instead (docs/cluster.md). A :class:`Scenario`'s ``--set`` items and material go to every run. The runs'
    folders (record.csv, summary.json) are inside ``folder``. Returns a :class:`StudyResult`. When runs
    fail it raises :class:`RunFailure` naming them (the staging folder kept for ``resume=True``).
    """
    sc = _scenario(scenario)
    o = _vgdr.SweepOptions()
    o.speeds_rpm = [float(r) for r in rpm]
    o.seeds = int(seeds)
    o.materials = _material_list(sc, materials)
    o.jobs = int(jobs)
    o.threads_per_run = int(threads_per_run)
    o.set = list(sc.overrides)
    o.quiet = quiet
    o.resume = resume
    o.stop_at_s = None if stop_at_s is None else float(stop_at_s)
    out = _out(out, "sweep-", sc.file)
    return StudyResult(out, _vgdr.sweep(sc.file, o, out, executable()), "sweep.json")


def bond_sweep(scenario, bond_numbers=(0, 3, 6, 9, 12, 15), *, jobs=0, out=None, quiet=True):
    """``vgdr bond-sweep``: the scenario at each Bond number K (material.bond_number): RSD, avalanche
    regime and SD of the moment of inertia per K (bond_sweep.json), each run a child ``vgdr run``. A
    :class:`Scenario`'s ``--set`` items go to every run. Returns a :class:`StudyResult`."""
    sc = _scenario(scenario)
    if sc.material:
        raise ValueError("bond_sweep: a --material preset cannot be combined (vgdr bond-sweep has no --material)")
    o = _vgdr.BondSweepOptions()
    o.bond_numbers = [float(k) for k in bond_numbers]
    o.set = list(sc.overrides)
    o.jobs = int(jobs)
    o.quiet = quiet
    out = _out(out, "bond-sweep-", sc.file)
    return StudyResult(out, _vgdr.bond_sweep(sc.file, o, out, executable()), "bond_sweep.json")


def hopper(scenario_file, out=None, *, quiet=True):
    """``vgdr hopper``: one hopper discharge (a hopper scenario file, e.g. scenarios/hopper_flow.toml)
    and its flow regime. Returns a :class:`StudyResult` (summary.json as ``summary``, the discharge
    curve as ``discharge``: discharge.csv's columns as numpy arrays). A run that fails raises
    :class:`HopperRunFailure`; bad input :class:`ScenarioError`; a results folder refused before any
    work RuntimeError (as :func:`run`)."""
    file = os.fspath(scenario_file)
    out = _out(out, "hopper-", file)
    result = StudyResult(out, _vgdr.hopper(file, out, quiet), "summary.json")
    result.discharge = read_csv_columns(result.folder / "discharge.csv")
    return result


def read_bed(path):
    """A run's final bed from its bed_final.csv (or the results folder holding it): ``positions_m``
    (n, 3) and ``radius_m`` as zero-copy numpy views, ``meta`` (the file's "# key = value" lines).
    Velocities are not in the file: :attr:`RunResult.bed` has them."""
    path = Path(path)
    if path.is_dir():
        path = path / "bed_final.csv"
    return _vgdr.read_bed_file(str(path))
