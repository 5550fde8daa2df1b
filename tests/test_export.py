"""Export to the autopilot: every written file re-read and checked against the plan it came from.

Positions are checked with a plain haversine on the mean Earth radius, written here (not the model's):
within 0.5 % of the plan's distances and bearings. Altitudes, item kinds and order, the ``.plan``
keys QGroundControl's file-format documentation lists, the ``.param`` values against a hand
calculation.
"""

import json
import math

import numpy as np
import pytest

from model.flight.presets import get_preset
from model.planning.geo import GeoLeg
from model.planning.ardupilot_mission import ardupilot_mission
from model.planning.planner import plan
from model.planning.scenario import Grid, Scenario
from model.studies.leg_map import make_leg_map_figure
from tests.test_soaring import hand_polar

HOME = (52.2733, 6.8750, 34.0)  # an airfield in Twente: lat, lon [deg], ground elevation [m AMSL]
R_MEAN = 6371008.8
SMALL = ["--pitches", "7", "--thrusts", "5"]

# MAV_CMD numbers, as MAVLink's common message set defines them
WAYPOINT, CHANGE_SPEED, AUX_FUNCTION = 16, 178, 218

# the keys QGroundControl's plan-file documentation lists
PLAN_KEYS = {"fileType", "version", "groundStation", "mission", "geoFence", "rallyPoints"}
MISSION_KEYS = {"version", "firmwareType", "globalPlanAltitudeMode", "vehicleType", "cruiseSpeed", "hoverSpeed",
                "items", "plannedHomePosition"}
SIMPLE_ITEM_KEYS = {"type", "autoContinue", "command", "doJumpId", "frame", "params"}


def haversine(lat1, lon1, lat2, lon2, r=R_MEAN):
    p1, p2, dp, dl = map(math.radians, (lat1, lat2, lat2 - lat1, lon2 - lon1))
    a = math.sin(dp / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2 * r * math.asin(math.sqrt(a))


def bearing(lat1, lon1, lat2, lon2):
    p1, p2, dl = map(math.radians, (lat1, lat2, lon2 - lon1))
    y = math.sin(dl) * math.cos(p2)
    x = math.cos(p1) * math.sin(p2) - math.sin(p1) * math.cos(p2) * math.cos(dl)
    return math.degrees(math.atan2(y, x)) % 360


def read_waypoints(path):
    lines = path.read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    rows = [line.split("\t") for line in lines[1:]]
    assert all(len(r) == 12 for r in rows)
    return [dict(index=int(r[0]), current=int(r[1]), frame=int(r[2]), command=int(r[3]),
                 params=[float(v) for v in r[4:11]], autocontinue=int(r[11])) for r in rows]


def read_param(path):
    values = {}
    for line in path.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, value = line.split(",")
            values[name] = float(value)
    return values


def planned_points(d):
    """The switch point and the arrival of the flown path, from ``robird plan --json --trajectories``."""
    tr = (d["refined"] or d["best"])["trajectory"]
    mode = np.array(tr["mode"])
    k = int(np.argmax(mode == 1)) if np.any(mode == 1) else mode.size
    return (tr["x_m"][k - 1], tr["h_m"][k - 1]) if k > 0 else None


@pytest.fixture
def exported(cli, tmp_path):
    files = {ext: tmp_path / f"leg{ext}" for ext in (".plan", ".waypoints", ".param")}
    argv = ["plan", "--start", "0", "20", "--goal", "300", "50", *SMALL, "--home", *map(str, HOME), "--heading", "75",
            "--json", "--trajectories"]
    for f in files.values():
        argv += ["--export", str(f)]
    code, out, err = cli(*argv)
    assert code == 0, err
    return json.loads(out), files


def test_the_plan_file_has_qgcs_keys_and_the_mission_in_order(exported):
    d, files = exported
    doc = json.loads(files[".plan"].read_text())
    assert set(doc) == PLAN_KEYS and doc["fileType"] == "Plan" and doc["version"] == 1
    m = doc["mission"]
    assert MISSION_KEYS <= set(m)
    assert (m["version"], m["firmwareType"], m["vehicleType"], m["globalPlanAltitudeMode"]) == (2, 3, 1, 1)
    assert m["plannedHomePosition"] == pytest.approx(list(HOME))
    assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2}
    assert doc["rallyPoints"] == {"points": [], "version": 2}
    items = m["items"]
    for n, it in enumerate(items, start=1):
        assert SIMPLE_ITEM_KEYS <= set(it) and it["type"] == "SimpleItem" and it["autoContinue"] is True
        assert it["doJumpId"] == n and len(it["params"]) == 7 and all(isinstance(p, (int, float)) for p in it["params"])
    # soaring off, climb airspeed, switch waypoint, soaring on (throttle cut), glide airspeed, B, soaring off
    assert [it["command"] for it in items] == [AUX_FUNCTION, CHANGE_SPEED, WAYPOINT, AUX_FUNCTION, CHANGE_SPEED,
                                               WAYPOINT, AUX_FUNCTION]
    aux = [it["params"][:2] for it in items if it["command"] == AUX_FUNCTION]
    assert aux == [[88, 0], [88, 1], [88, 0]]  # ArduPilot's SOARING aux function: LOW, MIDDLE, LOW
    speeds = [it["params"] for it in items if it["command"] == CHANGE_SPEED]
    assert all(p[0] == 0 and p[1] > 0 for p in speeds)  # airspeed type
    assert speeds[1][1] == pytest.approx(d["glide"]["airspeed_m_s"], rel=1e-9)
    wps = [it for it in items if it["command"] == WAYPOINT]
    assert all(w["frame"] == 3 and w["Altitude"] == w["params"][6] and w["AltitudeMode"] == 1 for w in wps)
    assert all(it["frame"] == 2 for it in items if it["command"] != WAYPOINT)


