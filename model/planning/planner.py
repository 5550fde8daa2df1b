"""The climb-glide planner of the seed report's chapter 4, exact and vectorised, plus refinement.

Given a start A and a goal B in the vertical plane, the Robird climbs at a held (pitch, throttle),
switches at time ``t_s`` to gliding at the best-glide pitch (inertial velocity conserved), and glides
until it reaches the goal's x. For every (pitch, throttle) of a grid the switch time is searched so the
arrival altitude lies within ``[0, tol]`` above the goal; the energy is ``P(throttle) * t_s`` (gliding is
free). Step by step as the seed does it:

1. reachability: the slope of AB against the steepest steady climb and the steepest steady glide;
2. goals behind A are mirrored, planned and mirrored back;
3. goals on or below the best-glide line from A are reached by gliding alone, at the pitch that
   arrives at B (the seed leaves these out);
4. otherwise every grid candidate climbs from A; the switch-time search starts where the climb crosses
   the best-glide line through B (the seed's first guess) and brackets the arrival between switching
   at once and climbing all the way to the goal's x, so the climb may run past that line;
5. every candidate that arrives is checked against the scenario's constraints: its sampled path must
   stay at or above the minimum altitude and reach the goal no slower than the minimum arrival airspeed
   (statuses 'below minimum altitude', 'below minimum arrival speed');
6. the best candidate is refined to the continuous optimum over (pitch, throttle);
7. the set and the flown plan are checked for physics (:mod:`model.flight.checks`): ``PlanResult.findings``.

All candidates advance together through one integrator (:mod:`model.flight.integrate`): the fast compiled
one by default, the ``solve_ivp`` reference on request.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from model.flight.checks import Finding, check_flight, check_grid_edge, check_params, drag_along_airspeed
from model.flight.dynamics import (
    H_E,
    U_B,
    W_B,
    X_E,
    ground_velocity,
    initial_state,
    mode_constants,
    reproject,
)
from model.flight.integrate import (
    Arrival,
    BatchSolution,
    Integrator,
    RunStatus,
    Trajectory,
    get_integrator,
    trajectory_from_states,
)
from model.flight.params import Params, Wind, validate_params
from model.flight.power import PowerModel
from model.flight.presets import DEFAULT_PRESET, get_preset
from model.flight.steady import SlopeOptimum, best_climb, best_glide, steepest_glide
from model.planning.result import CANDIDATE_STATUSES, Candidate, PlanResult, Refinement
from model.planning.scenario import Grid, Scenario, validate_scenario

# The types live in scenario.py and result.py; they are importable from here too, where the planner is.
__all__ = [
    "Grid",
    "Scenario",
    "Trajectory",
    "Candidate",
    "Refinement",
    "PlanResult",
    "CANDIDATE_STATUSES",
    "PlanCancelled",
    "plan",
    "refine_plan",
    "evaluate_candidates",
    "validate_scenario",
    "ClimbCache",
]

# --------------------------------------------------------------------------------------------------
# cooperative cancellation


class PlanCancelled(RuntimeError):
    """Raised by :func:`plan` and :func:`refine_plan` when their ``should_stop()`` returned True."""


@dataclass(frozen=True)
class _StopChecked:
    """An integrator that asks ``should_stop()`` before each batched call (the planner's unit of work:
    a few to tens of milliseconds each), so a caller can cancel or time-bound a plan between them."""

    inner: Integrator
    should_stop: Callable[[], bool] = field(compare=False)  # equal to its integrator (climb caches hit)

    @property
    def name(self) -> str:
        return self.inner.name

    def _check(self) -> None:
        if self.should_stop():
            raise PlanCancelled("plan cancelled: should_stop() returned True")

    def solve(self, *args, **kwargs) -> BatchSolution:
        self._check()
        return self.inner.solve(*args, **kwargs)

    def arrive(self, *args, **kwargs) -> Arrival:
        self._check()
        return self.inner.arrive(*args, **kwargs)


def _integrator(integrator: str | Integrator, should_stop: Callable[[], bool] | None) -> Integrator:
    integ = get_integrator(integrator) if isinstance(integrator, str) else integrator
    if should_stop is None:
        return integ
    if not callable(should_stop):
        raise ValueError(f"should_stop: expected a function of no arguments or None, got {type(should_stop).__name__}")
    return _StopChecked(integ, should_stop)


def _load_kernels(integ: Integrator) -> None:
    """Load the compiled kernels before a fast plan's steady searches.

    Its climbs load them anyway; loaded first, the steady searches use the compiled scans too
    (:func:`model.flight.steady._all_roots`), from a process's first plan on, so a set's searches give
    the same bits whichever plan of a process meets it first.
    """
    if integ.name == "fast":
        from model.flight import kernels  # noqa: F401


# --------------------------------------------------------------------------------------------------
# the engine: climb, search the switch time, glide


@dataclass
class _Frame:
    """The planning frame: A at x = 0, travel towards +x (mirrored when B is behind A)."""

    x0: float
    sign: float

    def x_out(self, x: np.ndarray) -> np.ndarray:
        return self.x0 + self.sign * x

    def vx_out(self, vx: np.ndarray) -> np.ndarray:
        return self.sign * vx


def _mirrored(params: Params, sign: float) -> Params:
    """The parameters in the planning frame: a goal behind A mirrors the horizontal wind too."""
    return params if sign > 0 else dataclasses.replace(params, wind=Wind(-params.wind.x_m_s, params.wind.h_m_s))


def _frame_of(scenario: Scenario) -> _Frame:
    dx = scenario.goal_m[0] - scenario.start_m[0]
    return _Frame(x0=float(scenario.start_m[0]), sign=-1.0 if dx < 0 else 1.0)


def _problem(scenario: Scenario, params_int: Params, glide: SlopeOptimum, integ: Integrator) -> "_Problem":
    (xa, ha), (xb, hb) = scenario.start_m, scenario.goal_m
    prob = _Problem(params=params_int, h_start=ha, x_goal=abs(xb - xa), h_goal=hb, airspeed=scenario.airspeed_m_s,
                    glide_pitch=glide.pitch_rad, glide_slope=glide.slope, tol=scenario.tol_m,
                    max_time=scenario.max_time_s, power=scenario.power_model(), min_altitude=scenario.min_altitude_m,
                    min_arrival_airspeed=scenario.min_arrival_airspeed_m_s,
                    glide_dissipative=bool(drag_along_airspeed(
                        params_int.glide, np.linspace(-np.pi / 2, params_int.limits.stall_alpha_rad, 721)).min() >= 0))
    # The best glide from A, switching at once: the same for every candidate, so flown once here.
    y_a = initial_state(0.0, ha, scenario.airspeed_m_s, np.array([glide.pitch_rad]))
    g = integ.arrive(y_a, _glide_constants(prob, 1), prob.max_time, x_stop=prob.x_goal)
    prob.h_glide_alone = float(g.y_end[H_E, 0]) if g.status[0] == RunStatus.REACHED_X else math.nan
    return prob


@dataclass
class _Problem:
    params: Params  # in the planning frame (wind mirrored)
    h_start: float
    x_goal: float  # > 0, in the planning frame
    h_goal: float
    airspeed: float
    glide_pitch: float
    glide_slope: float
    tol: float
    max_time: float
    power: PowerModel
    min_altitude: float = 0.0  # lowest altitude a path may fly [m]
    min_arrival_airspeed: float | None = None  # least airspeed at the goal [m/s]
    glide_dissipative: bool = False  # the glide set's drag along the airspeed is >= 0 at every alpha below stall
    h_glide_alone: float = math.nan  # arrival altitude of the best glide from A (NaN: it never arrives)


_STATUS_FROM_CLIMB = {
    RunStatus.REACHED_X: "never high enough",
    RunStatus.STALLED: "stalled",
    RunStatus.REVERSED: "reversed",
    RunStatus.TIME_LIMIT: "timeout",
    RunStatus.FAILED: "failed",
}


@dataclass
class _Evaluated:
    status: np.ndarray  # object array of status strings
    t_switch: np.ndarray
    t_glide: np.ndarray
    gap: np.ndarray
    v_max: np.ndarray
    climb: BatchSolution


def _glide_from(prob: _Problem, integ: Integrator, states: np.ndarray, from_pitch: np.ndarray, n_samples: int = 0) -> Arrival:
    """Switch the given climb states to the glide pitch and glide to the goal's x."""
    n = states.shape[1]
    y = reproject(states, from_pitch, np.full(n, prob.glide_pitch))
    c = _glide_constants(prob, n)
    return integ.arrive(y, c, prob.max_time, x_stop=prob.x_goal, n_samples=n_samples)


