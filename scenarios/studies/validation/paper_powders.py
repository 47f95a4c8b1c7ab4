#!/usr/bin/env python3
"""The validation run of issue 28 (run_paper_powders.sh beside this file, docs/validation.md): the
flow-index targets from the anchor, the calibrated presets with the paper's hopper regimes appended
for the comparison, and the collected table (paper / today's presets / calibrated, cell by cell).

    paper_powders.py targets --anchor-sweep SWEEP.json --anchor NAME --materials-dir DIR --dilation CSV --out FILE
    paper_powders.py target-arg --targets FILE --powder NAME --quantity flow_index|dilation_percent
    paper_powders.py hopper-material --calibrated TOML --preset TOML --out FILE
    paper_powders.py table --results DIR --materials-dir DIR --preset-cells docs/figures/hopper-matrix/cells.csv --out FILE
        [--stage1-cells docs/figures/calibrated-paper-powders-stage1/cells.csv]
        [--stage1-table docs/figures/calibrated-paper-powders-stage1/table.md]
    paper_powders.py design --folder RES/calibrate-K-mu/.P.partial [--quantity dilation|rsd]

Units: flow index and RSD in % of the bed weight, dilation in % of the settled bed's volume, wall
angles in degrees from the horizontal, orifices in inches (the paper's). Every file is written
atomically (a temporary beside it, then renamed). Pure functions do the work; main() only reads and
writes files."""

import argparse
import csv
import io
import json
import math
import os
import re
import sys
import tomllib
from pathlib import Path

REGIMES = ("MF", "FF", "IF", "NF")  # mass, funnel, intermittent, no flow (the paper's Table 4 codes)
NO_FLOW = "NF"
CELL_MATCH_TOLERANCE = 1e-9  # angle [deg] and orifice [in.] equality, as hopper-matrix matches cells
TARGET_DIGITS = 6  # significant digits of a target handed to vgdr calibrate
FLOW_INDEX_SPEEDS_RPM = (5.0, 10.0, 15.0, 20.0)  # the paper's flow index: mean RSD over these speeds
STAGES = (("K", "stage 1: K alone, the preset's friction"),
          ("K-mu", "stage 2: K and mu_s_pp, flow index and Table 3 dilation"))


class InputError(ValueError):
    """A malformed input: the message names the file or field and what was expected."""


