"""What every study shares: one plan per flight model for all power models, input checks, JSON helpers.

One plan serves every power model
---------------------------------
The seed's power depends on the throttle alone and gliding is free, so a candidate's energy is
``P(throttle) * t_switch`` and its switch time does not depend on the power model. Each study
therefore plans once per flight model (per coefficient variant, per Monte Carlo sample) and
multiplies that plan's switch-time grid by each power curve (:func:`grid_optima`). Only the
*continuous* optimum (the planner's refinement) differs per power model, because where the zoom
goes depends on P; with ``refine=True`` each further power model costs one more refinement of the
same plan (:func:`model.planning.planner.refine_plan`), not another grid. :func:`solve` does both and
returns a :class:`Solved`.

Every study takes an optional ``progress(done, total)`` callback (:data:`Progress`); the CLI prints
it. :func:`run_all` runs a study's plans, one after the other or on a thread pool, and reports each.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from model.flight.checks import Finding
from model.flight.params import Params, validate_params
from model.flight.presets import DEFAULT_PRESET, get_preset
from model.flight.power import POWER_KINDS, PowerModel, make_power_model
from model.planning.planner import plan, refine_plan
from model.planning.result import Candidate, PlanResult
from model.planning.scenario import Scenario, validate_scenario
from model.studies.defaults import DEFAULT_WORKERS

__all__ = [
    "Progress",
    "DEFAULT_WORKERS",
    "Optimum",
    "optimum_from_candidate",
    "grid_optima",
    "Solved",
    "solve",
    "run_all",
    "check_study_inputs",
    "check_int",
    "check_powers",
    "power_models",
    "json_number",
    "json_array",
    "json_fields",
    "json_scenario",
    "json_findings",
    "unique_findings",
]

#: ``progress(done, total)``, called after each unit of work (a plan, a variant, a sample).
Progress = Callable[[int, int], None]


# --------------------------------------------------------------------------------------------------
# JSON helpers


def json_number(v: Any) -> float | None:
    """A JSON number: None for NaN/inf/None."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def json_array(a: np.ndarray) -> list:
    """An array as nested lists with None for NaN (JSON has no NaN)."""
    return [json_array(r) for r in a] if a.ndim > 1 else [json_number(v) for v in a]


def json_fields(obj) -> dict:
    """A flat dataclass as JSON: NaN/inf floats become None."""
    return {f.name: (json_number(v) if isinstance(v, float) else v)
            for f, v in ((f, getattr(obj, f.name)) for f in dataclasses.fields(obj))}


def json_scenario(s: Scenario) -> dict:
    """A scenario as a (nested) dict."""
    return dataclasses.asdict(s)


def json_findings(findings: Sequence[Finding]) -> list[dict]:
    """Findings as JSON objects ``{"mode", "code", "message"}``."""
    return [f.to_dict() for f in findings]


def unique_findings(*lists: Sequence[Finding]) -> list[Finding]:
    """The findings of several plans, each once, in order."""
    return list(dict.fromkeys(f for fs in lists for f in fs))


# --------------------------------------------------------------------------------------------------
# input checks


def check_int(name: str, value: Any, minimum: int | None = None) -> int:
    """``value`` as an int; ValueError naming ``name`` for a bool, a non-integer or one below ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or (minimum is not None and value < minimum):
        bound = "" if minimum is None else f" >= {minimum}"
        raise ValueError(f"{name}: must be an integer{bound}, got {value!r}")
    return int(value)


def check_powers(powers: Sequence[str]) -> tuple[str, ...]:
    """Power model kinds, each known and given once; ValueError naming ``powers`` otherwise."""
    powers = tuple(powers)
    if not powers:
        raise ValueError("powers: at least one power model is needed")
    bad = [p for p in powers if p not in POWER_KINDS]
    if bad:
        raise ValueError(f"powers: expected some of {', '.join(POWER_KINDS)}, got {', '.join(map(repr, bad))}")
    if len(set(powers)) != len(powers):
        raise ValueError(f"powers: each power model once, got {', '.join(powers)}")
    return powers


def check_study_inputs(scenario: Scenario | None, params: Params | None, powers: Sequence[str], workers: int = 1):
    """The inputs every study takes, validated: ``(scenario, params, powers, workers)``; None gives the defaults
    (the default scenario, the :data:`~model.flight.presets.DEFAULT_PRESET` parameters)."""
    scenario = validate_scenario(Scenario() if scenario is None else scenario)
    params = validate_params(get_preset(DEFAULT_PRESET) if params is None else params)
    return scenario, params, check_powers(powers), check_int("workers", workers, 1)


def power_models(scenario: Scenario, powers: Sequence[str]) -> dict[str, PowerModel]:
    """The power model of each kind in ``powers``, with the scenario's cubic coefficient."""
    return {k: make_power_model(k, cubic_a2_W=scenario.cubic_a2_W) for k in powers}