def test_the_plan_files_positions_and_altitudes_are_the_plans(exported):
    d, files = exported
    items = json.loads(files[".plan"].read_text())["mission"]["items"]
    wps = [it["params"] for it in items if it["command"] == WAYPOINT]
    x_s, h_s = planned_points(d)
    for (x, h), p in zip([(x_s, h_s), (300.0, 50.0)], wps):
        assert haversine(HOME[0], HOME[1], p[4], p[5]) == pytest.approx(x, rel=0.005)
        assert bearing(HOME[0], HOME[1], p[4], p[5]) == pytest.approx(75.0, rel=0.005)
        assert p[6] == pytest.approx(h, abs=1e-9)  # above home, frame 3
    leg = GeoLeg.from_heading(*HOME[:2], 75.0, 300.0, 20.0, 50.0, HOME[2])
    assert haversine(HOME[0], HOME[1], wps[1][4], wps[1][5], leg.radius_m) == pytest.approx(300.0, abs=1e-3)
    assert 0.0 < x_s < 300.0 and h_s > 50.0  # the climb overshoots B's altitude and glides down to it


def test_the_waypoints_file_is_the_same_mission(exported):
    d, files = exported
    rows = read_waypoints(files[".waypoints"])
    items = json.loads(files[".plan"].read_text())["mission"]["items"]
    home = rows[0]
    assert (home["index"], home["current"], home["frame"], home["command"]) == (0, 1, 0, WAYPOINT)
    assert home["params"][4:] == pytest.approx(list(HOME))  # home's altitude is AMSL (frame 0)
    assert [r["index"] for r in rows] == list(range(len(items) + 1))
    for r, it in zip(rows[1:], items):
        assert (r["command"], r["frame"], r["current"], r["autocontinue"]) == (it["command"], it["frame"], 0, 1)
        assert r["params"][:4] == pytest.approx(it["params"][:4], abs=1e-7)
        assert r["params"][4:6] == pytest.approx(it["params"][4:6], abs=1e-8)  # 8 decimals: about a millimetre
        assert r["params"][6] == pytest.approx(it["params"][6], abs=1e-6)
    b = [r for r in rows if r["command"] == WAYPOINT][-1]["params"]
    assert haversine(HOME[0], HOME[1], b[4], b[5]) == pytest.approx(300.0, rel=0.005)


