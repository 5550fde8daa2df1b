"""Coefficients changed one at a time by given percentages (the seed's Table 4.3) and the tornado summary."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from model.flight.checks import Finding
from model.flight.input_bounds import shown
from model.flight.params import COEFFICIENT_NAMES, Params, finite_float, validate_params
from model.flight.power import POWER_KINDS
from model.planning.scenario import Scenario
from model.studies.common import (
    DEFAULT_WORKERS,
    Progress,
    Solved,
    check_study_inputs,
    json_fields,
    json_findings,
    json_scenario,
    run_all,
    solve,
)

if TYPE_CHECKING:  # pandas only for to_frame: a study that prints JSON or text never loads it
    import pandas as pd

__all__ = [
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
]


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
        raise ValueError(f"coefficient: expected MODE.NAME such as climb.CL1, got {shown(spec)}")
    parts = spec.replace(":", ".").split(".")
    if len(parts) != 2 or parts[0] not in ("glide", "climb") or parts[1] not in COEFFICIENT_NAMES:
        raise ValueError(f"coefficient: expected MODE.NAME with MODE glide or climb and NAME one of "
                         f"{', '.join(COEFFICIENT_NAMES)} (e.g. climb.CL1), got {shown(spec)}")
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
        return json_fields(self)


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
        return json_fields(self)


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
    findings : list of Finding
        The physical checks of the unchanged set and of its plan (:attr:`PlanResult.findings`).
    """

    scenario: Scenario
    rows: list[SensitivityRow]
    bars: list[TornadoBar]
    refine: bool
    n_plans: int
    elapsed_s: float
    warnings: list[str] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)

    def baseline(self, power: str) -> SensitivityRow:
        return next(r for r in self.rows if r.mode is None and r.power == power)

    def to_dict(self) -> dict:
        return {"study": "sensitivity", "scenario": json_scenario(self.scenario),
                "optimum": "refined" if self.refine else "grid", "rows": [r.to_dict() for r in self.rows],
                "tornado": [b.to_dict() for b in self.bars], "n_plans": self.n_plans, "elapsed_s": self.elapsed_s,
                "warnings": list(self.warnings), "findings": json_findings(self.findings)}

    def to_frame(self) -> pd.DataFrame:
        import pandas as pd

        return pd.DataFrame([r.to_dict() for r in self.rows])

    def tornado_frame(self) -> pd.DataFrame:
        import pandas as pd

        return pd.DataFrame([b.to_dict() for b in self.bars])


def _rows_for(solved: Solved, change: CoefficientChange | None, params: Params, powers: tuple[str, ...], refine: bool,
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


def _variants(params: Params, coefficients: Sequence[tuple[str, str] | str],
              changes_pct: Sequence[float]) -> tuple[list[CoefficientChange], list[Params]]:
    """Each coefficient changed by each percentage (every pair once, in the order given) and its parameters.

    Raises ValueError naming ``coefficients`` or ``changes_pct`` (see :func:`sensitivity_study`).
    """
    coefs = [parse_coefficient(c) if isinstance(c, str) else tuple(c) for c in coefficients]
    for c in coefs:
        if len(c) != 2:
            raise ValueError(f"coefficients: expected (mode, name) pairs, got {shown(c)}")
        parse_coefficient(f"{c[0]}.{c[1]}")
    changes = [finite_float("changes_pct", pct) for pct in changes_pct]
    variants = [CoefficientChange(m, n, pct) for (m, n) in dict.fromkeys(coefs) for pct in dict.fromkeys(changes)]
    variant_params = []
    for v in variants:
        try:
            variant_params.append(validate_params(v.apply(params)))
        except ValueError as exc:
            raise ValueError(f"changes_pct: {v.mode}.{v.name} {v.change_pct:+g} % gives non-physical parameters ({exc})") from None
    return variants, variant_params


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
    plan for its continuous optimum (see :mod:`model.studies.common`).

    Parameters
    ----------
    scenario, params, powers, integrator
        As :func:`model.studies.surface.energy_surface`.
    coefficients : sequence of (mode, name) or 'mode.name'
        Coefficients to change, e.g. ``[('climb', 'CL1')]`` or ``['glide.CL2']``.
    changes_pct : sequence of float
        Changes [%]; each multiplies the coefficient by ``1 + change/100``. 0 is allowed (it must
        reproduce the baseline).
    refine : bool
        Report the planner's continuous optimum (True) or its best grid node (False, one plan per
        variant for all power models). Both are in every row.
    workers : int
        Threads planning variants side by side (see :data:`model.studies.common.DEFAULT_WORKERS`).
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
    scenario, params, powers, workers = check_study_inputs(scenario, params, powers, workers)
    variants, variant_params = _variants(params, coefficients, changes_pct)
    # only the unchanged set's findings are reported: the variants skip the physical checks
    jobs = [lambda p=p, c=(i == 0): solve(scenario, p, powers, refine, integrator, checks=c)
            for i, p in enumerate([params, *variant_params])]
    solved = run_all(jobs, workers, progress)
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
                            elapsed_s=time.perf_counter() - t0, warnings=warnings, findings=base_solved.findings)
