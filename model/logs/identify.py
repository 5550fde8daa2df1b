"""System identification: fitting the glide or climb coefficient set to flight logs (seed section 3.1).

As the seed did with ``lsqcurvefit``, the model is simulated on every segment of the mode and the
coefficients are changed to match the measured velocities by :func:`scipy.optimize.least_squares`
(the problem itself, what is compared and what is unknown, is in :mod:`model.logs.fit_problem`).
Beyond the seed:

* **from the switch**: every segment is flown from its mode switch, the pitch-step transient
  included, exactly as the planner flies it after every switch; the model's altitude goes through
  the log's own Savitzky-Golay derivative, so the trim the seed's way needed is not (``from_switch``);
* **bounds and a prior**: the coefficients keep their physical signs (box bounds: drag at zero alpha,
  lift slope, induced drag and thrust >= 0), and a Gaussian prior centred on
  the start set with stated widths (:data:`model.logs.fit_problem.PRIOR_FLOOR`,
  :data:`~model.logs.fit_problem.PRIOR_FRACTION`) holds what the logs do not determine. The fit is
  MAP in two stages: a bounded least-squares fit gives each residual block's noise level (its
  long-run standard deviation, the residuals being correlated), then the noise-weighted residuals
  and the prior are fitted together;
* **identifiability** in plain words (:mod:`model.logs.identifiability`): which combinations of
  coefficients the logs determine, which the prior holds, and which pairs they cannot tell apart;
* **airspeed**: a log with ``airspeed_m_s`` is fitted against the airspeed (the air-relative motion
  itself); the wind of each segment then follows from ground speed minus airspeed;
* **wind** (GPS only): ``wind=True`` adds a constant horizontal wind per log as an unknown
  (``wind='xh'`` a vertical one too): the seed blamed its mismatches on unmeasured wind (3.2.1). An
  EKF's wind estimate in the log (``wind_n_m_s``, ``wind_e_m_s``) is reported beside it;
* every estimate has a standard error from the Jacobian: the sandwich ``H^-1 (B + P) H^-1`` with
  ``H = J^T J + P`` (``P`` the prior's precision) and ``B`` the Newey-West (Bartlett) sum of the
  residual-weighted Jacobian rows over lags up to the residuals' correlation length, per segment and
  channel; with white residuals and no prior it is ``s^2 (J^T J)^-1``;
* the fitted set carries its **validity envelope** (the alpha, airspeed, pitch and throttle the logs
  cover, transients included) and the **physical checks** of :mod:`model.flight.checks`;
* its **prediction from each segment's first sample** (nothing refitted) is reported, the honest
  test of a set that a planner will fly;
* the cross table of Tables 3.1/3.2: coefficients fitted on each log alone, and jointly on all,
  evaluated on every log (with that log's own initial state, and wind in a wind fit, re-estimated).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from model.flight import checks
from model.flight.checks import Finding
from model.flight.integrate import RunStatus
from model.flight.params import Envelope, ModeEnvelope, Params, Wind, validate_params
from model.flight.power import PowerModel, make_power_model
from model.logs.fit_problem import CLIMB_NAMES, GLIDE_NAMES, Prior, Problem, Track, build_tracks, prior_widths
from model.logs.flight_log import FlightLog, Segment, SegmentOptions
from model.logs.identifiability import Direction, correlated_pairs, directions, marginal_information

__all__ = [
    "GLIDE_NAMES",
    "CLIMB_NAMES",
    "CrossTable",
    "Evaluation",
    "FitResult",
    "SegmentPrediction",
    "fit",
    "evaluate",
    "predict",
    "simulate_segment",
    "power_table",
    "fit_power",
]

_VEL = ("vx_m_s", "vh_m_s")
_AIR = ("airspeed_m_s", "vh_m_s")


def _mode_names(mode: str) -> tuple[str, ...]:
    if mode == "glide":
        return GLIDE_NAMES
    if mode == "climb":
        return CLIMB_NAMES
    raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")


def _channels(use_airspeed: bool) -> tuple[str, str]:
    return _AIR if use_airspeed else _VEL


# --------------------------------------------------------------------------------------------------
# covariance and noise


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


def _meat(J: np.ndarray, r: np.ndarray, blocks: Sequence[tuple[int, int]]) -> np.ndarray:
    """Newey-West sum of the residual-weighted Jacobian rows, per block, shape (p, p)."""
    p = J.shape[1]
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
    return B


def _sandwich_covariance(J: np.ndarray, r: np.ndarray, blocks: Sequence[tuple[int, int]],
                         prior_precision: np.ndarray | None = None) -> np.ndarray:
    """Newey-West covariance of (MAP) least-squares estimates with autocorrelated residuals (see module doc).

    ``J``, ``r``: the data rows of the Jacobian and residuals (weighted as fitted); ``prior_precision``
    (p, p): ``Jp^T Jp`` of the prior rows, or None.
    """
    n, p = J.shape
    P = np.zeros((p, p)) if prior_precision is None else prior_precision
    Hinv = np.linalg.pinv(J.T @ J + P)
    dof = n / max(n - p, 1)
    return Hinv @ (_meat(J, r, blocks) * dof + P) @ Hinv


def _long_run_sd(r: np.ndarray) -> float:
    """Long-run standard deviation of a residual block: its RMS times the Newey-West variance inflation."""
    n = r.size
    rms = float(np.sqrt(np.mean(r * r))) if n else 0.0
    if n < 4 or rms == 0.0:
        return max(rms, 1e-3)
    d = r - r.mean()
    f = np.fft.rfft(d, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf = acf / acf[0] if acf[0] > 0 else acf
    L = min(3 * _correlation_length(r), n // 2)
    lags = np.arange(1, L + 1)
    tau = 1.0 + 2.0 * float(np.sum((1.0 - lags / (L + 1.0)) * acf[1 : L + 1]))
    return max(rms * np.sqrt(max(tau, 1.0)), 1e-3)


def _noise_weights(problem: Problem, x: np.ndarray) -> np.ndarray:
    """1 / (long-run noise level) of each residual block at ``x`` (the plain fit's residuals) [s/m]."""
    r = problem.data_residuals(x)
    return np.array([1.0 / _long_run_sd(r[a:b]) for a, b in problem.blocks()])


# --------------------------------------------------------------------------------------------------
# results


@dataclass
class Evaluation:
    """How a coefficient set matches some logs.

    Attributes
    ----------
    mae, rmse, bias : dict
        Per log name, ``{"vx_m_s": ..., "vh_m_s": ...}`` (``"airspeed_m_s"`` instead of ``"vx_m_s"``
        on the airspeed channel): mean absolute error (eq 3.7), root mean square error and mean signed
        error (model minus log) [m/s].
    initial : dict
        Segment label -> the initial ground velocity (vx, vh) of the model's flight [m/s].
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
        Set -> log -> {"vx_m_s": ..., "vh_m_s": ...} [m/s] (the fit's channels).
    """

    sets: tuple[str, ...]
    logs: tuple[str, ...]
    coefficients: dict[str, dict[str, float]]
    mae: dict[str, dict[str, dict[str, float]]]

    def to_frame(self) -> pd.DataFrame:
        """Rows: logs; columns: (set, channel), as Table 3.1's (C_j, Ui | Wi)."""
        chans = tuple(next(iter(next(iter(self.mae.values())).values())))
        cols = pd.MultiIndex.from_tuples([(s, v) for s in self.sets for v in chans], names=["coefficients", "velocity"])
        rows = [[self.mae[s][log][v] for s in self.sets for v in chans] for log in self.logs]
        return pd.DataFrame(rows, index=pd.Index(self.logs, name="log"), columns=cols)

    def to_dict(self) -> dict:
        return {"sets": list(self.sets), "logs": list(self.logs), "coefficients": self.coefficients, "mae": self.mae}


@dataclass
class FitResult:
    """A fitted coefficient set with its uncertainty, what the logs determine, and how well it predicts.

    Attributes
    ----------
    mode : str
        'glide' or 'climb'.
    names : tuple of str
        The fitted coefficients, in the order of ``covariance``.
    coefficients, stderr : dict
        Name -> estimate and standard error (after the prior).
    covariance, correlation : ndarray, shape (k, k)
        Of the fitted coefficients.
    wind, wind_stderr : dict or None
        Log name -> Wind and its standard errors (as a Wind; 0 for a component held): fitted in a GPS
        wind fit, from ground speed minus airspeed on the airspeed channel.
    params : Params
        The input parameters with the fitted set in place and its validity envelope (the wind is left
        as given: the fitted wind belongs to the logs, not to the planner's scenario).
    mae, rmse, bias : dict
        Per log, per channel (``vx_m_s`` or ``airspeed_m_s``, and ``vh_m_s``) [m/s] (bias: mean of
        model minus log), with the initial speeds fitted.
    initial : dict
        Segment label -> initial ground velocity (vx, vh) of the model's flight [m/s].
    cross_table : CrossTable
    segments : list of str
        Labels of the segments fitted.
    n_samples : int
        Samples compared (each gives one residual per channel).
    success : bool
        The optimiser converged and every segment simulation completed.
    message : str
    nfev : int
        Residual evaluations.
    channels : (str, str)
        What was compared: ``("vx_m_s", "vh_m_s")`` (GPS) or ``("airspeed_m_s", "vh_m_s")``.
    from_switch : bool
        Segments flown from their switch, transient included (else from the trimmed start).
    prior : dict or None
        Name -> (centre, width) of the prior; None without one.
    bounds_active : list of str
        Coefficients that sit on their physical bound (0).
    identifiability : list of Direction
        Eigen-combinations of the logs' information, best determined first.
    correlated : list of (str, str, float)
        Pairs whose correlation from the logs alone exceeds 0.95.
    envelope : ModeEnvelope
        The alpha, airspeed, pitch and throttle ranges of the fitted data (also in ``params``).
    prediction : dict
        Per log, per channel, RMS [m/s] of the fitted set flown from each segment's first sample
        with nothing refitted (the measured velocity before the switch; the fitted wind in a wind fit).
    findings : list of Finding
        Physical checks of the fitted set (this mode's findings); empty when it passes.
    segment_wind : dict
        Segment label -> (horizontal wind, its standard error) [m/s] from ground speed minus airspeed.
    ekf_wind : dict
        Log name -> the mean EKF wind over the fitted segments: ``north_m_s``, ``east_m_s``,
        ``along_track_m_s`` (NaN when the log has no north/east velocity to give the track).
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
    channels: tuple[str, str] = _VEL
    from_switch: bool = True
    prior: dict[str, tuple[float, float]] | None = None
    bounds_active: list[str] = field(default_factory=list)
    identifiability: list[Direction] = field(default_factory=list)
    correlated: list[tuple[str, str, float]] = field(default_factory=list)
    envelope: ModeEnvelope | None = None
    prediction: dict[str, dict[str, float]] = field(default_factory=dict)
    findings: list[Finding] = field(default_factory=list)
    segment_wind: dict[str, tuple[float, float]] = field(default_factory=dict)
    ekf_wind: dict[str, dict[str, float]] = field(default_factory=dict)

    @property
    def wind_source(self) -> str | None:
        """'airspeed' (ground speed minus airspeed), 'fitted' (GPS wind fit) or None."""
        if self.wind is None:
            return None
        return "airspeed" if self.channels == _AIR else "fitted"

    def to_dict(self) -> dict:
        """JSON-ready: coefficients, stderr, correlation, wind, errors, identifiability, envelope, findings."""
        def wind_d(w):
            return None if w is None else {k: {"x_m_s": v.x_m_s, "h_m_s": v.h_m_s} for k, v in w.items()}

        def num(v):
            return None if v is None or not np.isfinite(v) else float(v)

        env = self.envelope
        return {
            "mode": self.mode,
            "names": list(self.names),
            "coefficients": self.coefficients,
            "stderr": self.stderr,
            "correlation": np.asarray(self.correlation).tolist(),
            "channels": list(self.channels),
            "from_switch": self.from_switch,
            "prior": None if self.prior is None else {k: {"centre": c, "width": w} for k, (c, w) in self.prior.items()},
            "bounds_active": list(self.bounds_active),
            "identifiability": [d.to_dict() for d in self.identifiability],
            "correlated": [{"a": a, "b": b, "correlation": r} for a, b, r in self.correlated],
            "wind": wind_d(self.wind),
            "wind_stderr": wind_d(self.wind_stderr),
            "wind_source": self.wind_source,
            "segment_wind": {k: {"x_m_s": v, "stderr_m_s": s} for k, (v, s) in self.segment_wind.items()},
            "ekf_wind": {k: {kk: num(vv) for kk, vv in v.items()} for k, v in self.ekf_wind.items()},
            "mae": self.mae,
            "rmse": self.rmse,
            "bias": self.bias,
            "prediction_rmse": self.prediction,
            "envelope": None if env is None else {k: list(getattr(env, k)) for k in ("alpha_rad", "airspeed_m_s", "pitch_rad", "throttle")},
            "findings": [f.to_dict() for f in self.findings],
            "cross_table": self.cross_table.to_dict() if self.cross_table is not None else None,
            "segments": self.segments,
            "initial": {k: list(v) for k, v in self.initial.items()},
            "success": self.success,
            "message": self.message,
        }


@dataclass
class SegmentPrediction:
    """One segment flown by the model from its first sample (nothing fitted), beside what the log measured.

    Attributes
    ----------
    label : str
        The segment's label.
    start : str
        'switch' (from the velocity measured just before the mode switch, re-projected onto the new
        pitch) or 'settled' (the log's first segment: from its first samples, the fast mode settled).
    t_s : ndarray, shape (n,)
        Sample times, log time [s].
    vx_m_s, vh_m_s, airspeed_m_s, alpha_rad : ndarray, shape (n,)
        The model's ground velocity (vh instantaneous), airspeed and angle of attack.
    vh_filtered_m_s : ndarray, shape (n,)
        The model's vertical speed through the log's Savitzky-Golay derivative (what is compared).
    measured : dict
        Channel -> the log's values, shape (n,) [m/s].
    rmse : dict
        Channel -> RMS of model minus log [m/s].
    status : str
        How the simulation ended ('completed', 'stalled', ...).
    """

    label: str
    start: str
    t_s: np.ndarray
    vx_m_s: np.ndarray
    vh_m_s: np.ndarray
    airspeed_m_s: np.ndarray
    alpha_rad: np.ndarray
    vh_filtered_m_s: np.ndarray
    measured: dict[str, np.ndarray]
    rmse: dict[str, float]
    status: str


_STATUS_NAMES = {RunStatus.TIME_LIMIT: "completed", RunStatus.REACHED_X: "completed", RunStatus.STALLED: "stalled",
                 RunStatus.REVERSED: "reversed", RunStatus.FAILED: "failed"}


def _errors(problem: Problem, x: np.ndarray, log_names: Sequence[str]):
    r = problem.data_residuals(x)
    chans = _channels(problem.use_airspeed)
    acc: dict[str, dict[str, list[np.ndarray]]] = {}
    for s, tr in enumerate(problem.tracks):
        a, n = problem.row0[s], tr.n
        d = acc.setdefault(log_names[tr.log], {v: [] for v in chans})
        d[chans[0]].append(r[a : a + n])
        d[chans[1]].append(r[a + n : a + 2 * n])
    mae, rmse, bias = {}, {}, {}
    for name, d in acc.items():
        cat = {v: np.concatenate(d[v]) for v in chans}
        mae[name] = {v: float(np.mean(np.abs(cat[v]))) for v in chans}
        rmse[name] = {v: float(np.sqrt(np.mean(cat[v] ** 2))) for v in chans}
        bias[name] = {v: float(np.mean(cat[v])) for v in chans}
    return mae, rmse, bias


def _solve(problem: Problem, max_nfev: int, x0: np.ndarray | None = None) -> tuple[np.ndarray, bool, str, int]:
    x0 = problem.unknowns.x0() if x0 is None else x0
    if problem.unknowns.n_params == 0:
        return x0, True, "nothing to fit", 0
    lo, hi = problem.unknowns.bounds()
    x0 = np.clip(x0, lo, hi)
    res = least_squares(problem.residuals, x0, jac=problem.jacobian, bounds=(lo, hi), x_scale="jac", method="trf",
                        max_nfev=max_nfev)
    return res.x, bool(res.success), str(res.message), int(res.nfev)


# --------------------------------------------------------------------------------------------------
# argument checks and the logs' segments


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


def _airspeed_choice(logs: Sequence[FlightLog], use_airspeed: bool | None) -> bool:
    """Whether to fit against the airspeed: None means when every log has an ``airspeed_m_s`` column."""
    have = [("airspeed_m_s" in lg.data.columns) for lg in logs]
    if use_airspeed is None:
        return all(have)
    if use_airspeed is True:
        missing = [lg.name for lg, h in zip(logs, have) if not h]
        if missing:
            raise ValueError(f"use_airspeed: {', '.join(missing)} has no airspeed column (airspeed_m_s)")
        return True
    if use_airspeed is False:
        return False
    raise ValueError(f"use_airspeed: expected None, True or False, got {use_airspeed!r}")


# --------------------------------------------------------------------------------------------------
# what the fit reports beside the coefficients


def _envelope(problem: Problem, x: np.ndarray) -> ModeEnvelope:
    """Alpha and airspeed as the fitted model flies the segments (at the samples), held pitches and throttles."""
    flown = problem.flown(x)
    alpha = np.concatenate([f.alpha_rad for f in flown])
    air = np.concatenate([f.airspeed_m_s for f in flown])
    pitch = [tr.segment.pitch_rad for tr in problem.tracks]
    thr = [tr.segment.throttle for tr in problem.tracks]

    def rng(v):
        return float(np.nanmin(v)), float(np.nanmax(v))

    return ModeEnvelope(alpha_rad=rng(alpha), airspeed_m_s=rng(air), pitch_rad=rng(pitch), throttle=rng(thr))


def _physical_findings(params: Params, mode: str) -> list[Finding]:
    """The findings of :func:`model.flight.checks.check_params` on ``mode``'s set (the other set is the start's)."""
    return [f for f in checks.check_params(params) if f.mode == mode]


def _airspeed_wind(problem: Problem, logs: Sequence[FlightLog]) -> tuple[dict[str, tuple[float, float]], dict[str, Wind], dict[str, Wind]]:
    """Horizontal wind per segment and per log from ground speed minus the horizontal airspeed [m/s].

    The horizontal airspeed is ``sqrt(V^2 - vh_air^2)`` of the measured airspeed V and vertical speed;
    the standard error counts the samples' correlation (their long-run standard deviation).
    """
    per_seg: dict[str, tuple[float, float]] = {}
    acc: dict[int, list[tuple[float, float, int]]] = {}
    for tr in problem.tracks:
        wh = problem.params.wind.h_m_s
        hor = np.sqrt(np.clip(tr.airspeed_m_s ** 2 - (tr.segment.vh_m_s - wh) ** 2, 0.0, None))
        w = tr.segment.vx_m_s - hor
        value = float(np.mean(w))
        se = _long_run_sd(w - value) / np.sqrt(w.size)
        per_seg[tr.segment.label] = (value, float(se))
        acc.setdefault(tr.log, []).append((value, float(se), w.size))
    winds, ses = {}, {}
    for li, rows in acc.items():
        n = np.array([r[2] for r in rows], dtype=float)
        v = np.array([r[0] for r in rows])
        s = np.array([r[1] for r in rows])
        winds[logs[li].name] = Wind(float(np.sum(n * v) / n.sum()), problem.params.wind.h_m_s)
        ses[logs[li].name] = Wind(float(np.sqrt(np.sum((n * s) ** 2)) / n.sum()), 0.0)
    return per_seg, winds, ses


def _ekf_wind(problem: Problem, logs: Sequence[FlightLog]) -> dict[str, dict[str, float]]:
    """Mean EKF wind (north, east and along the track) over the fitted segments of each log that has it."""
    out: dict[str, dict[str, float]] = {}
    for li, lg in enumerate(logs):
        d = lg.data
        if "wind_n_m_s" not in d.columns or "wind_e_m_s" not in d.columns:
            continue
        t = d["time_s"].to_numpy()
        sel = np.zeros(t.size, dtype=bool)
        for tr in problem.tracks:
            if tr.log == li:
                sel |= (t >= tr.segment.t0_s - 1e-9) & (t <= tr.segment.t1_s + 1e-9)
        wn, we = d["wind_n_m_s"].to_numpy()[sel], d["wind_e_m_s"].to_numpy()[sel]
        along = float("nan")
        raw = lg.raw
        if "north_velocity_m_s" in raw.columns and "east_velocity_m_s" in raw.columns:
            def on_grid(col):
                v = raw[col].to_numpy()
                ok = ~np.isnan(v)
                return np.interp(t[sel], raw["time_s"].to_numpy()[ok], v[ok])

            vn, ve = on_grid("north_velocity_m_s"), on_grid("east_velocity_m_s")
            speed = np.hypot(vn, ve)
            moving = speed > 0.5  # the track direction of a (nearly) still bird means nothing
            if moving.any():
                along = float(np.mean((wn * vn + we * ve)[moving] / speed[moving]))
        out[lg.name] = {"north_m_s": float(np.mean(wn)), "east_m_s": float(np.mean(we)),
                        "speed_m_s": float(np.hypot(np.mean(wn), np.mean(we))), "along_track_m_s": along}
    return out


def _prediction_rmse(logs, seg_lists, mode, fitted: Params, winds: Sequence[Wind], options, use_airspeed) -> dict[str, dict[str, float]]:
    """RMS per log of the fitted set flown from each segment's first sample, nothing refitted."""
    tracks = build_tracks(logs, seg_lists, options, from_switch=True, fit_initial=False, use_airspeed=use_airspeed)
    prob = Problem(tracks, len(logs), mode, fitted, (), None, False, options, None, use_airspeed, fixed_wind=winds)
    _, rmse, _ = _errors(prob, prob.unknowns.x0(), [lg.name for lg in logs])
    return rmse


# --------------------------------------------------------------------------------------------------
# public entry points


def _flown_inputs(logs, mode: str, params: Params, options: SegmentOptions | None, use_airspeed):
    """What :func:`evaluate` and :func:`predict` check and gather first: ``(logs, options, segments per log,
    whether the airspeed channel is used)``."""
    _mode_names(mode)
    validate_params(params)
    logs = _as_logs(logs)
    options = SegmentOptions() if options is None else options
    return logs, options, _mode_segments(logs, mode, options), _airspeed_choice(logs, use_airspeed)


def evaluate(
    logs: FlightLog | Iterable[FlightLog],
    mode: str,
    params: Params,
    *,
    fit_initial: bool = True,
    fit_wind: bool | str = False,
    options: SegmentOptions | None = None,
    max_nfev: int = 100,
    from_switch: bool = True,
    use_airspeed: bool | None = None,
) -> Evaluation:
    """Errors of ``params``' ``mode`` set on the logs' segments of that mode.

    With ``fit_initial`` the initial speed of each segment, and with ``fit_wind`` a constant wind per
    log (GPS channel only), are estimated with the coefficients held (what the cross table does);
    otherwise each segment is flown from its first sample: from the velocity measured just before its
    switch (``from_switch``), or the seed's mean of its first samples, and ``params.wind``.
    ``fit_wind``, ``from_switch`` and ``use_airspeed`` are as in :func:`fit`.
    """
    logs, options, seg_lists, air = _flown_inputs(logs, mode, params, options, use_airspeed)
    wind_kind = None if air else _wind_kind(fit_wind)
    tracks = build_tracks(logs, seg_lists, options, from_switch, fit_initial, air)
    prob = Problem(tracks, len(logs), mode, params, (), wind_kind, fit_initial, options, None, air)
    x, _, _, _ = _solve(prob, max_nfev)
    mae, rmse, bias = _errors(prob, x, [lg.name for lg in logs])
    _, winds, _ = prob.unknowns.unpack(x)
    iv = prob.initial_velocity(x)
    st = prob.status(x)
    return Evaluation(mae=mae, rmse=rmse, bias=bias,
                      initial={tr.segment.label: iv[s] for s, tr in enumerate(prob.tracks)},
                      wind={lg.name: winds[i] for i, lg in enumerate(logs)} if wind_kind else None,
                      status={tr.segment.label: _STATUS_NAMES[RunStatus(int(st[s]))] for s, tr in enumerate(prob.tracks)})


@dataclass(frozen=True)
class _Settings:
    """What every fit of one call shares."""

    mode: str
    names: tuple[str, ...]
    wind: str | None
    fit_initial: bool
    options: SegmentOptions
    max_nfev: int
    prior_scale: float
    use_airspeed: bool
    from_switch: bool


def _map_fit(tracks: list[Track], n_logs: int, params: Params, st: _Settings):
    """The two-stage fit: bounded least squares, noise weights from its residuals, then MAP with the prior.

    Returns the final problem, x, success, message, evaluations and the noise weights of the blocks.
    """
    plain = Problem(tracks, n_logs, st.mode, params, st.names, st.wind, st.fit_initial, st.options, None, st.use_airspeed)
    x, ok, msg, nfev = _solve(plain, st.max_nfev)
    weights = _noise_weights(plain, x)
    if st.prior_scale <= 0:
        return plain, x, ok, msg, nfev, weights
    aero0 = params.aero(st.mode)
    prior = Prior(centre=np.array([getattr(aero0, n) for n in st.names], dtype=float),
                  width=prior_widths(aero0, st.names, st.prior_scale))
    prob = Problem(tracks, n_logs, st.mode, params, st.names, st.wind, st.fit_initial, st.options, prior, st.use_airspeed)
    prob.set_weights(weights)
    x, ok, msg, n2 = _solve(prob, st.max_nfev)  # from the start set, the prior's centre
    return prob, x, ok, msg, nfev + n2, weights


def _fit_one(logs: Sequence[FlightLog], seg_lists, params: Params, st: _Settings) -> FitResult:
    tracks = build_tracks(logs, seg_lists, st.options, st.from_switch, st.fit_initial, st.use_airspeed)
    prob, x, ok, msg, nfev, weights = _map_fit(tracks, len(logs), params, st)
    unknowns = prob.unknowns
    k, names = unknowns.k, st.names
    J = prob.jacobian(x)
    r = prob.residuals(x)
    n_res = prob.n_res
    Jd, rd = J[:n_res], r[:n_res]
    P = J[n_res:].T @ J[n_res:] if prob.prior is not None else None
    cov_x = _sandwich_covariance(Jd, rd, prob.blocks(), P)
    se_x = np.sqrt(np.clip(np.diag(cov_x), 0.0, None))
    cov = cov_x[:k, :k]
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.sqrt(np.diag(cov))
        corr = cov / np.outer(d, d)
    aero, winds, _ = unknowns.unpack(x)
    estimate = unknowns.coefficients(x)
    log_names = [lg.name for lg in logs]
    mae, rmse, bias = _errors(prob, x, log_names)
    status = prob.status(x)
    bad = [f"{tr.segment.label}: {_STATUS_NAMES[RunStatus(int(status[s]))]}" for s, tr in enumerate(prob.tracks)
           if status[s] not in (RunStatus.TIME_LIMIT, RunStatus.REACHED_X)]
    if bad:
        ok = False
        msg = f"{msg}; simulations that did not complete: {'; '.join(bad)}"
    active = unknowns.active_bounds(x)
    if active:
        msg += (f"; {', '.join(active)} at the lower bound (0): the logs push it below its physical sign, and its "
                "standard error is not meaningful")

    # what the logs determine: their information on the coefficients, in noise units, nuisance marginalised
    Jw = (Jd / prob.weights[:, None]) * np.repeat(weights, [b - a for a, b in prob.blocks()])[:, None]
    info_c = marginal_information(Jw.T @ Jw, k)
    widths = prior_widths(params.aero(st.mode), names, st.prior_scale if st.prior_scale > 0 else 1.0)
    dirs = directions(info_c, names, widths, estimate, with_prior=prob.prior is not None)
    pairs = correlated_pairs(info_c, names)
    if prob.prior is None and np.linalg.matrix_rank(Jd.T @ Jd) < unknowns.n_params:
        msg += "; the Jacobian is rank deficient: some coefficients are not identified by these logs"

    wind_d = wind_se = None
    segment_wind: dict[str, tuple[float, float]] = {}
    if st.use_airspeed:
        segment_wind, wind_d, wind_se = _airspeed_wind(prob, logs)
    elif st.wind:
        wse = se_x[k : k + unknowns.nw].reshape(-1, unknowns.nwl)
        wind_d = {n: winds[i] for i, n in enumerate(log_names)}
        # a component held fixed has no standard error: 0
        wind_se = {n: Wind(float(wse[i, 0]), float(wse[i, 1]) if unknowns.nwl == 2 else 0.0) for i, n in enumerate(log_names)}
    env = _envelope(prob, x)
    old = params.envelope if params.envelope is not None else Envelope()
    fitted = dataclasses.replace(params.with_aero(st.mode, aero), envelope=dataclasses.replace(old, **{st.mode: env}))
    findings = _physical_findings(fitted, st.mode)
    pred_winds = winds if (st.wind and not st.use_airspeed) else [params.wind] * len(logs)
    prediction = _prediction_rmse(logs, seg_lists, st.mode, fitted, pred_winds, st.options, st.use_airspeed)
    iv = prob.initial_velocity(x)
    prior_d = None
    if prob.prior is not None:
        prior_d = {n: (float(c), float(w)) for n, c, w in zip(names, prob.prior.centre, prob.prior.width)}
    return FitResult(
        mode=st.mode, names=tuple(names),
        coefficients={n: float(getattr(aero, n)) for n in names},
        stderr={n: float(np.sqrt(max(cov[j, j], 0.0))) for j, n in enumerate(names)},
        covariance=cov, correlation=corr, wind=wind_d, wind_stderr=wind_se, params=fitted,
        mae=mae, rmse=rmse, bias=bias,
        initial={tr.segment.label: iv[s] for s, tr in enumerate(prob.tracks)},
        cross_table=None, segments=[tr.segment.label for tr in prob.tracks], n_samples=int(n_res // 2),
        success=ok, message=msg, nfev=nfev, channels=_channels(st.use_airspeed), from_switch=st.from_switch,
        prior=prior_d, bounds_active=active, identifiability=dirs, correlated=pairs, envelope=env,
        prediction=prediction, findings=findings, segment_wind=segment_wind,
        ekf_wind=_ekf_wind(prob, logs),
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
    prior_scale: float = 1.0,
    from_switch: bool = True,
    use_airspeed: bool | None = None,
) -> FitResult:
    """Fit the ``mode`` coefficient set to the logs' segments of that mode (jointly over all logs).

    Parameters
    ----------
    logs : FlightLog or iterable of FlightLog
    mode : {'glide', 'climb'}
        Which set: glide (Cd1, Cd2, CL1, CL2, CdL) or climb (the same and F_N).
    params : Params
        Airframe, the start of the set (and the prior's centre), and the coefficients held fixed.
    wind : bool or str
        GPS channel only: also fit a constant wind per log [m/s]: ``True`` or ``'x'`` its horizontal
        component, ``'xh'`` the vertical one too. A vertical wind only offsets the vertical velocity,
        which the coefficients can mimic by sinking faster or slower at every pitch; it is identified
        only by logs with many pitches, so the default leaves it at ``params.wind.h_m_s``. On the
        airspeed channel the wind follows from ground speed minus airspeed and is not fitted.
    names : sequence of str, optional
        Fit only these coefficients of the set (default: all of the mode); the rest stay as in
        ``params``.
    fit_initial : bool
        Fit each segment's initial speed too (default: the horizontal speed just before its switch,
        or, for a segment with no switch before it, its body-x airspeed with the body-z velocity
        settled); otherwise hold it at the measurement.
    options : SegmentOptions, optional
        How the logs are split and preprocessed.
    cross : bool
        Also fit every log alone and build the cross table (Tables 3.1/3.2).
    max_nfev : int
        Budget of residual evaluations per least-squares stage.
    prior_scale : float
        Multiplies the prior widths (:func:`model.logs.fit_problem.prior_widths`); 0 fits without a
        prior (bounded least squares only).
    from_switch : bool
        Fly every segment from its mode switch, the pitch-step transient included, with the model's
        vertical speed through the log's filter (default); False starts each after ``options.trim_s``
        with the fast mode settled (the previous method).
    use_airspeed : bool or None
        Fit against the airspeed column (None: when every log has one).
    Returns
    -------
    FitResult
        ``success`` is False (with the reason in ``message``) if the optimiser did not converge or a
        segment's simulation stalled or reversed at the estimate. ``findings`` lists the physical
        checks the fitted set fails.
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
    if isinstance(prior_scale, bool) or not (isinstance(prior_scale, (int, float)) and np.isfinite(prior_scale) and prior_scale >= 0):
        raise ValueError(f"prior_scale: must be a finite number >= 0, got {prior_scale!r}")
    options = SegmentOptions() if options is None else options
    air = _airspeed_choice(logs, use_airspeed)
    st = _Settings(mode=mode, names=tuple(names), wind=None if air else wind, fit_initial=fit_initial, options=options,
                   max_nfev=int(max_nfev), prior_scale=float(prior_scale), use_airspeed=air, from_switch=bool(from_switch))
    seg_lists = _mode_segments(logs, mode, options)
    result = _fit_one(logs, seg_lists, params, st)
    if air and wind:
        result.message += "; the wind comes from ground speed minus airspeed (not fitted)"
    if not cross:
        return result
    sets: dict[str, FitResult] = {}
    if len(logs) > 1:
        for lg, segs in zip(logs, seg_lists):
            sets[f"fit on {lg.name}"] = _fit_one([lg], [segs], params, st)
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
            ev = evaluate([lg], mode, res.params, fit_initial=fit_initial, fit_wind=st.wind or False, options=options,
                          from_switch=st.from_switch, use_airspeed=air)
            table[set_name][lg.name] = ev.mae[lg.name]
    result.cross_table = CrossTable(sets=tuple(sets), logs=tuple(lg.name for lg in logs),
                                    coefficients={k: v.coefficients for k, v in sets.items()}, mae=table)
    return result


def predict(
    logs: FlightLog | Iterable[FlightLog],
    mode: str,
    params: Params,
    *,
    options: SegmentOptions | None = None,
    use_airspeed: bool | None = None,
) -> list[SegmentPrediction]:
    """Every segment of ``mode`` flown by ``params`` from its first sample, nothing fitted.

    A segment that follows a mode switch starts from the velocity measured just before the switch
    (the mean of the last 0.5 s), re-projected onto its pitch, as the planner flies every switch; the
    first segment of a log starts from its first samples with the fast mode settled. ``params.wind``
    is the wind (on the airspeed channel it matters only for the ground velocity shown).
    """
    logs, options, seg_lists, air = _flown_inputs(logs, mode, params, options, use_airspeed)
    tracks = build_tracks(logs, seg_lists, options, from_switch=True, fit_initial=False, use_airspeed=air)
    prob = Problem(tracks, len(logs), mode, params, (), None, False, options, None, air)
    x = prob.unknowns.x0()
    r = prob.data_residuals(x)
    flown = prob.flown(x)
    st = prob.status(x)
    chans = _channels(air)
    out = []
    for s, tr in enumerate(prob.tracks):
        a, n = prob.row0[s], tr.n
        pred = r[a : a + 2 * n] + prob.data[a : a + 2 * n]
        meas = {chans[0]: tr.first_channel.copy(), chans[1]: tr.segment.vh_m_s.copy()}
        rm = {chans[0]: float(np.sqrt(np.mean(r[a : a + n] ** 2))), chans[1]: float(np.sqrt(np.mean(r[a + n : a + 2 * n] ** 2)))}
        f = flown[s]
        out.append(SegmentPrediction(label=tr.segment.label, start=tr.start, t_s=tr.segment.t_s.copy(), vx_m_s=f.vx_m_s,
                                     vh_m_s=f.vh_m_s, airspeed_m_s=f.airspeed_m_s, alpha_rad=f.alpha_rad,
                                     vh_filtered_m_s=pred[n:], measured=meas, rmse=rm,
                                     status=_STATUS_NAMES[RunStatus(int(st[s]))]))
    return out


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
    v0 = (segment.vx0_m_s, segment.vh0_m_s) if initial is None else (float(initial[0]), float(initial[1]))
    dt = float(np.median(np.diff(segment.t_s))) if segment.n_samples > 1 else 0.1
    tr = Track(segment=segment, log=0, dt_s=dt, airspeed_m_s=None, start="measured", v0_m_s=v0, air0_m_s=float("nan"),
               filtered=False)
    prob = Problem([tr], 1, segment.mode, params, (), None, False, SegmentOptions())
    f = prob.flown(prob.unknowns.x0())[0]
    return segment.t_s.copy(), f.vx_m_s, f.vh_m_s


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
