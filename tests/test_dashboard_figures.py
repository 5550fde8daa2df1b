"""The dashboard without a browser: figures, scene geometry, text panels, the session's newest-wins
worker, the Robird mesh and the CLI wiring."""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
import pytest

from model.flight.params import Params
from model.planning.planner import Grid, Scenario, plan

from dashboard import figures as F
from dashboard import panels as P
from dashboard import scene as S
from dashboard.robird_mesh import SPAN_M, build_robird_mesh, read_stl, write_stl
from dashboard.session import MAX_UPLOAD_BYTES, Frame, Inputs, Session

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def result():
    return plan(Scenario(), Params())


@pytest.fixture(scope="module")
def small():
    return plan(dataclasses.replace(Scenario(), grid=Grid(n_pitch=7, n_thrust=5)), Params())


def _valid(fig: go.Figure) -> go.Figure:
    """The figures skip plotly's validation for speed: check them against plotly's validators here."""
    go.Figure(fig.to_plotly_json())  # raises on any invalid property or value
    return fig


# --------------------------------------------------------------------------------------------------
# figures


def test_velocity_figure_shows_best_chosen_switch_and_top_speed(result):
    chosen = next(c for c in result.candidates if c.ok and c is not result.best)
    fig = _valid(F.make_velocity_figure(result, chosen))
    names = [t.name for t in fig.data]
    assert any(n.startswith("best vx") for n in names) and any(n.startswith("chosen vx") for n in names)
    assert any(t.marker.symbol == "x" for t in fig.data if t.mode == "markers")  # switch crosses
    top = result.params.limits.top_speed_m_s
    assert any(abs(s.y0 - top) < 1e-9 for s in fig.layout.shapes)
    best = next(t for t in fig.data if t.name.startswith("best vx"))
    np.testing.assert_allclose(np.asarray(best.y, float), result.best.trajectory.vx_m_s, rtol=1e-6)


def test_velocity_figure_overlays_a_log():
    ov = F.LogOverlay(name="x #1 glide", t_s=np.linspace(0, 5, 6), vx_m_s=np.full(6, 12.0), vh_m_s=np.full(6, -1.0),
                      vx_sim_m_s=np.full(6, 12.5), vh_sim_m_s=np.full(6, -1.2), mae_vx_m_s=0.5, mae_vh_m_s=0.2, mode="glide")
    fig = _valid(F.make_velocity_figure(None, overlay=ov))
    assert "MAE vx 0.500 m/s, vh 0.200 m/s" in fig.layout.title.text
    assert sum("log" in t.name for t in fig.data) == 4


def test_energy_time_figure_one_trace_per_throttle(result):
    fig = _valid(F.make_energy_time_figure(result))
    ok = [c for c in result.candidates if c.ok]
    per_thrust = [t for t in fig.data if t.name and t.name.startswith("throttle")]
    assert len(per_thrust) == len({round(c.thrust, 6) for c in ok})
    # many paths in one trace, separated by gaps
    assert all(np.isnan(np.asarray(t.x, float)).sum() >= 1 for t in per_thrust)
    assert any((t.name or "").startswith("best:") for t in fig.data)


@pytest.mark.parametrize("power", [None, "linear", "quadratic", "cubic"])
def test_surface_figure_marks_the_optimum(result, power):
    fig = _valid(F.make_surface_figure(result, power))
    heat = next(t for t in fig.data if t.type == "heatmap")
    z = np.asarray(heat.z, float)
    assert z.shape == (result.scenario.grid.n_pitch, result.scenario.grid.n_thrust)
    opt = next(t for t in fig.data if t.name and t.name.startswith("grid optimum"))
    i, j = np.unravel_index(np.nanargmin(z), z.shape)
    assert opt.x[0] == pytest.approx(result.scenario.grid.thrusts()[j], abs=1e-6)
    assert opt.y[0] == pytest.approx(result.scenario.grid.pitches()[i], abs=1e-6)


