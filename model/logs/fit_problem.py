"""The least-squares problem behind :func:`model.logs.identify.fit`: what is compared, what is unknown.

What is compared, per segment (a :class:`Track`):

* the first channel: the GPS ground speed, or, when the logs carry ``airspeed_m_s``, the airspeed.
  Against the airspeed the coefficients see the air-relative motion itself, so no wind is needed;
* the vertical speed, the Savitzky-Golay derivative of the altitude.

Where the flight starts (``Track.start``):

* ``'switch'`` (the default, ``from_switch``): the segment runs from its mode switch, where the
  autopilot steps the pitch. The inertial velocity measured just before the switch is re-projected
  onto the new pitch, exactly what the planner does after every switch, and the model flies the
  transient that follows: a fast body-z relaxation (a few hundredths of a second) and the slower
  change of airspeed. That relaxation leaves a kink in the altitude which the log's Savitzky-Golay
  derivative smears over half a window; the model's altitude goes through the same filter, so both
  sides carry the same smear and nothing has to be trimmed. The horizontal speed before the switch is
  fitted (it starts at the measured one), the vertical one is held at the measurement (it only
  shapes the 0.03 s relaxation);
* ``'settled'``: the first segment of a log has no switch before it, and ``from_switch=False`` (the
  previous method) starts every segment after the trim: the body-x airspeed is fitted and the body-z
  velocity starts where the fast mode has settled;
* ``'measured'``: the seed's start, the mean of the first samples, nothing fitted.

What is unknown (:class:`Unknowns`): the coefficients, bounded to their physical signs (``Cd1``, the
drag at zero alpha, ``CL2``, ``CdL`` and ``F_N`` >= 0), the wind per log, one initial speed per
segment. A Gaussian prior on the coefficients (:class:`Prior`: the start set, with stated widths)
adds one residual per coefficient, so directions the logs do not determine stay at the prior instead
of wandering.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from model.flight.dynamics import (H_E, U_B, W_B, ModeConstants, body_from_air_velocity, ground_velocity,
                                   mode_constants, rhs)
from model.flight.integrate import FastIntegrator
from model.flight.params import AeroCoefficients, Params, Wind
from model.logs.flight_log import FlightLog, Segment, SegmentOptions, vertical_speed

__all__ = [
    "GLIDE_NAMES",
    "CLIMB_NAMES",
    "PRIOR_FRACTION",
    "PRIOR_FLOOR",
    "BEFORE_SWITCH_S",
    "Track",
    "Prior",
    "prior_widths",
    "build_tracks",
    "Unknowns",
    "Problem",
    "Flown",
    "settled_w",
]

GLIDE_NAMES: tuple[str, ...] = ("Cd1", "Cd2", "CL1", "CL2", "CdL")
CLIMB_NAMES: tuple[str, ...] = GLIDE_NAMES + ("F_N",)

# typical magnitudes: floors of the finite-difference steps
_SCALE = {"Cd1": 0.01, "Cd2": 0.1, "CL1": 0.1, "CL2": 0.1, "CdL": 1.0, "F_N": 1.0}
#: Coefficients whose physical sign is >= 0: the drag at zero alpha (where body and wind axes agree),
#: a lift that grows with alpha, an induced drag that damps, a thrust that pushes. The body-axis drag
#: ``Cd1 + Cd2 alpha`` may turn negative at larger alpha (the normal force tilts forward in body
#: axes); whether the set then adds energy is for the physical checks (:mod:`model.flight.checks`).
_NONNEGATIVE = ("Cd1", "CL2", "CdL", "F_N")
#: The prior's standard deviation of a coefficient: this fraction of its start value, at least
#: :data:`PRIOR_FLOOR` (so a start value near 0 still lets the logs move it).
PRIOR_FRACTION = 0.5
PRIOR_FLOOR: dict[str, float] = {"Cd1": 0.02, "Cd2": 0.2, "CL1": 0.2, "CL2": 0.3, "CdL": 10.0, "F_N": 2.0}
#: The ground speed before a switch is its mean over this much of the stretch before it, the
#: vertical speed the slope of a straight line through the altitude over twice as much [s].
BEFORE_SWITCH_S = 0.5
_FD_REL = 1e-4  # relative finite-difference step; the integrator's 1e-8 tolerance keeps its noise below 1e-4
_INTEGRATOR = FastIntegrator(rtol=1e-8, atol=1e-8)


def prior_widths(aero: AeroCoefficients, names: Sequence[str], scale: float = 1.0) -> np.ndarray:
    """Prior standard deviations of ``names`` around their values in ``aero``, shape (k,).

    ``max(PRIOR_FRACTION * |value|, PRIOR_FLOOR[name]) * scale`` in each coefficient's unit.
    """
    return np.array([max(PRIOR_FRACTION * abs(getattr(aero, n)), PRIOR_FLOOR[n]) * scale for n in names], dtype=float)


# --------------------------------------------------------------------------------------------------
# tracks: the segments as the fit compares them


@dataclass(frozen=True, eq=False)
class Track:
    """One segment as the fit compares it with the model.

    Attributes
    ----------
    segment : Segment
        The samples (from the mode switch when ``start == 'switch'``).
    log : int
        Index of its log among the fitted logs.
    dt_s : float
        Sample interval of the log's time base [s].
    airspeed_m_s : ndarray, shape (n,), or None
        Measured airspeed on the segment's samples: the first channel when given, else the ground speed.
    start : str
        'switch', 'settled' or 'measured' (see the module docstring).
    v0_m_s : (float, float)
        Measured ground velocity (horizontal, vertical) [m/s]: just before the switch for 'switch',
        the mean of the first samples otherwise.
    air0_m_s : float
        Measured airspeed at the same place [m/s]; NaN without an airspeed channel.
    filtered : bool
        The model's vertical speed goes through the log's Savitzky-Golay derivative.
    """

    segment: Segment
    log: int
    dt_s: float
    airspeed_m_s: np.ndarray | None
    start: str
    v0_m_s: tuple[float, float]
    air0_m_s: float
    filtered: bool

    @property
    def first_channel(self) -> np.ndarray:
        """The measured first channel, shape (n,) [m/s]."""
        return self.segment.vx_m_s if self.airspeed_m_s is None else self.airspeed_m_s

    @property
    def n(self) -> int:
        return self.segment.n_samples


def _index(log: FlightLog, t_s: float) -> int:
    """Row of ``log.data`` at time ``t_s`` (the time base is uniform from 0)."""
    return int(round(t_s * log.rate_hz))


def _stretch(log: FlightLog, seg: Segment, options: SegmentOptions) -> Segment:
    """``seg`` extended to the whole stretch of its mode (from the switch before it to the one after)."""
    full, _ = log.split(dataclasses.replace(options, trim_s=0.0))
    for f in full:
        if f.mode == seg.mode and f.t0_s <= seg.t0_s + 1e-9 and seg.t1_s <= f.t1_s + 1e-9:
            return dataclasses.replace(f, index=seg.index)
    return seg  # pragma: no cover - a trimmed segment always lies in its untrimmed stretch


def _before_switch(log: FlightLog, i0: int, options: SegmentOptions) -> tuple[float, float, float] | None:
    """Ground speed, vertical speed and airspeed just before the switch at row ``i0`` (None: no usable stretch)."""
    d = log.data
    full, skipped = log.split(dataclasses.replace(options, trim_s=0.0))
    # the stretch that ends at the switch, cut by the throttle or by a flight-mode change
    starts = [_index(log, s.t0_s) for s in list(full) + list(skipped) if _index(log, s.t1_s) == i0 - 1]
    p0 = starts[0] if starts else 0
    if i0 - p0 < 3:
        return None
    dt = 1.0 / log.rate_hz
    nb = max(1, min(int(round(BEFORE_SWITCH_S / dt)), (i0 - p0) // 2))
    gs = float(np.mean(d["ground_speed_m_s"].to_numpy()[i0 - nb : i0]))
    # the vertical speed from a straight line through the altitude over twice that span: the
    # Savitzky-Golay derivative at the end of a stretch is several times noisier
    nh = max(3, min(2 * nb, i0 - p0))
    t = np.arange(nh) * dt
    vh = float(np.polyfit(t, d["altitude_m"].to_numpy()[i0 - nh : i0], 1)[0])
    air = float(np.mean(d["airspeed_m_s"].to_numpy()[i0 - nb : i0])) if "airspeed_m_s" in d.columns else float("nan")
    return gs, vh, air


def build_tracks(logs: Sequence[FlightLog], seg_lists: Sequence[Sequence[Segment]], options: SegmentOptions,
                 from_switch: bool, fit_initial: bool, use_airspeed: bool) -> list[Track]:
    """The tracks of the given segments (one list per log), in order.

    ``seg_lists[i]`` are segments of ``logs[i]`` as :meth:`FlightLog.segments` gives them with
    ``options`` (trimmed); with ``from_switch`` each is extended back to its switch (and on to the
    next one), otherwise it is used as it is.
    """
    out: list[Track] = []
    for li, (log, segs) in enumerate(zip(logs, seg_lists)):
        dt = 1.0 / log.rate_hz
        air_all = log.data["airspeed_m_s"].to_numpy() if use_airspeed else None
        for seg in segs:
            start = "settled" if fit_initial else "measured"
            v0 = (seg.vx0_m_s, seg.vh0_m_s)
            if from_switch:
                seg = _stretch(log, seg, options)
                i0 = _index(log, seg.t0_s)
                before = _before_switch(log, i0, options) if i0 > 0 else None
                if before is not None:
                    start, v0 = "switch", before[:2]
                else:
                    start, v0 = "settled", (seg.vx0_m_s, seg.vh0_m_s)
            i0 = _index(log, seg.t0_s)
            air = None if air_all is None else air_all[i0 : i0 + seg.n_samples].copy()
            if air is None:
                air0 = float("nan")
            elif start == "switch":
                air0 = before[2]
            else:
                air0 = float(np.mean(air[: max(1, min(int(options.n_initial), seg.n_samples // 10))]))
            out.append(Track(segment=seg, log=li, dt_s=dt, airspeed_m_s=air, start=start, v0_m_s=(float(v0[0]), float(v0[1])),
                             air0_m_s=air0, filtered=from_switch))
    return out


# --------------------------------------------------------------------------------------------------
# unknowns


@dataclass(frozen=True)
class Prior:
    """A Gaussian prior on the fitted coefficients (in the order of the fit's names).

    Attributes
    ----------
    centre : ndarray, shape (k,)
        The prior mean: the start set's values.
    width : ndarray, shape (k,)
        Standard deviations, each in its coefficient's unit (:func:`prior_widths`).
    """

    centre: np.ndarray
    width: np.ndarray


class Unknowns:
    """What the fit changes: the layout of the vector x, its start, bounds and steps, and what it means.

    Layout of x: the coefficients ``names`` (bounded to their physical signs, :data:`_NONNEGATIVE`),
    then the wind per log when ``wind`` (x, or x and h), then one initial speed per track when
    ``fit_initial``: the horizontal speed just before the switch (ground speed, or airspeed on the
    airspeed channel) for a 'switch' track, the body-x airspeed for a 'settled' one.
    """

    def __init__(self, tracks: Sequence[Track], names: Sequence[str], base_aero: AeroCoefficients, wind: str | None,
                 fit_initial: bool, fixed_wind: Sequence[Wind], use_airspeed: bool):
        self.tracks = list(tracks)
        self.names = tuple(names)
        self.base_aero = base_aero
        self.wind = wind  # None, 'x' (horizontal wind per log) or 'xh' (both components)
        self.nwl = {None: 0, "x": 1, "xh": 2}[wind]
        self.fit_initial = fit_initial
        self.fixed_wind = list(fixed_wind)
        self.use_airspeed = use_airspeed
        self.k = len(self.names)
        self.nw = self.nwl * len(self.fixed_wind)
        self.ni = len(self.tracks) if fit_initial else 0
        self.n_params = self.k + self.nw + self.ni

    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """The fitted coefficients' values at ``x``, shape (k,)."""
        return x[: self.k]

    def x0(self) -> np.ndarray:
        """The start, shape (n_params,): ``base_aero``, ``fixed_wind``, each track's measured initial speed."""
        parts = [np.array([getattr(self.base_aero, n) for n in self.names], dtype=float)]
        if self.wind:
            parts.append(np.array([[w.x_m_s, w.h_m_s][: self.nwl] for w in self.fixed_wind], dtype=float).ravel())
        if self.fit_initial:
            parts.append(np.array([self.measured_speed(tr, self.fixed_wind[tr.log]) for tr in self.tracks], dtype=float))
        return np.concatenate(parts) if parts else np.zeros(0)

    def measured_speed(self, tr: Track, wind: Wind) -> float:
        """The initial unknown of ``tr`` as measured (what x0 starts from, and what is held without ``fit_initial``)."""
        vh_air = tr.v0_m_s[1] - wind.h_m_s
        if self.use_airspeed:
            hor_air = float(np.sqrt(max(tr.air0_m_s ** 2 - vh_air ** 2, 0.01)))
        else:
            hor_air = tr.v0_m_s[0] - wind.x_m_s
        if tr.start == "switch":
            return hor_air if self.use_airspeed else tr.v0_m_s[0]
        return float(body_from_air_velocity(hor_air, vh_air, tr.segment.pitch_rad)[0])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of x, each shape (n_params,)."""
        lo = np.full(self.n_params, -np.inf)
        for j, n in enumerate(self.names):
            if n in _NONNEGATIVE:
                lo[j] = 0.0
        lo[self.k + self.nw :] = 0.1  # a forward speed: the Robird flies forwards
        return lo, np.full(self.n_params, np.inf)

    def steps(self, x: np.ndarray) -> np.ndarray:
        """Finite-difference step of each unknown at ``x``, shape (n_params,): relative, with a floor."""
        floor = np.ones(self.n_params)
        floor[: self.k] = [_SCALE[n] for n in self.names]
        return _FD_REL * np.maximum(np.abs(x), floor)

    def affected(self, j: int) -> np.ndarray:
        """Tracks whose prediction depends on unknown j."""
        if j < self.k:
            return np.arange(len(self.tracks))
        if j < self.k + self.nw:
            return np.flatnonzero(np.array([tr.log for tr in self.tracks]) == (j - self.k) // self.nwl)
        return np.array([j - self.k - self.nw])

    def unpack(self, x: np.ndarray) -> tuple[AeroCoefficients, list[Wind], np.ndarray | None]:
        """Coefficients, wind per log, and the fitted initial speed per track (None if not fitted)."""
        c = self.coefficients(x)
        aero = dataclasses.replace(self.base_aero, **{n: float(v) for n, v in zip(self.names, c)})
        if self.wind:
            w = x[self.k : self.k + self.nw].reshape(-1, self.nwl)
            winds = [Wind(float(row[0]), float(row[1]) if self.nwl == 2 else fw.h_m_s) for row, fw in zip(w, self.fixed_wind)]
        else:
            winds = self.fixed_wind
        return aero, winds, (x[self.k + self.nw :] if self.fit_initial else None)

    def active_bounds(self, x: np.ndarray) -> list[str]:
        """The coefficients sitting on their bound (0) at ``x``."""
        lo, _ = self.bounds()
        return [n for j, n in enumerate(self.names) if np.isfinite(lo[j]) and x[j] <= lo[j] + 1e-9]


# --------------------------------------------------------------------------------------------------
# the problem


class Flown(NamedTuple):
    """The model's flight of one track at its samples, each shape (n,)."""

    alpha_rad: np.ndarray  # angle of attack [rad]
    airspeed_m_s: np.ndarray  # airspeed [m/s]
    vx_m_s: np.ndarray  # horizontal ground velocity [m/s]
    vh_m_s: np.ndarray  # vertical ground velocity, instantaneous (not filtered) [m/s]


class _Batch(NamedTuple):
    """Integrator runs, one per (parameter vector b, track s)."""

    constants: ModeConstants
    y0: np.ndarray  # shape (4, n_runs)
    t_max_s: np.ndarray  # shape (n_runs,)
    owner: list[tuple[int, int]]  # (b, s) of each run


class _AtX(NamedTuple):
    """Everything one evaluation at x gives, kept for the calls that follow at the same x."""

    key: bytes
    pred: np.ndarray  # shape (n_res,), predicted channels
    status: np.ndarray  # shape (n_tracks,), RunStatus
    start_v: list[tuple[float, float]]  # per track, the model's initial ground velocity (vx0, vh0) [m/s]
    flown: list["Flown"]  # per track, the model's flight at the samples


class Problem:
    """Tracks of one mode from several logs: weighted predicted-minus-measured channels, a prior, a Jacobian.

    Residuals: per track its first channel then its vertical speed, each multiplied by its weight
    (:meth:`set_weights`; 1 until set), then, with a prior, ``(c - centre) / width`` per coefficient.
    Every prediction, and every perturbed column of the Jacobian, is one batch of the fast integrator.
    """

    def __init__(self, tracks: Sequence[Track], n_logs: int, mode: str, params: Params, names: Sequence[str],
                 wind: str | None, fit_initial: bool, options: SegmentOptions, prior: Prior | None = None,
                 use_airspeed: bool = False, fixed_wind: Sequence[Wind] | None = None):
        self.mode = mode
        self.params = params
        self.options = options
        self.tracks = list(tracks)
        self.use_airspeed = use_airspeed
        winds = [params.wind] * n_logs if fixed_wind is None else list(fixed_wind)
        self.unknowns = Unknowns(self.tracks, names, params.aero(mode), wind, fit_initial, winds, use_airspeed)
        self.prior = prior
        sizes = np.array([tr.n for tr in self.tracks], dtype=int)
        self.row0 = np.concatenate([[0], np.cumsum(2 * sizes)]).astype(int)
        self.data = np.concatenate([np.concatenate([tr.first_channel, tr.segment.vh_m_s]) for tr in self.tracks])
        self.n_res = int(self.row0[-1])
        self.weights = np.ones(self.n_res)
        self._at: _AtX | None = None

    @property
    def segs(self) -> list[Segment]:
        return [tr.segment for tr in self.tracks]

    @property
    def seg_log(self) -> np.ndarray:
        return np.array([tr.log for tr in self.tracks], dtype=int)

    def set_weights(self, per_block: Sequence[float]) -> None:
        """Weights of the residual blocks (:meth:`blocks` order), each 1 / (its noise level) [s/m]."""
        w = np.empty(self.n_res)
        for (a, b), v in zip(self.blocks(), per_block):
            w[a:b] = v
        self.weights = w
        self._at = None

    def blocks(self) -> list[tuple[int, int]]:
        """Row ranges of the data residuals, one per track and channel."""
        out = []
        for s, tr in enumerate(self.tracks):
            a = int(self.row0[s])
            out += [(a, a + tr.n), (a + tr.n, a + 2 * tr.n)]
        return out

    # ---- simulation
    def _initial(self, tr: Track, wind: Wind, s: float | None) -> tuple[float, float]:
        """Initial body velocities (u_b, w_b) of track ``tr`` (w_b NaN: settle it) for fitted speed ``s``."""
        pitch = tr.segment.pitch_rad
        if s is None:
            s = self.unknowns.measured_speed(tr, wind)
        if tr.start == "switch":
            hor_air = s if self.use_airspeed else s - wind.x_m_s
            u, w = body_from_air_velocity(hor_air, tr.v0_m_s[1] - wind.h_m_s, pitch)
            return float(u), float(w)
        if tr.start == "settled":
            return float(s), float("nan")
        vh_air = tr.v0_m_s[1] - wind.h_m_s  # 'measured': the seed's start, the fast mode not settled
        hor_air = np.sqrt(max(tr.air0_m_s ** 2 - vh_air ** 2, 0.01)) if self.use_airspeed else tr.v0_m_s[0] - wind.x_m_s
        u, w = body_from_air_velocity(hor_air, vh_air, pitch)
        return float(u), float(w)

    def _batch(self, xs: Sequence[np.ndarray], sets: Sequence[np.ndarray]) -> _Batch | None:
        consts: list[ModeConstants] = []
        u0, w0, t_max = [], [], []
        owner: list[tuple[int, int]] = []
        for b, (x, idx) in enumerate(zip(xs, sets)):
            aero, winds, s_fit = self.unknowns.unpack(x)
            for s in idx:
                tr = self.tracks[s]
                w = winds[tr.log]
                p = dataclasses.replace(self.params, wind=w)
                consts.append(mode_constants(p, self.mode, np.array([tr.segment.pitch_rad]), np.array([tr.segment.throttle]),
                                             aero=aero))
                u, ww = self._initial(tr, w, None if s_fit is None else float(s_fit[s]))
                u0.append(u)
                w0.append(ww)
                t_max.append(tr.segment.duration_s)
                owner.append((b, int(s)))
        if not owner:
            return None
        c = ModeConstants.concat(consts)
        u0 = np.array(u0, dtype=float)
        w0 = np.array(w0, dtype=float)
        todo = np.isnan(w0)
        if todo.any():
            w0[todo] = settled_w(u0[todo], c.take(np.flatnonzero(todo)))
        y0 = np.stack([u0, w0, np.zeros_like(u0), np.zeros_like(u0)])
        return _Batch(c, y0, np.array(t_max), owner)

    def predict(self, xs: Sequence[np.ndarray], sets: Sequence[np.ndarray], flown: bool = False):
        """Predicted channels of the given tracks for each parameter vector, in one integrator batch.

        Returns per parameter vector: {track: prediction (2n,)}, {track: run status}, {track: initial
        ground velocity (vx0, vh0)}, and with ``flown`` {track: :class:`Flown`}.
        """
        preds: list[dict[int, np.ndarray]] = [dict() for _ in xs]
        status: list[dict[int, int]] = [dict() for _ in xs]
        start_v: list[dict[int, tuple[float, float]]] = [dict() for _ in xs]
        states: list[dict[int, Flown]] = [dict() for _ in xs]
        batch = self._batch(xs, sets)
        if batch is None:
            return preds, status, start_v, states
        c, y0, owner = batch.constants, batch.y0, batch.owner
        gx, gh = ground_velocity(y0, c)
        sol = _INTEGRATOR.solve(y0, c, batch.t_max_s)
        times = np.concatenate([self.tracks[s].segment.t_s - self.tracks[s].segment.t0_s for _, s in owner])
        runs = np.concatenate([np.full(self.tracks[s].n, r) for r, (_, s) in enumerate(owner)])
        ys = sol.state_at(times, runs)
        vx, vh = ground_velocity(ys, c.take(runs))
        air = np.hypot(ys[U_B], ys[W_B])
        first = air if self.use_airspeed else vx
        start = 0
        for r, (b, s) in enumerate(owner):
            tr = self.tracks[s]
            n = tr.n
            sl = slice(start, start + n)
            v = vertical_speed(ys[H_E][sl], tr.dt_s, self.options) if tr.filtered else vh[sl]
            preds[b][s] = np.concatenate([first[sl], v])
            status[b][s] = int(sol.status[r])
            start_v[b][s] = (float(gx[r]), float(gh[r]))
            if flown:
                states[b][s] = Flown(np.arctan2(ys[W_B][sl], ys[U_B][sl]), air[sl].copy(), vx[sl].copy(), vh[sl].copy())
            start += n
        return preds, status, start_v, states

    # ---- residuals and their Jacobian
    def _evaluate(self, x: np.ndarray) -> _AtX:
        key = x.tobytes()
        if self._at is not None and self._at.key == key:
            return self._at
        everything = np.arange(len(self.tracks))
        preds, status, start_v, states = self.predict([x], [everything], flown=True)
        n = len(self.tracks)
        pred = np.concatenate([preds[0][s] for s in range(n)]) if n else np.zeros(0)
        self._at = _AtX(key, pred, np.array([status[0][s] for s in range(n)]), [start_v[0][s] for s in range(n)],
                        [states[0][s] for s in range(n)])
        return self._at

    def data_residuals(self, x: np.ndarray) -> np.ndarray:
        """Predicted minus measured channels, unweighted, shape (n_res,) [m/s]."""
        return self._evaluate(x).pred - self.data

    def _prior_residuals(self, x: np.ndarray) -> np.ndarray:
        if self.prior is None:
            return np.zeros(0)
        return (self.unknowns.coefficients(x) - self.prior.centre) / self.prior.width

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """Weighted data residuals, then the prior's, shape (n_res [+ k],)."""
        return np.concatenate([self.data_residuals(x) * self.weights, self._prior_residuals(x)])

    def status(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x).status

    def initial_velocity(self, x: np.ndarray) -> list[tuple[float, float]]:
        """Initial ground velocity (vx0, vh0) of each track's model flight [m/s]."""
        return self._evaluate(x).start_v

    def flown(self, x: np.ndarray) -> list[Flown]:
        """Per track, the model's flight at the samples (angle of attack, airspeed, ground velocity)."""
        return self._evaluate(x).flown

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Of :meth:`residuals`, shape (n_res [+ k], n_params): forward differences for the data, exact for the prior."""
        r0 = self.data_residuals(x)
        unknowns = self.unknowns
        h = unknowns.steps(x)
        xs, sets = [], []
        for j in range(unknowns.n_params):
            xj = x.copy()
            xj[j] += h[j]
            xs.append(xj)
            sets.append(unknowns.affected(j))
        preds, _, _, _ = self.predict(xs, sets)
        J = np.zeros((self.n_res, unknowns.n_params))
        for j in range(unknowns.n_params):
            for s, pred in preds[j].items():
                a, b = self.row0[s], self.row0[s + 1]
                J[a:b, j] = (pred - self.data[a:b] - r0[a:b]) / h[j]
        J *= self.weights[:, None]
        if self.prior is not None:
            Jp = np.zeros((unknowns.k, unknowns.n_params))
            Jp[:, : unknowns.k] = np.diag(1.0 / self.prior.width)
            J = np.vstack([J, Jp])
        return J


def settled_w(u: np.ndarray, c: ModeConstants, n_iter: int = 60) -> np.ndarray:
    """Body-z velocities w at which dw_b/dt = 0 for body-x airspeeds ``u`` (shape (N,)), by bisection.

    ``dw_b/dt`` falls monotonically in w for CL2 >= 0 and CdL >= 0; where no root lies within
    |alpha| < 45 deg, the end with the smaller derivative is kept.
    """
    zero = np.zeros_like(u)

    def f(w):
        return rhs(np.stack([u, w, zero, zero]), c)[W_B]  # dw_b/dt, eq 3.4

    lo, hi = -np.abs(u), np.abs(u)
    flo, fhi = f(lo), f(hi)
    bracket = np.sign(flo) != np.sign(fhi)
    ends = np.where(np.abs(flo) < np.abs(fhi), lo, hi)
    for _ in range(n_iter):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        left = np.sign(fm) == np.sign(flo)
        lo, flo = np.where(left, mid, lo), np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    return np.where(bracket, 0.5 * (lo + hi), ends)
