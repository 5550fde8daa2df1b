"""Flight logs: reading them, fitting the model to them, and synthetic ones to test with.

Modules:

- ``load``: :func:`load_log`, the entry point; picks the reader for a file's format.
- ``csv_reader``: reading and checking a CSV log, step by step.
- ``schema``: fields, units, column aliases, the schema text; :func:`parse_mapping`, :func:`parse_units`.
- ``resample``: checked samples -> a :class:`FlightLog` on a uniform time base (format independent).
- ``flight_log``: :class:`FlightLog`, its :class:`Segment` s and :class:`SegmentOptions`, :class:`LogError`.
- ``identify``: fitting the glide and climb coefficients to logs (seed section 3.1).
- ``synth``: synthetic logs from known coefficients (``sample_logs/``).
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
