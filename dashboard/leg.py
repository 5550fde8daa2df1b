"""The leg on the map (issue 11): one tab's geographic inputs, and how they and the plane stay in step.

The scene and the planner stay in the vertical plane: x along the track, altitude above home's
ground. With the leg on the map that plane is put on the Earth by :class:`model.planning.geo.GeoLeg`:

* A is home (its ground point), so A sits at x = 0; B lies ``goal x`` metres from home along the
  heading (x > 0), at the plane's altitudes, which are above home;
* B can be given either way, and the other follows: a heading and a distance (the B x box, or a drag
  of B) move B's latitude and longitude, and typed B latitude and longitude set the heading and the
  distance. When home moves, ``keep`` says what stays: B's heading and distance (B moves with home)
  or B's position on the map (the heading and distance change);
* B's altitude may be typed above home or above mean sea level (``alt_ref``); the plane always holds
  it above home, and the panel shows both.

The wind may be given as a forecast gives it, a speed and the direction it blows *from*
(:class:`model.planning.wind.WindByDirection`): its part along the heading replaces the 2D model's
horizontal wind, the vertical wind stays the Model tab's, and the crosswind is reported with the crab
that holds the track (:func:`model.planning.wind.crosswind_report`).

Everything here is pure (inputs in, inputs or a ``GeoLeg`` out); the geodesy is the model's. A
ValueError names the control at fault.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from model.flight.params import Params

__all__ = ["LegInputs", "KEEP_OPTIONS", "ALT_REF_OPTIONS", "option_label", "leg_of", "plane_params", "wind_of", "on_map",
           "set_home", "move_goal", "place_goal", "with_goal_position", "goal_altitude_above_home",
           "goal_altitude_shown"]

#: What stays when home moves (dropdown labels -> LegInputs.keep).
KEEP_OPTIONS = {"B's heading and distance": "heading", "B's position on the map": "position"}
#: How B's altitude is typed (dropdown labels -> LegInputs.alt_ref, the model's ALT_REFS).
ALT_REF_OPTIONS = {"above home": "home", "above mean sea level": "amsl"}


def option_label(options: dict[str, str], value: str) -> str:
    """The dropdown label of a stored choice (``options``: :data:`KEEP_OPTIONS`, :data:`ALT_REF_OPTIONS`)."""
    return next(k for k, v in options.items() if v == value)


@dataclass(frozen=True)
class LegInputs:
    """One tab's geographic inputs (frozen, as :class:`dashboard.session.Inputs`).

    Attributes
    ----------
    on_map : bool
        The leg is placed on the map (A at home, x = 0; the map, the export).
    home_lat_deg, home_lon_deg : float
        Home, A's ground point [deg, WGS84]. The default is the README's example leg, near
        Enschede, where the seed report was written.
    home_alt_amsl_m : float
        Home's ground elevation above mean sea level [m].
    heading_deg : float
        Bearing of the plane's +x axis, the track A -> B [deg, true, clockwise from north].
    goal_lat_deg, goal_lon_deg : float or None
        B's position [deg], kept in step with the heading and B's x while on the map (None before).
    keep : str
        'heading' or 'position': what stays when home moves.
    alt_ref : str
        'home' or 'amsl': how the B altitude box reads.
    wind_by_direction : bool
        The horizontal wind is ``wind_speed_m_s`` from ``wind_from_deg`` (else the Model tab's wind x).
    wind_speed_m_s : float
        Horizontal wind speed [m/s].
    wind_from_deg : float
        Where it blows from [deg, true, meteorological].
    """

    on_map: bool = False
    home_lat_deg: float = 52.2733
    home_lon_deg: float = 6.8750
    home_alt_amsl_m: float = 34.0
    heading_deg: float = 75.0
    goal_lat_deg: float | None = None
    goal_lon_deg: float | None = None
    keep: str = "heading"
    alt_ref: str = "home"
    wind_by_direction: bool = False
    wind_speed_m_s: float = 0.0
    wind_from_deg: float = 270.0


def _heading_leg(leg: LegInputs, start_m, goal_m):
    from model.planning.geo import GeoLeg

    return GeoLeg.from_heading(leg.home_lat_deg, leg.home_lon_deg, leg.heading_deg, float(goal_m[0]) - float(start_m[0]),
                               float(start_m[1]), float(goal_m[1]), leg.home_alt_amsl_m)


def leg_of(inputs: Any):
    """The :class:`~model.planning.geo.GeoLeg` of a tab's inputs, None when the leg is not on the map.

    Raises
    ------
    ValueError
        Naming the control: A not at home (x = 0), B not ahead along the heading, a leg the model refuses.
    """
    leg = inputs.leg
    if not leg.on_map:
        return None
    (xa, _), (xb, _) = inputs.start_m, inputs.goal_m
    if xa != 0.0:
        raise ValueError(f"A x [m]: with the leg on the map A is at home, x = 0 (got {xa:g}); move home instead")
    if not xb > 0.0:
        raise ValueError(f"B x [m]: with the leg on the map B lies ahead along the heading, x > 0 (got {xb:g}); "
                         "turn the heading round to fly the other way")
    try:
        return _heading_leg(leg, inputs.start_m, inputs.goal_m)
    except ValueError as exc:
        raise ValueError(f"Leg on the map: {exc}") from None


def wind_of(inputs: Any, params: Params | None = None):
    """The :class:`~model.planning.wind.WindByDirection` of the inputs (None unless the wind is by direction);
    its vertical part is the parameters' vertical wind."""
    leg = inputs.leg
    if not leg.wind_by_direction:
        return None
    from model.planning.wind import WindByDirection

    p = inputs.params if params is None else params
    return WindByDirection(speed_m_s=float(leg.wind_speed_m_s), from_deg=float(leg.wind_from_deg),
                           vertical_m_s=float(p.wind.h_m_s)).validated()


def plane_params(inputs: Any, params: Params | None = None) -> Params:
    """The parameters the plane is planned with: ``params`` (default the inputs') with, when the wind is
    by direction, its horizontal wind replaced by the part along the heading."""
    p = inputs.params if params is None else params
    wind = wind_of(inputs, p)
    return p if wind is None else wind.applied_to(p, float(inputs.leg.heading_deg))


def _located(inputs: Any) -> Any:
    """``inputs`` with B's latitude and longitude following the heading and B's x (on the map only)."""
    leg = inputs.leg
    if not leg.on_map:
        return inputs
    g = _heading_leg(leg, inputs.start_m, inputs.goal_m)
    return dataclasses.replace(inputs, leg=dataclasses.replace(leg, goal_lat_deg=float(g.goal_lat_deg),
                                                               goal_lon_deg=float(g.goal_lon_deg)))


def on_map(inputs: Any, value: bool) -> Any:
    """Put the leg on the map (A moves to home, x = 0, and B keeps its distance from A) or take it off.

    Raises ValueError when B does not lie ahead of A."""
    leg = inputs.leg
    if not value:
        return dataclasses.replace(inputs, leg=dataclasses.replace(leg, on_map=False))
    (xa, ha), (xb, hb) = inputs.start_m, inputs.goal_m
    if not xb > xa:
        raise ValueError(f"Place the leg on the map: B must lie ahead of A (B x {xb:g} m > A x {xa:g} m); the heading "
                         "then says where the track points")
    new = dataclasses.replace(inputs, start_m=(0.0, ha), goal_m=(round(xb - xa, 6), hb),
                              leg=dataclasses.replace(leg, on_map=True))
    leg_of(new)  # refuses a leg the model cannot place (too long, a pole)
    return _located(new)


def set_home(inputs: Any, **home: float) -> Any:
    """New home (``home_lat_deg``, ``home_lon_deg``, ``home_alt_amsl_m``): B keeps its heading and distance,
    or (``keep == 'position'``) its place on the map, the heading and the distance following."""
    leg = dataclasses.replace(inputs.leg, **{k: float(v) for k, v in home.items()})
    new = dataclasses.replace(inputs, leg=leg)
    if not leg.on_map:
        return new
    if leg.keep == "position" and leg.goal_lat_deg is not None and leg.goal_lon_deg is not None:
        return place_goal(new, leg.goal_lat_deg, leg.goal_lon_deg)
    leg_of(new)
    return _located(new)


def move_goal(inputs: Any, **changes: Any) -> Any:
    """``inputs`` with plane or heading changes (``goal_m``, ``start_m``, ``heading_deg``); B's position on the
    map follows. Raises ValueError (naming the control) for a leg that cannot be placed."""
    heading = changes.pop("heading_deg", None)
    new = dataclasses.replace(inputs, **changes)
    if heading is not None:
        new = dataclasses.replace(new, leg=dataclasses.replace(new.leg, heading_deg=float(heading) % 360.0))
    if not new.leg.on_map:
        return new
    leg_of(new)
    return _located(new)


def place_goal(inputs: Any, lat_deg: float | None = None, lon_deg: float | None = None) -> Any:
    """B at a latitude and longitude (either may be left as it is): the heading and B's x follow.

    Raises ValueError naming the control when the leg cannot be placed (B at home, too far, a pole)."""
    from model.planning.geo import GeoLeg

    leg = inputs.leg
    lat = leg.goal_lat_deg if lat_deg is None else float(lat_deg)
    lon = leg.goal_lon_deg if lon_deg is None else float(lon_deg)
    if lat is None or lon is None:
        raise ValueError("B latitude [deg]: place the leg on the map first")
    (_, ha), (_, hb) = inputs.start_m, inputs.goal_m
    try:
        g = GeoLeg.from_points(leg.home_lat_deg, leg.home_lon_deg, lat, lon, ha, hb, leg.home_alt_amsl_m)
    except ValueError as exc:
        raise ValueError(f"B latitude, longitude: {exc}") from None
    from dashboard.limits import LIMITS

    d = round(g.distance_m, 6)
    if d > LIMITS["goal_x"].hi:
        raise ValueError(f"B latitude, longitude: B is {d:.0f} m from home; the dashboard plans legs up to "
                         f"{LIMITS['goal_x'].hi:g} m (B x)")
    return dataclasses.replace(inputs, goal_m=(d, hb),
                               leg=dataclasses.replace(leg, heading_deg=round(g.bearing_deg, 9) % 360.0,
                                                       goal_lat_deg=lat, goal_lon_deg=lon))


def with_goal_position(inputs: Any) -> Any:
    """``inputs`` with B's latitude and longitude derived (after a scenario was loaded or restored)."""
    if not inputs.leg.on_map:
        return inputs
    leg_of(inputs)  # refuses A off home, B behind it, a leg the model cannot place
    return _located(inputs)


def goal_altitude_above_home(leg: LegInputs, value_m: float) -> float:
    """A typed B altitude [m] (above home or AMSL, per ``leg.alt_ref``) as the plane's, above home."""
    return float(value_m) - (leg.home_alt_amsl_m if leg.alt_ref == "amsl" else 0.0)


def goal_altitude_shown(leg: LegInputs, goal_h_m: float) -> float:
    """The plane's B altitude (above home) as the B altitude box shows it (per ``leg.alt_ref``)."""
    return float(goal_h_m) + (leg.home_alt_amsl_m if leg.alt_ref == "amsl" else 0.0)