def test_surface_of_another_power_model_is_the_same_switch_times(result):
    lin = F.surface_energy(result, "linear")
    quad = F.surface_energy(result, "quadratic")
    assert np.array_equal(np.isfinite(lin), np.isfinite(quad))
    np.testing.assert_allclose(lin, result.energy_grid(), rtol=1e-12)


def test_figures_of_nothing_are_empty_but_valid():
    for fig in (F.make_velocity_figure(None), F.make_energy_time_figure(None), F.make_surface_figure(None),
                F.empty_figure("t", "note")):
        _valid(fig)


def test_study_figures_come_from_model_report(small):
    import model.studies as studies

    thrust = studies.thrust_study(small.scenario, small.params, refine=False)
    fig = _valid(F.make_thrust_study_figure(thrust))
    doms = sorted(tuple(fig.layout[k].domain) for k in fig.layout if k.startswith("yaxis"))
    assert len(doms) == 3 and all(b[0] >= a[1] for a, b in zip(doms, doms[1:]))  # stacked, not overlapping
    assert all(tuple(fig.layout[k].domain) == (0.0, 1.0) for k in fig.layout if k.startswith("xaxis"))
    study = studies.sensitivity_study(small.scenario, small.params, coefficients=[("climb", "CL1")], changes_pct=(30.0,),
                                      refine=False)
    _valid(F.make_tornado_study_figure(study))
    _valid(F.make_sensitivity_table_figure(study))


def test_energy_colours_run_dark_to_bright():
    rgb = F.energy_rgb(np.array([1.0, 2.0, 3.0, np.nan]))
    assert rgb.shape == (4, 3) and rgb.dtype == np.uint8
    assert rgb[0].sum() < rgb[1].sum() < rgb[2].sum()  # Viridis: purple -> yellow


# --------------------------------------------------------------------------------------------------
# scene geometry


def _distance_to_segments(p: np.ndarray, segs: np.ndarray) -> np.ndarray:
    a, b = segs[:, 0, [0, 2]], segs[:, 1, [0, 2]]
    ab = b - a
    t = np.clip(np.einsum("ij,kj->ik", p, ab) - np.sum(a * ab, 1), 0, None) / np.maximum(np.sum(ab * ab, 1), 1e-12)
    t = np.clip(t, 0, 1)
    closest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(p[:, None, :] - closest, axis=-1), axis=1)


def test_path_geometry_one_array_for_all_paths(result):
    geo = S.path_geometry(result)
    ok = [c for c in result.candidates if c.ok]
    assert geo.n_paths == len(ok)
    assert geo.climb.shape[1:] == (2, 3) and geo.climb_colors.shape == geo.climb.shape
    assert geo.glide.shape[1:] == (2, 3) and geo.glide_colors.shape == geo.glide.shape
    assert geo.switches.shape == (2 * len(ok), 2, 3)  # one X per path
    assert len(geo.climb) + len(geo.glide) < 12 * len(ok)  # simplified: a few segments per path
    assert np.all(geo.climb[..., 1] == 0.0)  # in the plane of flight
    # glides are the lighter version of their path's colour
    assert geo.glide_colors.astype(float).mean() > geo.climb_colors.astype(float).mean()
    segs, cols = geo.merged([(S.dashed_segments((0, 0), (10, 0)), (1, 2, 3))])
    assert segs.shape == cols.shape and segs.dtype == np.float32 and cols.dtype == np.uint8


def test_simplified_paths_stay_within_the_tolerance(result):
    tol = 0.5
    tr = result.best.trajectory
    s = tr.switch_index
    segs, line = S.simplified_segments([(tr.x_m[:s], tr.h_m[:s]), (tr.x_m[s - 1:], tr.h_m[s - 1:])], tol)
    assert set(line.tolist()) == {0, 1} and len(segs) < tr.t_s.size / 2
    d = _distance_to_segments(np.column_stack([tr.x_m, tr.h_m]), segs)
    assert d.max() <= tol + 1e-6
    np.testing.assert_allclose(segs[0, 0], [tr.x_m[0], 0, tr.h_m[0]], atol=1e-4)
    np.testing.assert_allclose(segs[-1, 1], [tr.x_m[-1], 0, tr.h_m[-1]], atol=1e-4)


