"""Flight logs: reading them, fitting the model to them, and synthetic ones to test with.

Modules:

- ``load``: :func:`load_log`, the entry point; picks the reader for a file's format.
- ``detect``: which format a file is, from its first bytes.
- ``source``: a log's bytes or path (file or upload), the size limit, absent files.
- ``csv_reader``: reading and checking a CSV log, step by step.
- ``dataflash_reader``, ``tlog_reader``, ``ulog_reader``: ArduPilot DataFlash (``.bin``, ``.log``), MAVLink
  telemetry (``.tlog``) and PX4 ULog (``.ulg``) through pymavlink and pyulog.
- ``dataflash_filter``: the compiled walk that copies only the wanted message types out of a big ``.bin``.
- ``message_log``: what those three share: message fields -> columns, the mapping report, flight modes.
- ``rows``: the checks every reader runs on its rows (gaps, impossible values, common span).
- ``schema``: fields, units, column aliases, the schema text; :func:`parse_mapping`, :func:`parse_units`.
- ``resample``: checked samples -> a :class:`FlightLog` on a uniform time base (format independent).
- ``flight_log``: :class:`FlightLog`, its :class:`Segment` s and :class:`SegmentOptions`, :class:`LogError`.
- ``identify``: fitting the glide and climb coefficients to logs (seed section 3.1).
- ``synth``: synthetic logs from known coefficients (``sample_logs/``).
- ``synth_autopilot``: those flights written as DataFlash, tlog and ULog files, with the writers
  ``dataflash_writer``, ``tlog_writer`` (pymavlink's encoder) and ``ulog_writer``.
- ``calibration``: the calibrated preset fitted to the seed's Table 4.1.

The names below are importable from ``model.logs`` directly; each loads its module on first use,
so importing the package alone loads nothing heavy (no pandas, no scipy).
"""

from __future__ import annotations

from model._lazy import lazy_exports

#: Public name -> the module of this package that defines it.
_HOMES = {
    "load_log": ".load",
    "READERS": ".load",
    "DEFAULT_MAX_BYTES": ".load",
    "LogError": ".flight_log",
    "FlightLog": ".flight_log",
    "Segment": ".flight_log",
    "SegmentOptions": ".flight_log",
    "SkippedSegment": ".flight_log",
    "ModeChange": ".flight_log",
    "FIELDS": ".schema",
    "UNITS": ".schema",
    "ALIASES": ".schema",
    "CANONICAL_HEADER": ".schema",
    "SCHEMA_MARKDOWN": ".schema",
    "parse_mapping": ".schema",
    "parse_units": ".schema",
}

__all__ = list(_HOMES)
__getattr__, __dir__ = lazy_exports(__name__, _HOMES)
