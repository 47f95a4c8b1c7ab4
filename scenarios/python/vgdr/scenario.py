"""Scenario files from Python: a file (or a preset shipped in scenarios/) plus the overrides of
``vgdr run --set``/``--material``, validated by the same code, with the same error messages."""

import json
import math
import os
import tomllib
from pathlib import Path

from . import _vgdr


def _scenarios_dir():
    return Path(_vgdr.default_scenario_file()).parent


def presets():
    """The names of the scenarios shipped in scenarios/ (``Scenario.preset(name)``), e.g. "default"."""
    return sorted(p.stem for p in _scenarios_dir().glob("*.toml"))


def _toml_value(value):
    """A Python value as the TOML text of a ``--set key=value`` item."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if hasattr(value, "item"):  # a numpy scalar
        return _toml_value(value.item())
    raise TypeError(f"a scenario value must be a bool, number, string or list of them, not {type(value).__name__}")


def _parse_value(text):
    if text == "(unset)":
        return None
    return tomllib.loads("v = " + text)["v"]


class Scenario:
    """A scenario: its file plus ``--set`` overrides and a ``--material`` preset, as ``vgdr run`` reads it.

    ``Scenario(path)`` reads a file, ``Scenario.preset("default")`` a shipped one (see :func:`presets`).
    ``sc["rig.load_cell.stiffness_N_m"]`` reads any key by its dotted name (docs/scenario-reference.md;
    an unset optional key reads None); ``sc["run.speed_rpm"] = 10`` sets it: the scenario is read again
    with the new ``--set`` item and validated, so a bad value raises :class:`ScenarioError` (a
    ``ValueError``) naming the key, the value and the allowed range, and the scenario stays as it was.
    ``sc.material = "glass_beads"`` takes a material preset (``--material``). ``dict(sc)`` or
    ``sc.values()`` gives every key with its value.
    """

    def __init__(self, path=None, *, set=(), material=None):
        file = _vgdr.default_scenario_file() if path is None else os.fspath(path)
        self._use(_vgdr.ScenarioHandle(file, [str(s) for s in set], material))

    def _use(self, core):
        self._core = core
        self._values = None  # parsed on first use

    @classmethod
    def preset(cls, name):
        """The scenario ``scenarios/<name>.toml`` shipped with vgdr (``presets()`` lists them)."""
        path = _scenarios_dir() / f"{name}.toml"
        if not path.is_file():
            raise ValueError(f"scenario preset = {name!r} must be one of {', '.join(presets())}")
        return cls(path)

    @property
    def file(self):
        """The scenario file (absolute path)."""
        return self._core.file

    @property
    def overrides(self):
        """The ``--set`` items applied to the file, in order."""
        return list(self._core.set)

    @property
    def material(self):
        """The ``--material`` preset, or None (the file's [material])."""
        return self._core.material

    @material.setter
    def material(self, name):
        self._use(_vgdr.ScenarioHandle(self.file, self._core.set, name))

    def values(self):
        """Every key (dotted name) with its value after presets and overrides, in reference order."""
        if self._values is None:
            self._values = {}
            for line in self._core.values_text().splitlines():
                key, _, text = line.partition(" = ")
                self._values[key] = _parse_value(text)
        return dict(self._values)

    def keys(self):
        return self.values().keys()

    def __iter__(self):
        return iter(self.keys())

    def __getitem__(self, key):
        self.values()
        if key not in self._values:
            raise KeyError(f"{key}: not a scenario key (docs/scenario-reference.md lists them)")
        value = self._values[key]
        return list(value) if isinstance(value, list) else value

    def __setitem__(self, key, value):
        self.set(key, value)

    def set(self, key, value):
        """Sets ``key`` (dotted name) to ``value`` as ``vgdr run --set key=value`` does; returns self."""
        items = [s for s in self._core.set if s.partition("=")[0] != key] + [f"{key}={_toml_value(value)}"]
        self._use(_vgdr.ScenarioHandle(self.file, items, self._core.material))
        return self

    def copy(self):
        """An independent copy (the same file and overrides)."""
        return Scenario(self.file, set=self._core.set, material=self._core.material)

    def __repr__(self):
        extra = "".join(f" --set {s}" for s in self._core.set)
        if self._core.material:
            extra += f" --material {self._core.material}"
        return f"<Scenario {self.file}{extra}>"
