"""The seed report's studies of chapter 4.1, computed on the fast planner: pure computation, no printing.

* :func:`energy_surface`: energy over (pitch, throttle) for every power model (figures 4.5-4.7);
* :func:`thrust_study`: per throttle, the pitch of the shortest climb, that climb time and the energy of
  every power model (figures 4.8-4.10), and the seed's shortcut (power times shortest-climb time)
  against the full plan;
* :func:`sensitivity_study`: coefficients changed one at a time by given percentages (Table 4.3) with
  a tornado summary; :func:`monte_carlo` spreads the plan under a fitted set's covariance instead;
* :func:`mission_summary`: the best plan's energy against the physical floor and a battery.

One plan serves every power model
---------------------------------
The seed's power depends on the throttle alone and gliding is free, so a candidate's energy is
``P(throttle) * t_switch`` and its switch time does not depend on the power model. Each study
therefore plans once per flight model (per coefficient variant, per Monte Carlo sample) and
multiplies that plan's switch-time grid by each power curve (:func:`_grid_optima`). Only the
*continuous* optimum (the planner's refinement) differs per power model, because where the zoom
goes depends on P; with ``refine=True`` each further power model costs one more refinement of the
same plan (:func:`model.planning.planner.refine_plan`), not another grid.

Every study takes an optional ``progress(done, total)`` callback; the CLI prints it.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy.interpolate import PchipInterpolator

from model.flight.params import COEFFICIENT_NAMES, Params, finite_float, validate_params
from model.planning.planner import Candidate, PlanResult, Scenario, plan, refine_plan, validate_scenario
from model.flight.power import POWER_KINDS, PowerModel, make_power_model

__all__ = [
    "Progress",
    "Optimum",
    "EnergySurface",
    "energy_surface",
    "ThrustStudy",
    "thrust_study",
    "SEED_COEFFICIENTS",
    "SEED_CHANGES_PCT",
    "DEFAULT_CHANGES_PCT",
    "all_coefficients",
    "parse_coefficient",
    "CoefficientChange",
    "SensitivityRow",
    "TornadoBar",
    "SensitivityStudy",
    "sensitivity_study",
    "tornado",
    "MonteCarloStudy",
    "monte_carlo",
    "monte_carlo_from_fit",
    "DEFAULT_BATTERY_WH",
    "MissionRow",
    "MissionSummary",
    "summarize_plan",
    "mission_summary",
]

#: ``progress(done, total)``, called after each unit of work (a plan, a variant, a sample).
Progress = Callable[[int, int], None]

#: Threads that run plans side by side. The fast integrator's kernels release the GIL, but a new
#: coefficient set first spends most of its plan (about 150 of 200 ms) in the planner's numpy
#: steady-flight search, which holds it; measured on 2 cores: 1.0-1.15x for new sets, so no pool
#: by default (see the README's studies section). Pass ``workers=2`` to try.
DEFAULT_WORKERS = 1


# --------------------------------------------------------------------------------------------------
# small helpers


def _num(v: Any) -> float | None:
    """A JSON number: None for NaN/inf/None."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _nested(a: np.ndarray) -> list:
    """An array as nested lists with None for NaN (JSON has no NaN)."""
    return [_nested(r) for r in a] if a.ndim > 1 else [_num(v) for v in a]


def _flat_dict(obj) -> dict:
    """A flat dataclass as JSON: NaN/inf floats become None."""
    return {f.name: (_num(v) if isinstance(v, float) else v)
            for f, v in ((f, getattr(obj, f.name)) for f in dataclasses.fields(obj))}