def test_climb_ends_at_the_switch_point(result):
    tr = result.best.trajectory
    c, g = S.candidate_segments(result.best)
    s = tr.switch_index - 1
    np.testing.assert_allclose(c[-1, 1], [tr.x_m[s], 0.0, tr.h_m[s]])
    np.testing.assert_allclose(g[0, 0], [tr.x_m[s], 0.0, tr.h_m[s]])
    np.testing.assert_allclose(g[-1, 1], [tr.x_m[-1], 0.0, tr.h_m[-1]])


def test_guides_pass_through_the_goal_and_the_start(result):
    g = S.guide_segments(result)
    (xa, ha), (xb, hb) = result.scenario.start_m, result.scenario.goal_m
    pts = g["best_glide"].reshape(-1, 3)
    h_at_b = np.interp(xb, pts[:, 0], pts[:, 2])
    assert h_at_b == pytest.approx(hb, abs=1e-6)
    slope = (pts[-1, 2] - pts[0, 2]) / (pts[-1, 0] - pts[0, 0])
    assert slope == pytest.approx(result.glide.slope, rel=1e-9)
    c = g["max_climb"].reshape(-1, 3)
    assert c[0, 0] == pytest.approx(xa) and c[0, 2] == pytest.approx(ha)


def test_robird_pose_follows_the_best_path(result):
    b = result.best
    pos, q = S.robird_pose(result, b, 0.0)
    assert pos[0] == pytest.approx(b.trajectory.x_m[0]) and pos[2] == pytest.approx(b.trajectory.h_m[0])
    assert np.linalg.norm(q) == pytest.approx(1.0)
    # climbing nose-up: the body x axis points up
    w, x, y, z = q
    nose_z = 2 * (x * z - w * y)
    assert np.sign(nose_z) == np.sign(b.pitch_rad)
    _, q2 = S.robird_pose(result, b, b.trajectory.t_s[-1])  # gliding at the best-glide pitch
    w, x, y, z = q2
    assert math.asin(2 * (x * z - w * y)) == pytest.approx(result.glide.pitch_rad, abs=1e-9)
    assert S.robird_pose(result, None, 0.0) is None


def test_mirrored_plan_flies_towards_minus_x():
    r = plan(dataclasses.replace(Scenario(), goal_m=(-300.0, 50.0)), Params())
    assert r.mirrored and r.best is not None
    _, q = S.robird_pose(r, r.best, 0.0)
    w, x, y, z = q
    nose_x = 1 - 2 * (y * y + z * z)
    assert nose_x < 0


def test_track_integrates_ground_speed():
    t = np.linspace(0, 10, 101)
    segs = S.track_segments(t, np.full(101, 12.0), np.linspace(40, 30, 101), x0_m=5.0)
    assert segs[0, 0, 0] == pytest.approx(5.0) and segs[-1, 1, 0] == pytest.approx(125.0)
    assert segs[-1, 1, 2] == pytest.approx(30.0)


def test_camera_frames_a_and_b():
    pos, look = S.frame_camera((0.0, 20.0), (300.0, 50.0))
    assert pos[1] < 0 and look[0] == pytest.approx(150.0)
    far, _ = S.frame_camera((0.0, 20.0), (900.0, 50.0))
    assert abs(far[1]) > abs(pos[1])


# --------------------------------------------------------------------------------------------------
# panels


def test_coefficient_ranges_around_the_preset():
    for name, v in (("CL1", 0.673), ("Cd1", -0.0082), ("CdL", 25.9), ("F_N", 8.94), ("Cd2", 0.0)):
        lo, hi, step = P.coefficient_range(name, v)
        assert lo < v < hi or (name in ("CdL", "F_N") and lo == 0.0 and v < hi)
        assert step > 0 and (hi - lo) / step >= 50
        if name in ("CdL", "F_N"):
            assert lo >= 0.0
    lo, hi, _ = P.coefficient_range("CL1", 0.673)
    assert lo <= 0.673 * 0.4 + 1e-9 and hi >= 0.673 * 1.6 - 1e-9  # +-60 %


