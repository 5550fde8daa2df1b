"""One tab's reach map (issue 12): computed in the background, newest wins, stopped when the inputs change.

The map itself is :func:`model.studies.reach.reach_map` (one plan per goal cell, run serially in this
process) and its figure :func:`model.studies.report.make_reach_figure`; the dashboard computes no
physics. What lives here is the bookkeeping around them:

* :func:`reach_request` turns a tab's inputs into what the map depends on: the scenario (its goal only
  marks B), the flight model the tab plans with, the extent and the number of cells. The extent covers
  A's default surroundings (``model.studies.reach.default_ranges``) widened to B, on a 50 m raster, so
  B moving inside the map changes nothing but its marker.
* :class:`ReachRunner` owns one thread. :meth:`ReachRunner.submit` asks for a map (a newer request
  replaces an older one, nothing queues); :meth:`ReachRunner.invalidate` stops a running map whose
  request differs from the tab's newest inputs. A map stops at its next task (``should_stop``, asked
  between blocks of about 16-30 cells, 0.2-0.6 s here) when it is replaced, when its tab closes or after
  :data:`REACH_TIME_LIMIT_S`; it never holds up the tab's planner, which runs on its own thread.

Sizes are bounded by ``reach_nx`` / ``reach_nh`` of :mod:`dashboard.limits` (at most
:data:`dashboard.limits.MAX_REACH_CELLS`). Nothing here touches viser: the view is two callbacks
(tested without a browser in ``tests/test_dashboard_figures.py``).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable

from model.flight.params import Params
from model.planning.scenario import Scenario

from dashboard.limits import LIMITS

__all__ = ["ReachRequest", "ReachRunner", "reach_request", "reach_panel_figure", "format_reach", "REACH_TIME_LIMIT_S",
           "DEFAULT_REACH_CELLS_DASHBOARD",
           "REACH_RASTER_M"]

#: A map that runs longer is stopped (its cells left are 'cancelled', the figure shows what it has).
REACH_TIME_LIMIT_S = 120.0
#: The cells a tab starts with (x, altitude): 240 plans, a few seconds here.
DEFAULT_REACH_CELLS_DASHBOARD = (20, 12)
#: The map's extent snaps outward to this raster [m], so a small move of B keeps the map.
REACH_RASTER_M = 50.0


@dataclass(frozen=True)
class ReachRequest:
    """What one reach map depends on (hashable: equal requests give the same map).

    Attributes
    ----------
    scenario : Scenario
        The tab's scenario with the goal put on A: the goal is not planned, only marked.
    params : Params
        The flight model the tab plans with (the wind along the leg included).
    x_range_m, h_range_m : (float, float)
        The map's extent [m].
    cells : (int, int)
        Cells along x and in altitude.
    """

    scenario: Scenario
    params: Params
    x_range_m: tuple[float, float]
    h_range_m: tuple[float, float]
    cells: tuple[int, int]


def _snap(v: float, up: bool) -> float:
    k = v / REACH_RASTER_M
    return float((math.ceil(k) if up else math.floor(k)) * REACH_RASTER_M)


def reach_request(inputs: Any, nx: int, nh: int) -> ReachRequest:
    """The map for a tab's :class:`dashboard.session.Inputs` with ``nx`` x ``nh`` cells (checked against
    ``reach_nx`` / ``reach_nh``; ValueError naming the control), or ValueError when the inputs are invalid."""
    from model.studies.reach import default_ranges

    nx, nh = LIMITS["reach_nx"].check(nx), LIMITS["reach_nh"].check(nh)
    scenario = inputs.scenario()
    params = inputs.plan_params()
    (_, ha), (xb, hb) = scenario.start_m, scenario.goal_m
    (x_lo, x_hi), (h_lo, h_hi) = default_ranges(scenario.start_m, scenario.min_altitude_m)
    x_range = (_snap(min(x_lo, xb - REACH_RASTER_M), up=False), _snap(max(x_hi, xb + REACH_RASTER_M), up=True))
    h_range = (float(h_lo), max(float(h_hi), _snap(max(ha, hb) + 30.0, up=True)))
    return ReachRequest(scenario=dataclasses.replace(scenario, goal_m=scenario.start_m), params=params,
                        x_range_m=x_range, h_range_m=h_range, cells=(int(nx), int(nh)))


class ReachRunner:
    """The reach-map thread of one tab: newest request wins, a replaced or outdated map stops.

    Parameters
    ----------
    on_progress : callable(request, done, total)
        Cells planned so far of the running map (from the runner's thread).
    on_done : callable(request, reach_map or None, error or None)
        A map finished or stopped by its time limit (``reach_map.cancelled`` then); not called for a map
        replaced by a newer request or stopped by :meth:`invalidate` (``on_stopped`` is).
    on_stopped : callable(request), optional
        A map stopped because the inputs changed.
    time_limit_s : float
        Each map's time bound.
    reach_fn : callable, optional
        ``model.studies.reach.reach_map`` (tests pass a slow double).
    """

    def __init__(self, on_progress: Callable[[ReachRequest, int, int], None],
                 on_done: Callable[[ReachRequest, Any, BaseException | None], None],
                 on_stopped: Callable[[ReachRequest], None] | None = None,
                 time_limit_s: float = REACH_TIME_LIMIT_S, reach_fn: Callable[..., Any] | None = None):
        self.on_progress, self.on_done, self.on_stopped = on_progress, on_done, on_stopped
        self.time_limit_s = float(time_limit_s)
        self._reach_fn = reach_fn
        self._cond = threading.Condition()
        self._wanted: ReachRequest | None = None  # the newest request not yet started
        self._running: ReachRequest | None = None
        self._stop_running = False
        self._closed = False
        self.maps_started = 0
        self.maps_stopped = 0
        self._thread = threading.Thread(target=self._run, name="dashboard-reach", daemon=True)
        self._thread.start()

    @property
    def running(self) -> ReachRequest | None:
        with self._cond:
            return self._running

    def busy(self) -> bool:
        with self._cond:
            return self._running is not None or self._wanted is not None

    def submit(self, request: ReachRequest) -> bool:
        """Ask for the map of ``request``; a running map of another request stops at its next task.
        False when that map is already running or waiting."""
        with self._cond:
            if request == self._running and not self._stop_running or request == self._wanted:
                return False
            self._wanted = request
            if self._running is not None:
                self._stop_running = True
            self._cond.notify_all()
            return True

    def invalidate(self, request: ReachRequest | None) -> bool:
        """The tab's inputs now ask for ``request`` (None: none, e.g. invalid inputs or the map switched
        off): stop a running or waiting map of any other. True when one was stopped."""
        with self._cond:
            stopped = False
            if self._wanted is not None and self._wanted != request:
                self._wanted = None
                stopped = True
            if self._running is not None and self._running != request and not self._stop_running:
                self._stop_running = True
                stopped = True
            return stopped

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._stop_running = True
            self._cond.notify_all()

    def wait_idle(self, timeout: float = 60.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if not self.busy():
                return True
            time.sleep(0.01)
        return False

    def _take(self) -> ReachRequest | None:
        with self._cond:
            while not self._closed and self._wanted is None:
                self._cond.wait(timeout=0.5)
            if self._closed:
                return None
            req, self._wanted = self._wanted, None
            self._running, self._stop_running = req, False
            return req

    def _run(self) -> None:
        while True:
            req = self._take()
            if req is None:
                return
            self.maps_started += 1
            end = time.perf_counter() + self.time_limit_s

            def should_stop() -> bool:
                with self._cond:
                    return self._stop_running or self._closed or time.perf_counter() > end

            def stopped_early() -> bool:
                with self._cond:
                    return self._stop_running or self._closed

            res, err = None, None
            try:
                fn = self._reach_fn
                if fn is None:
                    from model.studies.reach import reach_map as fn
                res = fn(req.scenario, req.params, x_range_m=req.x_range_m, h_range_m=req.h_range_m, cells=req.cells,
                         scheduler="serial", progress=lambda d, t: self._progress(req, d, t), should_stop=should_stop)
            except Exception as exc:  # reported to the tab, never lost in the server log
                traceback.print_exc(file=sys.stderr)
                err = exc
            early = stopped_early()
            with self._cond:
                self._running = None
                self._stop_running = False
            try:
                if early:
                    self.maps_stopped += 1
                    if self.on_stopped is not None and not self._closed:
                        self.on_stopped(req)
                else:
                    self.on_done(req, res, err)
            except Exception:
                traceback.print_exc(file=sys.stderr)

    def _progress(self, req: ReachRequest, done: int, total: int) -> None:
        try:
            self.on_progress(req, done, total)
        except Exception:
            traceback.print_exc(file=sys.stderr)


# --------------------------------------------------------------------------------------------------
# what the tab shows (pure: a map in, a figure or text out)


def reach_panel_figure(reach: Any, goal_m: tuple[float, float]):
    """``model.studies.report.make_reach_figure`` laid out for the narrow plot panel: fixed margins (the
    panel's plots never auto-expand them), the colour bar under the map, A and B labelled in place."""
    from model.studies.report import make_reach_figure

    fig = make_reach_figure(reach, goal_m=tuple(goal_m))
    (xa, ha) = reach.scenario.start_m
    fig.update_layout(title={"text": f"Reach from A = ({xa:g}, {ha:g}) m: energy [J]", "font": {"size": 12}},
                      showlegend=False, height=None, font={"size": 11},
                      margin={"l": 48, "r": 58, "t": 40, "b": 42, "autoexpand": False})
    fig.update_traces(colorbar={"thickness": 10, "len": 1.0, "y": 0.5, "x": 1.02, "title": {"text": "J"}},
                      selector={"name": "energy"})
    fig.layout.annotations = ()  # the subplot's title: the figure's own says it in the narrow panel
    return fig


def format_reach(reach: Any) -> str:
    """The map's summary (markdown): cells of each kind, time, battery, the grid planned per cell."""
    if reach is None:
        return ""
    from dashboard.panels import md_escape

    counts = ", ".join(f"{n} {k}" for k, n in reach.counts().items())
    g = reach.scenario.grid
    stopped = " **Stopped at its time limit**: the cells left are blank." if reach.cancelled else ""
    notes = "".join(f"\n\n- {md_escape(n)}" for n in reach.notes if not reach.cancelled or "stopped" not in n)
    return (f"**{reach.n_cells} cells** ({len(reach.x_m)} x {len(reach.h_m)}) in {reach.elapsed_s:.1f} s: {counts}. "
            f"Colour: the energy of the cheapest plan from A to each cell ({reach.scenario.power} power, "
            f"{g.n_pitch} x {g.n_thrust} grid; 0 J: glide only; blank: unreachable). Battery "
            f"{reach.battery_Wh:.1f} Wh.{stopped}{notes}")
