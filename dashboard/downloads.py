"""What a tab can download (``client.send_file_download``): pure functions, a result in, (name, bytes) out.

* the plan: its JSON (``PlanResult.to_dict`` with the best and refined paths' samples, the
  scenario and the parameters) and a CSV of the optimum's samples (the refined optimum when there is
  one, else the best grid node);
* the coefficient set in use, as a ``robird params`` file (``--params`` reads it back);
* the sensitivity study's table (CSV, one row per change and power model) and its page (HTML, the
  same page as ``robird study sensitivity --html``);
* the flown path as an ArduPlane mission for the leg on the map (``.plan``, ``.waypoints``) and the
  glide polar as ArduPilot's soaring parameters (``.param``), as ``robird plan --export`` writes them
  (:mod:`model.planning.export`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from typing import Any

from model.flight.params import dump_params, params_to_dict

__all__ = ["plan_json", "path_csv", "params_file", "study_csv", "study_html", "safe_stem", "autopilot_file"]

_PATH_COLUMNS = ("t_s", "x_m", "h_m", "vx_m_s", "vh_m_s", "airspeed_m_s", "alpha_rad", "u_b_m_s", "w_b_m_s",
                 "mode", "energy_J")


def safe_stem(name: str, default: str = "robird") -> str:
    """A file-name stem from a user string (a set's name): letters, digits, '-', '_' only."""
    s = re.sub(r"[^A-Za-z0-9_-]+", "-", str(name)).strip("-")[:60]
    return s or default


def _finite(obj: Any) -> Any:
    """JSON-safe: non-finite floats become null."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def _optimum(result):
    if result is None:
        return None
    if result.refined is not None and result.refined.candidate.trajectory is not None:
        return result.refined.candidate
    return result.best


def plan_json(result, coef_set: str = "") -> tuple[str, bytes]:
    """The plan as JSON: ``robird plan --json``'s document with the optimum's samples, scenario and parameters."""
    if result is None:
        raise ValueError("no plan to download yet")
    d = result.to_dict(trajectories=True)
    s = result.scenario
    d["scenario"] = {"start_m": list(s.start_m), "goal_m": list(s.goal_m), "airspeed_m_s": s.airspeed_m_s,
                     "power": s.power, "cubic_a2_W": s.cubic_a2_W, "tol_m": s.tol_m,
                     "grid": {"n_pitch": s.grid.n_pitch, "pitch_range_rad": list(s.grid.pitch_range_rad),
                              "n_thrust": s.grid.n_thrust, "thrust_range": list(s.grid.thrust_range)}}
    d["coefficient_set"] = coef_set
    d["params"] = params_to_dict(result.params)
    return "robird-plan.json", (json.dumps(_finite(d), indent=1, allow_nan=False) + "\n").encode("utf-8")


def path_csv(result) -> tuple[str, bytes]:
    """The optimum's sampled flight as CSV (SI units; mode 0 = climb, 1 = glide)."""
    c = _optimum(result)
    if c is None or c.trajectory is None:
        raise ValueError("no feasible path to download")
    tr = c.trajectory
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_PATH_COLUMNS)
    cols = [getattr(tr, k) for k in _PATH_COLUMNS]
    for row in zip(*cols):
        w.writerow([f"{float(v):.6g}" if k != "mode" else int(v) for k, v in zip(_PATH_COLUMNS, row)])
    return "robird-best-path.csv", buf.getvalue().encode("utf-8")


def params_file(params, name: str) -> tuple[str, bytes]:
    """The parameters in use as a ``robird params`` JSON file."""
    return f"{safe_stem(name, 'params')}.json", dump_params(params).encode("utf-8")


def study_csv(study) -> tuple[str, bytes]:
    """The sensitivity table (one row per coefficient change and power model)."""
    if study is None:
        raise ValueError("no sensitivity study yet: run it first")
    return "robird-sensitivity.csv", study.to_frame().to_csv(index=False).encode("utf-8")


def study_html(study, baseline: str = "") -> tuple[str, bytes]:
    """The sensitivity study's page: ``model.studies.report``'s table and tornado, plotly.js inside."""
    if study is None:
        raise ValueError("no sensitivity study yet: run it first")
    from model.studies import report

    notes = [f"Baseline: {baseline}."] if baseline else []
    page = report.html_page(report.figures_for(study), "Robird: sensitivity of the optimum", notes)
    return "robird-sensitivity.html", page.encode("utf-8")


def autopilot_file(result, leg, ext: str, coef_set: str = "", crosswind=None) -> tuple[str, bytes]:
    """An autopilot file of the plan: ``ext`` is '.plan', '.waypoints' or '.param'.

    ``leg`` is the :class:`model.planning.geo.GeoLeg` the plan was made for (None when the leg is not on
    the map: the mission files need it; the ``.param`` file then holds the polar only). ``crosswind`` is the
    flown path's :class:`model.planning.wind.CrosswindReport` when the wind is given by direction: a leg
    whose crosswind the Robird cannot hold the track in is not exported, as ``robird plan --export``
    refuses it. ValueError says what is missing."""
    from model.planning.ardupilot_mission import ardupilot_mission
    from model.planning.export import check_export_path, export_text
    from model.planning.soaring import soaring_polar

    name = f"robird-leg{ext}"
    check_export_path(name, "export")
    if result is None:
        raise ValueError("no plan to export yet")
    if crosswind is not None and not crosswind.possible:
        raise ValueError(f"wind speed: {crosswind.warnings[0] if crosswind.warnings else 'the track cannot be held'}; "
                         "nothing exported")
    if leg is None and ext != ".param":
        raise ValueError(f"the {ext} mission needs the leg on the map: tick 'Place the leg on the map' in the Leg tab")
    mission = None
    if leg is not None and (ext != ".param" or result.flown is not None):
        mission = ardupilot_mission(result, leg)
    coef_set = " ".join(str(coef_set).split())[:80]  # a comment line of the file: one line, whatever the name
    polar = soaring_polar(result.params) if ext == ".param" else None
    if mission is None:
        from model.planning.export import soaring_param_text

        return name, soaring_param_text(polar, None, coef_set).encode("utf-8")
    return name, export_text(name, mission, polar, source=coef_set).encode("utf-8")
