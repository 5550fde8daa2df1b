"""Issues 11 and 13 in a real headless Chromium: the findings badge of a set with findings and of one
without, the minimum altitude (refused above A or B, drawn as the floor), the leg on the map (the map
draws its track and points without internet), the wind by direction with the crab in the warnings,
the three autopilot exports read back, and the leg kept across a reload.

One tab for the module (the session's server and browser are shared with the other browser tests).
"""

from __future__ import annotations

import json
import math
import re

import pytest

from browser_helpers import (choose, dismiss_all, download, gui_input, node_visible, reload_tab,
                             save_current_screenshot, type_value, wait_text, wait_until)

pytestmark = pytest.mark.browser


def _control_tab(page, name: str) -> None:
    page.get_by_role("tab", name=name, exact=True).first.click()


def test_findings_badge_with_and_without_findings(tab):
    """seed-2018 (the test server's start) has findings; the default set (calibrated) has none."""
    from model.flight.presets import DEFAULT_PRESET

    page, s = tab.page, tab.session
    tab.settle()
    r = s.frame.result
    assert s.inputs.coef_set == "seed-2018" and r.findings, "the seed's set is flagged by the checks"
    n = len(r.findings)
    wait_text(page, rf"\b{n} findings?\b")
    for f in r.findings:
        wait_text(page, re.escape(f.message[:60]))
    assert "drag-negative" in {f.code for f in r.findings}
    _control_tab(page, "Model")
    choose(page, "Coefficient set", DEFAULT_PRESET)
    wait_until(lambda: s.inputs.coef_set == DEFAULT_PRESET, what="the default set")
    tab.settle()
    assert s.frame.result.findings == []
    wait_text(page, r"physical checks passed")
    assert "of the physical checks</b>" not in tab.app.panels.findings.content


def test_min_altitude_is_checked_planned_and_drawn(tab):
    page, s = tab.page, tab.session
    _control_tab(page, "Plan")
    assert not node_visible(page, "/plan/floor"), "no floor line at 0 m"
    type_value(page, "Min. altitude [m]", "45")  # above A (20 m): refused, named, not planned
    wait_text(page, r"Min\. altitude \[m\]: 45 m is above A or B \(20 m\)")
    assert s.inputs.min_altitude_m == 0.0
    wait_until(lambda: float(gui_input(page, "Min. altitude [m]").input_value()) == 0.0, 10, "the box back at 0")
    type_value(page, "Min. altitude [m]", "12")
    wait_until(lambda: s.inputs.min_altitude_m == 12.0, what="min altitude taken")
    tab.settle()
    r = s.frame.result
    assert r.scenario.min_altitude_m == 12.0
    for c in r.candidates:
        if c.ok and c.trajectory is not None:
            assert c.trajectory.h_m.min() >= 12.0 - 1e-6
    wait_until(lambda: node_visible(page, "/plan/floor"), 10, "the floor line")
    type_value(page, "Min. arrival airspeed [m/s] (0: none)", "9")
    wait_until(lambda: s.inputs.min_arrival_m_s == 9.0, what="min arrival taken")
    tab.settle()
    assert s.frame.result.scenario.min_arrival_airspeed_m_s == 9.0
    type_value(page, "Min. arrival airspeed [m/s] (0: none)", "0")
    type_value(page, "Min. altitude [m]", "0")
    wait_until(lambda: s.inputs.min_altitude_m == 0.0 and s.inputs.min_arrival_m_s == 0.0, what="constraints off")
    tab.settle()
    wait_until(lambda: not node_visible(page, "/plan/floor"), 10, "the floor line gone")
    assert s.frame.result.scenario.min_arrival_airspeed_m_s is None


JS_MAP = """
() => {
    for (const gd of document.querySelectorAll('.js-plotly-plot')) {
        if (!gd.data || !gd.data.some(t => t.type === 'scattermap')) continue;
        const sub = gd._fullLayout.map && gd._fullLayout.map._subplot;
        const style = sub && sub.map && sub.map.getStyle && sub.map.getStyle();
        return {types: gd._fullData.map(t => t.type), names: gd._fullData.map(t => t.name),
                points: gd._fullData.map(t => (t.lat && t.lat.length) || 0),
                layers: style ? style.layers.map(l => l.id) : [],
                canvas: !!gd.querySelector('canvas'), visible: gd.getBoundingClientRect().height > 50,
                style: gd.layout.map && gd.layout.map.style};
    }
    return null;
}
"""


