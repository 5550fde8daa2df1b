"""One browser tab's state and its newest-wins worker.

GUI callbacks (which viser runs on a thread pool, concurrently and possibly out of order) only
record the newest inputs here (:meth:`Session.update` and friends, all under one lock, each bumping a
version). One worker thread per tab takes the newest inputs, plans with :func:`model.planning.planner.plan`
and hands a :class:`Frame` to the view in two steps:

1. ``view.render(frame)`` -- the scene (paths, markers) and the result panel, right after the grid plan
   (``plan(..., refine=False)``), and again with the refined optimum (``refine_plan``) just after;
2. ``view.render_details(frame)`` -- the plots, the log overlay and the live sensitivity, once the inputs
   have rested for ``details_delay_s`` (0.25 s) and only if no newer input arrived (otherwise the
   worker goes straight on to the newest inputs).

So rapid drags coalesce: inputs that arrive while a plan runs replace each other, nothing queues up,
and the last state is always fully drawn. Slow jobs (the sensitivity study, fitting a log) run on a
second thread, one at a time, and never block re-planning.

Every plan is bounded: the planner is asked to stop (``should_stop``, checked between its batched
integrator calls) when the tab closes or after :data:`PLAN_TIME_LIMIT_S`; a study stops at its next
plan when the tab closes. Plans are shared between tabs through a small cache (:class:`PlanCache`):
a new tab on the default scenario draws its paths without planning again.

Nothing here touches viser: the view is any object with ``render``, ``render_details`` and
``notify`` (``tests/test_dashboard_figures.py`` drives a session with a recording view).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import sys
import threading
import time
import traceback
from collections import OrderedDict, deque
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from model.flight.params import Params, Wind
from model.flight.presets import DEFAULT_PRESET, get_preset, preset_names
from model.planning.planner import Grid, PlanCancelled, PlanResult, Scenario, plan, refine_plan

from dashboard.figures import LogOverlay
from dashboard.leg import LegInputs, leg_of, plane_params, wind_of

__all__ = ["Inputs", "Frame", "Session", "View", "PlanCache", "MAX_UPLOAD_BYTES", "MAX_AUTOPILOT_UPLOAD_BYTES",
           "AUTOPILOT_SUFFIXES", "upload_is_autopilot_log", "MAX_LOGS", "DEFAULT_GRID",
           "PLAN_TIME_LIMIT_S", "JOB_TIME_LIMIT_S"]

#: Uploaded CSV logs larger than this are refused (viser holds an upload in memory whole).
MAX_UPLOAD_BYTES = 20 * 1024 * 1024
#: Uploaded autopilot logs (DataFlash ``.bin``/``.log``, telemetry ``.tlog``, PX4 ``.ulg``) larger than
#: this are refused: viser holds the upload in memory whole (and the tab copies it once to read it), so
#: the cap is what a tab can hold, not what the reader can read (``--log`` streams up to 4 GB from
#: disk). 64 MB is a 15-minute Robird flight with fast IMU logging (about 218 MB per hour, see
#: the README's *Autopilot logs*), a day of telemetry.
MAX_AUTOPILOT_UPLOAD_BYTES = 64 * 1024 * 1024
#: The suffixes of the autopilot formats ``model.logs.load_log`` reads (the content decides, these hint).
AUTOPILOT_SUFFIXES = (".bin", ".log", ".tlog", ".ulg")
#: Logs one tab keeps; a further one replaces the oldest (each parsed log holds its arrays in memory).
MAX_LOGS = 4
#: A plan (grid or refinement) that runs longer is stopped and reported, never left running.
PLAN_TIME_LIMIT_S = 20.0
#: A sensitivity study that runs longer is stopped at its next plan.
JOB_TIME_LIMIT_S = 300.0
DEFAULT_GRID = Grid()


class PlanCache:
    """Plans by (scenario, params), shared by every tab of a server (least recently used out).

    Plan results are treated as read-only once drawn; the one later change, filling in ``refined``,
    gives the same answer whichever tab makes it.
    """

    def __init__(self, size: int = 16):
        self.size = int(size)
        self._items: OrderedDict[Any, PlanResult] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Any) -> PlanResult | None:
        with self._lock:
            r = self._items.get(key)
            if r is not None:
                self._items.move_to_end(key)
            return r

    def put(self, key: Any, result: PlanResult) -> None:
        with self._lock:
            self._items[key] = result
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)


def _accepts(fn: Callable, name: str) -> bool:
    """Whether ``fn`` takes a keyword ``name`` (test doubles of the planner may not)."""
    try:
        ps = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return name in ps or any(p.kind is inspect.Parameter.VAR_KEYWORD for p in ps.values())


@dataclass(frozen=True)
class Inputs:
    """Everything one tab has chosen. Frozen: every change makes a new one (hashable, comparable)."""

    start_m: tuple[float, float] = Scenario().start_m
    goal_m: tuple[float, float] = Scenario().goal_m
    airspeed_m_s: float = Scenario().airspeed_m_s
    power: str = Scenario().power
    cubic_a2_W: float = Scenario().cubic_a2_W
    n_pitch: int = DEFAULT_GRID.n_pitch
    n_thrust: int = DEFAULT_GRID.n_thrust
    tol_m: float = Scenario().tol_m
    coef_set: str = DEFAULT_PRESET
    params: Params = field(default_factory=lambda: get_preset(DEFAULT_PRESET))
    #: (pitch [rad], throttle) of the inspected candidate; None inspects nothing beyond the best
    selected: tuple[float, float] | None = None
    #: power model of the energy-surface plot; None follows ``power``
    surface_power: str | None = None
    #: the overlaid flight log and its segment index (None: no overlay)
    log: str | None = None
    segment: int = 0
    #: draw every feasible path (else the best, and the inspected one, only)
    show_all: bool = True
    #: lowest altitude any path may fly [m] (above the datum: home's ground on the map)
    min_altitude_m: float = Scenario().min_altitude_m
    #: least airspeed at B [m/s]; 0 sets no limit
    min_arrival_m_s: float = 0.0
    #: the leg on the map and the wind by direction (:mod:`dashboard.leg`)
    leg: LegInputs = LegInputs()

    def scenario(self) -> Scenario:
        grid = dataclasses.replace(DEFAULT_GRID, n_pitch=int(self.n_pitch), n_thrust=int(self.n_thrust))
        return Scenario(start_m=tuple(map(float, self.start_m)), goal_m=tuple(map(float, self.goal_m)),
                        airspeed_m_s=float(self.airspeed_m_s), power=self.power, cubic_a2_W=float(self.cubic_a2_W),
                        grid=grid, tol_m=float(self.tol_m), min_altitude_m=float(self.min_altitude_m),
                        min_arrival_airspeed_m_s=float(self.min_arrival_m_s) if self.min_arrival_m_s > 0 else None)

    def plan_params(self, params: Params | None = None) -> Params:
        """The parameters planned with: ``params`` (default this tab's) with the wind along the heading
        when the wind is given by direction."""
        return plane_params(self, params)

    def geo_leg(self):
        """The leg on the map (a :class:`model.planning.geo.GeoLeg`), None when it is not on the map."""
        return leg_of(self)


@dataclass
class Frame:
    """What the view draws for one input version."""

    version: int
    inputs: Inputs
    result: PlanResult | None  # the newest good plan (may be older than ``inputs`` when those are invalid)
    error: str | None = None  # why the newest inputs could not be planned
    new_plan: bool = False  # ``result`` was computed for this frame (not reused)
    selected: Any = None  # the inspected Candidate, if any
    overlay: LogOverlay | None = None
    overlay_error: str | None = None
    baseline: PlanResult | None = None  # the plan with the unchanged coefficient set (live sensitivity)
    thrust: Any = None  # model.studies.thrust.ThrustStudy of the current flight model (figures 4.8-4.10)
    plan_ms: float = math.nan
    t_input: float = math.nan  # perf_counter() when the newest input arrived
    stale: Callable[[], bool] = lambda: False  # a newer input is waiting: the view may stop drawing details
    leg: Any = None  # model.planning.geo.GeoLeg of the inputs, when the leg is on the map
    crosswind: Any = None  # model.planning.wind.CrosswindReport of the flown path, when the wind is by direction


def _now(v: Any) -> Any:
    return v() if callable(v) else v


class View(Protocol):
    def render(self, frame: Frame) -> None: ...

    def render_details(self, frame: Frame) -> None: ...

    def notify(self, title: str, body: str, color: str = "red") -> None: ...


class Session:
    """One tab: inputs, coefficient sets, logs, the worker and the job thread."""

    def __init__(self, view: View, inputs: Inputs | None = None, coef_sets: dict[str, Params] | None = None,
                 logs: dict[str, Any] | None = None, planner: Callable[..., PlanResult] = plan, start: bool = True,
                 details_delay_s: float = 0.25, refiner: Callable[[PlanResult], Any] | None = refine_plan,
                 plan_cache: PlanCache | None = None, plan_time_limit_s: float = PLAN_TIME_LIMIT_S):
        self.view = view
        self._refine = refiner
        self.details_delay_s = float(details_delay_s)
        self._plan = planner
        self.plan_cache = plan_cache
        self.plan_time_limit_s = float(plan_time_limit_s)
        if coef_sets is None:
            coef_sets = {name: get_preset(name) for name in preset_names()}
        self.coef_sets: dict[str, Params] = dict(coef_sets)
        self.logs: dict[str, Any] = dict(logs or {})
        if inputs is None:
            name = next(iter(self.coef_sets))
            inputs = Inputs(coef_set=name, params=self.coef_sets[name])
        self._inputs = inputs
        self._version = 1
        self._t_input = time.perf_counter()
        self._cond = threading.Condition()
        self._closed = False
        self.rendered_version = 0  # version drawn by render()
        self.detailed_version = 0  # version drawn by render_details()
        self.frame: Frame | None = None  # the newest frame drawn
        self.timings: deque[dict] = deque(maxlen=500)
        self._plan_cache: tuple[Any, PlanResult] | None = None
        self._baseline_cache: tuple[Any, PlanResult] | None = None
        self._overlay_cache: tuple[Any, LogOverlay | None, str | None] | None = None
        self._thrust_cache: tuple[Any, Any] | None = None
        self._job: threading.Thread | None = None
        self.job_name: str | None = None
        self.dropped_logs: list[str] = []  # names of logs dropped to keep MAX_LOGS
        self._worker = threading.Thread(target=self._run, name="dashboard-session", daemon=True)
        if start:
            self._worker.start()

    # ------------------------------------------------------------------------------------------
    # inputs (called from GUI callbacks, any thread)

    @property
    def inputs(self) -> Inputs:
        with self._cond:
            return self._inputs

    @property
    def version(self) -> int:
        with self._cond:
            return self._version

    def modify(self, fn: Callable[[Inputs], Inputs]) -> bool:
        """Replace the inputs by ``fn(inputs)`` atomically; wakes the worker if they changed."""
        with self._cond:
            new = fn(self._inputs)
            if new == self._inputs:
                return False
            self._inputs = new
            self._version += 1
            self._t_input = time.perf_counter()
            self._cond.notify_all()
            return True

    def update(self, **changes: Any) -> bool:
        """Set input fields (see :class:`Inputs`).

        A value may be a function of no arguments: it is called inside the session's lock. GUI callbacks
        pass ``lambda: handle.value`` so that callbacks running out of order still leave the newest value.
        """
        return self.modify(lambda i: dataclasses.replace(i, **{k: _now(v) for k, v in changes.items()}))

    def set_coefficient(self, mode: str, name: str, value: float | Callable[[], float]) -> bool:
        def fn(i: Inputs) -> Inputs:
            aero = i.params.aero(mode)
            return dataclasses.replace(i, params=i.params.with_aero(mode, dataclasses.replace(aero, **{name: float(_now(value))})))
        return self.modify(fn)

    def set_airframe(self, name: str, value: float | Callable[[], float]) -> bool:
        return self.modify(lambda i: dataclasses.replace(
            i, params=dataclasses.replace(i.params, airframe=dataclasses.replace(i.params.airframe,
                                                                                  **{name: float(_now(value))}))))

    def set_wind(self, x_m_s: float | Callable[[], float] | None = None,
                 h_m_s: float | Callable[[], float] | None = None) -> bool:
        def fn(i: Inputs) -> Inputs:
            w = i.params.wind
            wind = Wind(w.x_m_s if x_m_s is None else float(_now(x_m_s)), w.h_m_s if h_m_s is None else float(_now(h_m_s)))
            return dataclasses.replace(i, params=dataclasses.replace(i.params, wind=wind))
        return self.modify(fn)

    def use_coefficient_set(self, name: str) -> bool:
        """Switch to a named coefficient set (glide and climb); airframe and wind stay as they are."""
        base = self.coef_sets[name]
        return self.modify(lambda i: dataclasses.replace(
            i, coef_set=name, params=dataclasses.replace(i.params, glide=base.glide, climb=base.climb)))

    def reset_mode(self, mode: str) -> bool:
        """Put one mode's coefficients back to the chosen set's values."""
        base = self.coef_sets[self.inputs.coef_set]
        return self.modify(lambda i: dataclasses.replace(i, params=i.params.with_aero(mode, base.aero(mode))))

    def reset_airframe(self) -> bool:
        base = self.coef_sets[self.inputs.coef_set]
        return self.modify(lambda i: dataclasses.replace(i, params=dataclasses.replace(i.params, airframe=base.airframe,
                                                                                       wind=base.wind)))

    def base_params(self, inputs: Inputs | None = None) -> Params:
        """The chosen coefficient set with this tab's airframe and wind: the reference for 'live' changes."""
        i = self.inputs if inputs is None else inputs
        base = self.coef_sets.get(i.coef_set, i.params)
        return dataclasses.replace(i.params, glide=base.glide, climb=base.climb)

    def add_coefficient_set(self, name: str, params: Params, select: bool = True) -> str:
        """Add (or replace) a named coefficient set, e.g. one fitted to a log; optionally switch to it."""
        with self._cond:
            self.coef_sets[name] = params
            self._version += 1  # the view refreshes the list of sets
            self._t_input = time.perf_counter()
            self._cond.notify_all()
        if select:
            self.use_coefficient_set(name)
        return name

    def add_log(self, log: Any, overlay: bool = True) -> str:
        """Keep a loaded :class:`model.logs.FlightLog` under its name; overlay it by default.

        A tab keeps :data:`MAX_LOGS` logs: the oldest goes (see :attr:`dropped_logs`) to make room."""
        name = str(getattr(log, "name", None) or f"log {len(self.logs) + 1}")
        with self._cond:
            self.logs.pop(name, None)
            self.logs[name] = log
            while len(self.logs) > MAX_LOGS:
                old = next(iter(self.logs))
                del self.logs[old]
                self.dropped_logs.append(old)
                if self._inputs.log == old:
                    self._inputs = dataclasses.replace(self._inputs, log=None, segment=0)
            self._version += 1
            self._t_input = time.perf_counter()
            self._cond.notify_all()
        if overlay:
            try:
                seg = default_segment(log)
            except ValueError:
                seg = 0
            self.update(log=name, segment=seg)
        return name

    # ------------------------------------------------------------------------------------------
    # worker

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    @property
    def closed(self) -> bool:
        return self._closed

    def stopper(self, limit_s: float) -> Callable[[], bool]:
        """``should_stop`` for work started now: True once the tab closed or ``limit_s`` passed."""
        end = time.perf_counter() + float(limit_s)
        return lambda: self._closed or time.perf_counter() > end

    def _call(self, fn: Callable, *args: Any, **kwargs: Any) -> Any:
        """Call the planner or the refiner, bounded in time when it takes ``should_stop``."""
        if _accepts(fn, "should_stop"):
            kwargs["should_stop"] = self.stopper(self.plan_time_limit_s)
        return fn(*args, **kwargs)

    def wait_idle(self, timeout: float = 10.0, details: bool = True) -> bool:
        """Block until the newest inputs are drawn (tests and scripts)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            with self._cond:
                v = self._version
                done = self.detailed_version if details else self.rendered_version
                if done >= v:
                    return True
            time.sleep(0.01)
        return False

    def _take(self) -> tuple[int, Inputs, float] | None:
        with self._cond:
            while not self._closed and self._version <= self.rendered_version:
                self._cond.wait(timeout=0.5)
            if self._closed:
                return None
            return self._version, self._inputs, self._t_input

    def _newer(self, version: int) -> bool:
        with self._cond:
            return self._version > version

    def _run(self) -> None:
        while True:
            taken = self._take()
            if taken is None:
                return
            version, inputs, t_input = taken
            try:
                self.step(version, inputs, t_input)
            except PlanCancelled:
                if self._closed:
                    return  # the tab closed: its plan stopped at the next integrator call
                with self._cond:
                    self.rendered_version = max(self.rendered_version, version)
                    self.detailed_version = max(self.detailed_version, version)
            except Exception as exc:  # keep the tab alive whatever happens
                traceback.print_exc(file=sys.stderr)
                with self._cond:
                    self.rendered_version = max(self.rendered_version, version)
                    self.detailed_version = max(self.detailed_version, version)
                try:
                    self.view.notify("Internal error", f"{type(exc).__name__}: {exc}")
                except Exception:
                    pass

    def step(self, version: int, inputs: Inputs, t_input: float = math.nan) -> Frame:
        """Plan (or reuse the plan of) ``inputs`` and draw it; the worker's body, callable directly in tests."""
        t0 = time.perf_counter()
        frame = Frame(version=version, inputs=inputs, result=None, t_input=t_input)
        try:
            scenario = inputs.scenario()
            params = inputs.plan_params()
            frame.leg = inputs.geo_leg()
            key = (scenario, params)
            shared = self.plan_cache.get(key) if self.plan_cache is not None else None
            if self._plan_cache is not None and self._plan_cache[0] == key:
                frame.result = self._plan_cache[1]
            elif shared is not None:
                frame.result = shared
                frame.new_plan = True  # new to this tab
                self._plan_cache = (key, shared)
            else:
                # the grid first (what the paths need); its continuous refinement right after the paths are out
                frame.result = self._call(self._plan, scenario, params, refine=self._refine is None)
                frame.new_plan = True
                self._plan_cache = (key, frame.result)
                if self.plan_cache is not None:
                    self.plan_cache.put(key, frame.result)
        except PlanCancelled:
            if self._closed:
                raise
            frame.error = (f"the plan took longer than {self.plan_time_limit_s:.0f} s and was stopped; "
                           "these coefficients or this grid are beyond what the dashboard plans live")
            frame.result = self._plan_cache[1] if self._plan_cache is not None else None
        except ValueError as exc:
            frame.error = str(exc)
            frame.result = self._plan_cache[1] if self._plan_cache is not None else None
        t1 = time.perf_counter()
        frame.plan_ms = (t1 - t0) * 1e3 if frame.new_plan else 0.0
        if frame.result is not None and inputs.selected is not None:
            frame.selected = frame.result.nearest_candidate(*inputs.selected)
        self._crosswind(inputs, frame)
        self.view.render(frame)
        t2 = time.perf_counter()
        with self._cond:
            self.rendered_version = version
            self.frame = frame
        rec = {"version": version, "t_input": t_input, "t_start": t0, "plan_ms": frame.plan_ms,
               "render_ms": (t2 - t1) * 1e3, "input_to_render_ms": (t2 - t_input) * 1e3, "new_plan": frame.new_plan,
               "details": False}
        self.timings.append(rec)
        frame.stale = lambda: self._newer(version)
        r = frame.result
        if (self._refine is not None and r is not None and r.refined is None
                and r.kind == "climb-glide" and r.best is not None and not frame.stale()):
            try:
                r.refined = self._call(self._refine, r)  # this frame's plan (and the caches'): refined once
            except PlanCancelled:
                if self._closed:
                    raise
                frame.error = f"the refinement took longer than {self.plan_time_limit_s:.0f} s and was stopped"
            self._crosswind(inputs, frame)
            self.view.render(frame)
            rec["refine_ms"] = (time.perf_counter() - t2) * 1e3
        # Details wait until the inputs rest for ``details_delay_s``: the browser paints the new paths
        # first (plot updates would hold up that frame), and a drag never pays for plots it outruns.
        with self._cond:
            self._cond.wait_for(lambda: self._version > version or self._closed, timeout=self.details_delay_s)
        # details, most useful first; a newer input stops them (they are redrawn for the newest state)
        for task in (self._overlay, self._baseline, self._thrust):
            if frame.stale():
                return frame
            task(inputs, frame)
        if frame.stale():
            return frame
        self.view.render_details(frame)
        with self._cond:
            self.detailed_version = max(self.detailed_version, version)
        rec["details"] = not frame.stale()
        rec["details_ms"] = (time.perf_counter() - t2) * 1e3
        return frame

    def _crosswind(self, inputs: Inputs, frame: Frame) -> None:
        """The crab and crosswind along the flown path (``model.planning.wind.crosswind_report``)."""
        frame.crosswind = None
        if frame.result is None or frame.error or not inputs.leg.wind_by_direction:
            return
        from model.planning.wind import crosswind_report

        try:
            frame.crosswind = crosswind_report(frame.result, wind_of(inputs), float(inputs.leg.heading_deg))
        except ValueError as exc:
            frame.error = str(exc)

    def _baseline(self, inputs: Inputs, frame: Frame) -> None:
        """The plan with the chosen set's own coefficients, when the sliders moved away from them."""
        if frame.result is None or frame.error:
            return
        base = self.base_params(inputs)
        if base == inputs.params:
            frame.baseline = frame.result
            return
        key = (inputs.scenario(), inputs.plan_params(base))
        if self._baseline_cache is None or self._baseline_cache[0] != key:
            try:
                self._baseline_cache = (key, self._call(self._plan, key[0], key[1], refine=False))
            except (ValueError, PlanCancelled):
                if self._closed:
                    raise PlanCancelled("tab closed") from None
                return
        frame.baseline = self._baseline_cache[1]

    def _thrust(self, inputs: Inputs, frame: Frame) -> None:
        """The thrust study of the current flight model (one plan without trajectories, grid optimum)."""
        if frame.result is None or frame.result.kind != "climb-glide" or frame.error:
            return
        from model.studies.thrust import thrust_study

        key = (inputs.scenario(), inputs.plan_params())
        if self._thrust_cache is None or self._thrust_cache[0] != key:
            try:
                self._thrust_cache = (key, thrust_study(key[0], key[1], refine=False))
            except ValueError:
                return
        frame.thrust = self._thrust_cache[1]

    def _overlay(self, inputs: Inputs, frame: Frame) -> None:
        if inputs.log is None or inputs.log not in self.logs:
            return
        key = (inputs.log, inputs.segment, inputs.params)
        if self._overlay_cache is None or self._overlay_cache[0] != key:
            try:
                overlay, err = log_overlay(self.logs[inputs.log], inputs.segment, inputs.params), None
            except (ValueError, IndexError) as exc:
                overlay, err = None, str(exc)
            except ImportError as exc:  # model.logs.identify not installed
                overlay, err = None, f"no simulation of logs available ({exc})"
            self._overlay_cache = (key, overlay, err)
        frame.overlay, frame.overlay_error = self._overlay_cache[1], self._overlay_cache[2]

    # ------------------------------------------------------------------------------------------
    # jobs: slow work off the worker (one at a time)

    def run_job(self, name: str, work: Callable[[], Any], done: Callable[[Any, BaseException | None], None]) -> bool:
        """Run ``work()`` on the job thread, then ``done(result, error)``; False if a job is already running."""
        with self._cond:
            if self._job is not None and self._job.is_alive():
                return False

            def body() -> None:
                try:
                    res, err = work(), None
                except Exception as exc:  # reported to the user by ``done``
                    res, err = None, exc
                try:
                    done(res, err)
                finally:
                    self.job_name = None

            self.job_name = name
            self._job = threading.Thread(target=body, name=f"dashboard-job-{name}", daemon=True)
            self._job.start()
            return True

    def wait_job(self, timeout: float = 60.0) -> bool:
        job = self._job
        if job is None:
            return True
        job.join(timeout)
        return not job.is_alive()


# --------------------------------------------------------------------------------------------------
# flight logs (through model.logs.load_log / model.logs.identify)


def upload_is_autopilot_log(name: str, content: bytes) -> bool:
    """Whether an upload is an autopilot log (its cap is :data:`MAX_AUTOPILOT_UPLOAD_BYTES`): by its
    content (``model.logs.detect.detect_format``), else by its suffix; CSV content is CSV whatever its name."""
    from model.logs.detect import detect_format

    fmt = detect_format(bytes(content[:4096]))
    if fmt is not None:
        return fmt != "csv"
    return str(name).lower().endswith(AUTOPILOT_SUFFIXES)


def load_log(content: bytes | str, name: str | None = None, max_bytes: int | None = None) -> Any:
    """Check and load a flight log (CSV or autopilot) with the model's loader (raises ``model.logs.LogError``).

    ``content`` is an upload's bytes (refused above ``max_bytes``, by default the cap of its kind:
    :data:`MAX_UPLOAD_BYTES` or :data:`MAX_AUTOPILOT_UPLOAD_BYTES`) or a path (``--log``: the model's
    own limits, the file is streamed from disk)."""
    from model.logs import load_log as _load

    if isinstance(content, (bytes, bytearray)) and max_bytes is None:
        max_bytes = MAX_AUTOPILOT_UPLOAD_BYTES if upload_is_autopilot_log(name or "", content) else MAX_UPLOAD_BYTES
    return _load(content, name=name, max_bytes=max_bytes)


def default_segment(log: Any) -> int:
    """The segment a log opens on: the first of the mode its name promises (a climb log's first climb)."""
    segs = list(log.segments())
    name = str(getattr(log, "name", "")).lower()
    for mode in ("climb", "glide"):
        if mode in name:
            for i, g in enumerate(segs):
                if g.mode == mode:
                    return i
    return 0


def log_overlay(log: Any, segment: int, params: Params) -> LogOverlay:
    """One segment of ``log``: its measured velocities against the model flown from its initial condition
    with ``params`` (``model.logs.identify.simulate_segment``), and the log's MAE for that mode
    (``model.logs.identify.evaluate``, eq 3.7, the segment's own initial condition)."""
    from model.logs.identify import evaluate, simulate_segment

    segs = list(log.segments())
    if not segs:
        raise ValueError(f"log {log.name}: no climb or glide segment long enough to compare")
    i = min(max(int(segment), 0), len(segs) - 1)
    seg = segs[i]
    t, vx, vh = simulate_segment(seg, params)
    mae = evaluate([log], seg.mode, params, fit_initial=False).mae.get(log.name, {})
    return LogOverlay(name=f"{log.name} #{i + 1} {seg.mode}", t_s=np.asarray(t, float) - float(seg.t0_s),
                      vx_m_s=np.asarray(seg.vx_m_s, float), vh_m_s=np.asarray(seg.vh_m_s, float),
                      vx_sim_m_s=np.asarray(vx, float), vh_sim_m_s=np.asarray(vh, float),
                      mae_vx_m_s=float(mae.get("vx_m_s", math.nan)), mae_vh_m_s=float(mae.get("vh_m_s", math.nan)),
                      mode=seg.mode, mae_airspeed_m_s=float(mae.get("airspeed_m_s", math.nan)))
