"""Checked samples of a log -> a :class:`FlightLog` on one uniform time base (seed section 3.1).

Every reader ends here: it hands over, per field, the SI values at the source's time stamps (NaN
where a slower sensor had no sample), and gets back the log with every column interpolated onto a
uniform time base, the horizontal ground speed derived where the log has no GPS speed column, and
the vertical speed of the whole log for display. Nothing here depends on the file format.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import pandas as pd

from model.flight.input_bounds import shown
from model.logs.flight_log import FlightLog, LogError, SegmentOptions, smoothed_derivative, vertical_speed
from model.logs.schema import FIELDS, OPTIONAL_FIELDS, Column

__all__ = ["build_flight_log", "MAX_RATE_HZ", "MAX_ROW_RATE_HZ", "MAX_SAMPLES"]

_EARTH_RADIUS_M = 6371008.8  # mean Earth radius (IUGG), for the local flat-Earth projection of lat/lon

# Limits of the time base, so a few rows cannot ask for terabytes (the rate is 1 / median step).
#: Highest rate of the uniform time base [Hz]: autopilots log attitude at up to a few hundred Hz and
#: GPS, baro and throttle at 5-50 Hz; the model's fastest dynamics (the body-z velocity) settle in
#: hundredths of a second. Faster sources (and faster rates a reader asks for) are resampled to this
#: rate, and a note says so; a user's ``rate_hz`` above it is refused by :func:`model.logs.load.load_log`.
MAX_RATE_HZ = 1000.0
#: Rows closer than 1 / this [Hz] (median, 0.5 us) are refused: loggers stamp in microseconds, so such
#: stamps are a time column read in the wrong unit (microseconds read as seconds, ...). Interleaved
#: messages a few microseconds apart (a log with a row per message) pass, and are resampled.
MAX_ROW_RATE_HZ = 2_000_000.0
#: Most samples of the time base: 33 min at 1 kHz, 22 h at 25 Hz; about 16 MB per column.
MAX_SAMPLES = 2_000_000


def build_flight_log(label: str, values: dict[str, np.ndarray], columns: dict[str, Column], rows_read: int,
                     dropped: dict[str, int], rate_hz: float | None) -> FlightLog:
    """The log on a uniform time base.

    Parameters
    ----------
    label : str
        The log's name.
    values : dict
        Field key -> SI values, shape (m,), one per kept row; ``values["time"]`` [s] strictly
        increasing, no NaN; other fields NaN where the row has no sample, at least two samples each
        and one at the first and the last time stamp.
    columns : dict
        Field key -> :class:`Column` it was read from (for the mapping, units and notes).
    rows_read : int
        Data rows in the source.
    dropped : dict
        Reason -> rows dropped for it (kept as :attr:`FlightLog.rows_dropped`).
    rate_hz : float or None
        Rate of the time base [Hz]; None: the source's median row rate.

    Returns
    -------
    FlightLog

    Raises
    ------
    LogError
        If the time base would have fewer than 5 or more than :data:`MAX_SAMPLES` samples, or the
        rows come faster than :data:`MAX_ROW_RATE_HZ`.
    """
    t_s = values["time"] - values["time"][0]
    notes: list[str] = []
    rate, source_rate = _time_base_rate(label, columns, t_s, rate_hz, notes)
    dt = 1.0 / rate
    n_float = t_s[-1] / dt + 1e-9
    if n_float + 1 > MAX_SAMPLES:
        raise LogError(f"{label}: {t_s[-1]:.4g} s at {rate:.4g} Hz is {n_float + 1:.3g} samples, over the limit of "
                       f"{MAX_SAMPLES:,} samples; cut the log or lower the rate of the time base (--rate, rate_hz)")
    n = int(math.floor(n_float)) + 1
    if n < 5:
        given = " (rate_hz, --rate)" if rate_hz is not None else ""
        raise LogError(f"{label}: only {n} samples on a {rate:.3g} Hz time base{given}; the log is too short")
    grid = np.arange(n) * dt

    def on_grid(k: str) -> np.ndarray:
        v = values[k]
        ok = ~np.isnan(v)
        return np.interp(grid, t_s[ok], v[ok])

    raw = pd.DataFrame({"time_s": t_s})
    for k in values:
        if k != "time":
            raw[FIELDS[k].canonical] = values[k]
            n_missing = int(np.isnan(values[k]).sum())
            if n_missing:
                notes.append(f"{columns[k].source}: {n_missing} empty cells (slower sensor or dropouts) interpolated")
    mapping = {FIELDS[k].canonical: columns[k].source for k in columns}
    data = pd.DataFrame({"time_s": grid})
    if "speed" in values:
        data["ground_speed_m_s"] = on_grid("speed")
    else:
        data["ground_speed_m_s"], mapping["ground_speed_m_s"], note = _derived_ground_speed(values, columns, on_grid, dt)
        notes.append(note)
    for k in ("altitude", "pitch", "throttle") + OPTIONAL_FIELDS:
        if k in values:
            data[FIELDS[k].canonical] = on_grid(k)
    data["vertical_speed_m_s"] = vertical_speed(data["altitude_m"].to_numpy(), dt, SegmentOptions())
    return FlightLog(name=label, data=data, raw=raw, mapping=mapping, units={k: c.unit for k, c in columns.items()},
                     mapping_origin={k: c.origin for k, c in columns.items()}, rows_read=rows_read, rows_dropped=dropped,
                     notes=notes, source_rate_hz=source_rate, rate_hz=rate, source_t0_s=float(values["time"][0]))


def _time_base_rate(label: str, columns: dict[str, Column], t_s: np.ndarray, rate_hz: float | None,
                    notes: list[str]) -> tuple[float, float]:
    """The rate of the time base and the source's median row rate (3 digits) [Hz], within the limits above."""
    step_s = float(np.median(np.diff(t_s)))
    if not step_s * MAX_ROW_RATE_HZ >= 1.0:  # also catches a step so small that 1 / step is infinite
        time_col = columns["time"]
        raise LogError(f"{label}: column {shown(time_col.source)}: rows {step_s:.3g} s apart (median), finer than "
                       f"any logger's clock (microseconds): check the time column's unit "
                       f"(read as {time_col.unit}; pass --units time=...)")
    source_rate = float(f"{1.0 / step_s:.3g}")  # 3 digits: jittered stamps give 24.97 Hz
    rate = source_rate if rate_hz is None else float(rate_hz)
    if not rate > 0:
        raise ValueError(f"rate_hz: must be a positive number, got {rate_hz!r}")
    if rate > MAX_RATE_HZ:
        which = "rows" if rate_hz is None else "the rate asked for"
        notes.append(f"{which} at {rate:g} Hz resampled to {MAX_RATE_HZ:g} Hz, the highest rate of the time base")
        return MAX_RATE_HZ, source_rate
    return rate, source_rate


