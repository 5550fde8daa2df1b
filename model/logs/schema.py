"""The flight-log schema: fields, their canonical columns and units, column aliases, and matching names.

The canonical log (what ``sample_logs/`` and ``robird fit`` speak natively) is a CSV with the header::

    time_s, ground_speed_m_s, altitude_m, pitch_rad, throttle          required (throttle 0..1)
    airspeed_m_s, voltage_V, current_A                                 optional
    wind_n_m_s, wind_e_m_s                                             optional (the autopilot's wind estimate)

Instead of ``ground_speed_m_s`` a log may carry north/east velocities (``vn``, ``ve``), north/east
positions (``north``, ``east``) or latitude/longitude (``lat``, ``lon``); the horizontal ground speed
is then derived. Real exports name and scale these differently; :data:`ALIASES` maps the common names
(ArduPilot ``TimeUS``, ``GPS.Spd``, ``BARO.Alt``, ``ATT.Pitch``, ``CTUN.ThO`` [%], ``BAT.Volt``, ...) to a
field and a unit, a header like ``Altitude [ft]`` or ``speed (km/h)`` gives its unit in brackets, and
an explicit mapping (``columns={"time": "TimeUS"}``, ``units={"time": "us"}``) overrides both:
:func:`resolve_columns` applies these rules to the column names of any reader.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Mapping, NamedTuple

from model.flight.input_bounds import listing, shown
from model.logs.flight_log import LogError

__all__ = [
    "FIELDS",
    "UNITS",
    "ALIASES",
    "CANONICAL_HEADER",
    "OPTIONAL_FIELDS",
    "SCHEMA_MARKDOWN",
    "Column",
    "parse_mapping",
    "parse_units",
    "resolve_columns",
]


@dataclass(frozen=True)
class _Field:
    """One field of the schema: its column in a FlightLog and the kind of unit it is measured in."""

    canonical: str  # column name in FlightLog.data / FlightLog.raw, SI units
    kind: str  # unit kind, a key of UNITS


#: Field key (what ``--columns`` and ``--units`` use) -> canonical column and unit kind.
FIELDS: dict[str, _Field] = {
    "time": _Field("time_s", "time"),
    "speed": _Field("ground_speed_m_s", "speed"),
    "altitude": _Field("altitude_m", "length"),
    "pitch": _Field("pitch_rad", "angle"),
    "throttle": _Field("throttle", "throttle"),
    "airspeed": _Field("airspeed_m_s", "speed"),
    "voltage": _Field("voltage_V", "voltage"),
    "current": _Field("current_A", "current"),
    "wind_n": _Field("wind_n_m_s", "speed"),  # the autopilot's (EKF) wind estimate, blowing towards north
    "wind_e": _Field("wind_e_m_s", "speed"),  # ... and towards east
    "vn": _Field("north_velocity_m_s", "speed"),
    "ve": _Field("east_velocity_m_s", "speed"),
    "north": _Field("north_m", "length"),
    "east": _Field("east_m", "length"),
    "lat": _Field("lat_deg", "latlon"),
    "lon": _Field("lon_deg", "latlon"),
}
_BY_CANONICAL = {f.canonical: key for key, f in FIELDS.items()}
CANONICAL_HEADER = ("time_s", "ground_speed_m_s", "altitude_m", "pitch_rad", "throttle")
_REQUIRED = ("time", "altitude", "pitch", "throttle")  # plus one source of ground speed
_SPEED_SOURCES = (("speed",), ("vn", "ve"), ("north", "east"), ("lat", "lon"))
#: Optional fields a FlightLog carries on its time base when the log has them.
OPTIONAL_FIELDS = ("airspeed", "voltage", "current", "wind_n", "wind_e")

#: Unit kind -> {unit name: factor to SI}; 'datetime' time stamps are parsed, not scaled.
UNITS: dict[str, dict[str, float | None]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "datetime": None},
    "speed": {"m/s": 1.0, "km/h": 1.0 / 3.6, "kn": 1852.0 / 3600.0, "mph": 0.44704, "ft/s": 0.3048, "cm/s": 0.01},
    "length": {"m": 1.0, "ft": 0.3048, "mm": 1e-3},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "throttle": {"fraction": 1.0, "percent": 0.01},
    "voltage": {"V": 1.0, "mV": 1e-3},
    "current": {"A": 1.0, "mA": 1e-3, "cA": 1e-2},
    "latlon": {"deg": 1.0},
}
_UNIT_SYNONYMS = {
    "sec": "s", "secs": "s", "second": "s", "seconds": "s", "msec": "ms", "µs": "us", "usec": "us",
    "timestamp": "datetime", "iso": "datetime",
    "mps": "m/s", "m_s": "m/s", "ms-1": "m/s", "kmh": "km/h", "kph": "km/h", "km_h": "km/h",
    "kt": "kn", "kts": "kn", "knot": "kn", "knots": "kn", "fps": "ft/s", "ft_s": "ft/s",
    "meter": "m", "meters": "m", "metre": "m", "metres": "m", "feet": "ft", "foot": "ft",
    "radian": "rad", "radians": "rad", "degree": "deg", "degrees": "deg", "°": "deg",
    "frac": "fraction", "1": "fraction", "0-1": "fraction", "%": "percent", "pct": "percent",
    "v": "V", "volt": "V", "volts": "V", "mv": "mV", "a": "A", "amp": "A", "amps": "A", "ma": "mA",
}

# Names real exports use, each with the unit that export writes. Matching ignores case and any
# character that is not a letter or digit ("GPS.Spd" == "gps_spd" == "GPSSpd").
_ALIAS_LIST: list[tuple[str, str, str]] = [
    # time
    ("time_s", "time", "s"), ("time", "time", "s"), ("t", "time", "s"), ("t_s", "time", "s"), ("sec", "time", "s"),
    ("time_ms", "time", "ms"), ("TimeMS", "time", "ms"), ("t_ms", "time", "ms"),
    ("time_us", "time", "us"), ("TimeUS", "time", "us"), ("t_us", "time", "us"), ("time_boot_us", "time", "us"),
    ("timestamp", "time", "datetime"), ("datetime", "time", "datetime"), ("date_time", "time", "datetime"),
    # ground speed
    ("ground_speed_m_s", "speed", "m/s"), ("ground_speed", "speed", "m/s"), ("groundspeed", "speed", "m/s"),
    ("gs", "speed", "m/s"), ("GPS.Spd", "speed", "m/s"), ("gps_speed", "speed", "m/s"), ("speed", "speed", "m/s"),
    ("speed_m_s", "speed", "m/s"), ("ground_speed_kmh", "speed", "km/h"), ("speed_kmh", "speed", "km/h"),
    ("gps_speed_kmh", "speed", "km/h"), ("ground_speed_kn", "speed", "kn"), ("speed_kn", "speed", "kn"),
    # altitude
    ("altitude_m", "altitude", "m"), ("altitude", "altitude", "m"), ("alt", "altitude", "m"), ("alt_m", "altitude", "m"),
    ("BARO.Alt", "altitude", "m"), ("baro_alt", "altitude", "m"), ("height", "altitude", "m"),
    ("height_m", "altitude", "m"), ("rel_alt", "altitude", "m"), ("GPS.Alt", "altitude", "m"),
    ("altitude_ft", "altitude", "ft"), ("alt_ft", "altitude", "ft"),
    # pitch
    ("pitch_rad", "pitch", "rad"), ("pitch", "pitch", "rad"), ("theta", "pitch", "rad"),
    ("pitch_deg", "pitch", "deg"), ("ATT.Pitch", "pitch", "deg"), ("att_pitch", "pitch", "deg"),
    # throttle
    ("throttle", "throttle", "fraction"), ("thr", "throttle", "fraction"), ("CTUN.ThO", "throttle", "percent"),
    ("throttle_out", "throttle", "fraction"), ("throttle_pct", "throttle", "percent"),
    ("throttle_percent", "throttle", "percent"), ("thr_pct", "throttle", "percent"),
    # optional
    ("airspeed_m_s", "airspeed", "m/s"), ("airspeed", "airspeed", "m/s"), ("ARSP.Airspeed", "airspeed", "m/s"),
    ("aspd", "airspeed", "m/s"), ("tas", "airspeed", "m/s"), ("airspeed_kmh", "airspeed", "km/h"),
    ("voltage_V", "voltage", "V"), ("voltage", "voltage", "V"), ("BAT.Volt", "voltage", "V"),
    ("vbat", "voltage", "V"), ("battery_voltage", "voltage", "V"), ("volt", "voltage", "V"),
    ("current_A", "current", "A"), ("current", "current", "A"), ("BAT.Curr", "current", "A"),
    ("ibat", "current", "A"), ("battery_current", "current", "A"), ("curr", "current", "A"),
    # the autopilot EKF's wind estimate: velocity of the air over the ground, north and east
    ("wind_n_m_s", "wind_n", "m/s"), ("wind_n", "wind_n", "m/s"), ("wind_north", "wind_n", "m/s"),
    ("XKF2.VWN", "wind_n", "m/s"), ("NKF2.VWN", "wind_n", "m/s"), ("windspeed_north", "wind_n", "m/s"),
    ("wind_e_m_s", "wind_e", "m/s"), ("wind_e", "wind_e", "m/s"), ("wind_east", "wind_e", "m/s"),
    ("XKF2.VWE", "wind_e", "m/s"), ("NKF2.VWE", "wind_e", "m/s"), ("windspeed_east", "wind_e", "m/s"),
    # ground-speed sources
    ("north_velocity_m_s", "vn", "m/s"), ("vn", "vn", "m/s"), ("vel_n", "vn", "m/s"), ("v_north", "vn", "m/s"),
    ("velocity_north", "vn", "m/s"), ("GPS.VelN", "vn", "m/s"), ("NKF1.VN", "vn", "m/s"),
    ("east_velocity_m_s", "ve", "m/s"), ("ve", "ve", "m/s"), ("vel_e", "ve", "m/s"), ("v_east", "ve", "m/s"),
    ("velocity_east", "ve", "m/s"), ("GPS.VelE", "ve", "m/s"), ("NKF1.VE", "ve", "m/s"),
    ("north_m", "north", "m"), ("north", "north", "m"), ("pos_n", "north", "m"), ("pn", "north", "m"),
    ("east_m", "east", "m"), ("east", "east", "m"), ("pos_e", "east", "m"), ("pe", "east", "m"),
    ("lat_deg", "lat", "deg"), ("lat", "lat", "deg"), ("latitude", "lat", "deg"), ("GPS.Lat", "lat", "deg"),
    ("lon_deg", "lon", "deg"), ("lon", "lon", "deg"), ("lng", "lon", "deg"), ("longitude", "lon", "deg"),
    ("GPS.Lng", "lon", "deg"),
]


def _norm(name: str) -> str:
    """The name as alias matching sees it: lower case, letters and digits only."""
    return re.sub(r"[^0-9a-z]", "", str(name).lower())


#: Normalised column name -> (field key, unit); built from the list above, first entry wins.
ALIASES: dict[str, tuple[str, str]] = {}
for _name, _key, _unit in _ALIAS_LIST:
    ALIASES.setdefault(_norm(_name), (_key, _unit))
del _name, _key, _unit

#: The schema as Markdown (sample_logs/README.md is generated with it).
SCHEMA_MARKDOWN = """## Log format

