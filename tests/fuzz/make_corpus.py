#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpus into tests/fuzz/corpus/ (committed; rerun after a format change).

recording/: small recordings of every layout the reader takes (header with time and load in N, kg,
lbf or counts, extra channels, CRLF, comments; headerless one and two columns), 200 rows at 20 Hz so
the fuzz target's analysis pass (10 s at 20 Hz) accepts them, plus the issue's 1e308 sample and an
irregular time column. stl/: a tetrahedron and a cube, binary and ASCII. scenario/: every shipped
scenario and preset and the test scenarios of tests/data.
"""
import math
import shutil
import struct
from pathlib import Path

root = Path(__file__).resolve().parents[2]
corpus = root / "tests" / "fuzz" / "corpus"


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, newline="")


def recordings(d):
    n, fs = 200, 20.0
    rows = ["%g,%.6g" % (i / fs, 10 + 0.3 * math.sin(math.pi * i / fs) + 0.05 * ((i * 7919) % 13 - 6) / 6)
            for i in range(n)]
    write(d / "time_load_N.csv", "\n".join(["# vgdr recording", "# speed_rpm = 15", "time_s,load_N"] + rows) + "\n")
    write(d / "headerless_1col.csv", "\n".join("%.5g" % (2 + 0.1 * math.sin(i / 3.0)) for i in range(n)) + "\n")
    write(d / "headerless_2col.csv", "\n".join("%g,%.5g" % (i / fs, 2 + 0.1 * math.cos(i / 5.0)) for i in range(n)) + "\n")
    rows = ["%g,%d,%.4g" % (i / fs, 8000 + int(300 * math.sin(i / 4.0)), 0.01 * math.sin(i / 4.0)) for i in range(n)]
    write(d / "counts_extra_crlf.csv", "\r\n".join(["time_s,load_counts,truth_com_x_m"] + rows) + "\r\n")
    rows = ["%g,%.5g" % (i / fs, 1.5 + 0.02 * math.sin(i / 2.0)) for i in range(n)]
    write(d / "load_kg.csv", "\n".join(["# speed_rpm = 5", "time_s,load_kg"] + rows) + "\n")
    rows = ["%g , %.5g , %d" % (i / fs, 3 + 0.01 * math.sin(i / 2.0), i) for i in range(n)]
    write(d / "load_lbf_spaces.csv", "\n".join(["time_s , load_lbf , other"] + rows) + "\n")
    rows = ["%g,%s" % (i / fs, "1e308" if i == 100 else "%.5g" % (5 + 0.1 * math.sin(i / 3.0))) for i in range(n)]
    write(d / "absurd_sample.csv", "\n".join(["time_s,load_N"] + rows) + "\n")
    write(d / "irregular.csv", "time_s,load_N\n0,1\n0.05,1.1\n0.2,1.2\n0.25,1\n")


def stl_ascii(tris, name):
    out = ["solid %s" % name]
    for t in tris:
        out.append(" facet normal 0 0 1\n  outer loop")
        out += ["   vertex %g %g %g" % v for v in t]
        out.append("  endloop\n endfacet")
    return "\n".join(out + ["endsolid %s" % name]) + "\n"


def stl_binary(tris):
    b = bytearray(b"vgdr fuzz seed".ljust(80, b" ")) + struct.pack("<I", len(tris))
    for t in tris:
        b += struct.pack("<3f", 0, 0, 1)
        for v in t:
            b += struct.pack("<3f", *v)
        b += b"\0\0"
    return bytes(b)


def stls(d):
    d.mkdir(parents=True, exist_ok=True)
    tet = [((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 0, 1), (1, 0, 0)),
           ((0, 0, 0), (0, 1, 0), (0, 0, 1)), ((1, 0, 0), (0, 0, 1), (0, 1, 0))]
    cube = []
    for ax in range(3):
        for side in (0, 1):
            def p(u, v):
                c = [0, 0, 0]
                c[ax], c[(ax + 1) % 3], c[(ax + 2) % 3] = side, u, v
                return tuple(c)
            cube += [(p(0, 0), p(1, 0), p(1, 1)), (p(0, 0), p(1, 1), p(0, 1))]
    write(d / "tetra_ascii.stl", stl_ascii(tet, "t"))
    (d / "tetra_binary.stl").write_bytes(stl_binary(tet))
    (d / "cube_binary.stl").write_bytes(stl_binary(cube))
    mm = [tuple(tuple(1000 * x for x in v) for v in t) for t in cube]
    write(d / "cube_ascii_mm.stl", stl_ascii(mm, "cube mm"))


def scenarios(d):
    d.mkdir(parents=True, exist_ok=True)
    for pattern in ("scenarios/*.toml", "scenarios/materials/*.toml", "scenarios/rigs/*.toml", "tests/data/*.toml"):
        for f in sorted(root.glob(pattern)):
            shutil.copy(f, d / f.name)


recordings(corpus / "recording")
stls(corpus / "stl")
scenarios(corpus / "scenario")
