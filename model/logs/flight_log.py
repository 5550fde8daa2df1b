"""The flight log every reader produces, and its split into glide and climb segments.

A reader (:mod:`model.logs.csv_reader`, one day ArduPilot and PX4 readers beside it) validates a
file once and either returns a complete :class:`FlightLog` (SI units, one uniform time base, see
:mod:`model.logs.resample`) or raises :class:`LogError`. Nothing here depends on the file format.

Segments follow the seed (section 3.1): a log splits into glide (throttle ~ 0) and climb
(throttle > 0) segments; within a segment the pitch is averaged and held; the vertical velocity is
the derivative of the altitude, smoothed by a Savitzky-Golay filter; the initial condition is the
mean of the first ``n_initial`` (default 100) samples. A log from an autopilot also knows its flight
modes (:class:`ModeChange`); a mode switch is cut as well (the autopilot then holds another pitch or
speed), and every segment says which rule cut it at either end (``throttle``, ``MODE A->B``).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # only annotations need pandas (numpy is imported where used): importing this module stays light
    import numpy as np
    import pandas as pd

__all__ = ["LogError", "SegmentOptions", "ModeChange", "Segment", "SkippedSegment", "FlightLog", "smoothed_derivative",
           "vertical_speed"]


class LogError(ValueError):
    """A flight log that cannot be used; the message names the file, column and row."""


# The filter costs (window samples) x (log samples): a 10 s window at the time base's 1 kHz limit is
# 10^4 operations per sample. A longer window would smooth a climb's whole transient away anyway
# (the seed used about 1 s), and derivatives by Savitzky-Golay use orders 2 to 4.
MAX_SMOOTH_S = 10.0
MAX_POLYORDER = 5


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
        Savitzky-Golay window for the vertical velocity [s] (rounded to an odd sample count), at
        most :data:`MAX_SMOOTH_S`.
    polyorder : int
        Savitzky-Golay polynomial order, 1 to :data:`MAX_POLYORDER`.
    n_initial : int
        Samples averaged for the initial condition (the seed's 100), capped at a tenth of the
        segment so a short segment is not summarised by its own mean.
    split_on_mode : bool
        Also cut where the autopilot's flight mode changes (logs that record modes).
    """

    glide_throttle: float = 0.02
    min_segment_s: float = 3.0
    trim_s: float = 0.5
    smooth_s: float = 1.0
    polyorder: int = 2
    n_initial: int = 100
    split_on_mode: bool = True

    def __post_init__(self) -> None:
        for name in ("glide_throttle", "min_segment_s", "trim_s", "smooth_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {v!r}")
        if not 0 <= self.glide_throttle < 1:
            raise ValueError(f"glide_throttle: must lie in [0, 1), got {self.glide_throttle!r}")
        if self.smooth_s > MAX_SMOOTH_S:
            raise ValueError(f"smooth_s: at most {MAX_SMOOTH_S:g} s, got {self.smooth_s!r}")
        if not _whole(self.polyorder) or self.polyorder < 1:
            raise ValueError(f"polyorder: must be an integer >= 1, got {self.polyorder!r}")
        if self.polyorder > MAX_POLYORDER:
            raise ValueError(f"polyorder: at most {MAX_POLYORDER}, got {self.polyorder!r}")
        if not _whole(self.n_initial) or self.n_initial < 1:
            raise ValueError(f"n_initial: must be an integer >= 1, got {self.n_initial!r}")
        if not isinstance(self.split_on_mode, bool):
            raise ValueError(f"split_on_mode: must be True or False, got {self.split_on_mode!r}")


@dataclass(frozen=True)
class ModeChange:
    """The autopilot entered a flight mode (a DataFlash MODE message, a tlog HEARTBEAT, a ULog vehicle_status).

    Attributes
    ----------
    t_s : float
        When, in log time [s] (the time base of :attr:`FlightLog.data`; negative: before its first sample).
    mode : str
        The mode's name (``FBWA``, ``AUTO``; a number where the firmware's names are unknown).
    """

    t_s: float
    mode: str


