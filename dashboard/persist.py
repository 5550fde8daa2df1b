"""A tab's scenario as a small JSON document: saved to a file, loaded from one, and kept in the browser.

The document holds what makes the scenario: start and goal, initial speed, power model (and the
cubic's free coefficient), tolerance, grid, whether every path is drawn, the constraints (minimum
altitude, minimum arrival airspeed), the leg on the map and the wind by direction (``leg``; B's
latitude and longitude follow from home, the heading and B's x), the coefficient set's name and the
full parameters in use (so slider overrides, airframe and wind come back exactly). It is
checked on the way in like any other input: every number against :mod:`dashboard.limits`, the
parameters by the model's :func:`model.flight.params.params_from_dict`.

viser gives the server no access to the page's address (the query string never reaches it), so a
link cannot carry a scenario: a reload brings it back from the browser's localStorage (viser's
``client.local_storage``, written whenever the tab's inputs settle), and *Save scenario* /
*Load scenario* carry it to another browser.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any, Mapping

from model.flight.params import Params, params_from_dict, params_to_dict
from model.flight.power import POWER_KINDS

from dashboard.leg import with_goal_position
from dashboard.limits import LIMITS

__all__ = ["FORMAT", "STORAGE_KEY", "MAX_SCENARIO_BYTES", "scenario_to_dict", "scenario_json", "scenario_from_json",
           "scenario_from_dict"]

FORMAT = "robird-dashboard-scenario"
VERSION = 1
#: The localStorage key of a tab's last scenario.
STORAGE_KEY = "robird-planner.scenario"
#: A scenario file is a few kilobytes; anything much larger is refused unread.
MAX_SCENARIO_BYTES = 64 * 1024

_NUMBERS = {"airspeed_m_s": "airspeed_m_s", "cubic_a2_W": "cubic_a2_W", "tol_m": "tol_m", "n_pitch": "n_pitch",
            "n_thrust": "n_thrust", "min_altitude_m": "min_altitude_m", "min_arrival_airspeed_m_s": "min_arrival_m_s"}
#: The leg's numbers (document key = LegInputs field = limits key) and flags; its choices and their options.
_LEG_NUMBERS = ("home_lat_deg", "home_lon_deg", "home_alt_amsl_m", "heading_deg", "wind_speed_m_s", "wind_from_deg")
_LEG_FLAGS = ("on_map", "wind_by_direction")
_LEG_CHOICES = {"keep": ("heading", "position"), "alt_ref": ("home", "amsl")}


def _leg_to_dict(leg: Any) -> dict:
    d: dict[str, Any] = {k: bool(getattr(leg, k)) for k in _LEG_FLAGS}
    d.update({k: float(getattr(leg, k)) for k in _LEG_NUMBERS})
    d.update({k: str(getattr(leg, k)) for k in _LEG_CHOICES})
    return d


def _leg_from_dict(source: str, data: Any, base: Any) -> Any:
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: leg must be an object")
    changes: dict[str, Any] = {}
    for k in _LEG_NUMBERS:
        if k in data:
            changes[k] = float(_checked(source, f"leg.{k}", LIMITS[k], data[k]))
    for k in _LEG_FLAGS:
        if k in data:
            if not isinstance(data[k], bool):
                raise ValueError(f"{source}: leg.{k} must be true or false")
            changes[k] = data[k]
    for k, options in _LEG_CHOICES.items():
        if k in data:
            if data[k] not in options:
                raise ValueError(f"{source}: leg.{k} must be one of {', '.join(options)}")
            changes[k] = data[k]
    # B's position is derived again from home, the heading and B's x
    return dataclasses.replace(base, goal_lat_deg=None, goal_lon_deg=None, **changes)


def scenario_to_dict(inputs: Any) -> dict:
    """The document of a tab's :class:`dashboard.session.Inputs`."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "start_m": [float(v) for v in inputs.start_m],
        "goal_m": [float(v) for v in inputs.goal_m],
        "airspeed_m_s": float(inputs.airspeed_m_s),
        "power": inputs.power,
        "cubic_a2_W": float(inputs.cubic_a2_W),
        "tol_m": float(inputs.tol_m),
        "n_pitch": int(inputs.n_pitch),
        "n_thrust": int(inputs.n_thrust),
        "show_all": bool(inputs.show_all),
        "min_altitude_m": float(inputs.min_altitude_m),
        "min_arrival_airspeed_m_s": float(inputs.min_arrival_m_s),
        "leg": _leg_to_dict(inputs.leg),
        "coefficient_set": str(inputs.coef_set),
        "params": params_to_dict(inputs.params),
    }


