"""vgdr.sweep and vgdr.hopper run what `vgdr sweep` and `vgdr hopper` run (the same C++ functions)."""

import json

import numpy as np

import vgdr
from conftest import ROOT, TINY, run_cli


def test_a_one_speed_sweep_runs_the_child_vgdr_run(tmp_path):
    result = vgdr.sweep(TINY, rpm=[15], out=tmp_path / "sweep")
    assert result.exit_code == 0
    assert result.summary["materials"]
    runs = sorted(result.folder.glob("*/record.csv"))
    assert len(runs) == 1
    rec = vgdr.read_recording(runs[0])
    summary = json.loads((runs[0].parent / "summary.json").read_text())
    assert vgdr.analyze(rec, band_hz=(1, 5), bed_mass_kg=summary["bed"]["mass_full_drum_equivalent_kg"]).sd \
        == summary["filtered"]["sd"]


def test_hopper_equals_vgdr_hopper(tmp_path):
    scenario = ROOT / "bench" / "identity" / "hopper_lattice.toml"
    run_cli("hopper", scenario, "--quiet", "--out", tmp_path / "cli")
    result = vgdr.hopper(scenario, out=tmp_path / "py")
    assert (tmp_path / "py" / "discharge.csv").read_bytes() == (tmp_path / "cli" / "discharge.csv").read_bytes()
    assert result.summary["regime"] == json.loads((tmp_path / "cli" / "summary.json").read_text())["regime"]
    assert np.all(np.diff(result.discharge["discharged_mass_kg"]) >= 0)