def _whole(v: object) -> bool:
    """Whether ``v`` is a whole number (an int, or a finite float without a fraction)."""
    if isinstance(v, numbers.Integral):  # numpy's integers too, without importing numpy here
        return True
    return isinstance(v, numbers.Real) and math.isfinite(v) and v == int(v)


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
    flight_mode : str
        The autopilot's flight mode during the segment ('' when the log has none; ``A->B`` when it
        changes inside, which happens only with ``split_on_mode`` off).
    cut_start, cut_end : str
        The rule that cut the segment at its start and end: ``throttle`` (the throttle crossed
        ``glide_throttle``), ``MODE A->B`` (a flight-mode switch), both joined by `` + ``, or
        ``log start`` / ``log end``.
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
    flight_mode: str = ""
    cut_start: str = ""
    cut_end: str = ""

    @property
    def duration_s(self) -> float:
        return float(self.t1_s - self.t0_s)

    @property
    def n_samples(self) -> int:
        return int(self.t_s.size)

    @property
    def climb_rate_m_s(self) -> float:
        """Mean vertical speed, the slope of a straight line through the altitude [m/s]."""
        import numpy as np

        return float(np.polyfit(self.t_s - self.t0_s, self.altitude_m, 1)[0])

    @property
    def label(self) -> str:
        return f"{self.log_name}#{self.index} {self.mode} {self.t0_s:.1f}-{self.t1_s:.1f} s"


@dataclass(frozen=True)
class SkippedSegment:
    """A stretch too short to be a segment (``flight_mode``, ``cut_start``, ``cut_end`` as in :class:`Segment`)."""

    mode: str
    t0_s: float
    t1_s: float
    reason: str
    flight_mode: str = ""
    cut_start: str = ""
    cut_end: str = ""


@dataclass(eq=False)
class FlightLog:
    """A validated flight log in SI units on a uniform time base.

    Attributes
    ----------
    name : str
        Display name (the file name by default).
    data : DataFrame
        Uniform time base: ``time_s`` (from 0) and ``ground_speed_m_s``, ``altitude_m``, ``pitch_rad``,
        ``throttle``, and ``airspeed_m_s``, ``voltage_V``, ``current_A``, ``wind_n_m_s``, ``wind_e_m_s``
        (the autopilot's wind estimate, towards north and east [m/s]) where the log has them, plus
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
    modes : tuple of ModeChange
        The autopilot's flight modes in time order, the first one in force at the log's start
        (empty for a log without modes, such as a CSV).
    source_t0_s : float
        The source's own clock at the log's time 0 [s]: its first kept time stamp (``TimeUS`` since
        boot, the Unix time a tlog packet arrived, a CSV's time column), to line the log up with others.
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
    modes: tuple[ModeChange, ...] = ()
    source_t0_s: float = 0.0
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def duration_s(self) -> float:
        t = self.data["time_s"].to_numpy()
        return float(t[-1] - t[0])

    @property
    def has_power(self) -> bool:
        return "voltage_V" in self.data.columns and "current_A" in self.data.columns

    def flight_modes_between(self, t0_s: float, t1_s: float) -> list[str]:
        """The autopilot's flight modes in force from log time ``t0_s`` to ``t1_s`` [s], in order ([] without modes)."""
        out = [m.mode for m in self.modes if t0_s < m.t_s <= t1_s]
        before = [m.mode for m in self.modes if m.t_s <= t0_s]
        first = before[-1] if before else (self.modes[0].mode if self.modes and not out else None)
        return ([first] if first is not None else []) + out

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
    """Savitzky-Golay window in samples: odd, longer than ``polyorder + 1`` where it can be, at most ``n_max``."""
    w = int(round(n_wanted))
    w = max(w, polyorder + 2)
    w = min(w, n_max)
    if w % 2 == 0:
        w -= 1
    return w


def smoothed_derivative(values: np.ndarray, dt_s: float, window_s: float, polyorder: int) -> np.ndarray:
    """d/dt of a uniformly sampled signal by Savitzky-Golay over ``window_s`` (plain gradient if too short).

    Parameters
    ----------
    values : ndarray, shape (n,)
        Samples on a uniform time base [any unit].
    dt_s : float
        Sample interval [s].
    window_s : float
        Filter window [s], rounded to an odd sample count and capped at ``n``.
    polyorder : int
        Polynomial order of the filter.

    Returns
    -------
    ndarray, shape (n,)
        The derivative [unit of ``values`` per s].
    """
    w = _odd_window(window_s / dt_s, values.size, polyorder)
    if w <= polyorder:
        import numpy as np

        return np.gradient(values, dt_s)
    from scipy.signal import savgol_filter  # scipy.signal takes a second to import: only when used

    return savgol_filter(values, w, polyorder, deriv=1, delta=dt_s, mode="interp")