def test_result_text_names_the_best_path_in_degrees_and_radians(result):
    text = P.format_result(Frame(version=7, inputs=Inputs(), result=result))
    b = result.best
    assert f"{b.pitch_rad:.4f} rad" in text and f"{math.degrees(b.pitch_rad):+.2f} deg" in text
    assert f"{b.energy_J:.1f} J" in text and f"{b.t_switch_s:.2f} s" in text and "Refined optimum" in text
    assert "update #7" in text
    warn = P.format_warnings(Frame(version=7, inputs=Inputs(), result=result))
    assert "top speed" in warn  # the seed's climb set passes it


def test_warnings_for_unreachable_goal_and_stalls():
    r = plan(dataclasses.replace(Scenario(), goal_m=(100.0, 400.0)), Params())
    text = P.format_warnings(Frame(version=1, inputs=Inputs(), result=r))
    assert "unreachable" in text and "slope" in text
    bad = Frame(version=2, inputs=Inputs(), result=None, error="airframe.mass_kg: must be > 0, got 0.0")
    assert "Invalid input" in P.format_warnings(bad) and "mass_kg" in P.format_warnings(bad)


def test_candidate_options_cheapest_first_and_stable(result):
    opts, where = P.candidate_options(result)
    assert opts[0] == P.NO_CANDIDATE and len(opts) == 1 + sum(c.ok for c in result.candidates)
    first = result.nearest_candidate(*where[opts[1]])
    assert first is result.best
    assert "J" not in opts[1]  # labels survive re-planning


def test_live_sensitivity_text(result):
    base = Params()
    changed = base.with_aero("climb", dataclasses.replace(base.climb, CL1=base.climb.CL1 * 1.3))
    r2 = plan(Scenario(), changed)
    f = Frame(version=3, inputs=Inputs(params=changed), result=r2, baseline=result)
    text = P.format_live_sensitivity(f, "seed-2018", base)
    assert "climb CL1 +30.0 %" in text and f"{result.best.energy_J:.1f}" in text and f"{r2.best.energy_J:.1f}" in text
    assert "Move a coefficient slider" in P.format_live_sensitivity(Frame(version=1, inputs=Inputs(coef_set="seed-2018", params=base),
                                                                          result=result),
                                                                    "seed-2018", base)


# --------------------------------------------------------------------------------------------------
# session: newest wins, no backlog, the final state always drawn


class RecordingView:
    def __init__(self):
        self.rendered: list[int] = []
        self.details: list[int] = []
        self.notes: list[tuple[str, str]] = []

    def render(self, frame):
        self.rendered.append(frame.version)

    def render_details(self, frame):
        self.details.append(frame.version)

    def notify(self, title, body, color="red"):
        self.notes.append((title, body))


def slow_planner(delay_s: float, calls: list):
    def planner(scenario, params, refine=True):
        calls.append(scenario.goal_m)
        time.sleep(delay_s)
        return plan(scenario, params, trajectories=False, refine=refine)
    return planner


def test_session_coalesces_rapid_inputs_and_draws_the_last():
    view, calls = RecordingView(), []
    s = Session(view, planner=slow_planner(0.05, calls))
    try:
        assert s.wait_idle(30)
        n0 = len(calls)
        threads = [threading.Thread(target=s.update, kwargs={"goal_m": (300.0, 40.0 + k)}) for k in range(40)]
        for t in threads:
            t.start()
            time.sleep(0.004)
        for t in threads:
            t.join()
        s.update(goal_m=(300.0, 55.0))
        assert s.wait_idle(30)
        assert s.frame.inputs.goal_m == (300.0, 55.0) and s.frame.result.scenario.goal_m == (300.0, 55.0)
        assert view.details[-1] == s.version  # the final state got its plots too
        assert len(calls) - n0 < 41 * 0.6  # most intermediate states were never planned
        assert view.rendered == sorted(view.rendered)  # never an older state after a newer one
        assert len(set(view.rendered)) < 41 * 0.6  # drawn: the few states planned (each with its refinement)
    finally:
        s.close()


