"""Per throttle, the shortest climb and every power model's energy (the seed's figures 4.8-4.10), and the
seed's shortcut (power times shortest-climb time) against the full plan."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from model.flight.checks import Finding
from model.flight.params import Params
from model.flight.power import POWER_KINDS, PowerModel
from model.planning.scenario import Scenario
from model.studies.common import (
    Optimum,
    Progress,
    check_int,
    check_study_inputs,
    json_array,
    json_findings,
    json_number,
    json_scenario,
    power_models,
    solve,
)

if TYPE_CHECKING:  # pandas only for to_frame: a study that prints JSON or text never loads it
    import pandas as pd

__all__ = ["ThrustStudy", "thrust_study"]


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
    findings : list of Finding
        The physical checks of the set and of the plan (:attr:`PlanResult.findings`).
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
    findings: list[Finding] = field(default_factory=list)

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
                d[f"{tag}_thrust"] = None if o is None else json_number(o.thrust)
                d[f"{tag}_pitch_rad"] = None if o is None else json_number(o.pitch_rad)
                d[f"{tag}_energy_J"] = None if o is None else json_number(o.energy_J)
            d["plan_source"] = None if pl is None else pl.source
            if sc is not None and pl is not None and pl.energy_J > 0:
                d["difference_J"] = json_number(sc.energy_J - pl.energy_J)
                d["difference_pct"] = json_number(100.0 * (sc.energy_J - pl.energy_J) / pl.energy_J)
                d["thrust_difference"] = json_number(sc.thrust - pl.thrust)
            else:
                d["difference_J"] = d["difference_pct"] = d["thrust_difference"] = None
            rows.append(d)
        return rows

    def to_dict(self) -> dict:
        return {
            "study": "thrust",
            "scenario": json_scenario(self.scenario),
            "kind": self.kind,
            "thrusts": json_array(self.thrusts),
            "best_pitch_rad": json_array(self.best_pitch_rad),
            "min_switch_time_s": json_array(self.min_switch_time_s),
            "powers": {k: {"model": self.power_descriptions[k], "energy_J": json_array(self.energy_J[i]),
                           "fine_energy_J": json_array(self.fine_energy_J[i])} for i, k in enumerate(self.powers)},
            "fine_thrusts": json_array(self.fine_thrusts),
            "comparison": self.comparison(),
            "warnings": list(self.warnings),
            "findings": json_findings(self.findings),
            "elapsed_s": self.elapsed_s,
        }

    def to_frame(self) -> pd.DataFrame:
        """One row per (power, thrust)."""
        import pandas as pd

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
    from scipy.interpolate import PchipInterpolator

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
        As :func:`model.studies.surface.energy_surface`.
    refine : bool
        Compare the shortcut with the planner's continuous optimum (True) or its best grid node.
    n_fine : int
        Points of the interpolated shortcut curve, >= 2.

    Returns
    -------
    ThrustStudy
    """
    t0 = time.perf_counter()
    scenario, params, powers, _ = check_study_inputs(scenario, params, powers)
    n_fine = check_int("n_fine", n_fine, 2)
    s = solve(scenario, params, powers, refine, integrator, progress)
    g = scenario.grid
    models = power_models(scenario, powers)
    thrusts = g.thrusts()
    best_pitch, t_min = _shortest_climbs(g.pitches(), s.base.switch_time_grid())
    # at each throttle the power is fixed, so the shortest climb is also the least-energy climb
    energy = np.stack([models[k].power_W(thrusts) * t_min for k in powers])
    fine, fine_e, shortcut = _shortcut_curve(thrusts, t_min, best_pitch, models, n_fine)
    return ThrustStudy(
        scenario=scenario, thrusts=thrusts, best_pitch_rad=best_pitch, min_switch_time_s=t_min, powers=powers,
        power_descriptions={k: m.describe() for k, m in models.items()}, energy_J=energy, fine_thrusts=fine,
        fine_energy_J=fine_e, shortcut=shortcut, plan_optimum={k: s.optimum(k, refine) for k in powers},
        grid_optimum=s.grid, kind=s.kind, warnings=s.warnings, elapsed_s=time.perf_counter() - t0,
        findings=s.findings)
