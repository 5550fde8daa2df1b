"""Two integrators of the flight model behind one interface.

* :class:`ReferenceIntegrator` -- ``scipy.integrate.solve_ivp`` (RK45, tight tolerances), one call per
  candidate, with terminal events: the seed's ode45, made exact.
* :class:`FastIntegrator` -- an adaptive Rosenbrock method of order 4(3), compiled
  (:mod:`model.flight.kernels`), that advances a whole batch of candidates in one call, each with its own
  steps. The ``W|W|`` induced-drag term relaxes the body-z velocity with time constants down to a few
  milliseconds at the climb set's speeds (eigenvalues to -200 /s against a slow -0.2 /s), which caps
  explicit Runge-Kutta steps by stability, not accuracy; a linearly implicit method takes steps sized
  by accuracy alone (about 40 per climb).

Both return a :class:`BatchSolution`: where and why each run stopped, and a dense output that gives
the state at any time of each run.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Protocol

import numpy as np

from model.flight.dynamics import (
    EVENT_REACHED_X,
    EVENT_REVERSED,
    EVENT_STALLED,
    H_E,
    U_B,
    W_B,
    X_E,
    ModeConstants,
    event_values,
    ground_velocity,
    rhs,
)

__all__ = [
    "RunStatus",
    "BatchSolution",
    "Arrival",
    "Integrator",
    "FastIntegrator",
    "ReferenceIntegrator",
    "get_integrator",
    "Trajectory",
    "trajectory_from_states",
    "Simulation",
    "simulate",
    "MAX_SIMULATION_SAMPLES",
]


class RunStatus(IntEnum):
    """Why a run stopped."""

    TIME_LIMIT = 0  # ran to its time limit without an event
    REACHED_X = 1  # reached the stop line x_e = x_stop
    REVERSED = 2  # u_b fell through 0: the Robird cannot fly backwards
    STALLED = 3  # alpha rose through the stall angle
    FAILED = 4  # the integrator failed (non-finite state, step size underflow, step budget)


_EVENT_TO_STATUS = {EVENT_REVERSED: RunStatus.REVERSED, EVENT_STALLED: RunStatus.STALLED, EVENT_REACHED_X: RunStatus.REACHED_X}


class _Dense(Protocol):
    def __call__(self, t: np.ndarray, runs: np.ndarray) -> np.ndarray: ...


@dataclass
class BatchSolution:
    """Runs of N candidates from t = 0.

    Attributes
    ----------
    t_end : ndarray, shape (N,)
        Time each run stopped [s].
    y_end : ndarray, shape (4, N)
        State at ``t_end``.
    status : ndarray of RunStatus values, shape (N,)
        Why each run stopped.
    message : ndarray of str, shape (N,)
        A readable reason, non-empty for FAILED runs.
    n_steps : int
        Accepted steps (summed over candidates).
    v_max : ndarray, shape (N,)
        Highest airspeed at the integrator's step ends, start and stop included [m/s].
    """

    t_end: np.ndarray
    y_end: np.ndarray
    status: np.ndarray
    message: np.ndarray
    n_steps: int
    v_max: np.ndarray
    _dense: _Dense = field(repr=False)

    @property
    def size(self) -> int:
        return int(self.t_end.shape[0])

    def state_at(self, t: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """States ``(4, M)`` of runs ``runs`` (default: all) at times ``t`` (shape (M,)) [s].

        Times are clipped to each run's ``[0, t_end]``.
        """
        runs = np.arange(self.size) if runs is None else np.asarray(runs)
        t = np.clip(np.broadcast_to(np.asarray(t, dtype=float), runs.shape), 0.0, self.t_end[runs])
        return self._dense(t, runs)

    def states_at(self, times: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """States (K, 4, M) of runs ``runs`` (default all) at times ``times`` (K, M), in one query."""
        runs = np.arange(self.size) if runs is None else np.asarray(runs)
        k = times.shape[0]
        flat = self.state_at(np.asarray(times, dtype=float).ravel(), np.tile(runs, k))
        return flat.reshape(4, k, runs.size).transpose(1, 0, 2)

    def sample(self, n_points: int) -> tuple[np.ndarray, np.ndarray]:
        """``n_points`` states per run evenly spaced in ``[0, t_end]``: times (n, N) and states (n, 4, N)."""
        frac = np.linspace(0.0, 1.0, n_points)[:, None]
        times = frac * self.t_end[None, :]
        return times, self.states_at(times)


@dataclass
class Arrival:
    """Runs that fly until a stop line: where, when and why each stopped, and optional samples.

    Attributes
    ----------
    t_end, y_end, status : as in :class:`BatchSolution`
    samples_t : ndarray, shape (n, N), or None
        Sample times, evenly spaced in ``[0, t_end]`` [s].
    samples_y : ndarray, shape (n, 4, N), or None
        States at those times.
    v_max : ndarray, shape (N,)
        Highest airspeed at the integrator's step ends [m/s].
    """

    t_end: np.ndarray
    y_end: np.ndarray
    status: np.ndarray
    samples_t: np.ndarray | None = None
    samples_y: np.ndarray | None = None
    v_max: np.ndarray | None = None


def _arrival_from(sol: BatchSolution, n_samples: int) -> Arrival:
    st, sy = sol.sample(n_samples) if n_samples else (None, None)
    return Arrival(t_end=sol.t_end, y_end=sol.y_end, status=sol.status, samples_t=st, samples_y=sy, v_max=sol.v_max)


class Integrator(Protocol):
    """What the planner needs from an integrator."""

    name: str

    def solve(
        self,
        y0: np.ndarray,
        consts: ModeConstants,
        t_max: np.ndarray | float,
        x_stop: np.ndarray | float = np.inf,
    ) -> BatchSolution:
        """Integrate N runs from t = 0 until an event or ``t_max`` [s]; stop lines ``x_stop`` [m]."""
        ...

    def arrive(
        self,
        y0: np.ndarray,
        consts: ModeConstants,
        t_max: np.ndarray | float,
        x_stop: np.ndarray | float,
        n_samples: int = 0,
    ) -> Arrival:
        """Like :meth:`solve` for runs that only matter where they stop (glides to the goal's x)."""
        ...


# --------------------------------------------------------------------------------------------------
# Fast: the compiled per-run Rosenbrock 4(3) of model.flight.kernels.

_CONST_FIELDS = tuple(f.name for f in dataclasses.fields(ModeConstants))


def _const_matrix(c: ModeConstants) -> np.ndarray:
    return np.ascontiguousarray(np.stack([getattr(c, name) for name in _CONST_FIELDS]), dtype=float)


class _RecordDense:
    """Dense output from the step ends the kernel recorded (cubic Hermite between them)."""

    def __init__(self, rec_t: np.ndarray, rec_y: np.ndarray, rec_f: np.ndarray, rec_n: np.ndarray):
        self.rec_t, self.rec_y, self.rec_f, self.rec_n = rec_t, rec_y, rec_f, rec_n

    def __call__(self, t: np.ndarray, runs: np.ndarray) -> np.ndarray:
        from model.flight import kernels

        out = np.empty((4, runs.size))
        kernels.dense_eval(self.rec_t, self.rec_y, self.rec_f, self.rec_n, np.ascontiguousarray(runs, dtype=np.int64),
                           np.ascontiguousarray(t, dtype=float), out)
        return out


def _no_dense(t: np.ndarray, runs: np.ndarray) -> np.ndarray:
    raise ValueError("this solution was computed without dense output (record=False)")


@dataclass(frozen=True)
class FastIntegrator:
    """Adaptive Rosenbrock 4(3) with events, compiled, one call for a whole batch of runs.

    Parameters
    ----------
    rtol, atol : float
        Tolerances of the local error estimate of (u_b, w_b) (RMS).
    first_step_s : float
        Initial step [s].
    max_steps : int
        Step budget per run; runs that exhaust it are FAILED.
    """

    rtol: float = 1e-5
    atol: float = 1e-5
    first_step_s: float = 1e-2
    max_steps: int = 100000
    name: str = "fast"

    def solve(self, y0, consts, t_max, x_stop=np.inf, record: bool = True) -> BatchSolution:
        from model.flight import kernels  # numba and the compiled kernels load on the first solve, not at import

        y0 = np.ascontiguousarray(y0, dtype=float)
        n = y0.shape[1]
        t_max = np.ascontiguousarray(np.broadcast_to(np.asarray(t_max, dtype=float), (n,)))
        x_stop = np.ascontiguousarray(np.broadcast_to(np.asarray(x_stop, dtype=float), (n,)))
        C = _const_matrix(consts)
        status = np.zeros(n, dtype=np.int64)
        t_end = np.zeros(n)
        y_end = np.zeros((4, n))
        steps = np.zeros(n, dtype=np.int64)
        v_max = np.zeros(n)
        cap = 256 if record else 0
        rec_t = np.empty((n, max(cap, 1)))
        rec_y = np.empty((n, max(cap, 1), 4))
        rec_f = np.empty((n, max(cap, 1), 4))
        rec_n = np.zeros(n, dtype=np.int64)
        kernels.solve_runs(C, y0, t_max, x_stop, self.rtol, self.atol, self.first_step_s, self.max_steps, cap,
                           rec_t, rec_y, rec_f, rec_n, status, t_end, y_end, steps, v_max)
        while record and np.any(status == kernels.OVERFLOW):
            # runs with more steps than records: repeat them with four times the room
            redo = np.nonzero(status == kernels.OVERFLOW)[0]
            cap *= 4
            m = redo.size
            r_t, r_y, r_f = np.zeros((m, cap)), np.zeros((m, cap, 4)), np.zeros((m, cap, 4))
            r_n = np.zeros(m, dtype=np.int64)
            st, te, ye, sp = np.zeros(m, dtype=np.int64), np.zeros(m), np.zeros((4, m)), np.zeros(m, dtype=np.int64)
            vm = np.zeros(m)
            kernels.solve_runs(np.ascontiguousarray(C[:, redo]), np.ascontiguousarray(y0[:, redo]), t_max[redo], x_stop[redo],
                               self.rtol, self.atol, self.first_step_s, self.max_steps, cap, r_t, r_y, r_f, r_n, st, te, ye, sp,
                               vm)
            grow = cap - rec_t.shape[1]
            rec_t = np.concatenate([rec_t, np.zeros((n, grow))], axis=1)
            rec_y = np.concatenate([rec_y, np.zeros((n, grow, 4))], axis=1)
            rec_f = np.concatenate([rec_f, np.zeros((n, grow, 4))], axis=1)
            rec_t[redo], rec_y[redo], rec_f[redo], rec_n[redo] = r_t, r_y, r_f, r_n
            status[redo], t_end[redo], y_end[:, redo], steps[redo], v_max[redo] = st, te, ye, sp, vm
        message = np.full(n, "", dtype=object)
        message[status == RunStatus.FAILED] = "step size underflow or step budget exhausted"
        dense = _RecordDense(rec_t, rec_y, rec_f, rec_n) if record else _no_dense
        return BatchSolution(t_end=t_end, y_end=y_end, status=status, message=message, n_steps=int(steps.sum()),
                             v_max=v_max, _dense=dense)

    def arrive(self, y0, consts, t_max, x_stop, n_samples=0) -> Arrival:
        return _arrival_from(self.solve(y0, consts, t_max, x_stop, record=n_samples > 0), n_samples)


# --------------------------------------------------------------------------------------------------
# Reference: one solve_ivp per candidate.


class _ListDense:
    def __init__(self, sols: list, y_end: np.ndarray, t_end: np.ndarray):
        self.sols = sols
        self.y_end = y_end
        self.t_end = t_end

    def __call__(self, t: np.ndarray, runs: np.ndarray) -> np.ndarray:
        out = np.empty((4, t.shape[0]))
        for col, i in enumerate(runs):
            sol = self.sols[i]
            if sol is None or t[col] >= self.t_end[i]:
                out[:, col] = self.y_end[:, i]
            else:
                out[:, col] = sol(t[col])
        return out


@dataclass(frozen=True)
class ReferenceIntegrator:
    """``solve_ivp`` RK45 per candidate with terminal events (the seed's ode45, tight tolerances)."""

    rtol: float = 1e-10
    atol: float = 1e-10
    name: str = "reference"

    def solve(self, y0, consts, t_max, x_stop=np.inf) -> BatchSolution:
        from scipy.integrate import solve_ivp

        y0 = np.asarray(y0, dtype=float)
        n = y0.shape[1]
        t_max = np.broadcast_to(np.asarray(t_max, dtype=float), (n,))
        x_stop = np.broadcast_to(np.asarray(x_stop, dtype=float), (n,))
        t_end = np.zeros(n)
        y_end = y0.copy()
        status = np.full(n, RunStatus.TIME_LIMIT, dtype=np.int64)
        message = np.full(n, "", dtype=object)
        sols: list = [None] * n
        n_steps = 0
        v_max = np.hypot(y0[0], y0[1])
        for i in range(n):
            c1 = consts.take(np.array([i]))
            xs = np.array([x_stop[i]])
            e_start = event_values(y0[:, i : i + 1], c1, xs)[:, 0]
            started = [k for k in (EVENT_REVERSED, EVENT_STALLED, EVENT_REACHED_X) if e_start[k] >= 0]
            if started:
                status[i] = _EVENT_TO_STATUS[started[0]]
                continue
            if t_max[i] <= 0:
                continue

            def fun(_t, yy, c1=c1):
                return rhs(yy[:, None], c1)[:, 0]

            events = []
            for k in (EVENT_REVERSED, EVENT_STALLED, EVENT_REACHED_X):
                def ev(_t, yy, k=k, c1=c1, xs=xs):
                    return float(event_values(yy[:, None], c1, xs)[k, 0])
                ev.terminal = True
                ev.direction = 1.0
                events.append(ev)
            sol = solve_ivp(fun, (0.0, float(t_max[i])), y0[:, i], method="RK45", rtol=self.rtol, atol=self.atol,
                            events=events, dense_output=True)
            n_steps += sol.t.size - 1
            sols[i] = sol.sol
            v_max[i] = float(np.max(np.hypot(sol.y[0], sol.y[1])))
            t_end[i] = sol.t[-1]
            y_end[:, i] = sol.y[:, -1]
            if sol.status == 1:
                hits = [(sol.t_events[k][0], k) for k in range(3) if sol.t_events[k].size]
                _, k = min(hits)
                status[i] = _EVENT_TO_STATUS[k]
                if k == EVENT_REACHED_X:
                    y_end[X_E, i] = x_stop[i]
            elif sol.status < 0:
                status[i] = RunStatus.FAILED
                message[i] = sol.message
        return BatchSolution(t_end=t_end, y_end=y_end, status=status, message=message, n_steps=n_steps, v_max=v_max,
                             _dense=_ListDense(sols, y_end, t_end))

    def arrive(self, y0, consts, t_max, x_stop, n_samples=0) -> Arrival:
        return _arrival_from(self.solve(y0, consts, t_max, x_stop), n_samples)


def get_integrator(name: str) -> Integrator:
    """'fast' or 'reference'."""
    if name == "fast":
        return FastIntegrator()
    if name == "reference":
        return ReferenceIntegrator()
    raise ValueError(f"integrator: expected 'fast' or 'reference', got {name!r}")


# --------------------------------------------------------------------------------------------------
# Sampled flights


@dataclass
class Trajectory:
    """A sampled flight, arrays of shape (n,) in the user's frame.

    Attributes
    ----------
    t_s : time [s]
    x_m, h_m : ground position and altitude [m]
    vx_m_s, vh_m_s : ground velocity [m/s]
    u_b_m_s, w_b_m_s : body airspeeds [m/s]
    alpha_rad : angle of attack [rad]
    airspeed_m_s : airspeed [m/s]
    mode : 0 while climbing, 1 while gliding
    energy_J : energy spent so far [J]
    """

    t_s: np.ndarray
    x_m: np.ndarray
    h_m: np.ndarray
    vx_m_s: np.ndarray
    vh_m_s: np.ndarray
    u_b_m_s: np.ndarray
    w_b_m_s: np.ndarray
    alpha_rad: np.ndarray
    airspeed_m_s: np.ndarray
    mode: np.ndarray
    energy_J: np.ndarray

    @property
    def switch_index(self) -> int:
        """Index of the first gliding sample (len(t) if it never glides)."""
        glide = np.nonzero(self.mode == 1)[0]
        return int(glide[0]) if glide.size else int(self.t_s.size)

    def to_dict(self) -> dict[str, list[float]]:
        return {f.name: np.asarray(getattr(self, f.name)).tolist() for f in dataclasses.fields(self)}


def trajectory_from_states(t: np.ndarray, y: np.ndarray, consts: ModeConstants, mode: int | np.ndarray = 0,
                           energy_J: np.ndarray | None = None) -> Trajectory:
    """A :class:`Trajectory` from sampled states ``y`` (4, n) of one run with constants ``consts`` (size 1 or n)."""
    n = t.size
    c = consts if consts.size == n else consts.take(np.zeros(n, dtype=int))
    vx, vh = ground_velocity(y, c)
    return Trajectory(t_s=np.asarray(t, float), x_m=y[X_E].copy(), h_m=y[H_E].copy(), vx_m_s=vx, vh_m_s=vh,
                      u_b_m_s=y[U_B].copy(), w_b_m_s=y[W_B].copy(), alpha_rad=np.arctan2(y[W_B], y[U_B]),
                      airspeed_m_s=np.hypot(y[U_B], y[W_B]), mode=np.broadcast_to(np.asarray(mode, int), (n,)).copy(),
                      energy_J=np.zeros(n) if energy_J is None else np.asarray(energy_J, float))


@dataclass
class Simulation:
    """One simulated flight at a held pitch and throttle.

    Attributes
    ----------
    trajectory : Trajectory
    status : str
        'completed' (ran the whole duration), 'stalled', 'reversed' or 'failed'.
    t_end_s : float
        When it stopped [s].
    """

    trajectory: Trajectory
    status: str
    t_end_s: float


#: Most samples :func:`simulate` returns: 100,000 samples of the 9 trajectory columns are 7 MB
#: (100 million asked for 21 GB); the integrator's own steps are far fewer.
MAX_SIMULATION_SAMPLES = 100_000

_SIM_STATUS = {RunStatus.TIME_LIMIT: "completed", RunStatus.STALLED: "stalled", RunStatus.REVERSED: "reversed",
               RunStatus.FAILED: "failed", RunStatus.REACHED_X: "completed"}


def simulate(
    params,
    mode: str,
    pitch_rad: float,
    throttle: float = 0.0,
    airspeed_m_s: float = 12.0,
    duration_s: float = 10.0,
    start_m: tuple[float, float] = (0.0, 0.0),
    n_samples: int = 101,
    integrator: "str | Integrator" = "fast",
    power_W: float = 0.0,
) -> Simulation:
    """Fly ``mode`` at a held pitch (and throttle) from horizontal flight at ``airspeed_m_s``.

    Parameters
    ----------
    params : Params
    mode : {'glide', 'climb'}
    pitch_rad : float
        Held pitch [rad], |pitch| < pi/2.
    throttle : float
        Throttle in [0, 1] (climb only).
    airspeed_m_s : float
        Initial airspeed, horizontal [m/s], > 0.
    duration_s : float
        How long to fly [s], > 0; a stall or reverse flight stops the run earlier.
    start_m : (float, float)
        Start (x, altitude) [m].
    n_samples : int
        Samples of the returned trajectory, 2 to :data:`MAX_SIMULATION_SAMPLES`.
    power_W : float
        Electrical power while flying, for the energy column [W].
    """
    from model.flight.dynamics import initial_state, mode_constants
    from model.flight.params import finite_float, validate_params

    validate_params(params)
    if mode not in ("glide", "climb"):
        raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")
    pitch_rad, throttle, airspeed_m_s, duration_s = (
        finite_float(name, v) for name, v in
        (("pitch", pitch_rad), ("throttle", throttle), ("speed", airspeed_m_s), ("duration", duration_s)))
    if not abs(pitch_rad) < np.pi / 2:
        raise ValueError(f"pitch: must lie within (-pi/2, pi/2) rad, got {pitch_rad!r}")
    if not 0.0 <= throttle <= 1.0:
        raise ValueError(f"throttle: must lie within [0, 1], got {throttle!r}")
    if mode == "glide" and throttle != 0.0:
        raise ValueError("throttle: gliding has no thrust; leave --thrust out or use --mode climb")
    if airspeed_m_s <= 0:
        raise ValueError(f"speed: must be > 0, got {airspeed_m_s!r}")
    if duration_s <= 0:
        raise ValueError(f"duration: must be > 0, got {duration_s!r}")
    if duration_s < 1e-9:  # a first step that short underflows the Rosenbrock matrix (5e-324 s divided by zero)
        raise ValueError(f"duration: at least 1e-09 s, got {duration_s!r}")
    if len(start_m) != 2:
        raise ValueError(f"start: expected (x, altitude), got {start_m!r}")
    start_m = tuple(finite_float("start", v) for v in start_m)
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 2:
        raise ValueError(f"n_samples: must be an integer >= 2, got {n_samples!r}")
    if n_samples > MAX_SIMULATION_SAMPLES:
        raise ValueError(f"n_samples: at most {MAX_SIMULATION_SAMPLES:,}, got {n_samples:,}")
    integ = get_integrator(integrator) if isinstance(integrator, str) else integrator
    c = mode_constants(params, mode, np.array([pitch_rad]), np.array([throttle]))
    y0 = initial_state(start_m[0], start_m[1], airspeed_m_s, np.array([pitch_rad]))
    sol = integ.solve(y0, c, duration_s)
    times, ys = sol.sample(n_samples)
    t = times[:, 0]
    tr = trajectory_from_states(t, ys[:, :, 0].T, c, mode=1 if mode == "glide" else 0, energy_J=power_W * t)
    return Simulation(trajectory=tr, status=_SIM_STATUS[RunStatus(int(sol.status[0]))], t_end_s=float(sol.t_end[0]))