def vertical_speed(altitude_m: np.ndarray, dt_s: float, options: SegmentOptions) -> np.ndarray:
    """Vertical velocity, up positive [m/s], shape (n,): the smoothed derivative of ``altitude_m`` [m] sampled every ``dt_s`` [s]."""
    return smoothed_derivative(altitude_m, dt_s, options.smooth_s, options.polyorder)


def _cuts(log: FlightLog, climbing: np.ndarray, options: SegmentOptions) -> dict[int, list[str]]:
    """Sample index -> the rules that cut the log there: ``throttle`` and ``MODE A->B``."""
    import numpy as np

    cuts: dict[int, list[str]] = {int(i): ["throttle"] for i in np.flatnonzero(np.diff(climbing.astype(np.int8))) + 1}
    if options.split_on_mode and log.modes:
        t = log.data["time_s"].to_numpy()
        for prev, change in zip(log.modes[:-1], log.modes[1:]):
            i = int(np.searchsorted(t, change.t_s))  # the first sample in the new mode
            if 0 < i < t.size:
                cuts.setdefault(i, []).append(f"MODE {prev.mode}->{change.mode}")
    return cuts


def _split(log: FlightLog, options: SegmentOptions) -> tuple[list[Segment], list[SkippedSegment]]:
    """The log cut where the throttle crosses ``options.glide_throttle`` and where the flight mode
    changes; each stretch trimmed, kept or skipped."""
    import numpy as np

    d = log.data
    t = d["time_s"].to_numpy()
    thr = d["throttle"].to_numpy()
    dt = 1.0 / log.rate_hz
    climbing = thr > options.glide_throttle
    cuts = _cuts(log, climbing, options)
    edges = np.array(sorted(cuts), dtype=int)
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [t.size]])
    power = d["voltage_V"].to_numpy() * d["current_A"].to_numpy() if log.has_power else None
    segs: list[Segment] = []
    skipped: list[SkippedSegment] = []
    for i0, i1 in zip(starts, ends):
        mode = "climb" if climbing[i0] else "glide"
        why = {"flight_mode": "->".join(log.flight_modes_between(float(t[i0]), float(t[i1 - 1]))),
               "cut_start": " + ".join(cuts[i0]) if i0 in cuts else "log start",
               "cut_end": " + ".join(cuts[i1]) if i1 in cuts else "log end"}
        n_trim = int(round(min(options.trim_s / dt, float(t.size))))  # a trim longer than the log: no segment
        j0, j1 = i0 + n_trim, i1 - n_trim
        if j1 - j0 < 2 or (t[j1 - 1] - t[j0]) < options.min_segment_s:
            skipped.append(SkippedSegment(mode, float(t[i0]), float(t[i1 - 1]),
                                          f"shorter than {options.min_segment_s:g} s" +
                                          (f" after trimming {options.trim_s:g} s at each end" if n_trim else ""), **why))
            continue
        sl = slice(j0, j1)
        alt = d["altitude_m"].to_numpy()[sl]
        vx = d["ground_speed_m_s"].to_numpy()[sl]
        vh = vertical_speed(alt, dt, options)
        pitch = d["pitch_rad"].to_numpy()[sl]
        n0 = max(1, min(int(options.n_initial), (j1 - j0) // 10))
        segs.append(Segment(
            log_name=log.name, index=len(segs), mode=mode,
            t0_s=float(t[j0]), t1_s=float(t[j1 - 1]),
            pitch_rad=float(np.mean(pitch)), pitch_std_rad=float(np.std(pitch)),
            throttle=0.0 if mode == "glide" else float(np.mean(thr[sl])),
            t_s=t[sl].copy(), vx_m_s=vx.copy(), vh_m_s=vh, altitude_m=alt.copy(),
            vx0_m_s=float(np.mean(vx[:n0])), vh0_m_s=float(np.mean(vh[:n0])),
            power_W=float(np.mean(power[sl])) if power is not None else float("nan"), **why,
        ))
    return segs, skipped