def _check_int(name: str, value: Any, minimum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or (minimum is not None and value < minimum):
        bound = "" if minimum is None else f" >= {minimum}"
        raise ValueError(f"{name}: must be an integer{bound}, got {value!r}")
    return int(value)


def _check_powers(powers: Sequence[str]) -> tuple[str, ...]:
    powers = tuple(powers)
    if not powers:
        raise ValueError("powers: at least one power model is needed")
    bad = [p for p in powers if p not in POWER_KINDS]
    if bad:
        raise ValueError(f"powers: expected some of {', '.join(POWER_KINDS)}, got {', '.join(map(repr, bad))}")
    if len(set(powers)) != len(powers):
        raise ValueError(f"powers: each power model once, got {', '.join(powers)}")
    return powers


def _models(scenario: Scenario, powers: Sequence[str]) -> dict[str, PowerModel]:
    return {k: make_power_model(k, cubic_a2_W=scenario.cubic_a2_W) for k in powers}


def _scenario_dict(s: Scenario) -> dict:
    return dataclasses.asdict(s)


def _run_all(jobs: Sequence[Callable[[], Any]], workers: int, progress: Progress | None) -> list:
    """Run ``jobs`` (in order of the result), ``workers`` at a time, reporting each finished one."""
    total = len(jobs)
    out: list = [None] * total
    if progress:
        progress(0, total)
    if workers <= 1 or total <= 1:
        for i, job in enumerate(jobs):
            out[i] = job()
            if progress:
                progress(i + 1, total)
        return out
    with ThreadPoolExecutor(max_workers=workers) as ex:
        futures = {ex.submit(job): i for i, job in enumerate(jobs)}
        for done, fut in enumerate(as_completed(futures), start=1):
            out[futures[fut]] = fut.result()
            if progress:
                progress(done, total)
    return out


# --------------------------------------------------------------------------------------------------
# optima of one flight model for every power model


@dataclass(frozen=True)
class Optimum:
    """The least-energy climb of one power model.

    Attributes
    ----------
    pitch_rad : float
        Climb pitch [rad] (the glide pitch for a glide-only plan).
    thrust : float
        Climb throttle [-] (0 for a glide-only plan).
    switch_time_s : float
        Climb duration [s].
    energy_J : float
        ``P(throttle) * switch_time`` [J].
    source : str
        'grid' (best node of the planning grid), 'refined' (the planner's continuous optimum),
        'glide-only' (no climb needed) or 'shortcut' (the seed's power x shortest-climb estimate).
    """

    pitch_rad: float
    thrust: float
    switch_time_s: float
    energy_J: float
    source: str

    def to_dict(self) -> dict:
        return {"pitch_rad": _num(self.pitch_rad), "thrust": _num(self.thrust),
                "switch_time_s": _num(self.switch_time_s), "energy_J": _num(self.energy_J), "source": self.source}


def _from_candidate(c: Candidate, source: str) -> Optimum:
    return Optimum(pitch_rad=c.pitch_rad, thrust=c.thrust, switch_time_s=c.t_switch_s, energy_J=c.energy_J, source=source)


def _grid_optima(result: PlanResult, models: Mapping[str, PowerModel]) -> dict[str, Optimum | None]:
    """The best grid node of every power model from ONE plan's switch-time grid.

    E[i, j] = P_k(thrust_j) * t_switch[i, j] for every model k: no re-planning per power model.
    Ties go to the first node in pitch-major order, as the planner's own ``best`` does.
    """
    if result.kind == "glide-only" and result.best is not None:
        return {k: _from_candidate(result.best, "glide-only") for k in models}
    g = result.scenario.grid
    t_sw = result.switch_time_grid()
    out: dict[str, Optimum | None] = {}
    if not np.isfinite(t_sw).any():
        return {k: None for k in models}
    pitches, thrusts = g.pitches(), g.thrusts()
    for k, pm in models.items():
        e = pm.power_W(thrusts)[None, :] * t_sw
        i, j = np.unravel_index(int(np.nanargmin(e)), e.shape)
        out[k] = Optimum(pitch_rad=float(pitches[i]), thrust=float(thrusts[j]), switch_time_s=float(t_sw[i, j]),
                         energy_J=float(e[i, j]), source="grid")
    return out


@dataclass
class _Solved:
    """One flight model planned for every power model."""

    kind: str
    warnings: list[str]
    base: PlanResult  # the plan whose switch-time grid serves every power model
    grid: dict[str, Optimum | None]
    refined: dict[str, Optimum | None]

    def optimum(self, kind: str, refine: bool) -> Optimum | None:
        return self.refined.get(kind) if refine and kind in self.refined else self.grid.get(kind)


def _solve(scenario: Scenario, params: Params, powers: tuple[str, ...], refine: bool, integrator: str,
           progress: Progress | None = None) -> _Solved:
    """Plan ``params`` once for the grid optima of all ``powers``; refine each power model if asked.

    ``progress`` counts the plan and, with ``refine``, the refinement of every further power model.
    """
    models = _models(scenario, powers)
    total = len(powers) if refine else 1
    if progress:
        progress(0, total)
    base = plan(dataclasses.replace(scenario, power=powers[0]), params, integrator=integrator, refine=refine,
                trajectories=False)
    if progress:
        progress(1, total)
    grid = _grid_optima(base, models)  # every power model from this one plan
    refined: dict[str, Optimum | None] = {}
    if base.kind == "glide-only":
        refined = dict(grid)
    elif refine and base.best is not None:
        refinements = {powers[0]: base.refined}
        for k in powers[1:]:
            # The continuous optimum depends on P: refine this plan's grid under power model k (the
            # grid itself is shared, only the zoom around the new best node is computed).
            refinements[k] = refine_plan(base, power=k, integrator=integrator)
            if progress:
                progress(len(refinements), total)
        refined = {k: (_from_candidate(r.candidate, "refined") if r is not None else grid[k])
                   for k, r in refinements.items()}
    if progress and refine and (base.best is None or base.kind == "glide-only"):  # nothing left to refine
        progress(total, total)
    return _Solved(kind=base.kind, warnings=list(base.warnings), base=base, grid=grid, refined=refined)


def _check_common(scenario: Scenario | None, params: Params | None, powers: Sequence[str], workers: int = 1):
    scenario = validate_scenario(Scenario() if scenario is None else scenario)
    params = validate_params(Params() if params is None else params)
    return scenario, params, _check_powers(powers), _check_int("workers", workers, 1)


# --------------------------------------------------------------------------------------------------
# energy surface (figures 4.5-4.7)


@dataclass
class EnergySurface:
    """Energy over the (pitch, throttle) grid for each power model, from one plan.

    Attributes
    ----------
    scenario : Scenario
    pitches_rad : ndarray, shape (N,)
        Climb pitches [rad].
    thrusts : ndarray, shape (M,)
        Climb throttles [-].
    switch_time_s : ndarray, shape (N, M)
        Climb duration of each candidate [s]; NaN where the candidate does not arrive.
    status : ndarray of str, shape (N, M)
        The planner's status of each candidate.
    powers : tuple of str
        Power models, in the order of ``energy_J``.
    power_descriptions : dict
        ``PowerModel.describe()`` of each.
    energy_J : ndarray, shape (K, N, M)
        ``P_k(thrust) * switch_time`` [J]; NaN where not ok.
    optimum : dict of str to Optimum or None
        Least-energy grid node of each power model (the planner's ``best`` for that model).
    refined : dict of str to Optimum
        The planner's continuous optimum per power model (empty unless ``refine=True``).
    kind : str
        The plan's kind ('climb-glide', 'glide-only', 'unreachable').
    warnings : list of str
    elapsed_s : float
        Wall time [s].
    """

    scenario: Scenario
    pitches_rad: np.ndarray
    thrusts: np.ndarray
    switch_time_s: np.ndarray
    status: np.ndarray
    powers: tuple[str, ...]
    power_descriptions: dict[str, str]
    energy_J: np.ndarray
    optimum: dict[str, Optimum | None]
    refined: dict[str, Optimum | None]
    kind: str
    warnings: list[str]
    elapsed_s: float = 0.0

    @property
    def feasible(self) -> bool:
        return any(o is not None for o in self.optimum.values())

    def energy(self, power: str) -> np.ndarray:
        """Energy of one power model [J], shape (N, M)."""
        return self.energy_J[self.powers.index(power)]

    def to_dict(self) -> dict:
        return {
            "study": "surface",
            "scenario": _scenario_dict(self.scenario),
            "kind": self.kind,
            "pitches_rad": _nested(self.pitches_rad),
            "thrusts": _nested(self.thrusts),
            "switch_time_s": _nested(self.switch_time_s),
            "status": self.status.tolist(),
            "powers": {
                k: {"model": self.power_descriptions[k], "energy_J": _nested(self.energy(k)),
                    "optimum": None if self.optimum[k] is None else self.optimum[k].to_dict(),
                    "refined": None if self.refined.get(k) is None else self.refined[k].to_dict()}
                for k in self.powers
            },
            "warnings": list(self.warnings),
            "elapsed_s": self.elapsed_s,
        }

    def to_frame(self) -> pd.DataFrame:
        """Long table: one row per (power, pitch, thrust)."""
        pp, tt = np.meshgrid(self.pitches_rad, self.thrusts, indexing="ij")
        parts = [pd.DataFrame({"power": k, "pitch_rad": pp.ravel(), "thrust": tt.ravel(), "status": self.status.ravel(),
                               "switch_time_s": self.switch_time_s.ravel(), "energy_J": self.energy(k).ravel()})
                 for k in self.powers]
        return pd.concat(parts, ignore_index=True)


def energy_surface(
    scenario: Scenario | None = None,
    params: Params | None = None,
    powers: Sequence[str] = POWER_KINDS,
    refine: bool = False,
    integrator: str = "fast",
    progress: Progress | None = None,
) -> EnergySurface:
    """Energy over pitch x throttle for each power model (the seed's figures 4.5-4.7).

    Parameters
    ----------
    scenario : Scenario, optional
        A, B, airspeed, grid (its ``power`` is ignored: every model of ``powers`` is computed).
    params : Params, optional
    powers : sequence of {'linear', 'quadratic', 'cubic'}
    refine : bool
        Also find each power model's continuous optimum (one more plan per further power model).
    integrator : {'fast', 'reference'}
    progress : callable(done, total), optional

    Returns
    -------
    EnergySurface
    """
    t0 = time.perf_counter()
    scenario, params, powers, _ = _check_common(scenario, params, powers)
    s = _solve(scenario, params, powers, refine, integrator, progress)
    g = scenario.grid
    models = _models(scenario, powers)
    t_sw = s.base.switch_time_grid()
    # one switch-time grid, every power model: E = P(throttle) * t_switch
    energy = np.stack([models[k].power_W(g.thrusts())[None, :] * t_sw for k in powers])
    return EnergySurface(
        scenario=scenario, pitches_rad=g.pitches(), thrusts=g.thrusts(), switch_time_s=t_sw,
        status=s.base.status_grid(), powers=powers, power_descriptions={k: m.describe() for k, m in models.items()},
        energy_J=energy, optimum=s.grid, refined=s.refined if refine else {}, kind=s.kind, warnings=s.warnings,
        elapsed_s=time.perf_counter() - t0)


# --------------------------------------------------------------------------------------------------
# thrust study (figures 4.8-4.10)


@dataclass
class ThrustStudy:
    """Per throttle: the shortest climb's pitch and time, and each power model's energy.

    Attributes
    ----------
    scenario : Scenario
    thrusts : ndarray, shape (M,)
        Grid throttles [-].
    best_pitch_rad : ndarray, shape (M,)
        Pitch of the shortest climb at each throttle [rad] (figure 4.8); NaN where none arrives.
    min_switch_time_s : ndarray, shape (M,)
        That climb's duration [s] (figure 4.9).
    powers : tuple of str
    energy_J : ndarray, shape (K, M)
        ``P_k(thrust) * min_switch_time`` [J] (figure 4.10). Because power depends on the throttle
        alone this is also the least energy at that throttle.
    fine_thrusts : ndarray, shape (F,)
        Throttles of the shortcut curve [-].
    fine_energy_J : ndarray, shape (K, F)
        The seed's shortcut: ``P_k(thrust) * t_min(thrust)`` with ``t_min`` interpolated (PCHIP)
        between grid throttles [J]; NaN outside feasible stretches.
    shortcut : dict of str to Optimum or None
        The shortcut curve's minimum per power model (the seed's estimate of the optimum).
    plan_optimum : dict of str to Optimum or None
        The full plan's optimum (refined, or the grid node with ``refine=False``).
    grid_optimum : dict of str to Optimum or None
        The full plan's best grid node; equal to the minimum of ``energy_J`` by construction.
    kind : str
    warnings : list of str
    elapsed_s : float
    """

    scenario: Scenario
    thrusts: np.ndarray
    best_pitch_rad: np.ndarray
    min_switch_time_s: np.ndarray
    powers: tuple[str, ...]
    power_descriptions: dict[str, str]
    energy_J: np.ndarray
    fine_thrusts: np.ndarray
    fine_energy_J: np.ndarray
    shortcut: dict[str, Optimum | None]
    plan_optimum: dict[str, Optimum | None]
    grid_optimum: dict[str, Optimum | None]
    kind: str
    warnings: list[str]
    elapsed_s: float = 0.0

    @property
    def feasible(self) -> bool:
        return any(o is not None for o in self.grid_optimum.values())

    def comparison(self) -> list[dict]:
        """Shortcut against full plan per power model, with the difference (shortcut minus plan)."""
        rows = []
        for k in self.powers:
            sc, pl = self.shortcut.get(k), self.plan_optimum.get(k)
            d = {"power": k}
            for tag, o in (("shortcut", sc), ("plan", pl)):
                d[f"{tag}_thrust"] = None if o is None else _num(o.thrust)
                d[f"{tag}_pitch_rad"] = None if o is None else _num(o.pitch_rad)
                d[f"{tag}_energy_J"] = None if o is None else _num(o.energy_J)
            d["plan_source"] = None if pl is None else pl.source
            if sc is not None and pl is not None and pl.energy_J > 0:
                d["difference_J"] = _num(sc.energy_J - pl.energy_J)
                d["difference_pct"] = _num(100.0 * (sc.energy_J - pl.energy_J) / pl.energy_J)
                d["thrust_difference"] = _num(sc.thrust - pl.thrust)
            else:
                d["difference_J"] = d["difference_pct"] = d["thrust_difference"] = None
            rows.append(d)
        return rows

    def to_dict(self) -> dict:
        return {
            "study": "thrust",
            "scenario": _scenario_dict(self.scenario),
            "kind": self.kind,
            "thrusts": _nested(self.thrusts),
            "best_pitch_rad": _nested(self.best_pitch_rad),
            "min_switch_time_s": _nested(self.min_switch_time_s),
            "powers": {k: {"model": self.power_descriptions[k], "energy_J": _nested(self.energy_J[i]),
                           "fine_energy_J": _nested(self.fine_energy_J[i])} for i, k in enumerate(self.powers)},
            "fine_thrusts": _nested(self.fine_thrusts),
            "comparison": self.comparison(),
            "warnings": list(self.warnings),
            "elapsed_s": self.elapsed_s,
        }

    def to_frame(self) -> pd.DataFrame:
        """One row per (power, thrust)."""
        return pd.concat([pd.DataFrame({"power": k, "thrust": self.thrusts, "best_pitch_rad": self.best_pitch_rad,
                                        "min_switch_time_s": self.min_switch_time_s, "energy_J": self.energy_J[i]})
                          for i, k in enumerate(self.powers)], ignore_index=True)


def _shortest_climbs(pitches: np.ndarray, t_sw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per throttle column: pitch of the shortest climb [rad] and its duration [s] (NaN if none)."""
    m = t_sw.shape[1]
    best_p, best_t = np.full(m, np.nan), np.full(m, np.nan)
    for j in range(m):
        col = t_sw[:, j]
        if np.isfinite(col).any():
            i = int(np.nanargmin(col))
            best_p[j], best_t[j] = pitches[i], col[i]
    return best_p, best_t


def _shortcut_curve(thrusts: np.ndarray, t_min: np.ndarray, best_pitch: np.ndarray, models: Mapping[str, PowerModel],
                    n_fine: int) -> tuple[np.ndarray, np.ndarray, dict[str, Optimum | None]]:
    """The seed's figure 4.10 as a continuous curve and its minimum per power model."""
    ok = np.isfinite(t_min)
    kinds = list(models)
    if ok.sum() == 0:
        return np.zeros(0), np.zeros((len(kinds), 0)), {k: None for k in kinds}
    if ok.sum() == 1:
        fine, t_f, p_f = thrusts[ok], t_min[ok], best_pitch[ok]
    else:
        fine = np.linspace(thrusts[ok][0], thrusts[ok][-1], n_fine)
        # PCHIP keeps the interpolated climb time between its neighbours (no overshoot below the
        # grid's shortest climbs); only stretches with both neighbouring grid throttles feasible count
        t_f = PchipInterpolator(thrusts[ok], t_min[ok])(fine)
        j = np.clip(np.searchsorted(thrusts, fine), 1, thrusts.size - 1)
        inside = (ok[j - 1] & ok[j]) | np.isin(fine, thrusts[ok])
        t_f = np.where(inside, t_f, np.nan)
        p_f = np.interp(fine, thrusts[ok], best_pitch[ok])
    energy = np.stack([models[k].power_W(fine) * t_f for k in kinds])
    opt: dict[str, Optimum | None] = {}
    for i, k in enumerate(kinds):
        if not np.isfinite(energy[i]).any():
            opt[k] = None
            continue
        a = int(np.nanargmin(energy[i]))
        opt[k] = Optimum(pitch_rad=float(p_f[a]), thrust=float(fine[a]), switch_time_s=float(t_f[a]),
                         energy_J=float(energy[i, a]), source="shortcut")
    return fine, energy, opt


def thrust_study(
    scenario: Scenario | None = None,
    params: Params | None = None,
    powers: Sequence[str] = POWER_KINDS,
    refine: bool = True,
    n_fine: int = 401,
    integrator: str = "fast",
    progress: Progress | None = None,
) -> ThrustStudy:
    """Shortest climb per throttle and energy per throttle (the seed's figures 4.8-4.10).

    The seed's shortcut estimates the optimum without a full plan per power model: multiply the power
    curve by the shortest-climb time as a function of throttle and take the minimum. Here that curve
    comes from one plan's switch-time grid (interpolated between grid throttles) and is compared with
    the full plan's optimum for each power model.

    Parameters
    ----------
    scenario, params, powers, integrator, progress
        As :func:`energy_surface`.
    refine : bool
        Compare the shortcut with the planner's continuous optimum (True) or its best grid node.
    n_fine : int
        Points of the interpolated shortcut curve, >= 2.

    Returns
    -------
    ThrustStudy
    """
    t0 = time.perf_counter()
    scenario, params, powers, _ = _check_common(scenario, params, powers)
    n_fine = _check_int("n_fine", n_fine, 2)
    s = _solve(scenario, params, powers, refine, integrator, progress)
    g = scenario.grid
    models = _models(scenario, powers)
    thrusts = g.thrusts()
    best_pitch, t_min = _shortest_climbs(g.pitches(), s.base.switch_time_grid())
    # at each throttle the power is fixed, so the shortest climb is also the least-energy climb
    energy = np.stack([models[k].power_W(thrusts) * t_min for k in powers])
    fine, fine_e, shortcut = _shortcut_curve(thrusts, t_min, best_pitch, models, n_fine)
    return ThrustStudy(
        scenario=scenario, thrusts=thrusts, best_pitch_rad=best_pitch, min_switch_time_s=t_min, powers=powers,
        power_descriptions={k: m.describe() for k, m in models.items()}, energy_J=energy, fine_thrusts=fine,
        fine_energy_J=fine_e, shortcut=shortcut, plan_optimum={k: s.optimum(k, refine) for k in powers},
        grid_optimum=s.grid, kind=s.kind, warnings=s.warnings, elapsed_s=time.perf_counter() - t0)


# --------------------------------------------------------------------------------------------------
# sensitivity (Table 4.3), tornado


#: The coefficients the seed raises by 30 % (Table 4.3): climb CL1, climb Cd1, glide CL2.
SEED_COEFFICIENTS: tuple[tuple[str, str], ...] = (("climb", "CL1"), ("climb", "Cd1"), ("glide", "CL2"))
#: The seed's change [%].
SEED_CHANGES_PCT: tuple[float, ...] = (30.0,)
#: The default changes: the seed's raise and the same lowering [%].
DEFAULT_CHANGES_PCT: tuple[float, ...] = (30.0, -30.0)


def all_coefficients() -> tuple[tuple[str, str], ...]:
    """Every coefficient of both sets that acts on the flight (the glide set's F_N does not: throttle 0)."""
    return tuple((m, n) for m in ("climb", "glide") for n in COEFFICIENT_NAMES if not (m == "glide" and n == "F_N"))


def parse_coefficient(spec: str) -> tuple[str, str]:
    """'climb.CL1' (or 'climb:CL1') to ('climb', 'CL1'); ValueError naming ``coefficient`` otherwise."""
    if not isinstance(spec, str):
        raise ValueError(f"coefficient: expected MODE.NAME such as climb.CL1, got {spec!r}")
    parts = spec.replace(":", ".").split(".")
    if len(parts) != 2 or parts[0] not in ("glide", "climb") or parts[1] not in COEFFICIENT_NAMES:
        raise ValueError(f"coefficient: expected MODE.NAME with MODE glide or climb and NAME one of "
                         f"{', '.join(COEFFICIENT_NAMES)} (e.g. climb.CL1), got {spec!r}")
    return parts[0], parts[1]


@dataclass(frozen=True)
class CoefficientChange:
    """Coefficient ``name`` of set ``mode`` multiplied by ``1 + change_pct / 100``.

    A change acts on the signed value, as the seed's "increased by 30 %": a negative coefficient
    (the climb set's Cd1 = -0.0082) becomes more negative.
    """

    mode: str
    name: str
    change_pct: float

    @property
    def factor(self) -> float:
        return 1.0 + self.change_pct / 100.0

    def apply(self, params: Params) -> Params:
        return params.with_aero(self.mode, params.aero(self.mode).scaled(self.name, self.factor))


@dataclass(frozen=True)
class SensitivityRow:
    """The optimum of one power model under one coefficient change (a row of Table 4.3).

    Attributes
    ----------
    mode, coefficient : str or None
        The changed set and coefficient; None for the unchanged baseline.
    change_pct : float
        The change [%]; 0 for the baseline.
    power : str
    value : float or None
        The coefficient's changed value.
    thrust, pitch_rad, energy_J : float or None
        The reported optimum ([-], [rad], [J]): the refined one with ``optimum == 'refined'``.
    energy_change_pct : float or None
        Energy against the baseline of the same power model [%].
    grid_thrust, grid_pitch_rad, grid_energy_J : float or None
        The best grid node (what ``robird plan`` prints as ``best``).
    optimum : str
        'refined', 'grid', 'glide-only' or 'none' (no feasible plan).
    kind : str
        The plan's kind.
    """

    mode: str | None
    coefficient: str | None
    change_pct: float
    power: str
    value: float | None
    thrust: float | None
    pitch_rad: float | None
    energy_J: float | None
    energy_change_pct: float | None
    grid_thrust: float | None
    grid_pitch_rad: float | None
    grid_energy_J: float | None
    optimum: str
    kind: str

    def to_dict(self) -> dict:
        return _flat_dict(self)


@dataclass(frozen=True)
class TornadoBar:
    """How far one coefficient moves one power model's optimal energy over the changes studied.

    Attributes
    ----------
    power, mode, coefficient : str
    low_change_pct, high_change_pct : float or None
        The most negative and the most positive change studied [%]; None where that side was not
        studied (the seed's table only raises).
    low_energy_change_pct, high_energy_change_pct : float or None
        The optimal energy at those changes against the baseline [%].
    swing_J : float
        Largest minus smallest optimal energy over this coefficient's changes and the baseline [J].
    rank : int
        1 for the coefficient that moves this power model's optimal energy most.
    """

    power: str
    mode: str
    coefficient: str
    low_change_pct: float | None
    high_change_pct: float | None
    low_energy_change_pct: float | None
    high_energy_change_pct: float | None
    swing_J: float
    rank: int

    def to_dict(self) -> dict:
        return _flat_dict(self)


def tornado(rows: Iterable[SensitivityRow]) -> list[TornadoBar]:
    """Rank coefficients by the swing of the optimal energy they cause, per power model.

    Variants without a feasible plan are left out of the swing (their energy is unknown).
    """
    rows = list(rows)
    base = {r.power: r.energy_J for r in rows if r.mode is None}
    groups: dict[tuple[str, str, str], list[SensitivityRow]] = {}
    for r in rows:
        if r.mode is not None:
            groups.setdefault((r.power, r.mode, r.coefficient), []).append(r)
    bars: list[TornadoBar] = []
    for (power, mode, coef), rs in groups.items():
        lo = min((r for r in rs if r.change_pct < 0), key=lambda r: r.change_pct, default=None)
        hi = max((r for r in rs if r.change_pct > 0), key=lambda r: r.change_pct, default=None)
        energies = [r.energy_J for r in rs if r.energy_J is not None]
        if base.get(power) is not None:
            energies.append(base[power])
        swing = (max(energies) - min(energies)) if energies else math.nan
        bars.append(TornadoBar(power=power, mode=mode, coefficient=coef,
                               low_change_pct=None if lo is None else lo.change_pct,
                               high_change_pct=None if hi is None else hi.change_pct,
                               low_energy_change_pct=None if lo is None else lo.energy_change_pct,
                               high_energy_change_pct=None if hi is None else hi.energy_change_pct,
                               swing_J=float(swing), rank=0))
    out: list[TornadoBar] = []
    for power in dict.fromkeys(b.power for b in bars):
        mine = sorted((b for b in bars if b.power == power), key=lambda b: -b.swing_J if math.isfinite(b.swing_J) else math.inf)
        out += [dataclasses.replace(b, rank=i + 1) for i, b in enumerate(mine)]
    return out


@dataclass
class SensitivityStudy:
    """Table 4.3 and beyond: the optimum of every power model under each coefficient change.

    Attributes
    ----------
    scenario : Scenario
    rows : list of SensitivityRow
        Baseline rows first (one per power model), then per change and power model.
    bars : list of TornadoBar
        The tornado summary, ranked per power model.
    refine : bool
        Whether ``thrust``/``pitch_rad``/``energy_J`` are the refined optimum.
    n_plans : int
        Plans run.
    elapsed_s : float
        Wall time [s].
    warnings : list of str
        One line per variant without a feasible plan.
    """

    scenario: Scenario
    rows: list[SensitivityRow]
    bars: list[TornadoBar]
    refine: bool
    n_plans: int
    elapsed_s: float
    warnings: list[str] = field(default_factory=list)

    def baseline(self, power: str) -> SensitivityRow:
        return next(r for r in self.rows if r.mode is None and r.power == power)

    def to_dict(self) -> dict:
        return {"study": "sensitivity", "scenario": _scenario_dict(self.scenario),
                "optimum": "refined" if self.refine else "grid", "rows": [r.to_dict() for r in self.rows],
                "tornado": [b.to_dict() for b in self.bars], "n_plans": self.n_plans, "elapsed_s": self.elapsed_s,
                "warnings": list(self.warnings)}

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([r.to_dict() for r in self.rows])

    def tornado_frame(self) -> pd.DataFrame:
        return pd.DataFrame([b.to_dict() for b in self.bars])


def _rows_for(solved: _Solved, change: CoefficientChange | None, params: Params, powers: tuple[str, ...], refine: bool,
              baseline: Mapping[str, float | None] | None) -> list[SensitivityRow]:
    rows = []
    for k in powers:
        o, g = solved.optimum(k, refine), solved.grid.get(k)
        e = None if o is None else o.energy_J
        b = None if baseline is None else baseline.get(k)
        rows.append(SensitivityRow(
            mode=None if change is None else change.mode, coefficient=None if change is None else change.name,
            change_pct=0.0 if change is None else float(change.change_pct), power=k,
            value=None if change is None else float(getattr(params.aero(change.mode), change.name)),
            thrust=None if o is None else o.thrust, pitch_rad=None if o is None else o.pitch_rad, energy_J=e,
            energy_change_pct=(0.0 if change is None and e is not None else
                               (100.0 * (e - b) / b if e is not None and b else None)),
            grid_thrust=None if g is None else g.thrust, grid_pitch_rad=None if g is None else g.pitch_rad,
            grid_energy_J=None if g is None else g.energy_J,
            optimum="none" if o is None else o.source, kind=solved.kind))
    return rows


def sensitivity_study(
    scenario: Scenario | None = None,
    params: Params | None = None,
    coefficients: Sequence[tuple[str, str] | str] = SEED_COEFFICIENTS,
    changes_pct: Sequence[float] = DEFAULT_CHANGES_PCT,
    powers: Sequence[str] = POWER_KINDS,
    refine: bool = True,
    integrator: str = "fast",
    workers: int = DEFAULT_WORKERS,
    progress: Progress | None = None,
) -> SensitivityStudy:
    """Change each coefficient by each percentage, one at a time, and report every power model's optimum.

    The seed's Table 4.3 is ``coefficients=SEED_COEFFICIENTS, changes_pct=(30,)``; the default also
    lowers them by 30 %. Each variant is planned once; with ``refine`` each further power model adds a
    plan for its continuous optimum (see the module docstring).

    Parameters
    ----------
    scenario, params, powers, integrator
        As :func:`energy_surface`.
    coefficients : sequence of (mode, name) or 'mode.name'
        Coefficients to change, e.g. ``[('climb', 'CL1')]`` or ``['glide.CL2']``.
    changes_pct : sequence of float
        Changes [%]; each multiplies the coefficient by ``1 + change/100``. 0 is allowed (it must
        reproduce the baseline).
    refine : bool
        Report the planner's continuous optimum (True) or its best grid node (False, one plan per
        variant for all power models). Both are in every row.
    workers : int
        Threads planning variants side by side (see :data:`DEFAULT_WORKERS`).
    progress : callable(done, total), optional
        Called after each variant (the baseline included).

    Returns
    -------
    SensitivityStudy

    Raises
    ------
    ValueError
        For an unknown coefficient, a non-finite change, or a change that makes the parameters
        non-physical (e.g. CdL < 0), before anything is planned.
    """
    t0 = time.perf_counter()
    scenario, params, powers, workers = _check_common(scenario, params, powers, workers)
    coefs = [parse_coefficient(c) if isinstance(c, str) else tuple(c) for c in coefficients]
    for c in coefs:
        if len(c) != 2:
            raise ValueError(f"coefficients: expected (mode, name) pairs, got {c!r}")
        parse_coefficient(f"{c[0]}.{c[1]}")
    changes = [finite_float("changes_pct", pct) for pct in changes_pct]
    variants = [CoefficientChange(m, n, pct) for (m, n) in dict.fromkeys(coefs) for pct in dict.fromkeys(changes)]
    variant_params = []
    for v in variants:
        try:
            variant_params.append(validate_params(v.apply(params)))
        except ValueError as exc:
            raise ValueError(f"changes_pct: {v.mode}.{v.name} {v.change_pct:+g} % gives non-physical parameters ({exc})") from None

    jobs = [lambda p=p: _solve(scenario, p, powers, refine, integrator) for p in [params, *variant_params]]
    solved = _run_all(jobs, workers, progress)
    base_solved, var_solved = solved[0], solved[1:]
    base_rows = _rows_for(base_solved, None, params, powers, refine, None)
    base_energy = {r.power: r.energy_J for r in base_rows}
    rows = list(base_rows)
    warnings = []
    if all(r.energy_J is None for r in base_rows):
        warnings.append("The unchanged parameters have no feasible plan: " + "; ".join(base_solved.warnings))
    for v, p, s in zip(variants, variant_params, var_solved):
        rows += _rows_for(s, v, p, powers, refine, base_energy)
        if s.kind != "glide-only" and all(o is None for o in s.grid.values()):
            warnings.append(f"{v.mode}.{v.name} {v.change_pct:+g} %: no feasible plan ({s.kind})")
    n_plans = len(solved)  # one plan per flight model; further power models are refinements of it
    return SensitivityStudy(scenario=scenario, rows=rows, bars=tornado(rows), refine=refine, n_plans=n_plans,
                            elapsed_s=time.perf_counter() - t0, warnings=warnings)


# --------------------------------------------------------------------------------------------------
# Monte Carlo over a fitted coefficient set


@dataclass
class MonteCarloStudy:
    """The optimum's spread when a fitted set's coefficients are drawn from their covariance.

    Attributes
    ----------
    mode : str
        The sampled set ('glide' or 'climb').
    names : tuple of str
        The sampled coefficients.
    mean : ndarray, shape (k,)
        Their fitted values.
    covariance : ndarray, shape (k, k)
    samples : ndarray, shape (n, k)
        The drawn coefficient vectors.
    valid : ndarray of bool, shape (n,)
        Draws that give physical parameters (CdL >= 0, F_N >= 0); the others are not planned.
    powers : tuple of str
    energy_J, thrust, pitch_rad : ndarray, shape (K, n)
        The grid optimum of each power model per draw (NaN where invalid or infeasible).
    baseline : dict of str to Optimum or None
        The optimum at the fitted values.
    seed : int
    elapsed_s : float
    """

    mode: str
    names: tuple[str, ...]
    mean: np.ndarray
    covariance: np.ndarray
    samples: np.ndarray
    valid: np.ndarray
    powers: tuple[str, ...]
    energy_J: np.ndarray
    thrust: np.ndarray
    pitch_rad: np.ndarray
    baseline: dict[str, Optimum | None]
    seed: int
    elapsed_s: float = 0.0

    @property
    def n_samples(self) -> int:
        return int(self.samples.shape[0])

    def summary(self) -> list[dict]:
        """Per power model: feasible share and the energy's mean, standard deviation and 5/50/95 % points."""
        out = []
        for i, k in enumerate(self.powers):
            e = self.energy_J[i]
            ok = np.isfinite(e)
            row = {"power": k, "n_samples": self.n_samples, "n_valid": int(self.valid.sum()),
                   "n_feasible": int(ok.sum()),
                   "baseline_energy_J": None if self.baseline.get(k) is None else _num(self.baseline[k].energy_J)}
            if ok.any():
                q5, q50, q95 = np.percentile(e[ok], [5, 50, 95])
                row.update(energy_mean_J=_num(e[ok].mean()), energy_std_J=_num(e[ok].std(ddof=1) if ok.sum() > 1 else 0.0),
                           energy_p5_J=_num(q5), energy_p50_J=_num(q50), energy_p95_J=_num(q95),
                           thrust_mean=_num(np.nanmean(self.thrust[i])), pitch_mean_rad=_num(np.nanmean(self.pitch_rad[i])))
            else:
                row.update(energy_mean_J=None, energy_std_J=None, energy_p5_J=None, energy_p50_J=None, energy_p95_J=None,
                           thrust_mean=None, pitch_mean_rad=None)
            out.append(row)
        return out

    def to_dict(self) -> dict:
        return {"mode": self.mode, "names": list(self.names), "mean": _nested(self.mean),
                "covariance": _nested(self.covariance), "seed": self.seed, "summary": self.summary(),
                "elapsed_s": self.elapsed_s}

    def to_frame(self) -> pd.DataFrame:
        """One row per (draw, power model) with the drawn coefficients."""
        parts = []
        for i, k in enumerate(self.powers):
            d = {"sample": np.arange(self.n_samples), "power": k, "valid": self.valid}
            d.update({name: self.samples[:, j] for j, name in enumerate(self.names)})
            d.update(thrust=self.thrust[i], pitch_rad=self.pitch_rad[i], energy_J=self.energy_J[i])
            parts.append(pd.DataFrame(d))
        return pd.concat(parts, ignore_index=True)


def _check_distribution(mode: str, names: Sequence[str], mean, covariance) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    if mode not in ("glide", "climb"):
        raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")
    names = tuple(names)
    if not names:
        raise ValueError("names: at least one coefficient to sample")
    bad = [n for n in names if n not in COEFFICIENT_NAMES]
    if bad:
        raise ValueError(f"names: unknown coefficient(s) {', '.join(map(repr, bad))}; expected some of {', '.join(COEFFICIENT_NAMES)}")
    if len(set(names)) != len(names):
        raise ValueError(f"names: each coefficient once, got {', '.join(names)}")
    k = len(names)
    try:
        mu = np.asarray(mean, dtype=float).reshape(-1)
        cov = np.asarray(covariance, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("mean, covariance: expected numbers") from None
    if mu.shape != (k,) or not np.all(np.isfinite(mu)):
        raise ValueError(f"mean: expected {k} finite values (one per name), got shape {mu.shape}")
    if cov.shape != (k, k) or not np.all(np.isfinite(cov)):
        raise ValueError(f"covariance: expected a finite {k} x {k} matrix, got shape {cov.shape}")
    if not np.allclose(cov, cov.T, rtol=1e-8, atol=1e-12 * max(1.0, float(np.abs(cov).max()))):
        raise ValueError("covariance: must be symmetric")
    w = np.linalg.eigvalsh(cov)
    if w.min() < -1e-9 * max(1.0, float(w.max())):
        raise ValueError(f"covariance: must be positive semi-definite (smallest eigenvalue {w.min():.3g})")
    return names, mu, cov


def monte_carlo(
    scenario: Scenario | None,
    params: Params | None,
    mode: str,
    names: Sequence[str],
    mean,
    covariance,
    n_samples: int = 200,
    seed: int = 0,
    powers: Sequence[str] = POWER_KINDS,
    integrator: str = "fast",
    workers: int = DEFAULT_WORKERS,
    progress: Progress | None = None,
) -> MonteCarloStudy:
    """Plan under coefficient draws from a fitted set's normal distribution (beyond a flat 30 %).

    Each draw replaces coefficients ``names`` of set ``mode`` in ``params`` and is planned once
    (grid optimum, no refinement: the spread of the energy is wanted, and one plan gives every power
    model). Draws that make the set non-physical (CdL < 0 or F_N < 0) are counted, not planned.

    Parameters
    ----------
    scenario : Scenario or None
    params : Params or None
        The other coefficients (the fitted set in place, or not: ``mean`` is put in).
    mode : {'glide', 'climb'}
    names : sequence of str, length k
        Coefficient names, e.g. ``('Cd1', 'CL2', 'F_N')``.
    mean : array_like, shape (k,)
        Fitted values, in the order of ``names``.
    covariance : array_like, shape (k, k)
        Their covariance (standard errors squared on the diagonal); symmetric positive semi-definite.
    n_samples : int
        Draws, >= 1.
    seed : int
        Seed of the random generator (reproducible draws).
    powers, integrator, workers, progress
        As :func:`sensitivity_study`; progress counts draws.

    Returns
    -------
    MonteCarloStudy
    """
    t0 = time.perf_counter()
    scenario, params, powers, workers = _check_common(scenario, params, powers, workers)
    names, mu, cov = _check_distribution(mode, names, mean, covariance)
    n_samples, seed = _check_int("n_samples", n_samples, 1), _check_int("seed", seed)

    def with_values(values: np.ndarray) -> Params:
        aero = dataclasses.replace(params.aero(mode), **{n: float(v) for n, v in zip(names, values)})
        return params.with_aero(mode, aero)

    base_params = validate_params(with_values(mu))
    rng = np.random.default_rng(seed)
    # eigh handles the singular covariances of fits with exactly dependent coefficients
    samples = rng.multivariate_normal(mu, cov, size=n_samples, method="eigh")
    valid = np.ones(len(samples), dtype=bool)
    sample_params: list[Params | None] = []
    for i, s in enumerate(samples):
        try:
            sample_params.append(validate_params(with_values(s)))
        except ValueError:
            valid[i] = False
            sample_params.append(None)

    def job(p: Params | None):
        return None if p is None else _solve(scenario, p, powers, False, integrator)

    solved = _run_all([lambda p=base_params: job(p)] + [lambda p=p: job(p) for p in sample_params], workers, progress)
    k, n = len(powers), len(samples)
    energy, thrust, pitch = np.full((k, n), np.nan), np.full((k, n), np.nan), np.full((k, n), np.nan)
    for j, s in enumerate(solved[1:]):
        if s is None:
            continue
        for i, kind in enumerate(powers):
            o = s.grid.get(kind)
            if o is not None:
                energy[i, j], thrust[i, j], pitch[i, j] = o.energy_J, o.thrust, o.pitch_rad
    return MonteCarloStudy(mode=mode, names=names, mean=mu, covariance=cov, samples=samples, valid=valid, powers=powers,
                           energy_J=energy, thrust=thrust, pitch_rad=pitch, baseline=solved[0].grid, seed=seed,
                           elapsed_s=time.perf_counter() - t0)


def monte_carlo_from_fit(fit: Any, scenario: Scenario | None = None, **kwargs) -> MonteCarloStudy:
    """:func:`monte_carlo` for a fitted set (``model.logs.identify.FitResult`` or anything shaped like it).

    ``fit`` needs ``.mode``, ``.names``, ``.coefficients`` (name to value), ``.covariance`` (k x k) and
    ``.params`` (Params with the fitted set in place); other keyword arguments go to :func:`monte_carlo`.
    """
    missing = [a for a in ("mode", "names", "coefficients", "covariance", "params") if not hasattr(fit, a)]
    if missing:
        raise ValueError(f"fit: expected a FitResult-like object, missing {', '.join(missing)}")
    if fit.covariance is None:
        raise ValueError("fit: this fit carries no covariance (no standard errors to sample)")
    names = tuple(fit.names)
    try:
        mean = [fit.coefficients[n] for n in names]
    except (KeyError, TypeError):
        raise ValueError("fit: coefficients must give a value for every name") from None
    return monte_carlo(scenario, fit.params, fit.mode, names, mean, fit.covariance, **kwargs)


# --------------------------------------------------------------------------------------------------
# mission summary


#: Default battery [Wh]: a 4S lithium-polymer pack of 2200 mAh at 14.8 V nominal = 32.56 Wh. The seed
#: gives no battery; this size is an assumption, chosen because at the seed's full-throttle 126 W it
#: lasts 15.5 min, about the flight time public descriptions of the Robird quote (~15 min). A parameter
#: everywhere (``--battery-wh``).
DEFAULT_BATTERY_WH = 4 * 3.7 * 2.2


@dataclass(frozen=True)
class MissionRow:
    """One power model's best plan against the physics floor and the battery.

    Attributes
    ----------
    power : str
    source : str
        'refined', 'grid' or 'glide-only'.
    energy_J : float
        Electrical energy of the best plan [J].
    thrust, pitch_rad, switch_time_s, flight_time_s : float
        The plan's climb throttle [-], pitch [rad], climb and total duration [s].
    floor_J : float
        ``m g max(0, h_B - h_A)`` [J]: the potential energy gained, the least mechanical work of the
        climb in still air when the Robird arrives no slower than it left.
    mechanical_J : float or None
        The plan's change of potential plus kinetic (ground-speed) energy from A to B [J].
    floor_ratio : float or None
        ``energy_J / floor_J`` [-]; a real propulsion chain (efficiency <= 1) cannot go below 1.
    mechanical_ratio : float or None
        ``energy_J / mechanical_J`` [-]: the same against the mechanical energy actually gained
        (below 1 means the model's thrust does more work than the electrical energy it is charged).
    below_floor : bool
        ``energy_J < floor_J``: the plan spends less electrical energy than the height it gains; only
        possible through the kinetic energy it arrives with, a rising wind, or a flight model that
        makes energy (see the README).
    battery_fraction : float
        ``energy_J`` over the usable battery energy [-].
    flights_per_charge : float
        Usable battery energy over ``energy_J`` (inf for a glide-only plan).
    endurance_min : float
        Minutes of flight the usable battery gives when flying such plans back to back
        (``flights_per_charge * flight_time``) [min].
    full_throttle_endurance_min : float
        Minutes the usable battery lasts at full throttle [min] (a reference).
    """

    power: str
    source: str
    energy_J: float
    thrust: float
    pitch_rad: float
    switch_time_s: float
    flight_time_s: float
    floor_J: float
    mechanical_J: float | None
    floor_ratio: float | None
    mechanical_ratio: float | None
    below_floor: bool
    battery_fraction: float
    flights_per_charge: float
    endurance_min: float
    full_throttle_endurance_min: float

    def to_dict(self) -> dict:
        return _flat_dict(self)


@dataclass
class MissionSummary:
    """The best plan of each power model against the physical floor and a battery.

    Attributes
    ----------
    scenario : Scenario
    battery_Wh : float
        Nominal battery energy [Wh].
    usable_fraction : float
        Share of it that may be used [-].
    rows : list of MissionRow
        One per power model with a plan.
    kind : str
    warnings : list of str
    elapsed_s : float
    """

    scenario: Scenario
    battery_Wh: float
    usable_fraction: float
    rows: list[MissionRow]
    kind: str
    warnings: list[str]
    elapsed_s: float = 0.0

    def to_dict(self) -> dict:
        return {"study": "mission", "scenario": _scenario_dict(self.scenario), "battery_Wh": self.battery_Wh,
                "usable_fraction": self.usable_fraction, "kind": self.kind, "rows": [r.to_dict() for r in self.rows],
                "warnings": list(self.warnings), "elapsed_s": self.elapsed_s}

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([r.to_dict() for r in self.rows])


def _check_battery(battery_Wh: float, usable_fraction: float) -> tuple[float, float]:
    try:
        b, u = float(battery_Wh), float(usable_fraction)
    except (TypeError, ValueError):
        raise ValueError("battery_Wh, usable_fraction: expected numbers") from None
    if not (math.isfinite(b) and b > 0):
        raise ValueError(f"battery_Wh: must be > 0, got {battery_Wh!r}")
    if not (math.isfinite(u) and 0 < u <= 1):
        raise ValueError(f"usable_fraction: must lie in (0, 1], got {usable_fraction!r}")
    return b, u


def summarize_plan(result: PlanResult, battery_Wh: float = DEFAULT_BATTERY_WH, usable_fraction: float = 1.0) -> MissionRow | None:
    """The mission row of one plan (its refined optimum when it has one); None without a feasible plan."""
    battery_Wh, usable_fraction = _check_battery(battery_Wh, usable_fraction)
    c = result.refined.candidate if result.refined is not None else result.best
    if c is None:
        return None
    source = "glide-only" if result.kind == "glide-only" else ("refined" if result.refined is not None else "grid")
    air = result.params.airframe
    (_, ha), (_, hb) = result.scenario.start_m, result.scenario.goal_m
    floor = air.mass_kg * air.g_m_s2 * max(0.0, hb - ha)
    mech = None
    tr = c.trajectory
    if tr is not None and tr.t_s.size:
        v0 = tr.vx_m_s[0] ** 2 + tr.vh_m_s[0] ** 2
        v1 = tr.vx_m_s[-1] ** 2 + tr.vh_m_s[-1] ** 2
        mech = float(air.mass_kg * air.g_m_s2 * (tr.h_m[-1] - tr.h_m[0]) + 0.5 * air.mass_kg * (v1 - v0))
    usable_J = battery_Wh * 3600.0 * usable_fraction
    e = float(c.energy_J)
    flights = usable_J / e if e > 0 else math.inf
    p_full = float(result.scenario.power_model().power_W(1.0))
    return MissionRow(
        power=result.scenario.power, source=source, energy_J=e, thrust=c.thrust, pitch_rad=c.pitch_rad,
        switch_time_s=c.t_switch_s, flight_time_s=c.flight_time_s, floor_J=floor, mechanical_J=mech,
        floor_ratio=e / floor if floor > 0 else None,
        mechanical_ratio=e / mech if mech is not None and mech > 0 else None, below_floor=bool(floor > 0 and e < floor),
        battery_fraction=e / usable_J, flights_per_charge=flights, endurance_min=flights * c.flight_time_s / 60.0,
        full_throttle_endurance_min=usable_J / p_full / 60.0 if p_full > 0 else math.inf)


def mission_summary(
    scenario: Scenario | None = None,
    params: Params | None = None,
    battery_Wh: float = DEFAULT_BATTERY_WH,
    usable_fraction: float = 1.0,
    powers: Sequence[str] = POWER_KINDS,
    refine: bool = True,
    integrator: str = "fast",
    progress: Progress | None = None,
) -> MissionSummary:
    """The best plan's energy against ``m g height`` and as battery use, for each power model.

    Parameters
    ----------
    scenario, params, powers, integrator, progress
        As :func:`energy_surface`; progress counts plans.
    battery_Wh : float
        Nominal battery energy [Wh] (default :data:`DEFAULT_BATTERY_WH`).
    usable_fraction : float
        Share of the battery that may be used, in (0, 1].
    refine : bool
        Use each power model's refined optimum or its best grid node.

    Returns
    -------
    MissionSummary
    """
    t0 = time.perf_counter()
    scenario, params, powers, _ = _check_common(scenario, params, powers)
    battery_Wh, usable_fraction = _check_battery(battery_Wh, usable_fraction)
    # One plan per power model: the row needs each optimum's sampled flight (for its kinetic energy),
    # which only the plan of that power model carries. The steady flight is computed once.
    plans = _run_all([lambda k=k: plan(dataclasses.replace(scenario, power=k), params, integrator=integrator,
                                       refine=refine, trajectories=False) for k in powers], 1, progress)
    rows = [r for r in (summarize_plan(p, battery_Wh, usable_fraction) for p in plans) if r is not None]
    warnings = list(plans[0].warnings)
    for r in rows:
        if r.below_floor:
            warnings.append(f"{r.power}: the plan's {r.energy_J:.1f} J is below the {r.floor_J:.1f} J needed to lift "
                            f"{params.airframe.mass_kg:g} kg by the height gained: the flight model or power curve "
                            "supplies energy no real propulsion chain can (see the README).")
        elif r.mechanical_ratio is not None and r.mechanical_ratio < 1:
            warnings.append(f"{r.power}: the plan's {r.energy_J:.1f} J is below the {r.mechanical_J:.1f} J of potential "
                            "and kinetic energy it gains: the climb's thrust does more work than the power curve "
                            "charges for it (see the README).")
    return MissionSummary(scenario=scenario, battery_Wh=battery_Wh, usable_fraction=usable_fraction, rows=rows,
                          kind=plans[0].kind, warnings=warnings, elapsed_s=time.perf_counter() - t0)
