#!/usr/bin/env python3
"""The flow index under each candidate RSD reference (docs/filter-study.md, "The paper's R.S.D.
normalisation (2026-12-24)"). Stdlib only.

    vgdr rsd-references SCENARIO --materials A,B,... > refs.json
    python3 docs/tools/rsd_normalisation.py refs.json --flow-index A=2.43 --flow-index B=2.59 ...

Each --flow-index is a preset's flow index relative to the bed weight [%] (vgdr's default). Under a
reference R the same band SD gives FI_R = FI_bed_weight x (bed weight / R), the factor that
`vgdr rsd-references` prints per reference. Prints a Markdown table: per preset and reference the
flow index and its ratio to the paper's (Table 3, the preset's paper_flow_index), and the
counterweight preload (fraction of the load-cell range) at which the load-cell mean would give the
paper's value.
"""
import argparse
import json
import sys


def parse_flow_index(text):
    name, sep, value = text.partition("=")
    if not sep:
        sys.exit(f"--flow-index '{text}': expected PRESET=VALUE")
    try:
        v = float(value)
    except ValueError:
        sys.exit(f"--flow-index '{text}': '{value}' is not a number")
    if not v > 0:
        sys.exit(f"--flow-index '{text}': the flow index must be > 0")
    return name, v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("references", help="JSON printed by vgdr rsd-references")
    ap.add_argument("--flow-index", action="append", default=[], help="PRESET=FI (%% of the bed weight)")
    args = ap.parse_args()
    with open(args.references) as f:
        refs = json.load(f)
    fis = dict(parse_flow_index(t) for t in args.flow_index)
    materials = {m["material"]: m for m in refs["materials"]}
    missing = [n for n in fis if n not in materials]
    if missing:
        sys.exit(f"--flow-index: {', '.join(missing)} not in {args.references}")
    names = [r["name"] for r in refs["materials"][0]["references"]]
    print("| reference | " + " | ".join(fis) + " |")
    print("|---|" + "---|" * len(fis))
    for i, ref_name in enumerate(names):
        cells = []
        for name, fi in fis.items():
            m = materials[name]
            r = m["references"][i]
            value = fi * r["factor_from_bed_weight"]
            paper = m["paper_flow_index"]
            ratio = f" ({value / paper:.3g})" if paper else ""  # paper_flow_index is null without one
            cells.append(f"{value:.4g}{ratio}")
        print(f"| {ref_name} | " + " | ".join(cells) + " |")
    cells = []
    for name, fi in fis.items():
        m = materials[name]
        paper = m["paper_flow_index"]
        if not paper:
            cells.append("-")
            continue
        needed_N = m["references"][0]["reference_N"] * fi / paper  # bed weight x FI / paper FI
        cells.append(f"{needed_N:.4g} N = {needed_N / refs['load_cell_range_N']:.3g} of range")
    print("| reference that gives the paper's value | " + " | ".join(cells) + " |")
    print("| paper (Table 3) | " + " | ".join(str(materials[n]["paper_flow_index"]) for n in fis) + " |")


if __name__ == "__main__":
    main()
