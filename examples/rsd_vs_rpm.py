"""Analyses the four recordings of a sweep (5, 10, 15 and 20 rpm) with vgdr and plots RSD vs rpm.

    python3 examples/rsd_vs_rpm.py results/sweep-default --out rsd_vs_rpm.png
    python3 examples/rsd_vs_rpm.py lactose_05.csv lactose_10.csv lactose_15.csv lactose_20.csv --bed-mass-kg 2

Each argument is a recording (CSV with its '# speed_rpm = ...' line, as vgdr writes it) or a folder
whose */record.csv are (a `vgdr sweep` / vgdr.sweep results folder). The RSD reference: --bed-mass-kg,
else the bed mass in the summary.json beside a record.csv (a simulated run), else the mean raw
reading (with vgdr's warning). Prints RSD +- its record-length SE per speed and the flow index, and
writes the plot (matplotlib).
"""

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import vgdr  # noqa: E402


def recordings(paths):
    for p in map(Path, paths):
        yield from sorted(p.glob("*/record.csv")) if p.is_dir() else [p]


def bed_mass_kg(record_csv, given):
    if given is not None:
        return given
    summary = record_csv.parent / "summary.json"
    if record_csv.name == "record.csv" and summary.is_file():
        return json.loads(summary.read_text())["bed"]["mass_full_drum_equivalent_kg"]
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("inputs", nargs="+", help="recordings or sweep folders")
    parser.add_argument("--bed-mass-kg", type=float, help="powder mass in the drum [kg] (the RSD reference)")
    parser.add_argument("--band", type=float, nargs=2, default=(0.1, 5.0), metavar=("LO_HZ", "HI_HZ"))
    parser.add_argument("--out", default="rsd_vs_rpm.png", help="plot file")
    args = parser.parse_args()

    results = []
    for rec_file in recordings(args.inputs):
        rec = vgdr.read_recording(rec_file)
        results.append(vgdr.analyze(rec, band_hz=tuple(args.band), bed_mass_kg=bed_mass_kg(rec_file, args.bed_mass_kg)))
    results.sort(key=lambda r: r.speed_rpm)
    for r in results:
        se = "" if r.rsd_se_percent is None else f" +- {r.rsd_se_percent:.2g}"
        print(f"{r.speed_rpm:5g} rpm: RSD {r.rsd_percent:.4g}{se} % ({r.rsd_reference})")
    fi = vgdr.flow_index(results)
    print(f"flow index {fi['value']:.4g} %")

    rpm = [r.speed_rpm for r in results]
    rsd = [r.rsd_percent for r in results]
    se = [r.rsd_se_percent or 0.0 for r in results]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.errorbar(rpm, rsd, yerr=se, marker="o", capsize=3, label="RSD +- record-length SE")
    ax.set_xlabel("drum speed [rpm]")
    ax.set_ylabel("RSD [%]")
    ax.set_title(f"flow index {fi['value']:.3g} %")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
