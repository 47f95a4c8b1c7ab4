#!/usr/bin/env python3
"""A calibration's design as a table while it runs: the mean over the finished seeds of one quantity
(the dilation or the RSD, from each run's summary.json) per design point (K, and mu_s_pp with --fit
mu_pp) and speed, in Markdown. Reads a finished calibration folder or its staging folder
(".<name>.partial"); runs are the folders named K<k>[_mu<m>]_rpm<r>_seed<s> holding a summary.json.

    design_table.py RES/calibrate-K-mu/.regular_lactose.partial [--quantity dilation|rsd]
"""

import argparse
import json
import re
import sys
from collections import defaultdict
from pathlib import Path

RUN_NAME = re.compile(r"^K(?P<k>[0-9.e+-]+)(?:_mu(?P<mu>[0-9.e+-]+))?_rpm(?P<rpm>[0-9.]+)_seed(?P<seed>[0-9]+)$")
QUANTITIES = {  # name -> (column title, reader of a run's summary.json)
    "dilation": ("dilation [%]", lambda s: s["bed"]["dilation_percent"]),
    "rsd": ("RSD [%]", lambda s: s["rsd_percent"]),
}


def collect(folder: Path, quantity: str):
    """{(K, mu or None): {rpm: [values in seed order]}} of the finished runs in `folder`."""
    read = QUANTITIES[quantity][1]
    found = defaultdict(lambda: defaultdict(list))
    for run in sorted(folder.iterdir(), key=lambda p: p.name):
        m = RUN_NAME.match(run.name)
        if not m or not (run / "summary.json").is_file():
            continue
        mu = float(m["mu"]) if m["mu"] else None
        found[(float(m["k"]), mu)][float(m["rpm"])].append(read(json.loads((run / "summary.json").read_text())))
    return found


def table(found, quantity: str) -> str:
    speeds = sorted({rpm for point in found.values() for rpm in point})
    with_mu = any(mu is not None for _, mu in found)
    head = ["K"] + (["mu_s_pp"] if with_mu else []) + [f"{format_number(r)} rpm" for r in speeds]
    lines = [f"{QUANTITIES[quantity][0]}, mean over the finished seeds (their number in brackets)", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (k, mu) in sorted(found, key=lambda p: (p[0], p[1] or 0.0)):
        cells = []
        for rpm in speeds:
            v = found[(k, mu)].get(rpm, [])
            cells.append(f"{sum(v) / len(v):.2f} ({len(v)})" if v else "–")
        lines.append("| " + " | ".join([format_number(k)] + ([format_number(mu)] if with_mu else []) + cells) + " |")
    return "\n".join(lines) + "\n"


def format_number(x: float) -> str:
    return f"{x:g}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--quantity", choices=sorted(QUANTITIES), default="dilation")
    a = ap.parse_args(argv)
    if not a.folder.is_dir():
        print(f"design_table.py: {a.folder}: not a folder", file=sys.stderr)
        return 2
    found = collect(a.folder, a.quantity)
    if not found:
        print(f"design_table.py: {a.folder}: no finished run named K<k>[_mu<m>]_rpm<r>_seed<s>", file=sys.stderr)
        return 2
    sys.stdout.write(table(found, a.quantity))
    return 0


if __name__ == "__main__":
    sys.exit(main())
