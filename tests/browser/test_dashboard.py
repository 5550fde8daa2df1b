"""The dashboard in a real headless Chromium: plan on open, move the goal by typing and by dragging,
switch the power model, move a coefficient slider (and measure how fast the new paths show), upload a
good and a broken flight log, fit, run the sensitivity study, and keep two tabs apart.

Each test asserts both what the page shows and what the server holds. Most tests share one tab (a
page costs seconds to start with software WebGL); they run in file order and leave it usable.
Timing figures are printed and written to the screenshot dir, never asserted.
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import numpy as np
import pytest

from browser_helpers import (JS_STOPWATCH, ROOT, choose, close_tab, download, gui_input, node_on_screen, node_visible, open_tab,
                      save_current_screenshot, slider_root, stopwatch, type_value, wait_text, wait_until)

pytestmark = pytest.mark.browser

GOOD_LOG = ROOT / "sample_logs" / "synthetic_glide_calm.csv"


@pytest.fixture(scope="module")
def tab(browser, dashboard):
    t = open_tab(browser, dashboard, accept_downloads=True)
    yield t
    close_tab(t)


def _notification(page, text: str, timeout: float = 20.0) -> None:
    wait_text(page, text, timeout=timeout)


def _dismiss(page, text: str) -> None:
    """Close a notification (cosmetic, for screenshots)."""
    n = page.locator(".mantine-Notification-root", has_text=text)
    for i in range(n.count()):
        try:
            n.nth(i).locator("button").first.click(timeout=2000)
        except Exception:
            pass


def test_opens_on_defaults_and_plans(tab, shots):
    s = tab.session
    r = s.frame.result
    assert r is not None and r.best is not None and r.kind == "climb-glide"
    assert s.inputs.start_m == (0.0, 20.0) and s.inputs.goal_m == (300.0, 50.0)
    page = tab.page
    wait_text(page, r"Best pitch")
    wait_text(page, rf"energy {r.best.energy_J:.1f} J")
    # the seed's climb set passes the airframe's top speed: said in plain words
    wait_text(page, r"past the airframe's top speed")
    for node in ("/plan/lines", "/plan/best", "/start", "/goal", "/robird"):
        assert node_visible(page, node), node
    # the plot panel arrives after the first paths; the velocity plot (fig 4.3) is drawn
    wait_until(lambda: page.locator(".js-plotly-plot .gtitle", has_text="Velocity").count() > 0, 60, "velocity plot")
    tab.page.wait_for_timeout(500)
    page.screenshot(path=str(shots / "opened.png"))


def test_type_goal_moves_handle_and_replans(tab):
    page, s = tab.page, tab.session
    before = s.frame.result
    type_value(page, "B x [m]", "250")
    wait_until(lambda: s.inputs.goal_m == (250.0, 50.0), what="goal typed")
    tab.settle()
    assert s.frame.result is not before and s.frame.result.scenario.goal_m == (250.0, 50.0)
    assert tuple(np.round(tab.app.scene.goal.position, 3)) == (250.0, 0.0, 50.0)
    wait_text(page, rf"energy {s.frame.result.best.energy_J:.1f} J")
    # an unreachable goal is explained with the slopes, and the app keeps going
    type_value(page, "B altitude [m]", "400")
    wait_until(lambda: s.inputs.goal_m == (250.0, 400.0), what="steep goal typed")
    tab.settle()
    assert s.frame.result.kind == "unreachable"
    wait_text(page, r"Goal unreachable in 2D")
    wait_text(page, r"maximum steady climb slope")
    type_value(page, "B altitude [m]", "50")
    wait_until(lambda: s.inputs.goal_m == (250.0, 50.0), what="goal back")
    tab.settle()
    assert s.frame.result.best is not None


def test_drag_goal_in_the_plane(tab, shots):
    page, s = tab.page, tab.session
    x0, h0 = s.inputs.goal_m
    cx, cy = node_on_screen(page, "/goal")
    # the gizmo's vertical (altitude) arrow points up from the handle; grab it and pull it up
    page.mouse.move(cx, cy - 45)
    page.mouse.down()
    for k in range(1, 13):
        page.mouse.move(cx, cy - 45 - 5 * k)
        page.wait_for_timeout(30)
    page.mouse.up()
    wait_until(lambda: s.inputs.goal_m[1] > h0 + 3.0, what="goal dragged up")
    v = tab.settle()
    x1, h1 = s.inputs.goal_m
    assert abs(x1 - x0) < 1.0, "the drag stays on the altitude axis"
    assert s.frame.result.scenario.goal_m == (x1, h1) and s.frame.version == v
    # the typed coordinates follow the handle
    wait_until(lambda: abs(float(gui_input(page, "B altitude [m]").input_value()) - round(h1, 2)) < 0.02,
               what="altitude input follows the drag")
    page.screenshot(path=str(shots / "after_drag.png"))
    # back to the default goal, by typing
    type_value(page, "B altitude [m]", "50")
    type_value(page, "B x [m]", "300")
    wait_until(lambda: s.inputs.goal_m == (300.0, 50.0), what="goal reset")
    tab.settle()


def test_switch_power_model(tab):
    page, s = tab.page, tab.session
    linear = s.frame.result
    choose(page, "Power model", "quadratic")
    wait_until(lambda: s.inputs.power == "quadratic", what="power model")
    tab.settle()
    r = s.frame.result
    assert r.scenario.power == "quadratic" and r is not linear
    # same switch times (power depends on throttle alone), lower energy than linear for throttle < 1
    assert r.best.energy_J < linear.best.energy_J
    wait_text(page, r"Power: quadratic: P = ")
    wait_text(page, rf"energy {r.best.energy_J:.1f} J")
    choose(page, "Power model", "linear")
    wait_until(lambda: s.inputs.power == "linear", what="power model back")
    tab.settle()


def test_inspect_a_candidate_and_fly_the_robird(tab):
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Plan").click()
    page.get_by_text("Inspect a candidate").click()  # the folder starts closed
    r = s.frame.result
    ok = sorted((c for c in r.candidates if c.ok), key=lambda c: c.energy_J)
    third = ok[2]
    choose(page, "Candidate", f"pitch {third.pitch_rad:+.3f} rad, throttle {third.thrust:.3f}")
    wait_until(lambda: s.inputs.selected == (third.pitch_rad, third.thrust), what="candidate chosen from the list")
    tab.settle()
    assert s.frame.selected is not None and s.frame.selected.pitch_rad == third.pitch_rad
    assert node_visible(page, "/plan/chosen")
    wait_text(page, rf"switch at {third.t_switch_s:.2f} s, energy \*{{0,2}}{third.energy_J:.1f} J")
    # by typing its pitch and throttle: the nearest grid node
    gui_input(page, "Pitch [rad]").fill(f"{ok[0].pitch_rad + 0.004:.3f}")
    gui_input(page, "Throttle [-]").fill(f"{ok[0].thrust + 0.01:.3f}")
    page.get_by_role("button", name="Inspect nearest").click()
    wait_until(lambda: s.frame is not None and s.frame.selected is ok[0], 20, "nearest candidate inspected")
    tab.settle()
    choose(page, "Candidate", "(none: best only)")
    wait_until(lambda: s.inputs.selected is None, what="back to the best only")
    # fly the best path
    page.get_by_text("Robird", exact=True).click()
    x0 = float(tab.app.scene.robird.position[0])
    page.get_by_role("button", name="Fly the best path").click()
    wait_until(lambda: float(tab.app.scene.robird.position[0]) > x0 + 20.0, 20, "the Robird flying along the path")
    page.get_by_role("button", name="Fly the best path").click()  # stop
    tab.settle()


def _click_slider(page, label: str, fraction: float) -> None:
    track = slider_root(page, label).locator(".mantine-Slider-track")
    track.scroll_into_view_if_needed()
    b = track.bounding_box()
    page.mouse.click(b["x"] + fraction * b["width"], b["y"] + b["height"] / 2)


def test_coefficient_slider_replans_fast(tab, shots):
    """Move the climb CL1 slider; time from the click to the new paths on screen (printed, not asserted).

    Measured in the page: from the slider's pointerdown to the animation frame after the result panel
    shows the new ``update #N`` (the paths come in the same atomic batch; checked by their geometry).
    """
    page, s = tab.page, tab.session
    page.evaluate(JS_STOPWATCH)
    page.get_by_role("tab", name="Model").click()
    label = "CL1 (climb)"
    slider_root(page, label).wait_for()
    base = s.inputs.params.climb.CL1
    to_frame, to_dom, server = [], [], []
    fractions = [0.55, 0.45, 0.6, 0.4, 0.65, 0.35, 0.58, 0.42, 0.62, 0.38, 0.52, 0.48]
    for f in fractions:
        s.wait_idle(30)  # each move from a settled page: plots drawn, nothing queued
        v = s.version
        _click_slider(page, label, f)
        rec = stopwatch(page, v + 1)
        assert rec["pathsChanged"], "the paths arrive with the result panel"
        to_frame.append(rec["frame"] - rec["down"])
        to_dom.append(rec["t"] - rec["down"])
        srv = next((r for r in reversed(s.timings) if r["version"] == v + 1), None)
        if srv is not None:
            server.append(srv["input_to_render_ms"])
    value = float(slider_root(page, label).locator("[role=slider]").get_attribute("aria-valuenow"))
    tab.settle()
    assert s.inputs.params.climb.CL1 == pytest.approx(value, abs=1e-9)
    assert s.frame.result.params.climb.CL1 == pytest.approx(value, abs=1e-9)
    assert s.inputs.params.climb.CL1 != base

    def stats(xs):
        return {"median_ms": statistics.median(xs), "p90_ms": float(np.percentile(xs, 90)), "all_ms": xs}

    figures = {"slider_to_paths_painted": stats(to_frame), "slider_to_panel_text": stats(to_dom),
               "server_input_to_pushed": stats(server) if server else None}
    (shots / "latency.json").write_text(json.dumps(figures, indent=2))
    print(f"\nslider -> new paths painted: median {figures['slider_to_paths_painted']['median_ms']:.0f} ms, "
          f"p90 {figures['slider_to_paths_painted']['p90_ms']:.0f} ms over {len(to_frame)} moves; "
          f"to the panel text: median {figures['slider_to_panel_text']['median_ms']:.0f} ms; "
          f"server input -> pushed: median {figures['server_input_to_pushed']['median_ms']:.0f} ms")


def test_rapid_slider_drag_coalesces(tab, monkeypatch):
    """Drag a slider thumb across its track: inputs coalesce, no backlog builds, the last state shows.

    Software WebGL paces this browser at a few frames a second, slower than a plan, so the plan is made
    slower here (+0.6 s) to let inputs pile up while one runs, as they do from a fast client.
    """
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Model").click()
    label = "CL1 (climb)"
    real = s._plan

    def slow_plan(*args, **kwargs):
        time.sleep(0.6)
        return real(*args, **kwargs)

    monkeypatch.setattr(s, "_plan", slow_plan)
    n_steps = len(s.timings)
    v_before = s.version
    thumb = slider_root(page, label).locator("[role=slider]")
    root = slider_root(page, label)
    root.scroll_into_view_if_needed()
    # a drag dispatched in the page (Playwright's mouse waits for every frame): 40 moves across the track
    root.evaluate("""async (el) => {
        const t = el.querySelector('.mantine-Slider-track');
        const track = t.getBoundingClientRect();
        const y = track.top + track.height / 2;
        const at = (f) => ({clientX: track.left + f * track.width, clientY: y, bubbles: true, button: 0, buttons: 1});
        t.dispatchEvent(new MouseEvent('mousedown', at(0.2)));
        for (let k = 0; k <= 40; k++) {
            document.dispatchEvent(new MouseEvent('mousemove', at(0.2 + 0.6 * k / 40)));
            await new Promise(r => setTimeout(r, 15));
        }
        document.dispatchEvent(new MouseEvent('mouseup', at(0.8)));
    }""")
    t_end = time.perf_counter()
    v = tab.settle()
    settle_ms = (time.perf_counter() - t_end) * 1e3
    value = float(thumb.get_attribute("aria-valuenow"))
    steps = list(s.timings)[n_steps:]
    inputs = v - v_before
    plans = sum(1 for r in steps if r["new_plan"])
    last_input = max(r["t_input"] for r in steps)
    assert inputs >= 5, "the drag produced many inputs"
    assert plans < inputs, "intermediate inputs were skipped (newest wins)"
    assert sum(1 for r in steps if r["t_start"] > last_input) <= 1, "no backlog: after the drag only its last state is planned"
    assert steps[-1]["version"] == v
    assert s.inputs.params.climb.CL1 == pytest.approx(value, abs=1e-9)
    assert s.frame.result.params.climb.CL1 == pytest.approx(value, abs=1e-9)
    print(f"\nrapid drag with a 0.6 s plan: {inputs} inputs, {plans} plans, final state on screen {settle_ms:.0f} ms "
          "after the drag")
    monkeypatch.setattr(s, "_plan", real)
    # reset the climb set
    page.get_by_role("button", name="Reset climb coefficients").click()
    wait_until(lambda: s.inputs.params.climb == s.coef_sets[s.inputs.coef_set].climb, what="reset")
    tab.settle()
    assert float(thumb.get_attribute("aria-valuenow")) == pytest.approx(s.inputs.params.climb.CL1, abs=1e-6)


def _upload(page, path: Path) -> None:
    page.get_by_role("tab", name="Logs").click()
    with page.expect_file_chooser() as fc:
        page.get_by_role("button", name="Upload a flight log").click()
    fc.value.set_files(str(path))


def test_upload_good_log_overlays_it(tab, shots):
    if not GOOD_LOG.exists():
        pytest.skip("sample_logs/ not generated")
    page, s = tab.page, tab.session
    _upload(page, GOOD_LOG)
    _notification(page, "Log loaded")
    wait_until(lambda: GOOD_LOG.name in s.logs, what="log on the server")
    wait_until(lambda: s.inputs.log == GOOD_LOG.name, what="log overlaid")
    tab.settle()
    f = s.frame
    assert f.overlay is not None and f.overlay.mode == "glide"
    assert np.isfinite(f.overlay.mae_vx_m_s)
    wait_text(page, r"MAE vx \d+\.\d{3} m/s")
    assert node_visible(page, "/log/track")
    page.get_by_role("tab", name="Velocity").click()
    wait_until(lambda: page.locator(".js-plotly-plot .legendtext", has_text="measured vx").count() > 0, 30,
               "measured velocities on the velocity plot")
    for note in ("Software WebGL", "Uploading", "Log loaded"):
        _dismiss(page, note)
    page.wait_for_timeout(800)
    save_current_screenshot(page, shots, "dashboard.png")  # ROBIRD_UPDATE_SCREENSHOT=1 refreshes assets/


def test_fit_adds_a_coefficient_set(tab):
    page, s = tab.page, tab.session
    if not s.logs:
        pytest.skip("no log loaded")
    page.get_by_role("tab", name="Logs").click()
    page.get_by_role("button", name="Fit coefficients to this log").click()
    name = wait_until(lambda: next((k for k in s.coef_sets if k.startswith("fit: ")), None), 90, "fitted set")
    wait_until(lambda: s.inputs.coef_set == name, what="fitted set selected")
    tab.settle()
    assert s.inputs.params.glide == s.coef_sets[name].glide
    wait_text(page, r"Fitted")
    page.get_by_role("tab", name="Model").click()
    assert gui_input(page, "Coefficient set").input_value() == name
    # back to the seed's set for the rest of the tests
    start = tab.app.app.start_set  # the set the test server starts on
    choose(page, "Coefficient set", start)
    wait_until(lambda: s.inputs.coef_set == start, what="starting set back")
    tab.settle()


def test_upload_broken_and_oversized_logs_are_refused(tab, tmp_path, monkeypatch):
    page, s = tab.page, tab.session
    bad = tmp_path / "broken.csv"
    bad.write_text("time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle\n0,12,40,0.1,0\n0.1,twelve,40,0.1,0\n"
                   + "".join(f"{0.1 * k:.1f},12,40,0.1,0\n" for k in range(2, 60)))
    n_logs = len(s.logs)
    _upload(page, bad)
    _notification(page, "Log rejected")
    wait_text(page, r"broken\.csv")  # the message names the file (and the column and row)
    assert len(s.logs) == n_logs
    import dashboard.app as dash_app

    monkeypatch.setattr(dash_app, "MAX_UPLOAD_BYTES", 1000)
    big = tmp_path / "big.csv"
    big.write_text("time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle\n"
                   + "".join(f"{0.1 * k:.1f},12,40,0.1,0\n" for k in range(200)))
    _upload(page, big)
    _notification(page, "Upload refused")
    assert len(s.logs) == n_logs
    # the app keeps planning
    v = s.version
    page.get_by_role("tab", name="Plan").click()
    type_value(page, "A altitude [m]", "25")
    wait_until(lambda: s.inputs.start_m == (0.0, 25.0), what="start typed after the bad uploads")
    assert tab.settle() > v
    type_value(page, "A altitude [m]", "20")
    wait_until(lambda: s.inputs.start_m == (0.0, 20.0), what="start back")
    tab.settle()


AUTOPILOT_LOGS = [ROOT / "sample_logs" / n for n in ("synthetic_glide_wind.bin", "synthetic_glide_wind.tlog")]


def test_upload_autopilot_logs_overlays_them(tab):
    """The sample DataFlash .bin and MAVLink .tlog upload like a CSV (issue 10): each loads through the
    model's loader and is overlaid (track in the scene, measured velocities on the plot, MAE)."""
    if not all(p.exists() for p in AUTOPILOT_LOGS):
        pytest.skip("sample_logs/ has no .bin/.tlog")
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Logs").click()
    upload = page.locator(f"[id='file_upload_{tab.app.panels.upload._impl.uuid}']")
    accept = upload.get_attribute("accept") or ""
    assert all(ext in accept for ext in (".csv", ".bin", ".log", ".tlog", ".ulg")), accept
    wait_text(page, r"at most 64 MB")  # the cap is stated in the panel
    for path in AUTOPILOT_LOGS:
        upload.set_input_files(str(path))
        wait_until(lambda: s.inputs.log == path.name, 60, f"{path.name} loaded and overlaid")
        tab.settle()
        f = s.frame
        assert f.overlay is not None and f.overlay.name.startswith(path.name), f.overlay
        # these logs have an airspeed sensor: the model's evaluation compares airspeed instead of vx
        assert f.overlay.mode == "glide" and np.isfinite(f.overlay.mae_airspeed_m_s)
        assert np.isfinite(f.overlay.mae_vh_m_s) and f.overlay.vx_m_s.size > 10
        wait_text(page, r"MAE airspeed \d+\.\d{3} m/s \(the log's sensor\), vh \d+\.\d{3} m/s")
        wait_text(page, rf"Loaded\*{{0,2}} {path.name.replace('.', '[.]')}")
        wait_text(page, rf"Overlay {path.name.replace('.', '[.]')} #\d+ glide")
        assert node_visible(page, "/log/track")
        assert path.name in tab.app.scene.track_label.text
    page.get_by_role("tab", name="Velocity").click()
    wait_until(lambda: page.locator(".js-plotly-plot .legendtext", has_text="measured vx").count() > 0, 30,
               "the .tlog's measured velocities on the velocity plot")
    assert not tab.errors, tab.errors


