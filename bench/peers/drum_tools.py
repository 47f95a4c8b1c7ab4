#!/usr/bin/env python3
"""Helpers for the DEM-drum peer benchmark (LIGGGHTS 3.8 / LAMMPS vs vgdr). Standard library only.

Subcommands:
  stl    write the drum as an ASCII STL (closed cylinder, axis along y, both end caps), metres
  data   write a LAMMPS/LIGGGHTS data file (atom_style sphere/granular) with N spheres on a jittered
         cubic lattice filling the drum from the bottom up (seeded, deterministic)
  fill   fill fraction and packing fraction of a settled bed from a `write_dump ... custom x y z` file
  spin   rotation check from a prep log: bed angular velocity about y and centre-of-mass drift
  loop   particle-steps/s from a log's last "Loop time of ..." line
  vgdr   particle-steps/s from a Google Benchmark JSON file (robust counter lookup)
  rss    peak RSS (kB) from a `/usr/bin/time -v` output file
  table  per-round table, medians and ratios from the results TSV written by compare_drum.sh

Geometry convention (shared with the decks): drum axis along +y through x = z = 0, y in [0, L],
gravity along -z; rotation is right-handed about +y (LIGGGHTS `axis 0 1 0`, LAMMPS `rotate v_theta
0 0 0 0 1 0`).
"""
import argparse
import json
import math
import random
import re
import statistics
import sys


# ---- geometry -----------------------------------------------------------------------------------
def _ring(radius_m, n, y_m):
    if n == 0:
        return [(0.0, y_m, 0.0)]
    return [(radius_m * math.cos(2 * math.pi * i / n), y_m, radius_m * math.sin(2 * math.pi * i / n))
            for i in range(n)]


def _cap_triangles(radius_m, y_m, n_rings, seg_per_ring):
    """Disc of radius radius_m in the plane y = y_m: a centre fan plus annuli with 8k points on
    ring k (zipper triangulation), so triangles stay compact (no long slivers)."""
    tris = []
    prev = _ring(0.0, 0, y_m)
    for k in range(1, n_rings + 1):
        n_out = seg_per_ring * k
        cur = _ring(radius_m * k / n_rings, n_out, y_m)
        if len(prev) == 1:
            for j in range(n_out):
                tris.append((prev[0], cur[j], cur[(j + 1) % n_out]))
        else:
            n_in = len(prev)
            i = j = 0
            while i < n_in or j < n_out:
                a_next = (i + 1) / n_in
                b_next = (j + 1) / n_out
                if j >= n_out or (i < n_in and a_next < b_next):
                    tris.append((prev[i % n_in], prev[(i + 1) % n_in], cur[j % n_out]))
                    i += 1
                else:
                    tris.append((prev[i % n_in], cur[(j + 1) % n_out], cur[j % n_out]))
                    j += 1
        prev = cur
    return tris


def cmd_stl(a):
    n_rings = max(1, round(a.radius / a.cap_ring_width))
    n_seg = a.cap_seg_per_ring * n_rings  # segments around the cylinder == outer cap ring
    n_len = max(1, math.ceil(a.length / a.max_edge))
    tris = []
    for k in range(n_len):  # side: n_seg x n_len quads, two triangles each
        y0, y1 = a.length * k / n_len, a.length * (k + 1) / n_len
        r0, r1 = _ring(a.radius, n_seg, y0), _ring(a.radius, n_seg, y1)
        for i in range(n_seg):
            j = (i + 1) % n_seg
            tris.append((r0[i], r0[j], r1[j]))
            tris.append((r0[i], r1[j], r1[i]))
    tris += _cap_triangles(a.radius, 0.0, n_rings, a.cap_seg_per_ring)
    tris += _cap_triangles(a.radius, a.length, n_rings, a.cap_seg_per_ring)
    with open(a.out, "w") as f:
        f.write("solid drum\n")
        for p, q, r in tris:
            u = [q[i] - p[i] for i in range(3)]
            v = [r[i] - p[i] for i in range(3)]
            nrm = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            s = math.sqrt(sum(c * c for c in nrm)) or 1.0
            f.write("  facet normal %.9e %.9e %.9e\n    outer loop\n" % tuple(c / s for c in nrm))
            for pt in (p, q, r):
                f.write("      vertex %.9e %.9e %.9e\n" % pt)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid drum\n")
    print("wrote %s: %d triangles (%d around, %d along, %d cap rings)" % (a.out, len(tris), n_seg, n_len, n_rings))


