"""The dashboard for pilots (issue 14) in a real headless Chromium: the defects found in fresh tabs and
under load stay fixed, and the side-view planner, the result panel, the layouts and the state that
persists and leaves the app work end to end.

Each test checks what the server holds and what the page shows (text, scene nodes, pixels). Most
tests share one tab; the fresh-tab, reload, save/load and layout tests open their own. Timings are
printed, never asserted.
"""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
import time

import numpy as np
import pytest

from browser_helpers import (ROOT, canvas_rect, choose, close_tab, dismiss_all, gui_input, is_orange, node_on_screen,
                             node_visible, on_canvas, open_tab, pixels_around, reload_tab, save_current_screenshot,
                             segment_on_screen, type_value, wait_text, wait_until)

pytestmark = pytest.mark.browser

GOOD_LOG = ROOT / "sample_logs" / "synthetic_glide_calm.csv"


def _forward(cam) -> np.ndarray:
    f = np.asarray(cam.look_at, float) - np.asarray(cam.position, float)
    return f / np.linalg.norm(f)


def _badge(result) -> str:
    """The findings badge's text the page must show for ``result``."""
    n = len(result.findings)
    return r"physical checks passed" if n == 0 else rf"\b{n} findings?\b"


def _best_path_is_orange(tab) -> int:
    """Orange pixels around a quarter, a half and three quarters along the best path's climb (its glide
    is a lighter orange)."""
    from dashboard.scene import candidate_segments

    n = len(candidate_segments(tab.session.frame.result.best)[0])
    return sum(int(is_orange(pixels_around(tab.page, *segment_on_screen(tab.page, "/plan/best", k))).sum())
               for k in sorted({max(0, int(n * f)) for f in (0.25, 0.5, 0.75)}))


def _drag(page, start: tuple[float, float], step: tuple[float, float], steps: int = 10) -> None:
    """A mouse drag from ``start`` [px] in ``steps`` moves of ``step`` [px], 20 ms apart."""
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(start[0] + step[0] * k, start[1] + step[1] * k)
        page.wait_for_timeout(20)
    page.mouse.up()


def test_fresh_tabs_in_a_row_all_show_the_orange_best_path(browser):
    """On a freshly started server (the first tab after start went grey most often) several new tabs
    each draw the best path orange: per-vertex colours on the server, orange pixels in the page. The
    last one opens at 1024 x 768, where the plot panel starts on its rail."""
    from dashboard.app import DashboardApp
    from dashboard.scene import BEST_RGB, linear_u8

    app = DashboardApp(host="127.0.0.1", port=0, environment_map=False, logs=[])
    times = []
    sizes = [None, None, {"width": 1024, "height": 768}]
    try:
        for k, size in enumerate(sizes):
            t = open_tab(browser, app, viewport=size, settle=False)
            try:
                assert t.session.wait_idle(60, details=False)
                times.append(t.first_paths_s)
                scene = t.app.scene
                best = np.asarray(scene.best.colors).reshape(-1, 3)
                assert best.shape[0] == np.asarray(scene.best.points).reshape(-1, 3).shape[0], "per-vertex colours"
                assert (best == linear_u8(np.array(BEST_RGB))).all(axis=1).any(), "orange on the server"
                lines = np.asarray(scene.lines.colors).reshape(-1, 3)
                assert lines.shape[0] == np.asarray(scene.lines.points).reshape(-1, 3).shape[0]
                assert len(np.unique(lines, axis=0)) > 10, "paths in many energy colours, crosses in black"
                if size is not None:
                    _check_1024x768(t)
                dismiss_all(t.page)
                t.page.wait_for_timeout(300)
                assert _best_path_is_orange(t) > 0, f"tab {k + 1}: the best path is not orange on screen"
                assert not t.errors, t.errors
            finally:
                close_tab(t)
    finally:
        app.stop()
    print(f"\nnew tab -> first paths in the page: {', '.join(f'{x:.2f}' for x in times)} s")


