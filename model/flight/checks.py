"""Physical checks of a parameter set and of a plan, reported as findings.

A :class:`Finding` says what is wrong in plain words, with a stable ``code`` a script can test and the
``mode`` it concerns ('glide', 'climb', 'power' or None for the plan as a whole).

Checks of a parameter set (:func:`check_params`), over what the bird can fly: angles of attack and
pitches from minus to plus the stall angle (climbs start level, so alpha starts at the pitch, and a
switch from a steep climb puts the glide at the glide pitch minus the climb's path angle, far below
zero), throttles in [0, 1], still air:

* ``drag-negative``: the drag along the airspeed, ``D = k m V^2 Dw(alpha)`` with
  ``Dw = Cd cos^3(alpha) + CL cos^2(alpha) sin(alpha) + CdL sin^2(alpha) |sin(alpha)|``, is negative
  somewhere: there the aerodynamic force does positive work on the bird (it flies on for nothing).
  This is the drag of wind axes, not the body-axis coefficient ``Cd1 + Cd2 alpha``: a body-axis
  axial force that points forward at larger alpha is ordinary for a lifting wing (the normal force
  tilts forward in body axes) and adds no energy as long as ``Dw`` stays positive;
* ``lift-slope-negative``: ``CL2 < 0``, a lift that falls as alpha rises;
* ``induced-drag-negative``: ``CdL < 0``, a body-z velocity that grows instead of being damped;
* ``thrust-negative``: ``F_N < 0`` (the climb set);
* ``glide-ratio-implausible``: the best still-air glide ratio outside :data:`GLIDE_RATIO_RANGE`, or no
  stable steady glide at all;
* ``equilibria-multiple``: more than one stable steady state at a pitch (and throttle) in the range (an
  unstable one beside a stable one is never reached, so it is no ambiguity);
* ``power-negative``: the power model draws less than 0 W somewhere on throttle [0, 1].

Checks of a plan's flown path (:func:`check_flight`): ``efficiency-over-1`` (the thrust's work along
the climb exceeds the electrical energy charged for it), ``energy-below-floor`` (the electrical energy
is below the mechanical energy the flight gains relative to the air, ``m g dh`` for a flight in still air
that arrives as fast as it left) and ``outside-envelope`` (the plan flies at an angle of attack,
airspeed, pitch or throttle outside the data the set was fitted on, :attr:`Params.envelope`); and of
its grid (:func:`check_grid_edge`): ``optimum-on-grid-edge``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from model.flight.dynamics import initial_state, mode_constants
from model.flight.integrate import FastIntegrator, RunStatus
from model.flight.params import AeroCoefficients, Params, validate_params
from model.flight.steady import all_equilibria, steady_state

__all__ = [
    "Finding",
    "GLIDE_RATIO_RANGE",
    "SET_CODES",
    "PLAN_CODES",
    "drag_along_airspeed",
    "check_params",
    "check_flight",
    "check_grid_edge",
    "thrust_work_J",
    "energy_floor_J",
]


@dataclass(frozen=True)
class Finding:
    """One finding of a physical check.

    Attributes
    ----------
    mode : str or None
        'glide', 'climb', 'power', or None when it concerns the plan as a whole.
    code : str
        Stable identifier, e.g. 'drag-negative', 'optimum-on-grid-edge'.
    message : str
        One line in plain words, with the numbers behind it.
    """

    mode: str | None
    code: str
    message: str

    def to_dict(self) -> dict:
        return {"mode": self.mode, "code": self.code, "message": self.message}


#: Codes of :func:`check_params` and of the per-plan checks.
SET_CODES = ("drag-negative", "lift-slope-negative", "induced-drag-negative", "thrust-negative",
             "glide-ratio-implausible", "equilibria-multiple", "power-negative")
PLAN_CODES = ("efficiency-over-1", "energy-below-floor", "outside-envelope", "optimum-on-grid-edge")

#: Plausible best glide ratios (distance over height lost) [-]. Above: the best lift-to-drag ratio of a
#: wing of aspect ratio A is 0.5 sqrt(pi e A / CD0); the Robird's 1.2 m span over 0.22 m^2 is A = 6.5,
#: and even a clean wing (CD0 = 0.02, e = 0.85, neither likely for a flapping, feathered airframe at
#: these Reynolds numbers) gives 14.7, so 15 is generous. Below: a best glide steeper than 1 in 2
#: (27 deg) is a body that barely lifts; no bird or glider model is that poor.
GLIDE_RATIO_RANGE = (2.0, 15.0)

_MODES = ("glide", "climb")


# --------------------------------------------------------------------------------------------------
# checks of a parameter set


def drag_along_airspeed(aero: AeroCoefficients, alpha_rad: np.ndarray | float) -> np.ndarray:
    """The drag coefficient along the airspeed ``Dw(alpha)`` of eqs 3.3-3.4 [-].

    The aerodynamic force's power on the air velocity is ``-k m V^3 Dw(alpha)``, so ``Dw >= 0`` is what
    keeps the aerodynamics from adding energy: ``Dw = Cd cos^3 + CL cos^2 sin + CdL sin^2 |sin|`` with
    ``Cd = Cd1 + Cd2 alpha`` and ``CL = CL1 + CL2 alpha``.
    """
    a = np.asarray(alpha_rad, dtype=float)
    ca, sa = np.cos(a), np.sin(a)
    cd = aero.Cd1 + aero.Cd2 * a
    cl = aero.CL1 + aero.CL2 * a
    return cd * ca**3 + cl * ca**2 * sa + aero.CdL * sa * sa * np.abs(sa)


def _checked(params: Params) -> Params:
    """Validate ``params`` as :func:`validate_params` does, except the signs the checks report."""
    if not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    unsigned = {m: dataclasses.replace(params.aero(m), CdL=abs(params.aero(m).CdL), F_N=abs(params.aero(m).F_N))
                for m in _MODES if isinstance(params.aero(m), AeroCoefficients)}
    validate_params(dataclasses.replace(params, **unsigned))
    return params


def _range(name: str, value, lo_bound: float, hi_bound: float) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected (low, high), got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo_bound <= lo <= hi <= hi_bound):
        raise ValueError(f"{name}: need {lo_bound:g} <= low <= high <= {hi_bound:g}, got ({lo!r}, {hi!r})")
    return lo, hi


def _intervals(x: np.ndarray, mask: np.ndarray) -> str:
    """The stretches of ``x`` where ``mask`` holds, as '[a, b]' text."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return ", ".join(f"[{x[i]:.3f}, {x[j - 1]:.3f}]" for i, j in zip(edges[::2], edges[1::2]))


