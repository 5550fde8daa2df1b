"""The dashboard server: start-up, and the wiring of every tab's controls, scene and session.

``DashboardApp`` owns the viser server (bound to 127.0.0.1 unless told otherwise). Each browser tab
that connects gets a :class:`ClientApp`: its own controls (``client.gui``), its own scene
(``client.scene``) and its own :class:`dashboard.session.Session`, so one tab's drags never move
another's. This module is the one place where GUI callbacks are connected to session inputs; the
callbacks only record inputs (planning happens on the session's worker), and the worker calls back
into :meth:`ClientApp.render` / :meth:`ClientApp.render_details` to draw.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from pathlib import Path
from typing import Any, Sequence


from model.flight.params import Params, load_params
from model.flight.presets import DEFAULT_PRESET, get_preset, preset_names

from dashboard import figures as F
from dashboard.panels import (
    NO_CANDIDATE,
    Panels,
    candidate_options,
    format_candidate,
    format_live_sensitivity,
    format_log,
    format_result,
    format_warnings,
)
from dashboard.scene import SceneView, frame_camera, track_segments
from dashboard.session import MAX_UPLOAD_BYTES, Frame, Inputs, Session, default_segment, load_log

__all__ = ["DashboardApp", "ClientApp", "DEFAULT_HOST", "DEFAULT_PORT", "default_log_path"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080
_ROOT = Path(__file__).resolve().parent.parent
_NO_LOG = "(none)"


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


class ClientApp:
    """One browser tab: controls, scene, plots and session, wired together."""

    def __init__(self, app: "DashboardApp", client: Any):
        self.app = app
        self.client = client
        inputs = app.initial_inputs()
        gui = client.gui
        self._fig_keys: dict[str, tuple] = {}
        self._shown: dict[str, Any] = {}
        self._last_error: str | None = None
        self._fly_stop = threading.Event()
        self._fly_thread: threading.Thread | None = None
        self.study = None
        self.fits: dict[str, Any] = {}
        self._plots_built = False
        with client.atomic():
            self.panels = Panels(gui, inputs, list(app.coef_sets), MAX_UPLOAD_BYTES / 2**20)
            self.scene = SceneView(client.scene, inputs.start_m, inputs.goal_m)
        self.session = Session(self, inputs=inputs, coef_sets=app.coef_sets, logs=dict(app.logs), start=False)
        self._wire()
        if self.session.logs:
            first = next(iter(self.session.logs.values()))
            self.session.update(log=first.name, segment=default_segment(first))
        self.session._worker.start()

    # ------------------------------------------------------------------------------------------
    # layout pieces that are not plain controls

    def _build_plots(self, gui) -> None:
        """The plot panel, docked left: one tab per figure of the seed's chapter 4."""
        self.plot_panel = gui.add_panel()
        with self.plot_panel.add_tab("Velocity"):
            self.fig_velocity = gui.add_plotly(F.make_velocity_figure(None), aspect=1.15)
        with self.plot_panel.add_tab("Energy"):
            self.fig_energy = gui.add_plotly(F.make_energy_time_figure(None), aspect=1.05)
        with self.plot_panel.add_tab("Surface"):
            self.surface_power = gui.add_dropdown("Surface power model", ["as planned", "linear", "quadratic", "cubic"],
                                                  initial_value="as planned")
            self.fig_surface = gui.add_plotly(F.make_surface_figure(None), aspect=1.05)
        with self.plot_panel.add_tab("Thrust"):
            self.fig_thrust = gui.add_plotly(F.empty_figure("Thrust study (figs 4.8-4.10)", "computed after each plan"),
                                             aspect=2.0)
        with self.plot_panel.add_tab("Study"):
            self.study_note = gui.add_markdown("Run the sensitivity study in the control panel's *Sensitivity* tab.")
            self.fig_tornado = gui.add_plotly(F.empty_figure("Sensitivity (Table 4.3)", "no study yet"), aspect=2.2)
            self.fig_table = gui.add_plotly(F.empty_figure("Table 4.3", "no study yet", height=200), aspect=1.6)
        self.plot_panel.dock_left()
        self.plot_panel.set_width(440)

        def surface_power(event) -> None:
            if event.client is not None:
                self.session.update(surface_power=lambda: None if self.surface_power.value == "as planned"
                                    else self.surface_power.value)

        self.surface_power.on_update(surface_power)

    def frame_camera(self, start_m, goal_m) -> None:
        """Point this tab's camera at A and B from the side (new tabs start there via ``initial_camera``)."""
        pos, look = frame_camera(start_m, goal_m)
        cam = self.client.camera
        with self.client.atomic():
            cam.look_at = tuple(look)
            cam.position = tuple(pos)

    # ------------------------------------------------------------------------------------------
    # wiring: every callback records an input (or starts a job); nothing plans here

    def _wire(self) -> None:
        p, s = self.panels, self.session

        def user(fn):
            """Only changes made in the browser count (assignments from Python fire on_update too).

            Callbacks hand the session functions that read the handles (``lambda: h.value``): it calls
            them under its lock, so callbacks that run out of order still leave the newest value.
            """
            def cb(event):
                if event.client is None:
                    return
                fn(event)
            return cb

        def typed_points(_):
            s.update(start_m=lambda: (float(p.start_x.value), float(p.start_h.value)),
                     goal_m=lambda: (float(p.goal_x.value), float(p.goal_h.value)))
            latest = s.inputs
            self.scene.set_handles(latest.start_m, latest.goal_m)

        for h in (p.start_x, p.start_h, p.goal_x, p.goal_h):
            h.on_update(user(typed_points))

        def dragged(which: str):
            node = self.scene.start if which == "start" else self.scene.goal

            def cb(event):
                # read the handle inside the session lock: out-of-order callbacks still end on the newest pose
                s.modify(lambda i: dataclasses.replace(i, **{f"{which}_m": (round(float(node.position[0]), 3),
                                                                            round(max(float(node.position[2]), 0.0), 3))}))
            return cb

        self.scene.start.on_update(dragged("start"))
        self.scene.goal.on_update(dragged("goal"))
        p.frame_view.on_click(lambda _: self.frame_camera(s.inputs.start_m, s.inputs.goal_m))

        def power(_):
            s.update(power=lambda: p.power.value)
            p.cubic_a2.disabled = s.inputs.power != "cubic"

        p.power.on_update(user(power))
        p.cubic_a2.on_update(user(lambda _: s.update(cubic_a2_W=lambda: float(p.cubic_a2.value))))
        p.speed.on_update(user(lambda _: s.update(airspeed_m_s=lambda: float(p.speed.value))))
        p.tol.on_update(user(lambda _: s.update(tol_m=lambda: float(p.tol.value))))
        p.n_pitch.on_update(user(lambda _: s.update(n_pitch=lambda: int(p.n_pitch.value))))
        p.n_thrust.on_update(user(lambda _: s.update(n_thrust=lambda: int(p.n_thrust.value))))
        p.show_all.on_update(user(lambda _: s.update(show_all=lambda: bool(p.show_all.value))))

        def chosen(_):
            label = p.cand.value
            where = self._shown.get("cand_where", {})
            s.update(selected=where.get(label) if label != NO_CANDIDATE else None)

        p.cand.on_update(user(chosen))
        p.pick.on_click(lambda _: s.update(selected=(float(p.pick_pitch.value), float(p.pick_thrust.value))))

        for mode, ctl in p.coef.items():
            for name, slider in ctl.sliders.items():
                slider.on_update(user(lambda e, m=mode, n=name, h=slider: s.set_coefficient(m, n, lambda: float(h.value))))

            def reset(_, m=mode):
                s.reset_mode(m)
                p.set_coefficients(s.inputs.params)

            ctl.reset.on_click(reset)

        def coef_set(_):
            name = p.coef_set.value
            if name in s.coef_sets:
                s.use_coefficient_set(name)
                p.recentre_coefficients(s.inputs.params)

        p.coef_set.on_update(user(coef_set))
        for h, field in ((p.mass, "mass_kg"), (p.area, "area_m2"), (p.rho, "rho_kg_m3")):
            h.on_update(user(lambda e, f=field, h=h: s.set_airframe(f, lambda: float(h.value))))
        p.wind_x.on_update(user(lambda e: s.set_wind(x_m_s=lambda: float(p.wind_x.value))))
        p.wind_h.on_update(user(lambda e: s.set_wind(h_m_s=lambda: float(p.wind_h.value))))

        def reset_airframe(_):
            s.reset_airframe()
            p.set_airframe(s.inputs.params)

        p.reset_airframe.on_click(reset_airframe)

        p.study_run.on_click(lambda _: self.run_study())
        p.upload.on_upload(lambda e: self.upload(e.target.value.name, e.target.value.content))

        def log_pick(_):
            name = p.log_pick.value
            s.update(log=None if name == _NO_LOG else name, segment=0)

        p.log_pick.on_update(user(log_pick))

        def segment(_):
            label = p.segment.value
            idx = self._shown.get("segment_labels", []).index(label) if label in self._shown.get("segment_labels", []) else 0
            s.update(segment=idx)

        p.segment.on_update(user(segment))
        p.fit.on_click(lambda _: self.run_fit())
        p.play.on_click(lambda _: self.toggle_fly())
        p.fly_t.on_update(user(lambda _: self._place_robird()))
        p.robird_scale.on_update(user(lambda _: self._place_robird()))

    # ------------------------------------------------------------------------------------------
    # drawing (called by the session's worker)

    def notify(self, title: str, body: str, color: str = "red") -> None:
        self.client.add_notification(title, body, color=color, auto_close_seconds=10.0, with_close_button=True)

    def render(self, frame: Frame) -> None:
        """Scene and result panel: what must follow a slider at once."""
        p, r = self.panels, frame.result
        with self.client.atomic():
            if r is not self._shown.get("result") or frame.inputs.show_all != self._shown.get("show_all"):
                self.scene.show_plan(r, show_candidates=frame.inputs.show_all)
                self._shown["result"] = r
                self._shown["show_all"] = frame.inputs.show_all
            if frame.selected is not self._shown.get("selected") or frame.new_plan:
                self.scene.show_selected(frame.selected)
                self._shown["selected"] = frame.selected
            p.result_md.content = format_result(frame)
            p.warnings_md.content = format_warnings(frame)
            latest = self.session.inputs  # controls follow the newest inputs, not this frame's snapshot
            p.set_points(latest.start_m, latest.goal_m)
        if frame.error and frame.error != self._last_error:
            self.notify("Invalid input", frame.error)
        self._last_error = frame.error

    def render_details(self, frame: Frame) -> None:
        """Plots, lists, the log overlay, the live sensitivity and the Robird: the settled state.

        Figures are rebuilt only when what they show changed, and each goes out in its own message
        after the scene, so the paths are never held up by them; a newer input stops the rest.
        """
        p, r, s = self.panels, frame.result, self.session
        if not self._plots_built:
            # after the first paths are on screen: plotly.js (~4.7 MB) goes to the tab with the first plot
            self._build_plots(self.client.gui)
            self._plots_built = True
        opts, where = candidate_options(r)
        self._shown["cand_where"] = where
        with self.client.atomic():
            chosen = NO_CANDIDATE
            if frame.inputs.selected is not None and frame.selected is not None:
                chosen = next((k for k, v in where.items() if v == (frame.selected.pitch_rad, frame.selected.thrust)),
                              NO_CANDIDATE)
            p.set_options(p.cand, opts, chosen)
            p.set_text(p.cand_md, format_candidate(r, frame.selected))
            p.set_text(p.live_md, format_live_sensitivity(frame, frame.inputs.coef_set, s.base_params(frame.inputs)))
            latest = s.inputs  # a choice made while this frame was drawn must not flip back
            p.set_options(p.coef_set, list(s.coef_sets), latest.coef_set)
            self._show_logs(frame)
            self._place_robird(frame)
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

    def _show_logs(self, frame: Frame) -> None:
        p, s = self.panels, self.session
        names = [_NO_LOG] + list(s.logs)
        p.set_options(p.log_pick, names, s.inputs.log or _NO_LOG)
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
            p.set_text(p.log_md, f"{log.name}: {exc}")
        labels = [f"#{i + 1} {g.mode} {g.t0_s:.1f}-{g.t1_s:.1f} s" for i, g in enumerate(segs)] or [_NO_LOG]
        self._shown["segment_labels"] = labels
        idx = min(frame.inputs.segment, len(labels) - 1)
        p.set_options(p.segment, labels, labels[idx])
        text = format_log(log)
        if frame.overlay is not None and frame.overlay.mae_text:
            text += (f"\n\nOverlay {frame.overlay.name} with the current coefficients: **{frame.overlay.mae_text}** "
                     f"(over the log's {frame.overlay.mode} segments)")
        p.set_text(p.log_md, text)
        p.fit.disabled = not segs
        if segs:
            (xa, _), (xb, _) = frame.inputs.start_m, frame.inputs.goal_m
            self._show_track((log.name, idx, xa, xb >= xa), lambda: (
                track_segments(segs[idx].t_s, segs[idx].vx_m_s, segs[idx].altitude_m, xa, 1.0 if xb >= xa else -1.0),
                f"log {log.name} #{idx + 1} ({segs[idx].mode})"))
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
    # logs, fitting and the study (slow work runs as session jobs)

    def upload(self, name: str, content: bytes) -> None:
        """Check an uploaded CSV with the model's loader; a bad one becomes a notification, never a crash."""
        if len(content) > MAX_UPLOAD_BYTES:
            self.notify("Upload refused", f"{name}: {len(content) / 2**20:.1f} MB is over the {MAX_UPLOAD_BYTES / 2**20:.0f} MB "
                                          "limit for uploaded logs; cut the log to the flights you need.")
            return
        try:
            log = load_log(content, name=name)
        except ImportError:
            self.notify("Logs unavailable", "This installation has no flight-log loader (model.logs.load_log).")
            return
        except ValueError as exc:  # model.logs.LogError names the file, the column and the row
            self.notify("Log rejected", str(exc))
            return
        self.session.add_log(log)
        self.notify("Log loaded", f"{log.name}: {log.duration_s:.1f} s, {len(log.segments())} segments", color="green")

    def run_fit(self) -> None:
        s, p = self.session, self.panels
        inputs = s.inputs
        log = s.logs.get(inputs.log) if inputs.log else None
        if log is None:
            self.notify("Nothing to fit", "Load or choose a flight log first.", color="yellow")
            return
        segs = log.segments()
        if not segs:
            self.notify("Nothing to fit", f"{log.name} has no climb or glide segment.", color="yellow")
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
                self.notify("Fit failed", f"{type(err).__name__}: {err}")
                p.fit_md.content = f"Fit failed: {err}"
                return
            name = f"fit: {log.name} ({mode})"
            self.fits[name] = res
            s.add_coefficient_set(name, res.params, select=True)
            with self.client.atomic():
                p.recentre_coefficients(s.inputs.params)
                p.fit_md.content = format_fit(name, mode, res)
            self.notify("Fitted", f"{name} added to the coefficient sets and selected.", color="green")

        if s.run_job("fit", work, done):
            p.fit.disabled = True
            p.fit_md.content = f"Fitting the {mode} coefficients to {log.name} ..."
        else:
            self.notify("Busy", f"{s.job_name} is still running.", color="yellow")

    def run_study(self) -> None:
        from model.studies import sensitivity as studies

        s, p = self.session, self.panels
        inputs = s.inputs
        coefs = studies.SEED_COEFFICIENTS if p.study_set.value.startswith("seed") else studies.all_coefficients()
        pct = float(p.study_pct.value)
        scenario, params = inputs.scenario(), inputs.params

        def progress(done, total):
            p.study_progress.value = 100.0 * done / max(total, 1)

        def work():
            return studies.sensitivity_study(scenario, params, coefficients=coefs, changes_pct=(pct, -pct),
                                             refine=True, progress=progress)

        def done(res, err):
            p.study_run.disabled = False
            p.study_progress.visible = False
            if err is not None:
                self.notify("Study failed", f"{type(err).__name__}: {err}")
                p.study_md.content = f"Study failed: {err}"
                return
            self.study = res
            text = (f"Done: {res.n_plans} plans in {res.elapsed_s:.1f} s, every power model, "
                    f"{'refined' if res.refine else 'grid'} optimum. Table and tornado in the plot panel's *Study* tab.")
            if res.warnings:
                text += "\n\n" + "\n".join(f"- {w}" for w in res.warnings)
            p.study_md.content = text
            if self._plots_built:
                self.study_note.content = text
                self.fig_tornado.figure = F.make_tornado_study_figure(res)
                self.fig_table.figure = F.make_sensitivity_table_figure(res)

        if s.run_job("sensitivity study", work, done):
            p.study_run.disabled = True
            p.study_progress.value = 0.0
            p.study_progress.visible = True
            p.study_md.content = "Running ..."
        else:
            self.notify("Busy", f"{s.job_name} is still running.", color="yellow")

    def close(self) -> None:
        self._fly_stop.set()
        self.session.close()


