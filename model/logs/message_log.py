"""Autopilot logs (DataFlash, MAVLink telemetry, ULog) -> a :class:`FlightLog`: what their readers share.

An autopilot log is a stream of timed messages, each type at its own rate. Its reader decides, per
field, which message field feeds it (:func:`pick_sources`: the one ``columns`` names, else the first
of its table of :class:`Source` s the log has), decodes only those messages, and hands one
:class:`Series` per field (time stamps and values, in the message's own unit) to :func:`build_log`,
which does the rest the same way for every format:

1. each series' time must increase (an autopilot restart sets it back: refused); repeats dropped;
2. an optional field picked automatically that does not cover the required fields' time span, or
   has a hole longer than ``max_gap_s``, is left out with a note (a CSV column the user chose is
   refused instead; here the reader chose);
3. the series go onto the union of their time stamps, NaN where a message has no sample, in SI:
   the rows of a CSV whose slower sensors leave cells empty;
4. the checks every reader shares (:mod:`model.logs.rows`), each pointing at the offending message
   by its log time and raw time stamp;
5. :func:`model.logs.resample.build_flight_log`, then the flight modes put on the log's time axis
   and the mapping report: ``mapping`` (column -> ``MESSAGE.Field``), ``units`` (the message's unit),
   ``mapping_origin`` (``message`` or ``explicit``), and notes for every conversion and choice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from model.logs.flight_log import FlightLog, LogError, ModeChange
from model.logs.resample import build_flight_log
from model.logs.rows import Rows, check_column_gaps, check_time_gaps, check_values, drop_outside_common_span
from model.logs.schema import FIELDS, OPTIONAL_FIELDS, UNITS, Column

__all__ = ["Source", "Series", "Progress", "pick_sources", "build_log", "pwm_throttle", "REQUIRED_GROUPS", "PWM_DEFAULT_US"]

#: Progress of a long read: ``progress(done_bytes, total_bytes)``; called now and then, never required.
Progress = Callable[[int, int], None]

#: What a log must give: each entry is a group of fields all of which must be found; the speed may
#: come from the ground speed or from north and east velocities.
REQUIRED_GROUPS: tuple[tuple[tuple[str, ...], ...], ...] = (
    (("pitch",),), (("speed",), ("vn", "ve")), (("altitude",),), (("throttle",),),
)
_PAIRS = {"wind_n": "wind_e", "wind_e": "wind_n"}  # optional fields that only make sense together
PWM_DEFAULT_US = (1100.0, 1900.0)  # ArduPilot's default SERVOn_MIN/MAX and RCn_MIN/MAX [us]


@dataclass(frozen=True)
class Source:
    """One message field that can feed a field of the schema.

    Attributes
    ----------
    key : str
        Field key of :data:`model.logs.schema.FIELDS` (``pitch``, ``speed``, ``wind_n``, ...).
    message : str
        Message (or topic) name: ``ATT``, ``VFR_HUD``, ``vehicle_attitude``.
    field : str
        Field of that message: ``Pitch``, ``groundspeed``, ``q``.
    unit : str
        Unit the reader hands the values over in, a unit of the field's kind in
        :data:`model.logs.schema.UNITS`.
    how : str
        A conversion the reader does on the way (``-z (NED: z is down)``), for the report; '' if none.
    """

    key: str
    message: str
    field: str
    unit: str
    how: str = ""

    @property
    def name(self) -> str:
        """``MESSAGE.Field``, as the mapping report and ``--columns`` write it."""
        return f"{self.message}.{self.field}"


@dataclass
class Series:
    """The samples of one field as the log has them.

    Attributes
    ----------
    source : Source
        Where they come from.
    t_s : ndarray, shape (n,)
        Time stamps of the messages [s], on the log's own clock.
    values : ndarray, shape (n,)
        Values in ``source.unit``; NaN where a message says "unknown".
    """

    source: Source
    t_s: np.ndarray
    values: np.ndarray


def pick_sources(label: str, available: Mapping[str, Iterable[str]], table: Mapping[str, Sequence[Source]],
                 columns: Mapping[str, str], units: Mapping[str, str], kind: str) -> tuple[dict[str, Source], set[str]]:
    """Which message field feeds each field, and which of those the user named.

    Parameters
    ----------
    label : str
        The log's name, for messages.
    available : dict
        Message name -> its field names, for the messages the log holds at least one of.
    table : dict
        Field key -> the sources to try, best first.
    columns : dict
        Field key -> ``MESSAGE.Field`` the user named (``--columns``); it need not be in ``table``.
    units : dict
        Field key -> unit overriding the source's (``--units``).
    kind : str
        The format's name (``DataFlash``), for messages.

    Returns
    -------
    sources : dict
        Field key -> :class:`Source`, for every field found.
    explicit : set
        The keys the user named.

    Raises
    ------
    LogError
        For a named field the log does not have, a ``units`` entry for a field that has no source,
        the time (it comes from each message's own stamp) and a required field none of whose sources
        is in the log (naming the messages tried and those found).
    """
    have = {m: set(f) for m, f in available.items()}
    if "time" in columns:
        raise LogError(f"{label}: --columns time=...: a {kind} log's time is each message's own time stamp; leave it out")
    sources: dict[str, Source] = {}
    for key, spec in columns.items():
        message, _, fld = spec.partition(".")
        if not fld:
            raise LogError(f"{label}: --columns {key}={spec}: name a message field as MESSAGE.Field (e.g. {_example(table, key)})")
        if message not in have:
            raise LogError(f"{label}: --columns {key}={spec}: the log has no {message} message; it has {_listing(have)}")
        if fld not in have[message]:
            raise LogError(f"{label}: --columns {key}={spec}: {message} has no field {fld!r}; its fields: {', '.join(sorted(have[message]))}")
        known = next((s for s in table.get(key, ()) if s.message == message and s.field == fld), None)
        sources[key] = known or Source(key, message, fld, next(iter(UNITS[FIELDS[key].kind])))
    for key, candidates in table.items():
        if key in sources:
            continue
        hit = next((s for s in candidates if s.message in have and s.field in have[s.message]), None)
        if hit is not None:
            sources[key] = hit
    if "speed" in sources and not ({"vn", "ve"} & set(columns)):
        sources.pop("vn", None), sources.pop("ve", None)  # the ground speed itself wins over velocities
    for key, unit in units.items():
        if key == "time":
            raise LogError(f"{label}: --units time=...: a {kind} log's time stamps have a known unit; leave it out")
        if key not in sources:
            raise LogError(f"{label}: --units {key}=...: no source for {key!r} in this log (pass --columns {key}=MESSAGE.Field)")
        sources[key] = Source(key, sources[key].message, sources[key].field, unit, sources[key].how)
    missing = []
    for group in REQUIRED_GROUPS:
        if not any(all(k in sources for k in option) for option in group):
            tried = [s.name for option in group for k in option for s in table.get(k, ())]
            missing.append(f"{'/'.join('+'.join(o) for o in group)} (from {', '.join(tried) or 'nothing known'})")
    if missing:
        raise LogError(f"{label}: missing {'; '.join(missing)}: none of those messages is in the log; it has "
                       f"{_listing(have)}; name a field with --columns KEY=MESSAGE.Field")
    return sources, set(columns)


def pwm_throttle(label: str, s: Source, pwm_us: np.ndarray, lo_name: str, hi_name: str,
                 params: Mapping[str, float]) -> tuple[Source, np.ndarray]:
    """Throttle [0..1] from a PWM channel [us], scaled between its limits (the parameters ``lo_name`` and
    ``hi_name`` where the log has them, ArduPilot's defaults otherwise) and clipped.

    Returns the source (unit ``fraction``, the scaling in ``how``) and the throttle, shape (n,).
    """
    lo = float(params.get(lo_name, PWM_DEFAULT_US[0]))
    hi = float(params.get(hi_name, PWM_DEFAULT_US[1]))
    said = "logged" if lo_name in params and hi_name in params else "ArduPilot's defaults"
    if not hi > lo:
        raise LogError(f"{label}: {s.name}: {lo_name} {lo:g} is not below {hi_name} {hi:g}; cannot scale the PWM to a throttle")
    frac = np.clip((np.asarray(pwm_us, dtype=float) - lo) / (hi - lo), 0.0, 1.0)
    how = f"PWM [us] scaled to 0..1 between {lo_name} {lo:g} and {hi_name} {hi:g} ({said}), clipped"
    return Source(s.key, s.message, s.field, "fraction", how), frac


def _example(table: Mapping[str, Sequence[Source]], key: str) -> str:
    s = table.get(key)
    return s[0].name if s else "ATT.Pitch"


def _listing(have: Mapping[str, set], limit: int = 30) -> str:
    names = sorted(have)
    shown = ", ".join(names[:limit]) + (f", ... ({len(names)} in all)" if len(names) > limit else "")
    return shown or "no messages at all"


def build_log(label: str, series: Mapping[str, Series], explicit: set[str], *, modes: Sequence[tuple[float, str]] = (),
              time_source: str, stamp: Callable[[float], str], messages_read: int, rate_hz: float | None,
              max_gap_s: float, notes: Sequence[str] = ()) -> FlightLog:
    """The checked :class:`FlightLog` of one autopilot log (steps 1-5 of the module docstring).

    Parameters
    ----------
    label : str
        The log's name.
    series : dict
        Field key -> :class:`Series`; the required fields (:data:`REQUIRED_GROUPS`) present.
    explicit : set
        Field keys the user named (refused rather than left out when incomplete).
    modes : sequence of (float, str)
        Flight-mode changes: time [s, the log's clock] and mode name, in time order.
    time_source : str
        Where the time comes from (``TimeUS``), for the mapping report.
    stamp : callable
        ``stamp(t_s) -> str``: a time on the log's clock [s] as the log writes it (``TimeUS 95412000``),
        for messages.
    messages_read : int
        Messages decoded (kept as :attr:`FlightLog.rows_read`).
    rate_hz : float or None
        Rate of the time base [Hz]; None: the median rate of the fastest required message.
    max_gap_s : float
        Longest stretch without a sample [s].
    notes : sequence of str
        Notes of the reader (instances chosen, bytes skipped), kept first.

    Raises
    ------
    LogError
        As the shared checks do, naming the message field and the time.
    """
    notes = list(notes)
    columns = {k: Column(s.source.name, s.source.unit, "explicit" if k in explicit else "message") for k, s in series.items()}
    dropped: dict[str, int] = {}
    series = {k: _increasing(label, s, stamp, dropped) for k, s in series.items()}
    series = _without_partial_optionals(series, explicit, max_gap_s, notes)
    columns = {k: c for k, c in columns.items() if k in series}
    t_all = np.unique(np.concatenate([s.t_s for s in series.values()]))
    values = {"time": t_all.copy()}
    for k, s in series.items():
        v = np.full(t_all.size, np.nan)
        v[np.searchsorted(t_all, s.t_s)] = s.values * UNITS[FIELDS[k].kind][s.source.unit]
        values[k] = v
    columns = {"time": Column(time_source, "s", "message"), **columns}
    t_first = float(t_all[0])

    def locate(row: int, origin: np.ndarray) -> str:
        return f"at {origin[row] - t_first:.3f} s ({stamp(float(origin[row]))})"

    rows = Rows(label, values, t_all.copy(), columns, locate, dropped)
    check_time_gaps(rows, max_gap_s)
    check_values(rows)
    drop_outside_common_span(rows)
    check_column_gaps(rows, max_gap_s)
    if rate_hz is None:  # the fastest required message's rate: the union of all stamps is denser than any one sensor
        rate_hz = max(float(f"{1.0 / float(np.median(np.diff(series[k].t_s))):.3g}") for k in series
                      if k not in OPTIONAL_FIELDS and series[k].t_s.size > 1)
    log = build_flight_log(label, rows.values, columns, messages_read, rows.dropped, rate_hz)
    # a slower message leaves the rows of the others without its value, as a slower sensor leaves cells
    # empty: one note for all of them
    slow = [n.split(": ")[0] for n in log.notes if n.endswith("empty cells (slower sensor or dropouts) interpolated")]
    log.notes = [n for n in log.notes if not n.endswith("empty cells (slower sensor or dropouts) interpolated")]
    if slow:
        log.notes.insert(0, f"interpolated between their own messages onto the union of all time stamps: {', '.join(dict.fromkeys(slow))}")
    t0 = float(rows.values["time"][0])
    log.modes = _mode_changes(modes, t0)
    for k, s in series.items():
        if s.source.how:
            log.notes.append(f"{FIELDS[k].canonical} <- {s.source.name}: {s.source.how}")
    log.notes[:0] = notes
    return log


def _increasing(label: str, s: Series, stamp: Callable[[float], str], dropped: dict[str, int]) -> Series:
    """``s`` with repeated time stamps dropped (counted); time that goes back is refused."""
    t = np.asarray(s.t_s, dtype=float)
    v = np.asarray(s.values, dtype=float)
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        i = int(back[0]) + 1
        raise LogError(f"{label}: {s.source.name}: time goes back from {stamp(t[i - 1])} to {stamp(t[i])} at its "
                       f"message {i + 1} (the autopilot restarted?); cut the log at the restart")
    repeat = np.concatenate([[False], np.diff(t) == 0])
    if repeat.any():
        reason = "messages repeating the previous one's time stamp"
        dropped[reason] = dropped.get(reason, 0) + int(repeat.sum())
        t, v = t[~repeat], v[~repeat]
    return Series(s.source, t, v)


def _without_partial_optionals(series: dict[str, Series], explicit: set[str], max_gap_s: float,
                               notes: list[str]) -> dict[str, Series]:
    """Optional fields the reader picked that miss part of the required fields' span, or have a
    hole longer than ``max_gap_s`` [s], are left out, each with a note."""
    required = [k for k in series if k not in OPTIONAL_FIELDS]
    t0 = max(float(series[k].t_s[0]) for k in required if series[k].t_s.size)
    t1 = min(float(series[k].t_s[-1]) for k in required if series[k].t_s.size)
    out = dict(series)
    for k in [k for k in series if k in OPTIONAL_FIELDS and k not in explicit]:
        s = series[k]
        t = s.t_s[~np.isnan(s.values)]
        why = ""
        if t.size < 2:
            why = "fewer than two valid samples"
        elif t[0] > t0 + max_gap_s or t[-1] < t1 - max_gap_s:
            why = f"covers {t[0] - t0:+.1f} to {t[-1] - t0:+.1f} s of the {t1 - t0:.1f} s the required fields span"
        else:
            inside = t[(t >= t0 - max_gap_s) & (t <= t1 + max_gap_s)]
            gaps = np.diff(inside)
            if gaps.size and gaps.max() > max_gap_s:
                why = f"a {gaps.max():.2g} s stretch without a sample (limit {max_gap_s:g} s, max_gap_s)"
        if why and k in out:
            out.pop(k)
            notes.append(f"{FIELDS[k].canonical} <- {s.source.name} left out ({why})")
            pair = _PAIRS.get(k)
            if pair in out and pair not in explicit:
                notes.append(f"{FIELDS[pair].canonical} <- {out.pop(pair).source.name} left out with it")
    return out


def _mode_changes(modes: Sequence[tuple[float, str]], t0: float) -> tuple[ModeChange, ...]:
    """The flight modes on the log's time axis (``t0`` [s, log clock] is its 0): repeats merged, the
    mode in force at ``t0`` first."""
    out: list[ModeChange] = []
    for t, mode in modes:
        if out and out[-1].mode == mode:
            continue
        if out and t <= t0:
            out[-1] = ModeChange(t - t0, mode)  # a later mode that was already in force at the start
            continue
        out.append(ModeChange(t - t0, mode))
    return tuple(out)