def test_the_param_file_is_the_hand_calculation(exported):
    d, files = exported
    values = read_param(files[".param"])
    K, cd0, b = hand_polar(get_preset("seed-2018"))
    assert values["SOAR_ENABLE"] == 1
    assert values["SOAR_POLAR_K"] == pytest.approx(K, abs=1e-4)
    assert values["SOAR_POLAR_CD0"] == pytest.approx(cd0, abs=1e-6)
    assert values["SOAR_POLAR_B"] == pytest.approx(b, abs=1e-6)
    x_s, h_s = planned_points(d)
    # the throttle band: cut at the switch altitude, not restarted above B
    assert values["SOAR_ALT_CUTOFF"] == pytest.approx(h_s, abs=0.05)
    assert values["SOAR_ALT_MIN"] < 50.0
    assert d["soaring_polar"]["SOAR_POLAR_B"] == pytest.approx(b, rel=1e-6)


def test_the_report_prints_the_polars_agreement_and_the_files(cli, tmp_path):
    f = tmp_path / "leg.param"
    code, out, _ = cli("plan", *SMALL, "--home", "52.2733", "6.875", "--heading", "75", "--export", str(f))
    assert code == 0
    assert "ArduPilot's sink rate against the model's" in out and "max |difference|" in out
    assert f"wrote {f}" in out and "leg: A 52.273300 N" in out


def test_a_glide_only_leg_exports_without_a_climb(cli, tmp_path):
    f = tmp_path / "down.waypoints"
    code, out, err = cli("plan", "--start", "0", "60", "--goal", "300", "10", *SMALL, "--home", "52.2733", "6.875",
                       "--heading", "200", "--export", str(f))
    assert code == 0, err
    assert "glide-only" in out
    rows = read_waypoints(f)
    assert [r["command"] for r in rows[1:]] == [AUX_FUNCTION, AUX_FUNCTION, CHANGE_SPEED, WAYPOINT, AUX_FUNCTION]
    b = rows[4]["params"]
    assert haversine(52.2733, 6.875, b[4], b[5]) == pytest.approx(300.0, rel=0.005)
    assert bearing(52.2733, 6.875, b[4], b[5]) == pytest.approx(200.0, rel=0.005) and b[6] == 10.0