def cmd_data(a):
    rng = random.Random(a.seed)
    r = 0.5 * a.diameter
    s = a.spacing
    margin = r + a.jitter + 2e-5  # every sphere starts clear of the wall
    ys = []
    y = margin
    while y <= a.length - margin + 1e-12:
        ys.append(y)
        y += s
    sites = []
    nz = int(2 * (a.radius - margin) / s) + 1
    for kz in range(nz):
        z = -(a.radius - margin) + kz * s
        half = math.sqrt(max(0.0, (a.radius - margin) ** 2 - z * z))
        nx = int(2 * half / s) + 1 if half > 0 else 1
        x0 = -0.5 * (nx - 1) * s
        for kx in range(nx):
            x = x0 + kx * s
            if x * x + z * z > (a.radius - margin) ** 2:
                continue
            for yy in ys:
                sites.append((x, yy, z))
    if len(sites) < a.n:
        sys.exit("drum too small: %d lattice sites for %d particles (reduce --spacing)" % (len(sites), a.n))
    sites = sites[: a.n]  # bottom-up
    pad = 2 * a.diameter
    with open(a.out, "w") as f:
        f.write("DEM drum bed: %d spheres d=%g m, drum R=%g m L=%g m, seed %d\n\n" % (a.n, a.diameter, a.radius, a.length, a.seed))
        f.write("%d atoms\n1 atom types\n\n" % a.n)
        f.write("%.6f %.6f xlo xhi\n" % (-a.radius - pad, a.radius + pad))
        f.write("%.6f %.6f ylo yhi\n" % (-pad, a.length + pad))
        f.write("%.6f %.6f zlo zhi\n\n" % (-a.radius - pad, a.radius + pad))
        f.write("Atoms\n\n")
        for i, (x, yy, z) in enumerate(sites, 1):
            j = [rng.uniform(-a.jitter, a.jitter) for _ in range(3)]
            f.write("%d 1 %.6g %.6g %.9e %.9e %.9e\n" % (i, a.diameter, a.density, x + j[0], yy + j[1], z + j[2]))
    top = max(p[2] for p in sites)
    print("wrote %s: %d atoms, lattice top z = %.4f m" % (a.out, a.n, top))


def _segment_area(radius_m, h_m):
    """Area of the part of a disc (radius R, centre 0) below the horizontal line z = h."""
    h = max(-radius_m, min(radius_m, h_m))
    return radius_m ** 2 * math.acos(-h / radius_m) + h * math.sqrt(radius_m ** 2 - h * h)


def _read_dump_xyz(path):
    pts = []
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    cols = None
    while i < len(lines):
        if lines[i].startswith("ITEM: ATOMS"):
            cols = lines[i].split()[2:]
            pts = []
            i += 1
            while i < len(lines) and not lines[i].startswith("ITEM:"):
                v = lines[i].split()
                if v:
                    pts.append(tuple(float(v[cols.index(c)]) for c in ("x", "y", "z")))
                i += 1
            continue
        i += 1
    return pts


def cmd_fill(a):
    pts = _read_dump_xyz(a.dump)
    n = len(pts)
    r = 0.5 * a.diameter
    # free-surface height: per x-bin highest centre over the central 2/3 of the chord, median of bins
    tops = {}
    for x, _, z in pts:
        b = math.floor(x / a.bin)
        tops[b] = max(tops.get(b, -1e9), z)
    zs = sorted(z for _, _, z in pts)
    chord = []
    for b, z in tops.items():
        xc = (b + 0.5) * a.bin
        half = math.sqrt(max(0.0, a.radius ** 2 - z * z))
        if abs(xc) < 0.66 * half:
            chord.append(z)
    h = statistics.median(chord) if chord else zs[-1]
    area = math.pi * a.radius ** 2
    vp = math.pi / 6 * a.diameter ** 3
    for label, hh in (("surface at top centres", h), ("surface at top centres + r", h + r)):
        seg = _segment_area(a.radius, hh)
        print("%-28s h = %+.4f m  fill = %.3f  packing = %.3f" % (label, hh, seg / area, n * vp / (seg * a.length)))
    print("particles %d, solid fraction of drum %.3f (a 0.60-packed bed of it fills %.3f)" % (
        n, n * vp / (area * a.length), n * vp / 0.60 / (area * a.length)))


def _thermo_rows(path):
    """Thermo rows of every run in a LAMMPS/LIGGGHTS log as dicts keyed by the header names."""
    rows, hdr = [], None
    with open(path, errors="replace") as f:
        for line in f:
            t = line.split()
            if t and t[0] == "Step":
                hdr = t
                continue
            if hdr and t and len(t) == len(hdr):
                try:
                    rows.append(dict(zip(hdr, map(float, t))))
                except ValueError:
                    hdr = None
            elif line.startswith("Loop time"):
                hdr = None
    return rows


