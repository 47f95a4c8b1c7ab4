#!/usr/bin/env python3
"""Stationarity checks of a finished `vgdr run` folder, and cropping a record (stdlib only).

  record_windows.py windows RUN_DIR [--filtered-window-s 2] [--truth-window-s 4]
      per window: SD of the band-passed load cell [N] (RUN_DIR/filtered.csv), and from the ground
      truth (RUN_DIR/record.csv) SD(I)/I of the bed's moment of inertia about the drum axis [%] and
      the COM angle from the downward vertical, mean +- SD [deg].
  record_windows.py crop RECORD.csv --last-s T --out OUT.csv
      keeps the header lines and the last T seconds of samples, for `vgdr analyze` / `vgdr flow-index`.
  record_windows.py line-share SPECTRUM.csv --hz F [--bins 1] [--band-lo-hz 0.1] [--band-hi-hz 5]
      a line's share of the in-band variance: the periodogram (frequency_hz, psd_N2_per_hz, as a
      results folder's spectrum.csv) summed times the bin width over the bin nearest F +- bins, against
      the sum over the band; prints both [N^2], the share, and sqrt(1 - share) (the RSD without it).

Used for docs/validation.md, "The paper-scale sweep" (the start-up transient at 15 / 20 rpm, the
wobble's share of the steady 15 / 20 rpm signal).
"""
import argparse
import csv
import math
import os
import sys


def data_lines(path):
    with open(path) as f:
        for line in f:
            if not line.startswith('#'):
                yield line


def windowed(t, columns, window_s, stat):
    """stat(list of column slices) for consecutive windows of window_s seconds from t[0]."""
    out, start, i0 = [], t[0], 0
    for i in range(len(t) + 1):
        if i == len(t) or t[i] >= start + window_s - 1e-9:
            if i == len(t) and t[-1] - start < window_s - 1.5 * (t[1] - t[0]):
                break  # an incomplete last window
            out.append(stat([c[i0:i] for c in columns]))
            start, i0 = start + window_s, i
    return out


def mean_sd(v):
    m = sum(v) / len(v)
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / len(v))


def cmd_windows(a):
    t, y = [], []
    for row in csv.DictReader(data_lines(os.path.join(a.run_dir, 'filtered.csv'))):
        t.append(float(row['time_s']))
        y.append(float(row[[k for k in row if k.startswith('filtered_')][0]]))
    sds = windowed(t, [y], a.filtered_window_s, lambda c: mean_sd(c[0])[1])
    print(f'filtered load-cell SD per {a.filtered_window_s:g} s from t = {t[0]:g} s [N]:',
          ' '.join(f'{s:.3f}' for s in sds))
    t, inertia, angle = [], [], []
    for row in csv.DictReader(data_lines(os.path.join(a.run_dir, 'record.csv'))):
        t.append(float(row['time_s']))
        inertia.append(float(row['truth_moment_of_inertia_kg_m2']))
        angle.append(math.degrees(math.atan2(-float(row['truth_com_x_m']), -float(row['truth_com_z_m']))))

    def truth_stat(c):
        mi, si = mean_sd(c[0])
        ma, sa = mean_sd(c[1])
        return f'{100 * si / mi:.2f}% / {ma:.1f}+-{sa:.1f}'
    print(f'SD(I)/I / COM angle [deg] per {a.truth_window_s:g} s:',
          '  '.join(windowed(t, [inertia, angle], a.truth_window_s, truth_stat)))


def cmd_crop(a):
    lines = list(open(a.record))
    header = [l for l in lines if l.startswith('#') or l.startswith('time_s')]
    rows = [l for l in lines if not (l.startswith('#') or l.startswith('time_s'))]
    t_end = float(rows[-1].split(',', 1)[0])
    kept = [l for l in rows if float(l.split(',', 1)[0]) >= t_end - a.last_s + 1e-9]
    tmp = a.out + '.tmp'
    with open(tmp, 'w') as f:
        f.writelines(header + kept)
    os.replace(tmp, a.out)
    print(f'{a.out}: {len(kept)} samples, t = {kept[0].split(",", 1)[0]} .. {t_end:g} s')


def cmd_line_share(a):
    rows = [(float(r[0]), float(r[1])) for r in csv.reader(data_lines(a.spectrum)) if r and r[0] != 'frequency_hz']
    df = rows[1][0] - rows[0][0]
    band = sum(psd * df for f, psd in rows if a.band_lo_hz <= f <= a.band_hi_hz)
    line = sum(psd * df for f, psd in rows if abs(f - a.hz) <= (a.bins + 0.01) * df)
    share = line / band
    print(f'{a.spectrum}: line {a.hz:g} Hz +- {a.bins} bin(s) of {df:g} Hz: {line:.4g} N^2 of {band:.4g} N^2 '
          f'in {a.band_lo_hz:g}-{a.band_hi_hz:g} Hz, share {100 * share:.1f} %, RSD factor without it '
          f'{math.sqrt(max(0.0, 1 - share)):.3f}')


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='cmd', required=True)
    w = sub.add_parser('windows')
    w.add_argument('run_dir')
    w.add_argument('--filtered-window-s', type=float, default=2.0)
    w.add_argument('--truth-window-s', type=float, default=4.0)
    c = sub.add_parser('crop')
    c.add_argument('record')
    c.add_argument('--last-s', type=float, required=True)
    c.add_argument('--out', required=True)
    s = sub.add_parser('line-share')
    s.add_argument('spectrum')
    s.add_argument('--hz', type=float, required=True)
    s.add_argument('--bins', type=int, default=1)
    s.add_argument('--band-lo-hz', type=float, default=0.1)
    s.add_argument('--band-hi-hz', type=float, default=5.0)
    a = p.parse_args()
    lengths = {'crop': lambda: {'--last-s': a.last_s},
               'windows': lambda: {'--filtered-window-s': a.filtered_window_s, '--truth-window-s': a.truth_window_s},
               'line-share': lambda: {'--hz': a.hz}}[a.cmd]()
    for name, value in lengths.items():
        if not value > 0:
            sys.exit(f'record_windows.py: {name} = {value:g} is out of range (> 0 s)')
    if a.cmd == 'line-share' and not (a.bins >= 0 and 0 <= a.band_lo_hz < a.band_hi_hz):
        sys.exit(f'record_windows.py: --bins = {a.bins} (>= 0) or --band-lo-hz = {a.band_lo_hz:g} / --band-hi-hz = '
                 f'{a.band_hi_hz:g} (0 <= lo < hi) is out of range')
    try:
        {'windows': cmd_windows, 'crop': cmd_crop, 'line-share': cmd_line_share}[a.cmd](a)
    except (OSError, KeyError, ValueError, IndexError) as e:
        sys.exit(f'record_windows.py: cannot read the run / record ({type(e).__name__}: {e})')


if __name__ == '__main__':
    main()
