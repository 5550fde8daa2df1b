"""Reading an ArduPilot DataFlash log (``.bin`` binary or ``.log`` text) with pymavlink's DFReader.

pymavlink indexes the file (where each message type's messages are: a compiled pass over the
memory-mapped file) and decodes only the types asked for, so a log of hundreds of MB costs the
index and the few message types a flight model needs, not every IMU sample. The fields
(:data:`SOURCES`, first one the log has wins; ``--columns KEY=MESSAGE.Field`` picks another):

======================  =============================================================  =========
field                   messages, in order of preference                               unit
======================  =============================================================  =========
pitch                   ``ATT.Pitch``                                                  deg
ground speed            ``GPS.Spd``, else north/east from ``XKF1.VN/VE``, ``NKF1.VN/VE``  m/s
altitude                ``BARO.Alt``, ``POS.RelHomeAlt``, ``POS.Alt``, ``CTUN.BAlt``     m
throttle                ``CTUN.ThO``; else the throttle channel of ``RCOU``, ``RCIN``     %, PWM
airspeed                ``ARSP.Airspeed``                                              m/s
battery                 ``BAT.Volt``, ``BAT.Curr``                                     V, A
EKF wind                ``XKF2.VWN/VWE`` (EKF3), ``NKF2.VWN/VWE`` (EKF2)                 m/s
======================  =============================================================  =========

Time is each message's ``TimeUS`` [us since boot]. Sensors and EKF cores with several instances
are read at instance 0 (the field ``I``, ``Instance`` or ``Inst`` depending on the firmware, ``C``
for EKF cores). Without ``CTUN.ThO`` the throttle is the PWM of the ``RCMAP_THROTTLE`` channel
(default 3) scaled between its ``SERVOn_MIN``/``MAX`` (``RCn_MIN``/``MAX`` for ``RCIN``), logged
``PARM`` values or 1100/1900 us. ``MODE`` messages give the flight modes.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from model.logs.detect import is_dataflash_binary, is_dataflash_text
from model.logs.flight_log import FlightLog, LogError
from model.logs.message_log import Progress, Series, Source, build_log, pick_sources, pwm_throttle
from model.logs.source import source_path

__all__ = ["read_dataflash", "SOURCES"]

_S = Source
#: Field key -> the message fields that can feed it, best first.
SOURCES: dict[str, tuple[Source, ...]] = {
    "pitch": (_S("pitch", "ATT", "Pitch", "deg"),),
    "speed": (_S("speed", "GPS", "Spd", "m/s"),),
    "vn": (_S("vn", "XKF1", "VN", "m/s"), _S("vn", "NKF1", "VN", "m/s")),
    "ve": (_S("ve", "XKF1", "VE", "m/s"), _S("ve", "NKF1", "VE", "m/s")),
    "altitude": (_S("altitude", "BARO", "Alt", "m"), _S("altitude", "POS", "RelHomeAlt", "m"),
                 _S("altitude", "POS", "Alt", "m"), _S("altitude", "CTUN", "BAlt", "m")),
    "throttle": (_S("throttle", "CTUN", "ThO", "percent"),),  # the PWM fallback is added per log
    "airspeed": (_S("airspeed", "ARSP", "Airspeed", "m/s"),),
    "voltage": (_S("voltage", "BAT", "Volt", "V"),),
    "current": (_S("current", "BAT", "Curr", "A"),),
    "wind_n": (_S("wind_n", "XKF2", "VWN", "m/s"), _S("wind_n", "NKF2", "VWN", "m/s")),
    "wind_e": (_S("wind_e", "XKF2", "VWE", "m/s"), _S("wind_e", "NKF2", "VWE", "m/s")),
}
_INSTANCE_FIELDS = ("I", "Instance", "Inst", "C")  # sensor instance, battery (two spellings), EKF core


def read_dataflash(source: str | os.PathLike | bytes, *, columns: dict[str, str], units: dict[str, str], name: str | None,
                   max_bytes: int, max_gap_s: float, rate_hz: float | None, progress: Progress | None = None) -> FlightLog:
    """Read one DataFlash log (the arguments of :func:`model.logs.load.load_log`, checked).

    ``columns`` names message fields (``throttle=RCOU.C3``); ``units`` overrides their units.

    Raises
    ------
    LogError
        For a file that is not a DataFlash log (naming the bytes found), one without the messages a
        flight model needs (naming them, and those the log has), and anything the shared checks refuse.
    """
    with source_path(source, name, max_bytes, "DataFlash") as (label, path, size):
        if size == 0:
            raise LogError(f"{label}: empty file (no DataFlash messages)")
        with open(path, "rb") as f:
            head = f.read(4096)
        text = is_dataflash_text(head)
        if not text and not is_dataflash_binary(head):
            raise LogError(f"{label}: not a DataFlash log: it starts with bytes {head[:3].hex(' ')}, not a3 95 80 "
                           "(a binary log's first FMT message) nor a text line 'FMT, ...'")
        with _Quiet() as chatter, _fd2_silenced():
            reader = _open(path, text, progress, size)
        try:
            return _read(label, reader, text, columns, units, max_gap_s, rate_hz, progress, size, chatter)
        finally:
            reader.filehandle.close()
            reader.data_map.close()


def _open(path: Path, text: bool, progress: Progress | None, size: int):
    from pymavlink import DFReader

    def indexed(pct: int) -> None:  # the index is the first half of the read
        if progress is not None:
            progress(size * pct // 200, size)

    cls = DFReader.DFReader_text if text else DFReader.DFReader_binary
    try:
        return cls(str(path), zero_time_base=True, progress_callback=indexed)
    except (ValueError, OSError, UnicodeDecodeError, IndexError, KeyError) as exc:
        raise LogError(f"{path.name}: not a readable DataFlash log ({type(exc).__name__}: {exc})") from None


@dataclass
class _Wanted:
    """The fields decoded from one message type, and the instance field that selects instance 0."""

    fields: list[str]
    instance: str | None
    rows: list[list[float]]


def _read(label: str, reader, text: bool, columns: dict[str, str], units: dict[str, str], max_gap_s: float,
          rate_hz: float | None, progress: Progress | None, size: int, chatter: "_Quiet") -> FlightLog:
    available = _available(reader, text)
    if not available:
        n_fmt = len([f for f in reader.formats.values() if f.name != "FMT"])
        raise LogError(f"{label}: no data messages, only the formats (FMT) of {n_fmt} message types: the log is cut off "
                       f"after {size} bytes, or was never written to")
    params: dict[str, float] = {}
    table = dict(SOURCES)
    pwm_named = columns.get("throttle", "").split(".")[0] in ("RCOU", "RCIN")
    if ("ThO" not in available.get("CTUN", ()) or pwm_named) and "PARM" in available:
        with chatter:
            params = _params(reader)  # the throttle channel and its PWM limits
    table["throttle"] = SOURCES["throttle"] + _pwm_sources(available, params)
    sources, explicit = pick_sources(label, available, table, columns, units, "DataFlash")
    wanted: dict[str, _Wanted] = {}
    for s in sources.values():
        w = wanted.setdefault(s.message, _Wanted(["TimeUS"] if "TimeUS" in available[s.message] else ["TimeMS"],
                                                 next((f for f in _INSTANCE_FIELDS if f in available[s.message]), None), []))
        if s.field not in w.fields:
            w.fields.append(s.field)
    for name, w in wanted.items():
        if w.fields[0] not in available[name]:
            raise LogError(f"{label}: {name} messages have no TimeUS (nor TimeMS); cannot place them in time")
    types = list(wanted) + [t for t in ("MODE", "MSG", "VER") if t in available]  # MSG, VER: the vehicle type, for mode names
    modes: list[tuple[float, str]] = []
    n = 0
    with chatter:
        while True:
            m = reader.recv_match(type=types, strict=True)
            if m is None:
                break
            n += 1
            kind = m.get_type()
            if kind == "MODE":
                t_us = getattr(m, "TimeUS", None)
                if t_us is not None:
                    modes.append((t_us * 1e-6, reader.flightmode))
            if kind in wanted:
                w = wanted[kind]
                if w.instance is not None and int(getattr(m, w.instance)) != 0:
                    continue
                w.rows.append([float(getattr(m, f)) for f in w.fields])
            if progress is not None and n % 4096 == 0:
                progress(size // 2 + int(reader.offset) * (size - size // 2) // max(int(reader.data_len), 1), size)
    notes = [f"DataFlash {'text' if text else 'binary'} log: {n} messages decoded ({', '.join(types)}) "
             f"of {_message_count(reader)} in the file"]
    series: dict[str, Series] = {}
    for key, s in sources.items():
        w = wanted[s.message]
        if not w.rows:
            raise LogError(f"{label}: {s.message} messages: none at instance 0 of {w.instance} (the log has other instances only)")
        a = np.asarray(w.rows, dtype=float)
        t = a[:, 0] * (1e-6 if w.fields[0] == "TimeUS" else 1e-3)
        v = a[:, w.fields.index(s.field)]
        if s.message in ("RCOU", "RCIN") and key == "throttle":
            prefix = f"SERVO{s.field[1:]}_" if s.message == "RCOU" else f"RC{s.field[1:]}_"
            s, v = pwm_throttle(label, s, v, prefix + "MIN", prefix + "MAX", params)
        series[key] = Series(s, t, v)
    for name, w in wanted.items():
        if w.instance is not None:
            notes.append(f"{name}: instance 0 (field {w.instance})")
    if sources["throttle"].message != "CTUN" and "throttle" not in explicit:
        notes.append(f"throttle from {sources['throttle'].name}: the log has no CTUN.ThO")
    if not text:
        notes += _coverage_notes(reader)
    notes += chatter.notes()
    clock = "TimeUS" if all(w.fields[0] == "TimeUS" for w in wanted.values()) else "TimeMS"
    scale = 1e6 if clock == "TimeUS" else 1e3
    return build_log(label, series, explicit, modes=modes, time_source=clock, stamp=lambda t: f"{clock} {t * scale:.0f}",
                     messages_read=n, rate_hz=rate_hz, max_gap_s=max_gap_s, notes=notes)


def _available(reader, text: bool) -> dict[str, list[str]]:
    """Message name -> its columns, for the types the log has at least one message of."""
    out: dict[str, list[str]] = {}
    for key, fmt in reader.formats.items():
        name = fmt.name
        count = reader.counts.get(name, 0) if text else (reader.counts[fmt.type] if isinstance(fmt.type, int) and fmt.type < 256 else 0)
        if count and name != "FMT":
            out[name] = list(fmt.columns)
    return out


def _coverage_notes(reader) -> list[str]:
    """Notes when a binary log's messages do not fill the file: bytes skipped (corrupt), or a cut-off end."""
    used = [t for t in range(256) if reader.counts[t] > 0 and t in reader.formats]
    end = max((reader.offsets[t][-1] + reader.formats[t].len for t in used), default=0)
    covered = sum(reader.counts[t] * reader.formats[t].len for t in used)
    notes = []
    if end > reader.data_len:
        notes.append(f"the file ends {end - reader.data_len} bytes short of its last message: it was cut off (truncated); "
                     "what it holds up to there is read")
        covered -= end - reader.data_len
    skipped = reader.data_len - covered
    if skipped > 0:
        notes.append(f"{skipped} bytes are not part of any message (corrupt data or padding) and were skipped")
    return notes


