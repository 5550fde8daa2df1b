"""Flight logs: CSV schema, column aliases and units, validation, preprocessing and segments.

The canonical log (what ``sample_logs/`` and ``robird fit`` speak natively) is a CSV with the header::

    time_s, ground_speed_m_s, altitude_m, pitch_rad, throttle          required (throttle 0..1)
    airspeed_m_s, voltage_V, current_A                                 optional

Instead of ``ground_speed_m_s`` a log may carry north/east velocities (``vn``, ``ve``), north/east
positions (``north``, ``east``) or latitude/longitude (``lat``, ``lon``); the horizontal ground speed
is then derived. Real exports name and scale these differently; :data:`ALIASES` maps the common names
(ArduPilot ``TimeUS``, ``GPS.Spd``, ``BARO.Alt``, ``ATT.Pitch``, ``CTUN.ThO``, ``BAT.Volt``, ...) to a
field and a unit, a header like ``Altitude [ft]`` or ``speed (km/h)`` gives its unit in brackets, and
an explicit mapping (``columns={"time": "TimeUS"}``, ``units={"time": "us"}``) overrides both.

Loading validates once and either returns a complete :class:`FlightLog` or raises :class:`LogError`
naming the file, the column and the row (data rows count from 1; ``line`` is the line in the file).
Rows dropped (blank lines, exact duplicates, rows outside the span every column covers) are counted
in :attr:`FlightLog.rows_dropped`, never dropped silently.

Preprocessing follows the seed (section 3.1): every column is interpolated onto one uniform time
base; the horizontal velocity is the GPS ground speed; the vertical velocity is the derivative of the
altitude, smoothed by a Savitzky-Golay filter; within a segment the pitch is averaged and held; the
initial condition is the mean of the first ``n_initial`` (default 100) samples. A log splits into
glide (throttle ~ 0) and climb (throttle > 0) segments.
"""

from __future__ import annotations

import io
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

__all__ = [
    "LogError",
    "FIELDS",
    "UNITS",
    "ALIASES",
    "CANONICAL_HEADER",
    "FlightLog",
    "Segment",
    "SegmentOptions",
    "load_log",
    "parse_mapping",
    "parse_units",
    "DEFAULT_MAX_BYTES",
    "SCHEMA_MARKDOWN",
]


class LogError(ValueError):
    """A flight log that cannot be used; the message names the file, column and row."""


# --------------------------------------------------------------------------------------------------
# schema: fields, their canonical columns and unit kinds


@dataclass(frozen=True)
class _Field:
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
_OPTIONAL_OUT = ("airspeed", "voltage", "current")

#: Unit kind -> {unit name: factor to SI}; 'datetime' time stamps are parsed, not scaled.
UNITS: dict[str, dict[str, float | None]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "datetime": None},
    "speed": {"m/s": 1.0, "km/h": 1.0 / 3.6, "kn": 1852.0 / 3600.0, "mph": 0.44704, "ft/s": 0.3048},
    "length": {"m": 1.0, "ft": 0.3048},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "throttle": {"fraction": 1.0, "percent": 0.01},
    "voltage": {"V": 1.0, "mV": 1e-3},
    "current": {"A": 1.0, "mA": 1e-3},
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
    ("throttle", "throttle", "fraction"), ("thr", "throttle", "fraction"), ("CTUN.ThO", "throttle", "fraction"),
    ("throttle_out", "throttle", "fraction"), ("throttle_pct", "throttle", "percent"),
    ("throttle_percent", "throttle", "percent"), ("thr_pct", "throttle", "percent"),
    # optional
    ("airspeed_m_s", "airspeed", "m/s"), ("airspeed", "airspeed", "m/s"), ("ARSP.Airspeed", "airspeed", "m/s"),
    ("aspd", "airspeed", "m/s"), ("tas", "airspeed", "m/s"), ("airspeed_kmh", "airspeed", "km/h"),
    ("voltage_V", "voltage", "V"), ("voltage", "voltage", "V"), ("BAT.Volt", "voltage", "V"),
    ("vbat", "voltage", "V"), ("battery_voltage", "voltage", "V"), ("volt", "voltage", "V"),
    ("current_A", "current", "A"), ("current", "current", "A"), ("BAT.Curr", "current", "A"),
    ("ibat", "current", "A"), ("battery_current", "current", "A"), ("curr", "current", "A"),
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

Instead of the ground speed a log may give north/east velocities (`vn`, `ve`), north/east positions
(`north`, `east`) or latitude/longitude (`lat`, `lon`); the ground speed is then derived.