def cmd_spin(a):
    rows = _thermo_rows(a.log)
    if not rows:
        sys.exit("no thermo rows in " + a.log)
    omega = 2 * math.pi / a.period
    print("%-8s %10s %10s %10s %12s" % ("step", "com_x_mm", "com_z_mm", "KE_J", "omega_bed/w"))
    nan = float("nan")

    def col(row, name):  # LAMMPS prints c_com[1], LIGGGHTS 3.8 prints com[1]
        return row.get("c_" + name, row.get(name, nan))

    for row in rows:
        lz, r2 = col(row, "lz"), col(row, "r2")
        wb = lz / r2 / omega if r2 and r2 == r2 else nan
        print("%-8d %10.3f %10.3f %10.3e %12.3f" % (row["Step"], 1e3 * col(row, "com[1]"), 1e3 * col(row, "com[3]"),
                                                   row.get("KinEng", nan), wb))


_LOOP = re.compile(r"Loop time of\s+([0-9.eE+-]+)\s+on\s+(\d+)\s+procs?\s+for\s+(\d+)\s+steps\s+with\s+(\d+)\s+atoms")


def cmd_loop(a):
    last = None
    with open(a.log, errors="replace") as f:
        for line in f:
            m = _LOOP.search(line)
            if m:
                last = m
    if not last:
        sys.exit("no 'Loop time' line in " + a.log)
    t, procs, steps, atoms = float(last.group(1)), int(last.group(2)), int(last.group(3)), int(last.group(4))
    print("%.6g %g %d %d %d" % (atoms * steps / t, t, procs, steps, atoms))


def cmd_vgdr(a):
    with open(a.json) as f:
        doc = json.load(f)
    pat = re.compile(a.counter, re.I)
    vals = []
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") not in ("median",):
            continue
        for k, v in b.items():
            if isinstance(v, (int, float)) and pat.search(k):
                vals.append(float(v))
                break
    if not vals:
        sys.exit("no counter matching /%s/ in %s" % (a.counter, a.json))
    print("%.6g" % statistics.median(vals))


def cmd_rss(a):
    """Prints 'peak_rss_kB cpu_s elapsed_s' from a `/usr/bin/time -v` report (nan where missing)."""
    got = {}
    with open(a.file, errors="replace") as f:
        for line in f:
            key, _, val = line.strip().rpartition(": ")
            if key in ("Maximum resident set size (kbytes)", "User time (seconds)", "System time (seconds)"):
                got[key] = float(val)
            elif key.startswith("Elapsed (wall clock) time"):
                sec = 0.0
                for part in val.split(":"):
                    sec = 60 * sec + float(part)
                got["wall"] = sec
    nan = float("nan")
    cpu = got.get("User time (seconds)", nan) + got.get("System time (seconds)", nan)
    print("%g %g %g" % (got.get("Maximum resident set size (kbytes)", nan), cpu, got.get("wall", nan)))


