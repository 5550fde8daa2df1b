"""The range of every dashboard input: one table the controls are built from and the server checks.

The browser enforces a control's range only while the pointer moves a slider; a typed value, a value
pasted into a number box and a raw websocket message all reach the server unchecked. So every value
that arrives is checked here, on the server, against the same numbers the control was built with:

* inside the control's range (``lo`` .. ``hi``): taken;
* beyond it but inside the hard bounds (``hard_lo`` .. ``hard_hi``): taken, and the control's range
  widens to show it (a typed cubic t^2 of -400 W stays -400 W; it is never clamped silently);
* beyond the hard bounds, not finite, or not an integer where one is needed: refused with a message
  naming the control and its bounds, and the control goes back to the value in use.

The hard bounds are what the dashboard can afford to plan (a 61 x 41 grid, not 400 x 400) and what
is physically meaningful for the Robird (mass, air density, wind); the model validates again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Limit", "LIMITS", "coefficient_range", "coefficient_limit", "MAX_GRID", "MAX_REACH_CELLS"]

#: Largest grid a tab may ask for (pitches, throttles): the plan stays well under a second.
MAX_GRID = (61, 41)
#: Largest reach map a tab may ask for (cells along x, cells in altitude): one plan per cell, about
#: 10-20 ms each here on the default grid, so 1,200 cells take 15-30 s in the background.
MAX_REACH_CELLS = (40, 30)


@dataclass(frozen=True)
class Limit:
    """The range of one numeric input.

    Attributes
    ----------
    label : str
        The control's label, as messages name it.
    lo, hi : float
        The control's (slider's) range.
    step : float
        The control's step.
    hard_lo, hard_hi : float
        What the server accepts at all; ``lo``/``hi`` when None.
    integer : bool
        Only whole numbers.
    """

    label: str
    lo: float
    hi: float
    step: float
    hard_lo: float | None = None
    hard_hi: float | None = None
    integer: bool = False

    @property
    def bounds(self) -> tuple[float, float]:
        return (self.lo if self.hard_lo is None else self.hard_lo, self.hi if self.hard_hi is None else self.hard_hi)

    def check(self, value: object) -> float | int:
        """``value`` as a float (int when ``integer``); ValueError naming the control when refused."""
        lo, hi = self.bounds
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"{self.label}: {str(value)[:40]!r} is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{self.label}: {v} is not a finite number")
        if self.integer and v != int(v):
            raise ValueError(f"{self.label}: {_fmt(v)} is not a whole number")
        if not lo <= v <= hi:
            within = f"{_fmt(lo)} .. {_fmt(hi)}"
            raise ValueError(f"{self.label}: {_fmt(v)} is outside {within}" +
                             ("" if (lo, hi) == (self.lo, self.hi) else f" (the control shows {_fmt(self.lo)} .. {_fmt(self.hi)})"))
        return int(v) if self.integer else v

    def widened(self, value: float) -> "Limit":
        """This limit with the control's range stretched to include ``value`` (inside the hard bounds)."""
        lo, hi = self.bounds
        return Limit(self.label, min(self.lo, value), max(self.hi, value), self.step, lo, hi, self.integer)


def _fmt(v: float) -> str:
    return f"{v:.6g}"


