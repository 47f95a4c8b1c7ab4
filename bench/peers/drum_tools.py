#!/usr/bin/env python3
"""Helpers for the DEM-drum peer benchmark (LIGGGHTS 3.8 / LAMMPS vs vgdr). Standard library only.

Subcommands:
  stl    write the drum as an ASCII STL (closed cylinder, axis along y, both end caps; --no-caps: the
         mantle alone, for decks whose end walls are primitive planes), metres
  data   write a LAMMPS/LIGGGHTS data file (atom_style sphere/granular) with N spheres on a jittered
         cubic lattice filling the drum from the bottom up (seeded, deterministic); --types K declares
         K atom types (the spheres are type 1; LIGGGHTS needs a type per wall material)
  fill   fill fraction and packing fraction of a settled bed from a `write_dump ... custom x y z` file
  spin   rotation check from a prep log: bed angular velocity about y and centre-of-mass drift
  loop   particle-steps/s from a log's last "Loop time of ..." line
  vgdr   particle-steps/s from a Google Benchmark JSON file (robust counter lookup)
  rss    peak RSS (kB) from a `/usr/bin/time -v` output file
  contacts  pair contacts and wall contacts per particle from a check run's thermo (peers), or from
         bench_dem's JSON counters (vgdr)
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
    if not a.no_caps:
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
    print("wrote %s: %d triangles (%d around, %d along, %s)" % (
        a.out, len(tris), n_seg, n_len, "no caps" if a.no_caps else "%d cap rings" % n_rings))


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
        f.write("%d atoms\n%d atom types\n\n" % (a.n, a.types))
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


def cmd_contacts(a):
    """Prints 'pair_contacts_per_particle wall_contacts_per_particle omega_bed/omega atoms_min'.

    Peers (a log): the check run's thermo columns cpair (compute contact/atom averaged over the
    atoms: contacts per particle, each pair counted for both particles), nw* (particles touching
    each wall, summed over the walls), lz and r2 (rotation), averaged over the rows after step 0.
    vgdr (a .json): bench_dem's counters coordination and wall_contacts/particle_step (median over
    entries); no rotation figure or atom count (nan)."""
    nan = float("nan")
    if a.file.endswith(".json"):
        with open(a.file) as f:
            doc = json.load(f)
        cz, wz = [], []
        for b in doc.get("benchmarks", []):
            if b.get("run_type") == "aggregate":
                continue
            if "coordination" in b:
                cz.append(float(b["coordination"]))
            if "wall_contacts/particle_step" in b:
                wz.append(float(b["wall_contacts/particle_step"]))
        print("%.4f %.4f nan nan" % (statistics.median(cz) if cz else nan, statistics.median(wz) if wz else nan))
        return
    rows = _thermo_rows(a.file)
    if len(rows) > 1:
        rows = rows[1:]  # step 0 is the restart's state before the first force evaluation

    def col(row, name):  # LAMMPS prints c_x / v_x / f_x, LIGGGHTS 3.8 drops the prefix
        for key in (name, "c_" + name, "v_" + name):
            if key in row:
                return row[key]
        return nan

    if not rows:
        sys.exit("no thermo rows in " + a.file)
    atoms = [r.get("Atoms", nan) for r in rows]
    pair = [col(r, "cpair") for r in rows]
    wall = []
    for r, n in zip(rows, atoms):
        keys = [k for k in r if re.match(r"^(c_|v_)?nw", k)]
        wall.append(sum(r[k] for k in keys) / n if keys else nan)
    omega = 2 * math.pi / a.period
    spin = [col(r, "lz") / col(r, "r2") / omega for r in rows]
    print("%.4f %.4f %.3f %d" % (statistics.mean(pair), statistics.mean(wall), statistics.mean(spin), min(atoms)))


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


# A peer config counts as correct when its check run kept every atom, the bed turns with the drum
# (_OMEGA_OK: the spun-up beds turn at 0.9-1.0 x the drum's rate, docs/performance.md, "Checks that
# the peers' drums rotate"; the range rejects a drum that does not turn) and it turns like the plain
# decks of its problem (_REFERENCE) started from the same bed: within _OMEGA_TOL of their mean. The
# plain decks of the two codes agree to 0.003 over the check (2026-12-23: 0.893-0.896 at 3,600 after
# 2000 steps, 0.995-0.996 at 20,000 after 1000); LIGGGHTS's surface_ang_vel mantle
# (liggghts-plane-sv) is off by 0.10 and 0.046 and has 3-5 % fewer pair contacts.
_OMEGA_OK = (0.75, 1.25)
_OMEGA_TOL = 0.02
_REFERENCE = {"plane": ("liggghts-plane", "lammps-plane"), "mcap": ("liggghts", "lammps")}
_ORDER = ["vgdr-1t", "vgdr-mcap-1t", "liggghts-plane-1r", "liggghts-plane-sv-1r", "liggghts-plane-c6-1r",
          "liggghts-plane-fast-1r", "lammps-plane-1r", "liggghts-1r", "lammps-1r",
          "vgdr-2t", "vgdr-mcap-2t", "liggghts-plane-2r", "liggghts-plane-sv-2r", "liggghts-plane-c6-2r",
          "liggghts-plane-fast-2r", "lammps-plane-2r", "liggghts-2r", "lammps-2r"]


def _problem_of(cfg):
    """Problem of a config whose results row predates the problem column (vgdr then timed variant 2)."""
    return "plane" if "-plane" in cfg else "mcap"


def _read_contacts(path):
    got = {}
    if not path:
        return got
    try:
        with open(path) as f:
            for line in f:
                t = line.rstrip("\n").split("\t")
                if len(t) >= 6 and t[0] != "case":
                    got[(t[0], t[1])] = [float(x) for x in t[3:7]] + [float("nan")] * (7 - len(t))
    except FileNotFoundError:
        pass
    return got


def _correct(case, cfg, contacts, problem):
    """'ok', 'unchecked' or the reason a peer config's check failed."""
    c = contacts.get((case, cfg))
    if c is None:
        return "unchecked"
    omega, atoms = c[2], c[3]
    if atoms == atoms and atoms < int(case):
        return "lost atoms"
    if not (_OMEGA_OK[0] <= omega <= _OMEGA_OK[1]):
        return "not rotating (%.2f)" % omega
    ref = [v[2] for (k, name), v in contacts.items()
           if k == case and name.rsplit("-", 1)[0] in _REFERENCE.get(problem, ()) and v[2] == v[2]]
    if ref and abs(omega - statistics.mean(ref)) > _OMEGA_TOL:
        return "turns unlike the plain decks (%.2f vs %.2f)" % (omega, statistics.mean(ref))
    return "ok"