def test_reach_map_in_the_background_follows_the_inputs(tab):
    """The Reach tab (issue 12): switched on, the map runs on its own thread with progress while the tab
    re-plans; a new start stops it and it starts again for the rested inputs; B moving inside the map
    only moves its marker."""
    page, s, app = tab.page, tab.session, tab.app
    runner = app.reach
    page.get_by_role("tab", name="Reach").click()
    started = runner.maps_started
    # the largest map first (1,200 plans, 10-30 s): it is still running when the new start comes
    type_value(page, "Reach cells along x", "40")
    type_value(page, "Reach cells in altitude", "30")
    wait_until(lambda: app._reach_cells == [40, 30], what="the map's size")
    page.get_by_text("Map the reach from A").click()
    wait_until(lambda: runner.running is not None, 20, "the reach map running")
    wait_text(page, r"Computing the reach map: \d+ of 1200 cells")
    # a new start while the map runs: re-planned at once, the old map stops
    page.get_by_role("tab", name="Plan").click()
    t0 = time.perf_counter()
    type_value(page, "A altitude [m]", "22")
    wait_until(lambda: s.inputs.start_m == (0.0, 22.0), what="the new start")
    tab.settle()
    replan_s = time.perf_counter() - t0
    rec = next(r for r in reversed(s.timings) if r["new_plan"])  # the typed start's plan, while the map ran
    wait_until(lambda: runner.maps_stopped >= 1, 20, "the outdated map stopped")
    page.get_by_role("tab", name="Reach").click()
    type_value(page, "Reach cells along x", "20")  # back to the default size: the map starts again
    type_value(page, "Reach cells in altitude", "12")
    wait_until(lambda: app._reach_cells == [20, 12], what="the default size")
    wait_until(lambda: app._reach_shown is not None and app._reach_shown[0].scenario.start_m == (0.0, 22.0)
               and app._reach_shown[0].cells == (20, 12), 120, "the map of the new start")
    reach = app._reach_shown[1]
    assert runner.maps_started >= started + 2 and not reach.cancelled
    assert reach.n_cells == 240 and reach.feasible
    page.get_by_role("tab", name="Reach").click()
    wait_until(lambda: page.locator(".js-plotly-plot .gtitle", has_text="Reach from A = (0, 22) m").count() > 0, 30,
               "the reach figure in the page")
    wait_text(page, r"240 cells\*{0,2} \(20 x 12\)")
    assert page.locator(".js-plotly-plot .hm, .js-plotly-plot .heatmaplayer image").count() > 0
    # B inside the map: the marker moves, no new map
    n = runner.maps_started
    page.get_by_role("tab", name="Plan").click()
    type_value(page, "B x [m]", "320")
    wait_until(lambda: s.inputs.goal_m == (320.0, 50.0), what="B moved")
    tab.settle()
    wait_until(lambda: app._reach_drawn is not None and app._reach_drawn[1] == (320.0, 50.0), 20, "B's marker moved")
    assert runner.maps_started == n and not runner.busy()
    # off, and the scenario back
    page.get_by_role("tab", name="Reach").click()
    page.get_by_text("Map the reach from A").click()
    wait_until(lambda: not app.reach_on.value, what="map off")
    wait_until(lambda: not app.fig_reach.visible, 10, "the map of earlier inputs hidden")
    page.get_by_role("tab", name="Plan").click()
    type_value(page, "A altitude [m]", "20")
    type_value(page, "B x [m]", "300")
    wait_until(lambda: s.inputs.start_m == (0.0, 20.0) and s.inputs.goal_m == (300.0, 50.0), what="scenario back")
    tab.settle()
    assert not runner.busy()
    page.get_by_role("tab", name="Velocity").click()
    assert not tab.errors, tab.errors
    print(f"\nreach map: {reach.n_cells} cells in {reach.elapsed_s:.1f} s; while a map ran, a typed start was "
          f"planned in {rec['plan_ms']:.0f} ms and pushed {rec['input_to_render_ms']:.0f} ms after it reached the "
          f"server (settled on the page {replan_s:.2f} s after the keystroke)")


