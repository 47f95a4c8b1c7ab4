"""Runs a small Bond-number (K) sweep from Python and plots RSD and the SD of the bed's moment of
inertia vs K (the paper's Fig. 10): vgdr.bond_sweep runs what `vgdr bond-sweep` runs, one child
`vgdr run` per K.

    python3 examples/k_sweep.py scenarios/default.toml --k 0 6 12 --out results/k-sweep
    python3 examples/k_sweep.py tests/data/tiny_gdr.toml --k 0 10 --set run.record_duration_s=1.2

Scenario keys can be changed for every run with --set KEY=VALUE (a TOML value, validated as `vgdr run --set`).
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import vgdr  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", help="scenario file")
    parser.add_argument("--k", type=float, nargs="+", default=[0, 6, 12], help="Bond numbers (material.bond_number)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override")
    parser.add_argument("--jobs", type=int, default=0, help="parallel runs (0: cores / 2)")
    parser.add_argument("--out", default="results/k-sweep", help="results folder")
    args = parser.parse_args()

    sc = vgdr.Scenario(args.scenario, set=args.set)  # the items exactly as `vgdr run --set` takes them
    result = vgdr.bond_sweep(sc, bond_numbers=args.k, jobs=args.jobs, out=args.out)
    runs = result.summary["runs"]
    for r in runs:
        print(f"K = {r['bond_number']:g}: RSD {r['rsd_percent']:.4g} %, SD(I) {r['moment_of_inertia_sd_kg_m2']:.3g} "
              f"kg m^2, {r['regime']}")

    k = [r["bond_number"] for r in runs]
    fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3.2))
    a.plot(k, [r["rsd_percent"] for r in runs], "o-")
    a.set_xlabel("Bond number K")
    a.set_ylabel("RSD [%]")
    b.plot(k, [r["moment_of_inertia_sd_kg_m2"] for r in runs], "s-", color="C1")
    b.set_xlabel("Bond number K")
    b.set_ylabel("SD of moment of inertia [kg m^2]")
    fig.tight_layout()
    plot = Path(args.out) / "k_sweep_python.png"
    fig.savefig(plot, dpi=120)
    print(f"wrote {plot}")


if __name__ == "__main__":
    main()
