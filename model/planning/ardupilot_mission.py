"""A planned leg as ArduPlane flies it: the mission items, before any file format.

ArduPlane in AUTO flies waypoints with its own controllers: the L1/NPFG navigation holds the track
(crabbing into a crosswind by itself), and TECS trades pitch and throttle for the height and airspeed
demands. It cannot hold a pitch and a throttle, so the plan is handed over as what TECS does take:

====  =========================  ====================================================================
 #    command (MAV_CMD)          what it does
====  =========================  ====================================================================
 1    DO_AUX_FUNCTION (218)      aux function 88 (SOARING) LOW: soaring off, so the throttle is free
                                 for the climb (with SOAR_ENABLE = 1 soaring starts active)
 2    DO_CHANGE_SPEED (178)      airspeed (param1 = 0) to the climb's mean airspeed (param2)
 3    NAV_WAYPOINT (16)          where the plan switches from climbing to gliding, at its altitude
 4    DO_AUX_FUNCTION (218)      SOARING MIDDLE: soaring on, manual mode changes. The soaring
                                 controller suppresses the throttle and asks TECS to glide (throttle
                                 at minimum, pitch for airspeed) and, in this position, never switches
                                 to THERMAL mode by itself
 5    DO_CHANGE_SPEED (178)      airspeed to the steady glide's airspeed (the best glide)
 6    NAV_WAYPOINT (16)          B, at its altitude
 7    DO_AUX_FUNCTION (218)      SOARING LOW after B: powered flight again
====  =========================  ====================================================================

ArduPilot starts the DO items that follow a waypoint when that waypoint is reached (items 1-2 when
the mission starts), so the throttle is cut at the switch point. Glide-only plans leave out items
2-3. Altitudes are above home (MAV_FRAME_GLOBAL_RELATIVE_ALT, 3); DO items use MAV_FRAME_MISSION (2).

The soaring controller gives the throttle back below ``SOAR_ALT_MIN`` and cuts it again above
``SOAR_ALT_CUTOFF``, so :attr:`Mission.soar_alt_min_m` and :attr:`Mission.soar_alt_cutoff_m` are
the values the ``.param`` file sets with the polar (:mod:`model.planning.export`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from model.flight.steady import steady_state
from model.planning.geo import GeoLeg
from model.planning.result import PlanResult

__all__ = [
    "MAV_CMD_NAV_WAYPOINT",
    "MAV_CMD_DO_CHANGE_SPEED",
    "MAV_CMD_DO_AUX_FUNCTION",
    "MAV_FRAME_GLOBAL",
    "MAV_FRAME_MISSION",
    "MAV_FRAME_GLOBAL_RELATIVE_ALT",
    "AUX_FUNC_SOARING",
    "MissionItem",
    "Mission",
    "ardupilot_mission",
]

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_CMD_DO_AUX_FUNCTION = 218
MAV_FRAME_GLOBAL = 0
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
#: ArduPilot's RC aux function number of the three-position soaring switch.
AUX_FUNC_SOARING = 88
_SWITCH_LOW, _SWITCH_MIDDLE = 0, 1
_SPEED_TYPE_AIRSPEED = 0

#: Margin [m] below the lowest planned glide altitude where the soaring controller may restart the throttle.
SOAR_ALT_MARGIN_M = 5.0


@dataclass(frozen=True)
class MissionItem:
    """One MAVLink mission item.

    Attributes
    ----------
    command : int
        MAV_CMD number.
    frame : int
        MAV_FRAME number.
    params : tuple of 7 float
        param1-4, then latitude [deg], longitude [deg], altitude [m] (0 for DO items).
    label : str
        What the item is for, in plain words.
    """

    command: int
    frame: int
    params: tuple[float, float, float, float, float, float, float]
    label: str

    @property
    def is_waypoint(self) -> bool:
        return self.command == MAV_CMD_NAV_WAYPOINT


@dataclass(frozen=True)
class Mission:
    """A leg as ArduPlane flies it.

    Attributes
    ----------
    home_lat_deg, home_lon_deg, home_alt_amsl_m : home (the planned home position) [deg, deg, m AMSL]
    items : tuple of MissionItem
        The mission after home, in order.
    climb_airspeed_m_s, glide_airspeed_m_s : the airspeeds handed to TECS [m/s] (NaN climb: glide only)
    cruise_speed_m_s : the mission's default cruise speed [m/s]
    soar_alt_min_m, soar_alt_cutoff_m : the soaring controller's throttle band, above home [m]
    """

    home_lat_deg: float
    home_lon_deg: float
    home_alt_amsl_m: float
    items: tuple[MissionItem, ...]
    climb_airspeed_m_s: float
    glide_airspeed_m_s: float
    cruise_speed_m_s: float
    soar_alt_min_m: float
    soar_alt_cutoff_m: float

    def waypoints(self) -> list[MissionItem]:
        return [it for it in self.items if it.is_waypoint]

    def describe(self) -> list[str]:
        lines = ["ArduPlane mission (after home):"]
        for i, it in enumerate(self.items, start=1):
            where = (f" at {it.params[4]:.7f}, {it.params[5]:.7f}, {it.params[6]:.1f} m above home"
                     if it.is_waypoint else "")
            lines.append(f"  {i}. {it.label}{where}")
        return lines


def _aux(position: int, label: str) -> MissionItem:
    return MissionItem(MAV_CMD_DO_AUX_FUNCTION, MAV_FRAME_MISSION,
                       (float(AUX_FUNC_SOARING), float(position), 0.0, 0.0, 0.0, 0.0, 0.0), label)


def _speed(airspeed_m_s: float, label: str) -> MissionItem:
    # param3 -1: leave the cruise throttle alone (ArduPlane ignores it when the airspeed is accepted)
    return MissionItem(MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_MISSION,
                       (float(_SPEED_TYPE_AIRSPEED), float(airspeed_m_s), -1.0, 0.0, 0.0, 0.0, 0.0), label)


def _waypoint(lat: float, lon: float, alt_m: float, label: str) -> MissionItem:
    return MissionItem(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                       (0.0, 0.0, 0.0, 0.0, float(lat), float(lon), float(alt_m)), label)


def ardupilot_mission(result: PlanResult, leg: GeoLeg) -> Mission:
    """The ArduPlane mission of a plan made for ``leg`` (``leg.scenario(...)``).

    Raises
    ------
    ValueError
        ``result``: it has no path to fly (unreachable, or no candidate reaches the goal), or it was
        not planned for this leg.
    """
    cand = result.flown
    if cand is None or cand.trajectory is None:
        raise ValueError(f"result: the plan has no path to fly ({result.kind}"
                         f"{': ' + result.warnings[-1] if result.warnings else ''})")
    s = result.scenario
    if not (math.isclose(s.goal_m[0] - s.start_m[0], leg.distance_m, rel_tol=1e-6, abs_tol=1e-3)
            and math.isclose(s.start_m[0], 0.0, abs_tol=1e-6)):
        raise ValueError(f"result: planned from x = {s.start_m[0]:g} to {s.goal_m[0]:g} m, not along this "
                         f"{leg.distance_m:.1f} m leg (plan leg.scenario(...))")
    tr = cand.trajectory
    k = tr.switch_index
    lat_b, lon_b = leg.locate(np.array([s.goal_m[0]]))
    glide_pitch = result.glide.pitch_rad if k > 0 else cand.pitch_rad
    gss = steady_state(result.params, "glide", np.array([glide_pitch]))
    v_glide = float(gss.airspeed_m_s[0]) if gss.exists[0] else float(np.mean(tr.airspeed_m_s[k:]))
    items: list[MissionItem] = [_aux(_SWITCH_LOW, "soaring off: throttle free for the climb")]
    v_climb = math.nan
    if k > 0:
        # the climb's samples are uniform in time up to the switch, so their mean is the time average
        v_climb = float(np.mean(tr.airspeed_m_s[:k]))
        x_s, h_s = float(tr.x_m[k - 1]), float(tr.h_m[k - 1])
        lat_s, lon_s = leg.locate(np.array([x_s]))
        items += [
            _speed(v_climb, f"climb airspeed {v_climb:.1f} m/s (the planned climb's mean)"),
            _waypoint(lat_s[0], lon_s[0], h_s, f"switch to the glide, {x_s:.1f} m along the track"),
        ]
        cutoff = h_s
    else:
        cutoff = float(s.start_m[1])
    items += [
        _aux(_SWITCH_MIDDLE, "soaring on (manual mode changes): throttle cut, TECS glides"),
        _speed(v_glide, f"glide airspeed {v_glide:.1f} m/s (the steady glide at pitch {glide_pitch:.4f} rad)"),
        _waypoint(lat_b[0], lon_b[0], s.goal_m[1], f"B, {s.goal_m[0]:.1f} m along the track"),
        _aux(_SWITCH_LOW, "soaring off after B: powered flight again"),
    ]
    floor = float(np.min(tr.h_m[k:])) if k < tr.h_m.size else float(s.goal_m[1])
    alt_min = max(0.0, math.floor(floor - SOAR_ALT_MARGIN_M))
    return Mission(home_lat_deg=leg.home_lat_deg, home_lon_deg=leg.home_lon_deg, home_alt_amsl_m=leg.home_alt_amsl_m,
                   items=tuple(items), climb_airspeed_m_s=v_climb, glide_airspeed_m_s=v_glide,
                   cruise_speed_m_s=v_climb if math.isfinite(v_climb) else v_glide, soar_alt_min_m=alt_min,
                   soar_alt_cutoff_m=max(float(cutoff), alt_min + 1.0))
