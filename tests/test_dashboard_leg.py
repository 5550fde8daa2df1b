"""The dashboard's constraints (issue 13) and leg on the map (issue 11) without a browser: raw messages
the browser would never send are refused on the server, the leg's inputs stay in step, the scenario
document carries them, and the autopilot downloads read back.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time

import pytest

from model.planning.geo import haversine_m

from dashboard import downloads
from dashboard import leg as G
from dashboard import panels as P
from dashboard import persist
from dashboard.limits import LIMITS
from dashboard.session import Inputs

from test_dashboard_server import RawClient, _connect, _refused, wait_until  # noqa: F401  (the raw client)

pytest.importorskip("websockets.sync.client")


@pytest.fixture(scope="module")
def server():
    from dashboard.app import DashboardApp

    app = DashboardApp(host="127.0.0.1", port=0, environment_map=False, logs=[])
    yield app
    app.stop()


@pytest.fixture()
def raw(server):
    c, tab = _connect(server)
    yield c, tab
    c.close()


def _set(client, label: str, value) -> None:
    client.set_value(client.control(label)["uuid"], value)


def test_a_floor_above_a_or_b_is_refused_and_a_good_one_is_planned(raw):
    client, tab = raw
    s = tab.session
    before = s.inputs
    _set(client, LIMITS["min_altitude_m"].label, 35.0)  # A is at 20 m
    note = _refused(client, "Min. altitude")
    assert "above A or B (20 m)" in note["body"]
    time.sleep(0.2)
    assert s.inputs == before and tab.panels.min_altitude.value == 0.0
    _set(client, LIMITS["min_altitude_m"].label, 15.0)
    _set(client, LIMITS["min_arrival_m_s"].label, 8.0)
    wait_until(lambda: s.inputs.min_altitude_m == 15.0 and s.inputs.min_arrival_m_s == 8.0, what="constraints")
    assert s.wait_idle(60)
    r = s.frame.result
    assert r.scenario.min_altitude_m == 15.0 and r.scenario.min_arrival_airspeed_m_s == 8.0
    assert all(c.trajectory.h_m.min() >= 15.0 - 1e-6 for c in r.candidates if c.ok and c.trajectory is not None)
    assert tab.scene.floor.visible


def test_the_leg_on_the_map_follows_b_and_refuses_what_it_cannot_place(raw):
    client, tab = raw
    s = tab.session
    _set(client, "Place the leg on the map", True)
    wait_until(lambda: s.inputs.leg.on_map, what="on the map")
    lat0, lon0 = s.inputs.leg.goal_lat_deg, s.inputs.leg.goal_lon_deg
    _set(client, LIMITS["goal_x"].label, 600.0)  # twice as far along the same heading
    wait_until(lambda: s.inputs.goal_m[0] == 600.0, what="B x")
    leg = s.inputs.leg
    d = float(haversine_m(leg.home_lat_deg, leg.home_lon_deg, leg.goal_lat_deg, leg.goal_lon_deg))
    assert d == pytest.approx(600.0, rel=5e-3) and (leg.goal_lat_deg, leg.goal_lon_deg) != (lat0, lon0)
    assert tab.panels.goal_lat.value == pytest.approx(leg.goal_lat_deg, abs=1e-7)
    # B 22 km away: within the geo-referencing, beyond the legs the dashboard plans; refused, named
    before = s.inputs
    _set(client, LIMITS["goal_lat_deg"].label, leg.home_lat_deg + 0.2)
    note = _refused(client, "B latitude")
    assert "from home" in note["body"]
    time.sleep(0.2)
    assert s.inputs == before
    # home moves: B keeps its heading and distance, or its place on the map
    _set(client, LIMITS["home_lon_deg"].label, leg.home_lon_deg + 0.001)
    wait_until(lambda: s.inputs.leg.home_lon_deg == pytest.approx(leg.home_lon_deg + 0.001), what="home moved")
    assert s.inputs.goal_m[0] == 600.0 and s.inputs.leg.goal_lon_deg == pytest.approx(leg.goal_lon_deg + 0.001, abs=1e-6)
    _set(client, "When home moves, keep", "B's position on the map")
    wait_until(lambda: s.inputs.leg.keep == "position", what="keep position")
    b = (s.inputs.leg.goal_lat_deg, s.inputs.leg.goal_lon_deg)
    _set(client, LIMITS["home_lat_deg"].label, leg.home_lat_deg - 0.001)
    wait_until(lambda: s.inputs.leg.home_lat_deg == pytest.approx(leg.home_lat_deg - 0.001), what="home moved")
    assert (s.inputs.leg.goal_lat_deg, s.inputs.leg.goal_lon_deg) == b and s.inputs.goal_m[0] > 600.0
    assert s.wait_idle(60) and s.frame.error is None and s.frame.leg is not None
    assert s.frame.leg.distance_m == pytest.approx(s.inputs.goal_m[0], abs=1e-3)
    # A off home while on the map: said in the warnings, not planned
    _set(client, LIMITS["start_x"].label, 10.0)
    wait_until(lambda: s.inputs.start_m[0] == 10.0, what="A moved")
    assert s.wait_idle(60) and "A is at home" in (s.frame.error or "")
    _set(client, LIMITS["start_x"].label, 0.0)
    _set(client, "Place the leg on the map", False)
    wait_until(lambda: not s.inputs.leg.on_map and s.inputs.start_m[0] == 0.0, what="off the map")


def test_an_export_without_the_leg_says_what_is_missing(raw):
    client, tab = raw
    with pytest.raises(ValueError, match="Leg tab"):
        tab.export(".plan")
    tab.export(".param")  # the polar needs no leg
    assert "robird-leg.param" in tab.panels.save_md.content


def test_wind_by_direction_plans_the_along_track_part_and_reports_the_crab():
    inputs = dataclasses.replace(Inputs(), leg=dataclasses.replace(Inputs().leg, wind_by_direction=True,
                                                                   wind_speed_m_s=6.0, wind_from_deg=75.0 + 90.0))
    p = inputs.plan_params()
    assert p.wind.x_m_s == pytest.approx(0.0, abs=1e-9)  # a pure crosswind: no along-track part
    headwind = dataclasses.replace(inputs, leg=dataclasses.replace(inputs.leg, wind_from_deg=75.0))
    assert headwind.plan_params().wind.x_m_s == pytest.approx(-6.0)
    from model.planning.planner import plan

    r = plan(inputs.scenario(), p, refine=False)
    from model.planning.wind import crosswind_report

    rep = crosswind_report(r, G.wind_of(inputs), inputs.leg.heading_deg)
    text = P.format_warnings(type("F", (), {"error": None, "result": r, "crosswind": rep, "overlay_error": None})())
    assert "crab at the best glide" in text and f"{abs(rep.cross_m_s):.2f} m/s across" in text.replace("+", "")
    v = r.glide.airspeed_m_s
    assert rep.glide.crab_deg == pytest.approx(math.degrees(math.asin(6.0 / v)), abs=0.05)


def test_the_scenario_document_carries_the_leg_and_the_constraints():
    i0 = Inputs()
    inputs = G.on_map(dataclasses.replace(i0, min_altitude_m=5.0, min_arrival_m_s=7.0,
                                          leg=dataclasses.replace(i0.leg, heading_deg=200.0, alt_ref="amsl",
                                                                  keep="position", wind_by_direction=True,
                                                                  wind_speed_m_s=3.0, wind_from_deg=10.0)), True)
    back, _, _ = persist.scenario_from_json(persist.scenario_json(inputs), Inputs(), {i0.coef_set: i0.params})
    assert back.min_altitude_m == 5.0 and back.min_arrival_m_s == 7.0
    assert back.leg == inputs.leg  # B's position derived again, the same
    for bad, match in (({"heading_deg": 500}, "leg.heading_deg"), ({"alt_ref": "sea"}, "leg.alt_ref"),
                       ({"on_map": "yes"}, "leg.on_map"), ({"home_lat_deg": float("nan")}, "leg.home_lat_deg")):
        d = persist.scenario_to_dict(inputs)
        d["leg"].update(bad)
        with pytest.raises(ValueError, match=match):
            persist.scenario_from_json(json.dumps(d), Inputs(), {})
    d = persist.scenario_to_dict(inputs)
    d["start_m"] = [50.0, 20.0]  # A off home on the map
    with pytest.raises(ValueError, match="leg: A x"):
        persist.scenario_from_json(json.dumps(d), Inputs(), {})
    d = persist.scenario_to_dict(Inputs())
    d.pop("leg"), d.pop("min_altitude_m")  # a document from before: the defaults
    assert persist.scenario_from_json(json.dumps(d), Inputs(), {})[0].leg == Inputs().leg


def test_autopilot_downloads_read_back():
    from model.planning.planner import plan

    inputs = G.on_map(Inputs(), True)
    leg = inputs.geo_leg()
    r = plan(inputs.scenario(), inputs.plan_params())
    name, body = downloads.autopilot_file(r, leg, ".plan", "set\nSOAR_ENABLE,0")
    d = json.loads(body)
    assert name == "robird-leg.plan" and d["fileType"] == "Plan"
    b = [it for it in d["mission"]["items"] if it["command"] == 16][-1]["params"]
    assert float(haversine_m(leg.home_lat_deg, leg.home_lon_deg, b[4], b[5])) == pytest.approx(300.0, rel=5e-3)
    assert b[6] == pytest.approx(50.0)
    name, body = downloads.autopilot_file(r, leg, ".param", "set\nSOAR_ENABLE,0")
    lines = body.decode().splitlines()
    assert "SOAR_ENABLE,0" not in lines, "a set's name cannot add a parameter line"
    assert any(line.startswith("SOAR_POLAR_K,") for line in lines)
    assert downloads.autopilot_file(r, leg, ".waypoints")[1].decode().startswith("QGC WPL 110\n")
    with pytest.raises(ValueError, match="leg on the map"):
        downloads.autopilot_file(r, None, ".waypoints")
    assert downloads.autopilot_file(r, None, ".param")[0] == "robird-leg.param"


def test_a_leg_whose_crosswind_cannot_be_held_is_not_exported():
    """As ``robird plan --export`` refuses it: a crosswind at or above the flight's slowest airspeed."""
    import dataclasses

    from model.planning.planner import plan
    from model.planning.wind import crosswind_report

    inputs = G.on_map(Inputs(), True)
    inputs = dataclasses.replace(inputs, leg=dataclasses.replace(inputs.leg, wind_by_direction=True,
                                                                 wind_speed_m_s=4.0, wind_from_deg=165.0))
    leg, r = inputs.geo_leg(), plan(inputs.scenario(), inputs.plan_params())
    cross = crosswind_report(r, G.wind_of(inputs), inputs.leg.heading_deg)
    assert cross.possible
    assert downloads.autopilot_file(r, leg, ".plan", crosswind=cross)[0] == "robird-leg.plan"
    held_not = dataclasses.replace(cross, possible=False, warnings=("The crosswind of 12.0 m/s is at or above ...",))
    for ext in (".plan", ".waypoints", ".param"):
        with pytest.raises(ValueError, match=r"wind speed: The crosswind of 12\.0 m/s.*nothing exported"):
            downloads.autopilot_file(r, leg, ext, crosswind=held_not)