def format_fit(name: str, mode: str, res: Any) -> str:
    """A fitted set (``model.logs.identify.FitResult``): coefficients with standard errors, MAE per log."""
    coefs = getattr(res, "coefficients", {}) or {}
    errs = getattr(res, "stderr", {}) or {}
    rows = "\n".join(f"| {k} | {v:.4g} | {errs.get(k, float('nan')):.2g} |" for k, v in coefs.items())
    mae = getattr(res, "mae", {}) or {}
    mae_s = "; ".join(f"{log}: vx {m.get('vx_m_s', float('nan')):.3f}, vh {m.get('vh_m_s', float('nan')):.3f} m/s"
                      for log, m in mae.items()) if isinstance(mae, dict) else str(mae)
    ok = "" if getattr(res, "success", True) else f" **(did not converge: {getattr(res, 'message', '')})**"
    return (f"**{name}**{ok}\n\nMAE {mae_s}\n\n| coefficient | value | std. error |\n|---|---|---|\n{rows}")


class DashboardApp:
    """The server and every connected tab.

    Parameters
    ----------
    host, port : where to listen (default 127.0.0.1:8080; port 0 picks a free port)
    params : the starting flight model (default: the preset ``DEFAULT_PRESET``)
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
        self.logs: dict[str, Any] = {getattr(g, "name", f"log {i + 1}"): g for i, g in enumerate(logs)}
        self.clients: dict[int, ClientApp] = {}
        self.server = viser.ViserServer(host=host, port=port, label=label, verbose=False)
        self.server.gui.configure_theme(control_width="large", show_share_button=False, show_logo=False)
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

    def initial_inputs(self) -> Inputs:
        return Inputs(coef_set=self.start_set, params=self.start_params)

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
