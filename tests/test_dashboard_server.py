"""The dashboard server without a browser: raw websocket messages with values the browser would never
send are refused on the server, a closing tab cancels its plan, every plan is time-bounded; the
limits table, the scenario document, the downloads and the text panels.

The raw client speaks viser's wire format itself (msgpack in; zstd-compressed msgpack out), builds its
messages with viser's own message classes, and answers nothing else (no localStorage reply, no
rendering): what a script or a hostile page could send.
"""

from __future__ import annotations

import dataclasses
import json
import math
import threading
import time

import msgspec
import numpy as np
import pytest
import zstandard
from polling import wait_until

from model.flight.checks import Finding
from model.flight.params import Params, params_from_dict
from model.planning.planner import PlanCancelled, Scenario, plan

from dashboard import downloads
from dashboard import panels as P
from dashboard import persist
from dashboard.limits import LIMITS, MAX_GRID, MAX_REACH_CELLS, Limit, coefficient_limit
from dashboard.reach import DEFAULT_REACH_CELLS_DASHBOARD
from dashboard.session import Inputs, Session

websockets_sync = pytest.importorskip("websockets.sync.client")


# --------------------------------------------------------------------------------------------------
# a raw viser client


class RawClient:
    """A websocket client that speaks viser's protocol and records every message it receives."""

    def __init__(self, url: str):
        import viser
        from viser import _messages

        self._m = _messages
        self.ws = websockets_sync.connect(url.replace("http://", "ws://"), subprotocols=[f"viser-v{viser.__version__}"],
                                          max_size=None, open_timeout=20)
        self.messages: list[dict] = []
        self._lock = threading.Lock()
        self._stop = False
        self._dctx = zstandard.ZstdDecompressor()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()
        self.send(_messages.ViewerCameraMessage(
            wxyz=(1.0, 0.0, 0.0, 0.0), position=(150.0, -600.0, 40.0), fov=0.7, near=0.5, far=20000.0,
            image_height=720, image_width=1280, look_at=(150.0, 0.0, 40.0), up_direction=(0.0, 0.0, 1.0)))

    def _read(self) -> None:
        while not self._stop:
            try:
                raw = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return
            if not isinstance(raw, bytes) or len(raw) < 16:
                continue
            n_in = int.from_bytes(raw[:8], "little")
            n_c = int.from_bytes(raw[8:16], "little")
            body = msgspec.msgpack.decode(self._dctx.decompress(raw[16:16 + n_c], max_output_size=n_in))
            with self._lock:
                self.messages.extend(body.get("messages", []))

    def send(self, message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set_value(self, uuid: str, value) -> None:
        self.send(self._m.GuiUpdateMessage(uuid=uuid, updates={"value": value}))

    def control(self, label: str) -> dict:
        """The creation message of the GUI control labelled ``label``."""
        def find():
            with self._lock:
                return next((m for m in self.messages if isinstance(m.get("props"), dict)
                             and m["props"].get("label") == label and "value" in m), None)
        return wait_until(find, 30, f"control {label!r}")

    def notifications(self) -> list[dict]:
        with self._lock:
            return [m["props"] for m in self.messages if m.get("type") == "NotificationShowMessage"]

    def close(self) -> None:
        self._stop = True
        self.ws.close()


@pytest.fixture(scope="module")
def server():
    from dashboard.app import DashboardApp

    app = DashboardApp(host="127.0.0.1", port=0, environment_map=False, logs=[])
    yield app
    app.stop()


def _connect(server) -> tuple[RawClient, object]:
    before = set(server.clients)
    c = RawClient(server.url)
    new = wait_until(lambda: set(server.clients) - before, 30, "the raw client's tab")
    tab = server.clients[max(new)]
    wait_until(lambda: tab.panels is not None and tab.session.frame is not None, 30, "first plan")
    assert tab.session.wait_idle(60)
    return c, tab


@pytest.fixture()
def raw(server):
    c, tab = _connect(server)
    yield c, tab
    c.close()


def _refused(client: RawClient, label: str) -> dict:
    return wait_until(lambda: next((n for n in client.notifications() if n["title"] == "Input refused"
                                    and label in n["body"]), None), 20, f"refusal of {label}")


def test_a_400_x_400_grid_from_a_raw_message_is_refused(raw):
    client, tab = raw
    s = tab.session
    v, n_pitch = s.version, s.inputs.n_pitch
    uuid = client.control(LIMITS["n_pitch"].label)["uuid"]
    client.set_value(uuid, 400)
    note = _refused(client, "Grid pitches")
    assert f"{MAX_GRID[0]}" in note["body"] and "400" in note["body"]
    time.sleep(0.3)
    assert s.inputs.n_pitch == n_pitch and s.version == v, "nothing reached the planner"
    assert tab.panels.n_pitch.value == n_pitch, "the control shows the value in use again"
    assert "Grid pitches" in tab.panels.warnings_md.content  # and the refusal stays in the warnings
    # a value inside the limits still plans
    client.set_value(uuid, 11)
    wait_until(lambda: s.inputs.n_pitch == 11, what="a good grid")
    assert s.wait_idle(60) and s.frame.result.scenario.grid.n_pitch == 11


@pytest.mark.parametrize("label, value", [
    (LIMITS["mass_kg"].label, 1e300),
    (LIMITS["tol_m"].label, -1.0),
    (LIMITS["goal_h"].label, -50.0),
    (LIMITS["wind_x"].label, float("inf")),
    (LIMITS["airspeed_m_s"].label, float("nan")),
    (LIMITS["min_altitude_m"].label, -5.0),
    (LIMITS["min_arrival_m_s"].label, 100.0),
    (LIMITS["home_lat_deg"].label, 95.0),
    (LIMITS["home_alt_amsl_m"].label, 1e6),
    (LIMITS["heading_deg"].label, float("nan")),
    (LIMITS["goal_lat_deg"].label, 200.0),
    (LIMITS["goal_alt_m"].label, -1e5),
    (LIMITS["wind_speed_m_s"].label, 1e9),
    (LIMITS["wind_from_deg"].label, -10.0),
])
def test_out_of_range_numbers_are_refused_whatever_the_control(raw, label, value):
    client, tab = raw
    s = tab.session
    before = s.inputs
    client.set_value(client.control(label)["uuid"], value)
    _refused(client, label)
    time.sleep(0.2)
    assert s.inputs == before


def test_a_coefficient_of_1e300_is_refused_not_planned(raw):
    client, tab = raw
    s = tab.session
    before = s.inputs.params
    label = tab.panels.coef["climb"].sliders["Cd2"].label
    client.set_value(client.control(label)["uuid"], 1e300)
    _refused(client, "Cd2 (climb)")
    time.sleep(0.2)
    assert s.inputs.params == before


def test_a_value_beyond_the_slider_but_plausible_is_kept_and_the_slider_widens(raw):
    client, tab = raw
    s = tab.session
    uuid = client.control(LIMITS["cubic_a2_W"].label)["uuid"]
    client.set_value(uuid, -400.0)
    wait_until(lambda: s.inputs.cubic_a2_W == -400.0, what="cubic coefficient kept")
    assert tab.panels.cubic_a2.min <= -400.0, "the slider shows the value instead of clamping it"
    assert s.wait_idle(60) and s.frame.result.scenario.cubic_a2_W == -400.0


def test_a_dropdown_value_not_among_its_options_is_refused(raw):
    client, tab = raw
    s = tab.session
    client.set_value(client.control("Power model")["uuid"], "nuclear")
    _refused(client, "Power model")
    assert s.inputs.power in ("linear", "quadratic", "cubic")
    client.set_value(client.control("Coefficient set")["uuid"], "<img src=x onerror=alert(1)>")
    note = _refused(client, "Coefficient set")
    assert "<img" in note["body"]  # notifications are plain text in viser, markdown is not:
    assert "<img" not in tab.panels.warnings_md.content and "&lt;img" in tab.panels.warnings_md.content


def test_an_exception_in_a_callback_becomes_a_notification(raw, monkeypatch):
    import dashboard.app as dash_app

    client, tab = raw

    def boom(content, name=None):
        raise OverflowError("cannot convert float infinity to integer")

    monkeypatch.setattr(dash_app, "load_log", boom)
    tab._guard("Upload", lambda: tab.upload("tiny.csv", b"time_s\n0\n"))
    wait_until(lambda: any(n["title"] == "Log rejected" and "infinity" in n["body"] for n in client.notifications()),
               20, "the loader's OverflowError as a notification")
    assert "Log rejected" in tab.panels.log_status.content
    tab._guard("Something", lambda: {}["missing"])
    wait_until(lambda: any(n["title"] == "Something failed" and "KeyError" in n["body"]
                           for n in client.notifications()), 20, "any exception as a notification")


def test_file_names_are_escaped_wherever_they_are_shown(raw):
    client, tab = raw
    name = "<img src=x onerror=alert(1)>glide.csv"
    tab.upload(name, b"time_s,ground_speed_m_s\n0,twelve\n")
    status = tab.panels.log_status.content
    assert "Log rejected" in status and "<img" not in status and "&lt;img" in status
    tab.upload(name, b"x" * (tab_max_upload() + 1))
    assert "<img" not in tab.panels.log_status.content


def tab_max_upload() -> int:
    from dashboard.session import MAX_UPLOAD_BYTES

    return MAX_UPLOAD_BYTES


def test_closing_the_tab_cancels_its_plan(server):
    """A plan that would never end stops at the planner's next check once its tab closes."""
    client, tab = _connect(server)
    s = tab.session
    seen = {"asked": 0, "stopped": False}

    def endless(scenario, params, refine=True, should_stop=None, **kw):
        while True:  # a plan of absurd coefficients, as far as the session can tell
            seen["asked"] += 1
            if should_stop():
                seen["stopped"] = True
                raise PlanCancelled("stopped")
            time.sleep(0.01)

    s._plan = endless
    client.set_value(client.control(LIMITS["goal_x"].label)["uuid"], 280.0)
    wait_until(lambda: seen["asked"] > 3, 20, "the endless plan running")
    t0 = time.monotonic()
    client.close()
    wait_until(lambda: not s._worker.is_alive(), 10, "the worker ends after the tab closed")
    assert seen["stopped"] and time.monotonic() - t0 < 10


def test_reach_cells_from_a_raw_message_are_refused(raw):
    """The reach map's size is held to ``reach_nx`` / ``reach_nh`` (dashboard.limits) like every input."""
    client, tab = raw
    for key, value in (("reach_nx", 500), ("reach_nh", 2.5), ("reach_nx", float("nan"))):
        label = LIMITS[key].label
        client.set_value(client.control(label)["uuid"], value)
        _refused(client, label)
    assert tab._reach_cells == list(DEFAULT_REACH_CELLS_DASHBOARD)
    assert MAX_REACH_CELLS[0] * MAX_REACH_CELLS[1] <= 1200 and LIMITS["reach_nx"].hi == MAX_REACH_CELLS[0]


def test_the_reach_map_runs_beside_planning_and_stops_when_the_inputs_change(raw):
    """Switched on over the wire, the map runs on its own thread: the tab re-plans meanwhile, a new input
    stops the map at its next block, and once the inputs rest the map starts again for them."""
    client, tab = raw
    s, runner = tab.session, tab.reach
    seen = {"calls": [], "stopped": 0}

    def slow_map(scenario, params, should_stop=None, progress=None, cells=(1, 1), **kw):
        seen["calls"].append(scenario.start_m)
        for k in range(400):  # 40 s unless stopped: a map far bigger than the planner's work
            if should_stop():
                seen["stopped"] += 1
                return None
            progress(k, 400)
            time.sleep(0.1)
        raise AssertionError("the map was never stopped")

    runner._reach_fn = slow_map
    client.set_value(client.control("Map the reach from A")["uuid"], True)
    wait_until(lambda: len(seen["calls"]) == 1 and runner.running is not None, 20, "the map running")
    wait_until(lambda: tab.reach_progress.visible and tab.reach_progress.value > 0, 10, "progress shown")
    assert seen["calls"][0] == s.inputs.start_m
    t0 = time.monotonic()
    client.set_value(client.control(LIMITS["start_h"].label)["uuid"], 24.0)
    wait_until(lambda: s.inputs.start_m == (0.0, 24.0), 10, "the new start")
    wait_until(lambda: seen["stopped"] == 1, 10, "the map stopped by the new input")
    stop_s = time.monotonic() - t0
    assert s.wait_idle(30), "re-planning went on while the map ran"
    assert s.frame.result.scenario.start_m == (0.0, 24.0)
    wait_until(lambda: len(seen["calls"]) == 2, 20, "the map started again for the rested inputs")
    assert seen["calls"][1] == (0.0, 24.0)
    # B inside the map moves only its marker: no new map
    client.set_value(client.control(LIMITS["goal_x"].label)["uuid"], 310.0)
    wait_until(lambda: s.inputs.goal_m[0] == 310.0, 10, "the new goal")
    assert s.wait_idle(30)
    time.sleep(0.3)
    assert len(seen["calls"]) == 2 and runner.running is not None
    client.set_value(client.control("Map the reach from A")["uuid"], False)
    wait_until(lambda: seen["stopped"] == 2 and not runner.busy(), 10, "switched off: stopped")
    print(f"\nreach map stopped {stop_s * 1e3:.0f} ms after the new input reached the server")


def test_every_plan_is_time_bounded():
    """A plan running past the session's time limit is stopped and said, and the session keeps going."""

    class View:
        notes: list = []

        def render(self, frame):
            self.frame = frame

        def render_details(self, frame):
            pass

        def notify(self, *a, **k):
            self.notes.append(a)

    def endless(scenario, params, refine=True, should_stop=None):
        while not should_stop():
            time.sleep(0.005)
        raise PlanCancelled("stopped")

    view = View()
    s = Session(view, inputs=Inputs(), planner=endless, plan_time_limit_s=0.3, refiner=None)
    try:
        t0 = time.monotonic()
        assert s.wait_idle(10)
        assert time.monotonic() - t0 < 5
        assert "longer than" in view.frame.error and view.frame.result is None
        s._plan = lambda scenario, params, refine=True: plan(scenario, params, refine=refine, trajectories=False)
        s.update(goal_m=(250.0, 50.0))
        assert s.wait_idle(30) and view.frame.error is None and view.frame.result.best is not None
    finally:
        s.close()


# --------------------------------------------------------------------------------------------------
# limits


def test_limits_keep_refuse_and_name_the_control():
    lim = LIMITS["cubic_a2_W"]
    assert lim.check(-400) == -400.0  # beyond the slider, inside the hard bounds: kept
    for bad in (-1e6, float("nan"), float("inf"), "abc", None, [1]):
        with pytest.raises(ValueError, match=r"Cubic throttle\^2"):
            lim.check(bad)
    grid = LIMITS["n_pitch"]
    assert grid.check(21) == 21 and isinstance(grid.check(21.0), int)
    with pytest.raises(ValueError, match="whole number"):
        grid.check(21.5)
    with pytest.raises(ValueError, match="outside 3 .. 61"):
        grid.check(400)
    w = Limit("x", 0.0, 1.0, 0.1, hard_lo=-5.0, hard_hi=5.0).widened(3.0)
    assert (w.lo, w.hi, w.bounds) == (0.0, 3.0, (-5.0, 5.0))


def test_coefficient_limits_follow_the_set_and_stay_physical():
    p = Params()
    for mode in ("glide", "climb"):
        for name in ("CL1", "Cd1", "CdL"):
            v = getattr(p.aero(mode), name)
            lim = coefficient_limit(mode, name, v)
            assert lim.lo <= v <= lim.hi and lim.bounds[0] <= lim.lo and lim.bounds[1] >= lim.hi
            assert lim.check(v) == v
            with pytest.raises(ValueError):
                lim.check(1e300)
    assert coefficient_limit("climb", "CdL", 25.0).bounds[0] == 0.0  # never negative


# --------------------------------------------------------------------------------------------------
# the scenario document


def test_scenario_round_trip_keeps_overrides(tmp_path):
    base = Inputs()
    p = base.params.with_aero("climb", dataclasses.replace(base.params.climb, CL1=base.params.climb.CL1 * 1.3))
    inputs = dataclasses.replace(base, start_m=(10.0, 25.0), goal_m=(400.0, 60.0), power="cubic", cubic_a2_W=-12.0,
                                 n_pitch=15, params=p, show_all=False)
    text = persist.scenario_json(inputs)
    back, name, extra = persist.scenario_from_json(text, Inputs(), {base.coef_set: base.params}, "f.json")
    assert extra is None and name == base.coef_set
    for f in ("start_m", "goal_m", "power", "cubic_a2_W", "n_pitch", "show_all", "params", "coef_set"):
        assert getattr(back, f) == getattr(inputs, f), f
    # an unknown set comes along as a set of its own
    other, name2, extra2 = persist.scenario_from_json(text, Inputs(), {}, "f.json")
    assert name2 == f"scenario: {base.coef_set}" and extra2 == p and other.coef_set == name2


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.update(format="x"), "not a dashboard scenario"),
    (lambda d: d.update(n_pitch=400), "n_pitch"),
    (lambda d: d.update(goal_m=[1e9, 0]), "goal_m"),
    (lambda d: d.update(power="nuclear"), "power"),
    (lambda d: d["params"]["climb"].update(CL1="big"), "params"),
    (lambda d: d.update(coefficient_set="x" * 500), "coefficient_set"),
])
def test_bad_scenarios_are_refused_with_the_field(mutate, match):
    d = persist.scenario_to_dict(Inputs())
    mutate(d)
    with pytest.raises(ValueError, match=match):
        persist.scenario_from_json(json.dumps(d), Inputs(), {}, "bad.json")
    with pytest.raises(ValueError, match="larger than a scenario"):
        persist.scenario_from_json(b" " * (persist.MAX_SCENARIO_BYTES + 1), Inputs(), {}, "big.json")
    with pytest.raises(ValueError, match="not valid JSON"):
        persist.scenario_from_json("[" * 50000, Inputs(), {}, "deep.json")


