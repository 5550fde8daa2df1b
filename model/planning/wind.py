"""Wind by speed and direction, as forecasts give it, split along and across a track.

Meteorological convention: the wind blows *from* ``from_deg`` (clockwise from true north), so a
wind "from 270" blows towards the east. Against a track of bearing ``b`` (the direction flown):

    along = -speed cos(from - b)     (+ a tailwind)
    cross = -speed sin(from - b)     (+ blows towards the right of the track)

The along-track component enters the 2D model as its horizontal wind (``Params.wind.x_m_s``). The
crosswind cannot: to hold the track the Robird crabs, heading into the wind with its wings level by
``asin(cross / V)``, and of its horizontal airspeed ``V`` only ``sqrt(V^2 - cross^2)`` goes along the
track. :func:`crosswind_report` says what that costs a planned flight; a crosswind at or above an
airspeed of the flight makes the leg impossible (the Robird drifts off the track, whatever it heads).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from model.flight.params import Params, Wind, finite_float
from model.planning.result import PlanResult, json_float

__all__ = ["WindByDirection", "Crab", "crab", "check_crosswind", "CrosswindReport", "crosswind_report"]


@dataclass(frozen=True)
class WindByDirection:
    """A horizontal wind as a forecast gives it, plus the vertical wind of the 2D model.

    Attributes
    ----------
    speed_m_s : float
        Horizontal wind speed [m/s], >= 0.
    from_deg : float
        Where it blows from [deg, clockwise from true north] (meteorological convention).
    vertical_m_s : float
        Vertical wind, positive upwards [m/s] (an updraft), passed to the 2D model unchanged.
    """

    speed_m_s: float = 0.0
    from_deg: float = 0.0
    vertical_m_s: float = 0.0

    def validated(self) -> "WindByDirection":
        """This wind, checked; a ValueError names the field."""
        if finite_float("wind speed", self.speed_m_s) < 0:
            raise ValueError(f"wind speed: must be >= 0, got {self.speed_m_s!r}")
        finite_float("wind direction", self.from_deg)
        finite_float("vertical wind", self.vertical_m_s)
        return self

    def components(self, track_deg: float) -> tuple[float, float]:
        """(along, cross) [m/s] against a track of bearing ``track_deg``: + tailwind, + towards the right."""
        rel = math.radians(self.from_deg - track_deg)
        return -self.speed_m_s * math.cos(rel), -self.speed_m_s * math.sin(rel)

    def plane_wind(self, track_deg: float) -> Wind:
        """The 2D model's wind along a track of bearing ``track_deg``: the along-track and vertical parts."""
        along, _ = self.components(track_deg)
        return Wind(x_m_s=along, h_m_s=self.vertical_m_s)

    def applied_to(self, params: Params, track_deg: float) -> Params:
        """``params`` with its wind replaced by this wind's along-track and vertical parts."""
        return replace(params, wind=self.plane_wind(track_deg))

    def describe(self) -> str:
        return f"{self.speed_m_s:g} m/s from {self.from_deg % 360.0:g} deg"


@dataclass(frozen=True)
class Crab:
    """Holding the track in a crosswind at one horizontal airspeed (wings level).

    Attributes
    ----------
    airspeed_m_s : float
        Horizontal airspeed [m/s].
    cross_m_s : float
        Crosswind, + towards the right of the track [m/s].
    possible : bool
        Whether ``|cross| < airspeed``: the track can be held at all.
    crab_deg : float
        Heading minus track [deg]: into the wind, so negative (left) for a wind towards the right;
        NaN when impossible.
    along_air_m_s : float
        ``sqrt(V^2 - cross^2)``, the airspeed left along the track [m/s]; NaN when impossible.
    cost_m_s : float
        ``V - along_air``, the ground speed along the track the crab costs [m/s]; NaN when impossible.
    """

    airspeed_m_s: float
    cross_m_s: float
    possible: bool
    crab_deg: float
    along_air_m_s: float
    cost_m_s: float

    def to_dict(self) -> dict:
        return {"airspeed_m_s": self.airspeed_m_s, "cross_m_s": self.cross_m_s, "possible": self.possible,
                "crab_deg": json_float(self.crab_deg), "along_air_m_s": json_float(self.along_air_m_s),
                "cost_m_s": json_float(self.cost_m_s)}


def crab(airspeed_m_s: float, cross_m_s: float) -> Crab:
    """The crab that holds the track at horizontal airspeed ``airspeed_m_s`` in crosswind ``cross_m_s``."""
    v, c = float(airspeed_m_s), float(cross_m_s)
    if not abs(c) < v:
        nan = math.nan
        return Crab(v, c, False, nan, nan, nan)
    along = math.sqrt(v * v - c * c)
    return Crab(v, c, True, -math.degrees(math.asin(c / v)), along, v - along)