A log is a CSV file (`,`, `;` or tab separated; lines starting with `#` before the header are
comments). The canonical header, in SI units:

| column | unit | required | meaning |
| --- | --- | --- | --- |
| `time_s` | s | yes | time stamp, increasing |
| `ground_speed_m_s` | m/s | yes (or a source below) | horizontal GPS ground speed |
| `altitude_m` | m | yes | barometric (or GPS) altitude, up positive |
| `pitch_rad` | rad | yes | pitch angle |
| `throttle` | 0..1 | yes | throttle; 0 while gliding |
| `airspeed_m_s` | m/s | no | airspeed |
| `voltage_V`, `current_A` | V, A | no | battery voltage and current (power = V I) |
| `wind_n_m_s`, `wind_e_m_s` | m/s | no | the autopilot EKF's wind, north and east (the air's velocity over the ground, "moving to"; ArduPilot `XKF2.VWN`, `XKF2.VWE`, PX4 `wind.windspeed_north`, `windspeed_east`), shown beside the fitted wind |

Instead of the ground speed a log may give north/east velocities (`vn`, `ve`), north/east positions
(`north`, `east`) or latitude/longitude (`lat`, `lon`); the ground speed is then derived.

Other names and units are accepted through an alias table (ArduPilot's `TimeUS`, `GPS.Spd`,
`BARO.Alt`, `ATT.Pitch` [deg], `CTUN.ThO`, `BAT.Volt`, `BAT.Curr`, and names like `pitch_deg`,
`alt_ft`, `speed_kmh`, `throttle_pct`), through a unit in brackets in the header (`Altitude [ft]`,
`speed (km/h)`), or explicitly: `--columns time=TimeUS,speed=GPS.Spd,altitude=BARO.Alt,pitch=ATT.Pitch,throttle=CTUN.ThO`
and `--units time=us,speed=km/h,altitude=ft,pitch=deg,throttle=percent`. Field keys: `time`, `speed`,
`altitude`, `pitch`, `throttle`, `airspeed`, `voltage`, `current`, `wind_n`, `wind_e`, `vn`, `ve`, `north`,
`east`, `lat`, `lon`. Units: time `s`, `ms`, `us`, `ns` or `datetime` (time stamps such as `2018-05-03 10:15:02.250`);
speeds `m/s`, `km/h`, `kn`, `mph`, `ft/s`, `cm/s`; lengths `m`, `ft`, `mm`; angles `rad`, `deg`; throttle
`fraction` or `percent`; `V`, `mV`; `A`, `mA`, `cA`.

