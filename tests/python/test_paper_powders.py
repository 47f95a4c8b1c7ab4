"""scenarios/studies/validation/paper_powders.py: the validation run's targets, hopper material and
collected table (issue 28), on constructed inputs and on the repository's presets and the Table-4
matrix of today's presets (docs/figures/hopper-matrix/cells.csv)."""

import importlib.util
import json
import math
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SPEC = importlib.util.spec_from_file_location("paper_powders", ROOT / "scenarios/studies/validation/paper_powders.py")
pp = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(pp)

POWDERS = ["fast_flo_lactose", "avicel_ph102", "avicel_ph101", "regular_lactose"]


def sweep(material, fi, sd, runs=(3, 3, 3, 3)):
    return {"materials": {material: {"flow_index": fi, "flow_index_sd": sd,
                                     "speeds": [{"speed_rpm": r, "runs": n} for r, n in zip((5, 10, 15, 20), runs)]}}}


def test_anchor_flow_index_is_the_mean_with_the_seed_se():
    fi, se, n = pp.anchor_flow_index(sweep("a", 2.5, 0.06, runs=(3, 4, 3, 3)), "a")
    assert (fi, n) == (2.5, 3)
    assert se == pytest.approx(0.06 / math.sqrt(3))


@pytest.mark.parametrize("doc, message", [
    (sweep("a", 2.5, 0.06), "no materials.b"),
    (sweep("b", 2.5, 0.06, runs=(1, 3, 3, 3)), ">= 2 seeds"),
    (sweep("b", float("nan"), 0.06), "not finite"),
    (sweep("b", 2.5, -0.1), "negative"),
])
def test_anchor_flow_index_refuses_bad_sweeps(doc, message):
    with pytest.raises(pp.InputError, match=message):
        pp.anchor_flow_index(doc, "b")


def test_targets_keep_the_paper_ratios_and_map_the_anchor_to_itself():
    t = pp.flow_index_targets(2.0, 0.1, {"a": 20.0, "b": 30.0}, "a")
    assert t["a"] == (2.0, 0.1)
    assert t["b"][0] == pytest.approx(3.0) and t["b"][1] == pytest.approx(0.15)
    with pytest.raises(pp.InputError, match="anchor 'c'"):
        pp.flow_index_targets(2.0, 0.1, {"a": 20.0}, "c")


def test_dilation_csv_is_read_and_checked():
    assert pp.read_dilation_csv("# c\nmaterial,dilation_percent\na,11\nb,15\n") == {"a": 11.0, "b": 15.0}
    with pytest.raises(pp.InputError, match="twice"):
        pp.read_dilation_csv("material,dilation_percent\na,11\na,12\n")
    with pytest.raises(pp.InputError, match="header"):
        pp.read_dilation_csv("name,dilation\na,11\n")
    with pytest.raises(pp.InputError, match="must be > 0"):
        pp.read_dilation_csv("material,dilation_percent\na,0\n")


def test_the_repository_table3_file_and_presets_give_the_four_targets():
    dilation = pp.read_dilation_csv((ROOT / "scenarios/studies/validation/paper_table3_dilation.csv").read_text())
    presets = pp.load_presets(ROOT / "scenarios/materials", sorted(dilation))
    paper_fi = {p: m["paper_flow_index"] for p, m in presets.items()}
    doc = pp.targets_document("fast_flo_lactose", 2.4, 0.02, 3, paper_fi, dilation)
    assert sorted(doc["powders"]) == sorted(POWDERS)
    ratio = paper_fi["regular_lactose"] / paper_fi["fast_flo_lactose"]
    assert doc["powders"]["regular_lactose"]["flow_index_percent"] == pytest.approx(2.4 * ratio)
    assert pp.target_arg(doc, "fast_flo_lactose", "flow_index") == "2.4:0.02"
    assert pp.target_arg(doc, "regular_lactose", "dilation_percent") == f"{dilation['regular_lactose']:g}"
    with pytest.raises(pp.InputError, match="quantity"):
        pp.target_arg(doc, "regular_lactose", "rsd")
    with pytest.raises(pp.InputError, match="no Table 3 dilation"):
        pp.targets_document("fast_flo_lactose", 2.4, 0.02, 3, paper_fi, {"fast_flo_lactose": 11.0})


CELLS = [(35.0, 0.5, "FF"), (75.0, 0.5, "MF"), (75.0, 1.0, "NF")]