#: Every numeric control but the coefficient sliders (whose ranges follow the chosen set).
LIMITS: dict[str, Limit] = {
    "start_x": Limit("A x [m]", -5000.0, 5000.0, 0.1),
    "start_h": Limit("A altitude [m]", 0.0, 3000.0, 0.1),
    "goal_x": Limit("B x [m]", -5000.0, 5000.0, 0.1),
    "goal_h": Limit("B altitude [m]", 0.0, 3000.0, 0.1),
    "cubic_a2_W": Limit("Cubic throttle^2 coeff. [W]", -200.0, 200.0, 1.0, hard_lo=-2000.0, hard_hi=2000.0),
    "airspeed_m_s": Limit("Initial speed [m/s]", 3.0, 25.0, 0.1, hard_lo=1.0, hard_hi=40.0),
    "tol_m": Limit("Arrival tolerance [m]", 0.02, 2.0, 0.01, hard_lo=0.005, hard_hi=10.0),
    "n_pitch": Limit("Grid pitches", 3, MAX_GRID[0], 1, integer=True),
    "n_thrust": Limit("Grid throttles", 2, MAX_GRID[1], 1, integer=True),
    "pick_pitch": Limit("Pitch [rad]", -1.5, 1.5, 0.001),
    "pick_thrust": Limit("Throttle [-]", 0.0, 1.0, 0.001),
    "mass_kg": Limit("Mass [kg]", 0.3, 1.5, 0.01, hard_lo=0.1, hard_hi=5.0),
    "area_m2": Limit("Wing area [m^2]", 0.08, 0.5, 0.005, hard_lo=0.02, hard_hi=2.0),
    "rho_kg_m3": Limit("Air density [kg/m^3]", 0.9, 1.35, 0.005, hard_lo=0.5, hard_hi=1.5),
    "wind_x": Limit("Wind x [m/s] (+ tail)", -10.0, 10.0, 0.1, hard_lo=-20.0, hard_hi=20.0),
    "wind_h": Limit("Wind up [m/s]", -3.0, 3.0, 0.05, hard_lo=-6.0, hard_hi=6.0),
    "fly_t": Limit("Robird along best path [%]", 0.0, 100.0, 0.5),
    "robird_scale": Limit("Robird size [x real]", 1.0, 80.0, 1.0),
    "study_pct": Limit("Change [+- %]", 5.0, 60.0, 5.0),
    # constraints every plan respects (issue 13)
    "min_altitude_m": Limit("Min. altitude [m]", 0.0, 3000.0, 0.5),
    "min_arrival_m_s": Limit("Min. arrival airspeed [m/s] (0: none)", 0.0, 25.0, 0.1, hard_hi=40.0),
    # the leg on the map (issue 11): home, B by heading or position, wind by direction
    "home_lat_deg": Limit("Home latitude [deg]", -89.9, 89.9, 1e-6),
    "home_lon_deg": Limit("Home longitude [deg]", -180.0, 180.0, 1e-6),
    "home_alt_amsl_m": Limit("Home ground [m AMSL]", -450.0, 9000.0, 0.1),
    "heading_deg": Limit("Heading A->B [deg, true]", 0.0, 360.0, 0.1),
    "goal_lat_deg": Limit("B latitude [deg]", -89.9, 89.9, 1e-6),
    "goal_lon_deg": Limit("B longitude [deg]", -180.0, 180.0, 1e-6),
    "goal_alt_m": Limit("B altitude in that reference [m]", -450.0, 12000.0, 0.1),
    "wind_speed_m_s": Limit("Wind speed [m/s]", 0.0, 15.0, 0.1, hard_hi=30.0),
    "wind_from_deg": Limit("Wind from [deg, true]", 0.0, 360.0, 1.0),
    # the reach map (issue 12)
    "reach_nx": Limit("Reach cells along x", 4, MAX_REACH_CELLS[0], 1, integer=True),
    "reach_nh": Limit("Reach cells in altitude", 3, MAX_REACH_CELLS[1], 1, integer=True),
}

_COEF_UNITS = {"Cd1": "-", "Cd2": "1/rad", "CL1": "-", "CL2": "1/rad", "CdL": "-", "F_N": "N"}
#: Half-width of a coefficient slider's range, at least: +-60 % of the preset, or these absolute spans.
_MIN_SPAN = {"Cd1": 0.05, "Cd2": 0.2, "CL1": 0.2, "CL2": 0.3, "CdL": 10.0, "F_N": 2.0}
_NONNEGATIVE = {"CdL", "F_N"}
#: A typed coefficient may lie this many slider spans beyond the slider (a plan of an absurd set
#: still ends in bounded time: the planner is asked to stop, see dashboard.session).
_HARD_SPANS = 4.0


def coefficient_range(name: str, value: float, rel: float = 0.6) -> tuple[float, float, float]:
    """Slider (min, max, step) around a preset value: +-60 % of it, at least the absolute span of
    :data:`_MIN_SPAN` (coefficients near 0), never below 0 for CdL and F_N."""
    span = max(abs(value) * rel, _MIN_SPAN.get(name, 0.1))
    lo, hi = value - span, value + span
    if name in _NONNEGATIVE:
        lo = max(lo, 0.0)
    step = 10 ** math.floor(math.log10(span / 200.0))
    lo, hi = math.floor(lo / step) * step, math.ceil(hi / step) * step
    return float(round(lo, 10)), float(round(hi, 10)), float(step)


def coefficient_label(mode: str, name: str) -> str:
    return f"{name} ({mode}) [{_COEF_UNITS[name]}]"


def coefficient_limit(mode: str, name: str, preset_value: float) -> Limit:
    """The limit of one coefficient slider around its set's value."""
    lo, hi, step = coefficient_range(name, preset_value)
    w = _HARD_SPANS * (hi - lo)
    hard_lo = max(lo - w, 0.0) if name in _NONNEGATIVE else lo - w
    return Limit(coefficient_label(mode, name), lo, hi, step, hard_lo=hard_lo, hard_hi=hi + w)
