"""Reading an ArduPilot DataFlash log (``.bin`` binary or ``.log`` text) with pymavlink's DFReader.

A binary log is first walked by :func:`model.logs.dataflash_filter.filter_dataflash`, in pieces of
a few MB, which copies its FMT messages and the messages of the types named below to a temporary
log; DFReader then indexes and parses that one (formats, multipliers, flight-mode names), and the
few high-rate types are unpacked in bulk with numpy from the records DFReader located, by the
formats it parsed. So a log of hundreds of MB costs its read and the messages a flight model needs,
not an index entry per IMU sample (see ``benchmarks/bench_autopilot_logs.py``). A text log is read
message by message with DFReader's ``recv_match``. The fields (:data:`SOURCES`, first one the log
has wins; ``--columns KEY=MESSAGE.Field`` picks another):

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
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from model.logs.dataflash_filter import FilterResult, filter_dataflash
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


_KEEP = ("MODE", "PARM", "MSG", "VER")  # flight modes, parameters, and the vehicle type their names depend on
# struct codes of pymavlink's FORMAT_TO_STRUCT -> numpy types, to unpack records in bulk
_NUMPY = {"b": "i1", "B": "u1", "h": "<i2", "H": "<u2", "i": "<i4", "I": "<u4", "q": "<i8", "Q": "<u8", "f": "<f4",
          "d": "<f8", "e": "<f2", "4s": "S4", "16s": "S16", "64s": "S64"}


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
        if text:
            with _Quiet() as chatter:
                reader = _open(path, text, progress, size)
            with _closing(reader):
                return _read(label, reader, None, columns, units, max_gap_s, rate_hz, progress, size, chatter)
        # first the preferred message of every field; the fallbacks only if a preferred one is absent
        first = {group[0].message for group in SOURCES.values()} | set(_KEEP) | {c.split(".")[0] for c in columns.values()}
        fd, tmp = tempfile.mkstemp(prefix="robird-dataflash-", suffix=".bin")
        try:
            with open(path, "rb") as src, os.fdopen(fd, "wb") as dst:
                found = filter_dataflash(src, dst, sorted(first), size, _scaled(progress, size, 0.0, 0.45))
            have = {found.names[t]: set(found.columns[found.names[t]]) for t in found.names if found.counts[t]}
            fallbacks = {s.message for group in SOURCES.values() if group[0].field not in have.get(group[0].message, ())
                         for s in group[1:]}
            fallbacks |= {"RCOU", "RCIN"} if "ThO" not in have.get("CTUN", ()) else set()
            if fallbacks & set(have):
                with open(path, "rb") as src, open(tmp, "wb") as dst:
                    found = filter_dataflash(src, dst, sorted(first | fallbacks), size, _scaled(progress, size, 0.45, 0.9))
            with _Quiet() as chatter, _fd2_silenced():
                reader = _open(Path(tmp), False, None, size)
            with _closing(reader):
                return _read(label, reader, found, columns, units, max_gap_s, rate_hz, progress, size, chatter)
        finally:
            os.unlink(tmp)


def _scaled(progress: Progress | None, size: int, lo: float, hi: float) -> Progress | None:
    """``progress`` for a stage that covers the fraction ``lo``..``hi`` of the read."""
    if progress is None:
        return None
    return lambda done, total: progress(int(size * (lo + (hi - lo) * done / max(total, 1))), size)


@contextlib.contextmanager
def _closing(reader):
    try:
        yield reader
    finally:
        reader.filehandle.close()
        reader.data_map.close()


def _open(path: Path, text: bool, progress: Progress | None, size: int):
    from pymavlink import DFReader

    def indexed(pct: int) -> None:  # the index is the first half of a text log's read
        if progress is not None:
            progress(size * pct // 200, size)

    cls = DFReader.DFReader_text if text else DFReader.DFReader_binary
    try:
        return cls(str(path), zero_time_base=True, progress_callback=indexed)
    except (ValueError, OSError, UnicodeDecodeError, IndexError, KeyError) as exc:
        raise LogError(f"{path.name}: not a readable DataFlash log ({type(exc).__name__}: {exc})") from None


@dataclass
class _Wanted:
    """The fields decoded from one message type, the instance field that selects instance 0, the values."""

    fields: list[str]
    instance: str | None
    rows: list[list[float]]
    columns: dict[str, np.ndarray] | None = None  # field -> values, once decoded


def _read(label: str, reader, found: FilterResult | None, columns: dict[str, str], units: dict[str, str], max_gap_s: float,
          rate_hz: float | None, progress: Progress | None, size: int, chatter: "_Quiet") -> FlightLog:
    text = found is None
    available = _available(reader, found)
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
        if not text:
            w.columns = _unpack(label, reader, name, w.fields + ([w.instance] if w.instance else []))
    rare = [t for t in ("MODE", "MSG", "VER") if t in available]  # MSG, VER: the vehicle type, for mode names
    types = (list(wanted) if text else []) + rare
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
                w.rows.append([float(getattr(m, f)) for f in w.fields + ([w.instance] if w.instance else [])])
            if progress is not None and text and n % 4096 == 0:
                progress(size // 2 + int(reader.offset) * (size - size // 2) // max(int(reader.data_len), 1), size)
    n_total = int(found.counts.sum()) if found is not None else _message_count(reader)
    n_decoded = n + sum(len(w.columns[w.fields[0]]) for w in wanted.values() if w.columns is not None)
    notes = [f"DataFlash {'text' if text else 'binary'} log: {n_decoded} messages decoded "
             f"({', '.join(list(wanted) + [t for t in rare if t not in wanted])}) of {n_total} in the file"]
    series: dict[str, Series] = {}
    for key, s in sources.items():
        w = wanted[s.message]
        cols = w.columns if w.columns is not None else _rows_to_columns(w)
        keep = cols[w.instance] == 0 if w.instance else np.ones(cols[w.fields[0]].size, dtype=bool)
        if not keep.any():
            raise LogError(f"{label}: {s.message} messages: none at instance 0 of {w.instance} (the log has other instances only)")
        t = cols[w.fields[0]][keep] * (1e-6 if w.fields[0] == "TimeUS" else 1e-3)
        v = cols[s.field][keep]
        if s.message in ("RCOU", "RCIN") and key == "throttle":
            prefix = f"SERVO{s.field[1:]}_" if s.message == "RCOU" else f"RC{s.field[1:]}_"
            s, v = pwm_throttle(label, s, v, prefix + "MIN", prefix + "MAX", params)
        series[key] = Series(s, t, v)
    for name, w in wanted.items():
        if w.instance is not None:
            notes.append(f"{name}: instance 0 (field {w.instance})")
    if sources["throttle"].message != "CTUN" and "throttle" not in explicit:
        notes.append(f"throttle from {sources['throttle'].name}: the log has no CTUN.ThO")
    if found is not None:
        notes += _coverage_notes(found)
    notes += chatter.notes()
    if progress is not None:
        progress(size, size)
    clock = "TimeUS" if all(w.fields[0] == "TimeUS" for w in wanted.values()) else "TimeMS"
    scale = 1e6 if clock == "TimeUS" else 1e3
    return build_log(label, series, explicit, modes=modes, time_source=clock, stamp=lambda t: f"{clock} {t * scale:.0f}",
                     messages_read=n_decoded, rate_hz=rate_hz, max_gap_s=max_gap_s, notes=notes)


def _rows_to_columns(w: _Wanted) -> dict[str, np.ndarray]:
    names = w.fields + ([w.instance] if w.instance else [])
    a = np.asarray(w.rows, dtype=float).reshape(-1, len(names))
    return {f: a[:, i] for i, f in enumerate(names)}


def _unpack(label: str, reader, name: str, fields: list[str]) -> dict[str, np.ndarray]:
    """The ``fields`` of every complete ``name`` message DFReader indexed, scaled as DFReader scales them, shape (n,) each."""
    from pymavlink.DFReader import FORMAT_TO_STRUCT

    type_id = reader.name_to_id[name]
    fmt = reader.formats[type_id]
    offsets = np.asarray(reader.offsets[type_id], dtype=np.int64)
    offsets = offsets[offsets + fmt.len <= reader.data_len]
    names = [c if c and fmt.columns.index(c) == i else f"_{i}" for i, c in enumerate(fmt.columns)]
    dtype = np.dtype([(c, _NUMPY[FORMAT_TO_STRUCT[ch][0]]) for c, ch in zip(names, fmt.format)])
    if dtype.itemsize != fmt.len - 3:
        raise LogError(f"{label}: the FMT of {name} says {fmt.len} bytes, its format {fmt.format!r} makes {dtype.itemsize + 3}")
    data = np.frombuffer(reader.data_map, dtype=np.uint8)
    out = {f: np.empty(offsets.size) for f in fields}
    body = np.arange(fmt.len - 3)
    step = max(1, 2**20 // fmt.len)  # records per slice: the gather's index stays at a few MB
    for a in range(0, offsets.size, step):
        records = data[(offsets[a:a + step] + 3)[:, None] + body].reshape(-1).view(dtype)
        for f in fields:
            out[f][a:a + step] = records[f]
    del data, records  # no view of the mapped file may outlive it
    for f in fields:
        mult = fmt.msg_mults[fmt.colhash[f]]
        if mult is not None:  # as DFMessage does: dividing by 100 is exact where multiplying by 0.01 is not
            out[f] = out[f] / (1 / mult) if 0 < mult < 1 else out[f] * mult
    return out


def _available(reader, found: FilterResult | None) -> dict[str, list[str]]:
    """Message name -> its columns, for the types the log has at least one message of (in the whole
    file, not only in the filtered copy DFReader reads)."""
    out: dict[str, list[str]] = {}
    for fmt in reader.formats.values():
        if fmt.name == "FMT":
            continue
        if found is None:
            count = reader.counts.get(fmt.name, 0)
        else:
            count = int(found.counts[fmt.type]) if isinstance(fmt.type, int) and 0 <= fmt.type < 256 else 0
        if count:
            out[fmt.name] = list(fmt.columns)
    return out


def _coverage_notes(found: FilterResult) -> list[str]:
    """Notes when a binary log's messages do not fill the file: bytes skipped (corrupt), or a cut-off end."""
    notes = []
    if found.cut_off:
        notes.append(f"the file ends {found.cut_off} bytes short of its last message: it was cut off (truncated); "
                     "what it holds up to there is read")
    if found.bytes_skipped > 0:
        notes.append(f"{found.bytes_skipped} bytes are not part of any message (corrupt data or padding) and were skipped")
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