def test_session_reuses_the_plan_for_view_only_changes():
    view, calls = RecordingView(), []
    s = Session(view, planner=slow_planner(0.0, calls))
    try:
        assert s.wait_idle(30)
        n = len(calls)
        s.update(selected=(0.0, 0.6))
        s.update(surface_power="cubic")
        assert s.wait_idle(30)
        assert len(calls) == n and s.frame.selected is not None
    finally:
        s.close()


def test_session_reports_invalid_inputs_and_keeps_going():
    view = RecordingView()
    s = Session(view)
    try:
        assert s.wait_idle(60)
        good = s.frame.result
        s.set_coefficient("climb", "CdL", -1.0)  # non-physical: the model refuses it
        assert s.wait_idle(30)
        assert s.frame.error and "CdL" in s.frame.error and s.frame.result is good
        s.reset_mode("climb")
        assert s.wait_idle(30)
        assert s.frame.error is None and s.frame.inputs.params == Params()
    finally:
        s.close()


def test_session_keeps_coefficient_sets_and_their_base():
    s = Session(RecordingView(), start=False)
    s.set_coefficient("glide", "CL2", 0.5)
    assert s.inputs.params.glide.CL2 == 0.5 and s.base_params().glide.CL2 == Params().glide.CL2
    fitted = Params().with_aero("glide", dataclasses.replace(Params().glide, CL2=0.42))
    s.add_coefficient_set("fit: x (glide)", fitted)
    assert s.inputs.coef_set == "fit: x (glide)" and s.inputs.params.glide.CL2 == 0.42
    s.set_airframe("mass_kg", 0.8)
    s.set_wind(x_m_s=-2.0)
    s.use_coefficient_set("seed-2018")
    assert s.inputs.params.airframe.mass_kg == 0.8 and s.inputs.params.wind.x_m_s == -2.0  # airframe and wind stay
    assert s.inputs.params.glide == Params().glide


def test_log_overlay_of_a_sample_log():
    path = ROOT / "sample_logs" / "synthetic_glide_calm.csv"
    if not path.exists():
        pytest.skip("sample_logs/ not generated")
    from dashboard.session import default_segment, load_log, log_overlay

    log = load_log(path.read_bytes(), name=path.name)
    i = default_segment(log)
    assert log.segments()[i].mode == "glide"
    ov = log_overlay(log, i, Params())
    assert ov.t_s[0] == pytest.approx(0.0) and ov.vx_sim_m_s.shape == ov.vx_m_s.shape
    assert np.isfinite(ov.mae_vx_m_s) and np.isfinite(ov.mae_vh_m_s)
    _valid(F.make_velocity_figure(None, overlay=ov))


def test_upload_cap_is_documented():
    assert MAX_UPLOAD_BYTES == 20 * 1024 * 1024
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "20 MB" in readme[readme.index("<!-- section:dashboard -->"):readme.index("<!-- /section:dashboard -->")]


