"""``load_log``: one flight log file (or upload) -> a checked :class:`FlightLog`, whatever its format.

Loading validates once and either returns a complete :class:`FlightLog` or raises :class:`LogError`
naming the file, the column and the row. The arguments are checked here; the reader does the rest.
The reader is chosen by the file's content first (:func:`model.logs.detect.detect_format`: a
DataFlash log named ``.csv`` is read as DataFlash, a ``.bin`` holding CSV text as CSV, each with a
note saying so), and by the suffix in :data:`READERS` when the content does not say (an unknown
binary named ``.bin`` goes to the DataFlash reader, which says what it expected). A new format is a
module with a reader function (the CSV reader, :mod:`model.logs.csv_reader`, shows the steps;
:mod:`model.logs.schema` matches names to fields, :func:`model.logs.resample.build_flight_log` builds
the result; the autopilot-log readers share :mod:`model.logs.message_log`) and one line in
:data:`READERS`.
"""

from __future__ import annotations

import importlib
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

import numpy as np

from model.logs.detect import FORMATS, detect_format
from model.logs.schema import parse_mapping, parse_units
from model.logs.source import read_head

if TYPE_CHECKING:
    from model.logs.flight_log import FlightLog
    from model.logs.message_log import Progress

__all__ = ["load_log", "READERS", "DEFAULT_MAX_BYTES", "DEFAULT_MAX_STREAMED_BYTES"]

DEFAULT_MAX_BYTES = 200 * 1024 * 1024  # a 25 Hz log of 10 columns is ~1 MB per 20 min of flight
# Autopilot logs are streamed from disk (memory-mapped, only the needed messages decoded): their
# size costs time, not memory, so the default limit is higher; an hour of DataFlash logging with
# fast IMU messages is a few hundred MB.
DEFAULT_MAX_STREAMED_BYTES = 4 * 1024**3

#: File suffix (lower case) -> its reader, ``"module:function"``. A reader takes the arguments of
#: :func:`load_log` as keywords (checked; ``columns`` and ``units`` parsed to dicts) and returns a
#: FlightLog or raises LogError. It is imported when a file of its kind is loaded, so a format's
#: dependencies load only for that format.
READERS: dict[str, str] = {
    ".csv": "model.logs.csv_reader:read_csv",
    ".bin": "model.logs.dataflash_reader:read_dataflash",
    ".log": "model.logs.dataflash_reader:read_dataflash",  # DataFlash text; a .log of CSV text is CSV by content
    ".tlog": "model.logs.tlog_reader:read_tlog",
    ".ulg": "model.logs.ulog_reader:read_ulog",
}
# any other suffix, and an upload without a name, is read as CSV: exports call CSV files .txt, .log, ...
_DEFAULT_SUFFIX = ".csv"
# the suffix standing for each format detect_format names
_FORMAT_SUFFIX = {"dataflash": ".bin", "dataflash-text": ".log", "ulog": ".ulg", "tlog": ".tlog", "csv": ".csv"}
# readers that stream a file from disk, so DEFAULT_MAX_STREAMED_BYTES applies to them
_STREAMING = {READERS[s] for s in (".bin", ".tlog", ".ulg")}