def _glide_constants(prob: _Problem, n: int):
    return mode_constants(prob.params, "glide", np.full(n, prob.glide_pitch))


class ClimbCache:
    """The climbs from A of the last plans, shared by plans whose goals lie straight above one another.

    A candidate climbs from A until the goal's x whatever the goal's altitude, so the plans of a column
    of goals (a reach map's) fly the same climbs; only the switch-time search differs. Pass one cache to
    each :func:`plan` of such a column: the grid's climbs are flown once (about a third of a plan). Keyed
    on everything a climb depends on, so a wrong hit cannot happen; ``size`` climbs are kept (a
    default grid's recorded climbs take about 6 MB).
    """

    def __init__(self, size: int = 1):
        self.size = size
        self.hits = 0
        self._entries: dict = {}

    def climbs(self, key, fly) -> BatchSolution:
        """The climbs for ``key``, flown by ``fly()`` on a miss."""
        if key in self._entries:
            self.hits += 1
            return self._entries[key]
        climb = fly()
        if len(self._entries) >= self.size:
            self._entries.pop(next(iter(self._entries)))
        self._entries[key] = climb
        return climb


def _evaluate(prob: _Problem, integ: Integrator, pitches: np.ndarray, thrusts: np.ndarray,
              climbs: ClimbCache | None = None) -> _Evaluated:
    """Climb every candidate and search its switch time (vectorised over candidates)."""
    n = pitches.size
    c_climb = mode_constants(prob.params, "climb", pitches, thrusts)
    y0 = initial_state(0.0, prob.h_start, prob.airspeed, pitches)
    if climbs is None:
        climb = integ.solve(y0, c_climb, prob.max_time, x_stop=prob.x_goal)
    else:
        key = (prob.params, prob.h_start, prob.airspeed, prob.x_goal, prob.max_time, integ, pitches.tobytes(),
               thrusts.tobytes())
        climb = climbs.climbs(key, lambda: integ.solve(y0, c_climb, prob.max_time, x_stop=prob.x_goal))
    target = prob.h_goal + 0.5 * prob.tol
    band = 0.25 * prob.tol  # converged when the arrival is within [tol/4, 3 tol/4] above the goal

    def g(runs: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        states = climb.state_at(t, runs)
        sol = _glide_from(prob, integ, states, pitches[runs])
        ok = sol.status == RunStatus.REACHED_X
        val = np.where(ok, sol.y_end[H_E] - target, np.nan)
        return val, sol.status, sol.t_end, sol.v_max

    status = np.full(n, "", dtype=object)
    t_switch = np.full(n, np.nan)
    t_glide = np.full(n, np.nan)
    gap = np.full(n, np.nan)
    v_glide = np.full(n, np.nan)

    # Switching at once is the same for every candidate (all start from the same air velocity).
    g0 = prob.h_glide_alone - target if np.isfinite(prob.h_glide_alone) else -np.inf

    # Climbing to the end: to the goal's x, or until the climb's event.
    all_runs = np.arange(n)
    g_end, _, gl_t, gl_v = g(all_runs, climb.t_end)
    feasible = np.isfinite(g_end) & (g_end >= -band)
    status[~feasible] = [_STATUS_FROM_CLIMB[RunStatus(s)] for s in climb.status[~feasible]]

    # Converged already at the late end of the bracket (the early end, switching at once, arrives
    # low by construction: goals reachable by gliding alone never get here).
    at_end = feasible & (np.abs(g_end) <= band)
    status[at_end] = "ok"
    t_switch[at_end] = climb.t_end[at_end]
    t_glide[at_end] = gl_t[at_end]
    v_glide[at_end] = gl_v[at_end]
    gap[at_end] = g_end[at_end] + 0.5 * prob.tol
    search = np.nonzero(feasible & ~at_end)[0]

    # The seed's first guess: where the climb crosses the best-glide line through the goal.
    lo = np.zeros(search.size)
    hi = climb.t_end[search].copy()
    glo = np.full(search.size, g0)
    ghi = g_end[search].copy()
    guess = _line_crossing(prob, climb, search)
    iterations = 0
    side = np.zeros(search.size)
    last_nan = np.zeros(search.size, dtype=bool)
    active = np.ones(search.size, dtype=bool)
    first = True
    while active.any() and iterations < 60:
        iterations += 1
        ai = np.nonzero(active)[0]
        if first:
            t_try = np.where(np.isfinite(guess[ai]) & (guess[ai] > lo[ai]) & (guess[ai] < hi[ai]), guess[ai],
                             0.5 * (lo[ai] + hi[ai]))
            first = False
        else:
            with np.errstate(all="ignore"):
                t_try = hi[ai] - ghi[ai] * (hi[ai] - lo[ai]) / (ghi[ai] - glo[ai])
            bad = ~np.isfinite(t_try) | (t_try <= lo[ai]) | (t_try >= hi[ai])
            t_try = np.where(bad, 0.5 * (lo[ai] + hi[ai]), t_try)
        val, _, gt, gv = g(search[ai], t_try)
        last_nan[ai] = ~np.isfinite(val)
        conv = np.isfinite(val) & (np.abs(val) <= band)
        ci = ai[conv]
        runs = search[ci]
        status[runs] = "ok"
        t_switch[runs] = t_try[conv]
        t_glide[runs] = gt[conv]
        v_glide[runs] = gv[conv]
        gap[runs] = val[conv] + 0.5 * prob.tol
        active[ci] = False
        # Illinois update of the bracket for the rest; a failed glide counts as arriving too low.
        rest = ~conv
        ri = ai[rest]
        v = np.where(np.isfinite(val[rest]), val[rest], -np.inf)
        neg = v < 0
        ghi[ri] = np.where(neg & (side[ri] < 0), 0.5 * ghi[ri], ghi[ri])
        glo[ri] = np.where(~neg & (side[ri] > 0) & np.isfinite(glo[ri]), 0.5 * glo[ri], glo[ri])
        lo[ri] = np.where(neg, t_try[rest], lo[ri])
        glo[ri] = np.where(neg, np.where(np.isfinite(v), v, glo[ri]), glo[ri])
        hi[ri] = np.where(neg, hi[ri], t_try[rest])
        ghi[ri] = np.where(neg, ghi[ri], v)
        side[ri] = np.where(neg, -1.0, 1.0)
        stuck = (hi[ri] - lo[ri]) < 1e-9 * np.maximum(1.0, hi[ri])
        if stuck.any():
            active[ri[stuck]] = False
    unresolved = np.nonzero((status[search] == ""))[0]
    status[search[unresolved]] = np.where(last_nan[unresolved], "glide fails", "no switch time")
    # the highest airspeed of each ok flight: climb sampled up to the switch, glide at its step ends
    v_max = np.full(n, np.nan)
    ok = np.nonzero(status == "ok")[0]
    if ok.size:
        vc = np.zeros(ok.size)
        for f in np.linspace(0.0, 1.0, 17):
            y = climb.state_at(f * t_switch[ok], ok)
            vc = np.maximum(vc, np.hypot(y[U_B], y[W_B]))
        v_max[ok] = np.fmax(vc, v_glide[ok])
    return _Evaluated(status=status, t_switch=t_switch, t_glide=t_glide, gap=gap, v_max=v_max, climb=climb)


# The constraints every ok candidate must meet, checked on its flight at the switch time found: the
# same sample times as its Trajectory (so no sampled path goes below the floor) and four times denser.
_CHECK_FRACTIONS = np.union1d(np.linspace(0.0, 1.0, 40), np.linspace(0.0, 1.0, 161))


def _glides_stay_above(prob: _Problem, v_max: np.ndarray) -> np.ndarray:
    """Which glides provably stay above the minimum altitude, without sampling them.

    Gliding (no thrust) with a drag along the airspeed that is nowhere negative, in air without vertical
    wind, the energy g h + V^2 / 2 never rises; so a glide arriving at h_end >= h_goal never went below
    h_end - V^2 / (2 g) at any earlier point of airspeed V. V is bounded by the highest airspeed seen at
    the integrator's steps, with a generous margin for the peaks between them.
    """
    if not prob.glide_dissipative or prob.params.wind.h_m_s != 0.0:
        return np.zeros(v_max.shape, dtype=bool)
    v = 1.2 * v_max + 1.0
    return prob.h_goal - v * v / (2.0 * prob.params.airframe.g_m_s2) >= prob.min_altitude


def _apply_constraints(prob: _Problem, integ: Integrator, ev: _Evaluated, pitches: np.ndarray) -> None:
    """Mark ok candidates whose path dips below the minimum altitude or arrives too slow (in place)."""
    ok = np.nonzero(ev.status == "ok")[0]
    if not ok.size:
        return
    ts = ev.t_switch[ok]
    frac = _CHECK_FRACTIONS[:, None]
    climb_y = ev.climb.states_at(frac * ts[None, :], ok)  # (K, 4, M)
    h_min = climb_y[:, H_E].min(axis=0)
    v_end = np.full(ok.size, np.inf)
    fly = np.nonzero(~_glides_stay_above(prob, ev.v_max[ok]) | (prob.min_arrival_airspeed is not None))[0]
    if fly.size:
        n = fly.size
        y = reproject(climb_y[-1][:, fly], pitches[ok[fly]], np.full(n, prob.glide_pitch))
        glide = integ.solve(y, _glide_constants(prob, n), prob.max_time, x_stop=prob.x_goal)
        glide_y = glide.states_at(frac * glide.t_end[None, :])
        h_min[fly] = np.minimum(h_min[fly], glide_y[:, H_E].min(axis=0))
        v_end[fly] = np.hypot(glide.y_end[U_B], glide.y_end[W_B])
    low = h_min < prob.min_altitude
    ev.status[ok[low]] = "below minimum altitude"
    if prob.min_arrival_airspeed is not None:
        slow = ~low & (v_end < prob.min_arrival_airspeed)
        ev.status[ok[slow]] = "below minimum arrival speed"


def _line_crossing(prob: _Problem, climb: BatchSolution, runs: np.ndarray, n_samples: int = 48) -> np.ndarray:
    """First time each climb crosses the best-glide line through the goal (NaN if never)."""
    if runs.size == 0:
        return np.zeros(0)
    times = np.linspace(0.0, 1.0, n_samples)[:, None] * climb.t_end[runs][None, :]
    y = climb.states_at(times, runs)  # (K, 4, M)
    e = y[:, H_E] - (prob.h_goal + prob.glide_slope * (y[:, X_E] - prob.x_goal))
    cross = (e[:-1] < 0) & (e[1:] >= 0)
    first = np.argmax(cross, axis=0)
    found = cross.any(axis=0)
    cols = np.arange(runs.size)
    e0, e1 = e[first, cols], e[first + 1, cols]
    t0, t1 = times[first, cols], times[first + 1, cols]
    with np.errstate(all="ignore"):
        t = t0 + e0 / (e0 - e1) * (t1 - t0)
    return np.where(found, t, np.nan)


def _trajectories(prob: _Problem, integ: Integrator, ev: _Evaluated, runs: np.ndarray, pitches: np.ndarray,
                  thrusts: np.ndarray, frame: _Frame, n_climb: int = 40, n_glide: int = 40) -> list[Trajectory]:
    """Sampled climb-then-glide flights of the given (ok) candidates, in the user's frame."""
    if runs.size == 0:
        return []
    ts = ev.t_switch[runs]
    c_climb = mode_constants(prob.params, "climb", pitches[runs], thrusts[runs])
    climb_t = np.linspace(0.0, 1.0, n_climb)[:, None] * ts[None, :]
    climb_y = ev.climb.states_at(climb_t, runs)  # (n, 4, M)
    glide = _glide_from(prob, integ, climb_y[-1], pitches[runs], n_samples=n_glide)
    c_glide = _glide_constants(prob, runs.size)
    # (n_climb + n_glide, M) arrays for every candidate at once, then one Trajectory per column
    t = np.concatenate([climb_t, ts[None, :] + glide.samples_t])
    y = np.concatenate([climb_y, glide.samples_y])  # (n, 4, M)
    vxc, vhc = ground_velocity(climb_y.transpose(1, 0, 2), c_climb)
    vxg, vhg = ground_velocity(glide.samples_y.transpose(1, 0, 2), c_glide)
    vx, vh = np.concatenate([vxc, vxg]), np.concatenate([vhc, vhg])
    power = prob.power.power_W(thrusts[runs])
    energy = power[None, :] * np.minimum(t, ts[None, :])
    mode = np.concatenate([np.zeros(n_climb, int), np.ones(n_glide, int)])
    x_out = frame.x_out(y[:, X_E])
    vx_out = frame.vx_out(vx)
    alpha = np.arctan2(y[:, W_B], y[:, U_B])
    speed = np.hypot(y[:, U_B], y[:, W_B])
    return [Trajectory(t_s=t[:, m], x_m=x_out[:, m], h_m=y[:, H_E, m], vx_m_s=vx_out[:, m], vh_m_s=vh[:, m],
                       u_b_m_s=y[:, U_B, m], w_b_m_s=y[:, W_B, m], alpha_rad=alpha[:, m], airspeed_m_s=speed[:, m],
                       mode=mode.copy(), energy_J=energy[:, m]) for m in range(runs.size)]


def _candidates(prob: _Problem, integ: Integrator, pitches: np.ndarray, thrusts: np.ndarray, frame: _Frame,
                trajectories: str, top_speed: float, climbs: ClimbCache | None = None) -> tuple[list[Candidate], _Evaluated]:
    """Evaluate candidates; sample the flights of 'all' ok ones, only the 'best', or 'none'."""
    ev = _evaluate(prob, integ, pitches, thrusts, climbs)
    _apply_constraints(prob, integ, ev, pitches)
    energy = prob.power.power_W(thrusts) * ev.t_switch
    ok_runs = np.nonzero(ev.status == "ok")[0]
    if trajectories == "best" and ok_runs.size:
        ok_runs = ok_runs[[int(np.argmin(energy[ok_runs]))]]
    elif trajectories == "none":
        ok_runs = ok_runs[:0]
    trajs = _trajectories(prob, integ, ev, ok_runs, pitches, thrusts, frame)
    by_run = dict(zip(ok_runs.tolist(), trajs))
    out = []
    for i in range(pitches.size):
        c = Candidate(pitch_rad=float(pitches[i]), thrust=float(thrusts[i]), status=str(ev.status[i]))
        if c.ok:
            c.t_switch_s = float(ev.t_switch[i])
            c.energy_J = float(energy[i])
            c.flight_time_s = float(ev.t_switch[i] + ev.t_glide[i])
            c.arrival_gap_m = float(ev.gap[i])
            c.trajectory = by_run.get(i)
            vm = ev.v_max[i] if c.trajectory is None else max(ev.v_max[i], float(np.max(c.trajectory.airspeed_m_s)))
            c.max_airspeed_m_s = float(vm)
            c.over_top_speed = bool(vm > top_speed)
        out.append(c)
    return out, ev


# --------------------------------------------------------------------------------------------------
# glide-only plans (goal on or below the best-glide line from A)


def _glides_there(prob: _Problem) -> bool:
    """Whether the best glide from A, switching at once, arrives at or above B (then no climb is needed)."""
    return bool(prob.h_glide_alone >= prob.h_goal)


def _glide_only(prob: _Problem, integ: Integrator, frame: _Frame, lo_pitch: float) -> tuple[Candidate | None, str]:
    """The glide pitch, between ``lo_pitch`` and the best glide, whose glide from A arrives at B."""
    from scipy.optimize import brentq

    target = prob.h_goal + 0.5 * prob.tol
    band = 0.25 * prob.tol

    def arrive(p: np.ndarray, n_samples: int = 0) -> tuple[np.ndarray, Arrival]:
        y = initial_state(0.0, prob.h_start, prob.airspeed, p)
        c = mode_constants(prob.params, "glide", p)
        sol = integ.arrive(y, c, prob.max_time, x_stop=prob.x_goal, n_samples=n_samples)
        return np.where(sol.status == RunStatus.REACHED_X, sol.y_end[H_E] - target, np.nan), sol

    grid = np.linspace(lo_pitch, prob.glide_pitch, 17)
    vals, _ = arrive(grid)
    # arrival falls as the pitch steepens below the best glide: take the bracket nearest the best glide
    ok = np.isfinite(vals)
    idx = [i for i in range(grid.size - 1) if ok[i] and ok[i + 1] and vals[i] <= 0 <= vals[i + 1]]
    if not idx:
        return None, "even the steepest glide in the pitch range arrives above the goal"
    a, b = grid[idx[-1]], grid[idx[-1] + 1]
    if abs(vals[idx[-1] + 1]) <= band:
        p = float(b)
    else:
        # a failed glide inside the bracket counts as arriving too low, as in the switch-time search
        p = float(brentq(lambda q: np.nan_to_num(arrive(np.array([q]))[0][0], nan=-1e6), a, b, xtol=1e-10))
        if not abs(arrive(np.array([p]))[0][0]) <= band:
            return None, "no glide pitch arrives within the tolerance"
    _, sol = arrive(np.array([p]), n_samples=60)
    c = mode_constants(prob.params, "glide", np.array([p]))
    tr = trajectory_from_states(sol.samples_t[:, 0], sol.samples_y[:, :, 0].T, c, mode=1)
    if tr.h_m.min() < prob.min_altitude:
        return None, (f"the glide to it dips to {tr.h_m.min():.2f} m, below the minimum altitude of "
                      f"{prob.min_altitude:g} m")
    if prob.min_arrival_airspeed is not None and tr.airspeed_m_s[-1] < prob.min_arrival_airspeed:
        return None, (f"the glide to it arrives at {tr.airspeed_m_s[-1]:.2f} m/s, below the minimum arrival "
                      f"airspeed of {prob.min_arrival_airspeed:g} m/s")
    tr.x_m, tr.vx_m_s = frame.x_out(tr.x_m), frame.vx_out(tr.vx_m_s)
    cand = Candidate(pitch_rad=p, thrust=0.0, status="ok", t_switch_s=0.0, energy_J=0.0, flight_time_s=float(sol.t_end[0]),
                     arrival_gap_m=float(sol.y_end[H_E, 0] - prob.h_goal), max_airspeed_m_s=float(tr.airspeed_m_s.max()),
                     over_top_speed=bool(tr.airspeed_m_s.max() > prob.params.limits.top_speed_m_s), trajectory=tr)
    return cand, ""


# --------------------------------------------------------------------------------------------------
# refinement


def _refine(prob: _Problem, integ: Integrator, frame: _Frame, grid: Grid, best: Candidate, top_speed: float,
            levels: int = 2, n: int = 7) -> Refinement:
    """Zoom grids around the best node, each n x n candidates in one batched evaluation.

    Level k spans +-1 grid step / ((n - 1) / 2)^k around the best so far, so two 7 x 7 levels resolve
    a ninth of a grid step. Batches, not a sequential optimiser, because one batched evaluation of 49
    candidates costs about what one candidate does alone.
    """
    pr, tr = grid.pitch_range_rad, grid.thrust_range
    dp = (pr[1] - pr[0]) / max(grid.n_pitch - 1, 1)
    dt = (tr[1] - tr[0]) / max(grid.n_thrust - 1, 1)
    best_c = best
    evaluations = 0
    for _ in range(levels):
        ps = np.unique(np.clip(np.linspace(best_c.pitch_rad - dp, best_c.pitch_rad + dp, n), *pr))
        ts = np.unique(np.clip(np.linspace(best_c.thrust - dt, best_c.thrust + dt, n), *tr))
        pp, tt = (a.ravel() for a in np.meshgrid(ps, ts, indexing="ij"))
        cands, _ = _candidates(prob, integ, pp, tt, frame, trajectories="best", top_speed=top_speed)
        evaluations += len(cands)
        ok = [c for c in cands if c.ok]
        if ok:
            c = min(ok, key=lambda c: c.energy_J)
            if c.energy_J < best_c.energy_J:
                best_c = c
        dp, dt = dp * 2 / (n - 1), dt * 2 / (n - 1)
    saving = max(best.energy_J - best_c.energy_J, 0.0)
    return Refinement(candidate=best_c, saving_J=saving, saving_pct=100.0 * saving / best.energy_J if best.energy_J > 0 else 0.0,
                      evaluations=evaluations)


# --------------------------------------------------------------------------------------------------
# findings: the physical checks of the set and of the flown plan


def _plan_findings(scenario: Scenario, params: Params, kind: str, best: Candidate | None,
                   refined: Refinement | None, glide: SlopeOptimum) -> list[Finding]:
    """The set's checks (:func:`check_params`) and those of the plan it flies (refined, else best)."""
    findings = check_params(params, scenario.power_model(), entry_airspeed_m_s=scenario.airspeed_m_s)
    flown = refined.candidate if refined is not None else best
    if flown is not None and flown.trajectory is not None:
        findings += check_flight(params, flown.trajectory, climb_pitch_rad=flown.pitch_rad, throttle=flown.thrust,
                                 glide_pitch_rad=flown.pitch_rad if kind == "glide-only" else glide.pitch_rad,
                                 energy_J=flown.energy_J, power_label=f"{scenario.power} power")
    if kind == "climb-glide" and best is not None:
        g = scenario.grid
        findings += check_grid_edge(best.pitch_rad, best.thrust, g.pitch_range_rad, g.n_pitch, g.thrust_range,
                                    g.n_thrust, params.limits.stall_alpha_rad)
    return findings


# --------------------------------------------------------------------------------------------------
# public entry point


def plan(
    scenario: Scenario | None = None,
    params: Params | None = None,
    integrator: str | Integrator = "fast",
    refine: bool = True,
    trajectories: bool = True,
    checks: bool = True,
    climbs: ClimbCache | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> PlanResult:
    """Plan the least-energy climb-glide path from A to B (seed chapter 4).

    Parameters
    ----------
    scenario : Scenario, optional
        Start, goal, initial airspeed, power model, grid, tolerance (defaults: :class:`Scenario`).
    params : Params, optional
        The flight model (default: the preset :data:`model.flight.presets.DEFAULT_PRESET`).
    integrator : {'fast', 'reference'} or Integrator
        The fast compiled integrator or the ``solve_ivp`` reference.
    refine : bool
        Also refine the best grid node to the continuous optimum.
    trajectories : bool
        Sample the flight of every ok candidate.
    checks : bool
        Run the physical checks of the set and of the flown plan (``PlanResult.findings``). A new
        coefficient set's checks cost a few percent of its plan (those of the mode whose set changed;
        each mode's are cached on its own set); studies skip them for the variants and draws whose
        findings they do not report.
    climbs : ClimbCache, optional
        Climbs shared with other plans of goals at the same x (a reach map's column); the result is the
        same with or without.
    should_stop : callable, optional
        Asked before every batched integrator call; when it returns True the plan stops there with
        :class:`PlanCancelled` (a tab that closed, a time bound).

    Returns
    -------
    PlanResult

    Raises
    ------
    PlanCancelled
        ``should_stop()`` returned True.
    """
    t_start = time.perf_counter()
    scenario = validate_scenario(Scenario() if scenario is None else scenario)
    params = validate_params(get_preset(DEFAULT_PRESET) if params is None else params)
    integ = _integrator(integrator, should_stop)
    (xa, ha), (xb, hb) = scenario.start_m, scenario.goal_m
    dx = xb - xa
    frame = _frame_of(scenario)
    sign = frame.sign
    p_int = _mirrored(params, sign)
    pr = tuple(float(v) for v in scenario.grid.pitch_range_rad)
    gr = tuple(float(v) for v in scenario.glide_pitch_range_rad)
    thr_max = float(scenario.grid.thrust_range[1])
    _load_kernels(integ)
    glide = best_glide(p_int, gr)
    steep = steepest_glide(p_int, gr)
    climb_lim = best_climb(p_int, thr_max, pr)
    goal_slope = (hb - ha) / abs(dx) if dx != 0 else (math.copysign(math.inf, hb - ha) if hb != ha else 0.0)

    def result(kind, best=None, candidates=(), warnings=(), refined=None) -> PlanResult:
        return PlanResult(scenario=scenario, params=params, kind=kind, best=best, candidates=list(candidates), glide=glide,
                          steepest_glide=steep, max_climb=climb_lim, goal_slope=goal_slope, mirrored=sign < 0,
                          refined=refined, warnings=list(warnings), integrator=integ.name,
                          findings=_plan_findings(scenario, params, kind, best, refined, glide) if checks else [],
                          elapsed_s=time.perf_counter() - t_start)

    if dx == 0:
        return result("unreachable", warnings=["The goal is straight above or below the start: unreachable in 2D flight "
                                               "(the Robird cannot hover or fly vertically)."])
    if not glide.exists:
        return result("unreachable", warnings=[f"The glide set has no stable steady glide for pitches in "
                                               f"[{gr[0]:.3f}, {gr[1]:.3f}] rad: no glide line to plan with."])
    lift = params.wind.h_m_s
    if climb_lim.exists and goal_slope > climb_lim.slope:
        limit = (f"the maximum steady climb slope {climb_lim.slope:.3f} (pitch {climb_lim.pitch_rad:.3f} rad at "
                 f"throttle {thr_max:.2f})")
        return result("unreachable", warnings=[
            f"Goal unreachable in 2D: the path to it rises {goal_slope:.3g} (rise over run), steeper than {limit}. "
            "Spiral up in 3D or move the goal." if climb_lim.slope > 0 else
            f"Goal unreachable in 2D: the path to it has the slope {goal_slope:.3g} (rise over run), above {limit}: "
            f"in this downdraft ({lift:+g} m/s) even the steepest climb loses height. Move the goal."])
    if steep.exists and goal_slope < steep.slope:
        limit = f"the steepest steady glide slope {steep.slope:.3f} (pitch {steep.pitch_rad:.3f} rad)"
        return result("unreachable", warnings=[
            f"Goal unreachable in 2D: the path to it falls {-goal_slope:.3g} (drop over run), steeper than {limit}. "
            "Spiral down in 3D or move the goal." if steep.slope < 0 else
            f"Goal unreachable in 2D: the path to it has the slope {goal_slope:.3g} (rise over run), below {limit}: "
            f"in this updraft ({lift:+g} m/s) every glide gains height faster. Move the goal."])

    prob = _problem(scenario, p_int, glide, integ)
    warnings: list[str] = []
    if not climb_lim.exists:
        warnings.append(f"The climb set has no stable steady climb at throttle {thr_max:.2f}: the maximum climb slope "
                        "is unknown, so reachability is decided by simulation alone.")
    top = params.limits.top_speed_m_s

    # Gliding alone from A, at the best glide: if it arrives at or above B, no energy is needed.
    if _glides_there(prob):
        cand, why = _glide_only(prob, integ, frame, lo_pitch=gr[0])
        if cand is None:
            return result("unreachable", warnings=[f"The goal lies below the best-glide line from the start, but {why}."])
        msg = (f"The goal lies on or below the best-glide line from the start: glide at pitch {cand.pitch_rad:.4f} rad "
               f"({math.degrees(cand.pitch_rad):.2f} deg) all the way, no energy needed.")
        if cand.over_top_speed:
            msg += f" The glide reaches {cand.max_airspeed_m_s:.1f} m/s, past the top speed of {top:.1f} m/s."
        return result("glide-only", best=cand, candidates=[cand], warnings=warnings + [msg])

    pitches, thrusts = (a.ravel() for a in np.meshgrid(scenario.grid.pitches(), scenario.grid.thrusts(), indexing="ij"))
    cands, ev = _candidates(prob, integ, pitches, thrusts, frame, trajectories="all" if trajectories else "best",
                            top_speed=top, climbs=climbs)
    ok = [c for c in cands if c.ok]
    if not ok:
        counts = {s: int(np.sum(ev.status == s)) for s in CANDIDATE_STATUSES if np.any(ev.status == s)}
        detail = ", ".join(f"{v} {k}" for k, v in counts.items())
        if counts.get("stalled", 0) == len(cands):
            warnings.append(f"This coefficient set stalls every candidate ({detail}).")
        else:
            warnings.append(f"No candidate reaches the goal ({detail}).")
        return result("climb-glide", candidates=cands, warnings=warnings)
    best = min(ok, key=lambda c: c.energy_J)  # always sampled
    fast = [c for c in ok if c.over_top_speed]
    if best.over_top_speed:
        warnings.append(f"The best path reaches {best.max_airspeed_m_s:.1f} m/s airspeed, past the airframe's top speed "
                        f"of {top:.1f} m/s ({top * 3.6:.0f} km/h): the climb set keeps accelerating.")
    if fast:
        warnings.append(f"{len(fast)} of {len(ok)} feasible candidates pass the top speed of {top:.1f} m/s.")
    refined = _refine(prob, integ, frame, scenario.grid, best, top) if refine else None
    return result("climb-glide", best=best, candidates=cands, warnings=warnings, refined=refined)


def refine_plan(result: PlanResult, power: str | None = None, cubic_a2_W: float | None = None,
                integrator: str | Integrator = "fast", should_stop: Callable[[], bool] | None = None) -> Refinement | None:
    """The continuous optimum of an existing climb-glide plan, under another power model if given.

    A candidate's switch time does not depend on the power model (energy = P(throttle) * t_switch), so
    the grid's best node under ``power`` comes from ``result`` without re-planning; only the zoom
    around it is new. None when the plan has no ok candidate or is not a climb-glide plan.
    ``should_stop`` is asked as in :func:`plan` (:class:`PlanCancelled` when it returns True).
    """
    if result.kind != "climb-glide" or not any(c.ok for c in result.candidates):
        return None
    scenario = dataclasses.replace(
        result.scenario,
        power=result.scenario.power if power is None else power,
        cubic_a2_W=result.scenario.cubic_a2_W if cubic_a2_W is None else cubic_a2_W,
    )
    validate_scenario(scenario)
    integ = _integrator(integrator, should_stop)
    pm = scenario.power_model()
    rescored = [dataclasses.replace(c, energy_J=float(pm.power_W(c.thrust) * c.t_switch_s)) for c in result.candidates if c.ok]
    best = min(rescored, key=lambda c: c.energy_J)
    frame = _frame_of(scenario)
    prob = _problem(scenario, _mirrored(result.params, frame.sign), result.glide, integ)
    return _refine(prob, integ, frame, scenario.grid, best, result.params.limits.top_speed_m_s)


def evaluate_candidates(
    scenario: Scenario,
    params: Params,
    pitches: np.ndarray,
    thrusts: np.ndarray,
    integrator: str | Integrator = "fast",
    trajectories: bool = False,
) -> list[Candidate]:
    """Evaluate arbitrary (pitch, throttle) climbs for the scenario's A and B (no grid, no refinement).

    Used by studies and tests. The goal must need a climb: one reachable by gliding alone from A is a
    ValueError (plan it with :func:`plan`).
    """
    scenario = validate_scenario(scenario)
    params = validate_params(params)
    integ = get_integrator(integrator) if isinstance(integrator, str) else integrator
    if scenario.goal_m[0] == scenario.start_m[0]:
        raise ValueError("goal_m: straight above or below the start, unreachable in 2D")
    frame = _frame_of(scenario)
    p_int = _mirrored(params, frame.sign)
    _load_kernels(integ)
    glide = best_glide(p_int, tuple(float(v) for v in scenario.glide_pitch_range_rad))
    if not glide.exists:
        raise ValueError("params.glide: no stable steady glide in the glide pitch range")
    prob = _problem(scenario, p_int, glide, integ)
    if _glides_there(prob):
        raise ValueError("goal_m: reachable by gliding alone from the start; plan it with plan()")
    cands, _ = _candidates(prob, integ, np.asarray(pitches, float).ravel(), np.asarray(thrusts, float).ravel(), frame,
                           trajectories="all" if trajectories else "none", top_speed=params.limits.top_speed_m_s)
    return cands
