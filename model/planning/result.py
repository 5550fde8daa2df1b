"""What a plan says: the candidates, the best and refined optimum, the glide line, warnings."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from model.flight.checks import Finding
from model.flight.integrate import Trajectory
from model.flight.params import Params
from model.flight.steady import SlopeOptimum
from model.planning.scenario import Scenario

__all__ = ["CANDIDATE_STATUSES", "Candidate", "Refinement", "PlanResult", "json_float"]

#: Every status a candidate can have.
CANDIDATE_STATUSES = (
    "ok",  # arrives within [0, tol] above the goal
    "never high enough",  # even climbing all the way to the goal's x ends below the goal
    "stalled",  # the climb stalls before any switch time works
    "reversed",  # the climb's u_b falls through 0 before any switch time works
    "timeout",  # the climb neither reaches the goal's x nor an event within the time limit
    "glide fails",  # gliding from the climb stalls, flies backwards or never arrives
    "no switch time",  # the arrival altitude jumps over the tolerance band
    "below minimum altitude",  # arrives, but the path dips below Scenario.min_altitude_m
    "below minimum arrival speed",  # arrives, but slower than Scenario.min_arrival_airspeed_m_s
    "failed",  # the integrator failed
)



@dataclass
class Candidate:
    """One climb (pitch, throttle) and what came of it.

    Attributes
    ----------
    pitch_rad, thrust : the climb's pitch [rad] and throttle [-]
    status : one of :data:`CANDIDATE_STATUSES`
    t_switch_s : climb duration, the switch time [s] (NaN unless ok)
    energy_J : P(throttle) * t_switch [J] (NaN unless ok)
    flight_time_s : climb plus glide [s]
    arrival_gap_m : arrival altitude minus the goal's [m]
    max_airspeed_m_s : highest airspeed of the sampled flight [m/s]
    over_top_speed : whether that passes the airframe's top speed
    trajectory : the sampled flight (ok candidates), else None
    """

    pitch_rad: float
    thrust: float
    status: str
    t_switch_s: float = math.nan
    energy_J: float = math.nan
    flight_time_s: float = math.nan
    arrival_gap_m: float = math.nan
    max_airspeed_m_s: float = math.nan
    over_top_speed: bool = False
    trajectory: Trajectory | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def summary(self) -> dict[str, float | str | bool]:
        return {
            "pitch_rad": self.pitch_rad,
            "thrust": self.thrust,
            "status": self.status,
            "t_switch_s": json_float(self.t_switch_s),
            "energy_J": json_float(self.energy_J),
            "flight_time_s": json_float(self.flight_time_s),
            "arrival_gap_m": json_float(self.arrival_gap_m),
            "max_airspeed_m_s": json_float(self.max_airspeed_m_s),
            "over_top_speed": self.over_top_speed,
        }


def json_float(v: float) -> float | None:
    return None if v is None or not np.isfinite(v) else float(v)


@dataclass
class Refinement:
    """The continuous optimum over (pitch, throttle) near the best grid node.

    Attributes
    ----------
    candidate : Candidate
        The refined optimum (with its trajectory).
    saving_J : float
        Energy saved against the best grid node [J] (>= 0).
    saving_pct : float
        The same in percent of the node's energy.
    evaluations : int
        Candidates evaluated by the refinement.
    """

    candidate: Candidate
    saving_J: float
    saving_pct: float
    evaluations: int


@dataclass
class PlanResult:
    """Everything a plan says.

    Attributes
    ----------
    scenario, params : the question and the model it was asked of
    kind : 'climb-glide', 'glide-only' or 'unreachable'
    best : the least-energy ok candidate (None if there is none)
    candidates : every grid candidate, pitch-major (``candidates[i * n_thrust + j]``)
    glide : the best glide (pitch, slope) used after the switch
    steepest_glide, max_climb : the steady slopes that bound reachability
    goal_slope : slope of AB in the direction of travel [-]
    mirrored : the goal was behind A, so the plan was mirrored
    refined : the continuous optimum (None when not asked or not applicable)
    warnings : plain-word warnings (unreachable goal, over top speed, everything stalls, ...)
    findings : physical checks of the parameter set and of this plan (:class:`model.flight.checks.Finding`)
    integrator : name of the integrator used
    elapsed_s : wall time of the plan [s]
    """

    scenario: Scenario
    params: Params
    kind: str
    best: Candidate | None
    candidates: list[Candidate]
    glide: SlopeOptimum
    steepest_glide: SlopeOptimum
    max_climb: SlopeOptimum
    goal_slope: float
    mirrored: bool
    refined: Refinement | None = None
    warnings: list[str] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    integrator: str = "fast"
    elapsed_s: float = 0.0

    @property
    def reachable(self) -> bool:
        return self.kind != "unreachable"

    @property
    def flown(self) -> Candidate | None:
        """The candidate the plan would fly: the refined optimum when there is one, else the best node."""
        if self.refined is not None and self.refined.candidate.trajectory is not None:
            return self.refined.candidate
        return self.best

    def energy_grid(self) -> np.ndarray:
        """Energy [J] over (pitch, thrust), shape (n_pitch, n_thrust); NaN where not ok."""
        g = self.scenario.grid
        e = np.array([c.energy_J if c.ok else np.nan for c in self.candidates], dtype=float)
        return e.reshape(g.n_pitch, g.n_thrust) if e.size == g.n_pitch * g.n_thrust else np.full((g.n_pitch, g.n_thrust), np.nan)

    def switch_time_grid(self) -> np.ndarray:
        """Switch time [s] over (pitch, thrust); NaN where not ok."""
        g = self.scenario.grid
        t = np.array([c.t_switch_s if c.ok else np.nan for c in self.candidates], dtype=float)
        return t.reshape(g.n_pitch, g.n_thrust) if t.size == g.n_pitch * g.n_thrust else np.full((g.n_pitch, g.n_thrust), np.nan)

    def status_grid(self) -> np.ndarray:
        g = self.scenario.grid
        s = np.array([c.status for c in self.candidates], dtype=object)
        return s.reshape(g.n_pitch, g.n_thrust) if s.size == g.n_pitch * g.n_thrust else np.full((g.n_pitch, g.n_thrust), "", dtype=object)

    def nearest_candidate(self, pitch_rad: float, thrust: float) -> Candidate | None:
        """The grid candidate nearest to (pitch, thrust), distances scaled by the grid ranges."""
        if not self.candidates:
            return None
        g = self.scenario.grid
        ps = max(g.pitch_range_rad[1] - g.pitch_range_rad[0], 1e-12)
        ts = max(g.thrust_range[1] - g.thrust_range[0], 1e-12)
        d = [((c.pitch_rad - pitch_rad) / ps) ** 2 + ((c.thrust - thrust) / ts) ** 2 for c in self.candidates]
        return self.candidates[int(np.argmin(d))]

    def to_dict(self, trajectories: bool = False) -> dict:
        """The JSON form of ``robird plan --json``."""
        def cand(c: Candidate | None) -> dict | None:
            if c is None:
                return None
            d = c.summary()
            if trajectories and c.trajectory is not None:
                d["trajectory"] = c.trajectory.to_dict()
            return d

        return {
            "kind": self.kind,
            "best": cand(self.best),
            "refined": None if self.refined is None else {
                **cand(self.refined.candidate), "saving_J": self.refined.saving_J, "saving_pct": self.refined.saving_pct,
                "evaluations": self.refined.evaluations},
            "glide": {"pitch_rad": json_float(self.glide.pitch_rad), "slope": json_float(self.glide.slope),
                      "airspeed_m_s": json_float(self.glide.airspeed_m_s)},
            "steepest_glide": {"pitch_rad": json_float(self.steepest_glide.pitch_rad), "slope": json_float(self.steepest_glide.slope)},
            "max_climb": {"pitch_rad": json_float(self.max_climb.pitch_rad), "slope": json_float(self.max_climb.slope)},
            "goal_slope": json_float(self.goal_slope),
            "mirrored": self.mirrored,
            "power": self.scenario.power_model().describe(),
            "integrator": self.integrator,
            "warnings": list(self.warnings),
            "findings": [f.to_dict() for f in self.findings],
            "candidates": [
                {k: v for k, v in c.summary().items() if k in ("pitch_rad", "thrust", "status", "t_switch_s", "energy_J", "over_top_speed")}
                for c in self.candidates
            ],
        }