def test_hopper_material_appends_the_paper_cells_as_toml():
    text = pp.hopper_material_text('[material]\nname = "x_calibrated"\nbond_number = 7.5\n', CELLS)
    m = tomllib.loads(text)["material"]
    assert m["bond_number"] == 7.5
    assert pp.paper_cells(m) == CELLS
    # A calibrated file that carries the same cells (vgdr calibrate copies them) passes unchanged;
    # other cells are refused.
    assert pp.hopper_material_text(text, CELLS) == text
    with pytest.raises(pp.InputError, match="already"):
        pp.hopper_material_text(text, CELLS[:-1])


def test_paper_cells_refuse_an_unknown_regime():
    with pytest.raises(pp.InputError, match="regime = 'XF'"):
        pp.paper_cells({"paper_hopper_regimes": [{"wall_angle_deg": 35, "orifice_in": 0.5, "regime": "XF"}]})


def test_agreement_counts_regime_and_flow_and_skips_missing_predictions():
    assert pp.agreement(["FF", "NF", "MF", None], ["FF", "IF", "NF", "MF"]) == (1, 1, 3)
    assert pp.agreement(["IF", "NF"], ["MF", "NF"]) == (1, 2, 2)


PRESET_CELLS = ROOT / "docs/figures/hopper-matrix/cells.csv"


def test_the_presets_cells_of_the_2026_12_24_matrix_give_its_14_and_17_of_28():
    presets = pp.load_presets(ROOT / "scenarios/materials", POWDERS)
    cells = pp.preset_predictions(pp.read_cells_csv(PRESET_CELLS.read_text()), presets, PRESET_CELLS)
    same = flow = n = 0
    for p in POWDERS:
        paper = [c[2] for c in pp.paper_cells(presets[p])]
        s, f, c = pp.agreement([r for r, _ in cells[p]], paper)
        same, flow, n = same + s, flow + f, n + c
    assert (same, flow, n) == (14, 17, 28)  # docs/hopper.md, "The same matrix on the engine of 2026-12-24"


def test_preset_predictions_refuse_a_missing_powder_and_a_paper_regime_other_than_the_presets():
    presets = pp.load_presets(ROOT / "scenarios/materials", ["regular_lactose"])
    header = "material,wall_angle_deg,orifice_in,seeds,majority_regime,label,paper_regime\n"
    with pytest.raises(pp.InputError, match="no rows of regular_lactose"):
        pp.preset_predictions(pp.read_cells_csv(header + "x,35,0.5,3,NF,NF,NF\n"), presets, "c.csv")
    wrong = pp.read_cells_csv(header + "regular_lactose,35,0.5,3,NF,NF 3/3,FF\n")
    with pytest.raises(pp.InputError, match="c.csv: regular_lactose at 35 deg / 0.5 in. has the paper regime FF"):
        pp.preset_predictions(wrong, presets, "c.csv")
    one = pp.preset_predictions(pp.read_cells_csv(header + "regular_lactose,35,0.5,3,NF,NF 3/3,NF\n"), presets, "c.csv")
    assert one["regular_lactose"][0] == ("NF", "NF 3/3")
    assert one["regular_lactose"][1:] == [(None, "not run")] * 6


CSV_HEADER = "material,wall_angle_deg,orifice_in,seeds,majority_regime,label\n"


def test_predicted_cells_match_the_paper_cells_and_leave_missing_or_failed_ones_out():
    rows = pp.read_cells_csv(CSV_HEADER + 'x,35,0.5,3,NF,"NF 2/3 (FF 1/3)"\nx,75,0.5,3,ERR,"ERR 3/3"\n')
    assert pp.predicted_cells(rows, CELLS) == [("NF", "NF 2/3 (FF 1/3)"), (None, "ERR 3/3"), (None, "not run")]
    two = pp.read_cells_csv(CSV_HEADER + "x,35,0.5,3,NF,NF\ny,35,0.5,3,NF,NF\n")
    with pytest.raises(pp.InputError, match="2 materials"):
        pp.predicted_cells(two, CELLS)


def test_dilation_near_fit_takes_the_design_k_nearest_in_log():
    runs = [{"run": "a", "bond_number": 4.0, "dilation_percent": 6.0},
            {"run": "b", "bond_number": 9.8, "dilation_percent": 10.0},
            {"run": "c", "bond_number": 9.8, "dilation_percent": 12.0}]
    assert pp.dilation_near_fit(runs, 7.0) == (9.8, None, 11.0, 2)  # ln(9.8/7) < ln(7/4)