def _aero_findings(mode: str, aero: AeroCoefficients, alpha_range: tuple[float, float]) -> list[Finding]:
    out = []
    a = np.linspace(alpha_range[0], alpha_range[1], 1201)
    dw = drag_along_airspeed(aero, a)
    neg = dw < 0
    if neg.any():
        i = int(np.argmin(dw))
        out.append(Finding(mode, "drag-negative", (
            f"The {mode} set's drag along the airspeed is negative for alpha in {_intervals(a, neg)} rad (least "
            f"{dw[i]:.4f} at {a[i]:+.3f} rad; checked over [{alpha_range[0]:.3f}, {alpha_range[1]:.3f}] rad): "
            "there its aerodynamic force pushes the bird along its path and adds energy.")))
    if aero.CL2 < 0:
        out.append(Finding(mode, "lift-slope-negative", (
            f"The {mode} set's lift slope CL2 = {aero.CL2:.4g} /rad is negative: its lift falls as the angle of "
            "attack rises, which no wing below the stall does.")))
    if aero.CdL < 0:
        out.append(Finding(mode, "induced-drag-negative", (
            f"The {mode} set's induced drag CdL = {aero.CdL:.4g} is negative: it pushes the body-z velocity up "
            "instead of damping it.")))
    if mode == "climb" and aero.F_N < 0:
        out.append(Finding(mode, "thrust-negative", f"The climb set's thrust F_N = {aero.F_N:.4g} N is negative."))
    return out


def _steady_roots(still: Params, mode: str, pitch_range: tuple[float, float],
                  throttle_range: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, list]:
    """Every steady state at the checked pitches (and throttles of the climb): pitches, throttles, roots."""
    if mode == "glide":
        pitches, throttles = np.linspace(*pitch_range, 121), np.zeros(121)
    else:
        pp, tt = np.meshgrid(np.linspace(*pitch_range, 31), np.linspace(*throttle_range, 6), indexing="ij")
        pitches, throttles = pp.ravel(), tt.ravel()
    return pitches, throttles, all_equilibria(mode_constants(still, mode, pitches, throttles))


