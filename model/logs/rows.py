"""A log's samples while they are checked: rows at time stamps, and the checks every reader shares.

A reader turns its source into rows (one per time stamp; per field the SI value or NaN where that
sensor had no sample) and runs the checks below on them; each refuses an unusable log with a
:class:`LogError` naming the file, the column and where in the source the offending row is. Where
that is depends on the format, so :class:`Rows` carries one ``origin`` value per row (a CSV's file
line, a binary log's raw time stamp) and a ``locate`` function that words it (``row 3 (line 5)``,
``at 12.300 s (TimeUS 95412000)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from model.flight.input_bounds import shown
from model.logs.flight_log import LogError
from model.logs.schema import FIELDS, UNITS, Column

__all__ = ["Rows", "check_time_gaps", "check_values", "drop_outside_common_span", "check_column_gaps"]


@dataclass
class Rows:
    """The rows while they are checked; dropping a row drops it from every field and from ``origin``.

    Attributes
    ----------
    label : str
        The log's name, to start messages with.
    values : dict
        Field key -> SI values, shape (m,); NaN: no sample.
    origin : ndarray, shape (m,)
        Where each row comes from in the source (what ``locate`` words).
    columns : dict
        Field key -> the :class:`Column` it is read from.
    locate : callable
        ``locate(row, origin) -> str``: how messages point at the kept row ``row`` (0-based).
    dropped : dict
        Reason -> rows dropped for it.
    """

    label: str
    values: dict[str, np.ndarray]
    origin: np.ndarray
    columns: dict[str, Column]
    locate: Callable[[int, np.ndarray], str]
    dropped: dict[str, int] = field(default_factory=dict)

    @property
    def time_s(self) -> np.ndarray:
        return self.values["time"]

    def ref(self, row: int) -> str:
        """How messages point at the kept row ``row`` (0-based)."""
        return self.locate(row, self.origin)

    def source(self, key: str) -> str:
        """The column the field ``key`` is read from."""
        return self.columns[key].source

    def drop(self, mask: np.ndarray, reason: str) -> None:
        """Drop the rows where ``mask`` (shape (m,)) is True, counting them under ``reason``."""
        n = int(mask.sum())
        if n:
            self.dropped[reason] = self.dropped.get(reason, 0) + n
            keep = ~mask
            for k in self.values:
                self.values[k] = self.values[k][keep]
            self.origin = self.origin[keep]


def check_time_gaps(rows: Rows, max_gap_s: float) -> None:
    """Consecutive time stamps further apart than ``max_gap_s`` [s] are refused."""
    t = rows.time_s
    gaps = np.flatnonzero(np.diff(t) > max_gap_s)
    if gaps.size:
        i = int(gaps[0])
        raise LogError(f"{rows.label}: column {shown(rows.source('time'))}: time gap of {t[i + 1] - t[i]:.3g} s between "
                       f"{rows.ref(i)} and {rows.ref(i + 1)} (limit {max_gap_s:g} s, max_gap_s); split the log at the gap")


def check_values(rows: Rows) -> None:
    """Values no flight has: throttle outside 0..100 %, |pitch| > 90 deg, negative speeds or voltage, bad lat/lon."""
    values, columns = rows.values, rows.columns

    def check(key: str, bad: np.ndarray, what: str, hint: str = "") -> None:
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            src, unit, _ = columns[key]
            in_file_unit = values[key][i] / (UNITS[FIELDS[key].kind][unit] or 1.0)
            raise LogError(f"{rows.label}: column {shown(src)} {rows.ref(i)}: {what} ({in_file_unit:.6g} {unit})"
                           + (f"; {hint}" if hint else ""))

    with np.errstate(invalid="ignore"):  # an empty cell is NaN: it compares False, and must do so quietly
        thr = values["throttle"]
        check("throttle", thr < 0, "negative throttle")
        thr_hint = "if the column is in percent pass --units throttle=percent" if columns["throttle"].unit == "fraction" else ""
        check("throttle", thr > 1.0 + 1e-9, "throttle above 100 %", thr_hint)
        p = values["pitch"]
        p_hint = "if the column is in degrees pass --units pitch=deg" if columns["pitch"].unit == "rad" else ""
        check("pitch", np.abs(p) > math.pi / 2, "|pitch| above 90 deg", p_hint)
        for k in ("speed", "airspeed"):
            if k in values:
                check(k, values[k] < 0, "negative speed")
        if "voltage" in values:
            check("voltage", values["voltage"] < 0, "negative voltage")
        if "lat" in values:
            check("lat", np.abs(values["lat"]) > 90, "latitude outside [-90, 90] deg")
            check("lon", np.abs(values["lon"]) > 180, "longitude outside [-180, 180] deg")


def drop_outside_common_span(rows: Rows) -> None:
    """Rows before the last column starts or after the first column ends are dropped."""
    t = rows.time_s
    first_t, last_t = t[0], t[-1]
    for k, v in rows.values.items():
        if k == "time":
            continue
        ok = ~np.isnan(v)
        if ok.sum() < 2:
            raise LogError(f"{rows.label}: column {shown(rows.source(k))} has {'no value' if not ok.any() else 'a single value'}; "
                           "a log needs a time series in every used column")
        first_t = max(first_t, t[ok][0])
        last_t = min(last_t, t[ok][-1])
    rows.drop((t < first_t) | (t > last_t), "outside the time span every used column covers")
    t = rows.time_s
    if t.size < 2 or t[-1] - t[0] <= 0:
        raise LogError(f"{rows.label}: the used columns have no common time span with two samples")


def check_column_gaps(rows: Rows, max_gap_s: float) -> None:
    """A column without a value for longer than ``max_gap_s`` [s] is refused (interpolating it would invent data)."""
    t = rows.time_s
    for k, v in rows.values.items():
        if k == "time":
            continue
        ok = ~np.isnan(v)
        tv = t[ok]
        big = np.flatnonzero(np.diff(tv) > max_gap_s)
        if big.size:
            i = int(big[0])
            kept = np.flatnonzero(ok)
            r0, r1 = int(kept[i]), int(kept[i + 1])
            raise LogError(f"{rows.label}: column {shown(rows.source(k))}: no value from {rows.ref(r0 + 1)} to "
                           f"{rows.ref(r1 - 1)} ({tv[i + 1] - tv[i]:.3g} s without a sample; limit {max_gap_s:g} s, max_gap_s)")