def _message_count(reader) -> int:
    counts = reader.counts.values() if isinstance(reader.counts, dict) else reader.counts
    return int(sum(c for c in counts if c > 0))


def _params(reader) -> dict[str, float]:
    """The logged parameters (``PARM`` messages; a later value of a name wins), the reader rewound after."""
    out: dict[str, float] = {}
    while True:
        m = reader.recv_match(type=["PARM"], strict=True)
        if m is None:
            break
        out[str(m.Name)] = float(m.Value)
    reader.rewind()
    return out


def _pwm_sources(available: dict[str, list[str]], params: dict[str, float]) -> tuple[Source, ...]:
    """The throttle channel (``RCMAP_THROTTLE``, default 3) of RCOU, then of RCIN."""
    ch = int(params.get("RCMAP_THROTTLE", 3))
    return tuple(Source("throttle", m, f"C{ch}", "fraction") for m in ("RCOU", "RCIN") if f"C{ch}" in available.get(m, ()))


@contextlib.contextmanager
def _fd2_silenced():
    """The process's stderr (file descriptor 2) sent to the null device: pymavlink's compiled indexer
    writes a line there for every bad byte, past Python's sys.stderr. What it would say is counted
    from the index instead (:func:`_coverage_notes`). Other threads' stderr is silenced meanwhile."""
    sys.stderr.flush()
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


class _Quiet:
    """Captures what pymavlink prints (bad headers, skipped bytes) while reading, for the notes."""

    def __init__(self) -> None:
        self._buf = io.StringIO()
        self._stack: contextlib.ExitStack | None = None

    def __enter__(self) -> "_Quiet":
        self._stack = contextlib.ExitStack()
        self._stack.enter_context(contextlib.redirect_stdout(self._buf))
        self._stack.enter_context(contextlib.redirect_stderr(self._buf))
        return self

    def __exit__(self, *exc) -> None:
        if self._stack is not None:
            self._stack.close()

    def notes(self) -> list[str]:
        """What pymavlink said, summarised: the first line and how many more."""
        lines = [ln.strip() for ln in self._buf.getvalue().splitlines() if ln.strip()]
        if not lines:
            return []
        return [f"pymavlink reported {len(lines)} problem(s) reading the file (corrupt or cut-off data), "
                f"the first: {lines[0][:160]}"]