JS_PURGE_WHILE_DRAWING = """async () => {
  // a figure with an image draws asynchronously: purged at once, as viser purges a plot that unmounts
  const img = 'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg==';
  const pending = [];
  for (let k = 0; k < 5; k++) {
    const d = document.createElement('div');
    document.body.appendChild(d);
    const p = Plotly.react(d, [{y: [1, 2, 3]}], {width: 200, height: 150, title: {text: 'purged'},
      images: [{source: img, x: 0, y: 1, sizex: 1, sizey: 1, xref: 'paper', yref: 'paper'}]});
    pending.push(!!p && typeof p.then === 'function');
    Plotly.purge(d);
    d.remove();
  }
  await new Promise(r => setTimeout(r, 1500));
  return pending;
}"""


def test_a_plot_purged_while_it_draws_throws_nothing(tab):
    """The cause of the flaky fresh-tab test: a plot panel collapsing (1024 x 768) while its plots still drew
    made plotly.js throw ``_redrawFromAutoMarginCount`` in the page. Without dashboard.plot_guard this
    throws five times; with it, never."""
    page = tab.page
    page.wait_for_function("() => !!window.Plotly && window.Plotly.__robirdGuarded", timeout=60000)
    assert page.evaluate(JS_PURGE_WHILE_DRAWING) == [True] * 5, "the draws were asynchronous (the racy case)"
    assert not tab.errors, tab.errors


def test_side_view_is_locked_and_frame_after_orbit_shows_a_and_b(tab):
    page, app = tab.page, tab.app
    cam = app.client.camera
    s = app.session
    page.get_by_role("tab", name="Plan").click()
    r = canvas_rect(page)
    empty = (r["x"] + 0.75 * r["width"], r["y"] + 0.12 * r["height"])
    look0 = np.asarray(cam.look_at, float).copy()
    # a drag on empty canvas pans in the plane; the view stays square to it
    _drag(page, empty, (-15, 4))
    wait_until(lambda: np.linalg.norm(np.asarray(cam.look_at) - look0) > 1.0, 10, "the view panned")
    page.mouse.move(r["x"] + 0.5 * r["width"], r["y"] + 0.5 * r["height"])
    page.mouse.wheel(0, -400)
    page.wait_for_timeout(300)
    f = _forward(cam)
    assert abs(f[1]) > 0.999, f"locked side view turned oblique: forward {f}"
    # the 3D orbit: the same drag now turns the view
    page.get_by_text("3D orbit (else side view)").click()
    wait_until(lambda: not app.camera.locked, 10, "orbit unlocked")
    page.wait_for_timeout(300)
    _drag(page, empty, (-20, 8))
    wait_until(lambda: abs(_forward(cam)[1]) < 0.99, 10, "the orbit turned the view")
    page.mouse.wheel(0, 600)
    page.wait_for_timeout(300)
    # Frame A and B: one click shows A and B from the side again
    page.get_by_role("button", name="Frame A and B").click()
    wait_until(lambda: abs(_forward(cam)[1]) > 0.999, 10, "framed from the side")
    page.wait_for_timeout(500)
    for node in ("/start", "/goal"):
        assert on_canvas(page, node_on_screen(page, node), margin=5), f"{node} not on screen after Frame A and B"
    assert np.allclose(np.asarray(cam.up_direction) / np.linalg.norm(cam.up_direction), (0, 0, 1), atol=1e-3)
    assert _best_path_is_orange(tab) > 0, "the scene is drawn (not blank) after framing"
    page.get_by_text("3D orbit (else side view)").click()
    wait_until(lambda: app.camera.locked, 10, "side view locked again")
    s.wait_idle(30)
    assert not tab.errors, tab.errors


def test_typed_values_beyond_a_slider_are_kept_or_refused(tab):
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Plan").click()
    choose(page, "Power model", "cubic")
    wait_until(lambda: s.inputs.power == "cubic", what="cubic power")
    tab.settle()
    label = "Cubic throttle^2 coeff. [W]"
    type_value(page, label, "-400")
    wait_until(lambda: s.inputs.cubic_a2_W == -400.0, what="-400 W kept")
    wait_text(page, r"Range widened")
    page.get_by_text("Start and goal [m]").click()  # focus leaves the box: the value must not snap back
    page.get_by_text("Start and goal [m]").click()
    page.wait_for_timeout(800)
    tab.settle()
    assert s.inputs.cubic_a2_W == -400.0 and s.frame.result.scenario.cubic_a2_W == -400.0
    assert float(gui_input(page, label).input_value()) == -400.0
    wait_text(page, r"cubic: P = [\d.]+·throttle - 400·throttle²")
    # beyond what the server accepts: refused with a message, the control shows the value in use
    n = s.inputs.n_pitch
    type_value(page, "Grid pitches", "400")
    wait_text(page, r"Grid pitches: 400 is outside 3 \.\. 61")
    page.get_by_text("Start and goal [m]").click()
    page.get_by_text("Start and goal [m]").click()
    wait_until(lambda: gui_input(page, "Grid pitches").input_value() == str(n), 10, "the box shows the grid in use")
    assert s.inputs.n_pitch == n
    type_value(page, label, "0")
    choose(page, "Power model", "linear")
    wait_until(lambda: s.inputs.power == "linear" and s.inputs.cubic_a2_W == 0.0, what="back to linear")
    tab.settle()