def _glide_ratio_findings(still: Params, pitches: np.ndarray, roots: list) -> list[Finding]:
    lo, hi = GLIDE_RATIO_RANGE
    # the best still-air glide over the checked pitches, from the steady states the planner would use
    slope = np.full(pitches.size, np.nan)
    for i, r in enumerate(roots):
        stable = [x for x in r if x[3]]
        if stable:
            _, u, w, _ = min(stable, key=lambda x: abs(x[0]))
            vx = math.cos(pitches[i]) * u + math.sin(pitches[i]) * w
            if vx > 0:
                slope[i] = (math.sin(pitches[i]) * u - math.cos(pitches[i]) * w) / vx
    descending = np.isfinite(slope) & (slope < 0)
    if not descending.any():
        return [Finding("glide", "glide-ratio-implausible", (
            f"The glide set has no stable steady glide at any pitch in [{pitches[0]:.3f}, {pitches[-1]:.3f}] rad: "
            "it cannot glide."))]
    k = int(np.argmax(np.where(descending, slope, -np.inf)))
    # one zoom of 21 pitches between the neighbours of the best checked pitch resolves it to 1e-3 rad
    near = steady_state(still, "glide", np.linspace(pitches[max(k - 1, 0)], pitches[min(k + 1, pitches.size - 1)], 21))
    score = np.where(near.stable & np.isfinite(near.slope) & (near.slope < 0), near.slope, -np.inf)
    j = int(np.argmax(score))
    if score[j] >= slope[k]:
        best_slope, pitch, speed = float(near.slope[j]), float(near.pitch_rad[j]), float(near.airspeed_m_s[j])
    else:
        best_slope, pitch, speed = float(slope[k]), float(pitches[k]), math.nan
    ratio = -1.0 / best_slope
    if lo <= ratio <= hi:
        return []
    which = (f"above {hi:g}, more than a clean wing of the Robird's aspect ratio (6.5) can give" if ratio > hi else
             f"below {lo:g}, steeper than a body that lifts at all")
    return [Finding("glide", "glide-ratio-implausible", (
        f"The glide set's best still-air glide ratio is {ratio:.2f} (pitch {pitch:+.3f} rad"
        + (f", {speed:.1f} m/s" if math.isfinite(speed) else "") + f"), {which}."))]


def _settles_at(params: Params, mode: str, pitch: float, throttle: float, airspeed: float) -> float:
    """Angle of attack [rad] a flight entered level at ``airspeed`` settles at after 120 s (NaN if it stops)."""
    c = mode_constants(params, mode, np.array([pitch]), np.array([throttle]))
    sol = FastIntegrator().solve(initial_state(0.0, 0.0, airspeed, np.array([pitch])), c, 120.0, record=False)
    if sol.status[0] != RunStatus.TIME_LIMIT:
        return math.nan
    return float(np.arctan2(sol.y_end[1, 0], sol.y_end[0, 0]))


def _equilibria_findings(still: Params, mode: str, pitches: np.ndarray, throttles: np.ndarray, roots: list,
                         entry_airspeed: float | None) -> list[Finding]:
    # An unstable equilibrium beside a stable one (near the stall every wing has one) is no ambiguity: the
    # least disturbance leaves it, so the bird settles at the stable one the planner uses. Only several
    # stable states leave open which one a flight reaches.
    multi = [i for i, r in enumerate(roots) if sum(x[3] for x in r) > 1]
    if not multi:
        return []
    i = multi[0]
    where = f"pitch {pitches[i]:+.3f} rad" + (f", throttle {throttles[i]:.2f}" if mode == "climb" else "")
    states = "; ".join(f"alpha {a:+.3f} rad at {math.hypot(u, w):.1f} m/s ({'stable' if s else 'unstable'})"
                       for a, u, w, s in roots[i])
    stable = [r for r in roots[i] if r[3]]
    used = min(stable, key=lambda r: abs(r[0]))
    why = f"the planner's steady searches (best glide, maximum climb) use the stable one of smallest |alpha| ({used[0]:+.3f} rad)"
    if entry_airspeed is not None:
        got = _settles_at(still, mode, float(pitches[i]), float(throttles[i]), entry_airspeed)
        if math.isfinite(got):
            reached = min(stable, key=lambda r: abs(r[0] - got))
            same = ("the same one" if reached is used else
                    "a different one: the steady slopes the planner uses may not be the ones flown")
            why += f"; entered level at {entry_airspeed:g} m/s the bird settles at {got:+.3f} rad, {same}."
        else:
            why += f"; entered level at {entry_airspeed:g} m/s the bird stalls or reverses before it settles."
    else:
        why += "; which one the bird reaches depends on how it enters the mode."
    n = len(pitches)
    return [Finding(mode, "equilibria-multiple", (
        f"The {mode} set has several stable steady states at {len(multi)} of {n} checked "
        f"{'pitches' if mode == 'glide' else '(pitch, throttle) pairs'}, e.g. {where}: {states}; {why}"))]