def _derived_ground_speed(values: dict[str, np.ndarray], columns: dict[str, Column],
                          on_grid: Callable[[str], np.ndarray], dt_s: float) -> tuple[np.ndarray, str, str]:
    """Horizontal ground speed [m/s] on the time base from north/east velocities, positions or lat/lon.

    Returns the speed, shape (n,), its mapping entry (``"hypot(vn, ve)"``, ``"d/dt(north, east)"``)
    and the note saying how it was derived.
    """
    if "vn" in values and "ve" in values:
        vn_src, ve_src = columns["vn"].source, columns["ve"].source
        return (np.hypot(on_grid("vn"), on_grid("ve")), f"hypot({vn_src}, {ve_src})",
                "ground speed derived from the north and east velocities")
    if "north" in values and "east" in values:
        north, east = on_grid("north"), on_grid("east")
        srcs = (columns["north"].source, columns["east"].source)
    else:
        lat, lon = on_grid("lat"), on_grid("lon")
        lat0 = math.radians(float(lat[0]))
        north = np.radians(lat - lat[0]) * _EARTH_RADIUS_M
        east = np.radians(lon - lon[0]) * _EARTH_RADIUS_M * math.cos(lat0)
        srcs = (columns["lat"].source, columns["lon"].source)
    vn = smoothed_derivative(north, dt_s, 1.0, 2)
    ve = smoothed_derivative(east, dt_s, 1.0, 2)
    return (np.hypot(vn, ve), f"d/dt({srcs[0]}, {srcs[1]})",
            f"ground speed derived by differentiating positions {srcs[0]}, {srcs[1]} (Savitzky-Golay, 1 s)")