def check_crosswind(wind: WindByDirection, track_deg: float, airspeeds_m_s: Mapping[str, float],
                    name: str = "wind") -> None:
    """Refuse a crosswind the Robird cannot hold the track in at any of the named airspeeds.

    Raises
    ------
    ValueError
        Naming ``name``, the crosswind and the slowest airspeed it beats.
    """
    _, cross = wind.components(track_deg)
    what, v = min(airspeeds_m_s.items(), key=lambda kv: kv[1])
    if not abs(cross) < v:
        raise ValueError(f"{name}: the crosswind of {abs(cross):.1f} m/s ({wind.describe()} across a "
                         f"{track_deg % 360.0:.1f} deg track) is at or above the {v:.1f} m/s {what}: the Robird "
                         "cannot hold the track")


@dataclass(frozen=True)
class CrosswindReport:
    """What a crosswind does to a planned flight.

    Attributes
    ----------
    wind : WindByDirection
    track_deg : float
        Bearing of the track [deg].
    along_m_s, cross_m_s : float
        Wind along (+ tail) and across (+ towards the right) the track [m/s].
    slowest : Crab
        The crab at the slowest horizontal airspeed of the flight (the worst case).
    glide : Crab
        The crab at the best glide's steady airspeed.
    shortfall_m : float
        Along-track distance the crab costs over the flight, ``integral of (V - sqrt(V^2 - cross^2)) dt``
        [m] (NaN when impossible): the 2D plan flies that much farther than the Robird would.
    possible : bool
        Whether the track can be held all along the flight.
    warnings : tuple of str
    """

    wind: WindByDirection
    track_deg: float
    along_m_s: float
    cross_m_s: float
    slowest: Crab
    glide: Crab
    shortfall_m: float
    possible: bool
    warnings: tuple[str, ...] = ()

    def describe(self) -> list[str]:
        lines = [f"wind {self.wind.describe()} on a {self.track_deg % 360.0:.1f} deg track: "
                 f"{self.along_m_s:+.2f} m/s along (+ tail), {self.cross_m_s:+.2f} m/s across (+ to the right)"]
        for label, c in (("best glide", self.glide), ("slowest point", self.slowest)):
            if c.possible:
                lines.append(f"  crab at the {label} ({c.airspeed_m_s:.1f} m/s): {c.crab_deg:+.1f} deg, "
                             f"{c.along_air_m_s:.2f} m/s along the track through the air (costs {c.cost_m_s:.2f} m/s)")
        if self.possible:
            lines.append(f"  the crab costs {self.shortfall_m:.1f} m along the track over the planned flight")
        return lines

    def to_dict(self) -> dict:
        return {"speed_m_s": self.wind.speed_m_s, "from_deg": self.wind.from_deg, "track_deg": self.track_deg,
                "along_m_s": self.along_m_s, "cross_m_s": self.cross_m_s, "slowest": self.slowest.to_dict(),
                "glide": self.glide.to_dict(), "shortfall_m": json_float(self.shortfall_m),
                "possible": self.possible, "warnings": list(self.warnings)}


def crosswind_report(result: PlanResult, wind: WindByDirection, track_deg: float) -> CrosswindReport:
    """The crab along the flight ``result`` would fly (:attr:`PlanResult.flown`) in ``wind``.

    The plan must have been made with ``wind``'s along-track part (:meth:`WindByDirection.applied_to`):
    the horizontal airspeed is the trajectory's ground speed minus that tailwind.
    """
    wind = wind.validated()
    along, cross = wind.components(finite_float("track_deg", track_deg))
    glide = crab(result.glide.airspeed_m_s, cross) if result.glide.exists else crab(math.nan, cross)
    cand = result.flown
    tr = None if cand is None else cand.trajectory
    if tr is None or tr.t_s.size < 2:
        v_air = np.array([glide.airspeed_m_s])
        t = np.zeros(1)
    else:
        # the plan's horizontal wind is ``along`` in the user's frame, whichever way the flight goes
        v_air = np.abs(tr.vx_m_s - along)
        t = tr.t_s
    i = int(np.argmin(v_air))
    slowest = crab(float(v_air[i]), cross)
    possible = bool(np.all(np.abs(cross) < v_air))
    if possible and t.size > 1:
        lost = v_air - np.sqrt(v_air**2 - cross**2)
        shortfall = float(np.sum(0.5 * (lost[1:] + lost[:-1]) * np.diff(t)))
    else:
        shortfall = 0.0 if possible else math.nan
    warnings: list[str] = []
    if not possible:
        warnings.append(f"The crosswind of {abs(cross):.1f} m/s is at or above the planned flight's slowest horizontal "
                        f"airspeed of {slowest.airspeed_m_s:.1f} m/s (at {t[i]:.1f} s): the Robird cannot hold the "
                        "track there and drifts off it.")
    elif abs(slowest.crab_deg) > 30.0:
        warnings.append(f"The crab reaches {abs(slowest.crab_deg):.0f} deg at the slowest point: the 2D plan's "
                        f"along-track progress is {shortfall:.0f} m too optimistic over the flight.")
    return CrosswindReport(wind=wind, track_deg=float(track_deg), along_m_s=along, cross_m_s=cross, slowest=slowest,
                           glide=glide, shortfall_m=shortfall, possible=possible, warnings=tuple(warnings))