# --------------------------------------------------------------------------------------------------
# downloads


@pytest.fixture(scope="module")
def result():
    return plan(Scenario(), Params())


def test_downloads_read_back(result):
    name, body = downloads.plan_json(result, "seed-2018")
    d = json.loads(body)
    assert name.endswith(".json") and d["best"]["energy_J"] == pytest.approx(result.best.energy_J)
    assert d["refined"]["trajectory"]["t_s"][-1] > 0 and d["scenario"]["goal_m"] == [300.0, 50.0]
    assert params_from_dict(d["params"]) == result.params
    name, body = downloads.path_csv(result)
    rows = body.decode().splitlines()
    head = rows[0].split(",")
    assert head[:3] == ["t_s", "x_m", "h_m"] and len(rows) > 20
    last = dict(zip(head, rows[-1].split(",")))
    assert float(last["x_m"]) == pytest.approx(result.scenario.goal_m[0], abs=0.5)
    assert float(last["h_m"]) - result.scenario.goal_m[1] == pytest.approx(0.05, abs=0.06)  # within the tolerance
    name, body = downloads.params_file(result.params, "fit: <x> (glide)")
    assert name == "fit-x-glide.json" and params_from_dict(json.loads(body)) == result.params
    with pytest.raises(ValueError, match="no sensitivity study"):
        downloads.study_csv(None)


