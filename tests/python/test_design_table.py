"""docs/tools/design_table.py: a calibration's design as a table of seed means, on constructed run
folders (finished runs only; the K-only and the K and mu_s_pp names)."""

import importlib.util
import json

from conftest import ROOT

SPEC = importlib.util.spec_from_file_location("design_table", ROOT / "docs/tools/design_table.py")
dt = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(dt)


def run(folder, name, dilation, rsd=2.0):
    (folder / name).mkdir(parents=True)
    (folder / name / "summary.json").write_text(json.dumps({"bed": {"dilation_percent": dilation}, "rsd_percent": rsd}))


def test_means_over_the_finished_seeds_per_point_and_speed(tmp_path):
    run(tmp_path, "K4_mu0.3_rpm5.0_seed1", 7.0)
    run(tmp_path, "K4_mu0.3_rpm5.0_seed2", 8.0)
    run(tmp_path, "K4_mu0.45_rpm5.0_seed1", 5.0, rsd=3.0)
    run(tmp_path, "K15.3_mu0.3_rpm10.0_seed1", 17.0)
    (tmp_path / "K15.3_mu0.3_rpm10.0_seed2").mkdir()  # under way: no summary.json
    (tmp_path / ".K4_mu0.6_rpm5.0_seed1.tmp-1-2").mkdir()
    found = dt.collect(tmp_path, "dilation")
    assert found[(4.0, 0.3)][5.0] == [7.0, 8.0]
    assert found[(15.3, 0.3)][10.0] == [17.0]
    text = dt.table(found, "dilation")
    assert "| K | mu_s_pp | 5 rpm | 10 rpm |" in text
    assert "| 4 | 0.3 | 7.50 (2) | – |" in text
    assert "| 4 | 0.45 | 5.00 (1) | – |" in text
    assert "| 15.3 | 0.3 | – | 17.00 (1) |" in text
    assert "| 4 | 0.45 | 3.00 (1) | – |" in dt.table(dt.collect(tmp_path, "rsd"), "rsd")


def test_k_only_names_and_an_empty_folder(tmp_path):
    run(tmp_path / "a", "K6.26_rpm20.0_seed3", 10.0)
    assert "| K | 20 rpm |" in dt.table(dt.collect(tmp_path / "a", "dilation"), "dilation")
    (tmp_path / "b").mkdir()
    assert dt.main([str(tmp_path / "b")]) == 2
