"""Steady flight at a held pitch: equilibria of eqs 3.3-3.4, best glide, steepest glide, best climb.

At an equilibrium ``du_b/dt = dw_b/dt = 0``. Writing ``w_b = u_b tan(alpha)``, the body-z balance gives
``u_b^2 = g cos(theta) / (k D(alpha))`` with ``D = CL1 + CL2 alpha + CdL tan(alpha)|tan(alpha)|`` (which
must be positive), and substituting into the body-x balance leaves one equation in alpha, written
without the pole at D = 0 (near which the seed's climb set has its steady states)::

    (Cd1 + Cd2 alpha) g cos(theta) = D(alpha) (F throttle / m - g sin(theta))

It is solved by a scan over alpha in (-pi/2, stall) and bisection, vectorised over pitches; of several
roots the stable one (negative trace, positive determinant of the 2x2 Jacobian) with the smallest
|alpha| is kept.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from model.flight.dynamics import ModeConstants, ground_velocity, jacobian_uw, mode_constants
from model.flight.params import Params

__all__ = ["SteadyState", "equilibria", "all_equilibria", "solve_equilibrium", "steady_state", "SlopeOptimum", "best_glide", "steepest_glide", "best_climb"]



@dataclass(frozen=True)
class SteadyState:
    """Equilibria at N pitches, arrays of shape (N,); NaN where none exists.

    Attributes
    ----------
    pitch_rad, throttle : the held pitch [rad] and throttle [-]
    u_b, w_b : body airspeeds [m/s]
    alpha_rad : angle of attack [rad]
    vx, vh : ground velocity [m/s] (wind included)
    slope : vh / vx, the ground path slope [-] (negative when descending)
    exists : an equilibrium with u_b > 0 below the stall angle exists
    stable : and it is stable
    """

    pitch_rad: np.ndarray
    throttle: np.ndarray
    u_b: np.ndarray
    w_b: np.ndarray
    alpha_rad: np.ndarray
    vx: np.ndarray
    vh: np.ndarray
    slope: np.ndarray
    exists: np.ndarray
    stable: np.ndarray

    @property
    def airspeed_m_s(self) -> np.ndarray:
        return np.hypot(self.u_b, self.w_b)


def _all_roots(c: ModeConstants, n_scan: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every equilibrium of every candidate: (candidate index, alpha, u_b, w_b, stable), each shape (R,).

    Roots are bracketed by a scan over alpha in (-pi/2, min(1, stall)) and refined; a root lying on a
    scan node is bracketed twice and kept once. Compiled (:mod:`model.flight.steady_kernels`, a few
    times faster) once the process has the integrator's kernels loaded, as every fast plan does
    before its steady searches (:func:`model.planning.planner.plan`); before that in numpy
    (:func:`_all_roots_numpy`), so that a process that only checks a set (``robird params --check``)
    does not pay numba's start-up, about a second, for ten milliseconds of scans.
    """
    if "model.flight.kernels" not in sys.modules:
        return _all_roots_numpy(c, n_scan)
    from model.flight import steady_kernels

    def col(x: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(x, dtype=float)

    return steady_kernels.steady_roots(col(c.ax0), col(c.az0), col(c.kd1), col(c.kd2), col(c.kl1), col(c.kl2), col(c.kdl),
                                       col(c.stall_alpha), int(n_scan))


def _all_roots_numpy(c: ModeConstants, n_scan: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_all_roots` in numpy, vectorised over the candidates (roots in no particular order).

    The same brackets as the compiled scan, each bisected 60 times (the same roots to ~1e-16 rad).
    """
    n = c.size
    alpha = np.linspace(-np.pi / 2 + 1e-3, 1.0, n_scan)[:, None] * np.ones((1, n))
    alpha = np.minimum(alpha, c.stall_alpha[None, :])  # scan up to each candidate's stall angle

    def drag_lift(a, cc):
        ta = np.tan(a)
        return cc.kd1 + cc.kd2 * a, cc.kl1 + cc.kl2 * a + cc.kdl * ta * np.abs(ta)

    def residual(a, cc):
        # body-x balance times g cos(theta) minus body-z balance times the along-body force: free of
        # the pole at D = 0 where the climb set's steady speeds run away
        cd, d = drag_lift(a, cc)
        return cd * cc.az0 - d * cc.ax0

    r = residual(alpha, c)  # (n_scan, N)
    sign_change = (np.sign(r[:-1]) * np.sign(r[1:]) <= 0) & (alpha[1:] > alpha[:-1])
    ri, ci = np.nonzero(sign_change)
    empty = np.zeros(0)
    if not ri.size:
        return np.zeros(0, dtype=int), empty, empty, empty, np.zeros(0, dtype=bool)
    lo = alpha[ri, ci].copy()
    hi = alpha[ri + 1, ci].copy()
    sub = c.take(ci)
    flo = r[ri, ci]
    for _ in range(60):  # bisection of every bracket of every candidate at once
        mid = 0.5 * (lo + hi)
        fm = residual(mid, sub)
        left = np.sign(fm) == np.sign(flo)
        lo = np.where(left, mid, lo)
        flo = np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    a = 0.5 * (lo + hi)
    _, d = drag_lift(a, sub)
    valid = (d > 0) & (sub.az0 > 0)  # u_b^2 = g cos(theta) / (k D) needs D > 0
    if valid.any():
        # a root on a scan node is bracketed by both intervals beside it: keep one of the twins
        dup = np.zeros(a.size, dtype=bool)
        order = np.lexsort((a, ci))
        same = (ci[order][1:] == ci[order][:-1]) & (np.abs(np.diff(a[order])) < 1e-9)
        dup[order[1:][same]] = True
        valid &= ~dup
    keep = np.nonzero(valid)[0]
    a, ci, d, sub = a[keep], ci[keep], d[keep], sub.take(keep)
    u = np.sqrt(sub.az0 / d)
    w = u * np.tan(a)
    j_uu, j_uw, j_wu, j_ww = jacobian_uw(np.stack([u, w, 0 * u, 0 * u]), sub)
    stable = (j_uu + j_ww < 0) & (j_uu * j_ww - j_uw * j_wu > 0)
    return ci, a, u, w, stable


def equilibria(c: ModeConstants, n_scan: int = 801) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Equilibrium (alpha, u_b, w_b, stable) of each candidate of ``c``; NaN where none exists.

    Works on the k-scaled constants of :class:`~model.flight.dynamics.ModeConstants`, so any batch
    (sensitivity variants, fitted sets) can be solved at once.
    """
    n = c.size
    out_alpha = np.full(n, np.nan)
    out_u = np.full(n, np.nan)
    out_w = np.full(n, np.nan)
    out_stable = np.zeros(n, dtype=bool)
    ci, a, u, w, stable = _all_roots(c, n_scan)
    if ci.size:
        # preference: stable first, then the smallest |alpha|
        score = np.where(stable, 0.0, 10.0) + np.abs(a)
        order = np.lexsort((score, ci))
        first = np.ones(order.size, dtype=bool)
        first[1:] = ci[order][1:] != ci[order][:-1]
        pick = order[first]
        out_alpha[ci[pick]] = a[pick]
        out_u[ci[pick]] = u[pick]
        out_w[ci[pick]] = w[pick]
        out_stable[ci[pick]] = stable[pick]
    return out_alpha, out_u, out_w, out_stable


def all_equilibria(c: ModeConstants, n_scan: int = 801) -> list[list[tuple[float, float, float, bool]]]:
    """Every equilibrium of each candidate of ``c``: per candidate a list of ``(alpha_rad, u_b, w_b, stable)``
    in increasing alpha (empty where none exists). :func:`equilibria` keeps one of them per candidate."""
    ci, a, u, w, stable = _all_roots(c, n_scan)
    order = np.lexsort((a, ci))
    ci = ci[order]
    roots = list(zip(a[order].tolist(), u[order].tolist(), w[order].tolist(), stable[order].tolist()))
    # each candidate's roots are a contiguous run of the sorted ones
    bounds = np.searchsorted(ci, np.arange(c.size + 1)).tolist()
    return [roots[bounds[i]:bounds[i + 1]] for i in range(c.size)]


def solve_equilibrium(c: ModeConstants) -> tuple[float, float] | None:
    """The stable equilibrium (u_b, w_b) of a single candidate, or None."""
    a, u, w, stable = equilibria(c.take(np.array([0])))
    if not (stable[0] and np.isfinite(u[0]) and u[0] > 0):
        return None
    return float(u[0]), float(w[0])


def steady_state(params: Params, mode: str, pitch_rad, throttle=0.0, n_scan: int = 801) -> SteadyState:
    """Equilibria of ``mode`` at the given pitches (and throttles for the climb).

    Parameters
    ----------
    params : Params
    mode : {'glide', 'climb'}
    pitch_rad : array_like, shape (N,)
        Pitch [rad], |pitch| < pi/2.
    throttle : array_like, shape (N,) or scalar
        Throttle [-] (ignored while gliding).
    n_scan : int
        Points of the alpha scan that brackets the roots.
    """
    c = mode_constants(params, mode, pitch_rad, throttle)
    a, u, w, stable = equilibria(c, n_scan)
    n = c.size
    exists = np.isfinite(a) & (u > 0)
    y = np.stack([u, w, np.zeros(n), np.zeros(n)])
    vx, vh = ground_velocity(y, c)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(exists & (vx > 0), vh / vx, np.nan)
    thr = np.zeros(n) if mode == "glide" else np.broadcast_to(np.asarray(throttle, dtype=float), (n,)).copy()
    return SteadyState(pitch_rad=c.pitch_rad, throttle=thr, u_b=u, w_b=w, alpha_rad=a, vx=vx, vh=vh, slope=slope,
                       exists=exists, stable=stable & exists)


@dataclass(frozen=True)
class SlopeOptimum:
    """The pitch giving an extreme steady ground slope, and that flight.

    Attributes
    ----------
    pitch_rad : float
        Pitch [rad]; NaN when no steady flight exists in the pitch range.
    slope : float
        Ground path slope dh/dx [-].
    airspeed_m_s : float
        Steady airspeed [m/s].
    vx_m_s, vh_m_s : float
        Steady ground velocity [m/s].
    """

    pitch_rad: float
    slope: float
    airspeed_m_s: float
    vx_m_s: float
    vh_m_s: float

    @property
    def exists(self) -> bool:
        return bool(np.isfinite(self.pitch_rad))

    @property
    def glide_ratio(self) -> float:
        """Distance over height lost, -1/slope, for descending flight."""
        return float(-1.0 / self.slope) if self.slope < 0 else float("inf")


def _optimise_slope(params: Params, mode: str, throttle: float, pitch_range: tuple[float, float], sign: float) -> SlopeOptimum:
    """Extreme steady slope over the pitch range: a 161-point scan, then three zooms of 21 points.

    Each zoom spans the neighbours of the best point so far, so the pitch is resolved to ~1e-6 rad in
    four vectorised calls (a scalar optimiser needs ~25 sequential ones).
    """
    lo, hi = pitch_range
    grid = np.linspace(lo, hi, 161)
    best_p, best_score, best = float("nan"), -np.inf, None
    for _ in range(4):
        ss = steady_state(params, mode, grid, throttle)
        ok = ss.stable & np.isfinite(ss.slope)
        if not ok.any():
            break
        score = np.where(ok, sign * ss.slope, -np.inf)
        i = int(np.argmax(score))
        if score[i] >= best_score:
            best_p, best_score = float(grid[i]), float(score[i])
            # the flight at the best pitch, kept rather than solved again
            best = (float(ss.slope[i]), float(ss.airspeed_m_s[i]), float(ss.vx[i]), float(ss.vh[i]))
        a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        if b <= a:
            break
        grid = np.linspace(a, b, 21)
    if best is None:
        nan = float("nan")
        return SlopeOptimum(nan, nan, nan, nan, nan)
    return SlopeOptimum(best_p, *best)


# The searches depend only on part of the parameters: cache them on that part, so a change of the
# climb set does not repeat the glide searches (and vice versa) while a user drags a slider.


@lru_cache(maxsize=256)
def _glide_search(airframe, glide, wind, limits, pitch_range: tuple[float, float], sign: float) -> SlopeOptimum:
    return _optimise_slope(Params(airframe=airframe, glide=glide, wind=wind, limits=limits), "glide", 0.0, pitch_range, sign)


@lru_cache(maxsize=256)
def _climb_search(airframe, climb, wind, limits, throttle: float, pitch_range: tuple[float, float]) -> SlopeOptimum:
    return _optimise_slope(Params(airframe=airframe, climb=climb, wind=wind, limits=limits), "climb", throttle, pitch_range, 1.0)


def best_glide(params: Params, pitch_range: tuple[float, float] = (-0.4, 0.4)) -> SlopeOptimum:
    """The glide pitch in ``pitch_range`` with the best ground glide ratio (least steep steady descent).

    With wind the ratio is over the ground, so the best pitch moves (faster into a headwind).
    """
    return _glide_search(params.airframe, params.glide, params.wind, params.limits, tuple(pitch_range), +1.0)


def steepest_glide(params: Params, pitch_range: tuple[float, float] = (-0.4, 0.4)) -> SlopeOptimum:
    """The glide pitch in ``pitch_range`` with the steepest steady descent."""
    return _glide_search(params.airframe, params.glide, params.wind, params.limits, tuple(pitch_range), -1.0)


def best_climb(params: Params, throttle: float = 1.0, pitch_range: tuple[float, float] = (-0.4, 0.4)) -> SlopeOptimum:
    """The climb pitch in ``pitch_range`` with the steepest steady climb at ``throttle``."""
    return _climb_search(params.airframe, params.climb, params.wind, params.limits, float(throttle), tuple(pitch_range))
