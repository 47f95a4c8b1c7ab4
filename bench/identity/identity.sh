#!/usr/bin/env bash
# Byte-identity check for a refactor (docs/architecture.md): runs tests/data/tiny_gdr.toml (a coupled
# drum run with VTK output) and three short hopper discharges (lattice, random and drum-bed fills) with
# the given vgdr binary, and prints the sha256 of every result file that must not change. Compare the
# output of the binary before and after the change.
# Usage: bash bench/identity/identity.sh VGDR_BINARY OUT_DIR
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 VGDR_BINARY OUT_DIR" >&2; exit 2; }
vgdr=$(realpath "$1"); out=$2
here=$(cd "$(dirname "$0")" && pwd); root=$(cd "$here/../.." && pwd)
rm -rf "$out"; mkdir -p "$out"; out=$(realpath "$out")
"$vgdr" run "$root/tests/data/tiny_gdr.toml" --out "$out/tiny" >/dev/null 2>&1
for h in hopper_lattice hopper_random hopper_drum_bed; do
  "$vgdr" hopper "$here/$h.toml" --out "$out/$h" >/dev/null 2>&1
done
cd "$out"
# record.csv and bed_final.csv name the scenario file by its absolute path: hashed without those lines.
for f in tiny/record.csv tiny/bed_final.csv; do
  grep -v '^# \(source\|scenario\) = ' "$f" | sha256sum | sed "s#-\$#$f (less its path lines)#"
done
sha256sum tiny/filtered.csv tiny/spectrum.csv */discharge.csv
cat tiny/vtk/* | sha256sum | sed 's#-$#tiny/vtk/*#'