def test_autopilot_uploads_load_with_their_own_cap():
    """An upload is an autopilot log by its content (its name only hints), is read by the model's loader
    like a CSV, and has its own cap, stated in the README's dashboard section."""
    from dashboard.session import MAX_AUTOPILOT_UPLOAD_BYTES, load_log, upload_is_autopilot_log

    logs = ROOT / "sample_logs"
    if not (logs / "synthetic_glide_wind.bin").exists():
        pytest.skip("sample_logs/ has no .bin/.tlog")
    for name in ("synthetic_glide_wind.bin", "synthetic_glide_wind.tlog"):
        data = (logs / name).read_bytes()
        assert upload_is_autopilot_log(name, data) and upload_is_autopilot_log("renamed.csv", data)
        log = load_log(data, name=name)
        assert log.name == name and "glide" in {g.mode for g in log.segments()}
        with pytest.raises(ValueError, match="limit|larger|MB|bytes"):
            load_log(data, name=name, max_bytes=len(data) - 1)
        from dashboard.session import default_segment, log_overlay

        ov = log_overlay(log, default_segment(log), Params())
        # an airspeed sensor: the model's evaluation compares airspeed (not vx), and the overlay says so
        assert ov.mode == "glide" and math.isfinite(ov.mae_airspeed_m_s) and "MAE airspeed" in ov.mae_text
    csv = (logs / "synthetic_glide_wind.csv").read_bytes()
    assert not upload_is_autopilot_log("named.bin", csv)  # CSV content is CSV (and keeps the CSV cap)
    assert upload_is_autopilot_log("cut.tlog", b"")  # nothing to go by but the name
    assert MAX_AUTOPILOT_UPLOAD_BYTES == 64 * 1024 * 1024 > MAX_UPLOAD_BYTES
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("<!-- section:dashboard -->"):readme.index("<!-- /section:dashboard -->")]
    assert "64 MB" in section and ".tlog" in section


# --------------------------------------------------------------------------------------------------
# the reach map (issue 12)


def test_reach_request_covers_a_and_b_and_ignores_b_inside_it():
    from dashboard.reach import REACH_RASTER_M, reach_request

    i = Inputs()
    r = reach_request(i, 8, 5)
    (x0, x1), (h0, h1) = r.x_range_m, r.h_range_m
    for x, h in (i.start_m, i.goal_m):
        assert x0 < x < x1 and h0 <= h < h1
    assert x0 % REACH_RASTER_M == 0 and x1 % REACH_RASTER_M == 0 and h0 == i.min_altitude_m
    assert r.cells == (8, 5) and r.scenario.goal_m == r.scenario.start_m  # B is marked, not planned
    assert reach_request(dataclasses.replace(i, goal_m=(310.0, 55.0)), 8, 5) == r  # B moved inside the map
    far = reach_request(dataclasses.replace(i, goal_m=(900.0, 50.0)), 8, 5)
    assert far != r and far.x_range_m[1] > 900.0
    assert reach_request(dataclasses.replace(i, start_m=(0.0, 25.0)), 8, 5) != r
    assert reach_request(dataclasses.replace(i, airspeed_m_s=11.0), 8, 5) != r
    with pytest.raises(ValueError, match="Reach cells along x"):
        reach_request(i, 500, 5)
    with pytest.raises(ValueError, match="Reach cells in altitude"):
        reach_request(i, 8, 2.5)


def test_reach_runner_newest_wins_and_a_replaced_map_stops():
    from dashboard.reach import ReachRunner, reach_request

    log, done, stopped = [], [], []
    release = threading.Event()

    def fake_map(scenario, params, should_stop=None, progress=None, cells=(1, 1), **kw):
        log.append(scenario.start_m)
        n = cells[0] * cells[1]
        for k in range(n):
            if should_stop():
                return "stopped"
            progress(k + 1, n)
            if scenario.start_m[1] == 20.0:
                release.wait(5.0)  # the first map runs until it is replaced
        return f"map {scenario.start_m}"

    runner = ReachRunner(lambda req, d, t: None, lambda req, res, err: done.append((req, res, err)),
                         lambda req: stopped.append(req), reach_fn=fake_map)
    try:
        a = reach_request(Inputs(), 4, 3)
        b = reach_request(Inputs(start_m=(0.0, 30.0)), 4, 3)
        assert runner.submit(a) and not runner.submit(a)  # the same map is not asked twice
        wait = time.monotonic() + 5
        while runner.running != a and time.monotonic() < wait:
            time.sleep(0.01)
        assert runner.running == a
        assert runner.submit(b)  # newer inputs: a stops at its next check, b follows
        release.set()
        assert runner.wait_idle(10)
        assert log == [a.scenario.start_m, b.scenario.start_m]
        assert stopped == [a] and [(r, res) for r, res, _ in done] == [(b, "map (0.0, 30.0)")]
        assert runner.maps_started == 2 and runner.maps_stopped == 1
        # invalidate stops a map of other inputs (and nothing when they match)
        release.clear()
        runner.submit(a)
        while runner.running != a and time.monotonic() < wait + 5:
            time.sleep(0.01)
        assert not runner.invalidate(a) and runner.invalidate(b)
        release.set()
        assert runner.wait_idle(10) and stopped == [a, a]
    finally:
        release.set()
        runner.close()