# --------------------------------------------------------------------------------------------------
# text panels


def test_findings_badge_counts_and_escapes(result):
    assert "checks passed" in P.format_badge(dataclasses.replace(result, findings=[]))
    r = dataclasses.replace(result, findings=[Finding("climb", "drag-negative", "Cd < 0 at <pitch> 0.3"),
                                              Finding(None, "optimum-on-grid-edge", "the optimum sits on the edge")])
    assert "2 findings" in P.format_badge(r)
    listed = P.format_findings(r)
    assert "drag-negative" in listed and "&lt;pitch&gt;" in listed and "<pitch>" not in listed
    assert "the optimum sits on the edge" in listed and "<b>plan</b>" in listed
    assert "1 finding<" in P.format_badge(dataclasses.replace(result, findings=r.findings[:1]))
    assert P.format_findings(dataclasses.replace(result, findings=[])) == ""


def test_mission_summary_text_comes_from_the_studies(result):
    from dashboard.studies import summarize

    row = summarize(result)
    text = P.format_mission(row, 32.56)
    assert f"{100 * row.battery_fraction:.2f} %" in text and f"{row.flights_per_charge:.0f}" in text
    m = result.params.airframe.mass_kg * 9.81 * (result.scenario.goal_m[1] - result.scenario.start_m[1])
    assert row.floor_J == pytest.approx(m, rel=1e-3) and f"{row.floor_J:.1f} J" in text


