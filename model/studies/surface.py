"""Energy over the (pitch, throttle) grid for every power model, from one plan (the seed's figures 4.5-4.7)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from model.flight.checks import Finding
from model.flight.params import Params
from model.flight.power import POWER_KINDS
from model.planning.scenario import Scenario
from model.studies.common import (
    Optimum,
    Progress,
    check_study_inputs,
    json_array,
    json_findings,
    json_scenario,
    power_models,
    solve,
)

if TYPE_CHECKING:  # pandas only for to_frame: a study that prints JSON or text never loads it
    import pandas as pd

__all__ = ["EnergySurface", "energy_surface"]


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
    findings : list of Finding
        The physical checks of the set and of the plan (:attr:`PlanResult.findings`).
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
    findings: list[Finding] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        return any(o is not None for o in self.optimum.values())

    def energy(self, power: str) -> np.ndarray:
        """Energy of one power model [J], shape (N, M)."""
        return self.energy_J[self.powers.index(power)]

    def to_dict(self) -> dict:
        return {
            "study": "surface",
            "scenario": json_scenario(self.scenario),
            "kind": self.kind,
            "pitches_rad": json_array(self.pitches_rad),
            "thrusts": json_array(self.thrusts),
            "switch_time_s": json_array(self.switch_time_s),
            "status": self.status.tolist(),
            "powers": {
                k: {"model": self.power_descriptions[k], "energy_J": json_array(self.energy(k)),
                    "optimum": None if self.optimum[k] is None else self.optimum[k].to_dict(),
                    "refined": None if self.refined.get(k) is None else self.refined[k].to_dict()}
                for k in self.powers
            },
            "warnings": list(self.warnings),
            "findings": json_findings(self.findings),
            "elapsed_s": self.elapsed_s,
        }

    def to_frame(self) -> pd.DataFrame:
        """Long table: one row per (power, pitch, thrust)."""
        import pandas as pd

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
    scenario, params, powers, _ = check_study_inputs(scenario, params, powers)
    s = solve(scenario, params, powers, refine, integrator, progress)
    g = scenario.grid
    models = power_models(scenario, powers)
    t_sw = s.base.switch_time_grid()
    # one switch-time grid, every power model: E = P(throttle) * t_switch
    energy = np.stack([models[k].power_W(g.thrusts())[None, :] * t_sw for k in powers])
    return EnergySurface(
        scenario=scenario, pitches_rad=g.pitches(), thrusts=g.thrusts(), switch_time_s=t_sw,
        status=s.base.status_grid(), powers=powers, power_descriptions={k: m.describe() for k, m in models.items()},
        energy_J=energy, optimum=s.grid, refined=s.refined if refine else {}, kind=s.kind, warnings=s.warnings,
        elapsed_s=time.perf_counter() - t0, findings=s.findings)