def cmd_table(a):
    rows = []
    with open(a.tsv) as f:
        for line in f:
            t = line.rstrip("\n").split("\t")
            if len(t) >= 5 and t[0] != "case":
                rows.append(t)
    cases = sorted({r[0] for r in rows}, key=lambda c: int(c))
    order = ["vgdr-1t", "liggghts-1r", "lammps-1r", "vgdr-2t", "liggghts-2r", "lammps-2r"]
    for case in cases:
        rs = [r for r in rows if r[0] == case]
        configs = [c for c in order if any(r[2] == c for r in rs)] + sorted({r[2] for r in rs} - set(order))
        rounds = sorted({int(r[1]) for r in rs})
        print("\n== %s particles: particle-steps/s (1e6), peak RSS per particle (kB) ==" % case)
        print("%-12s" % "config" + "".join("%9s" % ("r%d" % k) for k in rounds) +
              "%10s%12s%11s%11s" % ("median", "kB/part", "cpu_share", "per_cpu_s"))
        med = {}
        for c in configs:
            line = "%-12s" % c
            v = []
            kb = []
            for k in rounds:
                hit = [r for r in rs if r[2] == c and int(r[1]) == k]
                if hit and hit[0][3] not in ("", "nan"):
                    v.append(float(hit[0][3]))
                    line += "%9.3f" % (float(hit[0][3]) / 1e6)
                    if hit[0][4] not in ("", "nan"):
                        kb.append(float(hit[0][4]) / int(case))
                else:
                    line += "%9s" % "-"
            if v:
                med[c] = statistics.median(v)
                line += "%10.3f" % (med[c] / 1e6)
            else:
                line += "%10s" % "-"
            line += "%12.2f" % statistics.median(kb) if kb else "%12s" % "-"
            # CPU time / (wall time x cores used): < 1 means the run was starved by other processes
            share = [float(r[6]) / (float(r[7]) * float(r[8])) for r in rs
                     if r[2] == c and len(r) >= 9 and r[6] not in ("", "nan") and r[7] not in ("", "nan", "0")]
            line += "%11.2f" % statistics.median(share) if share else "%11s" % "-"
            # particle-steps per CPU-second (steps = rate x loop time / N): less sensitive to sharing
            # the cores, but it includes start-up and, for MPI, busy-waiting
            pcpu = [float(r[3]) * float(r[5]) / float(r[6]) for r in rs
                    if r[2] == c and len(r) >= 9 and "nan" not in (r[3], r[5], r[6]) and "" not in (r[3], r[5], r[6])]
            line += "%11.3f" % (statistics.median(pcpu) / 1e6) if pcpu else "%11s" % "-"
            print(line)
        # ratios per round (interleaved pairs), then their median
        print("ratios (per round, then median of per-round ratios):")
        for num, den in (("vgdr-1t", "liggghts-1r"), ("vgdr-2t", "liggghts-2r"), ("vgdr-1t", "lammps-1r"),
                         ("liggghts-1r", "lammps-1r"), ("liggghts-2r", "liggghts-1r")):
            per = []
            for k in rounds:
                x = [r for r in rs if r[2] == num and int(r[1]) == k and r[3] not in ("", "nan")]
                y = [r for r in rs if r[2] == den and int(r[1]) == k and r[3] not in ("", "nan")]
                if x and y:
                    per.append(float(x[0][3]) / float(y[0][3]))
            if per:
                print("  %-26s %s   median %.3f" % (num + " / " + den, " ".join("%.3f" % p for p in per), statistics.median(per)))
            else:
                print("  %-26s n/a" % (num + " / " + den))
    _marginal_memory(rows)


def _marginal_memory(rows):
    """Peak-RSS growth per added particle between the smallest and largest case, per config."""
    cases = sorted({int(r[0]) for r in rows})
    if len(cases) < 2:
        return
    lo, hi = cases[0], cases[-1]
    print("\nmarginal memory per particle, (RSS_%d - RSS_%d) / %d particles:" % (hi, lo, hi - lo))
    for c in sorted({r[2] for r in rows}):
        def med(n):
            v = [float(r[4]) for r in rows if int(r[0]) == n and r[2] == c and r[4] not in ("", "nan")]
            return statistics.median(v) if v else None
        a, b = med(lo), med(hi)
        if a is not None and b is not None:
            print("  %-12s %.0f bytes" % (c, 1024 * (b - a) / (hi - lo)))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("stl")
    s.add_argument("--radius", type=float, default=0.045)
    s.add_argument("--length", type=float, default=0.01)
    s.add_argument("--cap-ring-width", type=float, default=0.005, help="radial width of cap rings, m")
    s.add_argument("--cap-seg-per-ring", type=int, default=8, help="points on cap ring k = this * k")
    s.add_argument("--max-edge", type=float, default=0.005, help="max side-triangle length along y, m")
    s.add_argument("--out", required=True)
    s = sub.add_parser("data")
    s.add_argument("--n", type=int, required=True)
    s.add_argument("--radius", type=float, default=0.045)
    s.add_argument("--length", type=float, default=0.01)
    s.add_argument("--diameter", type=float, default=0.002)
    s.add_argument("--density", type=float, default=2500.0)
    s.add_argument("--spacing", type=float, default=0.0022)
    s.add_argument("--jitter", type=float, default=0.00008)
    s.add_argument("--seed", type=int, default=12345)
    s.add_argument("--out", required=True)
    s = sub.add_parser("fill")
    s.add_argument("dump")
    s.add_argument("--radius", type=float, default=0.045)
    s.add_argument("--length", type=float, default=0.01)
    s.add_argument("--diameter", type=float, default=0.002)
    s.add_argument("--bin", type=float, default=0.005)
    s = sub.add_parser("spin")
    s.add_argument("log")
    s.add_argument("--period", type=float, default=4.0)
    s = sub.add_parser("loop")
    s.add_argument("log")
    s = sub.add_parser("vgdr")
    s.add_argument("json")
    s.add_argument("--counter", default=r"particle.?steps")
    s = sub.add_parser("rss")
    s.add_argument("file")
    s = sub.add_parser("table")
    s.add_argument("tsv")
    a = p.parse_args()
    globals()["cmd_" + a.cmd](a)


if __name__ == "__main__":
    main()