def test_a_typed_goal_is_never_reverted_by_a_busy_worker(tab, monkeypatch):
    """Typing while the worker draws older states: the last typed value wins, in the session and the box."""
    page, s = tab.page, tab.session
    real = s._plan

    def slow(*args, **kwargs):
        time.sleep(0.35)
        return real(*args, **kwargs)

    monkeypatch.setattr(s, "_plan", slow)
    page.get_by_role("tab", name="Plan").click()
    box = gui_input(page, "B x [m]")
    for values in (("261", "272", "283", "276"),):
        for v in values:
            box.fill(v)
            box.press("Enter")
            page.wait_for_timeout(60)
        last = float(values[-1])
        wait_until(lambda: s.inputs.goal_m[0] == last, what="the last typed goal")
        tab.settle()
        assert s.frame.result.scenario.goal_m[0] == last
        assert float(box.input_value()) == last, "the box kept the typed value"
    monkeypatch.setattr(s, "_plan", real)
    type_value(page, "B x [m]", "300")
    wait_until(lambda: s.inputs.goal_m == (300.0, 50.0), what="goal back")
    tab.settle()


def test_the_view_follows_a_and_b_off_screen(tab):
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Plan").click()
    type_value(page, "B x [m]", "900")
    wait_until(lambda: s.inputs.goal_m == (900.0, 50.0), what="far goal")
    tab.settle()
    wait_until(lambda: on_canvas(page, node_on_screen(page, "/goal"), margin=5), 10, "B followed onto the screen")
    assert on_canvas(page, node_on_screen(page, "/start"), margin=5)
    type_value(page, "B x [m]", "300")
    wait_until(lambda: s.inputs.goal_m == (300.0, 50.0), what="goal back")
    tab.settle()
    page.get_by_role("button", name="Frame A and B").click()


def test_result_badge_mission_summary_and_key(tab, monkeypatch):
    from model.flight.checks import Finding

    page, s = tab.page, tab.session
    tab.settle()
    wait_text(page, _badge(s.frame.result))
    for f in s.frame.result.findings:  # the physical checks' own messages, whatever they find
        wait_text(page, re.escape(f.message[:60]))
    wait_text(page, r"flights per charge")
    wait_text(page, r"physical floor m g dh \*{0,2}\d+\.\d J")
    assert node_visible(page, "/plan/colour_bar") and node_visible(page, "/plan/glides")
    real = s._plan
    found = [Finding("climb", "drag-negative", "Cd below zero at pitch 0.35 rad"),
             Finding(None, "optimum-on-grid-edge", "the optimum sits on the throttle grid's edge")]

    def with_findings(*args, **kwargs):
        return dataclasses.replace(real(*args, **kwargs), findings=found)

    monkeypatch.setattr(s, "_plan", with_findings)
    type_value(page, "B altitude [m]", "51")
    wait_until(lambda: s.inputs.goal_m == (300.0, 51.0), what="goal moved")
    tab.settle()
    wait_text(page, r"2 findings")
    wait_text(page, r"Cd below zero at pitch 0\.35 rad")
    wait_text(page, r"the optimum sits on the throttle grid's edge")
    monkeypatch.setattr(s, "_plan", real)
    type_value(page, "B altitude [m]", "50")
    wait_until(lambda: s.inputs.goal_m == (300.0, 50.0), what="goal back")
    tab.settle()
    wait_text(page, _badge(s.frame.result))
    # the surface says what its grey cells are
    page.get_by_role("tab", name="Surface").click()
    wait_until(lambda: page.locator(".js-plotly-plot .annotation-text", has_text="no feasible path").count() > 0, 30,
               "surface note on infeasible candidates")
    page.get_by_role("tab", name="Velocity").click()