def test_leg_on_the_map_wind_crab_and_exports(tab, tmp_path, shots):
    from model.planning.geo import haversine_m, initial_bearing_deg

    page, s = tab.page, tab.session
    _control_tab(page, "Leg")
    page.get_by_text("Place the leg on the map").click()
    wait_until(lambda: s.inputs.leg.on_map, what="leg on the map")
    tab.settle()
    leg = s.frame.leg
    assert leg is not None and leg.distance_m == pytest.approx(300.0, abs=1e-3)
    wait_text(page, r"300\.0 m at bearing 75\.00 deg")
    # the plot panel's map: the track and the points are in the figure whatever the tiles do
    page.get_by_role("tab", name="Map", exact=True).last.click()
    m = wait_until(lambda: page.evaluate(JS_MAP), 30, "the leg map")
    wait_until(lambda: (page.evaluate(JS_MAP) or {}).get("canvas"), 30, "the map's canvas")
    m = page.evaluate(JS_MAP)
    assert m["style"] == "open-street-map" and m["visible"]
    assert {"track A-B", "points"} <= set(m["names"]) and ("climb" in m["names"] or "glide" in m["names"])
    assert all(t == "scattermap" for t in m["types"]) and max(m["points"]) > 10
    # the traces are map layers of their own (drawn from the figure's data, not from the tile server)
    assert sum(1 for name in m["layers"] if "scatter" in name.lower() or "plotly-trace" in name.lower()) >= 3, m["layers"]
    # B by latitude: the heading and the distance follow
    type_value(page, "B latitude [deg]", "52.2752")
    wait_until(lambda: s.inputs.leg.goal_lat_deg == 52.2752, what="B latitude taken")
    tab.settle()
    leg = s.frame.leg
    d = float(haversine_m(leg.home_lat_deg, leg.home_lon_deg, 52.2752, leg.goal_lon_deg))
    assert s.inputs.goal_m[0] == pytest.approx(d, rel=5e-3)
    assert float(gui_input(page, "B x [m]").input_value()) == pytest.approx(s.inputs.goal_m[0], abs=0.01)
    assert s.inputs.leg.heading_deg == pytest.approx(
        float(initial_bearing_deg(leg.home_lat_deg, leg.home_lon_deg, 52.2752, leg.goal_lon_deg)), abs=0.5)
    # B's altitude above mean sea level: the plane keeps it above home
    choose(page, "B altitude is", "above mean sea level")
    wait_until(lambda: float(gui_input(page, "B altitude in that reference [m]").input_value()) == 84.0, 10,
               "B altitude shown AMSL")
    type_value(page, "B altitude in that reference [m]", "90")
    wait_until(lambda: s.inputs.goal_m[1] == pytest.approx(56.0), what="B 56 m above home")
    # the wind by direction: the along-track part is planned, the crab reported
    page.get_by_text("Wind by speed and direction").click()
    type_value(page, "Wind speed [m/s]", "4")
    type_value(page, "Wind from [deg, true]", "0")
    wait_until(lambda: s.inputs.leg.wind_by_direction and s.inputs.leg.wind_speed_m_s == 4.0
               and s.inputs.leg.wind_from_deg == 0.0, what="wind by direction")
    tab.settle()
    hdg = math.radians(s.inputs.leg.heading_deg)
    assert s.frame.result.params.wind.x_m_s == pytest.approx(-4.0 * math.cos(hdg), abs=1e-9)  # from north
    assert s.frame.crosswind is not None and s.frame.crosswind.possible
    wait_text(page, r"crab at the best glide \([\d.]+ m/s\): [+-][\d.]+ deg")
    dismiss_all(page)
    save_current_screenshot(page, shots, "dashboard-leg-map.png")  # ROBIRD_UPDATE_SCREENSHOT=1 refreshes assets/
    # the exports, read back
    plan = json.loads(download(page, "Export QGroundControl plan (.plan)", tmp_path).read_text())
    assert plan["fileType"] == "Plan" and plan["mission"]["firmwareType"] == 3 and plan["mission"]["vehicleType"] == 1
    home = plan["mission"]["plannedHomePosition"]
    assert home[:2] == pytest.approx([leg.home_lat_deg, leg.home_lon_deg]) and home[2] == pytest.approx(34.0)
    wps = [it for it in plan["mission"]["items"] if it["command"] == 16]
    assert wps and wps[-1]["params"][4:7] == pytest.approx([52.2752, leg.goal_lon_deg, 56.0], abs=1e-6)
    wpl = download(page, "Export mission (.waypoints)", tmp_path).read_text().splitlines()
    assert wpl[0] == "QGC WPL 110" and len(wpl) == 1 + 1 + len(plan["mission"]["items"])
    param = download(page, "Export soaring parameters (.param)", tmp_path).read_text()
    values = dict(line.split(",") for line in param.splitlines() if line and not line.startswith("#"))
    assert {"SOAR_POLAR_K", "SOAR_POLAR_CD0", "SOAR_POLAR_B"} <= set(values) and float(values["SOAR_POLAR_K"]) > 0


def test_the_leg_and_constraints_come_back_after_a_reload(tab, dashboard):
    page, s = tab.page, tab.session
    _control_tab(page, "Plan")
    type_value(page, "Min. arrival airspeed [m/s] (0: none)", "7.5")
    wait_until(lambda: s.inputs.min_arrival_m_s == 7.5, what="min arrival")
    tab.settle()
    before = s.inputs
    wait_until(lambda: tab.app._stored and json.loads(tab.app._stored)["min_arrival_airspeed_m_s"] == 7.5, 20,
               "the scenario stored")
    t = reload_tab(tab, dashboard)
    # the stored scenario may come after the tab opened on the defaults (a busy page answers late)
    wait_until(lambda: t.session.inputs.leg.on_map, 30, "the stored scenario restored")
    t.settle()
    after = t.session.inputs
    assert after.leg.on_map and after.leg.wind_by_direction and after.leg.alt_ref == "amsl"
    assert after.leg.heading_deg == pytest.approx(before.leg.heading_deg)
    assert after.goal_m == before.goal_m and after.min_arrival_m_s == 7.5
    _control_tab(t.page, "Leg")
    wait_until(lambda: float(gui_input(t.page, "B latitude [deg]").input_value()) == pytest.approx(52.2752, abs=1e-6),
               20, "B latitude shown after the reload")
    assert t.session.frame.leg is not None and t.session.frame.error is None
    # leave the shared server's next tabs on the defaults
    t.page.evaluate("() => localStorage.clear()")
    tab.page, tab.app = t.page, t.app
