"""The dashboard server: start-up, and the wiring of every tab's controls, scene and session.

``DashboardApp`` owns the viser server (bound to 127.0.0.1 unless told otherwise). Each browser tab
that connects gets a :class:`ClientApp`: its own controls (``client.gui``), its own scene
(``client.scene``), camera and :class:`dashboard.session.Session`, so one tab's drags never move
another's. This module is the one place where GUI callbacks are connected to session inputs.

How a value gets in (:meth:`ClientApp._number`, :meth:`ClientApp._choice`):

* the callback is ``async``: viser runs it on its event loop right after the message that changed
  the control, so it reads *that* message's value (a plain callback runs later on a thread pool and
  may read a newer or an older one: the "lost input" and "back-to-back uploads" of issue 14);
* the value is checked on the server against :mod:`dashboard.limits` (the browser's own limits are
  not a check: a raw websocket message bypasses them); a refused value is named in a notification and
  in the warnings, and the control goes back to the value in use;
* the session records it; planning happens on the session's worker, which calls back into
  :meth:`ClientApp.render` / :meth:`ClientApp.render_details` to draw. Drawing never writes a value
  into a control the user may be typing in: controls are set from the session only on explicit
  events (a drag, loading a scenario, a reset, a new coefficient set).

Every callback runs inside :meth:`ClientApp._guard`: an exception becomes a notification, never a
silent server-log traceback.
"""

from __future__ import annotations

import asyncio
import dataclasses
import math
import sys
import threading
import time
import traceback
from collections import deque
from pathlib import Path
from typing import Any, Callable, Sequence

from model.flight.params import Params, load_params
from model.flight.presets import DEFAULT_PRESET, get_preset, preset_names

from dashboard import downloads, plot_guard
from dashboard import figures as F
from dashboard.camera import CameraView
from dashboard import leg as G
from dashboard.limits import LIMITS, Limit
from dashboard.panels import (
    NO_CANDIDATE,
    Panels,
    candidate_options,
    format_badge,
    format_candidate,
    format_cheapest,
    format_findings,
    format_legend,
    format_live_sensitivity,
    format_log,
    format_mission,
    format_result,
    format_study_table,
    format_warnings,
    format_leg,
    md_escape,
)
from dashboard.persist import STORAGE_KEY, scenario_from_json, scenario_json
from dashboard.scene import SceneView, frame_camera, track_segments
from dashboard.session import (
    JOB_TIME_LIMIT_S,
    MAX_AUTOPILOT_UPLOAD_BYTES,
    MAX_LOGS,
    MAX_UPLOAD_BYTES,
    Frame,
    Inputs,
    PlanCache,
    Session,
    default_segment,
    load_log,
    upload_is_autopilot_log,
)
from dashboard.reach import (DEFAULT_REACH_CELLS_DASHBOARD, ReachRunner, format_reach, reach_panel_figure,
                             reach_request)
from dashboard.studies import study_api, summarize