Other names and units are accepted through an alias table (ArduPilot's `TimeUS`, `GPS.Spd`,
`BARO.Alt`, `ATT.Pitch` [deg], `CTUN.ThO`, `BAT.Volt`, `BAT.Curr`, and names like `pitch_deg`,
`alt_ft`, `speed_kmh`, `throttle_pct`), through a unit in brackets in the header (`Altitude [ft]`,
`speed (km/h)`), or explicitly: `--columns time=TimeUS,speed=GPS.Spd,altitude=BARO.Alt,pitch=ATT.Pitch,throttle=CTUN.ThO`
and `--units time=us,speed=km/h,altitude=ft,pitch=deg,throttle=percent`. Field keys: `time`, `speed`,
`altitude`, `pitch`, `throttle`, `airspeed`, `voltage`, `current`, `vn`, `ve`, `north`, `east`, `lat`,
`lon`. Units: time `s`, `ms`, `us`, `ns` or `datetime` (time stamps such as `2018-05-03 10:15:02.250`);
speeds `m/s`, `km/h`, `kn`, `mph`, `ft/s`; lengths `m`, `ft`; angles `rad`, `deg`; throttle `fraction`
or `percent`; `V`, `mV`; `A`, `mA`.

Empty cells are missing samples (a slower sensor) and are interpolated; a column without a value for
longer than 1 s, a time gap over 1 s, time that decreases or repeats with different values, text in a
numeric cell, a negative or over-100 % throttle, |pitch| > 90 deg, an empty or single-row file and a
file that is not CSV text are refused with a message naming the file, column and row. Blank lines,
exact duplicate rows and rows outside the span every column covers are dropped and counted."""

_BRACKET = re.compile(r"^(.*?)\s*[\[(]\s*([^\])]+?)\s*[\])]\s*$")
DEFAULT_MAX_BYTES = 200 * 1024 * 1024  # a 25 Hz log of 10 columns is ~1 MB per 20 min of flight
_EARTH_RADIUS_M = 6371008.8  # mean Earth radius (IUGG), for the local flat-Earth projection of lat/lon


# --------------------------------------------------------------------------------------------------
# mapping helpers (CLI and dashboard)


def _field_key(name: str, what: str) -> str:
    key = name.strip()
    if key in FIELDS:
        return key
    if key in _BY_CANONICAL:
        return _BY_CANONICAL[key]
    raise LogError(f"{what}: unknown field {key!r}; expected one of {', '.join(FIELDS)}")


def _parse_pairs(text: str | Mapping[str, str] | None, what: str) -> dict[str, str]:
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
                raise LogError(f"{what}: expected FIELD=VALUE pairs separated by commas, got {part.strip()!r}")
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
    kind = FIELDS[key].kind
    u = unit.strip()
    known = UNITS[kind]
    if u in known:
        return u
    syn = _UNIT_SYNONYMS.get(u, _UNIT_SYNONYMS.get(u.lower(), u.lower()))
    for name in known:
        if syn == name or syn == name.lower():
            return name
    raise LogError(f"{what}: unknown unit {unit!r} for {key}; expected one of {', '.join(known)}")


def parse_units(text: str | Mapping[str, str] | None) -> dict[str, str]:
    """``"time=us,speed=km/h"`` -> ``{"time": "us", "speed": "km/h"}`` with units checked per field."""
    pairs = _parse_pairs(text, "--units")
    return {k: _canonical_unit(k, v, "--units") for k, v in pairs.items()}


# --------------------------------------------------------------------------------------------------
# segments


@dataclass(frozen=True)
class SegmentOptions:
    """How a log is split into segments and preprocessed.

    Attributes
    ----------
    glide_throttle : float
        Throttle at or below which the Robird is gliding [-].
    min_segment_s : float
        Shorter segments are skipped (and listed in :meth:`FlightLog.split`) [s].
    trim_s : float
        Time cut from both ends of every segment [s]. At a mode switch the body-z velocity relaxes
        within a few hundredths of a second, a kink in the altitude that the Savitzky-Golay window
        smears over half its length; fitting that smear biases the lift coefficients, so half a
        window is left out by default.
    smooth_s : float
        Savitzky-Golay window for the vertical velocity [s] (rounded to an odd sample count).
    polyorder : int
        Savitzky-Golay polynomial order.
    n_initial : int
        Samples averaged for the initial condition (the seed's 100), capped at a tenth of the
        segment so a short segment is not summarised by its own mean.
    """

    glide_throttle: float = 0.02
    min_segment_s: float = 3.0
    trim_s: float = 0.5
    smooth_s: float = 1.0
    polyorder: int = 2
    n_initial: int = 100

    def __post_init__(self) -> None:
        for name in ("glide_throttle", "min_segment_s", "trim_s", "smooth_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {v!r}")
        if not 0 <= self.glide_throttle < 1:
            raise ValueError(f"glide_throttle: must lie in [0, 1), got {self.glide_throttle!r}")
        if int(self.polyorder) != self.polyorder or self.polyorder < 1:
            raise ValueError(f"polyorder: must be an integer >= 1, got {self.polyorder!r}")
        if int(self.n_initial) != self.n_initial or self.n_initial < 1:
            raise ValueError(f"n_initial: must be an integer >= 1, got {self.n_initial!r}")


@dataclass(frozen=True, eq=False)
class Segment:
    """A stretch of one mode at a roughly constant pitch and throttle, preprocessed as the seed did.

    Attributes
    ----------
    log_name : str
        Name of the log it comes from.
    index : int
        Position among the log's kept segments (0-based, both modes counted).
    mode : str
        'glide' or 'climb'.
    t0_s, t1_s : float
        Start and end in log time [s].
    pitch_rad : float
        Mean pitch, held constant in the model [rad].
    pitch_std_rad : float
        Standard deviation of the pitch about that mean [rad] (how constant it really was).
    throttle : float
        Mean throttle [-] (0 for a glide).
    t_s : ndarray, shape (n,)
        Sample times, log time [s].
    vx_m_s : ndarray, shape (n,)
        Horizontal ground speed (GPS) [m/s].
    vh_m_s : ndarray, shape (n,)
        Vertical ground velocity, up positive: Savitzky-Golay derivative of the altitude [m/s].
    altitude_m : ndarray, shape (n,)
        Altitude [m].
    vx0_m_s, vh0_m_s : float
        Initial condition: the mean of the first ``n_initial`` samples [m/s].
    power_W : float
        Mean electrical power voltage * current [W]; NaN without those columns.
    """

    log_name: str
    index: int
    mode: str
    t0_s: float
    t1_s: float
    pitch_rad: float
    pitch_std_rad: float
    throttle: float
    t_s: np.ndarray = field(repr=False)
    vx_m_s: np.ndarray = field(repr=False)
    vh_m_s: np.ndarray = field(repr=False)
    altitude_m: np.ndarray = field(repr=False)
    vx0_m_s: float = 0.0
    vh0_m_s: float = 0.0
    power_W: float = float("nan")

    @property
    def duration_s(self) -> float:
        return float(self.t1_s - self.t0_s)

    @property
    def n_samples(self) -> int:
        return int(self.t_s.size)

    @property
    def climb_rate_m_s(self) -> float:
        """Mean vertical speed, the slope of a straight line through the altitude [m/s]."""
        return float(np.polyfit(self.t_s - self.t0_s, self.altitude_m, 1)[0])

    @property
    def label(self) -> str:
        return f"{self.log_name}#{self.index} {self.mode} {self.t0_s:.1f}-{self.t1_s:.1f} s"


@dataclass(frozen=True)
class SkippedSegment:
    """A stretch too short to be a segment."""

    mode: str
    t0_s: float
    t1_s: float
    reason: str


# --------------------------------------------------------------------------------------------------
# the log


@dataclass(eq=False)
class FlightLog:
    """A validated flight log in SI units on a uniform time base.

    Attributes
    ----------
    name : str
        Display name (the file name by default).
    data : DataFrame
        Uniform time base: ``time_s`` (from 0) and ``ground_speed_m_s``, ``altitude_m``, ``pitch_rad``,
        ``throttle``, and ``airspeed_m_s``, ``voltage_V``, ``current_A`` where the log has them, plus
        ``vertical_speed_m_s`` (smoothed derivative of the altitude over the whole log, for display;
        segments differentiate each segment on its own).
    raw : DataFrame
        The rows as read (after dropping and merging), canonical columns in SI units, NaN where a
        slower sensor had no sample.
    mapping : dict
        Canonical column -> the source column(s) it came from (e.g. ``"hypot(vel_n, vel_e)"``).
    units : dict
        Field key -> unit used for the source column.
    mapping_origin : dict
        Field key -> 'explicit', 'alias' or 'header' (the unit was in brackets in the header).
    rows_read : int
        Data rows in the file.
    rows_dropped : dict
        Reason -> number of rows dropped for it.
    notes : list of str
        Other things done to the data (cells interpolated, speeds derived).
    source_rate_hz : float
        Median row rate of the file [Hz].
    rate_hz : float
        Rate of the uniform time base [Hz].
    """

    name: str
    data: pd.DataFrame
    raw: pd.DataFrame
    mapping: dict[str, str]
    units: dict[str, str]
    mapping_origin: dict[str, str]
    rows_read: int
    rows_dropped: dict[str, int]
    notes: list[str]
    source_rate_hz: float
    rate_hz: float
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def duration_s(self) -> float:
        t = self.data["time_s"].to_numpy()
        return float(t[-1] - t[0])

    @property
    def has_power(self) -> bool:
        return "voltage_V" in self.data.columns and "current_A" in self.data.columns

    def split(self, options: SegmentOptions | None = None) -> tuple[list[Segment], list[SkippedSegment]]:
        """Segments and the stretches skipped as too short."""
        options = SegmentOptions() if options is None else options
        if options not in self._cache:
            self._cache[options] = _split(self, options)
        return self._cache[options]

    def segments(self, options: SegmentOptions | None = None, mode: str | None = None) -> list[Segment]:
        """Glide and climb segments in time order (only those of ``mode`` when given)."""
        if mode not in (None, "glide", "climb"):
            raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")
        segs = self.split(options)[0]
        return [s for s in segs if mode is None or s.mode == mode]


def _odd_window(n_wanted: float, n_max: int, polyorder: int) -> int:
    w = int(round(n_wanted))
    w = max(w, polyorder + 2)
    w = min(w, n_max)
    if w % 2 == 0:
        w -= 1
    return w


def _smoothed_derivative(values: np.ndarray, dt_s: float, window_s: float, polyorder: int) -> np.ndarray:
    """d/dt of a uniformly sampled signal by Savitzky-Golay over ``window_s`` (plain gradient if too short)."""
    w = _odd_window(window_s / dt_s, values.size, polyorder)
    if w <= polyorder:
        return np.gradient(values, dt_s)
    from scipy.signal import savgol_filter  # scipy.signal takes a second to import: only when used

    return savgol_filter(values, w, polyorder, deriv=1, delta=dt_s, mode="interp")


def _vertical_speed(altitude_m: np.ndarray, dt_s: float, options: SegmentOptions) -> np.ndarray:
    return _smoothed_derivative(altitude_m, dt_s, options.smooth_s, options.polyorder)


def _split(log: FlightLog, options: SegmentOptions) -> tuple[list[Segment], list[SkippedSegment]]:
    d = log.data
    t = d["time_s"].to_numpy()
    thr = d["throttle"].to_numpy()
    dt = 1.0 / log.rate_hz
    climbing = thr > options.glide_throttle
    edges = np.flatnonzero(np.diff(climbing.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [t.size]])
    power = d["voltage_V"].to_numpy() * d["current_A"].to_numpy() if log.has_power else None
    segs: list[Segment] = []
    skipped: list[SkippedSegment] = []
    for i0, i1 in zip(starts, ends):
        mode = "climb" if climbing[i0] else "glide"
        n_trim = int(round(options.trim_s / dt))
        j0, j1 = i0 + n_trim, i1 - n_trim
        if j1 - j0 < 2 or (t[j1 - 1] - t[j0]) < options.min_segment_s:
            skipped.append(SkippedSegment(mode, float(t[i0]), float(t[i1 - 1]),
                                          f"shorter than {options.min_segment_s:g} s" +
                                          (f" after trimming {options.trim_s:g} s at each end" if n_trim else "")))
            continue
        sl = slice(j0, j1)
        alt = d["altitude_m"].to_numpy()[sl]
        vx = d["ground_speed_m_s"].to_numpy()[sl]
        vh = _vertical_speed(alt, dt, options)
        pitch = d["pitch_rad"].to_numpy()[sl]
        n0 = max(1, min(int(options.n_initial), (j1 - j0) // 10))
        segs.append(Segment(
            log_name=log.name, index=len(segs), mode=mode,
            t0_s=float(t[j0]), t1_s=float(t[j1 - 1]),
            pitch_rad=float(np.mean(pitch)), pitch_std_rad=float(np.std(pitch)),
            throttle=0.0 if mode == "glide" else float(np.mean(thr[sl])),
            t_s=t[sl].copy(), vx_m_s=vx.copy(), vh_m_s=vh, altitude_m=alt.copy(),
            vx0_m_s=float(np.mean(vx[:n0])), vh0_m_s=float(np.mean(vh[:n0])),
            power_W=float(np.mean(power[sl])) if power is not None else float("nan"),
        ))
    return segs, skipped


# --------------------------------------------------------------------------------------------------
# loading


def _read_text(source: str | os.PathLike | bytes | bytearray, name: str | None, max_bytes: int) -> tuple[str, str]:
    if isinstance(source, (bytes, bytearray, memoryview)):
        label = name or "<upload>"
        blob = bytes(source)
        if len(blob) > max_bytes:
            raise LogError(f"{label}: {len(blob) / 2**20:.1f} MB is over the limit of {max_bytes / 2**20:.1f} MB "
                           "(max_bytes); cut the log to the flight of interest")
    else:
        path = Path(source)
        label = name or path.name
        try:
            size = path.stat().st_size
        except FileNotFoundError:
            raise LogError(f"{path}: file not found") from None
        except OSError as exc:
            raise LogError(f"{path}: cannot read ({exc.strerror or exc})") from None
        if path.is_dir():
            raise LogError(f"{path}: is a directory, not a CSV file")
        if size > max_bytes:
            raise LogError(f"{label}: {size / 2**20:.1f} MB is over the limit of {max_bytes / 2**20:.1f} MB "
                           "(max_bytes); cut the log to the flight of interest")
        try:
            blob = path.read_bytes()
        except OSError as exc:
            raise LogError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if b"\x00" in blob[:65536]:
        raise LogError(f"{label}: not a CSV file (binary content); export the log as CSV text")
    try:
        text = blob.decode("utf-8-sig")
    except UnicodeDecodeError:
        try:
            text = blob.decode("latin-1")
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes every byte
            raise LogError(f"{label}: not a CSV text file") from None
    return label, text


def _resolve_columns(label: str, header: list[str], columns: dict[str, str], units: dict[str, str]):
    """Field key -> (source column, unit, origin)."""
    by_exact = {h: h for h in header}
    by_norm: dict[str, str] = {}
    for h in header:
        by_norm.setdefault(_norm(h), h)
    resolved: dict[str, tuple[str, str, str]] = {}
    used: set[str] = set()
    found = ", ".join(repr(h) for h in header)
    for key, col in columns.items():
        src = by_exact.get(col) or by_norm.get(_norm(col))
        if src is None:
            raise LogError(f"{label}: --columns {key}={col}: no such column; found {found}")
        m = _BRACKET.match(src)
        unit = units.get(key) or (_canonical_unit(key, m.group(2), f"{label}: column {src!r}") if m and _unit_ok(key, m.group(2)) else None)
        resolved[key] = (src, unit or _default_unit(key, src), "explicit")
        used.add(src)
    for h in header:
        if h in used:
            continue
        m = _BRACKET.match(h)
        base, bunit = (m.group(1), m.group(2)) if m else (h, None)
        hit = ALIASES.get(_norm(base)) or ALIASES.get(_norm(h))
        if hit is None:
            continue
        key, unit = hit
        if key in resolved:
            continue
        origin = "alias"
        if bunit is not None and _unit_ok(key, bunit):
            unit, origin = _canonical_unit(key, bunit, f"{label}: column {h!r}"), "header"
        if key in units:
            unit, origin = units[key], "explicit"
        resolved[key] = (h, unit, origin)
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
    try:
        _canonical_unit(key, unit, "")
        return True
    except LogError:
        return False


def _default_unit(key: str, src: str) -> str:
    hit = ALIASES.get(_norm(src))
    if hit and hit[0] == key:
        return hit[1]
    return next(iter(UNITS[FIELDS[key].kind]))


def _sniff_sep(label: str, header_line: str) -> str:
    counts = {sep: header_line.count(sep) for sep in (",", ";", "\t")}
    sep = max(counts, key=counts.get)
    if counts[sep] == 0:
        shown = header_line if len(header_line) <= 60 else header_line[:57] + "..."
        raise LogError(f"{label}: does not look like CSV: no ',', ';' or tab in the header line {shown!r}")
    return sep


def _row_ref(row: int, line_of: np.ndarray) -> str:
    return f"row {row + 1} (line {int(line_of[row])})"


def load_log(
    source: str | os.PathLike | bytes,
    columns: Mapping[str, str] | str | None = None,
    units: Mapping[str, str] | str | None = None,
    name: str | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    max_gap_s: float = 1.0,
    rate_hz: float | None = None,
) -> FlightLog:
    """Read, validate and preprocess one flight log CSV.

    Parameters
    ----------
    source : path or bytes
        A CSV file, or its content (the dashboard's uploads).
    columns : dict or str, optional
        Field key (or canonical column) -> source column, overriding the alias table; a string is
        parsed by :func:`parse_mapping`.
    units : dict or str, optional
        Field key -> unit (see :data:`UNITS`), overriding the units the aliases and header imply.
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
    """
    if not (isinstance(max_bytes, (int, np.integer)) and max_bytes > 0):
        raise ValueError(f"max_bytes: must be a positive integer, got {max_bytes!r}")
    if not (isinstance(max_gap_s, (int, float)) and math.isfinite(max_gap_s) and max_gap_s > 0):
        raise ValueError(f"max_gap_s: must be a positive number, got {max_gap_s!r}")
    if rate_hz is not None and not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate_hz: must be a positive number, got {rate_hz!r}")
    columns = parse_mapping(columns)
    units = parse_units(units)
    label, text = _read_text(source, name, max_bytes)

    lines = text.splitlines()
    n_lead = 0
    while n_lead < len(lines) and (not lines[n_lead].strip() or lines[n_lead].lstrip().startswith("#")):
        n_lead += 1
    if n_lead >= len(lines):
        raise LogError(f"{label}: empty file (no header, no data)")
    sep = _sniff_sep(label, lines[n_lead])
    body = "\n".join(lines[n_lead:])
    try:
        df = pd.read_csv(io.StringIO(body), sep=sep, dtype=str, skip_blank_lines=False, keep_default_na=False,
                         skipinitialspace=True, comment=None)
    except pd.errors.ParserError as exc:
        msg = str(exc).strip().splitlines()[-1]
        lm = re.search(r"line (\d+)", msg)
        where = f" at line {int(lm.group(1)) + n_lead}" if lm else ""
        raise LogError(f"{label}: not a valid CSV table{where} ({msg})") from None
    except pd.errors.EmptyDataError:
        raise LogError(f"{label}: empty file (no header, no data)") from None
    header = [str(c).strip() for c in df.columns]
    df.columns = header
    dupes = sorted({h for h in header if header.count(h) > 1})
    if dupes:
        raise LogError(f"{label}: column name(s) {', '.join(map(repr, dupes))} appear more than once in the header")
    line_of = np.arange(df.shape[0]) + n_lead + 2  # file line of each data row (header is line n_lead+1)
    rows_read = int(df.shape[0])
    resolved = _resolve_columns(label, header, columns, units)

    # ---- cells -> numbers (text cells are errors, empty cells are missing samples)
    keys = list(resolved)
    cells = {k: df[resolved[k][0]].astype(str).str.strip() for k in keys}
    values: dict[str, np.ndarray] = {}
    for k in keys:
        src, unit, _ = resolved[k]
        s = cells[k]
        empty = (s == "") | s.str.lower().isin(["nan", "na", "n/a", "null", "none"])
        if FIELDS[k].kind == "time" and unit == "datetime":
            parsed = pd.to_datetime(s.where(~empty), errors="coerce", utc=True)
            bad = parsed.isna() & ~empty
            num = (parsed - parsed[~parsed.isna()].min()).dt.total_seconds().to_numpy() if (~parsed.isna()).any() else np.full(len(s), np.nan)
        else:
            num = pd.to_numeric(s.where(~empty), errors="coerce").to_numpy(dtype=float)
            bad = np.isnan(num) & ~empty.to_numpy()
            if FIELDS[k].kind == "time" and bad.all() and (~empty).any() and k not in units:
                # a time column of date strings: parse it as time stamps
                parsed = pd.to_datetime(s.where(~empty), errors="coerce", utc=True)
                if parsed.notna().sum() == (~empty).sum():
                    resolved[k] = (src, "datetime", resolved[k][2])
                    num = (parsed - parsed.min()).dt.total_seconds().to_numpy()
                    bad = np.zeros(len(s), dtype=bool)
        bad = np.asarray(bad)
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            more = int(bad.sum()) - 1
            raise LogError(f"{label}: column {src!r} {_row_ref(first, line_of)}: not a number: {s.iloc[first]!r}"
                           + (f" (and {more} more such cells)" if more else ""))
        if np.isinf(num).any():
            first = int(np.flatnonzero(np.isinf(num))[0])
            raise LogError(f"{label}: column {src!r} {_row_ref(first, line_of)}: not a finite number: {s.iloc[first]!r}")
        factor = UNITS[FIELDS[k].kind][resolved[k][1]]
        values[k] = num * (factor if factor is not None else 1.0)

    dropped: dict[str, int] = {}

    def drop(mask: np.ndarray, reason: str) -> None:
        nonlocal line_of
        n = int(mask.sum())
        if n:
            dropped[reason] = dropped.get(reason, 0) + n
            keep = ~mask
            for k in values:
                values[k] = values[k][keep]
            line_of = line_of[keep]

    all_empty = np.all([np.isnan(values[k]) for k in keys], axis=0) if rows_read else np.zeros(0, bool)
    drop(all_empty, "blank line")
    if values["time"].size == 0:
        raise LogError(f"{label}: no data rows (only a header)")
    drop(np.isnan(values["time"]), "no time stamp")
    n = values["time"].size
    if n == 0:
        raise LogError(f"{label}: no row has a time stamp in column {resolved['time'][0]!r}")
    if n == 1:
        raise LogError(f"{label}: a single data row; a log needs a time series")

    t = values["time"]
    tcol = resolved["time"][0]
    dec = np.flatnonzero(np.diff(t) < 0)
    if dec.size:
        i = int(dec[0]) + 1
        raise LogError(f"{label}: column {tcol!r} {_row_ref(i, line_of)}: time decreases "
                       f"({t[i]:.6g} s after {t[i - 1]:.6g} s); sort the log or check the time column and unit")

    # ---- rows sharing a time stamp: exact duplicates are dropped, complementary ones merged
    stack = np.column_stack([values[k] for k in keys])
    same_t = np.concatenate([[False], np.diff(t) == 0])
    if same_t.any():
        prev_equal = np.concatenate([[False], np.all((stack[1:] == stack[:-1]) | (np.isnan(stack[1:]) & np.isnan(stack[:-1])), axis=1)])
        drop(same_t & prev_equal, "duplicate row")
        t = values["time"]
        stack = np.column_stack([values[k] for k in keys])
        same_t = np.concatenate([[False], np.diff(t) == 0])
    if same_t.any():
        group = np.cumsum(~same_t) - 1
        frame = pd.DataFrame(stack, columns=keys)
        counts = frame.groupby(group).nunique(dropna=True)
        conflict = counts.gt(1)
        if conflict.to_numpy().any():
            g, kcol = np.argwhere(conflict.to_numpy())[0]
            rows = np.flatnonzero(group == g)
            k = keys[kcol]
            raise LogError(f"{label}: column {tcol!r} {_row_ref(int(rows[1]), line_of)}: time {t[rows[0]]:.6g} s is "
                           f"duplicated with different values in column {resolved[k][0]!r} (rows {rows[0] + 1} and {rows[1] + 1})")
        merged = frame.groupby(group).first()
        n_merged = int(same_t.sum())
        dropped["merged into a row with the same time stamp"] = n_merged
        line_of = line_of[~same_t]
        for k in keys:
            values[k] = merged[k].to_numpy(dtype=float)
        t = values["time"]
    if t.size < 2:
        raise LogError(f"{label}: a single distinct time stamp; a log needs a time series")

    gaps = np.flatnonzero(np.diff(t) > max_gap_s)
    if gaps.size:
        i = int(gaps[0])
        raise LogError(f"{label}: column {tcol!r}: time gap of {t[i + 1] - t[i]:.3g} s between {_row_ref(i, line_of)} and "
                       f"{_row_ref(i + 1, line_of)} (limit {max_gap_s:g} s, max_gap_s); split the log at the gap")

    # ---- impossible values
    def check(key: str, bad: np.ndarray, what: str, hint: str = "") -> None:
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            src, unit, _ = resolved[key]
            shown = values[key][i] / (UNITS[FIELDS[key].kind][unit] or 1.0)
            raise LogError(f"{label}: column {src!r} {_row_ref(i, line_of)}: {what} ({shown:.6g} {unit})"
                           + (f"; {hint}" if hint else ""))

    with np.errstate(invalid="ignore"):
        thr = values["throttle"]
        check("throttle", thr < 0, "negative throttle")
        thr_hint = "if the column is in percent pass --units throttle=percent" if resolved["throttle"][1] == "fraction" else ""
        check("throttle", thr > 1.0 + 1e-9, "throttle above 100 %", thr_hint)
        p = values["pitch"]
        p_hint = "if the column is in degrees pass --units pitch=deg" if resolved["pitch"][1] == "rad" else ""
        check("pitch", np.abs(p) > math.pi / 2, "|pitch| above 90 deg", p_hint)
        for k in ("speed", "airspeed"):
            if k in values:
                check(k, values[k] < 0, "negative speed")
        if "voltage" in values:
            check("voltage", values["voltage"] < 0, "negative voltage")
        if "lat" in values:
            check("lat", np.abs(values["lat"]) > 90, "latitude outside [-90, 90] deg")
            check("lon", np.abs(values["lon"]) > 180, "longitude outside [-180, 180] deg")

    # ---- the span every used column covers, and runs of missing values inside it
    t = values["time"]
    first_t, last_t = t[0], t[-1]
    for k in keys:
        if k == "time":
            continue
        ok = ~np.isnan(values[k])
        if ok.sum() < 2:
            raise LogError(f"{label}: column {resolved[k][0]!r} has {'no value' if not ok.any() else 'a single value'}; "
                           "a log needs a time series in every used column")
        first_t = max(first_t, t[ok][0])
        last_t = min(last_t, t[ok][-1])
    outside = (t < first_t) | (t > last_t)
    drop(outside, "outside the time span every used column covers")
    t = values["time"]
    if t.size < 2 or t[-1] - t[0] <= 0:
        raise LogError(f"{label}: the used columns have no common time span with two samples")
    for k in keys:
        if k == "time":
            continue
        ok = ~np.isnan(values[k])
        tv = t[ok]
        big = np.flatnonzero(np.diff(tv) > max_gap_s)
        if big.size:
            i = int(big[0])
            rows = np.flatnonzero(ok)
            r0, r1 = int(rows[i]), int(rows[i + 1])
            raise LogError(f"{label}: column {resolved[k][0]!r}: no value from {_row_ref(r0 + 1, line_of)} to "
                           f"{_row_ref(r1 - 1, line_of)} ({tv[i + 1] - tv[i]:.3g} s without a sample; limit {max_gap_s:g} s, max_gap_s)")

    log = _build(label, values, resolved, rows_read, dropped, rate_hz)
    unused = [h for h in header if h not in {src for src, _, _ in resolved.values()}]
    if unused:
        log.notes.append(f"columns not used: {', '.join(unused)}")
    return log


def _build(label, values, resolved, rows_read, dropped, rate_hz) -> FlightLog:
    t = values["time"]
    t0 = t[0]
    traw = t - t0
    source_rate = float(f"{1.0 / float(np.median(np.diff(traw))):.3g}")  # 3 digits: jittered stamps give 24.97 Hz
    rate = float(rate_hz) if rate_hz is not None else source_rate
    dt = 1.0 / rate
    n = int(math.floor(traw[-1] / dt + 1e-9)) + 1
    if n < 5:
        raise LogError(f"{label}: only {n} samples on a {rate:.3g} Hz time base; the log is too short")
    grid = np.arange(n) * dt
    notes: list[str] = []

    def interp(k: str) -> np.ndarray:
        v = values[k]
        ok = ~np.isnan(v)
        return np.interp(grid, traw[ok], v[ok])

    raw = pd.DataFrame({"time_s": traw})
    for k in values:
        if k != "time":
            raw[FIELDS[k].canonical] = values[k]
            n_missing = int(np.isnan(values[k]).sum())
            if n_missing:
                notes.append(f"{resolved[k][0]}: {n_missing} empty cells (slower sensor or dropouts) interpolated")
    mapping = {FIELDS[k].canonical: resolved[k][0] for k in resolved}
    data = pd.DataFrame({"time_s": grid})
    if "speed" in values:
        data["ground_speed_m_s"] = interp("speed")
    elif "vn" in values and "ve" in values:
        data["ground_speed_m_s"] = np.hypot(interp("vn"), interp("ve"))
        mapping["ground_speed_m_s"] = f"hypot({resolved['vn'][0]}, {resolved['ve'][0]})"
        notes.append("ground speed derived from the north and east velocities")
    else:
        if "north" in values and "east" in values:
            north, east = interp("north"), interp("east")
            srcs = (resolved["north"][0], resolved["east"][0])
        else:
            lat, lon = interp("lat"), interp("lon")
            lat0 = math.radians(float(lat[0]))
            north = np.radians(lat - lat[0]) * _EARTH_RADIUS_M
            east = np.radians(lon - lon[0]) * _EARTH_RADIUS_M * math.cos(lat0)
            srcs = (resolved["lat"][0], resolved["lon"][0])
        vn = _smoothed_derivative(north, dt, 1.0, 2)
        ve = _smoothed_derivative(east, dt, 1.0, 2)
        data["ground_speed_m_s"] = np.hypot(vn, ve)
        mapping["ground_speed_m_s"] = f"d/dt({srcs[0]}, {srcs[1]})"
        notes.append(f"ground speed derived by differentiating positions {srcs[0]}, {srcs[1]} (Savitzky-Golay, 1 s)")
    for k in ("altitude", "pitch", "throttle") + _OPTIONAL_OUT:
        if k in values:
            data[FIELDS[k].canonical] = interp(k)
    data["vertical_speed_m_s"] = _vertical_speed(data["altitude_m"].to_numpy(), dt, SegmentOptions())
    units = {k: resolved[k][1] for k in resolved}
    origin = {k: resolved[k][2] for k in resolved}
    return FlightLog(name=label, data=data, raw=raw, mapping=mapping, units=units, mapping_origin=origin,
                     rows_read=rows_read, rows_dropped=dropped, notes=notes, source_rate_hz=source_rate, rate_hz=rate)