def _power_findings(power_model) -> list[Finding]:
    t = np.linspace(0.0, 1.0, 2001)
    p = np.asarray(power_model.power_W(t), dtype=float)
    neg = p < -1e-9
    if not neg.any():
        return []
    i = int(np.argmin(p))
    return [Finding("power", "power-negative", (
        f"The power model ({power_model.describe()}) draws less than 0 W for throttle in {_intervals(t, neg)} "
        f"(least {p[i]:.1f} W at {t[i]:.3f}): a motor there would charge the battery while it flies."))]


@lru_cache(maxsize=256)
def _mode_findings(airframe, mode: str, aero: AeroCoefficients, limits, alpha_range, pitch_range, throttle_range,
                   entry_airspeed) -> tuple[tuple[Finding, ...], tuple[Finding, ...]]:
    """One mode's findings of a set: (its coefficients', its steady states').

    Cached on what they depend on (the airframe, that mode's set, the limits): a slider that changes the
    climb set re-plans with a new set at every step, and the glide's scans need not run again.
    """
    still = Params(airframe=airframe, limits=limits, **{mode: aero})  # the airframe's own physics, not the day's wind
    pitches, throttles, roots = _steady_roots(still, mode, pitch_range, throttle_range)
    steady = _glide_ratio_findings(still, pitches, roots) if mode == "glide" else []
    steady += _equilibria_findings(still, mode, pitches, throttles, roots, entry_airspeed)
    return tuple(_aero_findings(mode, aero, alpha_range)), tuple(steady)


@lru_cache(maxsize=128)
def _set_findings(params: Params, power_model, alpha_range, pitch_range, throttle_range, entry_airspeed) -> tuple[Finding, ...]:
    parts = {mode: _mode_findings(params.airframe, mode, params.aero(mode), params.limits, alpha_range, pitch_range,
                                  throttle_range, entry_airspeed) for mode in _MODES}
    # every mode's coefficient findings first, then every mode's steady-state ones
    out = [f for mode in _MODES for f in parts[mode][0]] + [f for mode in _MODES for f in parts[mode][1]]
    if power_model is not None:
        out += _power_findings(power_model)
    return tuple(out)


def check_params(
    params: Params,
    power_model=None,
    *,
    alpha_range_rad: tuple[float, float] | None = None,
    pitch_range_rad: tuple[float, float] | None = None,
    throttle_range: tuple[float, float] = (0.0, 1.0),
    entry_airspeed_m_s: float | None = None,
) -> list[Finding]:
    """The physical checks of a parameter set (see the module docstring); empty when it passes.

    Parameters
    ----------
    params : Params
        The set to check (fitted sets too: the coefficient signs are reported, not refused).
    power_model : PowerModel, optional
        Also check the power model (``power-negative``).
    alpha_range_rad : (float, float), optional
        Angles of attack the drag is checked over [rad]; default minus to plus the stall angle.
    pitch_range_rad : (float, float), optional
        Pitches of the steady-flight checks (best glide, equilibria) [rad]; default minus to plus the
        stall angle (a climb from level flight at a higher pitch starts stalled).
    throttle_range : (float, float)
        Throttles of the climb's equilibria check [-].
    entry_airspeed_m_s : float, optional
        Where a pitch has several stable steady states, fly into it from level flight at this
        airspeed [m/s] to say which the bird reaches.

    Returns
    -------
    list of Finding
    """
    params = _checked(params)
    stall = params.limits.stall_alpha_rad
    alpha = _range("alpha_range_rad", (-stall, stall) if alpha_range_rad is None else alpha_range_rad, -math.pi / 2, math.pi / 2)
    pitch = _range("pitch_range_rad", (-stall, stall) if pitch_range_rad is None else pitch_range_rad,
                   -math.pi / 2 + 1e-9, math.pi / 2 - 1e-9)
    thr = _range("throttle_range", throttle_range, 0.0, 1.0)
    speed = None
    if entry_airspeed_m_s is not None:
        speed = float(entry_airspeed_m_s)
        if not (math.isfinite(speed) and speed > 0):
            raise ValueError(f"entry_airspeed_m_s: must be > 0, got {entry_airspeed_m_s!r}")
    if power_model is not None and not hasattr(power_model, "power_W"):
        raise ValueError(f"power_model: expected a PowerModel, got {type(power_model).__name__}")
    return list(_set_findings(params, power_model, alpha, pitch, thr, speed))