def cmd_table(a):
    rows = []
    with open(a.tsv) as f:
        for line in f:
            t = line.rstrip("\n").split("\t")
            if len(t) >= 5 and t[0] != "case":
                if len(t) < 10:
                    t = t + [""] * (9 - len(t)) + [_problem_of(t[2])]
                rows.append(t)
    contacts = _read_contacts(a.contacts)
    cases = sorted({r[0] for r in rows}, key=lambda c: int(c))
    for case in cases:
        rs = [r for r in rows if r[0] == case]
        configs = [c for c in _ORDER if any(r[2] == c for r in rs)] + sorted({r[2] for r in rs} - set(_ORDER))
        rounds = sorted({int(r[1]) for r in rs})
        problem = {r[2]: r[9] for r in rs}
        cores = {r[2]: r[8] for r in rs}

        def rate(c, k):
            hit = [r for r in rs if r[2] == c and int(r[1]) == k and r[3] not in ("", "nan")]
            return float(hit[0][3]) if hit else None

        print("\n== %s particles: particle-steps/s (1e6), peak RSS per particle (kB), contacts per particle ==" % case)
        print("%-24s%-7s" % ("config", "prob.") + "".join("%8s" % ("r%d" % k) for k in rounds) +
              "%9s%9s%7s%9s%7s%7s%8s  %s" % ("median", "kB/part", "cpu_sh", "per_cpu", "pair", "wall", "w_bed/w", "check"))
        for c in configs:
            line = "%-24s%-7s" % (c, problem[c])
            v = [x for x in (rate(c, k) for k in rounds) if x is not None]
            line += "".join("%8.3f" % (rate(c, k) / 1e6) if rate(c, k) is not None else "%8s" % "-" for k in rounds)
            line += "%9.3f" % (statistics.median(v) / 1e6) if v else "%9s" % "-"
            kb = [float(r[4]) / int(case) for r in rs if r[2] == c and r[4] not in ("", "nan")]
            line += "%9.2f" % statistics.median(kb) if kb else "%9s" % "-"
            # CPU time / (wall time x cores used): < 1 means the run was starved by other processes
            share = [float(r[6]) / (float(r[7]) * float(r[8])) for r in rs
                     if r[2] == c and r[6] not in ("", "nan") and r[7] not in ("", "nan", "0")]
            line += "%7.2f" % statistics.median(share) if share else "%7s" % "-"
            # particle-steps per CPU-second (steps = rate x loop time / N): less sensitive to sharing
            # the cores, but it includes start-up and, for MPI, busy-waiting
            pcpu = [float(r[3]) * float(r[5]) / float(r[6]) for r in rs
                    if r[2] == c and "nan" not in (r[3], r[5], r[6]) and "" not in (r[3], r[5], r[6])]
            line += "%9.3f" % (statistics.median(pcpu) / 1e6) if pcpu else "%9s" % "-"
            ct = contacts.get((case, c))
            if ct:
                line += "%7.3f%7.3f" % (ct[0], ct[1]) + ("%8.3f" % ct[2] if ct[2] == ct[2] else "%8s" % "-")
            else:
                line += "%7s%7s%8s" % ("-", "-", "-")
            line += "  " + ("" if c.startswith("vgdr") else _correct(case, c, contacts, problem[c]))
            print(line)
        print("vgdr / the fastest correct peer config of the same problem and core count, per round (peer):")
        for num in [c for c in configs if c.startswith("vgdr")]:
            peers = [c for c in configs if not c.startswith("vgdr") and problem[c] == problem[num]
                     and cores[c] == cores[num] and _correct(case, c, contacts, problem[c]) in ("ok", "unchecked")]
            per, parts = [], []
            for k in rounds:
                x = rate(num, k)
                best = max(((rate(c, k), c) for c in peers if rate(c, k) is not None), default=None)
                if x is not None and best is not None:
                    per.append(x / best[0])
                    parts.append("%.3f (%s)" % (x / best[0], best[1]))
            label = "%s (%s, %s core%s)" % (num, problem[num], cores[num], "" if cores[num] == "1" else "s")
            if per:
                print("  %-32s %s   median %.3f" % (label, "  ".join(parts), statistics.median(per)))
            else:
                print("  %-32s n/a (no correct peer config of this problem and core count)" % label)
        print("all ratios of the same problem and core count, and own 2/1 speed-ups (per round, then median):")
        pairs = []
        for num in [c for c in configs if c.startswith("vgdr")]:
            pairs += [(num, c) for c in configs if not c.startswith("vgdr") and problem[c] == problem[num]
                      and cores[c] == cores[num]]
        pairs += [(c, c[:-2] + "1" + c[-1]) for c in configs if c.endswith(("-2t", "-2r"))]
        for num, den in pairs:
            per = [rate(num, k) / rate(den, k) for k in rounds if rate(num, k) is not None and rate(den, k) is not None]
            if per:
                print("  %-48s %s   median %.3f" % (num + " / " + den, " ".join("%.3f" % p for p in per),
                                                   statistics.median(per)))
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
    s.add_argument("--no-caps", action="store_true", help="mantle only (end walls are primitive planes)")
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
    s.add_argument("--types", type=int, default=1, help="atom types declared (spheres are type 1)")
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
    s = sub.add_parser("contacts")
    s.add_argument("file", help="a check run's log (peers) or bench_dem's JSON output (vgdr)")
    s.add_argument("--period", type=float, default=4.0)
    s = sub.add_parser("table")
    s.add_argument("tsv")
    s.add_argument("--contacts", help="contacts.tsv written by compare_drum.sh (check runs, vgdr counters)")
    a = p.parse_args()
    globals()["cmd_" + a.cmd](a)


if __name__ == "__main__":
    main()