def test_reach_panel_figure_and_text_come_from_the_model():
    from model.studies.reach import reach_map

    from dashboard.reach import format_reach, reach_panel_figure, reach_request

    req = reach_request(Inputs(), 4, 3)
    r = reach_map(req.scenario, req.params, x_range_m=req.x_range_m, h_range_m=req.h_range_m, cells=req.cells,
                  scheduler="serial")
    fig = reach_panel_figure(r, (300.0, 50.0))
    _valid(fig)
    heat = [t for t in fig.data if t.type == "heatmap"]
    assert len(heat) == 1 and np.asarray(heat[0].z, dtype=float).shape == (3, 4)
    b = [t for t in fig.data if t.type == "scatter" and list(t.text) == ["B"]]
    assert b and (b[0].x[0], b[0].y[0]) == (300.0, 50.0)
    assert fig.layout.margin.autoexpand is False
    text = format_reach(r)
    assert "12 cells" in text and "cheapest plan" in text


# --------------------------------------------------------------------------------------------------
# mesh and CLI


def test_robird_mesh_is_a_falcon_of_the_right_span(tmp_path):
    v, f = build_robird_mesh()
    assert v[:, 1].max() - v[:, 1].min() == pytest.approx(SPAN_M, abs=1e-6)
    assert 0.4 < v[:, 0].max() - v[:, 0].min() < 0.8  # beak to tail
    assert f.max() < v.shape[0] and f.shape[1] == 3 and 100 < f.shape[0] < 2000  # low-poly
    v2, f2 = read_stl(write_stl(tmp_path / "r.stl", v, f))
    assert f2.shape == f.shape
    np.testing.assert_allclose(v2.reshape(-1, 3, 3), v[f], atol=1e-6)
    shipped = ROOT / "assets" / "robird.stl"
    assert shipped.exists(), "run python assets/make_robird_mesh.py"
    assert read_stl(shipped)[1].shape == f.shape


def test_cli_registers_the_dashboard_command():
    import argparse

    from dashboard.cli import register

    parser = argparse.ArgumentParser(prog="robird")
    sub = parser.add_subparsers(dest="command")
    register(sub)
    args = parser.parse_args(["dashboard"])
    assert args.host == "127.0.0.1" and args.port == 8080 and args.log is None and args.func is not None
    args = parser.parse_args(["dashboard", "--host", "0.0.0.0", "--port", "0", "--log", "a.csv", "--log", "b.csv"])
    assert args.host == "0.0.0.0" and args.port == 0 and args.log == ["a.csv", "b.csv"]


def test_default_log_is_a_shipped_sample(tmp_path):
    from dashboard.app import default_log_path

    p = default_log_path()
    if not (ROOT / "sample_logs").glob("*.csv"):
        assert p is None
    elif p is not None:
        assert p.parent == ROOT / "sample_logs" and ("climb" in p.stem or "glide" in p.stem)


def test_serve_refuses_a_missing_log():
    from dashboard.app import serve

    with pytest.raises(ValueError, match="--log nope.csv: file not found"):
        serve(port=0, log_paths=["nope.csv"])


def test_fit_summary_lists_coefficients_errors_and_mae():
    from dashboard.app import format_fit

    class Fit:
        coefficients = {"CL1": 0.672, "CdL": 26.75}
        stderr = {"CL1": 0.0058, "CdL": 4.2}
        mae = {"log.csv": {"vx_m_s": 0.213, "vh_m_s": 0.247}}
        success = True

    text = format_fit("fit: log.csv (climb)", "climb", Fit())
    assert "| CL1 | 0.672 | 0.0058 |" in text and "log.csv: vx 0.213, vh 0.247 m/s" in text
