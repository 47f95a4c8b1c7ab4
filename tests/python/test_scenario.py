"""vgdr.Scenario reads and sets keys as `vgdr run --set` does, with the CLI's errors."""

import pytest

import vgdr
from conftest import TINY, run_cli


def test_keys_read_back_after_presets_and_set():
    sc = vgdr.Scenario(TINY)
    assert sc["run.speed_rpm"] == 15
    assert sc["analysis.band_lo_hz"] == 1
    assert sc["analysis.filter"] == "brick-wall"
    assert sc["run.counterweight_preload_fraction"] == 0.5
    assert sc["analysis.density_kg_m3"] is None
    sc["run.speed_rpm"] = 10
    sc["analysis.filter"] = "butterworth"
    sc.set("rig.load_cell.stiffness_N_m", 2.5e5)
    assert sc["run.speed_rpm"] == 10 and sc["analysis.filter"] == "butterworth"
    assert sc["rig.load_cell.stiffness_N_m"] == 2.5e5
    sc["run.speed_rpm"] = 12.5
    assert sc.overrides == ["analysis.filter=\"butterworth\"", "rig.load_cell.stiffness_N_m=250000.0",
                            "run.speed_rpm=12.5"]
    assert "material.bond_number" in dict(sc.values())


def test_a_bad_value_raises_the_cli_error_naming_key_and_range():
    sc = vgdr.Scenario(TINY)
    with pytest.raises(vgdr.ScenarioError) as err:
        sc["run.speed_rpm"] = 100
    message = str(err.value)
    assert isinstance(err.value, ValueError)
    assert "run.speed_rpm" in message and "(0, 60]" in message
    assert sc["run.speed_rpm"] == 15  # unchanged
    cli = run_cli("check", TINY, check=False)  # `vgdr check` has no --set; `vgdr run --set` reports it
    assert cli.returncode == 0
    cli = run_cli("run", TINY, "--set", "run.speed_rpm=100", "--out", "/nonexistent/never", check=False)
    assert cli.returncode == 2
    assert f"vgdr: error: {message}" in cli.stderr


def test_unknown_keys_and_presets_are_named():
    sc = vgdr.Scenario(TINY)
    with pytest.raises(ValueError, match="run.no_such_key"):
        sc["run.no_such_key"] = 1
    with pytest.raises(KeyError, match="run.no_such_key"):
        sc["run.no_such_key"]
    with pytest.raises(ValueError, match="default"):
        vgdr.Scenario.preset("no_such_preset")
    assert "default" in vgdr.presets()
    assert vgdr.Scenario.preset("default")["run.kind"] == "gdr"
    sc.material = "glass_beads"
    assert sc["material.name"] != vgdr.Scenario(TINY)["material.name"]
    with pytest.raises(ValueError, match="material"):
        vgdr.Scenario(TINY, set=["material.bond_number=3"], material="glass_beads")