def test_dilation_near_fit_of_stage_2_takes_the_friction_column_of_the_fit():
    runs = [{"run": f"r{i}", "bond_number": k, "mu_s_pp": mu, "dilation_percent": d}
            for i, (k, mu, d) in enumerate([(6.26, 0.3, 9.0), (6.26, 0.3, 8.8), (6.26, 0.45, 7.0), (6.26, 0.6, 6.0),
                                            (4.0, 0.3, 5.6)])]
    assert pp.dilation_near_fit(runs, 6.06, 0.3) == (6.26, 0.3, 8.9, 2)
    assert pp.dilation_near_fit(runs, 6.06, 0.58) == (6.26, 0.6, 6.0, 1)


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def write_targets(results):
    """targets.json of the four powders in a results folder: the Fast-Flo anchor at 2.4 +- 0.02 % over 3
    seeds, the presets' paper flow indices, every dilation 10 %."""
    presets = pp.load_presets(ROOT / "scenarios/materials", POWDERS)
    doc = pp.targets_document("fast_flo_lactose", 2.4, 0.02, 3, {p: m["paper_flow_index"] for p, m in presets.items()},
                              {p: 10.0 for p in POWDERS})
    write(results / "targets.json", json.dumps(doc))


def test_collect_reports_a_finished_powder_a_partial_step_and_the_agreement(tmp_path):
    write_targets(tmp_path)
    (tmp_path / "anchor").mkdir()
    fitted = {"best": 12.0, "lo_68": 10.0, "hi_68": 14.0, "lo_open": False, "hi_open": True}
    cal = {"fitted": {"bond_number": fitted}, "chi2_min": 0.5,
           "residuals": [{"what": "flow index", "model": 4.1, "model_se": 0.1, "target": 4.2, "pull": -0.7}],
           "runs": [{"run": "r", "bond_number": 12.0, "dilation_percent": 9.0}], "warnings": []}
    write(tmp_path / "calibrate-K/regular_lactose/calibration.json", json.dumps(cal))
    cells = "".join(f'regular_lactose_calibrated,{a:g},{o:g},3,{r},"{r} 3/3"\n'
                    for a, o, r in [(35, 0.5, "NF"), (45, 0.5, "NF"), (55, 0.5, "FF"), (65, 0.5, "NF"),
                                    (75, 0.5, "NF"), (75, 0.75, "NF"), (75, 1.0, "NF")])
    write(tmp_path / "hoppers-K/regular_lactose/matrix/cells.csv", CSV_HEADER + cells)
    partial = tmp_path / "calibrate-K/.fast_flo_lactose.partial/K4_rpm05.0_seed1"
    partial.mkdir(parents=True)
    (partial / "summary.json").write_text(json.dumps({"rsd_percent": 2.0, "bed": {"dilation_percent": 5.0}}))
    text = pp.collect(tmp_path, ROOT / "scenarios/materials", PRESET_CELLS)
    assert "**12** (10 – >= 14)" in text
    assert "9.0 (K 12, 1 runs)" in text
    assert "calibrated 6/7 cells with the paper's regime, 6/7 right on flow vs no flow" in text
    assert "today's presets on the same cells 7/7 and 7/7" in text
    assert "| calibrate-K/fast_flo_lactose | partial: 1 runs finished |" in text
    assert "| calibrate-K/avicel_ph101 | not started |" in text
    assert "| hoppers-K-mu/all (the map of the four) | not started |" in text
    assert "| 4 |  | 1 | 2.000 |  | 5.0 |" in text  # its finished run, no flow index with one speed
    assert "nan" not in text and "inf" not in text


def test_cells_section_counts_the_presets_on_the_cells_the_calibration_predicted():
    presets = pp.load_presets(ROOT / "scenarios/materials", ["fast_flo_lactose"])
    cells = pp.preset_predictions(pp.read_cells_csv(PRESET_CELLS.read_text()), presets, PRESET_CELLS)
    # The 2026-12-24 matrix: Fast-Flo's preset has NF in every cell but 75 deg / 1.0 in. (FF; paper MF).
    prediction = [(None, "not run")] * 2 + [("FF", "FF 3/3")] + [(None, "not run")] * 3 + [("NF", "NF 2/3 (FF 1/3)")]
    text = pp.cells_section("t", ["fast_flo_lactose"], presets, cells, {"fast_flo_lactose": prediction})
    assert "calibrated 1/2 cells with the paper's regime, 1/2 right on flow vs no flow" in text
    assert "today's presets on the same cells 0/2 and 1/2" in text
    row = "| fast_flo_lactose | today's preset | " + " | ".join(label for _, label in cells["fast_flo_lactose"])
    assert row + " | 0/7 | 1/7 |" in text


