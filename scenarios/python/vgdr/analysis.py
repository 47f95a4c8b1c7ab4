"""The GDR analysis on numpy arrays and recording files: exactly what ``vgdr analyze`` runs
(dsp::analyze with the options its flags give)."""

import json

import numpy as np

from . import _vgdr

DEFAULT_BAND_HZ = (0.1, 5.0)


class AnalysisResult:
    """One analysed load-cell record (dsp::AnalysisResult).

    Attributes (numbers in the signal's unit, ``signal_unit``: "N", or "m3" with a density):

    * ``rsd_percent`` -- RSD [%] = 100 x SD of the filtered signal / ``rsd_reference_value``;
      ``rsd_reference`` says which reference ("bed_weight" with ``bed_mass_kg``, else "raw_mean");
    * ``rsd_se_percent`` -- its record-length standard error [percentage points], or None when the
      record holds fewer than two blocks of one period of the low band edge;
      ``rsd_block_percent`` the RSD of each block (numpy);
    * ``sd``, ``variance``, ``mean`` -- of the filtered signal; ``raw_mean``, ``raw_sd`` -- of the raw;
    * ``filtered`` -- the band-passed signal (numpy, read-only view);
    * ``frequency_hz``, ``psd`` -- the power spectrum of the raw signal (numpy, read-only views);
    * ``peaks``, ``peaks_in_band`` -- lists of {"frequency_hz", "power"};
    * ``avalanches`` -- dict: count, threshold, mean/sd amplitude and interval, rate_hz, events, histogram;
    * ``band_hz``, ``sample_rate_hz``, ``duration_s``, ``speed_rpm``, ``warnings``;
    * ``summary`` -- the dict ``vgdr analyze`` writes as summary.json (the same numbers).
    """

    def __init__(self, core):
        self._core = core

    def __getattr__(self, name):
        return getattr(self._core, name)

    @property
    def summary(self):
        """The analysis summary as a dict: the keys and values of ``vgdr analyze``'s summary.json."""
        return json.loads(self._core.summary_json())

    def __repr__(self):
        se = "" if self.rsd_se_percent is None else f" +- {self.rsd_se_percent:.2g}"
        return (f"<AnalysisResult RSD {self.rsd_percent:.4g}{se} % (SD {self.sd:.6g} {self.signal_unit}, "
                f"{self.band_hz[0]:g}-{self.band_hz[1]:g} Hz, {self.avalanches['count']} avalanches)>")


def _calibration_text(calibration):
    if calibration is None or isinstance(calibration, str):
        return calibration
    if isinstance(calibration, (int, float)):
        return repr(float(calibration))
    newtons_per_count, offset_counts = calibration
    return f"{float(newtons_per_count)!r}:{float(offset_counts)!r}"


def read_recording(path, *, sample_rate_hz=None, load_column="", unit="", min_duration_s=0.0):
    """Reads a load-cell recording (CSV, docs/dsp.md) as ``vgdr analyze`` does.

    ``sample_rate_hz`` [Hz] for files without a time_s column; ``load_column`` picks one of several
    load_* columns; ``unit`` ("N", "kg", "lbf", "counts") when the column name does not say;
    ``min_duration_s`` [s] refuses shorter records (``vgdr analyze`` asks one period of the low band
    edge; :func:`analyze` checks that anyway). Errors name the file and line. Returns a
    :class:`Recording` (``load``, ``time_s``, ``channel(name)`` as numpy arrays).
    """
    return _vgdr.read_recording(str(path), sample_rate_hz, load_column, unit, float(min_duration_s))


def _as_recording(time_s, load, sample_rate_hz, unit, speed_rpm):
    if isinstance(time_s, _vgdr.Recording):
        if load is not None:
            raise TypeError("analyze(recording): give the load only with time_s, not with a Recording")
        return time_s
    if load is None:
        raise TypeError("analyze: give time_s and load (numpy arrays), or a Recording")
    load = np.ascontiguousarray(load, dtype=float).ravel()
    times = None if time_s is None else np.ascontiguousarray(time_s, dtype=float).ravel()
    return _vgdr.make_recording(times, load, sample_rate_hz, unit, speed_rpm, "numpy arrays")


def analyze(time_s, load=None, *, band_hz=DEFAULT_BAND_HZ, bed_mass_kg=None, density_kg_m3=None,
            sample_rate_hz=None, unit="N", speed_rpm=None, filter="brick-wall", butterworth_order=4,
            spectrum="periodogram", calibration=None, n_peaks=10, rsd_reference=None, rig_scenario=None):
    """Analyses a load-cell signal exactly as ``vgdr analyze`` does: FFT, keep the band, inverse FFT, RSD.

    ``analyze(time_s, load, ...)`` with numpy arrays: the load sampled at ``time_s`` [s] (uniform; or
    ``time_s=None`` and ``sample_rate_hz``), in ``unit`` ("N", "kg", "lbf" or "counts" with
    ``calibration``); or ``analyze(recording, ...)`` with a :class:`Recording` from
    :func:`read_recording`.

    Options, as the flags of ``vgdr analyze``: ``band_hz=(lo, hi)`` [Hz] (--band), ``bed_mass_kg`` [kg]
    (--bed-mass-kg: RSD relative to the bed weight; without it relative to the mean raw reading, with a
    warning), ``density_kg_m3`` (--density-kg-m3), ``filter`` ("brick-wall" or "butterworth") and
    ``butterworth_order``, ``spectrum`` ("periodogram" or "welch"), ``calibration`` (N per count, or
    (N per count, offset counts)), ``n_peaks``, ``rsd_reference`` (--rsd-reference: "bed-weight",
    "load-cell-mean", "load-cell-full-scale" with ``rig_scenario``, "sd-grams", "sd-cm3" with
    ``density_kg_m3``; docs/filter-study.md, "The paper's R.S.D. normalisation"), ``rig_scenario``
    (--rig-scenario: the scenario file whose rig made the record); ``speed_rpm`` records the drum speed.
    Bad options raise ``ValueError`` naming the flag. Returns an :class:`AnalysisResult`.
    """
    rec = _as_recording(time_s, load, sample_rate_hz, unit, speed_rpm)
    lo, hi = band_hz
    options = _vgdr.analysis_options(float(lo), float(hi), filter, int(butterworth_order), spectrum, density_kg_m3,
                                     bed_mass_kg, _calibration_text(calibration), int(n_peaks),
                                     rsd_reference, None if rig_scenario is None else str(rig_scenario))
    return AnalysisResult(_vgdr.analyze(rec, options))


def flow_index(measurements):
    """The flow index: the mean RSD [%] of the records at 5, 10, 15 and 20 rpm (dsp::flow_index).

    ``measurements``: :class:`AnalysisResult` objects whose records carry their speed (``# speed_rpm``
    in the file, or ``speed_rpm=`` to :func:`analyze`), or (speed_rpm, rsd_percent[, rsd_se_percent])
    tuples. Other speeds are ignored (listed in ``ignored_speeds_rpm``); a missing speed raises
    ``ValueError``. Returns {"value", "record_se_percent" (None unless every record has an SE),
    "ignored_speeds_rpm"}.
    """
    rows = []
    for m in measurements:
        if isinstance(m, AnalysisResult):
            if m.speed_rpm is None:
                raise ValueError("flow_index: an analysis without a drum speed (give speed_rpm= to analyze)")
            rows.append((m.speed_rpm, m.rsd_percent, m.rsd_se_percent))
        else:
            m = tuple(m)
            rows.append((float(m[0]), float(m[1]), None if len(m) < 3 or m[2] is None else float(m[2])))
    return _vgdr.flow_index(rows)