# --------------------------------------------------------------------------------------------------
# checks of a flown plan


def thrust_work_J(params: Params, trajectory, throttle: float) -> float:
    """Work of the thrust along the climb samples (``mode == 0``) of ``trajectory`` [J].

    The thrust ``F_N * throttle`` acts along body x, so its power on the air velocity is
    ``F_N * throttle * u_b``; integrated by the trapezoidal rule over the samples.
    """
    climb = np.asarray(trajectory.mode) == 0
    if climb.sum() < 2:
        return 0.0
    t = np.asarray(trajectory.t_s)[climb]
    u = np.asarray(trajectory.u_b_m_s)[climb]
    force = params.climb.F_N * float(throttle)
    return float(force * np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(t)))


def energy_floor_J(params: Params, trajectory) -> tuple[float, dict]:
    """The least electrical energy of a flight, from its first and last sample [J], and its parts.

    With aerodynamics that do not add energy and a propulsion chain of efficiency at most 1, the
    electrical energy is at least the mechanical energy gained relative to the air:
    ``m g (dh - w_h T) + m (V_end^2 - V_start^2) / 2`` (``w_h`` the vertical wind, ``V`` airspeeds),
    and at least 0. In still air, arriving as fast as it left, this is ``m g dh``.
    """
    af = params.airframe
    t = np.asarray(trajectory.t_s)
    v = np.asarray(trajectory.airspeed_m_s)
    h = np.asarray(trajectory.h_m)
    duration = float(t[-1] - t[0])
    potential = af.mass_kg * af.g_m_s2 * float(h[-1] - h[0])
    updraft = af.mass_kg * af.g_m_s2 * params.wind.h_m_s * duration
    kinetic = 0.5 * af.mass_kg * float(v[-1] ** 2 - v[0] ** 2)
    floor = max(0.0, potential - updraft + kinetic)
    return floor, {"potential_J": potential, "updraft_J": updraft, "kinetic_J": kinetic}


def _envelope_findings(params: Params, trajectory, climb_pitch_rad: float, throttle: float,
                       glide_pitch_rad: float) -> list[Finding]:
    if params.envelope is None:
        return []
    mode_of = np.asarray(trajectory.mode)
    out = []
    for k, mode in enumerate(_MODES):
        env = params.envelope.of(mode)
        flown = mode_of == (1 if mode == "glide" else 0)
        if env is None or not flown.any():
            continue
        pitch = glide_pitch_rad if mode == "glide" else climb_pitch_rad
        thr = 0.0 if mode == "glide" else throttle
        alpha = np.asarray(trajectory.alpha_rad)[flown]
        speed = np.asarray(trajectory.airspeed_m_s)[flown]
        spans = {"alpha_rad": (float(alpha.min()), float(alpha.max()), "rad", "alpha"),
                 "airspeed_m_s": (float(speed.min()), float(speed.max()), "m/s", "airspeed"),
                 "pitch_rad": (pitch, pitch, "rad", "pitch"), "throttle": (thr, thr, "", "throttle")}
        outside = []
        for name, (lo, hi, unit, label) in spans.items():
            elo, ehi = getattr(env, name)
            slack = 1e-9 * max(1.0, abs(elo), abs(ehi))
            if lo < elo - slack or hi > ehi + slack:
                flown_txt = f"{lo:.3f}" if lo == hi else f"{lo:.3f} to {hi:.3f}"
                outside.append(f"{label} {flown_txt}{' ' + unit if unit else ''} (fitted {elo:.3f} to {ehi:.3f})")
        if outside:
            out.append(Finding(mode, "outside-envelope", (
                f"The plan flies the {mode} outside the data its set was fitted on: {'; '.join(outside)}. "
                "There the coefficients are extrapolated.")))
    return out