# --------------------------------------------------------------------------------------------------
# running a study's plans


def run_all(jobs: Sequence[Callable[[], Any]], workers: int, progress: Progress | None) -> list:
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
        return {"pitch_rad": json_number(self.pitch_rad), "thrust": json_number(self.thrust),
                "switch_time_s": json_number(self.switch_time_s), "energy_J": json_number(self.energy_J),
                "source": self.source}


def optimum_from_candidate(c: Candidate, source: str) -> Optimum:
    """A planner's candidate as an :class:`Optimum` from ``source``."""
    return Optimum(pitch_rad=c.pitch_rad, thrust=c.thrust, switch_time_s=c.t_switch_s, energy_J=c.energy_J, source=source)


def grid_optima(result: PlanResult, models: Mapping[str, PowerModel]) -> dict[str, Optimum | None]:
    """The best grid node of every power model from ONE plan's switch-time grid.

    E[i, j] = P_k(thrust_j) * t_switch[i, j] for every model k: no re-planning per power model.
    Ties go to the first node in pitch-major order, as the planner's own ``best`` does.
    """
    if result.kind == "glide-only" and result.best is not None:
        return {k: optimum_from_candidate(result.best, "glide-only") for k in models}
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
class Solved:
    """One flight model planned for every power model (what :func:`solve` returns).

    Attributes
    ----------
    kind : str
        The plan's kind ('climb-glide', 'glide-only', 'unreachable').
    warnings : list of str
    base : PlanResult
        The plan whose switch-time grid serves every power model.
    grid : dict of str to Optimum or None
        Best grid node per power model.
    refined : dict of str to Optimum or None
        Continuous optimum per power model when refined (the grid node where a refinement found none);
        the glide for a glide-only plan; empty otherwise.
    """

    kind: str
    warnings: list[str]
    base: PlanResult
    grid: dict[str, Optimum | None]
    refined: dict[str, Optimum | None]

    @property
    def findings(self) -> list[Finding]:
        """The physical checks of the set and of the base plan (:attr:`PlanResult.findings`)."""
        return list(self.base.findings)

    def optimum(self, kind: str, refine: bool) -> Optimum | None:
        """Power model ``kind``'s entry of ``refined`` with ``refine`` (if it has one), else its grid node."""
        return self.refined.get(kind) if refine and kind in self.refined else self.grid.get(kind)


def solve(scenario: Scenario, params: Params, powers: tuple[str, ...], refine: bool, integrator: str,
          progress: Progress | None = None, checks: bool = True) -> Solved:
    """Plan ``params`` once for the grid optima of all ``powers``; refine each power model if asked.

    Inputs are taken as validated (:func:`check_study_inputs`). ``progress`` counts the plan and, with
    ``refine``, the refinement of every further power model. ``checks`` runs the physical checks
    (:attr:`Solved.findings`; off for variants whose findings a study does not report).
    """
    models = power_models(scenario, powers)
    total = len(powers) if refine else 1
    if progress:
        progress(0, total)
    base = plan(dataclasses.replace(scenario, power=powers[0]), params, integrator=integrator, refine=refine,
                trajectories=False, checks=checks)
    if progress:
        progress(1, total)
    grid = grid_optima(base, models)  # every power model from this one plan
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
        refined = {k: (optimum_from_candidate(r.candidate, "refined") if r is not None else grid[k])
                   for k, r in refinements.items()}
    if progress and refine and (base.best is None or base.kind == "glide-only"):  # nothing left to refine
        progress(total, total)
    return Solved(kind=base.kind, warnings=list(base.warnings), base=base, grid=grid, refined=refined)
