"""Mission files for the autopilot: one function per format, each returning the file's text.

* ``.plan``: QGroundControl's JSON plan (``fileType "Plan"``, ``version 1``; a mission object of
  ``version 2`` with ``firmwareType`` 3 (MAV_AUTOPILOT_ARDUPILOTMEGA), ``vehicleType`` 1
  (MAV_TYPE_FIXED_WING), ``globalPlanAltitudeMode`` 1 (relative to home), ``cruiseSpeed``,
  ``hoverSpeed``, ``plannedHomePosition`` [lat, lon, AMSL alt] and ``items`` of ``SimpleItem``s;
  empty ``geoFence`` and ``rallyPoints``), the keys QGroundControl's file-format documentation lists;
* ``.waypoints``: the same mission as ``QGC WPL 110`` text, tab-separated ``INDEX CURRENT FRAME
  COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE``, index 0 being home (frame 0, AMSL altitude);
* ``.param``: ArduPilot's soaring parameters (``NAME,VALUE`` lines, ``#`` comments, as ArduPilot's
  own parameter files): ``SOAR_ENABLE``, the polar (:mod:`model.planning.soaring`) and the throttle
  band of the mission (:mod:`model.planning.ardupilot_mission`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from model.planning.ardupilot_mission import MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT, Mission
from model.planning.soaring import SoaringPolar

__all__ = ["EXPORT_FORMATS", "qgc_plan_text", "qgc_wpl_text", "soaring_param_text", "export_text",
           "check_export_path"]

#: File extension -> what it holds.
EXPORT_FORMATS = {
    ".plan": "QGroundControl plan (JSON)",
    ".waypoints": "QGC WPL 110 mission text",
    ".param": "ArduPilot soaring parameters",
}

_GROUND_STATION = "robird-planner"
_QGC_ALT_MODE_RELATIVE = 1  # QGroundControl's AltitudeModeRelative
_QGC_HOVER_SPEED_M_S = 5.0  # QGroundControl's default; multicopters only, unused by a fixed wing


def _finite(v: float) -> float:
    return float(v) if math.isfinite(v) else 0.0


def qgc_plan_text(mission: Mission) -> str:
    """The QGroundControl ``.plan`` JSON of ``mission``."""
    items = []
    for n, it in enumerate(mission.items, start=1):
        item = {
            "autoContinue": True,
            "command": it.command,
            "doJumpId": n,
            "frame": it.frame,
            "params": [_finite(p) for p in it.params],
            "type": "SimpleItem",
        }
        if it.frame == MAV_FRAME_GLOBAL_RELATIVE_ALT:
            # QGroundControl shows these and keeps them in step with params[6]
            item.update({"AMSLAltAboveTerrain": None, "Altitude": it.params[6], "AltitudeMode": _QGC_ALT_MODE_RELATIVE})
        items.append(item)
    plan = {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": _GROUND_STATION,
        "mission": {
            "cruiseSpeed": round(mission.cruise_speed_m_s, 3),
            "firmwareType": 3,
            "globalPlanAltitudeMode": _QGC_ALT_MODE_RELATIVE,
            "hoverSpeed": _QGC_HOVER_SPEED_M_S,
            "items": items,
            "plannedHomePosition": [mission.home_lat_deg, mission.home_lon_deg, mission.home_alt_amsl_m],
            "vehicleType": 1,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }
    return json.dumps(plan, indent=4) + "\n"


def _wpl_line(index: int, current: int, frame: int, command: int, params) -> str:
    p = [_finite(v) for v in params]
    fields = [str(index), str(current), str(frame), str(command)] + [f"{v:.8f}" for v in p[:4]] + \
             [f"{p[4]:.8f}", f"{p[5]:.8f}", f"{p[6]:.6f}", "1"]
    return "\t".join(fields)


def qgc_wpl_text(mission: Mission) -> str:
    """The ``QGC WPL 110`` text of ``mission``: home first (index 0), then the items."""
    lines = ["QGC WPL 110",
             _wpl_line(0, 1, MAV_FRAME_GLOBAL, 16, (0, 0, 0, 0, mission.home_lat_deg, mission.home_lon_deg,
                                                   mission.home_alt_amsl_m))]
    lines += [_wpl_line(i, 0, it.frame, it.command, it.params) for i, it in enumerate(mission.items, start=1)]
    return "\n".join(lines) + "\n"


def soaring_param_text(polar: SoaringPolar, mission: Mission | None = None, source: str = "") -> str:
    """ArduPilot's ``.param`` text: the soaring polar, and the mission's throttle band when given."""
    lo, hi = polar.speed_range_m_s
    lines = [
        f"# robird-planner: ArduPilot soaring polar of the glide set{' of ' + source if source else ''}",
        "# sink = CD0 V^3 / K + B K / V at wings level, K = 2 m g / (rho S); CD0 and B fitted to the model's",
        f"# steady glides at {lo:.1f}-{hi:.1f} m/s: max |difference| {polar.max_error_m_s:.3f} m/s "
        f"({100 * polar.max_rel_error:.1f} %), RMS {polar.rms_error_m_s:.3f} m/s",
    ]
    lines += [f"# warning: {w}" for w in polar.out_of_documented_range()]
    lines.append("SOAR_ENABLE,1")
    if mission is not None:
        lines += [
            "# the soaring controller restarts the throttle below ALT_MIN and cuts it above ALT_CUTOFF (m above home)",
            f"SOAR_ALT_MIN,{mission.soar_alt_min_m:g}",
            f"SOAR_ALT_CUTOFF,{mission.soar_alt_cutoff_m:.1f}",
        ]
    lines += [f"SOAR_POLAR_K,{polar.K:.4f}", f"SOAR_POLAR_CD0,{polar.CD0:.6f}", f"SOAR_POLAR_B,{polar.B:.6f}"]
    return "\n".join(lines) + "\n"


def check_export_path(path: str | Path, name: str = "export") -> str:
    """The export format (extension) of ``path``; a ValueError names ``name`` for an unknown one."""
    ext = Path(path).suffix.lower()
    if ext not in EXPORT_FORMATS:
        known = ", ".join(f"{e} ({w})" for e, w in EXPORT_FORMATS.items())
        raise ValueError(f"{name}: unknown file extension {ext or '(none)'!r} of {str(path)!r}; expected {known}")
    return ext


def export_text(path: str | Path, mission: Mission, polar: SoaringPolar | None = None, source: str = "") -> str:
    """The text of the file ``path`` names by its extension (see :data:`EXPORT_FORMATS`)."""
    ext = check_export_path(path)
    if ext == ".plan":
        return qgc_plan_text(mission)
    if ext == ".waypoints":
        return qgc_wpl_text(mission)
    if polar is None:
        raise ValueError("polar: a .param file needs the soaring polar (model.planning.soaring.soaring_polar)")
    return soaring_param_text(polar, mission, source)
