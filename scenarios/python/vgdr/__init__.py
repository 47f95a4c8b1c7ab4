"""vgdr -- the virtual gravitational displacement rheometer (GDR), from Python.

The same C++ code the ``vgdr`` command runs, with numpy arrays in and out:

* analysis: :func:`analyze` (numpy arrays or a :class:`Recording`), :func:`read_recording`,
  :func:`flow_index` -- as ``vgdr analyze`` and ``vgdr flow-index``;
* scenarios: :class:`Scenario` (a file or a shipped preset; read and set any key by its dotted name,
  validated as ``vgdr run --set`` is: a bad value raises :class:`ScenarioError`, a ``ValueError``);
* runs: :func:`run` (the record as numpy arrays, the summary as a dict, the results folder and the
  final bed; the GIL is released while it runs, Ctrl-C stops it), :func:`sweep`, :func:`bond_sweep`,
  :func:`hopper` -- as ``vgdr run``, ``vgdr sweep``, ``vgdr bond-sweep``, ``vgdr hopper``;
* the bed: :func:`read_bed` (a run's ``bed_final.csv``) and :attr:`RunResult.bed`.

Example::

    import vgdr
    sc = vgdr.Scenario.preset("default")
    sc["run.record_duration_s"] = 20
    result = vgdr.run(sc, out="results/py-default")
    print(result.summary["rsd_percent"], result.record["load_N"].mean())
"""

from . import _vgdr
from ._vgdr import ScenarioError, HopperRunFailure, RunFailure, Recording, ParticleState
from .analysis import AnalysisResult, analyze, read_recording, flow_index
from .scenario import Scenario, presets
from .runs import Record, RunResult, StudyResult, run, sweep, bond_sweep, hopper, read_bed, executable

__version__ = _vgdr.__version__
git_describe = _vgdr.git_describe

__all__ = [
    "AnalysisResult", "HopperRunFailure", "ParticleState", "Record", "Recording", "RunFailure", "RunResult",
    "Scenario", "ScenarioError", "StudyResult", "analyze", "bond_sweep", "executable", "flow_index",
    "hopper", "presets", "read_bed", "read_recording", "run", "sweep",
]
