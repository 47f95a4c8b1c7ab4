"""vgdr.analyze / read_recording / flow_index give what `vgdr analyze` and `vgdr flow-index` give."""

import json

import numpy as np
import pytest

import vgdr
from conftest import run_cli
from vgdr.runs import read_csv_columns


def read_columns(path):
    data = read_csv_columns(path)
    return data["time_s"], data["load_N"]


def cli_summary(tmp_path, recording, *flags):
    out = tmp_path / "cli"
    run_cli("analyze", recording, "--out", out, *flags)
    return json.loads((out / "summary.json").read_text())


def assert_same_summary(python_summary, cli):
    # Every key the analysis writes, to the last digit (the CLI adds its plots' expected_lines).
    for key, value in python_summary.items():
        if key == "source":
            continue
        assert cli[key] == value, key


def test_numpy_analysis_equals_vgdr_analyze(tmp_path, demo_recordings):
    rec = demo_recordings[2]  # 15 rpm
    cli = cli_summary(tmp_path, rec, "--bed-mass-kg", "0.5")
    t, load = read_columns(rec)
    result = vgdr.analyze(t, load, bed_mass_kg=0.5, speed_rpm=15)
    assert_same_summary(result.summary, cli)
    assert result.rsd_percent == cli["rsd_percent"]
    assert result.rsd_se_percent == cli["rsd_se_percent"]
    assert result.filtered.shape == load.shape
    assert result.frequency_hz.shape == result.psd.shape
    assert result.avalanches["count"] == len(result.avalanches["events"])
    assert f"{result.rsd_percent:.4g}" in run_cli("analyze", rec, "--bed-mass-kg", "0.5", "--out",
                                                  tmp_path / "again").stdout


def test_read_recording_and_options_equal_the_flags(tmp_path, demo_recordings):
    rec = demo_recordings[0]
    cli = cli_summary(tmp_path, rec, "--band", "0.2:4", "--filter", "butterworth", "--spectrum", "welch")
    recording = vgdr.read_recording(rec)
    assert recording.speed_rpm == 5
    result = vgdr.analyze(recording, band_hz=(0.2, 4), filter="butterworth", spectrum="welch")
    assert_same_summary(result.summary, cli)
    assert result.rsd_reference == "raw_mean" and result.warnings


def test_rsd_reference_equals_the_flag(tmp_path, demo_recordings):
    rec = demo_recordings[2]
    t, load = read_columns(rec)
    for flags, kwargs in [(("--rsd-reference", "sd-grams"), {"rsd_reference": "sd-grams"}),
                          (("--rsd-reference", "load-cell-full-scale", "--rig-scenario", vgdr._vgdr.default_scenario_file()),
                           {"rsd_reference": "load-cell-full-scale", "rig_scenario": vgdr._vgdr.default_scenario_file()})]:
        cli = cli_summary(tmp_path / flags[1], rec, *flags)
        result = vgdr.analyze(t, load, speed_rpm=15, **kwargs)
        assert_same_summary(result.summary, cli)
        assert result.rsd_reference == cli["rsd_reference"]["kind"]
    with pytest.raises(ValueError, match="rig-scenario"):
        vgdr.analyze(t, load, rsd_reference="load-cell-full-scale")
    with pytest.raises(ValueError, match="allowed values"):
        vgdr.analyze(t, load, rsd_reference="bed")


def test_flow_index_equals_vgdr_flow_index(tmp_path, demo_recordings):
    out = tmp_path / "fi"
    run_cli("flow-index", *demo_recordings, "--bed-mass-kg", "0.5", "--out", out)
    cli = json.loads((out / "flow_index.json").read_text())
    results = [vgdr.analyze(vgdr.read_recording(f), bed_mass_kg=0.5) for f in demo_recordings]
    fi = vgdr.flow_index(results)
    assert fi["value"] == cli["flow_index"]
    assert fi["record_se_percent"] == cli["flow_index_record_se"]
    assert vgdr.flow_index([(r.speed_rpm, r.rsd_percent) for r in results])["value"] == cli["flow_index"]


def test_bad_options_and_arrays_raise_value_error_naming_them(demo_recordings):
    t, load = read_columns(demo_recordings[0])
    with pytest.raises(ValueError, match="--bed-mass-kg must be > 0"):
        vgdr.analyze(t, load, bed_mass_kg=-1.0)
    with pytest.raises(ValueError, match="--band"):
        vgdr.analyze(t, load, band_hz=(5, 1))
    jittered = t.copy()
    jittered[100] += 0.5 * (t[1] - t[0])
    with pytest.raises(ValueError, match=r"time_s\[100\]: irregular time step"):
        vgdr.analyze(jittered, load)
    with pytest.raises(ValueError, match="flow index: missing RSD"):
        vgdr.flow_index([(5, 1.0), (10, 2.0)])


def test_sample_rate_instead_of_times_and_views_are_read_only(demo_recordings):
    t, load = read_columns(demo_recordings[1])
    rate = (len(t) - 1) / (t[-1] - t[0])
    a = vgdr.analyze(t, load, bed_mass_kg=0.5)
    b = vgdr.analyze(None, load, sample_rate_hz=rate, bed_mass_kg=0.5)
    assert a.rsd_percent == pytest.approx(b.rsd_percent, rel=1e-12)
    with pytest.raises(ValueError):
        a.filtered[0] = 1.0
