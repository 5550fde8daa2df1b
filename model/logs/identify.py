"""System identification: fitting the glide or climb coefficient set to flight logs (seed section 3.1).

As the seed did with ``lsqcurvefit``, the model is simulated on every segment of the mode from the
segment's initial condition at its mean pitch and throttle, and the coefficients are changed to match
the measured inertial velocities (GPS ground speed and the differentiated altitude) by
:func:`scipy.optimize.least_squares`. Beyond the seed:

* the initial airspeed of every segment is fitted too by default (``fit_initial``; the seed held the
  initial velocity at the mean of the first 100 samples, which lags behind a segment that starts in
  a transient);
* ``wind=True`` adds a constant horizontal wind per log as an unknown (``wind='xh'`` a vertical one
  too): the seed blamed its mismatches on unmeasured wind (section 3.2.1);
* every estimate has a standard error from the Jacobian. The samples of an interpolated, smoothed log
  are not independent (GPS fixes repeated, the Savitzky-Golay window, flapping), so the covariance is
  the sandwich ``A^-1 B A^-1`` with ``A = J^T J`` and ``B`` the Newey-West (Bartlett) sum of the
  residual-weighted Jacobian rows over lags up to the residuals' correlation length, per segment and
  velocity; with white residuals it reduces to ``s^2 (J^T J)^-1``;
* the cross table of Tables 3.1/3.2: coefficients fitted on each log alone, and jointly on all,
  evaluated on every log (with that log's own initial state, and wind in a wind fit, re-estimated).

All segments and all finite-difference columns of the Jacobian are integrated in one batch of the
fast integrator per evaluation.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Iterable, NamedTuple, Sequence

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from model.flight.dynamics import W_B, ModeConstants, body_from_air_velocity, ground_velocity, mode_constants, rhs
from model.flight.integrate import FastIntegrator, RunStatus
from model.logs.flight_log import FlightLog, Segment, SegmentOptions
from model.flight.params import AeroCoefficients, Params, Wind, validate_params
from model.flight.power import PowerModel, make_power_model

__all__ = [
    "GLIDE_NAMES",
    "CLIMB_NAMES",
    "CrossTable",
    "Evaluation",
    "FitResult",
    "fit",
    "evaluate",
    "simulate_segment",
    "power_table",
    "fit_power",
]

GLIDE_NAMES: tuple[str, ...] = ("Cd1", "Cd2", "CL1", "CL2", "CdL")
CLIMB_NAMES: tuple[str, ...] = GLIDE_NAMES + ("F_N",)

# typical magnitudes: floors of the finite-difference steps
_SCALE = {"Cd1": 0.01, "Cd2": 0.1, "CL1": 0.1, "CL2": 0.1, "CdL": 1.0, "F_N": 1.0}
_LOWER = {"CdL": 0.0, "F_N": 0.0}
_FD_REL = 1e-4  # relative finite-difference step; the integrator's 1e-8 tolerance keeps its noise below 1e-4
_INTEGRATOR = FastIntegrator(rtol=1e-8, atol=1e-8)
_VEL = ("vx_m_s", "vh_m_s")


def _mode_names(mode: str) -> tuple[str, ...]:
    if mode == "glide":
        return GLIDE_NAMES
    if mode == "climb":
        return CLIMB_NAMES
    raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")


# --------------------------------------------------------------------------------------------------
# the least-squares problem


class _Unknowns:
    """What the fit changes: the layout of the vector x, its start, bounds and steps, and what it means.

    Layout of x: free coefficients (``names``), then the wind per log when ``wind`` (x, or x and h),
    then the initial body-x airspeed u_b per segment when ``fit_initial``; the initial body-z velocity
    is then the one at which the fast body-z mode has settled (its time constant is a few hundredths
    of a second, so it has after the trimmed start of a segment), which keeps a free initial w_b from
    fitting the noise of the first samples through that fast mode.
    """

    def __init__(self, segs: Sequence[Segment], seg_log: np.ndarray, names: Sequence[str], base_aero: AeroCoefficients,
                 wind: str | None, fit_initial: bool, fixed_wind: Sequence[Wind]):
        self.segs = segs
        self.seg_log = seg_log  # shape (n_segments,), the log of each segment
        self.names = tuple(names)
        self.base_aero = base_aero
        self.wind = wind  # None, 'x' (horizontal wind per log) or 'xh' (both components)
        self.nwl = {None: 0, "x": 1, "xh": 2}[wind]  # wind unknowns per log
        self.fit_initial = fit_initial
        self.fixed_wind = list(fixed_wind)  # per log: start of the fitted wind components, value of the others
        self.k = len(self.names)
        self.nw = self.nwl * len(self.fixed_wind)
        self.ni = len(self.segs) if fit_initial else 0
        self.n_params = self.k + self.nw + self.ni

    def x0(self) -> np.ndarray:
        """The start, shape (n_params,): ``base_aero``, ``fixed_wind``, each segment's mean initial airspeed."""
        parts = [np.array([getattr(self.base_aero, n) for n in self.names], dtype=float)]
        if self.wind:
            parts.append(np.array([[w.x_m_s, w.h_m_s][: self.nwl] for w in self.fixed_wind], dtype=float).ravel())
        if self.fit_initial:
            # the body-x airspeed of the segment's mean initial velocity
            u0 = [body_from_air_velocity(s.vx0_m_s - self.fixed_wind[lg].x_m_s, s.vh0_m_s - self.fixed_wind[lg].h_m_s,
                                         s.pitch_rad)[0] for s, lg in zip(self.segs, self.seg_log)]
            parts.append(np.asarray(u0, dtype=float))
        return np.concatenate(parts)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of x, each shape (n_params,)."""
        lo = np.full(self.n_params, -np.inf)
        for j, n in enumerate(self.names):
            lo[j] = _LOWER.get(n, -np.inf)
        lo[self.k + self.nw :] = 0.1  # a body-x airspeed: the Robird flies forwards
        return lo, np.full(self.n_params, np.inf)

    def steps(self, x: np.ndarray) -> np.ndarray:
        """Finite-difference step of each unknown at ``x``, shape (n_params,): relative, with a floor per coefficient."""
        floor = np.ones(self.n_params)
        floor[: self.k] = [_SCALE[n] for n in self.names]
        return _FD_REL * np.maximum(np.abs(x), floor)

    def affected(self, j: int) -> np.ndarray:
        """Segments whose prediction depends on parameter j."""
        if j < self.k:
            return np.arange(len(self.segs))
        if j < self.k + self.nw:
            return np.flatnonzero(self.seg_log == (j - self.k) // self.nwl)
        return np.array([j - self.k - self.nw])

    def unpack(self, x: np.ndarray) -> tuple[AeroCoefficients, list[Wind], np.ndarray | None]:
        """Coefficients, wind per log, and the fitted initial u_b per segment (None if not fitted)."""
        aero = dataclasses.replace(self.base_aero, **{n: float(v) for n, v in zip(self.names, x[: self.k])})
        if self.wind:
            w = x[self.k : self.k + self.nw].reshape(-1, self.nwl)
            winds = [Wind(float(row[0]), float(row[1]) if self.nwl == 2 else fw.h_m_s) for row, fw in zip(w, self.fixed_wind)]
        else:
            winds = self.fixed_wind
        return aero, winds, (x[self.k + self.nw :] if self.fit_initial else None)


class _Batch(NamedTuple):
    """Integrator runs, one per (parameter vector b, segment s)."""

    constants: ModeConstants  # of all runs
    y0: np.ndarray  # shape (4, n_runs), initial state
    t_max_s: np.ndarray  # shape (n_runs,), the segment's duration [s]
    owner: list[tuple[int, int]]  # (b, s) of each run


class _AtX(NamedTuple):
    """Everything one evaluation at x gives, kept for the calls that follow at the same x."""

    key: bytes
    residuals: np.ndarray  # shape (n_res,)
    status: np.ndarray  # shape (n_segments,), RunStatus
    start_v: list[tuple[float, float]]  # per segment, initial ground velocity (vx0, vh0) [m/s]


class _Problem:
    """Segments of one mode from several logs: predicted minus measured velocities, and their Jacobian.

    The vector x is laid out and interpreted by :attr:`unknowns` (:class:`_Unknowns`). Residuals: per
    segment, its vx then its vh samples. Every prediction, and every perturbed column of the
    Jacobian, is one batch of the fast integrator.
    """

    def __init__(self, seg_lists: Sequence[Sequence[Segment]], mode: str, params: Params, names: Sequence[str],
                 base_aero: AeroCoefficients, wind: str | None, fit_initial: bool,
                 initial: Sequence[tuple[float, float]] | None = None):
        self.mode = mode
        self.params = params
        self.segs = [s for segs in seg_lists for s in segs]
        self.seg_log = np.array([i for i, segs in enumerate(seg_lists) for _ in segs], dtype=int)
        self.unknowns = _Unknowns(self.segs, self.seg_log, names, base_aero, wind, fit_initial,
                                  [params.wind] * len(seg_lists))
        self.initial = None if initial is None else [tuple(map(float, v)) for v in initial]
        # residual layout
        sizes = np.array([s.n_samples for s in self.segs])
        self.row0 = np.concatenate([[0], np.cumsum(2 * sizes)])
        self.data = np.concatenate([np.concatenate([s.vx_m_s, s.vh_m_s]) for s in self.segs])
        self.n_res = int(self.row0[-1])
        self._at: _AtX | None = None

    # ---- simulation
    def _batch(self, xs: Sequence[np.ndarray], seg_sets: Sequence[np.ndarray]) -> _Batch | None:
        """The runs that predict segments ``seg_sets[b]`` for each vector ``xs[b]`` (None: no run)."""
        consts: list[ModeConstants] = []
        u0 = []
        w0 = []
        t_max = []
        owner: list[tuple[int, int]] = []
        for b, (x, segs) in enumerate(zip(xs, seg_sets)):
            aero, winds, u_fit = self.unknowns.unpack(x)
            for s in segs:
                seg = self.segs[s]
                w = winds[self.seg_log[s]]
                p = dataclasses.replace(self.params, wind=w)
                consts.append(mode_constants(p, self.mode, np.array([seg.pitch_rad]), np.array([seg.throttle]), aero=aero))
                if u_fit is not None:
                    u0.append(u_fit[s])
                    w0.append(np.nan)  # settled below
                else:
                    vx0, vh0 = self.initial[s] if self.initial is not None else (seg.vx0_m_s, seg.vh0_m_s)
                    u, ww = body_from_air_velocity(vx0 - w.x_m_s, vh0 - w.h_m_s, seg.pitch_rad)
                    u0.append(u)
                    w0.append(ww)
                t_max.append(seg.duration_s)
                owner.append((b, int(s)))
        if not owner:
            return None
        c = ModeConstants.concat(consts)
        u0 = np.array(u0, dtype=float)
        w0 = np.array(w0, dtype=float)
        todo = np.isnan(w0)
        if todo.any():
            w0[todo] = _settled_w(u0[todo], c.take(np.flatnonzero(todo)))
        y0 = np.stack([u0, w0, np.zeros_like(u0), np.zeros_like(u0)])
        return _Batch(c, y0, np.array(t_max), owner)

    def predict(self, xs: Sequence[np.ndarray], seg_sets: Sequence[np.ndarray]):
        """Predicted (vx, vh) of the given segments for each parameter vector, in one integrator batch.

        Returns per parameter vector: {segment: prediction (2n,)}, {segment: run status},
        {segment: initial ground velocity (vx0, vh0)}.
        """
        preds: list[dict[int, np.ndarray]] = [dict() for _ in xs]
        status: list[dict[int, int]] = [dict() for _ in xs]
        start_v: list[dict[int, tuple[float, float]]] = [dict() for _ in xs]
        batch = self._batch(xs, seg_sets)
        if batch is None:
            return preds, status, start_v
        c, y0, owner = batch.constants, batch.y0, batch.owner
        gx, gh = ground_velocity(y0, c)
        sol = _INTEGRATOR.solve(y0, c, batch.t_max_s)
        times = np.concatenate([self.segs[s].t_s - self.segs[s].t0_s for _, s in owner])
        runs = np.concatenate([np.full(self.segs[s].n_samples, r) for r, (_, s) in enumerate(owner)])
        ys = sol.state_at(times, runs)
        vx, vh = ground_velocity(ys, c.take(runs))
        start = 0
        for r, (b, s) in enumerate(owner):
            n = self.segs[s].n_samples
            preds[b][s] = np.concatenate([vx[start : start + n], vh[start : start + n]])
            status[b][s] = int(sol.status[r])
            start_v[b][s] = (float(gx[r]), float(gh[r]))
            start += n
        return preds, status, start_v

    # ---- residuals and their Jacobian
    def _evaluate(self, x: np.ndarray) -> _AtX:
        key = x.tobytes()
        if self._at is not None and self._at.key == key:
            return self._at
        preds, status, start_v = self.predict([x], [np.arange(len(self.segs))])
        n_seg = len(self.segs)
        r = np.concatenate([preds[0][s] for s in range(n_seg)]) - self.data
        self._at = _AtX(key, r, np.array([status[0][s] for s in range(n_seg)]), [start_v[0][s] for s in range(n_seg)])
        return self._at

    def residuals(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x).residuals

    def status(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x).status

    def initial_velocity(self, x: np.ndarray) -> list[tuple[float, float]]:
        """Initial ground velocity (vx0, vh0) of each segment [m/s]."""
        return self._evaluate(x).start_v

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Forward differences, shape (n_res, n_params); a column only integrates the segments it affects."""
        r0 = self.residuals(x)
        unknowns = self.unknowns
        h = unknowns.steps(x)
        xs, sets = [], []
        for j in range(unknowns.n_params):
            xj = x.copy()
            xj[j] += h[j]
            xs.append(xj)
            sets.append(unknowns.affected(j))
        preds, _, _ = self.predict(xs, sets)
        J = np.zeros((self.n_res, unknowns.n_params))
        for j in range(unknowns.n_params):
            for s, pred in preds[j].items():
                a, b = self.row0[s], self.row0[s + 1]
                J[a:b, j] = (pred - self.data[a:b] - r0[a:b]) / h[j]
        return J

    def blocks(self) -> list[tuple[int, int]]:
        """Row ranges of the residuals, one per segment and velocity (the runs the covariance correlates within)."""
        out = []
        for s, seg in enumerate(self.segs):
            a, n = int(self.row0[s]), seg.n_samples
            out += [(a, a + n), (a + n, a + 2 * n)]
        return out