def test_goal_by_position_and_altitudes_above_sea_level(cli, tmp_path):
    f = tmp_path / "geo.plan"
    goal = GeoLeg.from_heading(52.2733, 6.875, 130.0, 400.0, 0.0, 0.0)
    code, out, err = cli("plan", *SMALL, "--home", "52.2733", "6.875", "34", "--alt-ref", "amsl", "--start", "0", "54",
                         "--goal-geo", f"{goal.goal_lat_deg:.9f}", f"{goal.goal_lon_deg:.9f}", "84", "--export", str(f),
                         "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["leg"]["start_alt_m"] == pytest.approx(20.0) and d["leg"]["goal_alt_m"] == pytest.approx(50.0)
    assert d["leg"]["distance_m"] == pytest.approx(400.0, abs=1e-3)
    wps = [it for it in json.loads(f.read_text())["mission"]["items"] if it["command"] == WAYPOINT]
    assert wps[-1]["params"][6] == pytest.approx(50.0)  # stored above home


def test_the_mission_follows_the_wind_by_direction(cli, tmp_path):
    f = tmp_path / "wind.plan"
    code, out, err = cli("plan", *SMALL, "--home", "52.2733", "6.875", "--heading", "75", "--wind-speed", "4",
                         "--wind-from", "255", "--export", str(f), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["crosswind"]["along_m_s"] == pytest.approx(4.0) and d["crosswind"]["cross_m_s"] == pytest.approx(0.0, abs=1e-12)
    code, out2, _ = cli("plan", *SMALL, "--wind", "4", "0", "--json")
    assert json.loads(out2)["best"]["energy_J"] == pytest.approx(d["best"]["energy_J"], rel=1e-12)


def test_the_map_figure_draws_the_track_and_the_points():
    leg = GeoLeg.from_heading(*HOME[:2], 75.0, 300.0, 20.0, 50.0, HOME[2])
    result = plan(leg.scenario(Scenario(grid=Grid(n_pitch=7, n_thrust=5))))
    mission = ardupilot_mission(result, leg)
    fig = make_leg_map_figure(leg, result)
    assert {t.type for t in fig.data} == {"scattermap"}
    assert fig.layout.map.style == "open-street-map"
    names = [t.name for t in fig.data]
    assert names == ["track A-B", "climb", "glide", "points"]
    pts = fig.data[-1]
    wps = mission.waypoints()
    assert list(pts.text) == ["A (home)", "switch to glide", "B"]
    for i, wp in zip((1, 2), wps):
        assert (pts.lat[i], pts.lon[i]) == pytest.approx((wp.params[4], wp.params[5]), abs=1e-12)
    lat, lon = np.concatenate([fig.data[1].lat, fig.data[2].lat]), np.concatenate([fig.data[1].lon, fig.data[2].lon])
    assert lat.min() >= HOME[0] - 1e-9 and lat.max() <= wps[-1].params[4] + 1e-9
    assert lon.min() >= HOME[1] - 1e-9 and lon.max() <= wps[-1].params[5] + 1e-9


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--home", "95", "6.875", "--heading", "75"], "--home: latitude must lie within [-90, 90]"),
        (["--home", "52", "186", "--heading", "75"], "--home: longitude must lie within [-180, 180]"),
        (["--home", "52", "6.875", "--heading", "75", "--export", "leg.kml"], "--export: unknown file extension"),
        (["--export", "leg.plan"], "--export: needs --home"),
        (["--home", "52", "6.875", "--heading", "0", "--wind-speed", "30", "--wind-from", "90"], "--wind-speed"),
        (["--home", "52", "6.875", "--heading", "75", "--wind-speed", "5"], "--wind-from"),
        (["--wind-speed", "5", "--wind-from", "90"], "--wind-from: needs the track"),
        (["--wind-speed", "5", "--wind-from", "90", "--heading", "3", "--wind", "2", "0"], "--wind-speed"),
        (["--home", "52"], "--home"),
        (["--home", "52", "6.875"], "--home: needs --heading"),
        (["--goal-geo", "52", "6.9", "50"], "--goal-geo: needs --home"),
        (["--home", "52", "6.875", "--goal-geo", "52", "6.875", "50"], "--goal-geo: B is at home"),
        (["--home", "52", "6.875", "--goal-geo", "97", "6.9", "50"], "--goal-geo: latitude must lie"),
        (["--home", "52", "6.875", "--heading", "75", "--goal", "0", "50"], "--goal: the leg must be longer than 0"),
        (["--home", "52", "6.875", "--heading", "75", "--alt-ref", "amsl"], "--alt-ref"),
        (["--home", "52", "6.875", "--heading", "75", "--goal-geo", "52", "6.9", "50"], "not allowed"),
        (["--home", "52", "6.875", "--heading", "75", "--goal", "100", "500", "--export", "x.plan"], "--export"),
        (["--home", "52", "6.875", "--heading", "75", "--export", "no/such/folder/x.plan"],
         "--export no/such/folder/x.plan: folder"),
        (["--home", "52", "6.875", "--heading", "75", "--export", "/proc/x.plan"], "--export /proc/x.plan: cannot write"),
    ],
)
def test_bad_leg_arguments_give_one_line(cli, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli("plan", *SMALL, *argv)
    assert code not in (0, None)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0] and "Traceback" not in err
    assert not list(tmp_path.iterdir())  # nothing written