__all__ = ["DashboardApp", "ClientApp", "DEFAULT_HOST", "DEFAULT_PORT", "default_log_path", "PLOT_PANEL_WIDTH"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080
#: The plot panel's width [px]; the control panel is viser's "medium" (320 px). At 1280 px the scene
#: keeps more than half the width; where it would not, the plot panel starts minimized.
PLOT_PANEL_WIDTH = 300
_ROOT = Path(__file__).resolve().parent.parent
_NO_LOG = "(none)"
REACH_OFF_TEXT = ("<small>Switch the map on to see, for every goal cell of the plane around A and B, the energy of "
                  "the cheapest plan from A (one plan per cell, in the background; re-planning never waits for "
                  "it, and it starts again when the inputs change).</small>")
_MAX_MESSAGE = 300


def default_log_path() -> Path | None:
    """The shipped sample log the dashboard opens with: a climb log of ``sample_logs/`` if there is one."""
    d = _ROOT / "sample_logs"
    logs = sorted(d.glob("*.csv")) if d.is_dir() else []
    for key in ("climb", "glide"):
        for p in logs:
            if key in p.stem.lower() and "bad" not in p.stem.lower() and "broken" not in p.stem.lower():
                return p
    return logs[0] if logs else None


def _same(a: tuple, b: tuple | None) -> bool:
    """Element-wise identity (plan results are big dataclasses: never compare them by value)."""
    return b is not None and len(a) == len(b) and all(x is y for x, y in zip(a, b))


def _one_line(text: object, limit: int = _MAX_MESSAGE) -> str:
    s = " ".join(str(text).split())
    return s if len(s) <= limit else s[: limit - 1] + "…"


class ClientApp:
    """One browser tab: controls, scene, camera, plots and session, wired together."""

    def __init__(self, app: "DashboardApp", client: Any):
        self.app = app
        self.client = client
        self._text_lock = threading.RLock()  # the worker's drawing against the GUI being built
        self.panels: Panels | None = None
        self._fig_keys: dict[str, tuple] = {}
        self._shown: dict[str, Any] = {}
        self._last_error: str | None = None
        self._toast = None
        self._toast_lock = threading.Lock()
        self.notices: deque[str] = deque(maxlen=3)  # refused inputs, shown in the warnings
        self._fly_stop = threading.Event()
        self._fly_thread: threading.Thread | None = None
        self._upload_lock = threading.Lock()
        self._sync_candidate = False
        self._stored = ""  # the scenario last written to the browser's storage
        self.study = None
        self.study_baseline = ""
        self.fits: dict[str, Any] = {}
        self._plots_built = False
        self._late_restore = None
        self._built = threading.Event()  # controls built and wired
        inputs, restored = self._initial_inputs()
        with client.atomic():
            self.scene = SceneView(client.scene, inputs.start_m, inputs.goal_m, details=False)
        self.camera = CameraView(client, locked=True)
        self.camera.set_locked(True, inputs.start_m, inputs.goal_m)
        self.session = Session(self, inputs=inputs, coef_sets=app.coef_sets_for(inputs), logs=dict(app.logs),
                               start=False, plan_cache=app.plan_cache)
        # paths first: the worker draws them (from the shared plan cache, at once, for the default
        # scenario) and they go out before the controls, so the browser paints them before it lays out
        # a hundred controls
        self.session._worker.start()
        end = time.monotonic() + 1.0
        while self.session.rendered_version < 1 and time.monotonic() < end:
            time.sleep(0.005)
        client.flush()
        with client.atomic():
            panels = Panels(client.gui, inputs, list(self.session.coef_sets), MAX_UPLOAD_BYTES / 2**20, MAX_LOGS,
                            autopilot_cap_mb=MAX_AUTOPILOT_UPLOAD_BYTES / 2**20)
            self._build_plot_panel(client.gui)
        with self._text_lock:
            self.panels = panels
            if inputs.params != self.session.coef_sets.get(inputs.coef_set):
                panels.recentre_coefficients(inputs.params, self.session.base_params(inputs))
            if self.session.frame is not None:
                self._draw_text(self.session.frame)
        self._wire()
        self._built.set()
        if restored:
            self._said_restored()
        if self.session.logs and inputs.log is None:
            first = next(iter(self.session.logs.values()))
            self.session.update(log=first.name, segment=default_segment(first))
        if self._late_restore is not None:
            threading.Thread(target=self._restore_late, name="dashboard-restore", daemon=True).start()

    def _initial_inputs(self) -> tuple[Inputs, bool]:
        """The defaults, or the scenario this browser kept (localStorage) when it is still valid.

        The browser answers within milliseconds when idle; a tab still busy unpacking the page may take
        seconds, and a planning tab must not wait for it: after a short wait the defaults go on screen
        and a late answer is applied if nothing was changed meanwhile."""
        base = self.app.initial_inputs()
        box: dict[str, Any] = {}

        def read() -> None:
            try:
                box["text"] = self.client.local_storage.get_item(STORAGE_KEY, timeout=10.0)
            except Exception:  # no answer, storage blocked, or the tab left already
                box["text"] = None

        reader = threading.Thread(target=read, name="dashboard-storage", daemon=True)
        reader.start()
        reader.join(0.05)
        if reader.is_alive():
            self._late_restore = reader, box
            return base, False
        restored = self._parse_stored(box.get("text"), base)
        return (restored, True) if restored is not None else (base, False)

    def _parse_stored(self, text: str | None, base: Inputs) -> Inputs | None:
        if not text:
            return None
        try:
            inputs, name, extra = scenario_from_json(text, base, self.app.coef_sets, source="stored scenario")
        except Exception:
            return None
        if extra is not None:
            self.app.extra_sets[name] = extra
        self._stored = text
        return inputs

    def _restore_late(self) -> None:
        """Apply a stored scenario that arrived after the tab opened, unless the user changed something."""
        reader, box = self._late_restore
        v0 = self.session.version
        reader.join()
        if self.session.closed or self.session.version != v0:
            return
        restored = self._parse_stored(box.get("text"), self.app.initial_inputs())
        if restored is None:
            return
        if restored.coef_set not in self.session.coef_sets and restored.coef_set in self.app.extra_sets:
            self.session.add_coefficient_set(restored.coef_set, self.app.extra_sets[restored.coef_set], select=False)
        self._guard("Restoring the scenario", lambda: self.apply_inputs(restored))
        self._said_restored()

    def _said_restored(self) -> None:
        text = "This browser's last scenario is back (Save > Reset to the defaults starts afresh)."
        self.panels.save_md.content = f"Scenario restored: {text}"
        self.notify("Scenario restored", text, color="blue")

    # ------------------------------------------------------------------------------------------
    # layout pieces that are not plain controls

    def _build_plot_panel(self, gui) -> None:
        """The plot panel, docked left, with one tab per figure; the plots themselves follow the first
        paths (plotly.js is ~4.7 MB), so the layout never moves once the tab is open."""
        self.plot_panel = gui.add_panel()
        self.plot_tabs: dict[str, Any] = {}
        self._placeholders: dict[str, Any] = {}
        for name in ("Velocity", "Energy", "Surface", "Thrust", "Study"):
            tab = self.plot_panel.add_tab(name)
            self.plot_tabs[name] = tab
            with tab:
                if name == "Surface":
                    self.surface_power = gui.add_dropdown("Surface power model", ["as planned", "linear", "quadratic",
                                                                                  "cubic"], initial_value="as planned")
                if name == "Study":
                    self.study_note = gui.add_markdown("Run the sensitivity study in the control panel's "
                                                       "*Sensitivity* tab.")
                self._placeholders[name] = gui.add_markdown("<small>The plot follows the first plan.</small>")
        self._add_map_tab(gui)
        self._build_reach_tab(gui)
        self.plot_panel.dock_left()
        self.plot_panel.set_width(PLOT_PANEL_WIDTH)
        self._layout_until = time.monotonic() + 60.0
        self.client.camera.on_update(self._check_layout)

    def _check_layout(self, cam) -> None:
        """Once the panels are docked (the browser reports its canvas after each resize): if the scene got
        less than half the window (a window narrower than about 1240 px), minimize the plot panel, once,
        in the tab's first minute (one click on its rail opens it again)."""
        if self._layout_until is None or time.monotonic() > self._layout_until:
            self._layout_until = None
            return
        try:
            w = float(cam.image_width)
        except Exception:
            return
        if 0 < w < PLOT_PANEL_WIDTH + 320:
            self._layout_until = None
            self.plot_panel.minimize()

    def _build_plots(self) -> None:
        gui = self.client.gui
        plot_guard.install(self.client)  # before plotly.js: a plot purged mid-draw must not throw in the page
        with self.plot_tabs["Velocity"]:
            # viser sizes a plot by its width x aspect (the layout's height is ignored): the aspects leave
            # each plot area ~250 px tall inside the figures' fixed margins
            self.fig_velocity = gui.add_plotly(F.make_velocity_figure(None), aspect=1.85)
        with self.plot_tabs["Energy"]:
            self.fig_energy = gui.add_plotly(F.make_energy_time_figure(None), aspect=1.45)
        with self.plot_tabs["Surface"]:
            self.fig_surface = gui.add_plotly(F.make_surface_figure(None), aspect=1.6)
        with self.plot_tabs["Thrust"]:
            self.fig_thrust = gui.add_plotly(F.empty_figure("Thrust study (figs 4.8-4.10)", "computed after each plan"),
                                             aspect=2.6)
        with self.plot_tabs["Study"]:
            self.fig_tornado = gui.add_plotly(F.empty_figure("Sensitivity (Table 4.3)", "no study yet"), aspect=1.2)
        self._build_map_plot(gui)
        for md in self._placeholders.values():
            md.remove()
        self._placeholders = {}
        if self.study is not None:
            self._show_tornado(self.study)

    def _add_map_tab(self, gui) -> None:
        """The plot panel's Map tab (issue 11): the leg on an OpenStreetMap style."""
        tab = self.plot_panel.add_tab("Map")
        self.plot_tabs["Map"] = tab
        with tab:
            self._placeholders["Map"] = gui.add_markdown("<small>The plot follows the first plan.</small>")

    def _build_map_plot(self, gui) -> None:
        with self.plot_tabs["Map"]:
            gui.add_markdown("<small>Map tiles load where this browser reaches the internet; the track and the "
                             "points draw without.</small>")
            self.fig_map = gui.add_plotly(_empty_map(), aspect=1.0)

    def _show_map(self, frame: Frame) -> None:
        """The leg's map, re-sent only when the leg or the plan changed."""
        key = (frame.leg, id(frame.result) if frame.leg is not None else None)
        if key == self._fig_keys.get("map"):
            return
        self._fig_keys["map"] = key
        if frame.leg is None:
            self.fig_map.figure = _empty_map()
            return
        from model.studies.leg_map import make_leg_map_figure

        r = frame.result if frame.error is None else None
        fig = make_leg_map_figure(frame.leg, r, title=f"{frame.leg.distance_m:.0f} m at {frame.leg.bearing_deg:.1f} deg")
        # the model's zoom frames the leg in a report-sized figure; the panel is about 280 px wide
        fig.update_layout(height=PLOT_PANEL_WIDTH + 40, title_font_size=13, map_zoom=max(fig.layout.map.zoom - 1.3, 1.0),
                          legend=dict(orientation="h", x=0.0, y=0.0, yanchor="top", font_size=10),
                          margin=dict(l=0, r=0, t=34, b=40))
        self.fig_map.figure = fig

    def _show_tornado(self, study) -> None:
        fig = F.make_tornado_study_figure(study)
        self.fig_tornado.aspect = max(1.0, float(fig.layout.height) / (PLOT_PANEL_WIDTH - 20))
        self.fig_tornado.figure = fig

    # ------------------------------------------------------------------------------------------
    # callbacks: checked on the server, recorded in the session, exceptions become notifications

    def _guard(self, what: str, fn: Callable[[], Any]) -> Any:
        try:
            return fn()
        except Exception as exc:
            traceback.print_exc(file=sys.stderr)
            self.notify(f"{what} failed", _one_line(f"{type(exc).__name__}: {exc}"))
            return None

    def _refuse(self, handle, message: str, value: Any) -> None:
        """A refused value: said in a notification and the warnings; the control shows ``value`` again."""
        self.notices.append(message)
        try:
            handle.value = value
        except Exception:
            pass
        self.notify("Input refused", _one_line(message) + " It was not used.", color="red")
        self._redraw_warnings()

    def _number(self, handle, limit: Limit | Callable[[], Limit], apply: Callable[[float], Any] | None = None,
                current: Callable[[], Any] | None = None) -> None:
        """Wire a slider or number box: checked against ``limit``; beyond the control's range but inside
        the hard bounds the range widens (the value is kept, never clamped), beyond those it is refused.
        Without ``apply`` the value is only checked (a control read when a button is pressed); a refused
        value goes back to ``current()``, by default the last one accepted."""
        last = [handle.value]

        def accept(v: float) -> None:
            last[0] = v
            if apply is not None:
                apply(v)

        async def cb(event) -> None:
            if event.client is None:
                return
            raw = handle.value  # this message's value: nothing else ran on the loop since it arrived
            self._guard(f"{handle.label}", lambda: self._take_number(handle, limit() if callable(limit) else limit,
                                                                     raw, accept, current or (lambda: last[0])))

        handle.on_update(cb)

    def _take_number(self, handle, lim: Limit, raw: Any, apply, current) -> None:
        try:
            v = lim.check(raw)
        except ValueError as exc:
            self._refuse(handle, str(exc), current())
            return
        lo, hi = getattr(handle, "min", None), getattr(handle, "max", None)
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            if lo is not None and v < lo:
                handle.min = v
            if hi is not None and v > hi:
                handle.max = v
            self.notify("Range widened", f"{lim.label}: {v:g} is beyond the slider's {lo:g} .. {hi:g}; the value is "
                        "kept and the slider stretched to show it.", color="yellow")
        apply(v)

    def _choice(self, handle, apply: Callable[[Any], Any], current: Callable[[], Any]) -> None:
        """Wire a dropdown or checkbox: a dropdown's value must be one of its options."""

        async def cb(event) -> None:
            if event.client is None:
                return
            value = handle.value
            options = getattr(handle, "options", None)
            if options is not None and value not in options:
                self._refuse(handle, f"{handle.label}: {str(value)[:60]!r} is not one of its options", current())
                return
            self._guard(f"{handle.label}", lambda: apply(value))

        handle.on_update(cb)

    def _click(self, handle, fn: Callable[[], Any]) -> None:
        handle.on_click(lambda _: self._guard(handle.label, fn))

    def _wire(self) -> None:
        p, s = self.panels, self.session
        L = LIMITS

        def point(which: str, axis: int):
            def apply(v: float) -> None:
                def fn(i: Inputs) -> Inputs:
                    pt = list(getattr(i, f"{which}_m"))
                    pt[axis] = float(v)
                    return dataclasses.replace(i, **{f"{which}_m": (pt[0], pt[1])})
                s.modify(fn)
                self._goal_follows()
                latest = s.inputs
                self.scene.set_handles(latest.start_m, latest.goal_m)
                self.camera.follow(latest.start_m, latest.goal_m)
            return apply

        for h, key, which, axis in ((p.start_x, "start_x", "start", 0), (p.start_h, "start_h", "start", 1),
                                    (p.goal_x, "goal_x", "goal", 0), (p.goal_h, "goal_h", "goal", 1)):
            self._number(h, L[key], point(which, axis), lambda w=which, a=axis: getattr(s.inputs, f"{w}_m")[a])

        def dragged(which: str):
            node = self.scene.start if which == "start" else self.scene.goal

            def cb(event):
                def pose(i: Inputs) -> Inputs:
                    # read the handle inside the session lock: out-of-order callbacks still end on the newest
                    # pose; on the number boxes' step (0.1 m), so the boxes show exactly the planned point
                    lx, lh = L[f"{which}_x"], L[f"{which}_h"]
                    x = min(max(round(round(float(node.position[0]) / lx.step) * lx.step, 6), lx.lo), lx.hi)
                    h = min(max(round(round(float(node.position[2]) / lh.step) * lh.step, 6), lh.lo), lh.hi)
                    return dataclasses.replace(i, **{f"{which}_m": (x, h)})

                def take():
                    s.modify(pose)
                    self._goal_follows()
                    latest = s.inputs
                    p.set_points(latest.start_m, latest.goal_m)  # a drag: nobody types in the boxes meanwhile
                    if getattr(event, "phase", None) == "end":
                        self.camera.follow(latest.start_m, latest.goal_m)
                self._guard("Drag", take)
            return cb

        self.scene.start.on_update(dragged("start"))
        self.scene.goal.on_update(dragged("goal"))
        self._click(p.frame_view, lambda: self.camera.frame(s.inputs.start_m, s.inputs.goal_m))
        self._choice(p.orbit, lambda v: self.camera.set_locked(not bool(v), s.inputs.start_m, s.inputs.goal_m),
                     lambda: not self.camera.locked)

        def power(v):
            s.update(power=v)
            p.cubic_a2.disabled = v != "cubic"

        self._choice(p.power, power, lambda: s.inputs.power)
        self._number(p.cubic_a2, L["cubic_a2_W"], lambda v: s.update(cubic_a2_W=v), lambda: s.inputs.cubic_a2_W)
        self._number(p.speed, L["airspeed_m_s"], lambda v: s.update(airspeed_m_s=v), lambda: s.inputs.airspeed_m_s)
        self._number(p.tol, L["tol_m"], lambda v: s.update(tol_m=v), lambda: s.inputs.tol_m)
        self._number(p.n_pitch, L["n_pitch"], lambda v: s.update(n_pitch=int(v)), lambda: s.inputs.n_pitch)
        self._number(p.n_thrust, L["n_thrust"], lambda v: s.update(n_thrust=int(v)), lambda: s.inputs.n_thrust)
        self._choice(p.show_all, lambda v: s.update(show_all=bool(v)), lambda: s.inputs.show_all)

        def chosen(label):
            where = self._shown.get("cand_where", {})
            s.update(selected=where.get(label) if label != NO_CANDIDATE else None)

        self._choice(p.cand, chosen, lambda: p.cand.value)
        self._number(p.pick_pitch, L["pick_pitch"])
        self._number(p.pick_thrust, L["pick_thrust"])

        def pick():
            self._sync_candidate = True
            s.update(selected=(L["pick_pitch"].check(p.pick_pitch.value), L["pick_thrust"].check(p.pick_thrust.value)))

        self._click(p.pick, pick)

        for mode, ctl in p.coef.items():
            for name, slider in ctl.sliders.items():
                def apply(v, m=mode, n=name):
                    s.set_coefficient(m, n, v)
                    if v < p.coef_limits[(m, n)].lo or v > p.coef_limits[(m, n)].hi:
                        p.coef_limits[(m, n)] = p.coef_limits[(m, n)].widened(v)
                    p.label_coefficient(m, n, v)

                self._number(slider, lambda m=mode, n=name: p.coef_limits[(m, n)], apply,
                             lambda m=mode, n=name: getattr(s.inputs.params.aero(m), n))

            def reset(m=mode):
                s.reset_mode(m)
                p.recentre_coefficients(s.inputs.params, s.base_params())

            self._click(ctl.reset, reset)

        def coef_set(name):
            if name not in s.coef_sets:
                raise ValueError(f"unknown coefficient set {name!r}")
            s.use_coefficient_set(name)
            p.recentre_coefficients(s.inputs.params, s.base_params())

        self._choice(p.coef_set, coef_set, lambda: s.inputs.coef_set)
        for h, field, key in ((p.mass, "mass_kg", "mass_kg"), (p.area, "area_m2", "area_m2"),
                              (p.rho, "rho_kg_m3", "rho_kg_m3")):
            self._number(h, L[key], lambda v, f=field: s.set_airframe(f, v),
                         lambda f=field: getattr(s.inputs.params.airframe, f))
        self._number(p.wind_x, L["wind_x"], lambda v: s.set_wind(x_m_s=v), lambda: s.inputs.params.wind.x_m_s)
        self._number(p.wind_h, L["wind_h"], lambda v: s.set_wind(h_m_s=v), lambda: s.inputs.params.wind.h_m_s)

        def reset_airframe():
            s.reset_airframe()
            p.set_airframe(s.inputs.params)

        self._click(p.reset_airframe, reset_airframe)

        self._number(p.study_pct, L["study_pct"])
        self._choice(p.study_set, lambda v: None, lambda: p.study_set.options[0])
        self._click(p.study_run, self.run_study)
        self._upload(p.upload, self.upload)

        def log_pick(name):
            if name != _NO_LOG and name not in s.logs:
                raise ValueError(f"no log {name!r} in this tab")
            s.update(log=None if name == _NO_LOG else name, segment=0)

        self._choice(p.log_pick, log_pick, lambda: s.inputs.log or _NO_LOG)

        def segment(label):
            labels = self._shown.get("segment_labels", [])
            s.update(segment=labels.index(label) if label in labels else 0)

        self._choice(p.segment, segment, lambda: p.segment.value)
        self._choice(p.show_track, lambda v: self._show_logs(self.session.frame) if self.session.frame else None,
                     lambda: True)
        self._choice(p.fit_wind, lambda v: None, lambda: False)
        self._click(p.fit, self.run_fit)
        self._click(p.play, self.toggle_fly)
        self._number(p.fly_t, L["fly_t"], lambda v: self._place_robird())
        self._number(p.robird_scale, L["robird_scale"], lambda v: self._place_robird())

        def surface_power(v):
            s.update(surface_power=None if v == "as planned" else v)

        self._choice(self.surface_power, surface_power, lambda: s.inputs.surface_power or "as planned")

        # save, load, downloads
        self._click(p.save_scenario, lambda: self.download(("robird-scenario.json",
                                                            scenario_json(s.inputs).encode("utf-8"))))
        self._upload(p.load_scenario, self.load_scenario)
        self._click(p.reset_scenario, self.reset_scenario)
        self._click(p.dl_plan_json, lambda: self.download(downloads.plan_json(self._result(), s.inputs.coef_set)))
        self._click(p.dl_plan_csv, lambda: self.download(downloads.path_csv(self._result())))
        self._click(p.dl_params, lambda: self.download(downloads.params_file(s.inputs.params, s.inputs.coef_set)))
        self._click(p.dl_study_csv, lambda: self.download(downloads.study_csv(self.study)))
        self._click(p.dl_study_html, lambda: self.download(downloads.study_html(self.study, self.study_baseline)))
        self._wire_constraints()
        self._wire_map()
        self._wire_reach()

    def _wire_constraints(self) -> None:
        """The minimum altitude and the minimum arrival airspeed (issue 13)."""
        p, s, L = self.panels, self.session, LIMITS

        def min_altitude(v: float) -> None:
            low = min(s.inputs.start_m[1], s.inputs.goal_m[1])
            if v > low:
                self._refuse(p.min_altitude, f"{L['min_altitude_m'].label}: {v:g} m is above A or B ({low:g} m); "
                             "lower it, or raise A and B first.", s.inputs.min_altitude_m)
                return
            s.update(min_altitude_m=v)

        self._number(p.min_altitude, L["min_altitude_m"], min_altitude, lambda: s.inputs.min_altitude_m)
        self._number(p.min_arrival, L["min_arrival_m_s"], lambda v: s.update(min_arrival_m_s=v),
                     lambda: s.inputs.min_arrival_m_s)

    def _leg_change(self, handle, fn: Callable[[Inputs], Inputs], current: Callable[[], Any]) -> None:
        """Apply a change of the leg; one the leg cannot take (B too far, at home, ...) is refused, named."""
        s = self.session
        try:
            s.modify(fn)
        except ValueError as exc:
            self._refuse(handle, str(exc), current())
            return
        latest = s.inputs
        with self.client.atomic():
            self.panels.set_points(latest.start_m, latest.goal_m)
            self.panels.set_leg(latest)
            self.scene.set_handles(latest.start_m, latest.goal_m)
        self.camera.follow(latest.start_m, latest.goal_m)

    def _goal_follows(self) -> None:
        """After A or B moved in the plane: B's latitude, longitude and shown altitude follow."""
        s = self.session
        if not s.inputs.leg.on_map:
            return
        try:
            s.modify(G.with_goal_position)
        except ValueError:  # a plane the map cannot take: the plan says why (frame.error)
            return
        with self.client.atomic():
            self.panels.set_leg(s.inputs)

    def _wire_map(self) -> None:
        """The Leg tab: the leg on the map, the wind by direction, the export (issue 11)."""
        p, s, L = self.panels, self.session, LIMITS
        leg = lambda: s.inputs.leg  # noqa: E731

        def on_map(v) -> None:
            self._leg_change(p.on_map, lambda i: G.on_map(i, bool(v)), lambda: leg().on_map)

        self._choice(p.on_map, on_map, lambda: leg().on_map)
        for h, key in ((p.home_lat, "home_lat_deg"), (p.home_lon, "home_lon_deg"), (p.home_alt, "home_alt_amsl_m")):
            self._number(h, L[key], lambda v, h=h, k=key: self._leg_change(h, lambda i: G.set_home(i, **{k: v}),
                                                                           lambda: getattr(leg(), k)),
                         lambda k=key: getattr(leg(), k))
        self._choice(p.keep, lambda v: s.modify(lambda i: dataclasses.replace(
            i, leg=dataclasses.replace(i.leg, keep=G.KEEP_OPTIONS[v]))), lambda: G.option_label(G.KEEP_OPTIONS, leg().keep))
        self._number(p.heading, L["heading_deg"],
                     lambda v: self._leg_change(p.heading, lambda i: G.move_goal(i, heading_deg=v),
                                                lambda: leg().heading_deg), lambda: leg().heading_deg)
        self._number(p.goal_lat, L["goal_lat_deg"],
                     lambda v: self._leg_change(p.goal_lat, lambda i: G.place_goal(i, lat_deg=v),
                                                lambda: p.goal_lat.value if leg().goal_lat_deg is None else leg().goal_lat_deg),
                     lambda: leg().goal_lat_deg or p.home_lat.value)
        self._number(p.goal_lon, L["goal_lon_deg"],
                     lambda v: self._leg_change(p.goal_lon, lambda i: G.place_goal(i, lon_deg=v),
                                                lambda: p.goal_lon.value if leg().goal_lon_deg is None else leg().goal_lon_deg),
                     lambda: leg().goal_lon_deg or p.home_lon.value)

        def alt_ref(v) -> None:
            s.modify(lambda i: dataclasses.replace(i, leg=dataclasses.replace(i.leg, alt_ref=G.ALT_REF_OPTIONS[v])))
            p.set_leg(s.inputs)  # the B altitude box reads in the new reference

        self._choice(p.alt_ref, alt_ref, lambda: G.option_label(G.ALT_REF_OPTIONS, leg().alt_ref))

        def goal_alt(v: float) -> None:
            h = round(G.goal_altitude_above_home(leg(), v), 6)
            shown = G.goal_altitude_shown(leg(), s.inputs.goal_m[1])
            try:
                L["goal_h"].check(h)
            except ValueError as exc:
                self._refuse(p.goal_alt, f"{L['goal_alt_m'].label}: {v:g} m is {h:g} m above home ({exc})", shown)
                return
            self._leg_change(p.goal_alt, lambda i: G.move_goal(i, goal_m=(i.goal_m[0], h)), lambda: shown)

        self._number(p.goal_alt, L["goal_alt_m"], goal_alt,
                     lambda: G.goal_altitude_shown(leg(), s.inputs.goal_m[1]))

        def wind_by_direction(v) -> None:
            s.modify(lambda i: dataclasses.replace(i, leg=dataclasses.replace(i.leg, wind_by_direction=bool(v))))
            p.wind_x.disabled = bool(v)

        self._choice(p.wind_dir_on, wind_by_direction, lambda: leg().wind_by_direction)
        for h, key in ((p.wind_speed, "wind_speed_m_s"), (p.wind_from, "wind_from_deg")):
            self._number(h, L[key], lambda v, k=key: s.modify(lambda i: dataclasses.replace(
                i, leg=dataclasses.replace(i.leg, **{k: float(v)}))), lambda k=key: getattr(leg(), k))
        for h, ext in ((p.export_plan, ".plan"), (p.export_wpl, ".waypoints"), (p.export_param, ".param")):
            self._click(h, lambda ext=ext: self.export(ext))

    def export(self, ext: str) -> None:
        """Send an autopilot file of the plan on screen (``.plan``, ``.waypoints``, ``.param``)."""
        f = self.session.frame
        if f is None or f.result is None:
            raise ValueError("no plan to export yet")
        if f.error:
            raise ValueError(f"the inputs are invalid ({f.error}); the plan on screen is not theirs")
        self.download(downloads.autopilot_file(f.result, f.leg, ext, self.session.inputs.coef_set, f.crosswind))

    def _upload(self, handle, take: Callable[[str, bytes], None]) -> None:
        """Wire an upload button: this upload's file is read at once (the next one replaces the handle's
        value), then checked off the event loop, one upload at a time."""

        async def cb(event) -> None:
            if event.client is None:
                return
            f = handle.value
            name, content = str(getattr(f, "name", "upload")), bytes(getattr(f, "content", b""))

            def work() -> None:
                with self._upload_lock:
                    self._guard(f"Upload of {name[:60]}", lambda: take(name, content))

            await asyncio.get_running_loop().run_in_executor(None, work)

        handle.on_upload(cb)

    def _result(self):
        f = self.session.frame
        return None if f is None else f.result

    def download(self, file: tuple[str, bytes]) -> None:
        name, content = file
        self.client.send_file_download(name, content, save_immediately=True)
        if self.panels is not None:
            self.panels.save_md.content = f"Sent **{md_escape(name)}** ({len(content) / 1024:.1f} KB)."

    # ------------------------------------------------------------------------------------------
    # drawing (called by the session's worker)

    def notify(self, title: str, body: str, color: str = "red") -> None:
        """One notification at a time per tab (a new one replaces the last, so they never pile up over the
        scene); red ones stay 10 s, others 5 s."""
        with self._toast_lock:
            old, self._toast = self._toast, None
            if old is not None:
                try:
                    old.remove()
                except Exception:
                    pass
            try:
                self._toast = self.client.add_notification(_one_line(title, 80), _one_line(body), color=color,
                                                           auto_close_seconds=10.0 if color == "red" else 5.0,
                                                           with_close_button=True)
            except Exception:  # the tab is gone
                pass

    def render(self, frame: Frame) -> None:
        """Scene and result panel: what must follow a slider at once."""
        r = frame.result
        with self.client.atomic():
            if r is not self._shown.get("result") or frame.inputs.show_all != self._shown.get("show_all"):
                self.scene.show_plan(r, show_candidates=frame.inputs.show_all)
                self._shown["result"] = r
                self._shown["show_all"] = frame.inputs.show_all
            self.scene.show_floor(frame.inputs.min_altitude_m, frame.inputs.start_m, frame.inputs.goal_m)
            if frame.selected is not self._shown.get("selected") or frame.new_plan:
                self.scene.show_selected(frame.selected)
                self._shown["selected"] = frame.selected
            with self._text_lock:
                if self.panels is not None:
                    self._draw_text(frame)
        if frame.error and frame.error != self._last_error:
            self.notify("Invalid input", frame.error)
        self._last_error = frame.error
        self._reach_inputs_changed(frame.inputs)

    def _draw_text(self, frame: Frame) -> None:
        p, r = self.panels, frame.result
        p.set_text(p.badge, format_badge(r))
        p.set_text(p.findings, format_findings(r))
        p.set_text(p.result_md, format_result(frame))
        key = None if r is None else (id(r), id(r.refined))
        if key != self._shown.get("mission"):
            self._shown["mission"] = key
            try:
                row = summarize(r)
            except Exception:  # a summary is a nicety; the plan is on screen already
                row = None
            p.set_text(p.mission_md, format_mission(row, study_api("DEFAULT_BATTERY_WH") if row is not None else None))
        p.set_text(p.warnings_md, format_warnings(frame, self.notices))
        p.set_text(p.leg_md, format_leg(frame.leg, frame.crosswind, frame.inputs))
        if r is not self._shown.get("legend"):
            self._shown["legend"] = r
            e = [c.energy_J for c in r.candidates if c.ok] if r is not None else []
            p.set_text(p.legend, format_legend((min(e), max(e)) if e else None))

    def _redraw_warnings(self) -> None:
        with self._text_lock:
            if self.panels is not None:
                self.panels.set_text(self.panels.warnings_md, format_warnings(self.session.frame, self.notices))

    def render_details(self, frame: Frame) -> None:
        """Plots, lists, the log overlay, the live sensitivity and the Robird: the settled state.

        Figures are rebuilt only when what they show changed, and each goes out in its own message
        after the scene, so the paths are never held up by them; a newer input stops the rest.
        """
        self._built.wait(30.0)  # the first details may come before the controls exist
        p, r, s = self.panels, frame.result, self.session
        if p is None:
            return
        if not self._plots_built:
            self._build_plots()  # plotly.js goes to the tab with the first plot, after the first paths
            self._plots_built = True
        opts, where = candidate_options(r)
        self._shown["cand_where"] = where
        with self.client.atomic():
            self.scene.add_details()  # labels, ticks and the Robird: after the first paths are out
            p.set_options(p.cand, opts)
            if self._sync_candidate and frame.selected is not None:  # "Inspect nearest" picked it
                self._sync_candidate = False
                p.set_value(p.cand, next((k for k, v in where.items()
                                          if v == (frame.selected.pitch_rad, frame.selected.thrust)), NO_CANDIDATE))
            p.set_text(p.cand_md, format_candidate(r, frame.selected))
            p.set_text(p.cheapest_md, format_cheapest(r))
            p.set_text(p.live_md, format_live_sensitivity(frame, frame.inputs.coef_set, s.base_params(frame.inputs)))
            p.set_options(p.coef_set, list(s.coef_sets))
            self._show_logs(frame)
            self._place_robird(frame)
        self._store(frame.inputs)
        self._guard("Reach map", lambda: self._reach_follow(frame.inputs))
        sp = frame.inputs.surface_power
        jobs = [
            ("velocity", (r, frame.selected, frame.overlay),
             lambda: F.make_velocity_figure(r, frame.selected, frame.overlay), self.fig_velocity),
            ("energy", (r, frame.selected), lambda: F.make_energy_time_figure(r, frame.selected), self.fig_energy),
            ("surface", (r, frame.selected, sp), lambda: F.make_surface_figure(r, sp, frame.selected), self.fig_surface),
            ("thrust", (frame.thrust,), lambda: F.make_thrust_study_figure(frame.thrust), self.fig_thrust),
        ]
        for name, key, make, handle in jobs:
            if frame.stale():
                return
            if name == "thrust" and frame.thrust is None:
                continue
            if _same(key, self._fig_keys.get(name)) and (name != "surface" or self._shown.get("surface_power") == sp):
                continue
            handle.figure = make()
            self._fig_keys[name] = key
            if name == "surface":
                self._shown["surface_power"] = sp
        if not frame.stale():
            self._show_map(frame)

    def _store(self, inputs: Inputs) -> None:
        """Keep the settled scenario in this browser's storage (a reload brings it back)."""
        if self.session.closed:
            return  # the tab is gone: a render finishing after it closed has nothing to store
        text = scenario_json(inputs)
        if text != self._stored:
            self._stored = text
            try:
                self.client.local_storage.set_item(STORAGE_KEY, text)
            except Exception:
                pass

    def _show_logs(self, frame: Frame | None) -> None:
        p, s = self.panels, self.session
        if frame is None or p is None:
            return
        names = [_NO_LOG] + list(s.logs)
        # the dropdown follows the session only when the session's log changed otherwise (an upload)
        moved = self._shown.get("log_choice", "unset") != s.inputs.log
        p.set_options(p.log_pick, names, (s.inputs.log or _NO_LOG) if moved else None)
        self._shown["log_choice"] = s.inputs.log
        log = s.logs.get(frame.inputs.log) if frame.inputs.log else None
        if log is None:
            p.set_options(p.segment, [_NO_LOG], _NO_LOG)
            p.set_text(p.log_md, "No log loaded." if not s.logs else "No log overlaid.")
            self._show_track(None, None)
            p.fit.disabled = True
            return
        try:
            segs = log.segments()
        except ValueError as exc:
            segs = []
            p.set_text(p.log_md, f"{md_escape(log.name)}: {md_escape(exc)}")
        labels = [f"#{i + 1} {g.mode} {g.t0_s:.1f}-{g.t1_s:.1f} s" for i, g in enumerate(segs)] or [_NO_LOG]
        self._shown["segment_labels"] = labels
        idx = min(frame.inputs.segment, len(labels) - 1)
        p.set_options(p.segment, labels, labels[idx] if p.segment.value not in labels else None)
        text = format_log(log)
        if frame.overlay is not None and frame.overlay.mae_text:
            text += (f"\n\nOverlay {md_escape(frame.overlay.name)} with the current coefficients: "
                     f"**{frame.overlay.mae_text}** (over the log's {frame.overlay.mode} segments)")
        p.set_text(p.log_md, text)
        p.fit.disabled = not segs
        if segs and bool(p.show_track.value):
            (xa, _), (xb, _) = frame.inputs.start_m, frame.inputs.goal_m
            self._show_track((log.name, idx, xa, xb >= xa), lambda: (
                track_segments(segs[idx].t_s, segs[idx].vx_m_s, segs[idx].altitude_m, xa, 1.0 if xb >= xa else -1.0),
                f"flight log {log.name[:40]} #{idx + 1} ({segs[idx].mode}): measured, not a plan"))
        else:
            self._show_track(None, None)

    def _show_track(self, key, make) -> None:
        """The log track in the scene, re-sent only when it changed (every new line geometry costs a redraw)."""
        if key == self._shown.get("track", "unset"):
            return
        self._shown["track"] = key
        if make is None:
            self.scene.show_track(None)
        else:
            self.scene.show_track(*make())

    # ------------------------------------------------------------------------------------------
    # the Robird

    def _place_robird(self, frame: Frame | None = None) -> None:
        frame = frame or self.session.frame
        r = None if frame is None else frame.result
        cand = None if r is None else r.best
        t_end = 0.0 if cand is None or cand.trajectory is None else float(cand.trajectory.t_s[-1])
        t = t_end * float(self.panels.fly_t.value) / 100.0
        self.scene.show_robird(r, cand, t, float(self.panels.robird_scale.value))

    def toggle_fly(self) -> None:
        """Fly the best path once (about 6 s whatever its length); pressing again stops."""
        if self._fly_thread is not None and self._fly_thread.is_alive():
            self._fly_stop.set()
            return
        self._fly_stop.clear()

        def fly() -> None:
            p = self.panels
            frame = self.session.frame
            r = None if frame is None else frame.result
            if r is None or r.best is None or r.best.trajectory is None:
                return
            t_end = float(r.best.trajectory.t_s[-1])
            n = 90
            for k in range(n + 1):
                if self._fly_stop.is_set() or self.session.closed:
                    break
                with self.client.atomic():
                    p.fly_t.value = round(100.0 * k / n, 1)
                    self.scene.show_robird(r, r.best, t_end * k / n, float(p.robird_scale.value))
                time.sleep(1.0 / 15.0)

        self._fly_thread = threading.Thread(target=fly, name="dashboard-fly", daemon=True)
        self._fly_thread.start()

    # ------------------------------------------------------------------------------------------
    # logs, scenarios, fitting and the study (slow work runs as session jobs)

    def _log_status(self, text: str) -> None:
        if self.panels is not None:
            self.panels.log_status.content = text

    def upload(self, name: str, content: bytes) -> None:
        """Check an uploaded log (CSV, or an autopilot log: .bin, .log, .tlog, .ulg) with the model's
        loader; a bad one is said in the Logs tab and a notification, never a crash."""
        shown = md_escape(name, 80)
        autopilot = upload_is_autopilot_log(name, content)
        cap = MAX_AUTOPILOT_UPLOAD_BYTES if autopilot else MAX_UPLOAD_BYTES
        if len(content) > cap:
            kind = "autopilot logs" if autopilot else "uploaded CSV logs"
            hint = ("; load a longer log with robird dashboard --log FILE (read from disk)" if autopilot
                    else "; cut the log to the flights you need")
            msg = (f"{name[:80]}: {len(content) / 2**20:.1f} MB is over the {cap / 2**20:.0f} MB "
                   f"limit for {kind}{hint}.")
            self._log_status(f"**Refused** {shown}: {len(content) / 2**20:.1f} MB is over the "
                             f"{cap / 2**20:.0f} MB limit for {kind}.")
            self.notify("Upload refused", msg)
            return
        self._log_status(f"Checking {shown} ...")
        try:
            log = load_log(content, name=name)  # refused by the loader, too, above the cap of its kind
        except ImportError:
            self.notify("Logs unavailable", "This installation has no flight-log loader (model.logs.load_log).")
            return
        except (ValueError, OverflowError, MemoryError, RecursionError) as exc:  # LogError names file, column, row
            msg = _one_line(exc)
            self._log_status(f"**Log rejected**: {md_escape(msg)}")
            self.notify("Log rejected", msg)
            return
        self.session.add_log(log)
        dropped = self.session.dropped_logs[:]
        self.session.dropped_logs.clear()
        note = f" (made room: {', '.join(d[:40] for d in dropped)} dropped)" if dropped else ""
        self._log_status(f"**Loaded** {md_escape(log.name, 80)}: {log.duration_s:.1f} s, "
                         f"{len(log.segments())} segments{md_escape(note)}")
        self.notify("Log loaded", f"{log.name[:80]}: {log.duration_s:.1f} s, {len(log.segments())} segments{note}",
                    color="green")

    def load_scenario(self, name: str, content: bytes) -> None:
        s = self.session
        inputs, set_name, extra = scenario_from_json(content, s.inputs, s.coef_sets, source=name[:80])
        if extra is not None:
            s.add_coefficient_set(set_name, extra, select=False)
        self.apply_inputs(inputs)
        self.notify("Scenario loaded", f"{name[:80]}: coefficient set {set_name[:60]}", color="green")

    def reset_scenario(self) -> None:
        self.apply_inputs(self.app.initial_inputs())
        self.notify("Defaults", "Start, goal, flight and coefficients are back to the defaults.", color="green")

    def apply_inputs(self, inputs: Inputs) -> None:
        """Replace this tab's scenario (keeping its logs and view choices) and set every control on it."""
        s, p = self.session, self.panels
        keep = {"log": s.inputs.log, "segment": s.inputs.segment, "surface_power": s.inputs.surface_power}
        latest = G.with_goal_position(dataclasses.replace(inputs, **keep))
        # the controls first, the session after: the page gets the new values before the plan drawn for
        # them (its "update #N"); the other way round a plan from the shared cache could overtake them
        with self.client.atomic():
            p.set_options(p.coef_set, list(s.coef_sets), latest.coef_set)
            p.set_points(latest.start_m, latest.goal_m)
            p.set_flight(latest)
            p.recentre_coefficients(latest.params, s.base_params(latest))
            p.set_airframe(latest.params)
            p.set_constraints(latest)
            p.set_leg(latest)
            self.scene.set_handles(latest.start_m, latest.goal_m)
        s.modify(lambda i: latest)
        self.camera.frame(latest.start_m, latest.goal_m)

    def run_fit(self) -> None:
        s, p = self.session, self.panels
        inputs = s.inputs
        log = s.logs.get(inputs.log) if inputs.log else None
        if log is None:
            self.notify("Nothing to fit", "Load or choose a flight log first.", color="yellow")
            return
        segs = log.segments()
        if not segs:
            self.notify("Nothing to fit", f"{log.name[:80]} has no climb or glide segment.", color="yellow")
            return
        mode = segs[min(inputs.segment, len(segs) - 1)].mode
        wind = bool(p.fit_wind.value)
        params = inputs.params

        def work():
            from model.logs.identify import fit

            return fit([log], mode, params, wind=wind)

        def done(res, err):
            p.fit.disabled = False
            if err is not None:
                self.notify("Fit failed", _one_line(f"{type(err).__name__}: {err}"))
                p.fit_md.content = f"Fit failed: {md_escape(err)}"
                return
            name = f"fit: {log.name[:60]} ({mode})"
            self.fits[name] = res
            s.add_coefficient_set(name, res.params, select=True)
            with self.client.atomic():
                p.set_options(p.coef_set, list(s.coef_sets), name)
                p.recentre_coefficients(s.inputs.params, s.base_params())
                p.fit_md.content = format_fit(name, mode, res)
            self.notify("Fitted", f"{name} added to the coefficient sets and selected.", color="green")

        if s.run_job("fit", work, done):
            p.fit.disabled = True
            p.fit_md.content = f"Fitting the {mode} coefficients to {md_escape(log.name)} ..."
        else:
            self.notify("Busy", f"{s.job_name} is still running.", color="yellow")

    def run_study(self) -> None:
        s, p = self.session, self.panels
        inputs = s.inputs
        coefs = (study_api("SEED_COEFFICIENTS") if p.study_set.value.startswith("seed")
                 else study_api("all_coefficients")())
        pct = LIMITS["study_pct"].check(p.study_pct.value)
        scenario, params = inputs.scenario(), inputs.params
        changed = params != s.base_params(inputs)
        baseline = (f"{inputs.coef_set}" + (" with this tab's slider changes" if changed else "") +
                    f", {scenario.grid.n_pitch} x {scenario.grid.n_thrust} grid, A {scenario.start_m}, B {scenario.goal_m}")
        stop = s.stopper(JOB_TIME_LIMIT_S)

        def progress(done, total):
            if stop():
                raise _Stopped("the study stopped: the tab closed or it ran past its time limit")
            p.study_progress.value = 100.0 * done / max(total, 1)

        def work():
            return study_api("sensitivity_study")(scenario, params, coefficients=coefs, changes_pct=(pct, -pct),
                                                  refine=True, progress=progress)

        def done(res, err):
            p.study_run.disabled = False
            p.study_progress.visible = False
            if err is not None:
                self.notify("Study failed", _one_line(f"{type(err).__name__}: {err}"))
                p.study_md.content = f"Study failed: {md_escape(err)}"
                return
            self.study = res
            self.study_baseline = baseline
            text = (f"Done: {res.n_plans} plans in {res.elapsed_s:.1f} s, every power model, "
                    f"{'refined' if res.refine else 'grid'} optimum, against **{md_escape(baseline)}**. "
                    "Tornado in the plot panel's *Study* tab.")
            if res.warnings:
                text += "\n\n" + "\n".join(f"- {w}" for w in res.warnings)
            with self.client.atomic():
                p.study_md.content = text
                p.study_table.content = format_study_table(res)
                p.dl_study_csv.disabled = False
                p.dl_study_html.disabled = False
                if self._plots_built:
                    self.study_note.content = text
                    self._show_tornado(res)

        if s.run_job("sensitivity study", work, done):
            p.study_run.disabled = True
            p.study_progress.value = 0.0
            p.study_progress.visible = True
            p.study_md.content = f"Running against {md_escape(baseline)} ..."
        else:
            self.notify("Busy", f"{s.job_name} is still running.", color="yellow")

    def close(self) -> None:
        self._fly_stop.set()
        self.session.close()
        if getattr(self, "reach", None) is not None:
            self.reach.close()

    # ------------------------------------------------------------------------------------------
    # the reach map (issue 12): a tab of the plot panel, computed on its own thread (dashboard/reach.py)

    def _build_reach_tab(self, gui) -> None:
        L = LIMITS
        nx, nh = DEFAULT_REACH_CELLS_DASHBOARD
        self._reach_cells = [nx, nh]
        self._reach_shown: tuple[Any, Any] | None = None  # (request, ReachMap) of the map on screen
        self._reach_drawn: tuple | None = None  # (map, goal) of the figure sent
        self.fig_reach = None
        self._reach_lock = threading.Lock()
        self.reach_tab = self.plot_panel.add_tab("Reach")
        with self.reach_tab:
            self.reach_on = gui.add_checkbox("Map the reach from A", False,
                                             hint="The cheapest plan from A to every cell of the plane, computed in "
                                                  "the background and again whenever the inputs change")
            self.reach_nx = gui.add_slider(L["reach_nx"].label, int(L["reach_nx"].lo), int(L["reach_nx"].hi), 1, nx)
            self.reach_nh = gui.add_slider(L["reach_nh"].label, int(L["reach_nh"].lo), int(L["reach_nh"].hi), 1, nh)
            self.reach_progress = gui.add_progress_bar(0.0, visible=False)
            self.reach_md = gui.add_markdown(REACH_OFF_TEXT)
        self.reach = ReachRunner(self._reach_progress, self._reach_done, self._reach_stopped)

    def _wire_reach(self) -> None:
        L = LIMITS

        def cells(axis: int):
            def apply(v: float) -> None:
                self._reach_cells[axis] = int(v)
                self._reach_follow()
            return apply

        self._choice(self.reach_on, lambda v: self._reach_follow(), lambda: bool(self.reach_on.value))
        self._number(self.reach_nx, L["reach_nx"], cells(0))
        self._number(self.reach_nh, L["reach_nh"], cells(1))

    def _reach_request(self, inputs: Inputs):
        """The map the tab's inputs ask for; None when the map is off or the inputs are invalid."""
        if not bool(self.reach_on.value):
            return None
        try:
            return reach_request(inputs, *self._reach_cells)
        except ValueError:
            return None

    def _reach_inputs_changed(self, inputs: Inputs) -> None:
        """Every new input: a map of other inputs stops at its next block of cells (it restarts, for the
        newest inputs, once they rest: :meth:`_reach_follow`)."""
        if getattr(self, "reach", None) is None:  # the first paths go out before the panels exist
            return
        if self.reach.invalidate(self._reach_request(inputs)):
            self.reach_md.content = "Stopped: the inputs changed. The map follows once they rest."

    def _reach_follow(self, inputs: Inputs | None = None) -> None:
        """Start the map of the settled inputs unless it is on screen or running (then only B's marker moves)."""
        inputs = self.session.inputs if inputs is None else inputs
        req = self._reach_request(inputs)
        self.reach.invalidate(req)
        if req is None:
            self.reach_progress.visible = False
            with self._reach_lock:  # an earlier map is no map of these inputs: hidden until a new one is drawn
                if self.fig_reach is not None and self._reach_drawn is not None:
                    self.fig_reach.visible = False
                    self._reach_drawn = None
            if not bool(self.reach_on.value):
                self.reach_md.content = REACH_OFF_TEXT
            else:
                self.reach_md.content = "No map: the inputs are invalid (see the warnings)."
            return
        if self._reach_shown is not None and self._reach_shown[0] == req:
            self._draw_reach(inputs.goal_m)
            return
        if self.reach.submit(req):
            with self.client.atomic():
                self.reach_progress.value = 0.0
                self.reach_progress.visible = True
                self.reach_md.content = (f"Computing the reach map: {req.cells[0] * req.cells[1]} cells, one plan each "
                                         "...")

    def _reach_progress(self, req, done: int, total: int) -> None:
        if req != self.reach.running:
            return
        with self.client.atomic():
            self.reach_progress.value = 100.0 * done / max(total, 1)
            self.reach_md.content = f"Computing the reach map: {done} of {total} cells ..."

    def _reach_done(self, req, reach, err) -> None:
        self.reach_progress.visible = False
        if err is not None:
            msg = _one_line(f"{type(err).__name__}: {err}")
            self.reach_md.content = f"Reach map failed: {md_escape(msg)}"
            self.notify("Reach map failed", msg)
            return
        self._reach_shown = (req, reach)
        self._draw_reach(self.session.inputs.goal_m)
        self.reach_md.content = format_reach(reach)

    def _reach_stopped(self, req) -> None:
        if not self.reach.busy():
            self.reach_progress.visible = False

    def _draw_reach(self, goal_m) -> None:
        """The map on screen with B where the inputs put it (a new figure only when either changed)."""
        with self._reach_lock:  # the map's thread (a new map) and the worker's (B moved) both draw
            reach = None if self._reach_shown is None else self._reach_shown[1]
            if reach is None:
                return
            key = (id(reach), tuple(goal_m))
            if key == self._reach_drawn:
                return
            fig = reach_panel_figure(reach, goal_m)
            if self.fig_reach is None:
                plot_guard.install(self.client)  # idempotent: the first plot of the tab may be this one
                with self.reach_tab:
                    self.fig_reach = self.client.gui.add_plotly(fig, aspect=1.25)
            else:
                self.fig_reach.figure = fig
                self.fig_reach.visible = True
            self._reach_drawn = key


def _empty_map():
    return F.empty_figure("Leg on the map", "tick 'Place the leg on the map' in the Leg tab")


class _Stopped(RuntimeError):
    """A study stopped at its next plan (the tab closed or it ran past its time limit)."""


def format_fit(name: str, mode: str, res: Any) -> str:
    """A fitted set (``model.logs.identify.FitResult``): coefficients with standard errors, MAE per log."""
    coefs = getattr(res, "coefficients", {}) or {}
    errs = getattr(res, "stderr", {}) or {}
    rows = "\n".join(f"| {k} | {v:.4g} | {errs.get(k, float('nan')):.2g} |" for k, v in coefs.items())
    mae = getattr(res, "mae", {}) or {}
    mae_s = "; ".join(f"{md_escape(log, 60)}: vx {m.get('vx_m_s', float('nan')):.3f}, vh {m.get('vh_m_s', float('nan')):.3f} m/s"
                      for log, m in mae.items()) if isinstance(mae, dict) else md_escape(mae)
    ok = "" if getattr(res, "success", True) else f" **(did not converge: {md_escape(getattr(res, 'message', ''))})**"
    return (f"**{md_escape(name)}**{ok}\n\nMAE {mae_s}\n\n| coefficient | value | std. error |\n|---|---|---|\n{rows}")


class DashboardApp:
    """The server and every connected tab.

    Parameters
    ----------
    host, port : where to listen (default 127.0.0.1:8080; port 0 picks a free port)
    params : the starting flight model (default: the :data:`model.flight.presets.DEFAULT_PRESET` preset)
    params_name : its name in the coefficient-set list
    logs : flight logs (``FlightLog``) every tab starts with
    """

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, params: Params | None = None,
                 params_name: str | None = None, logs: Sequence[Any] = (), label: str = "Robird planner",
                 environment_map: bool = True):
        import viser

        from model.flight import kernels

        from dashboard import scene

        kernels.warm_up()  # compiled kernels (cached on disk) before the first tab plans
        scene.warm_up()
        self.coef_sets: dict[str, Params] = {name: get_preset(name) for name in preset_names()}
        self.start_set = DEFAULT_PRESET
        if params is not None:
            self.start_set = params_name or "from --params"
            self.coef_sets = {self.start_set: params, **self.coef_sets}
        self.start_params = self.coef_sets[self.start_set]
        self.extra_sets: dict[str, Params] = {}  # sets restored from browsers' stored scenarios
        self.logs: dict[str, Any] = {getattr(g, "name", f"log {i + 1}"): g for i, g in enumerate(logs)}
        self.clients: dict[int, ClientApp] = {}
        self.plan_cache = PlanCache()
        self.server = viser.ViserServer(host=host, port=port, label=label, verbose=False)
        self.server.gui.configure_theme(control_width="medium", show_share_button=False, show_logo=False)
        self.server.gui.main_panel.dock_right()
        # a side view of a plane has nothing to cast shadows on; without them every redraw is far cheaper
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        if not environment_map:
            self.server.scene.configure_environment_map(None)
        pos, look = frame_camera(Inputs().start_m, Inputs().goal_m)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self.server.initial_camera.position = tuple(pos)
        self.server.initial_camera.look_at = tuple(look)
        self.server.initial_camera.fov = math.radians(40.0)
        self.server.initial_camera.near = 0.5
        self.server.initial_camera.far = 20000.0
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        # the default scenario's plan, ready before the first tab asks (every new tab starts there)
        self._warm = threading.Thread(target=self._warm_plan, name="dashboard-warm-plan", daemon=True)
        self._warm.start()

    def _warm_plan(self) -> None:
        from model.planning.planner import plan, refine_plan

        inputs = self.initial_inputs()
        try:
            r = plan(inputs.scenario(), inputs.params, refine=False)
            if r.kind == "climb-glide" and r.best is not None:
                r.refined = refine_plan(r)
            self.plan_cache.put((inputs.scenario(), inputs.params), r)
        except Exception:  # a tab plans for itself then, and says what went wrong
            pass

    def initial_inputs(self) -> Inputs:
        return Inputs(coef_set=self.start_set, params=self.start_params)

    def coef_sets_for(self, inputs: Inputs) -> dict[str, Params]:
        """The coefficient sets a new tab starts with (the restored scenario's own set, if it brought one)."""
        sets = dict(self.coef_sets)
        if inputs.coef_set in self.extra_sets:
            sets[inputs.coef_set] = self.extra_sets[inputs.coef_set]
        return sets

    @property
    def url(self) -> str:
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    def _connect(self, client) -> None:
        self.clients[client.client_id] = ClientApp(self, client)

    def _disconnect(self, client) -> None:
        c = self.clients.pop(client.client_id, None)
        if c is not None:
            c.close()

    def stop(self) -> None:
        for c in list(self.clients.values()):
            c.close()
        self.server.stop()


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, params_path: str | None = None,
          log_paths: Sequence[str] | None = None) -> int:
    """Start the dashboard and serve until interrupted (``robird dashboard``, ``python -m dashboard``)."""
    params = load_params(params_path) if params_path else None
    logs = []
    paths = list(log_paths) if log_paths is not None else [p for p in [default_log_path()] if p is not None]
    for path in paths:
        if not Path(path).is_file():
            raise ValueError(f"--log {path}: file not found")
        logs.append(load_log(str(path), name=Path(path).name))  # LogError (a ValueError) names the problem
    app = DashboardApp(host=host, port=port, params=params,
                       params_name=None if params_path is None else f"params: {Path(params_path).stem}", logs=logs)
    print(f"Robird dashboard at {app.url}  (Ctrl+C to stop)", flush=True)
    if not logs:
        print("  no flight log loaded (upload one in the Logs tab)", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()
    return 0