def scenario_json(inputs: Any) -> str:
    return json.dumps(scenario_to_dict(inputs), indent=1) + "\n"


def scenario_from_json(text: str | bytes, base: Any, coef_sets: Mapping[str, Params], source: str = "scenario"):
    """Parse :func:`scenario_json`'s text; see :func:`scenario_from_dict`."""
    if isinstance(text, bytes):
        if len(text) > MAX_SCENARIO_BYTES:
            raise ValueError(f"{source}: {len(text)} bytes is larger than a scenario ({MAX_SCENARIO_BYTES} bytes at most)")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError(f"{source}: not UTF-8 text") from None
    if len(text) > MAX_SCENARIO_BYTES:
        raise ValueError(f"{source}: larger than a scenario ({MAX_SCENARIO_BYTES} bytes at most)")
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"{source}: not valid JSON ({getattr(exc, 'msg', type(exc).__name__)})") from None
    return scenario_from_dict(data, base, coef_sets, source)


def scenario_from_dict(data: Any, base: Any, coef_sets: Mapping[str, Params], source: str = "scenario"):
    """``base`` (an :class:`dashboard.session.Inputs`) with the document's scenario.

    Returns ``(inputs, set_name, set_params)``: ``set_params`` is None when the document names a
    coefficient set this server knows, else the set to add under ``set_name`` (the document's own
    coefficients, named after it). ValueError names ``source`` and the field for anything refused.
    """
    if not isinstance(data, Mapping) or data.get("format") != FORMAT:
        raise ValueError(f"{source}: not a dashboard scenario (expected \"format\": \"{FORMAT}\")")
    if data.get("version") != VERSION:
        raise ValueError(f"{source}: scenario version {str(data.get('version'))[:20]!r} is not {VERSION}")
    changes: dict[str, Any] = {}
    for field, (kx, kh) in (("start_m", ("start_x", "start_h")), ("goal_m", ("goal_x", "goal_h"))):
        pt = data.get(field)
        if not isinstance(pt, (list, tuple)) or len(pt) != 2:
            raise ValueError(f"{source}: {field} must be [x, altitude]")
        changes[field] = (float(_checked(source, field, LIMITS[kx], pt[0])), float(_checked(source, field, LIMITS[kh], pt[1])))
    for key, field in _NUMBERS.items():
        if key in data:
            changes[field] = _checked(source, key, LIMITS[field], data[key])
    if "power" in data:
        if data["power"] not in POWER_KINDS:
            raise ValueError(f"{source}: power must be one of {', '.join(POWER_KINDS)}")
        changes["power"] = data["power"]
    if "show_all" in data:
        if not isinstance(data["show_all"], bool):
            raise ValueError(f"{source}: show_all must be true or false")
        changes["show_all"] = data["show_all"]
    if "leg" in data:
        changes["leg"] = _leg_from_dict(source, data["leg"], base.leg)
    name = data.get("coefficient_set")
    if not isinstance(name, str) or not name.strip() or len(name) > 120:
        raise ValueError(f"{source}: coefficient_set must be a name of at most 120 characters")
    params = params_from_dict(data.get("params"), source=f"{source}: params")
    set_params = None
    if name not in coef_sets:
        set_params = params
        name = name if name.startswith("scenario: ") else f"scenario: {name}"
    inputs = dataclasses.replace(base, coef_set=name, params=params, selected=None, **changes)
    try:
        inputs = with_goal_position(inputs)  # B's latitude and longitude, from home, the heading and B's x
    except ValueError as exc:
        raise ValueError(f"{source}: leg: {exc}") from None
    return inputs, name, set_params


def _checked(source: str, key: str, limit, value: Any):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{source}: {key} must be a number")
    try:
        return limit.check(value)
    except ValueError as exc:
        raise ValueError(f"{source}: {key}: {exc}") from None