def test_sensitivity_study_table_and_tornado(tab):
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Sensitivity").click()
    page.get_by_role("button", name="Run the sensitivity study").click()
    wait_until(lambda: tab.app.study is not None, 120, "sensitivity study")
    study = tab.app.study
    assert {r.power for r in study.rows} == {"linear", "quadratic", "cubic"}
    assert {(r.mode, r.coefficient) for r in study.rows if r.mode} == {("climb", "CL1"), ("climb", "Cd1"), ("glide", "CL2")}
    wait_text(page, r"Done: \d+ plans")
    page.get_by_role("tab", name="Study").click()
    wait_until(lambda: page.locator(".js-plotly-plot .gtitle", has_text="Optimal energy change").count() > 0, 30,
               "tornado chart")
    # dragging one coefficient shows the same effect live against the unchanged set
    page.get_by_role("tab", name="Model").click()
    _click_slider(page, "CL2 (glide)", 0.7)
    wait_until(lambda: s.inputs.params.glide.CL2 != s.coef_sets[tab.app.app.start_set].glide.CL2, what="CL2 moved")
    tab.settle()
    page.get_by_role("tab", name="Sensitivity").click()
    wait_text(page, rf"Changed against \*{{0,2}}{tab.app.app.start_set}\*{{0,2}}: glide CL2 [+-]\d")
    page.get_by_role("tab", name="Model").click()
    page.get_by_role("button", name="Reset glide coefficients").click()
    wait_until(lambda: s.inputs.params.glide == s.coef_sets[tab.app.app.start_set].glide, what="glide reset")
    tab.settle()