def test_main_writes_the_targets_file_atomically_and_fails_clearly(tmp_path, capsys):
    anchor = tmp_path / "sweep.json"
    anchor.write_text(json.dumps(sweep("fast_flo_lactose", 2.4, 0.03)))
    out = tmp_path / "targets.json"
    args = ["targets", "--anchor-sweep", str(anchor), "--anchor", "fast_flo_lactose", "--materials-dir",
            str(ROOT / "scenarios/materials"), "--dilation", str(ROOT / "scenarios/studies/validation/paper_table3_dilation.csv"),
            "--out", str(out)]
    assert pp.main(args) == 0
    assert json.loads(out.read_text())["anchor"]["flow_index_percent"] == 2.4
    assert {f.name for f in tmp_path.iterdir()} == {"sweep.json", "targets.json"}  # no temporary left
    assert pp.main(["target-arg", "--targets", str(out), "--powder", "glass_beads", "--quantity", "flow_index"]) == 2
    assert "no powder 'glass_beads'" in capsys.readouterr().err


def test_run_names_of_calibrate_are_parsed():
    assert pp.parse_run_name("K9.8_rpm05.0_seed2") == (9.8, None, 5.0, 2)
    assert pp.parse_run_name("K15.3_mu0.6_rpm20.0_seed3") == (15.3, 0.6, 20.0, 3)
    assert pp.parse_run_name("K4_rpm05.0_seed1.checkpoint") is None
    assert pp.parse_run_name("calibration.lock") is None


def test_partial_design_points_average_the_seeds_and_give_a_flow_index_only_when_every_speed_ran():
    runs = [(4.0, None, 5.0, 1, 1.0, 6.0), (4.0, None, 5.0, 2, 2.0, 8.0), (4.0, None, 10.0, 1, 3.0, 7.0),
            (9.8, None, 5.0, 1, 2.5, 9.0)]
    points = pp.partial_design_points(runs, (5.0, 10.0))
    assert list(points) == [(4.0, None), (9.8, None)]
    assert points[(4.0, None)] == {"runs": 3, "rsd": {5.0: 1.5, 10.0: 3.0}, "flow_index": 2.25, "dilation": 7.0}
    assert points[(9.8, None)]["flow_index"] is None  # 10 rpm not run yet
    text = pp.partial_section("calibrate-K/x", points)
    assert "PARTIAL" in text and "| 4 |  | 3 | 1.500 | 3.000 | 2.250 | 7.0 |" in text


def test_collect_lists_the_finished_runs_of_a_running_calibration(tmp_path):
    write_targets(tmp_path)
    for name, rsd in (("K4_rpm05.0_seed1", 1.25), ("K4_rpm05.0_seed2", 1.75)):
        write(tmp_path / f"calibrate-K/.regular_lactose.partial/{name}/summary.json",
              json.dumps({"rsd_percent": rsd, "bed": {"dilation_percent": 8.0}}))
    (tmp_path / "calibrate-K/.regular_lactose.partial/K4_rpm10.0_seed1.checkpoint").mkdir()
    text = pp.collect(tmp_path, ROOT / "scenarios/materials", PRESET_CELLS)
    assert "### calibrate-K/regular_lactose: PARTIAL" in text
    assert "| 4 |  | 2 | 1.500 |  | 8.0 |" in text  # one speed of four: no flow index yet
    assert "| calibrate-K/regular_lactose | partial: 2 runs finished |" in text
    (tmp_path / "calibrate-K/.regular_lactose.partial/K4_rpm05.0_seed1/summary.json").write_text("{}")
    with pytest.raises(pp.InputError, match="K4_rpm05.0_seed1/summary.json: no rsd_percent"):
        pp.collect(tmp_path, ROOT / "scenarios/materials", PRESET_CELLS)


def test_design_table_means_the_finished_seeds_per_point_and_speed():
    runs = [(4.0, 0.3, 5.0, 1, 2.0, 7.0), (4.0, 0.3, 5.0, 2, 3.0, 8.0), (4.0, 0.45, 5.0, 1, 2.5, 5.0),
            (15.3, 0.3, 10.0, 1, 3.5, 17.0)]
    text = pp.design_table(runs, "dilation")
    assert text.startswith("dilation [%], mean over the finished seeds")
    assert "| K | mu_s_pp | 5 rpm | 10 rpm |" in text
    assert "| 4 | 0.3 | 7.50 (2) | – |" in text
    assert "| 4 | 0.45 | 5.00 (1) | – |" in text
    assert "| 15.3 | 0.3 | – | 17.00 (1) |" in text
    assert "| 4 | 0.3 | 2.50 (2) | – |" in pp.design_table(runs, "rsd")
    assert "| K | 20 rpm |" in pp.design_table([(6.26, None, 20.0, 3, 2.0, 10.0)], "dilation")


