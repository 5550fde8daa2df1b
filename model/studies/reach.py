"""Reach maps: from a start A, the cheapest plan to every goal cell of the vertical plane.

Pilots ask "where can I get from here, and what does it cost?". :func:`reach_map` answers it on a
grid of goal cells (cell centres over an x and an altitude range): for every cell one plan, its
kind (``climb-glide``, ``glide-only``, ``unreachable``; ``failed`` with the error when a plan raised),
the energy [J] of its cheapest candidate (the grid's best, or the refined optimum with
``refine=True``), that candidate's throttle and pitch, and the share of the battery it uses. With a
Monte Carlo set (a fitted set's coefficients and covariance) every draw plans every cell once more,
and each cell gets the probability of being reached within the battery.

Work shared between cells
-------------------------
A cell is a whole plan, but cells share work:

* the steady-flight searches (best and steepest glide, steepest climb: about 30 ms for a new set) depend
  on the parameters only; :mod:`model.flight.steady` caches them, so a map pays them once per
  coefficient set and worker process, not once per cell;
* the climbs: every candidate climbs from A until the goal's x whatever the goal's altitude, so the
  cells of one column fly the same climbs (:class:`model.planning.planner.ClimbCache`, about a third of
  a climb-glide plan);
* the glide from A (switching at once) depends on the goal's x too, but costs about 0.1 ms per plan:
  not worth sharing.

Tasks are therefore blocks of whole columns (or of part of a tall column), at least
:data:`MIN_TASK_CELLS` cells (about 100 ms and more, Dask's guidance), and run serially or on Dask
(:mod:`model.studies.sweep`) with the same results.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from model.flight.params import Params, finite_float
from model.planning.scenario import Scenario
from model.studies.defaults import DEFAULT_BATTERY_WH, DEFAULT_REACH_CELLS, SERIAL_MAX_PLANS

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd

__all__ = ["REACH_KINDS", "MIN_TASK_CELLS", "MAX_TASK_CELLS", "ReachMap", "ReachTask", "CellResult", "reach_map",
           "reach_tasks", "run_reach_task", "choose_scheduler", "default_ranges"]

#: A cell's kind: the plan's kind, 'unreachable' also for a climb-glide plan without a feasible
#: candidate, 'failed' when planning raised (the error is kept), 'cancelled' when the map was stopped first.
REACH_KINDS = ("climb-glide", "glide-only", "unreachable", "failed", "cancelled")

#: Fewest cells per task (whole columns are joined up to it): about 100-300 ms of planning.
MIN_TASK_CELLS = 16

#: Most cells per task (a taller column is split): keeps progress and load balance fine-grained.
MAX_TASK_CELLS = 256


@dataclass
class ReachMap:
    """The cheapest plan from A to every goal cell, and with Monte Carlo the probability of reaching it.

    Arrays are indexed ``[j, i]``: altitude row j, x column i.

    Attributes
    ----------
    scenario : Scenario
        The template: start A, airspeed, power model, grid, tolerance (its goal is only marked in figures).
    x_m : ndarray, shape (NX,)
        Cell centres along x [m].
    h_m : ndarray, shape (NH,)
        Cell centres in altitude [m].
    kind : ndarray of str, shape (NH, NX)
        One of :data:`REACH_KINDS`.
    energy_J : ndarray, shape (NH, NX)
        Energy of the cheapest plan [J]; 0 for glide-only cells, NaN where none.
    thrust : ndarray, shape (NH, NX)
        Its climb throttle [-] (0 for glide-only), NaN where none.
    pitch_rad : ndarray, shape (NH, NX)
        Its climb pitch (the glide pitch for glide-only) [rad], NaN where none.
    battery_share : ndarray, shape (NH, NX)
        ``energy_J`` over the usable battery energy [-], NaN where none.
    error : ndarray of str, shape (NH, NX)
        The error of failed cells, '' elsewhere.
    battery_Wh, usable_fraction : float
        The battery: nominal energy [Wh] and the usable share.
    refine : bool
        Energies are the refined optimum (else the best grid node).
    probability : ndarray, shape (NH, NX), or None
        Monte Carlo: the share of valid draws that reach the cell within the usable battery.
    n_samples, n_valid : int
        Monte Carlo draws, and those giving physical parameters (the probability's denominator).
    mc_failed : ndarray of int, shape (NH, NX), or None
        Monte Carlo: draws whose plan of the cell failed (counted as not reaching it).
    monte_carlo : dict or None
        The sampled set: ``mode``, ``names``, ``mean``, ``seed``.
    scheduler : str
        Where the tasks ran ('serial', 'local' or a cluster address); ``workers`` processes, ``n_tasks`` tasks.
    cancelled : bool
        Stopped by ``should_stop`` before every cell was planned (those cells are 'cancelled').
    shared_climbs : int
        Plans that reused a climb batch of the same column instead of flying it again.
    elapsed_s : float
    notes : list of str
    """

    scenario: Scenario
    x_m: np.ndarray
    h_m: np.ndarray
    kind: np.ndarray
    energy_J: np.ndarray
    thrust: np.ndarray
    pitch_rad: np.ndarray
    battery_share: np.ndarray
    error: np.ndarray
    battery_Wh: float
    usable_fraction: float
    refine: bool
    probability: np.ndarray | None = None
    n_samples: int = 0
    n_valid: int = 0
    mc_failed: np.ndarray | None = None
    monte_carlo: dict | None = None
    scheduler: str = "serial"
    workers: int = 1
    n_tasks: int = 0
    cancelled: bool = False
    shared_climbs: int = 0
    elapsed_s: float = 0.0
    notes: list[str] = field(default_factory=list)

    @property
    def n_cells(self) -> int:
        return int(self.kind.size)

    @property
    def feasible(self) -> bool:
        """Some cell is reachable."""
        import numpy as np

        return bool(np.isin(self.kind, ("climb-glide", "glide-only")).any())

    def counts(self) -> dict[str, int]:
        """Cells of each kind (kinds that occur)."""
        return {k: int((self.kind == k).sum()) for k in REACH_KINDS if (self.kind == k).any()}

    def cells(self) -> list[dict]:
        """One dict per cell, x fastest: ``x_m, h_m, kind, energy_J, thrust, pitch_rad, battery_share``,
        ``probability`` (None without Monte Carlo) and ``error`` (None unless failed)."""
        from model.studies.common import json_number

        out = []
        for j, h in enumerate(self.h_m):
            for i, x in enumerate(self.x_m):
                out.append({"x_m": float(x), "h_m": float(h), "kind": str(self.kind[j, i]),
                            "energy_J": json_number(self.energy_J[j, i]), "thrust": json_number(self.thrust[j, i]),
                            "pitch_rad": json_number(self.pitch_rad[j, i]),
                            "battery_share": json_number(self.battery_share[j, i]),
                            "probability": None if self.probability is None else json_number(self.probability[j, i]),
                            "error": str(self.error[j, i]) or None})
        return out

    def to_dict(self) -> dict:
        from model.studies.common import json_array, json_scenario

        return {
            "study": "reach",
            "scenario": json_scenario(self.scenario),
            "start_m": [float(v) for v in self.scenario.start_m],
            "x_m": json_array(self.x_m),
            "h_m": json_array(self.h_m),
            "power": self.scenario.power,
            "optimum": "refined" if self.refine else "grid",
            "battery_Wh": self.battery_Wh,
            "usable_fraction": self.usable_fraction,
            "cells": self.cells(),
            "counts": self.counts(),
            "monte_carlo": None if self.monte_carlo is None else {**self.monte_carlo, "n_samples": self.n_samples,
                                                                 "n_valid": self.n_valid},
            "scheduler": self.scheduler,
            "workers": self.workers,
            "n_tasks": self.n_tasks,
            "cancelled": self.cancelled,
            "shared_climbs": self.shared_climbs,
            "elapsed_s": self.elapsed_s,
            "notes": list(self.notes),
        }

    def to_frame(self) -> pd.DataFrame:
        """One row per cell (the columns of :meth:`cells`)."""
        import pandas as pd

        return pd.DataFrame(self.cells())


# --------------------------------------------------------------------------------------------------
# tasks: blocks of cells, one flight model each


@dataclass(frozen=True)
class ReachTask:
    """Cells of one column block planned with one flight model (what a worker runs).

    Attributes
    ----------
    draw : int
        -1 for the nominal parameters, k for Monte Carlo draw k.
    columns : tuple of int
        Column indices i of the cells, one per cell.
    rows : tuple of int
        Row indices j, one per cell.
    goals : tuple of (float, float)
        The cells' centres (x, altitude) [m].
    scenario : Scenario
    params : Params
    refine : bool
    """

    draw: int
    columns: tuple[int, ...]
    rows: tuple[int, ...]
    goals: tuple[tuple[float, float], ...]
    scenario: Scenario
    params: Params
    refine: bool


@dataclass(frozen=True)
class CellResult:
    """What a task returns per cell: kind, energy [J], throttle [-], pitch [rad] (NaN where none), error."""

    kind: str
    energy_J: float
    thrust: float
    pitch_rad: float
    error: str = ""


def _plan_cell(scenario: Scenario, params: Params, goal: tuple[float, float], refine: bool, climbs) -> CellResult:
    from model.planning.planner import plan

    # no physical checks: a cell reports no findings, and they would cost a fifth of each new set's plan
    r = plan(dataclasses.replace(scenario, goal_m=goal), params, refine=refine, trajectories=False, checks=False,
             climbs=climbs)
    best = r.refined.candidate if refine and r.refined is not None else r.best
    if best is None:
        return CellResult("unreachable", math.nan, math.nan, math.nan)
    return CellResult(r.kind, float(best.energy_J), float(best.thrust), float(best.pitch_rad))


def run_reach_task(task: ReachTask) -> tuple[list[CellResult], int]:
    """Plan every cell of ``task`` (sharing the column's climbs); a cell that raises is 'failed' with its error.

    Returns the cells' results in the task's order and how many plans reused a climb batch.
    """
    from model.planning.planner import ClimbCache
    from model.studies.sweep import _error_text

    climbs = ClimbCache(size=1)  # the cells come column by column: the last column's climbs are all a plan needs
    out = []
    for goal in task.goals:
        try:
            out.append(_plan_cell(task.scenario, task.params, goal, task.refine, climbs))
        except Exception as exc:  # one bad cell must not lose the block: record it with its error
            out.append(CellResult("failed", math.nan, math.nan, math.nan, _error_text(exc)))
    return out, climbs.hits


def reach_tasks(scenario: Scenario, params: Params, x_m: Sequence[float], h_m: Sequence[float], refine: bool,
                draw: int = -1) -> list[ReachTask]:
    """The cells as tasks: whole columns joined up to :data:`MIN_TASK_CELLS`, tall ones cut at :data:`MAX_TASK_CELLS`."""
    nh = len(h_m)
    per_col = max(1, math.ceil(MIN_TASK_CELLS / nh)) if nh < MIN_TASK_CELLS else 1
    chunk = min(nh, MAX_TASK_CELLS)
    tasks = []
    for i0 in range(0, len(x_m), per_col):
        cols = range(i0, min(i0 + per_col, len(x_m)))
        for j0 in range(0, nh, chunk):
            cells = [(i, j) for i in cols for j in range(j0, min(j0 + chunk, nh))]
            tasks.append(ReachTask(draw=draw, columns=tuple(i for i, _ in cells), rows=tuple(j for _, j in cells),
                                   goals=tuple((float(x_m[i]), float(h_m[j])) for i, j in cells), scenario=scenario,
                                   params=params, refine=refine))
    return tasks


def choose_scheduler(scheduler: str, n_plans: int) -> tuple[str, str]:
    """The scheduler for ``'auto'`` (serial up to :data:`SERIAL_MAX_PLANS` plans, else local Dask when installed),
    with a note ('' when there is nothing to say); other names pass through."""
    from model.studies.sweep import check_scheduler, dask_available

    if scheduler != "auto":
        return check_scheduler(scheduler), ""
    if n_plans <= SERIAL_MAX_PLANS:
        return "serial", ""
    if dask_available():
        return "local", f"{n_plans} plans: on a local Dask cluster (--scheduler serial to stay in this process)"
    return "serial", (f"{n_plans} plans run in this process; Dask would spread them over this machine's cores "
                      f"({_dask_hint()})")


def _dask_hint() -> str:
    from model.studies.sweep import DASK_HINT

    return DASK_HINT


# --------------------------------------------------------------------------------------------------
# the study


def _cell_centres(name: str, rng: Sequence[float], n: int) -> np.ndarray:
    import numpy as np

    from model.studies.common import check_int

    n = check_int(f"cells ({name})", n, 1)
    if n > 1000:
        raise ValueError(f"cells ({name}): at most 1000, got {n}")
    try:
        lo, hi = (finite_float(f"{name}_range", v) for v in rng)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}_range: expected two finite numbers (LO, HI), got {rng!r}") from exc
    if not lo < hi:
        raise ValueError(f"{name}_range: LO must be below HI, got ({lo:g}, {hi:g})")
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def default_ranges(start_m: Sequence[float], min_altitude_m: float = 0.0) -> tuple[tuple[float, float], tuple[float, float]]:
    """The map's default extent around a start A: x from 150 m behind to 450 m ahead, altitude from the
    lowest allowed (``min_altitude_m``, the ground by default) to 80 m above A."""
    xa, ha = (float(v) for v in start_m)
    return (xa - 150.0, xa + 450.0), (float(min_altitude_m), max(ha, float(min_altitude_m)) + 80.0)


def reach_map(
    scenario: Scenario | None = None,
    params: Params | None = None,
    x_range_m: Sequence[float] | None = None,
    h_range_m: Sequence[float] | None = None,
    cells: Sequence[int] = DEFAULT_REACH_CELLS,
    battery_Wh: float = DEFAULT_BATTERY_WH,
    usable_fraction: float = 1.0,
    refine: bool = False,
    monte_carlo: dict | None = None,
    n_samples: int = 100,
    seed: int = 0,
    scheduler: str = "auto",
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> ReachMap:
    """The cheapest plan from the scenario's start to every goal cell, optionally with Monte Carlo reach.

    Parameters
    ----------
    scenario : Scenario, optional
        Start A, airspeed, power model, grid, tolerance; its goal is not planned (it is marked in figures).
    params : Params, optional
        The flight model.
    x_range_m, h_range_m : (float, float), optional
        The map's extent in x and altitude [m]; cells are centred in it (default: :func:`default_ranges`).
        The altitude range may not reach below the scenario's ``min_altitude_m``.
    cells : (int, int)
        Cells along x and along the altitude, each 1-1000.
    battery_Wh : float
        Battery energy [Wh] (default :data:`model.studies.defaults.DEFAULT_BATTERY_WH`).
    usable_fraction : float
        Usable share of the battery, in (0, 1].
    refine : bool
        Each cell's refined optimum instead of its best grid node (about 1.5-2 x the time).
    monte_carlo : dict, optional
        A fitted set's distribution: ``mode``, ``names``, ``mean``, ``covariance`` (as
        :func:`model.studies.monte_carlo_study.monte_carlo` takes them, e.g. from the CLI's
        ``load_fit_json``); then every draw plans every cell (grid optimum) for ``probability``.
    n_samples, seed : int
        Monte Carlo draws and the random seed.
    scheduler : str
        'auto' (serial for small maps, a local Dask cluster for large ones), 'serial', 'local' or a
        Dask cluster's address ``tcp://HOST:PORT``.
    workers : int, optional
        Worker processes of a local cluster (default: the machine's cores).
    progress : callable(done, total), optional
        Cells planned so far (Monte Carlo draws included).
    should_stop : callable() -> bool, optional
        Asked between tasks; True stops the map (the cells not planned are 'cancelled').

    Returns
    -------
    ReachMap
    """
    import numpy as np

    from model.studies.common import check_int, check_study_inputs
    from model.studies.mission import _check_battery
    from model.studies.sweep import run_tasks

    t0 = time.perf_counter()
    scenario, params, _, _ = check_study_inputs(scenario, params, (scenario.power if scenario else "linear",))
    battery_Wh, usable_fraction = _check_battery(battery_Wh, usable_fraction)
    try:
        nx, nh = cells
    except (TypeError, ValueError):
        raise ValueError(f"cells: expected (NX, NH), got {cells!r}") from None
    x_default, h_default = default_ranges(scenario.start_m, scenario.min_altitude_m)
    x_m = _cell_centres("x", x_default if x_range_m is None else x_range_m, nx)
    h_m = _cell_centres("h", h_default if h_range_m is None else h_range_m, nh)
    if h_range_m is not None and h_range_m[0] < scenario.min_altitude_m:
        raise ValueError(f"h_range: LO {h_range_m[0]:g} m is below the scenario's min_altitude_m "
                         f"{scenario.min_altitude_m:g} m (no goal may lie there)")
    if workers is not None:
        workers = check_int("workers", workers, 1)

    tasks = reach_tasks(scenario, params, x_m, h_m, refine)
    mc_info, n_valid, sample_params = None, 0, []
    if monte_carlo is not None:
        from model.studies.monte_carlo_study import _check_distribution, _draw

        missing = [k for k in ("mode", "names", "mean", "covariance") if k not in monte_carlo]
        if missing:
            raise ValueError(f"monte_carlo: missing {', '.join(missing)}")
        n_samples, seed = check_int("n_samples", n_samples, 1), check_int("seed", seed)
        mode = monte_carlo["mode"]
        names, mu, cov = _check_distribution(mode, monte_carlo["names"], monte_carlo["mean"], monte_carlo["covariance"])
        _, sample_params = _draw(params, mode, names, mu, cov, n_samples, seed)
        n_valid = sum(p is not None for p in sample_params)
        mc_info = {"mode": mode, "names": list(names), "mean": [float(v) for v in mu], "seed": seed}
        for k, p in enumerate(sample_params):
            if p is not None:  # draws ordered one after the other: a worker's caches serve a draw's blocks
                tasks += reach_tasks(scenario, p, x_m, h_m, refine=False, draw=k)

    n_plans = sum(len(t.goals) for t in tasks)
    chosen, note = choose_scheduler(scheduler, n_plans)
    sweep = run_tasks(run_reach_task, tasks, scheduler=chosen, workers=workers, sizes=[len(t.goals) for t in tasks],
                      progress=progress, should_stop=should_stop)

    shape = (nh, nx)
    kind = np.full(shape, "cancelled", dtype=object)
    energy, thrust, pitch = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    error = np.full(shape, "", dtype=object)
    usable_J = battery_Wh * 3600.0 * usable_fraction
    reached = np.zeros(shape, dtype=int) if monte_carlo is not None else None
    mc_failed = np.zeros(shape, dtype=int) if monte_carlo is not None else None
    shared = 0
    for task, outcome in zip(tasks, sweep.outcomes):
        if not outcome.ran:
            continue
        if outcome.error is not None:  # the whole task was lost (a worker died): every cell keeps the error
            results = [CellResult("failed", math.nan, math.nan, math.nan, outcome.error)] * len(task.goals)
        else:
            results, hits = outcome.result
            shared += hits
        for i, j, c in zip(task.columns, task.rows, results):
            if task.draw < 0:
                kind[j, i], energy[j, i], thrust[j, i], pitch[j, i], error[j, i] = (c.kind, c.energy_J, c.thrust,
                                                                                   c.pitch_rad, c.error)
            elif c.kind == "failed":
                mc_failed[j, i] += 1
            elif c.kind in ("climb-glide", "glide-only") and c.energy_J <= usable_J:
                reached[j, i] += 1
    probability = None
    if reached is not None:
        probability = reached / n_valid if n_valid else np.full(shape, np.nan)
        if sweep.cancelled:
            probability = np.where(kind == "cancelled", np.nan, probability)
    notes = [note] if note else []
    if sweep.cancelled:
        notes.append("stopped before every cell was planned: the cells left are 'cancelled'")
    if monte_carlo is not None and n_valid < n_samples:
        notes.append(f"{n_samples - n_valid} of {n_samples} draws give non-physical parameters and are left out")
    return ReachMap(scenario=scenario, x_m=x_m, h_m=h_m, kind=kind, energy_J=energy, thrust=thrust, pitch_rad=pitch,
                    battery_share=energy / usable_J, error=error, battery_Wh=battery_Wh, usable_fraction=usable_fraction,
                    refine=refine, probability=probability, n_samples=n_samples if monte_carlo is not None else 0,
                    n_valid=n_valid, mc_failed=mc_failed, monte_carlo=mc_info, scheduler=sweep.scheduler,
                    workers=sweep.workers, n_tasks=len(tasks), cancelled=sweep.cancelled, shared_climbs=shared,
                    elapsed_s=time.perf_counter() - t0, notes=notes)