def test_each_download_yields_a_file_that_reads_back(tab, tmp_path):
    """The plan (JSON, best path CSV), the coefficient set, the sensitivity table and its page."""
    from model.flight.params import load_params

    page, s = tab.page, tab.session
    if tab.app.study is None:
        pytest.skip("needs the sensitivity study of the test before")
    tab.settle()
    r = s.frame.result
    page.get_by_role("tab", name="Save").click()
    plan = json.loads(download(page, "Plan (JSON)", tmp_path).read_text())
    assert plan["best"]["energy_J"] == pytest.approx(r.best.energy_J)
    assert plan["refined"]["energy_J"] == pytest.approx(r.refined.candidate.energy_J)
    assert plan["scenario"]["goal_m"] == list(r.scenario.goal_m) and plan["coefficient_set"] == s.inputs.coef_set
    rows = download(page, "Best path samples (CSV)", tmp_path).read_text().splitlines()
    head = rows[0].split(",")
    t = [float(line.split(",")[head.index("t_s")]) for line in rows[1:]]
    assert head[:3] == ["t_s", "x_m", "h_m"] and t == sorted(t) and len(t) > 20
    assert t[-1] == pytest.approx(r.refined.candidate.flight_time_s, rel=0.02)
    params = load_params(download(page, "Coefficient set (robird params JSON)", tmp_path))
    assert params == s.inputs.params
    table = download(page, "Sensitivity table (CSV)", tmp_path).read_text().splitlines()
    assert len(table) == 1 + len(tab.app.study.rows) and "energy_J" in table[0]
    html = download(page, "Sensitivity study page (HTML)", tmp_path).read_text()
    assert html.startswith("<!DOCTYPE html>") and "sensitivity" in html.lower() and "Plotly" in html


def test_two_tabs_keep_separate_state(browser, dashboard, tab):
    other = open_tab(browser, dashboard)
    try:
        assert other.app is not tab.app and other.session is not tab.session
        type_value(other.page, "B x [m]", "200")
        wait_until(lambda: other.session.inputs.goal_m == (200.0, 50.0), what="goal typed in the second tab")
        other.settle()
        assert tab.session.inputs.goal_m == (300.0, 50.0)
        assert tuple(np.round(tab.app.scene.goal.position, 3)) == (300.0, 0.0, 50.0)
        assert gui_input(tab.page, "B x [m]").input_value() == "300"
        assert tab.session.frame.result.scenario.goal_m == (300.0, 50.0)
        # and the other way round
        tab.page.get_by_role("tab", name="Plan").click()
        choose(tab.page, "Power model", "cubic")
        wait_until(lambda: tab.session.inputs.power == "cubic", what="cubic in the first tab")
        tab.settle()
        assert other.session.inputs.power == "linear"
        assert gui_input(other.page, "Power model").input_value() == "linear"
        choose(tab.page, "Power model", "linear")
        wait_until(lambda: tab.session.inputs.power == "linear", what="linear again")
    finally:
        close_tab(other)