def test_power_formula_reads_throttle_and_signs():
    from model.flight.power import PowerModel

    assert P.format_power(PowerModel("linear", (126.0,))) == "linear: P = 126·throttle W"
    assert P.format_power(PowerModel("cubic", (80.0, -400.0, 10.0))) == "cubic: P = 80·throttle - 400·throttle² + 10·throttle³ W"


def test_markdown_escape_neutralises_html_and_links():
    s = P.md_escape("<img src=x onerror=alert(1)>glide.csv [click](javascript:x)\nsecond line")
    assert "<img" not in s and "&lt;img" in s and "\\[click\\]" in s and "\n" not in s
    assert len(P.md_escape("x" * 10000)) <= 300


def test_slider_marks_offer_the_seeds_steps():
    lim = coefficient_limit("climb", "CL1", 0.673)
    marks = P.seed_step_marks(0.673, lim)
    assert [m[1] for m in marks] == ["-30%", "set", "+30%"]
    assert marks[2][0] == pytest.approx(0.673 * 1.3)
    assert P.coefficient_slider_label("climb", "CL1", 0.673 * 1.3, 0.673).endswith("+30 %")


# --------------------------------------------------------------------------------------------------
# where to listen (robird dashboard / python -m dashboard)


@pytest.mark.parametrize("args, code, text", [
    (["--port", "70000"], 2, "--port: expected a port number 0..65535, got 70000"),
    (["--port", "http"], 2, "--port: expected a port number"),
    (["--host", ""], 1, "--host: empty"),
    (["--host", "no-such-host.invalid"], 1, "cannot be resolved"),
    (["--host", "192.0.2.1"], 1, "not an address of this machine"),
])
def test_bad_host_or_port_exit_with_one_line(args, code, text, capsys):
    from dashboard.__main__ import main

    try:
        rc = main(["--no-log", *args])
    except SystemExit as exc:  # argparse
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == code, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and text in lines[0] and "Traceback" not in err, err


def test_hosts_beyond_loopback_are_flagged():
    from dashboard.cli import check_host

    assert check_host("127.0.0.1") == ("127.0.0.1", False)
    assert check_host("localhost")[1] is False
    assert check_host("0.0.0.0") == ("0.0.0.0", True)
