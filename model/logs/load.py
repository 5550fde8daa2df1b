"""``load_log``: one flight log file (or upload) -> a checked :class:`FlightLog`, whatever its format.

Loading validates once and either returns a complete :class:`FlightLog` or raises :class:`LogError`
naming the file, the column and the row. The arguments are checked here; the reader the file's
suffix selects in :data:`READERS` does the rest. A new format is a module with a reader function
(the CSV reader, :mod:`model.logs.csv_reader`, shows the steps; :mod:`model.logs.schema` matches
names to fields, :func:`model.logs.resample.build_flight_log` builds the result) and one line in
:data:`READERS`.
"""

from __future__ import annotations

import importlib
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Mapping

import numpy as np

from model.logs.schema import parse_mapping, parse_units

if TYPE_CHECKING:
    from model.logs.flight_log import FlightLog

__all__ = ["load_log", "READERS", "DEFAULT_MAX_BYTES"]

DEFAULT_MAX_BYTES = 200 * 1024 * 1024  # a 25 Hz log of 10 columns is ~1 MB per 20 min of flight

#: File suffix (lower case) -> its reader, ``"module:function"``. A reader takes the arguments of
#: :func:`load_log` as keywords (checked; ``columns`` and ``units`` parsed to dicts) and returns a
#: FlightLog or raises LogError. It is imported when a file of its kind is loaded, so a format's
#: dependencies load only for that format.
READERS: dict[str, str] = {
    ".csv": "model.logs.csv_reader:read_csv",
}
# any other suffix, and an upload without a name, is read as CSV: exports call CSV files .txt, .log, ...
_DEFAULT_SUFFIX = ".csv"


def load_log(
    source: str | os.PathLike | bytes,
    columns: Mapping[str, str] | str | None = None,
    units: Mapping[str, str] | str | None = None,
    name: str | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    max_gap_s: float = 1.0,
    rate_hz: float | None = None,
) -> FlightLog:
    """Read, validate and preprocess one flight log (CSV; the format follows the suffix, see :data:`READERS`).

    Parameters
    ----------
    source : path or bytes
        A log file, or its content (the dashboard's uploads; ``name`` then gives the suffix).
    columns : dict or str, optional
        Field key (or canonical column) -> source column, overriding the alias table; a string is
        parsed by :func:`model.logs.schema.parse_mapping`.
    units : dict or str, optional
        Field key -> unit (see :data:`model.logs.schema.UNITS`), overriding the units the aliases
        and header imply.
    name : str, optional
        Display name (default: the file name, or ``<upload>``).
    max_bytes : int
        Larger inputs are refused (cut the log first) [bytes].
    max_gap_s : float
        Longest acceptable stretch without a time stamp, or without a value in a used column [s].
    rate_hz : float, optional
        Rate of the uniform time base [Hz]; default: the file's median row rate.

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
    if not (isinstance(max_bytes, (int, np.integer)) and max_bytes > 0):
        raise ValueError(f"max_bytes: must be a positive integer, got {max_bytes!r}")
    if not (isinstance(max_gap_s, (int, float)) and math.isfinite(max_gap_s) and max_gap_s > 0):
        raise ValueError(f"max_gap_s: must be a positive number, got {max_gap_s!r}")
    if rate_hz is not None and not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate_hz: must be a positive number, got {rate_hz!r}")
    columns = parse_mapping(columns)
    units = parse_units(units)
    read = _reader_for(source, name)
    return read(source, columns=columns, units=units, name=name, max_bytes=max_bytes, max_gap_s=max_gap_s, rate_hz=rate_hz)


def _reader_for(source: str | os.PathLike | bytes, name: str | None) -> Callable[..., FlightLog]:
    """The reader :data:`READERS` names for the suffix of ``source`` (of ``name`` for an upload)."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        suffix = Path(name).suffix if name else ""
    else:
        suffix = Path(source).suffix
    module, function = READERS.get(suffix.lower(), READERS[_DEFAULT_SUFFIX]).split(":")
    return getattr(importlib.import_module(module), function)