def finite(value, what):
    """value as a float, refused with a message naming `what` unless it is a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what}: {value!r} is not a number") from None
    if not math.isfinite(x):
        raise InputError(f"{what}: {value!r} is not finite")
    return x


def positive(value, what):
    x = finite(value, what)
    if x <= 0.0:
        raise InputError(f"{what}: {value!r} must be > 0")
    return x


# ---------------------------------------------------------------- targets

def anchor_flow_index(sweep, material):
    """(flow index, its SE, seeds) of `material` in a `vgdr sweep` sweep.json: the SE is the SD over
    seeds of the per-seed flow index / sqrt(seeds), seeds the fewest runs of any speed (>= 2)."""
    try:
        m = sweep["materials"][material]
        speeds = m["speeds"]
        fi, sd = m["flow_index"], m["flow_index_sd"]
    except (KeyError, TypeError):
        raise InputError(f"sweep.json: no materials.{material} with flow_index, flow_index_sd and speeds") from None
    if not speeds:
        raise InputError(f"sweep.json: materials.{material}.speeds is empty")
    n = min(int(s["runs"]) for s in speeds)
    if n < 2:
        raise InputError(f"sweep.json: materials.{material} has {n} run(s) at a speed; the anchor's SE needs >= 2 seeds")
    fi = positive(fi, f"sweep.json materials.{material}.flow_index")
    sd = finite(sd, f"sweep.json materials.{material}.flow_index_sd")
    if sd < 0.0:
        raise InputError(f"sweep.json materials.{material}.flow_index_sd = {sd} is negative")
    return fi, sd / math.sqrt(n), n


def flow_index_targets(anchor_fi, anchor_se, paper_fi, anchor):
    """{powder: (target, SE)} with target = anchor_fi x paper_fi[powder] / paper_fi[anchor]: only the
    paper's ratios are used (its RSD normalisation is not stated); the SE is the anchor's, scaled alike
    (the paper states none)."""
    if anchor not in paper_fi:
        raise InputError(f"the anchor {anchor!r} has no paper flow index")
    ref = positive(paper_fi[anchor], f"paper flow index of {anchor}")
    out = {}
    for powder, value in paper_fi.items():
        ratio = positive(value, f"paper flow index of {powder}") / ref
        out[powder] = (anchor_fi * ratio, anchor_se * ratio)
    return out


def read_dilation_csv(text, source="dilation csv"):
    """{material: dilation [%]} from the CSV (comment lines '#'); each value finite and > 0, no name twice."""
    rows = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    reader = csv.DictReader(rows)
    if reader.fieldnames != ["material", "dilation_percent"]:
        raise InputError(f"{source}: header must be 'material,dilation_percent', found {reader.fieldnames}")
    out = {}
    for row in reader:
        name = row["material"].strip()
        if name in out:
            raise InputError(f"{source}: {name} twice")
        out[name] = positive(row["dilation_percent"], f"{source}: dilation_percent of {name}")
    if not out:
        raise InputError(f"{source}: no rows")
    return out


def targets_document(anchor, anchor_fi, anchor_se, seeds, paper_fi, dilation):
    """The targets file's content: per powder the flow-index target and SE, Table 3's dilation."""
    missing = sorted(set(paper_fi) - set(dilation))
    if missing:
        raise InputError(f"no Table 3 dilation for {', '.join(missing)}")
    fi_targets = flow_index_targets(anchor_fi, anchor_se, paper_fi, anchor)
    return {
        "method": "flow_index_target = anchor flow index x paper flow index / paper flow index of the anchor "
                  "(Faqih et al. 2006, Table 3); SE = anchor SE x the same ratio; dilation = Table 3 (7 rpm), "
                  "its SE is vgdr calibrate's --target-relative-se",
        "anchor": {"material": anchor, "flow_index_percent": anchor_fi, "se_percent": anchor_se, "seeds": seeds},
        "powders": {p: {"paper_flow_index": paper_fi[p], "flow_index_percent": fi_targets[p][0],
                        "flow_index_se_percent": fi_targets[p][1], "dilation_percent": dilation[p]}
                    for p in paper_fi},
    }


def target_arg(targets, powder, quantity):
    """The calibrate flag value: 'X:SE' for the flow index, 'D' for the dilation (calibrate's default SE)."""
    try:
        entry = targets["powders"][powder]
    except KeyError:
        raise InputError(f"targets: no powder {powder!r}") from None
    if quantity == "flow_index":
        x = positive(entry["flow_index_percent"], f"targets {powder} flow_index_percent")
        se = positive(entry["flow_index_se_percent"], f"targets {powder} flow_index_se_percent")
        return f"{x:.{TARGET_DIGITS}g}:{se:.{TARGET_DIGITS}g}"
    if quantity == "dilation_percent":
        return f"{positive(entry['dilation_percent'], f'targets {powder} dilation_percent'):.{TARGET_DIGITS}g}"
    raise InputError(f"--quantity {quantity!r}: expected flow_index or dilation_percent")


# ---------------------------------------------------------------- hopper material

def paper_cells(material):
    """[(angle_deg, orifice_in, regime)] of a preset's [material] table, in its order (Table 4's)."""
    cells = []
    for i, c in enumerate(material.get("paper_hopper_regimes", [])):
        regime = c.get("regime")
        if regime not in REGIMES:
            raise InputError(f"paper_hopper_regimes[{i}].regime = {regime!r}: expected one of {', '.join(REGIMES)}")
        cells.append((finite(c.get("wall_angle_deg"), f"paper_hopper_regimes[{i}].wall_angle_deg"),
                      positive(c.get("orifice_in"), f"paper_hopper_regimes[{i}].orifice_in"), regime))
    return cells


def hopper_material_text(calibrated_text, cells):
    """The calibrated preset with the paper's regimes appended, so that hopper-matrix compares against
    them (after the fit, which never saw them). A preset that carries them already (vgdr calibrate copies
    the preset's list since 2026-12-24) is returned unchanged when its list is `cells`, refused otherwise."""
    material = tomllib.loads(calibrated_text).get("material", {})
    if "paper_hopper_regimes" in material:
        if paper_cells(material) == list(cells):
            return calibrated_text
        raise InputError("the calibrated preset has paper_hopper_regimes already, and they differ from the preset's")
    if not cells:
        raise InputError("no paper regimes to append")
    lines = ["", "# Appended by paper_powders.py hopper-material for the comparison (not seen by the fit):",
             "# the paper's Table 4 regimes of this powder, copied from its preset.", "paper_hopper_regimes = ["]
    for angle, orifice, regime in cells:
        lines.append(f'  {{ wall_angle_deg = {angle:g}, orifice_in = {orifice:g}, regime = "{regime}" }},')
    lines.append("]")
    return calibrated_text.rstrip("\n") + "\n" + "\n".join(lines) + "\n"


# ---------------------------------------------------------------- comparison

def agreement(predicted, paper):
    """(cells with the paper's regime, cells right on flow vs no flow, cells compared); a None
    prediction (not run, or every seed failed) is not compared."""
    same = flow = compared = 0
    for pred, ref in zip(predicted, paper, strict=True):
        if pred is None:
            continue
        compared += 1
        same += pred == ref
        flow += (pred == NO_FLOW) == (ref == NO_FLOW)
    return same, flow, compared


def read_cells_csv(text):
    """hopper-matrix's cells.csv as a list of dicts."""
    rows = list(csv.DictReader(io.StringIO(text)))
    need = {"material", "wall_angle_deg", "orifice_in", "majority_regime", "label", "seeds"}
    if rows and not need <= set(rows[0]):
        raise InputError(f"cells.csv: missing columns {sorted(need - set(rows[0]))}")
    return rows


def rows_at_cell(rows, angle, orifice):
    """The cells.csv rows of one cell (wall angle [deg], orifice [in.]), matched as hopper-matrix matches cells."""
    return [r for r in rows if abs(float(r["wall_angle_deg"]) - angle) <= CELL_MATCH_TOLERANCE
            and abs(float(r["orifice_in"]) - orifice) <= CELL_MATCH_TOLERANCE]


def predicted_cells(rows, cells):
    """[(majority regime or None, label)] of the cells.csv rows at each paper cell (angle, orifice);
    None where the grid lacks the cell or every run failed (ERR). The rows must be of one material."""
    materials = {r["material"] for r in rows}
    if len(materials) > 1:
        raise InputError(f"cells.csv: {len(materials)} materials ({', '.join(sorted(materials))}); expected one")
    out = []
    for angle, orifice, _ in cells:
        hit = rows_at_cell(rows, angle, orifice)
        if len(hit) > 1:
            raise InputError(f"cells.csv: the cell {angle:g} deg / {orifice:g} in. appears {len(hit)} times")
        regime = hit[0]["majority_regime"] if hit else None
        out.append((regime if regime in REGIMES else None, hit[0]["label"] if hit else "not run"))
    return out


def preset_predictions(rows, presets, source):
    """{powder: predicted_cells} of today's presets from a hopper-matrix cells.csv of the presets
    (docs/figures/hopper-matrix/cells.csv: every material of one grid, rows named by preset); refused
    where the file lacks a powder or names, for one of its cells, a paper regime other than the preset's."""
    out = {}
    for p, preset in presets.items():
        mine = [r for r in rows if r["material"] == p]
        if not mine:
            raise InputError(f"{source}: no rows of {p}")
        cells = paper_cells(preset)
        for angle, orifice, regime in cells:
            for r in rows_at_cell(mine, angle, orifice):
                if r.get("paper_regime") not in (None, "", regime):
                    raise InputError(f"{source}: {p} at {angle:g} deg / {orifice:g} in. has the paper regime "
                                     f"{r['paper_regime']}, the preset {regime}")
        out[p] = predicted_cells(mine, cells)
    return out


def dilation_near_fit(runs, k_best, mu_best=None):
    """(design K nearest the fitted K, design mu_s_pp nearest the fitted one or None, mean dilation [%]
    of those runs over speeds and seeds, runs): what the runs measured closest to the fit. Stage 1
    (`mu_best` None) fits K alone and does not fit the dilation; stage 2 takes the friction column of
    the fit too (the mean over every friction at that K would mix in dilations the fit rejects)."""
    if not runs:
        raise InputError("calibration.json: no runs")
    mu = None
    if mu_best is not None:  # the friction column is one of the runs' own, so it keeps at least one run
        mu = min({float(r["mu_s_pp"]) for r in runs}, key=lambda v: (abs(v - mu_best), v))
        runs = [r for r in runs if float(r["mu_s_pp"]) == mu]
    k = min({float(r["bond_number"]) for r in runs}, key=lambda v: (abs(math.log(v / k_best)), v))
    values = [finite(r["dilation_percent"], f"run {r.get('run')} dilation_percent") for r in runs
              if float(r["bond_number"]) == k]
    return k, mu, sum(values) / len(values), len(values)


def interval_text(fitted):
    lo = ("<= " if fitted["lo_open"] else "") + f"{fitted['lo_68']:.3g}"
    hi = (">= " if fitted["hi_open"] else "") + f"{fitted['hi_68']:.3g}"
    return f"**{fitted['best']:.3g}** ({lo} – {hi})"


# The columns of calibration_row, in its order.
CALIBRATION_HEADER = ["powder", "paper FI", "target FI [%]", "preset K", "calibrated K (68 %)", "mu_s_pp", "chi²",
                      "model at the fit vs target", "dilation near the fit [%]", "Table 3 dilation [%]", "runs",
                      "warnings"]


def calibration_row(powder, preset, target, cal):
    """One row of the calibration table (markdown cells) from a finished calibration.json."""
    fitted = cal["fitted"]
    mu = interval_text(fitted["mu_s_pp"]) if "mu_s_pp" in fitted else f"{preset['mu_s_pp']:g} (preset)"
    res = "; ".join(f"{r['what']}: {r['model']:.3g} ± {r['model_se']:.2g} vs {r['target']:.3g}"
                    + (f" (pull {r['pull']:+.2f})" if r.get("pull") is not None else "") for r in cal["residuals"])
    mu_fit = fitted["mu_s_pp"]["best"] if "mu_s_pp" in fitted else None
    k_near, mu_near, dil, n = dilation_near_fit(cal["runs"], fitted["bond_number"]["best"], mu_fit)
    near = f"K {k_near:g}" + (f", mu_s_pp {mu_near:g}" if mu_near is not None else "")
    return [powder, f"{preset['paper_flow_index']:g}", f"{target['flow_index_percent']:.3f} ± {target['flow_index_se_percent']:.3f}",
            f"{preset['bond_number']:g}", interval_text(fitted["bond_number"]), mu, f"{cal['chi2_min']:.3g}", res,
            f"{dil:.1f} ({near}, {n} runs)", f"{target['dilation_percent']:g}", str(len(cal["runs"])),
            str(len(cal.get("warnings", [])))]


def markdown_table(header, rows):
    return "\n".join(["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
                     + ["| " + " | ".join(r) + " |" for r in rows])


def step_status(folder):
    """'finished', 'partial: N runs finished' (a .partial staging folder), or 'not started'."""
    if folder.exists():
        return "finished"
    partial = folder.parent / f".{folder.name}.partial"
    if partial.is_dir():
        done = sum(1 for d in partial.iterdir() if (d / "summary.json").is_file())
        return f"partial: {done} runs finished"
    return "not started"


RUN_NAME = re.compile(r"^K([0-9.eE+-]+)(?:_mu([0-9.eE+-]+))?_rpm([0-9.]+)_seed(\d+)$")


def parse_run_name(name):
    """(K, mu_s_pp or None, speed [rpm], seed) of a calibrate run folder K<k>[_mu<m>]_rpm<r>_seed<s>, or None."""
    m = RUN_NAME.match(name)
    if not m:
        return None
    return float(m.group(1)), float(m.group(2)) if m.group(2) else None, float(m.group(3)), int(m.group(4))


def partial_design_points(runs, speeds_rpm):
    """Per design point (K, mu) of the finished runs so far: {(K, mu): {"runs": n, "rsd": {rpm: mean},
    "flow_index": mean of the per-speed means or None unless each of `speeds_rpm` has a run,
    "dilation": mean}}; `runs` = [(K, mu, rpm, seed, rsd [%], dilation [%])]."""
    speeds = sorted(speeds_rpm)
    points = {}
    for K, mu, rpm, _, rsd, dilation in runs:
        p = points.setdefault((K, mu), {"rsd_values": {}, "dilation_values": []})
        p["rsd_values"].setdefault(rpm, []).append(finite(rsd, f"RSD of K {K} at {rpm} rpm"))
        p["dilation_values"].append(finite(dilation, f"dilation of K {K} at {rpm} rpm"))
    out = {}
    for key, p in sorted(points.items(), key=lambda kv: (kv[0][0], kv[0][1] if kv[0][1] is not None else -1.0)):
        rsd = {rpm: sum(v) / len(v) for rpm, v in sorted(p["rsd_values"].items())}
        complete = sorted(rsd) == speeds
        out[key] = {"runs": sum(len(v) for v in p["rsd_values"].values()), "rsd": rsd,
                    "flow_index": sum(rsd.values()) / len(rsd) if complete else None,
                    "dilation": sum(p["dilation_values"]) / len(p["dilation_values"])}
    return out


def read_partial_runs(partial):
    """[(K, mu, rpm, seed, rsd, dilation)] of the run folders with a summary.json in a .partial folder."""
    runs = []
    for d in sorted(partial.iterdir()):
        parsed = parse_run_name(d.name)
        if parsed and (d / "summary.json").is_file():
            s = json.loads((d / "summary.json").read_text())
            try:
                runs.append((*parsed, s["rsd_percent"], s["bed"]["dilation_percent"]))
            except (KeyError, TypeError):
                raise InputError(f"{d / 'summary.json'}: no rsd_percent or bed.dilation_percent") from None
    return runs


def design_table(runs, quantity):
    """A calibration's design while it runs, in Markdown: per design point (K, mu_s_pp) and speed the
    mean over the finished seeds of the dilation or the RSD (their number in brackets); `runs` as
    read_partial_runs gives them."""
    column = {"dilation": 5, "rsd": 4}[quantity]
    found = {}
    for run in runs:
        found.setdefault((run[0], run[1]), {}).setdefault(run[2], []).append(run[column])
    speeds = sorted({rpm for point in found.values() for rpm in point})
    with_mu = any(mu is not None for _, mu in found)
    header = ["K"] + (["mu_s_pp"] if with_mu else []) + [f"{r:g} rpm" for r in speeds]
    rows = []
    for (K, mu) in sorted(found, key=lambda p: (p[0], p[1] if p[1] is not None else -1.0)):
        cells = [f"{sum(v) / len(v):.2f} ({len(v)})" if (v := found[(K, mu)].get(r)) else "–" for r in speeds]
        rows.append([f"{K:g}"] + ([f"{mu:g}"] if with_mu else []) + cells)
    title = {"dilation": "dilation [%]", "rsd": "RSD [%]"}[quantity]
    return f"{title}, mean over the finished seeds (their number in brackets)\n\n" + markdown_table(header, rows) + "\n"


def partial_section(step, points):
    """A markdown block of the finished runs of an unfinished calibration (marked partial)."""
    speeds = sorted({rpm for p in points.values() for rpm in p["rsd"]})
    rows = [[f"{K:g}", "" if mu is None else f"{mu:g}", str(p["runs"])]
            + [f"{p['rsd'][r]:.3f}" if r in p["rsd"] else "" for r in speeds]
            + ["" if p["flow_index"] is None else f"{p['flow_index']:.3f}", f"{p['dilation']:.1f}"]
            for (K, mu), p in points.items()]
    header = ["K", "mu_s_pp", "runs"] + [f"RSD {r:g} rpm [%]" for r in speeds] + ["FI so far [%]", "dilation [%]"]
    return (f"### {step}: PARTIAL, the finished runs so far (means over the seeds finished; no fit yet)\n\n"
            + markdown_table(header, rows) + "\n")


def cells_section(title, powders, presets, preset_cells, predictions):
    """The cell-by-cell table of one stage (per powder: the paper's row, today's preset's, the
    calibrated one's) and the agreement counts of the calibrated prediction and of today's presets
    over the same cells (those with a calibrated prediction)."""
    first = paper_cells(presets[powders[0]])
    header = ["powder", "row"] + [f"{a:g}° {o:g} in." for a, o, _ in first] + ["same regime", "flow vs no flow"]
    rows, cal_total, pre_total = [], [0, 0, 0], [0, 0, 0]
    for p in powders:
        paper = [c[2] for c in paper_cells(presets[p])]
        pre_regimes = [r for r, _ in preset_cells[p]]
        pre = agreement(pre_regimes, paper)
        rows.append([p, "paper (Table 4)"] + paper + ["", ""])
        rows.append([p, "today's preset"] + [label for _, label in preset_cells[p]]
                    + [f"{pre[0]}/{pre[2]}", f"{pre[1]}/{pre[2]}"])
        if p not in predictions:
            rows.append([p, "calibrated"] + ["not run"] * len(paper) + ["", ""])
            continue
        regimes = [r for r, _ in predictions[p]]
        cal = agreement(regimes, paper)
        rows.append([p, "calibrated"] + [label for _, label in predictions[p]] + [f"{cal[0]}/{cal[2]}", f"{cal[1]}/{cal[2]}"])
        pre_same_cells = agreement([d if r is not None else None for d, r in zip(pre_regimes, regimes)], paper)
        for i in range(3):
            cal_total[i] += cal[i]
            pre_total[i] += pre_same_cells[i]
    done = [p for p in powders if p in predictions]
    summary = (f"Over the powders with a calibrated prediction ({', '.join(done) or 'none yet'}): calibrated "
               f"{cal_total[0]}/{cal_total[2]} cells with the paper's regime, {cal_total[1]}/{cal_total[2]} right on "
               f"flow vs no flow; today's presets on the same cells {pre_total[0]}/{pre_total[2]} and "
               f"{pre_total[1]}/{pre_total[2]}.")
    return f"### {title}\n\n" + markdown_table(header, rows) + "\n\n" + summary + "\n"


def table_document(results, powders, presets, preset_cells, targets, calibrations, predictions, statuses, partials=(),
                   preset_source="docs/figures/hopper-matrix/cells.csv", kept_rows=None):
    """The whole table.md: targets, per stage the calibrations and the cells, the steps' status and the
    finished runs of unfinished calibrations. kept_rows: {stage: ({powder: row cells}, source)}, rows of
    an earlier table.md for powders whose calibration folder is gone (their targets are that table's)."""
    kept_rows = kept_rows or {}
    out = ["# Calibrated paper powders: Table 3 targets, Table 4 cells (collected by paper_powders.py table)", "",
           f"Results folder: `{results}`. Cells: the paper's regime, today's presets' majority and its seed count "
           f"(`{preset_source}`; D/d = 8 per inch), the calibrated prediction (hopper-matrix --material-file, "
           "D/d = 0.0254 m / d per inch; majority and its seed count, other regimes in brackets).", ""]
    if targets:
        a = targets["anchor"]
        out += [f"Anchor: {a['material']} preset, flow index {a['flow_index_percent']:.3f} ± {a['se_percent']:.3f} % "
                f"({a['seeds']} seeds).", ""]
    for stage, title in STAGES:
        kept, kept_source = kept_rows.get(stage, ({}, None))
        rows = [calibration_row(p, presets[p], targets["powders"][p], calibrations[stage][p])
                if p in calibrations.get(stage, {}) else kept[p]
                for p in powders if p in calibrations.get(stage, {}) or p in kept]
        out += [f"## {title}", ""]
        if rows:
            out += [markdown_table(CALIBRATION_HEADER, rows), ""]
            if kept:
                out += [f"The rows of {', '.join(p for p in powders if p in kept)} are taken from `{kept_source}` "
                        "(their calibration folders are gone; their targets are of that table's anchor).", ""]
        else:
            out += ["No calibration of this stage has finished.", ""]
        if predictions.get(stage):
            out += [cells_section(f"Table 4 cells, {title}", powders, presets, preset_cells, predictions[stage]), ""]
    out += ["## Steps", "", markdown_table(["step", "status"], [[k, v] for k, v in statuses.items()]), ""]
    for block in partials:
        out += [block]
    return "\n".join(out)


# ---------------------------------------------------------------- files

def write_atomically(path, text):
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def load_presets(materials_dir, names):
    presets = {}
    for name in names:
        f = Path(materials_dir) / f"{name}.toml"
        try:
            presets[name] = tomllib.loads(f.read_text())["material"]
        except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
            raise InputError(f"{f}: {e}") from None
    return presets


def stage1_predictions_from(rows, powders, presets, have):
    """{powder: predicted_cells} of stage 1 from a committed cells.csv of the four calibrated powders
    (rows named <powder>_calibrated), for the powders not in `have` (their run folders are gone)."""
    out = {}
    for p in powders:
        mine = [r for r in rows if r["material"] == f"{p}_calibrated"]
        if p not in have and mine:
            out[p] = predicted_cells(mine, paper_cells(presets[p]))
    return out


def stage_rows_from_table(text, stage_title, source="table.md"):
    """{powder: row cells} of one stage's calibration table in a table.md that `table` wrote earlier (kept
    where the stage's calibration folders are gone); {} if that stage had no finished calibration."""
    lines = text.splitlines()
    try:
        start = lines.index(f"## {stage_title}")
    except ValueError:
        raise InputError(f"{source}: no section '## {stage_title}'") from None
    rows = {}
    for line in lines[start + 1:]:
        if line.startswith("#"):
            break
        if not line.startswith("| ") or line.startswith("| powder |"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != len(CALIBRATION_HEADER):
            raise InputError(f"{source}: a row of '{stage_title}' has {len(cells)} cells, expected "
                             f"{len(CALIBRATION_HEADER)}: {line}")
        rows[cells[0]] = cells
    return rows


def collect(results, materials_dir, preset_cells_csv, stage1_cells_csv=None, stage1_table=None):
    results = Path(results)
    targets_file = results / "targets.json"
    targets = json.loads(targets_file.read_text()) if targets_file.exists() else None
    powders = list(targets["powders"]) if targets else []
    order = ["regular_lactose", "fast_flo_lactose", "avicel_ph101", "avicel_ph102"]
    powders = [p for p in order if p in powders] + [p for p in powders if p not in order]
    presets = load_presets(materials_dir, powders)
    preset_cells = preset_predictions(read_cells_csv(Path(preset_cells_csv).read_text()), presets, preset_cells_csv)
    # step -> status, in the order the steps run; a step set again keeps its place
    calibrations, predictions, statuses = {}, {}, {"anchor": step_status(results / "anchor")}
    partials = []
    for stage, _ in STAGES:
        calibrations[stage], predictions[stage] = {}, {}
        for p in powders:
            cal_dir, hop_dir = results / f"calibrate-{stage}" / p, results / f"hoppers-{stage}" / p / "matrix"
            statuses[f"calibrate-{stage}/{p}"] = step_status(cal_dir)
            statuses[f"hoppers-{stage}/{p}"] = step_status(hop_dir)
            partial = cal_dir.parent / f".{cal_dir.name}.partial"
            if not cal_dir.exists() and partial.is_dir():
                points = partial_design_points(read_partial_runs(partial), FLOW_INDEX_SPEEDS_RPM)
                if points:
                    partials.append(partial_section(f"calibrate-{stage}/{p}", points))
            if (cal_dir / "calibration.json").exists():
                calibrations[stage][p] = json.loads((cal_dir / "calibration.json").read_text())
            if (hop_dir / "cells.csv").exists():
                rows = read_cells_csv((hop_dir / "cells.csv").read_text())
                predictions[stage][p] = predicted_cells(rows, paper_cells(presets[p]))
        map_dir = results / f"hoppers-{stage}" / "all" / "matrix"
        statuses[f"hoppers-{stage}/all (the map of the four)"] = step_status(map_dir)
    if stage1_cells_csv:
        taken = stage1_predictions_from(read_cells_csv(Path(stage1_cells_csv).read_text()), powders, presets,
                                        predictions["K"])
        predictions["K"].update(taken)
        for p in taken:
            statuses[f"hoppers-K/{p}"] = f"cells taken from {stage1_cells_csv}"
    kept = {}
    if stage1_table:
        rows = stage_rows_from_table(Path(stage1_table).read_text(), STAGES[0][1], str(stage1_table))
        kept["K"] = ({p: rows[p] for p in powders if p in rows and p not in calibrations["K"]}, str(stage1_table))
        for p in kept["K"][0]:
            statuses[f"calibrate-K/{p}"] = f"row taken from {stage1_table}"
    return table_document(results, powders, presets, preset_cells, targets, calibrations, predictions, statuses,
                          partials, preset_source=str(preset_cells_csv), kept_rows=kept)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    # Every flag of every subcommand is a required path or name.
    flags = {
        "targets": ("anchor-sweep", "anchor", "materials-dir", "dilation", "out"),
        "target-arg": ("targets", "powder", "quantity"),
        "hopper-material": ("calibrated", "preset", "out"),
        "table": ("results", "materials-dir", "preset-cells", "out"),
        "design": ("folder",),
    }
    parsers = {}
    for name, names in flags.items():
        parsers[name] = sub.add_parser(name)
        for flag in names:
            parsers[name].add_argument("--" + flag, required=True)
    parsers["table"].add_argument("--stage1-cells", help="stage 1's committed cells.csv, for powders whose stage-1 "
                                  "hopper folders are not in --results")
    parsers["table"].add_argument("--stage1-table", help="stage 1's committed table.md, for powders whose stage-1 "
                                  "calibration folders are not in --results")
    parsers["design"].add_argument("--quantity", choices=("dilation", "rsd"), default="dilation")
    args = ap.parse_args(argv)
    try:
        if args.command == "targets":
            dilation = read_dilation_csv(Path(args.dilation).read_text(), args.dilation)
            presets = load_presets(args.materials_dir, sorted(dilation))
            paper_fi = {p: positive(m.get("paper_flow_index"), f"{p}.toml paper_flow_index") for p, m in presets.items()}
            fi, se, n = anchor_flow_index(json.loads(Path(args.anchor_sweep).read_text()), args.anchor)
            doc = targets_document(args.anchor, fi, se, n, paper_fi, dilation)
            write_atomically(args.out, json.dumps(doc, indent=2) + "\n")
        elif args.command == "target-arg":
            print(target_arg(json.loads(Path(args.targets).read_text()), args.powder, args.quantity))
        elif args.command == "hopper-material":
            preset = tomllib.loads(Path(args.preset).read_text())["material"]
            write_atomically(args.out, hopper_material_text(Path(args.calibrated).read_text(), paper_cells(preset)))
        elif args.command == "design":
            runs = read_partial_runs(Path(args.folder))
            if not runs:
                raise InputError(f"{args.folder}: no finished run named K<k>[_mu<m>]_rpm<r>_seed<s>")
            sys.stdout.write(design_table(runs, args.quantity))
        else:
            write_atomically(args.out, collect(args.results, args.materials_dir, args.preset_cells, args.stage1_cells,
                                                args.stage1_table))
    except (InputError, OSError, KeyError, json.JSONDecodeError, tomllib.TOMLDecodeError) as e:
        print(f"paper_powders.py {args.command}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