def test_main_design_reads_a_running_calibration_and_refuses_an_empty_folder(tmp_path, capsys):
    write(tmp_path / "K4_mu0.3_rpm05.0_seed1/summary.json", json.dumps({"rsd_percent": 2.0, "bed": {"dilation_percent": 7.0}}))
    (tmp_path / ".K4_mu0.6_rpm05.0_seed1.tmp-1-2").mkdir()  # under way
    assert pp.main(["design", "--folder", str(tmp_path)]) == 0
    assert "| 4 | 0.3 | 7.00 (1) |" in capsys.readouterr().out
    (tmp_path / "empty").mkdir()
    assert pp.main(["design", "--folder", str(tmp_path / "empty")]) == 2
    assert "no finished run" in capsys.readouterr().err


def test_collect_takes_stage_1_cells_from_the_committed_map_where_its_folders_are_gone(tmp_path):
    write_targets(tmp_path)
    stage1 = ROOT / "docs/figures/calibrated-paper-powders-stage1/cells.csv"
    text = pp.collect(tmp_path, ROOT / "scenarios/materials", PRESET_CELLS, stage1)
    # docs/validation.md, "Stage 1 over the four powders": 14 of 28 with the paper's regime, 16 of 28 on flow.
    assert "calibrated 14/28 cells with the paper's regime, 16/28 right on flow vs no flow" in text
    assert f"| hoppers-K/avicel_ph102 | cells taken from {stage1} |" in text
    assert text.count("| hoppers-K/avicel_ph102 |") == 1  # its own "not started" row is replaced, not repeated
    stage1_part = text.split("## stage 1")[1].split("## stage 2")[0]
    assert "No calibration of this stage has finished." in stage1_part  # stage 1's calibrations are not in the csv


def test_collect_takes_stage_1_rows_from_the_committed_table_where_its_folders_are_gone(tmp_path):
    write_targets(tmp_path)
    folder = ROOT / "docs/figures/calibrated-paper-powders-stage1"
    text = pp.collect(tmp_path, ROOT / "scenarios/materials", PRESET_CELLS, folder / "cells.csv", folder / "table.md")
    stage1 = text.split("## stage 1")[1].split("## stage 2")[0]
    assert "No calibration of this stage has finished." not in stage1
    # docs/validation.md, "Stage 1 over the four powders": the four fitted Ks, with their own targets.
    for row in ("| regular_lactose | 48.2 | 4.052 ± 0.092 | 10.67 | **17.9** (17.3 – 18.4) |",
                "| fast_flo_lactose | 27.8 | 2.337 ± 0.053 | 6 | **5.86** (5.51 – 6.11) |",
                "| avicel_ph101 | 44.4 | 3.733 ± 0.085 | 8 | **17.6** (17.2 – 17.9) |",
                "| avicel_ph102 | 38 | 3.195 ± 0.073 | 6.45 | **13.1** (12.5 – 13.8) |"):
        assert row in text
    assert f"| calibrate-K/avicel_ph101 | row taken from {folder / 'table.md'} |" in text
    assert text.count("| calibrate-K/avicel_ph101 |") == 1
    assert "are taken from" in stage1 and "are taken from" not in text.split("## stage 2")[1]


def test_stage_rows_from_table_reads_one_stage_and_refuses_a_damaged_row():
    header = "| " + " | ".join(pp.CALIBRATION_HEADER) + " |\n|" + "---|" * len(pp.CALIBRATION_HEADER) + "\n"
    row = "| p | " + " | ".join(str(i) for i in range(len(pp.CALIBRATION_HEADER) - 1)) + " |\n"
    title1, title2 = pp.STAGES[0][1], pp.STAGES[1][1]
    text = f"# t\n\n## {title1}\n\n{header}{row}\n### cells\n\n| p | x |\n\n## {title2}\n\n{header}| q |" \
           + " 1 |" * (len(pp.CALIBRATION_HEADER) - 1) + "\n"
    assert list(pp.stage_rows_from_table(text, title1)) == ["p"]
    assert list(pp.stage_rows_from_table(text, title2)) == ["q"]
    assert pp.stage_rows_from_table(f"## {title1}\n\nNo calibration of this stage has finished.\n", title1) == {}
    with pytest.raises(pp.InputError, match="has 3 cells, expected 12"):
        pp.stage_rows_from_table(f"## {title1}\n\n| a | b | c |\n", title1)
    with pytest.raises(pp.InputError, match="no section"):
        pp.stage_rows_from_table("# nothing\n", title1)