def check_flight(
    params: Params,
    trajectory,
    *,
    climb_pitch_rad: float,
    throttle: float,
    glide_pitch_rad: float,
    energy_J: float,
    power_label: str = "",
) -> list[Finding]:
    """Checks of one flown plan: ``efficiency-over-1``, ``energy-below-floor``, ``outside-envelope``.

    Parameters
    ----------
    params : Params
        The flight model the plan was made with (wind included).
    trajectory : model.flight.integrate.Trajectory
        The sampled flight, climb (``mode == 0``) then glide (``mode == 1``).
    climb_pitch_rad, throttle : float
        The climb's pitch [rad] and throttle [-].
    glide_pitch_rad : float
        The glide's pitch [rad].
    energy_J : float
        The electrical energy charged for the flight [J].
    power_label : str
        Names the power model in the messages (e.g. 'linear power').
    """
    if trajectory is None or np.asarray(trajectory.t_s).size < 2:
        return []
    who = f"{power_label}: " if power_label else ""
    out: list[Finding] = []
    work = thrust_work_J(params, trajectory, throttle)
    if work > 0 and (energy_J <= 0 or work > energy_J * (1 + 1e-9)):
        ratio = f"{work / energy_J:.2f}" if energy_J > 0 else "unbounded"
        out.append(Finding(None, "efficiency-over-1", (
            f"{who}the thrust does {work:.1f} J of work along the climb, but the power model charges {energy_J:.1f} J "
            f"for it: a propulsive efficiency of {ratio}, above 1. The thrust constant F_N = {params.climb.F_N:.4g} N "
            "and the power curve cannot both be right.")))
    floor, parts = energy_floor_J(params, trajectory)
    if energy_J < floor * (1 - 1e-9):
        detail = f"m g dh = {parts['potential_J']:.1f} J"
        if parts["kinetic_J"]:
            detail += f", {parts['kinetic_J']:+.1f} J of kinetic energy"
        if parts["updraft_J"]:
            detail += f", less {parts['updraft_J']:.1f} J from the vertical wind"
        out.append(Finding(None, "energy-below-floor", (
            f"{who}the plan's {energy_J:.1f} J is below the {floor:.1f} J it gains in height and speed relative to "
            f"the air ({detail}): no propulsion chain of efficiency at most 1 flies it; the flight model or the "
            "power curve supplies the difference.")))
    out += _envelope_findings(params, trajectory, climb_pitch_rad, throttle, glide_pitch_rad)
    return out


def check_grid_edge(
    pitch_rad: float,
    throttle: float,
    pitch_range_rad: tuple[float, float],
    n_pitch: int,
    thrust_range: tuple[float, float],
    n_thrust: int,
    stall_alpha_rad: float,
) -> list[Finding]:
    """``optimum-on-grid-edge`` when the best grid node lies on an edge the bird could fly beyond.

    Edges that are physical limits are not findings: throttle 0 and 1, and a highest pitch at or above
    the stall angle (climbs start level, so a climb at a higher pitch starts stalled). A range of one
    node is the user's choice, not an edge.
    """
    edges = []
    (plo, phi), (tlo, thi) = pitch_range_rad, thrust_range
    if n_pitch > 1:
        if pitch_rad >= phi - 1e-12 and phi < stall_alpha_rad - 1e-9:
            edges.append(f"the highest pitch of the grid ({phi:+.3f} rad; climbs can fly up to the stall angle "
                         f"{stall_alpha_rad:.3f} rad)")
        elif pitch_rad <= plo + 1e-12 and plo > -math.pi / 2 + 1e-6:
            edges.append(f"the lowest pitch of the grid ({plo:+.3f} rad)")
    if n_thrust > 1:
        if throttle <= tlo + 1e-12 and tlo > 0.0:
            edges.append(f"the lowest throttle of the grid ({tlo:.3f}; the motor goes down to 0)")
        elif throttle >= thi - 1e-12 and thi < 1.0:
            edges.append(f"the highest throttle of the grid ({thi:.3f}; the motor goes up to 1)")
    if not edges:
        return []
    return [Finding(None, "optimum-on-grid-edge", (
        f"The best grid node (pitch {pitch_rad:+.3f} rad, throttle {throttle:.3f}) is on {' and '.join(edges)}: "
        "the optimum may lie beyond the grid, which the refinement does not leave; widen --pitch-range or "
        "--thrust-range."))]