def _settled_w(u: np.ndarray, c: ModeConstants, n_iter: int = 60) -> np.ndarray:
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


def _correlation_length(r: np.ndarray) -> int:
    """First lag at which the residuals' autocorrelation falls below 0.1 (1 for white noise)."""
    r = r - r.mean()
    n = r.size
    if n < 4 or not np.any(r):
        return 1
    f = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf = acf / acf[0]
    below = np.flatnonzero(acf < 0.1)
    return int(below[0]) if below.size else n


def _sandwich_covariance(J: np.ndarray, r: np.ndarray, blocks: Sequence[tuple[int, int]]) -> np.ndarray:
    """Newey-West covariance of least-squares estimates with autocorrelated residuals (see module doc)."""
    n, p = J.shape
    A = J.T @ J
    Ainv = np.linalg.pinv(A)
    B = np.zeros((p, p))
    for a, b in blocks:
        G = J[a:b] * r[a:b, None]
        if not np.any(G):
            continue
        L = min(3 * _correlation_length(r[a:b]), (b - a) // 2)
        B += G.T @ G
        for lag in range(1, L + 1):
            C = G[lag:].T @ G[:-lag]
            B += (1.0 - lag / (L + 1.0)) * (C + C.T)
    dof = n / max(n - p, 1)
    return Ainv @ B @ Ainv * dof


# --------------------------------------------------------------------------------------------------
# results


@dataclass
class Evaluation:
    """How a coefficient set matches some logs.

    Attributes
    ----------
    mae, rmse, bias : dict
        Per log name, ``{"vx_m_s": ..., "vh_m_s": ...}``: mean absolute error (eq 3.7), root mean
        square error and mean signed error (model minus log) [m/s].
    initial : dict
        Segment label -> the initial (vx, vh) used [m/s].
    wind : dict or None
        Log name -> Wind used, when it was estimated.
    status : dict
        Segment label -> how its simulation ended ('completed', 'stalled', 'reversed', 'failed').
    """

    mae: dict[str, dict[str, float]]
    rmse: dict[str, dict[str, float]]
    bias: dict[str, dict[str, float]]
    initial: dict[str, tuple[float, float]]
    wind: dict[str, Wind] | None
    status: dict[str, str]


@dataclass
class CrossTable:
    """Tables 3.1/3.2: coefficient sets (columns) evaluated on logs (rows), MAE of vx and vh.

    Attributes
    ----------
    sets : tuple of str
        Coefficient-set names: ``"fit on <log>"`` for each log, and ``"joint"`` for the fit on all.
    logs : tuple of str
        Log names.
    coefficients : dict
        Set -> {coefficient name: value}.
    mae : dict
        Set -> log -> {"vx_m_s": ..., "vh_m_s": ...} [m/s].
    """

    sets: tuple[str, ...]
    logs: tuple[str, ...]
    coefficients: dict[str, dict[str, float]]
    mae: dict[str, dict[str, dict[str, float]]]

    def to_frame(self) -> pd.DataFrame:
        """Rows: logs; columns: (set, 'vx_m_s' | 'vh_m_s'), as Table 3.1's (C_j, Ui | Wi)."""
        cols = pd.MultiIndex.from_tuples([(s, v) for s in self.sets for v in _VEL], names=["coefficients", "velocity"])
        rows = [[self.mae[s][log][v] for s in self.sets for v in _VEL] for log in self.logs]
        return pd.DataFrame(rows, index=pd.Index(self.logs, name="log"), columns=cols)

    def to_dict(self) -> dict:
        return {"sets": list(self.sets), "logs": list(self.logs), "coefficients": self.coefficients, "mae": self.mae}


@dataclass
class FitResult:
    """A fitted coefficient set with its uncertainty and how well it matches the logs.

    Attributes
    ----------
    mode : str
        'glide' or 'climb'.
    names : tuple of str
        The fitted coefficients, in the order of ``covariance``.
    coefficients, stderr : dict
        Name -> estimate and standard error.
    covariance, correlation : ndarray, shape (k, k)
        Of the fitted coefficients.
    wind, wind_stderr : dict or None
        Log name -> fitted Wind and its standard errors (as a Wind; 0 for a component held), for a
        wind fit.
    params : Params
        The input parameters with the fitted set in place (the wind is left as given: the fitted
        wind belongs to the logs, not to the planner's scenario).
    mae, rmse, bias : dict
        Per log, ``{"vx_m_s", "vh_m_s"}`` [m/s] (bias: mean of model minus log).
    initial : dict
        Segment label -> initial ground velocity (vx, vh) [m/s] used (fitted when ``fit_initial``).
    cross_table : CrossTable
    segments : list of str
        Labels of the segments fitted.
    n_samples : int
        Residuals (two per sample).
    success : bool
        The optimiser converged and every segment simulation completed.
    message : str
    nfev : int
        Residual evaluations.
    """

    mode: str
    names: tuple[str, ...]
    coefficients: dict[str, float]
    stderr: dict[str, float]
    covariance: np.ndarray
    correlation: np.ndarray
    wind: dict[str, Wind] | None
    wind_stderr: dict[str, Wind] | None
    params: Params
    mae: dict[str, dict[str, float]]
    rmse: dict[str, dict[str, float]]
    bias: dict[str, dict[str, float]]
    initial: dict[str, tuple[float, float]]
    cross_table: CrossTable | None
    segments: list[str]
    n_samples: int
    success: bool
    message: str
    nfev: int = 0

    def to_dict(self) -> dict:
        """JSON-ready: coefficients, stderr, correlation, wind, mae/rmse/bias per log, cross table."""
        def wind_d(w):
            return None if w is None else {k: {"x_m_s": v.x_m_s, "h_m_s": v.h_m_s} for k, v in w.items()}

        return {
            "mode": self.mode,
            "names": list(self.names),
            "coefficients": self.coefficients,
            "stderr": self.stderr,
            "correlation": np.asarray(self.correlation).tolist(),
            "wind": wind_d(self.wind),
            "wind_stderr": wind_d(self.wind_stderr),
            "mae": self.mae,
            "rmse": self.rmse,
            "bias": self.bias,
            "cross_table": self.cross_table.to_dict() if self.cross_table is not None else None,
            "segments": self.segments,
            "initial": {k: list(v) for k, v in self.initial.items()},
            "success": self.success,
            "message": self.message,
        }


_STATUS_NAMES = {RunStatus.TIME_LIMIT: "completed", RunStatus.REACHED_X: "completed", RunStatus.STALLED: "stalled",
                 RunStatus.REVERSED: "reversed", RunStatus.FAILED: "failed"}


def _errors(problem: _Problem, x: np.ndarray, log_names: Sequence[str]):
    r = problem.residuals(x)
    acc: dict[str, dict[str, list[np.ndarray]]] = {n: {v: [] for v in _VEL} for n in log_names}
    for s, seg in enumerate(problem.segs):
        a, n = problem.row0[s], seg.n_samples
        name = log_names[problem.seg_log[s]]
        acc[name]["vx_m_s"].append(r[a : a + n])
        acc[name]["vh_m_s"].append(r[a + n : a + 2 * n])
    mae, rmse, bias = {}, {}, {}
    for name, d in acc.items():
        cat = {v: np.concatenate(d[v]) for v in _VEL}
        mae[name] = {v: float(np.mean(np.abs(cat[v]))) for v in _VEL}
        rmse[name] = {v: float(np.sqrt(np.mean(cat[v] ** 2))) for v in _VEL}
        bias[name] = {v: float(np.mean(cat[v])) for v in _VEL}
    return mae, rmse, bias


def _solve(problem: _Problem, max_nfev: int) -> tuple[np.ndarray, bool, str, int]:
    x0 = problem.unknowns.x0()
    if problem.unknowns.n_params == 0:
        return x0, True, "nothing to fit", 0
    lo, hi = problem.unknowns.bounds()
    x0 = np.clip(x0, lo, hi)
    res = least_squares(problem.residuals, x0, jac=problem.jacobian, bounds=(lo, hi), x_scale="jac", method="trf",
                        max_nfev=max_nfev)
    return res.x, bool(res.success), str(res.message), int(res.nfev)


# --------------------------------------------------------------------------------------------------
# public entry points


def _wind_kind(wind: bool | str | None) -> str | None:
    if wind is None or wind is False:
        return None
    if wind is True or wind == "x":
        return "x"
    if wind == "xh":
        return "xh"
    raise ValueError(f"wind: expected False, True (or 'x': horizontal wind) or 'xh' (horizontal and vertical), got {wind!r}")


def _as_logs(logs: FlightLog | Iterable[FlightLog]) -> list[FlightLog]:
    out = [logs] if isinstance(logs, FlightLog) else list(logs)
    if not out:
        raise ValueError("logs: at least one flight log is needed")
    for lg in out:
        if not isinstance(lg, FlightLog):
            raise ValueError(f"logs: expected FlightLog objects (model.logs.load_log), got {type(lg).__name__}")
    names = [lg.name for lg in out]
    if len(set(names)) != len(names):
        raise ValueError(f"logs: names must be distinct, got {names}")
    return out


def _mode_segments(logs: Sequence[FlightLog], mode: str, options: SegmentOptions | None) -> list[list[Segment]]:
    out = []
    for lg in logs:
        segs = lg.segments(options, mode=mode)
        if not segs:
            have = ", ".join(f"{s.mode} {s.t0_s:.1f}-{s.t1_s:.1f} s" for s in lg.segments(options)) or "none"
            raise ValueError(f"logs: {lg.name} has no {mode} segment to fit (segments: {have})")
        out.append(segs)
    return out


def evaluate(
    logs: FlightLog | Iterable[FlightLog],
    mode: str,
    params: Params,
    *,
    fit_initial: bool = True,
    fit_wind: bool | str = False,
    options: SegmentOptions | None = None,
    max_nfev: int = 100,
) -> Evaluation:
    """Errors of ``params``' ``mode`` set on the logs' segments of that mode.

    With ``fit_initial`` the initial airspeed of each segment, and with ``fit_wind`` a constant wind
    per log, are estimated with the coefficients held (what the cross table does); otherwise the
    segment's initial condition (mean of the first samples) and ``params.wind`` are used.
    ``fit_wind`` is as ``wind`` of :func:`fit`.
    """
    _mode_names(mode)
    validate_params(params)
    logs = _as_logs(logs)
    seg_lists = _mode_segments(logs, mode, options)
    wind_kind = _wind_kind(fit_wind)
    prob = _Problem(seg_lists, mode, params, (), params.aero(mode), wind_kind, fit_initial)
    x, _, _, _ = _solve(prob, max_nfev)
    mae, rmse, bias = _errors(prob, x, [lg.name for lg in logs])
    _, winds, _ = prob.unknowns.unpack(x)
    iv = prob.initial_velocity(x)
    st = prob.status(x)
    return Evaluation(mae=mae, rmse=rmse, bias=bias,
                      initial={seg.label: iv[s] for s, seg in enumerate(prob.segs)},
                      wind={lg.name: winds[i] for i, lg in enumerate(logs)} if wind_kind else None,
                      status={seg.label: _STATUS_NAMES[RunStatus(int(st[s]))] for s, seg in enumerate(prob.segs)})


def _fit_one(logs, seg_lists, mode, params, names, wind, fit_initial, max_nfev) -> FitResult:
    prob = _Problem(seg_lists, mode, params, names, params.aero(mode), wind, fit_initial)
    x, ok, msg, nfev = _solve(prob, max_nfev)
    J = prob.jacobian(x)
    r = prob.residuals(x)
    cov_full = _sandwich_covariance(J, r, prob.blocks())
    se_full = np.sqrt(np.clip(np.diag(cov_full), 0.0, None))
    unknowns = prob.unknowns
    k = unknowns.k
    cov = cov_full[:k, :k]
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.sqrt(np.diag(cov))
        corr = cov / np.outer(d, d)
    aero, winds, _ = unknowns.unpack(x)
    iv = prob.initial_velocity(x)
    log_names = [lg.name for lg in logs]
    mae, rmse, bias = _errors(prob, x, log_names)
    st = prob.status(x)
    bad = [f"{seg.label}: {_STATUS_NAMES[RunStatus(int(st[s]))]}" for s, seg in enumerate(prob.segs)
           if st[s] not in (RunStatus.TIME_LIMIT, RunStatus.REACHED_X)]
    if bad:
        ok = False
        msg = f"{msg}; simulations that did not complete: {'; '.join(bad)}"
    lo, _ = unknowns.bounds()
    at_bound = [n for j, n in enumerate(names) if np.isfinite(lo[j]) and x[j] <= lo[j] + 1e-9]
    if at_bound:
        msg += f"; {', '.join(at_bound)} at the lower bound (0): the logs do not identify it and its standard error is not meaningful"
    if np.linalg.matrix_rank(J.T @ J) < unknowns.n_params:
        msg += "; the Jacobian is rank deficient: some coefficients are not identified by these logs"
    wind_d = wind_se = None
    if wind:
        wse = se_full[k : k + unknowns.nw].reshape(-1, unknowns.nwl)
        wind_d = {n: winds[i] for i, n in enumerate(log_names)}
        # a component held fixed has no standard error: 0
        wind_se = {n: Wind(float(wse[i, 0]), float(wse[i, 1]) if unknowns.nwl == 2 else 0.0) for i, n in enumerate(log_names)}
    fitted = params.with_aero(mode, aero)
    return FitResult(
        mode=mode, names=tuple(names),
        coefficients={n: float(getattr(aero, n)) for n in names},
        stderr={n: float(se_full[j]) for j, n in enumerate(names)},
        covariance=cov, correlation=corr, wind=wind_d, wind_stderr=wind_se, params=fitted,
        mae=mae, rmse=rmse, bias=bias,
        initial={seg.label: iv[s] for s, seg in enumerate(prob.segs)},
        cross_table=None, segments=[seg.label for seg in prob.segs], n_samples=int(prob.n_res // 2),
        success=ok, message=msg, nfev=nfev,
    )


def fit(
    logs: FlightLog | Iterable[FlightLog],
    mode: str,
    params: Params,
    wind: bool | str = False,
    *,
    names: Sequence[str] | None = None,
    fit_initial: bool = True,
    options: SegmentOptions | None = None,
    cross: bool = True,
    max_nfev: int = 200,
) -> FitResult:
    """Fit the ``mode`` coefficient set to the logs' segments of that mode (jointly over all logs).

    Parameters
    ----------
    logs : FlightLog or iterable of FlightLog
    mode : {'glide', 'climb'}
        Which set: glide (Cd1, Cd2, CL1, CL2, CdL) or climb (the same and F_N).
    params : Params
        Airframe, the starting values of the set, and the coefficients held fixed.
    wind : bool or str
        Also fit a constant wind per log [m/s]: ``True`` or ``'x'`` its horizontal component,
        ``'xh'`` the vertical one too. A vertical wind only offsets the vertical velocity, which the
        coefficients can mimic by sinking faster or slower at every pitch; it is identified only
        by logs with many pitches, so the default leaves it at ``params.wind.h_m_s``.
    names : sequence of str, optional
        Fit only these coefficients of the set (default: all of the mode); the rest stay as in
        ``params``.
    fit_initial : bool
        Fit each segment's initial airspeed too (default; the body-z velocity starts settled, see
        :class:`_Unknowns`); otherwise hold the initial velocity at the mean of the first
        ``options.n_initial`` samples, as the seed did.
    options : SegmentOptions, optional
        How the logs are split and preprocessed.
    cross : bool
        Also fit every log alone and build the cross table (Tables 3.1/3.2).
    max_nfev : int
        Budget of residual evaluations per fit.

    Returns
    -------
    FitResult
        ``success`` is False (with the reason in ``message``) if the optimiser did not converge or a
        segment's simulation stalled or reversed at the estimate.
    """
    all_names = _mode_names(mode)
    validate_params(params)
    logs = _as_logs(logs)
    wind = _wind_kind(wind)
    names = all_names if names is None else tuple(names)
    unknown = [n for n in names if n not in all_names]
    if unknown or not names or len(set(names)) != len(names):
        raise ValueError(f"names: expected distinct names among {', '.join(all_names)}, got {list(names)}")
    if not (isinstance(max_nfev, (int, np.integer)) and max_nfev > 0):
        raise ValueError(f"max_nfev: must be a positive integer, got {max_nfev!r}")
    seg_lists = _mode_segments(logs, mode, options)
    result = _fit_one(logs, seg_lists, mode, params, names, wind, fit_initial, max_nfev)
    if not cross:
        return result
    sets: dict[str, FitResult] = {}
    if len(logs) > 1:
        for lg, segs in zip(logs, seg_lists):
            sets[f"fit on {lg.name}"] = _fit_one([lg], [segs], mode, params, names, wind, fit_initial, max_nfev)
        sets["joint"] = result
    else:
        sets[f"fit on {logs[0].name}"] = result
    table: dict[str, dict[str, dict[str, float]]] = {}
    for set_name, res in sets.items():
        table[set_name] = {}
        for lg in logs:
            if lg.name in res.mae:
                table[set_name][lg.name] = res.mae[lg.name]
                continue
            ev = evaluate([lg], mode, res.params, fit_initial=fit_initial, fit_wind=wind, options=options)
            table[set_name][lg.name] = ev.mae[lg.name]
    result.cross_table = CrossTable(sets=tuple(sets), logs=tuple(lg.name for lg in logs),
                                    coefficients={k: v.coefficients for k, v in sets.items()}, mae=table)
    return result


def simulate_segment(
    segment: Segment,
    params: Params,
    initial: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The model flown over ``segment`` at its mean pitch and throttle, for overlays and errors.

    Parameters
    ----------
    segment : Segment
    params : Params
        Coefficients (of ``segment.mode``) and wind.
    initial : (float, float), optional
        Initial ground velocity (vx, vh) [m/s]; default the segment's (mean of its first samples).

    Returns
    -------
    t_s, vx_m_s, vh_m_s : ndarray, shape (n,)
        The segment's sample times (log time) [s] and the model's ground velocity there [m/s]. After a
        stall or reverse flight the last state is held.
    """
    if not isinstance(segment, Segment):
        raise ValueError(f"segment: expected a model.logs.Segment, got {type(segment).__name__}")
    validate_params(params)
    prob = _Problem([[segment]], segment.mode, params, (), params.aero(segment.mode), None, False,
                    initial=[initial] if initial is not None else None)
    r = prob.residuals(prob.unknowns.x0())
    n = segment.n_samples
    pred = r + prob.data
    return segment.t_s.copy(), pred[:n], pred[n:]


# --------------------------------------------------------------------------------------------------
# power


def power_table(logs: FlightLog | Iterable[FlightLog], options: SegmentOptions | None = None) -> pd.DataFrame:
    """Climb segments of logs with voltage and current, in the columns of Table 4.1.

    One row per climb segment, averaged as the seed's Table 4.1 was: ``data_set``, ``climb_rate_m_s``
    (slope of the altitude), ``pitch_rad``, ``power_W`` (mean voltage * current), ``throttle``.
    """
    logs = _as_logs(logs)
    rows = []
    for lg in logs:
        if not lg.has_power:
            continue
        for s in lg.segments(options, mode="climb"):
            rows.append({"data_set": s.label, "climb_rate_m_s": s.climb_rate_m_s, "pitch_rad": s.pitch_rad,
                         "power_W": s.power_W, "throttle": s.throttle})
    if not rows:
        raise ValueError("logs: no climb segment with voltage and current columns (voltage_V, current_A) to fit power from")
    return pd.DataFrame(rows, columns=["data_set", "climb_rate_m_s", "pitch_rad", "power_W", "throttle"])


def fit_power(logs: FlightLog | Iterable[FlightLog], kind: str = "quadratic", options: SegmentOptions | None = None,
              cubic_a2_W: float = 0.0) -> PowerModel:
    """A power model P(throttle) (:mod:`model.flight.power`) fitted to the logs' climb segments.

    Throttle levels are rounded to 0.01 and averaged per level, as the seed averaged Table 4.1.
    """
    table = power_table(logs, options)
    table = table.assign(throttle=table["throttle"].round(2))
    return make_power_model(kind, table, cubic_a2_W=cubic_a2_W)