Empty cells are missing samples (a slower sensor) and are interpolated; a column without a value for
longer than 1 s, a time gap over 1 s, time that decreases or repeats with different values, text in a
numeric cell, a negative or over-100 % throttle, |pitch| > 90 deg, an empty or single-row file and a
file that is not CSV text are refused with a message naming the file, column and row. Blank lines,
exact duplicate rows and rows outside the span every column covers are dropped and counted."""


def _bracket_unit(name: str) -> tuple[str, str] | None:
    """``(base, unit)`` of a header closing with a unit in brackets (``"Altitude [ft]"`` -> ``("Altitude", "ft")``).

    The unit is the text between the last bracket and the first opening bracket after any other
    closing one; None when the name does not end in a bracket. A scan in linear time: the regular
    expression it replaces backtracked for 22 s on a cell of ``(`` and 2,000 spaces.
    """
    s = name.rstrip()
    if not s or s[-1] not in "])":
        return None
    body = s[:-1]
    after = max(body.rfind("]"), body.rfind(")")) + 1
    opens = [i for i in (body.find("[", after), body.find("(", after)) if i >= 0]
    if not opens:
        return None
    base, unit = body[:min(opens)].rstrip(), body[min(opens) + 1:].strip()
    if not unit or "\n" in base:
        return None
    return base, unit


def _field_key(name: str, what: str) -> str:
    """A field key of :data:`FIELDS` for a key or canonical column name; ``what`` starts the error."""
    key = name.strip()
    if key in FIELDS:
        return key
    if key in _BY_CANONICAL:
        return _BY_CANONICAL[key]
    raise LogError(f"{what}: unknown field {shown(key)}; expected one of {', '.join(FIELDS)}")


def _parse_pairs(text: str | Mapping[str, str] | None, what: str) -> dict[str, str]:
    """``"k=v,k=v"`` or a mapping -> {field key: stripped value}; ``what`` (``--columns``) starts the errors."""
    if text is None:
        return {}
    if isinstance(text, Mapping):
        items = list(text.items())
    else:
        items = []
        for part in str(text).split(","):
            if not part.strip():
                continue
            if "=" not in part:
                raise LogError(f"{what}: expected FIELD=VALUE pairs separated by commas, got {shown(part.strip())}")
            k, v = part.split("=", 1)
            items.append((k, v))
    out: dict[str, str] = {}
    for k, v in items:
        key = _field_key(str(k), what)
        if not str(v).strip():
            raise LogError(f"{what}: empty value for {key!r}")
        if key in out:
            raise LogError(f"{what}: {key!r} given twice")
        out[key] = str(v).strip()
    return out


def parse_mapping(text: str | Mapping[str, str] | None) -> dict[str, str]:
    """``"time=TimeUS,speed=GPS.Spd"`` -> ``{"time": "TimeUS", "speed": "GPS.Spd"}``.

    Keys are field keys of :data:`FIELDS` or canonical column names (``time_s=...``).
    """
    return _parse_pairs(text, "--columns")


def _canonical_unit(key: str, unit: str, what: str) -> str:
    """The spelling in :data:`UNITS` of ``unit`` (or a synonym) for the field ``key``; ``what`` starts the error."""
    kind = FIELDS[key].kind
    u = unit.strip()
    known = UNITS[kind]
    if u in known:
        return u
    syn = _UNIT_SYNONYMS.get(u, _UNIT_SYNONYMS.get(u.lower(), u.lower()))
    for name in known:
        if syn == name or syn == name.lower():
            return name
    raise LogError(f"{what}: unknown unit {shown(unit)} for {key}; expected one of {', '.join(known)}")


def parse_units(text: str | Mapping[str, str] | None) -> dict[str, str]:
    """``"time=us,speed=km/h"`` -> ``{"time": "us", "speed": "km/h"}`` with units checked per field."""
    pairs = _parse_pairs(text, "--units")
    return {k: _canonical_unit(k, v, "--units") for k, v in pairs.items()}



class Column(NamedTuple):
    """Where a field comes from: its source column, the unit it is in, and how that was decided."""

    source: str  # column name as the log writes it
    unit: str  # a unit of UNITS[FIELDS[key].kind]
    origin: str  # 'explicit' (--columns/--units), 'alias' or 'header' (unit in brackets)


def resolve_columns(label: str, header: list[str], columns: dict[str, str], units: dict[str, str]) -> dict[str, Column]:
    """Which source column holds each field, in which unit.

    Parameters
    ----------
    label : str
        The log's name, to start error messages with.
    header : list of str
        The log's column names, in file order, distinct.
    columns, units : dict
        Field key -> source column, and field key -> unit, as :func:`parse_mapping` and
        :func:`parse_units` return them; they override the alias table and bracketed units.

    Returns
    -------
    dict
        Field key -> :class:`Column`: explicit columns first, then the header's aliased columns in
        file order (the first column of a field wins).

    Raises
    ------
    LogError
        For a ``columns`` entry naming no column, a ``units`` entry for a field without a column,
        and a missing required field (or source of ground speed).
    """
    by_exact = {h: h for h in header}
    by_norm: dict[str, str] = {}
    for h in header:
        by_norm.setdefault(_norm(h), h)
    resolved: dict[str, Column] = {}
    used: set[str] = set()
    found = listing(header)
    for key, col in columns.items():
        src = by_exact.get(col) or by_norm.get(_norm(col))
        if src is None:
            raise LogError(f"{label}: --columns {key}={shown(col)}: no such column; found {found}")
        m = _bracket_unit(src)
        unit = units.get(key) or (_canonical_unit(key, m[1], f"{label}: column {shown(src)}") if m and _unit_ok(key, m[1]) else None)
        resolved[key] = Column(src, unit or _default_unit(key, src), "explicit")
        used.add(src)
    for h in header:
        if h in used:
            continue
        base, bunit = _bracket_unit(h) or (h, None)
        hit = ALIASES.get(_norm(base)) or ALIASES.get(_norm(h))
        if hit is None:
            continue
        key, unit = hit
        if key in resolved:
            continue
        origin = "alias"
        if bunit is not None and _unit_ok(key, bunit):
            unit, origin = _canonical_unit(key, bunit, f"{label}: column {shown(h)}"), "header"
        if key in units:
            unit, origin = units[key], "explicit"
        resolved[key] = Column(h, unit, origin)
        used.add(h)
    for key in units:
        if key not in resolved:
            raise LogError(f"{label}: --units {key}=...: no column for {key!r} (pass --columns {key}=NAME); found {found}")
    missing = [k for k in _REQUIRED if k not in resolved]
    if not any(all(k in resolved for k in group) for group in _SPEED_SOURCES):
        missing.insert(1, "speed (or vn+ve, north+east, lat+lon)")
    if missing:
        raise LogError(f"{label}: missing required column(s) {', '.join(missing)}; found {found}; "
                       "name them with --columns, e.g. --columns time=TimeUS,speed=GPS.Spd")
    return resolved


def _unit_ok(key: str, unit: str) -> bool:
    """Whether ``unit`` names a unit of the field ``key`` (a bracket in a header may hold other text)."""
    try:
        _canonical_unit(key, unit, "")
        return True
    except LogError:
        return False


def _default_unit(key: str, src: str) -> str:
    """The unit a column implies: its alias's when it is an alias of ``key``, else the kind's first (SI) unit."""
    hit = ALIASES.get(_norm(src))
    if hit and hit[0] == key:
        return hit[1]
    return next(iter(UNITS[FIELDS[key].kind]))