def load_log(
    source: str | os.PathLike | bytes,
    columns: Mapping[str, str] | str | None = None,
    units: Mapping[str, str] | str | None = None,
    name: str | None = None,
    max_bytes: int | None = None,
    max_gap_s: float = 1.0,
    rate_hz: float | None = None,
    progress: Progress | None = None,
) -> FlightLog:
    """Read, validate and preprocess one flight log: CSV, DataFlash (``.bin``, ``.log``), MAVLink
    telemetry (``.tlog``) or PX4 ULog (``.ulg``), told apart by content (see the module docstring).

    Parameters
    ----------
    source : path or bytes
        A log file, or its content (the dashboard's uploads; ``name`` then gives the suffix).
    columns : dict or str, optional
        Field key (or canonical column) -> source column, overriding the alias table; a string is
        parsed by :func:`model.logs.schema.parse_mapping`. For an autopilot log the source is a
        message field, ``MESSAGE.Field`` (``throttle=RCOU.C3``).
    units : dict or str, optional
        Field key -> unit (see :data:`model.logs.schema.UNITS`), overriding the units the aliases
        and header imply.
    name : str, optional
        Display name (default: the file name, or ``<upload>``).
    max_bytes : int, optional
        Larger inputs are refused (cut the log first) [bytes]; default :data:`DEFAULT_MAX_BYTES`
        for CSV (read whole into memory), :data:`DEFAULT_MAX_STREAMED_BYTES` for autopilot logs
        (streamed from disk; an upload is already in memory, so give it a limit).
    max_gap_s : float
        Longest acceptable stretch without a time stamp, or without a value in a used column [s].
    rate_hz : float, optional
        Rate of the uniform time base [Hz], at most :data:`model.logs.resample.MAX_RATE_HZ`;
        default: the file's median row rate, capped there.
    progress : callable, optional
        ``progress(done_bytes, total_bytes)``, called now and then during a long read (the CLI
        draws a progress line with it); readers that read at once never call it.

    Returns
    -------
    FlightLog

    Raises
    ------
    LogError
        For anything that makes the log unusable, naming the file, column and row.
    ValueError
        For ``max_bytes``, ``max_gap_s`` or ``rate_hz`` out of range.
    """
    if max_bytes is not None and not (isinstance(max_bytes, (int, np.integer)) and max_bytes > 0):
        raise ValueError(f"max_bytes: must be a positive integer, got {max_bytes!r}")
    if progress is not None and not callable(progress):
        raise ValueError(f"progress: must be callable, got {progress!r}")
    if not (isinstance(max_gap_s, (int, float)) and math.isfinite(max_gap_s) and max_gap_s > 0):
        raise ValueError(f"max_gap_s: must be a positive number, got {max_gap_s!r}")
    if rate_hz is not None and not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate_hz: must be a positive number, got {rate_hz!r}")
    from model.logs.resample import MAX_RATE_HZ

    if rate_hz is not None and rate_hz > MAX_RATE_HZ:
        raise ValueError(f"rate_hz: at most {MAX_RATE_HZ:g} Hz (the highest rate of the time base), got {rate_hz!r}")
    columns = parse_mapping(columns)
    units = parse_units(units)
    spec, note = _reader_for(source, name)
    if max_bytes is None:
        max_bytes = DEFAULT_MAX_STREAMED_BYTES if spec in _STREAMING else DEFAULT_MAX_BYTES
    module, function = spec.split(":")
    read = getattr(importlib.import_module(module), function)
    log = read(source, columns=columns, units=units, name=name, max_bytes=max_bytes, max_gap_s=max_gap_s,
               rate_hz=rate_hz, progress=progress)
    if note and hasattr(log, "notes"):
        log.notes.insert(0, note)
    return log


def _reader_for(source: str | os.PathLike | bytes, name: str | None) -> tuple[str, str]:
    """The reader (``"module:function"``) for ``source``, and a note when content and suffix disagree.

    The content decides (:func:`model.logs.detect.detect_format`); where it does not, the suffix of
    ``source`` (of ``name`` for an upload) picks from :data:`READERS`, anything else being CSV.
    """
    if isinstance(source, (bytes, bytearray, memoryview)):
        suffix = Path(name).suffix if name else ""
    else:
        suffix = Path(source).suffix
    by_suffix = READERS.get(suffix.lower(), READERS[_DEFAULT_SUFFIX])
    fmt = detect_format(read_head(source))
    if fmt is None:
        return by_suffix, ""
    spec = READERS[_FORMAT_SUFFIX[fmt]]
    note = f"read as {FORMATS[fmt]} by its content (named {suffix or 'without a suffix'})" if spec != by_suffix and suffix else ""
    return spec, note