def test_coefficient_sliders_show_the_change_and_the_seed_steps(tab):
    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Model").click()
    base = s.coef_sets[s.inputs.coef_set].climb.CL1
    assert page.locator(".mantine-Slider-markLabel", has_text="+30%").count() > 0
    target = round(base * 1.3, 3)  # on the slider's step: the box takes no more decimals
    type_value(page, "CL1 (climb)", f"{target}")
    wait_until(lambda: s.inputs.params.climb.CL1 == pytest.approx(target), what="CL1 +30 %")
    tab.settle()
    wait_text(page, r"CL1 \(climb\) \[-\] \+30 %")
    page.get_by_role("tab", name="Sensitivity").click()
    wait_text(page, rf"Changed against \*{{0,2}}{s.inputs.coef_set}\*{{0,2}}: climb CL1 \+30\.0 %")
    page.get_by_role("tab", name="Model").click()
    page.get_by_role("button", name="Reset climb coefficients").click()
    wait_until(lambda: s.inputs.params.climb.CL1 == base, what="reset")
    tab.settle()
    wait_until(lambda: page.locator("label", has_text="CL1 (climb) [-] +").count() == 0, 10, "label without a change")


def test_uploads_in_a_row_each_load_and_a_rejection_stays_visible(tab, tmp_path):
    if not GOOD_LOG.exists():
        pytest.skip("sample_logs/ not generated")
    from dashboard.session import MAX_LOGS

    page, s = tab.page, tab.session
    page.get_by_role("tab", name="Logs").click()
    names = [f"row_{k}_{GOOD_LOG.name}" for k in range(MAX_LOGS)]
    for n in names:
        shutil.copy(GOOD_LOG, tmp_path / n)
    upload = page.locator(f"[id='file_upload_{tab.app.panels.upload._impl.uuid}']")
    for n in names:  # one after the other, without waiting for the server
        upload.set_input_files(str(tmp_path / n))
    wait_until(lambda: all(n in s.logs for n in names), 60, "every upload loaded under its own name")
    assert len(s.logs) == MAX_LOGS
    tab.settle()
    wait_text(page, rf"Loaded\*{{0,2}} {names[-1].replace('.', '[.]')}")
    assert "not a plan" in tab.app.scene.track_label.text
    bad = tmp_path / "broken_row.csv"
    bad.write_text("time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle\n0,12,40,0.1,0\n0.1,twelve,40,0.1,0\n")
    upload.set_input_files(str(bad))
    wait_text(page, r"Log rejected\*{0,2}: .*broken_row\.csv")
    dismiss_all(page)
    page.wait_for_timeout(300)
    wait_text(page, r"Log rejected\*{0,2}: .*broken_row\.csv")  # still there once the toast is gone
    assert len(s.logs) == MAX_LOGS
    assert not tab.errors, tab.errors


def _check_1280x720(wide, shots) -> None:
    """At 1280 x 720 the scene keeps at least half the width with both panels open, A and B on it."""
    page = wide.page
    wait_until(lambda: page.locator(".js-plotly-plot .gtitle", has_text="Velocity").count() > 0, 60, "plots")
    r = canvas_rect(page)
    assert r["width"] >= 640, f"canvas {r['width']:.0f} px of 1280"
    # the view re-frames once the browser reports the docked canvas (a round trip after the canvas
    # narrowed): on a loaded machine the plots can be out before it, so wait as the 1024 x 768 check does
    for node in ("/start", "/goal"):
        wait_until(lambda n=node: on_canvas(page, node_on_screen(page, n), margin=5), 10, f"{node} on screen")
    wide.settle()
    wait_text(page, _badge(wide.session.frame.result))
    assert page.get_by_role("tab", name="Result").is_visible()
    assert page.get_by_role("button", name="Frame A and B").is_visible()
    dismiss_all(page)
    page.wait_for_timeout(800)
    save_current_screenshot(page, shots, "dashboard-1280x720.png")  # ROBIRD_UPDATE_SCREENSHOT=1 refreshes assets/


