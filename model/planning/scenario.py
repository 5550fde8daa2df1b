"""The planning question: start and goal, initial airspeed, power model, the climb grid, tolerances.

:func:`validate_scenario` is the one check of a scenario, done at the planner's public entry points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING

from model.flight.params import Limits, Params, finite_float
from model.flight.power import POWER_KINDS, PowerModel, make_power_model

if TYPE_CHECKING:  # numpy is imported where used, so building the CLI's parser stays free of it
    import numpy as np

__all__ = ["Grid", "Scenario", "validate_scenario", "SEED_2018_PITCH_RANGE_RAD", "SEED_2018_GRID", "MAX_COORDINATE_M",
           "MAX_AIRSPEED_M_S", "MAX_GRID_CANDIDATES"]

#: Largest |x| or |altitude| of a start or goal [m]: 10,000 km; the planner's flat 2D world ends
#: long before, and such numbers are slips (and unreadable in messages).
MAX_COORDINATE_M = 1e7
#: Most climb candidates of a grid, n_pitch x n_thrust: a 100 x 100 grid plans in about 5 s and
#: 0.4 GB here (the integrator keeps each run's steps for its dense output); 400 x 400 took 70 s and
#: 3.4 GB. The refinement resolves the optimum far finer than any grid.
MAX_GRID_CANDIDATES = 10_000
#: Fastest initial airspeed [m/s]: the bound of the airframe's top speed (a stooping peregrine
#: reaches about 90 m/s).
MAX_AIRSPEED_M_S = 150.0

#: The climb pitches of the seed's grid (and of this project's default before the stall-wide grid) [rad].
SEED_2018_PITCH_RANGE_RAD = (-0.4, 0.4)


@dataclass(frozen=True)
class Grid:
    """The (pitch, throttle) grid of climb candidates.

    Attributes
    ----------
    n_pitch : int
        Number of pitches, 1 to 400; n_pitch x n_thrust at most :data:`MAX_GRID_CANDIDATES`.
    pitch_range_rad : (float, float)
        Lowest and highest climb pitch [rad]; also the range of the maximum climb slope. The default
        spans minus to plus the default stall angle, all a climb from level flight can fly (it starts
        at alpha = pitch, so a higher pitch starts stalled), in steps of 0.04 rad; the seed's grid was
        -0.4 to 0.4 rad (:data:`SEED_2018_PITCH_RANGE_RAD`), whose nodes are all on this one.
    n_thrust : int
        Number of throttles, 1 to 400.
    thrust_range : (float, float)
        Lowest and highest throttle in [0, 1] [-]; the highest sets the maximum climb slope.
    """

    n_pitch: int = 31
    pitch_range_rad: tuple[float, float] = (-Limits.stall_alpha_rad, Limits.stall_alpha_rad)
    n_thrust: int = 17
    thrust_range: tuple[float, float] = (0.2, 1.0)

    def pitches(self) -> np.ndarray:
        import numpy as np

        return np.linspace(*self.pitch_range_rad, self.n_pitch)

    def thrusts(self) -> np.ndarray:
        import numpy as np

        return np.linspace(*self.thrust_range, self.n_thrust)


#: The seed's 21 x 17 grid over pitches -0.4 to 0.4 rad (the project's default before the stall-wide grid).
SEED_2018_GRID = Grid(n_pitch=21, pitch_range_rad=SEED_2018_PITCH_RANGE_RAD)


@dataclass(frozen=True)
class Scenario:
    """One planning question.

    Attributes
    ----------
    start_m, goal_m : (float, float)
        Start A and goal B as (x, altitude) [m].
    airspeed_m_s : float
        Initial airspeed, horizontal and along the direction of travel [m/s].
    power : str
        Power model: 'linear', 'quadratic' or 'cubic' (see :mod:`model.flight.power`).
    cubic_a2_W : float
        The cubic power model's free t^2 coefficient [W].
    grid : Grid
        Climb candidates.
    tol_m : float
        Arrival tolerance above the goal [m].
    max_time_s : float
        Time limit of each flight phase [s].
    glide_pitch_range_rad : (float, float)
        Pitches searched for the best and the steepest glide [rad].
    min_altitude_m : float
        Lowest altitude any path may fly [m] (0: the datum, the ground of a flat site); a candidate
        that goes below it is infeasible (status 'below minimum altitude'). Start and goal must lie
        at or above it.
    min_arrival_airspeed_m_s : float or None
        Least airspeed at the goal [m/s]; slower arrivals are infeasible (status 'below minimum
        arrival speed'). None: no limit.
    """

    start_m: tuple[float, float] = (0.0, 20.0)
    goal_m: tuple[float, float] = (300.0, 50.0)
    airspeed_m_s: float = 12.0
    power: str = "linear"
    cubic_a2_W: float = 0.0
    grid: Grid = field(default_factory=Grid)
    tol_m: float = 0.1
    max_time_s: float = 300.0
    glide_pitch_range_rad: tuple[float, float] = (-0.4, 0.4)
    min_altitude_m: float = 0.0
    min_arrival_airspeed_m_s: float | None = None

    def power_model(self) -> PowerModel:
        return _power_model(self.power, self.cubic_a2_W)


@lru_cache(maxsize=64)
def _power_model(kind: str, cubic_a2_W: float) -> PowerModel:
    return make_power_model(kind, cubic_a2_W=cubic_a2_W)


def validate_scenario(s: Scenario, params: Params | None = None) -> Scenario:
    """Check a scenario once at the entry point; ValueError names the argument."""
    import numpy as np

    if not isinstance(s, Scenario):
        raise ValueError(f"scenario: expected a Scenario, got {type(s).__name__}")
    for name in ("start_m", "goal_m"):
        pt = getattr(s, name)
        if len(pt) != 2:
            raise ValueError(f"{name}: expected (x, altitude), got {pt!r}")
        for v in pt:
            if abs(finite_float(name, v)) > MAX_COORDINATE_M:
                raise ValueError(f"{name}: coordinates within +-{MAX_COORDINATE_M:g} m, got {v:.6g}")
    if finite_float("airspeed_m_s", s.airspeed_m_s) <= 0:
        raise ValueError(f"airspeed_m_s: must be > 0, got {s.airspeed_m_s!r}")
    if s.airspeed_m_s > MAX_AIRSPEED_M_S:
        raise ValueError(f"airspeed_m_s: at most {MAX_AIRSPEED_M_S:g} m/s, got {s.airspeed_m_s:.6g}")
    if s.power not in POWER_KINDS:
        raise ValueError(f"power: expected one of {', '.join(POWER_KINDS)}, got {s.power!r}")
    finite_float("cubic_a2_W", s.cubic_a2_W)
    if finite_float("tol_m", s.tol_m) <= 0:
        raise ValueError(f"tol_m: must be > 0, got {s.tol_m!r}")
    if finite_float("max_time_s", s.max_time_s) <= 0:
        raise ValueError(f"max_time_s: must be > 0, got {s.max_time_s!r}")
    if s.max_time_s < 1e-9:  # a first step that short underflows the Rosenbrock matrix
        raise ValueError(f"max_time_s: at least 1e-09 s, got {s.max_time_s!r}")
    g = s.grid
    for name in ("n_pitch", "n_thrust"):
        n = getattr(g, name)
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"grid.{name}: must be an integer >= 1, got {n!r}")
        if n > 400:
            raise ValueError(f"grid.{name}: at most 400, got {n!r}")
    if g.n_pitch * g.n_thrust > MAX_GRID_CANDIDATES:
        raise ValueError(f"grid: at most {MAX_GRID_CANDIDATES:,} candidates (n_pitch x n_thrust), got "
                         f"{g.n_pitch} x {g.n_thrust} = {g.n_pitch * g.n_thrust:,}")
    plo, phi = (finite_float("grid.pitch_range_rad", v) for v in g.pitch_range_rad)
    tlo, thi = (finite_float("grid.thrust_range", v) for v in g.thrust_range)
    if plo > phi:
        raise ValueError(f"grid.pitch_range_rad: low {plo} is above high {phi}")
    if not (-math.pi / 2 < plo and phi < math.pi / 2):
        raise ValueError(f"grid.pitch_range_rad: must lie within (-pi/2, pi/2), got ({plo}, {phi})")
    if tlo > thi:
        raise ValueError(f"grid.thrust_range: low {tlo} is above high {thi}")
    if not (0.0 <= tlo and thi <= 1.0):
        raise ValueError(f"grid.thrust_range: throttle must lie within [0, 1], got ({tlo}, {thi})")
    for name, n, lo, hi in (("pitch_range_rad", g.n_pitch, plo, phi), ("thrust_range", g.n_thrust, tlo, thi)):
        if n > 1 and lo == hi:
            raise ValueError(f"grid.{name}: a range with several points must have low < high, got ({lo}, {hi})")
    glo, ghi = (finite_float("glide_pitch_range_rad", v) for v in s.glide_pitch_range_rad)
    if not (-math.pi / 2 < glo < ghi < math.pi / 2):
        raise ValueError(f"glide_pitch_range_rad: need -pi/2 < low < high < pi/2, got ({glo}, {ghi})")
    floor = finite_float("min_altitude_m", s.min_altitude_m)
    for name in ("start_m", "goal_m"):
        h = float(getattr(s, name)[1])
        if h < floor:
            raise ValueError(f"{name}: altitude {h:g} m is below min_altitude_m {floor:g} m")
    if s.min_arrival_airspeed_m_s is not None and finite_float("min_arrival_airspeed_m_s", s.min_arrival_airspeed_m_s) < 0:
        raise ValueError(f"min_arrival_airspeed_m_s: must be >= 0 or None, got {s.min_arrival_airspeed_m_s!r}")
    return s
