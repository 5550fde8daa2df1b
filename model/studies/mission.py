"""The best plan's energy against the physical floor (``m g height``) and a battery."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from model.flight.checks import Finding
from model.flight.integrate import Trajectory
from model.flight.params import Params
from model.flight.power import POWER_KINDS
from model.planning.planner import plan
from model.planning.result import PlanResult
from model.planning.scenario import Scenario
from model.studies.common import (
    Progress,
    check_study_inputs,
    json_fields,
    json_findings,
    json_scenario,
    run_all,
    unique_findings,
)
from model.studies.defaults import DEFAULT_BATTERY_WH

if TYPE_CHECKING:  # pandas only for to_frame: a study that only prints JSON never loads it
    import pandas as pd

__all__ = ["DEFAULT_BATTERY_WH", "MissionRow", "MissionSummary", "summarize_plan", "mission_summary"]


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
        return json_fields(self)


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
    findings : list of Finding
        The physical checks of the set and of each power model's plan, each once.
    """

    scenario: Scenario
    battery_Wh: float
    usable_fraction: float
    rows: list[MissionRow]
    kind: str
    warnings: list[str]
    elapsed_s: float = 0.0
    findings: list[Finding] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"study": "mission", "scenario": json_scenario(self.scenario), "battery_Wh": self.battery_Wh,
                "usable_fraction": self.usable_fraction, "kind": self.kind, "rows": [r.to_dict() for r in self.rows],
                "warnings": list(self.warnings), "findings": json_findings(self.findings), "elapsed_s": self.elapsed_s}

    def to_frame(self) -> pd.DataFrame:
        import pandas as pd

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


def _mechanical_energy_gain_J(tr: Trajectory | None, mass_kg: float, g_m_s2: float) -> float | None:
    """Potential plus kinetic (ground-speed) energy gained from the first to the last sample of ``tr`` [J].

    None without a sampled flight (``tr`` None or empty).
    """
    if tr is None or not tr.t_s.size:
        return None
    v0 = tr.vx_m_s[0] ** 2 + tr.vh_m_s[0] ** 2
    v1 = tr.vx_m_s[-1] ** 2 + tr.vh_m_s[-1] ** 2
    return float(mass_kg * g_m_s2 * (tr.h_m[-1] - tr.h_m[0]) + 0.5 * mass_kg * (v1 - v0))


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
    mech = _mechanical_energy_gain_J(c.trajectory, air.mass_kg, air.g_m_s2)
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


def _energy_warnings(rows: Sequence[MissionRow], mass_kg: float) -> list[str]:
    """One line per row whose energy is below the height's floor or below the mechanical energy gained."""
    warnings = []
    for r in rows:
        if r.below_floor:
            warnings.append(f"{r.power}: the plan's {r.energy_J:.1f} J is below the {r.floor_J:.1f} J needed to lift "
                            f"{mass_kg:g} kg by the height gained: the flight model or power curve "
                            "supplies energy no real propulsion chain can (see the README).")
        elif r.mechanical_ratio is not None and r.mechanical_ratio < 1:
            warnings.append(f"{r.power}: the plan's {r.energy_J:.1f} J is below the {r.mechanical_J:.1f} J of potential "
                            "and kinetic energy it gains: the climb's thrust does more work than the power curve "
                            "charges for it (see the README).")
    return warnings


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
        As :func:`model.studies.surface.energy_surface`; progress counts plans.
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
    scenario, params, powers, _ = check_study_inputs(scenario, params, powers)
    battery_Wh, usable_fraction = _check_battery(battery_Wh, usable_fraction)
    # One plan per power model: the row needs each optimum's sampled flight (for its kinetic energy),
    # which only the plan of that power model carries. The steady flight is computed once.
    plans = run_all([lambda k=k: plan(dataclasses.replace(scenario, power=k), params, integrator=integrator,
                                       refine=refine, trajectories=False) for k in powers], 1, progress)
    rows = [r for r in (summarize_plan(p, battery_Wh, usable_fraction) for p in plans) if r is not None]
    warnings = list(plans[0].warnings) + _energy_warnings(rows, params.airframe.mass_kg)
    return MissionSummary(scenario=scenario, battery_Wh=battery_Wh, usable_fraction=usable_fraction, rows=rows,
                          kind=plans[0].kind, warnings=warnings, elapsed_s=time.perf_counter() - t0,
                          findings=unique_findings(*(p.findings for p in plans)))