def _check_1024x768(small) -> None:
    """At 1024 x 768 the plot panel collapses to its rail and the scene keeps more than half the width."""
    page = small.page
    wait_until(lambda: canvas_rect(page)["width"] >= 512, 30, "the plot panel collapsed to its rail")
    for node in ("/start", "/goal"):
        wait_until(lambda n=node: on_canvas(page, node_on_screen(page, n), margin=5), 10, f"{node} on screen")
    assert page.get_by_role("tab", name="Result").is_visible()
    assert page.get_by_role("tab", name="Velocity").count() > 0  # one click on the rail brings the plots


def test_reload_and_save_load_bring_the_scenario_back(tab, browser, dashboard, tmp_path, shots):
    """A reload restores the tab's scenario (browser storage); a saved file loads into another browser
    (opened at 1280 x 720, where the layout is checked and the small screenshot taken). Last in the
    module: it reloads the shared tab."""
    assert not tab.errors, tab.errors  # what the shared tab saw until here
    first = tab
    other = None
    from model.flight.presets import preset_names

    other_set = next(n for n in preset_names() if n != dashboard.start_set)
    try:
        page, s = first.page, first.session
        page.get_by_role("tab", name="Plan").click()
        type_value(page, "B x [m]", "280")
        type_value(page, "B altitude [m]", "60")
        choose(page, "Power model", "quadratic")
        page.get_by_role("tab", name="Model").click()
        choose(page, "Coefficient set", other_set)
        wait_until(lambda: s.inputs.coef_set == other_set and s.inputs.power == "quadratic"
                   and s.inputs.goal_m == (280.0, 60.0), what="scenario set")
        cl1 = round(s.coef_sets[other_set].climb.CL1 * 1.2, 3)
        type_value(page, "CL1 (climb)", f"{cl1}")
        wait_until(lambda: s.inputs.params.climb.CL1 == pytest.approx(cl1), what="override")
        first.settle()
        want = s.inputs
        wait_until(lambda: first.app._stored and json.loads(first.app._stored)["goal_m"] == [280.0, 60.0], 10,
                   "scenario stored in the browser")
        first = reload_tab(first, dashboard)
        # restored at once, or (a page busy unpacking answers late) just after the defaults went up
        wait_until(lambda: first.session.inputs.goal_m == want.goal_m, 20, "the scenario restored")
        first.settle()
        got = first.session.inputs
        for f in ("start_m", "goal_m", "power", "coef_set", "params", "n_pitch", "n_thrust"):
            assert getattr(got, f) == getattr(want, f), f
        assert gui_input(first.page, "B x [m]").input_value() == "280"
        assert gui_input(first.page, "Power model").input_value() == "quadratic"
        # save to a file, load it in another browser (a fresh context: no storage)
        page = first.page
        page.get_by_role("tab", name="Save").click()
        wait_text(page, r"Scenario restored")
        with page.expect_download() as dl:
            page.get_by_role("button", name="Save scenario (JSON)").click()
        path = tmp_path / dl.value.suggested_filename
        dl.value.save_as(path)
        doc = json.loads(path.read_text())
        assert doc["goal_m"] == [280.0, 60.0] and doc["coefficient_set"] == other_set
        other = open_tab(browser, dashboard, viewport={"width": 1280, "height": 720})
        assert other.session.inputs.goal_m == (300.0, 50.0), "a fresh browser starts on the defaults"
        _check_1280x720(other, shots)
        other.page.get_by_role("tab", name="Save").click()
        up = other.page.locator(f"[id='file_upload_{other.app.panels.load_scenario._impl.uuid}']")
        up.set_input_files(str(path))
        wait_until(lambda: other.session.inputs.goal_m == (280.0, 60.0), 30, "scenario loaded")
        other.settle()
        for f in ("goal_m", "power", "coef_set", "params"):
            assert getattr(other.session.inputs, f) == getattr(want, f), f
        assert other.session.frame.result.scenario.goal_m == (280.0, 60.0)
        assert gui_input(other.page, "B altitude [m]").input_value() == "60"
        assert not first.errors and not other.errors, (first.errors, other.errors)
        page.get_by_role("button", name="Reset to the defaults").click()
        wait_until(lambda: first.session.inputs.goal_m == (300.0, 50.0), what="defaults")
    finally:
        if other is not None:
            close_tab(other)
