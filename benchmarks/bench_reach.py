"""Reach maps: cells per second serially and on Dask, how the cost grows, and the work shared between cells.

    python benchmarks/bench_reach.py            # about 3-5 minutes on 2 cores
    python benchmarks/bench_reach.py --quick    # smaller maps, about a minute

Four measurements, all on the default scenario's start A = (0, 20) m, the seed-2018 set, linear power
and the map's default extent (150 m behind A to 450 m ahead, 0-100 m altitude):

1. **sharing**: the planner's time per cell of one column-major map with nothing shared (the
   steady-flight caches cleared before every cell, every climb flown), with the steady-flight searches
   shared (what any plan in a process gets), and with the column's climbs shared too (what
   ``reach_map`` does); and the cost of the one glide from A a plan flies, the third candidate for sharing.
2. **schedulers**: one map serially, on a Dask ``LocalCluster`` of 1 and of 2 worker processes (one
   thread each); the clusters are started before the clock runs (their start-up is printed apart) and
   every worker loads the planner and kernels first, as on a long-lived cluster.
3. **cells**: serial cost against the number of cells.
4. **grid**: serial cost against the planning grid (candidates per cell).

Results of the Dask runs are checked to equal the serial ones.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model.flight import kernels, steady  # noqa: E402
from model.flight.dynamics import initial_state, mode_constants  # noqa: E402
from model.flight.integrate import FastIntegrator  # noqa: E402
from model.flight.params import Params  # noqa: E402
from model.planning.planner import ClimbCache, Grid, Scenario, plan  # noqa: E402
from model.studies.reach import reach_map  # noqa: E402


def _clear_steady_caches() -> None:
    steady._glide_search.cache_clear()
    steady._climb_search.cache_clear()


def sharing(scenario: Scenario, params: Params, cells: tuple[int, int]) -> None:
    import dataclasses

    probe = reach_map(scenario, params, cells=cells, scheduler="serial")
    goals = [(float(x), float(h)) for x in probe.x_m for h in probe.h_m]  # column by column, as the tasks go
    n = len(goals)

    def run(clear: bool, share: bool) -> float:
        cache = ClimbCache() if share else None
        t = time.perf_counter()
        for g in goals:
            if clear:
                _clear_steady_caches()
            plan(dataclasses.replace(scenario, goal_m=g), params, refine=False, trajectories=False, climbs=cache)
        return (time.perf_counter() - t) / n

    run(False, True)  # warm
    t_none = t_steady = t_all = np.inf
    for _ in range(3):  # interleaved rounds, the best of each: other jobs on the machine slow all three alike
        t_none = min(t_none, run(True, False))
        t_steady = min(t_steady, run(False, False))
        t_all = min(t_all, run(False, True))
    climb_glide = int((probe.kind == "climb-glide").sum())
    print(f"sharing, {cells[0]} x {cells[1]} cells ({climb_glide} climb-glide), {scenario.grid.n_pitch} x "
          f"{scenario.grid.n_thrust} grid, time per cell:")
    print(f"  nothing shared:                     {t_none * 1e3:7.2f} ms")
    print(f"  steady-flight searches shared:      {t_steady * 1e3:7.2f} ms  ({t_none / t_steady:.2f} x)")
    print(f"  ... and the column's climbs shared: {t_all * 1e3:7.2f} ms  ({t_none / t_all:.2f} x; climbs alone "
          f"{t_steady / t_all:.2f} x)")
    fi = FastIntegrator()
    glide = steady.best_glide(params)
    c = mode_constants(params, "glide", np.array([glide.pitch_rad]))
    y = initial_state(0.0, scenario.start_m[1], scenario.airspeed_m_s, np.array([glide.pitch_rad]))
    reps = 200
    t = time.perf_counter()
    for _ in range(reps):
        fi.arrive(y, c, 300.0, x_stop=300.0)
    t_glide = (time.perf_counter() - t) / reps
    print(f"  the glide from A, once per plan:    {t_glide * 1e3:7.3f} ms ({100 * t_glide / t_all:.1f} % of a cell: "
          "not worth sharing)")


def _warm_worker() -> None:
    from model.flight import kernels
    from model.planning.planner import Grid, Scenario, plan

    kernels.warm_up()
    plan(Scenario(grid=Grid(n_pitch=3, n_thrust=2)), refine=False, trajectories=False)


def schedulers(scenario: Scenario, params: Params, cells: tuple[int, int], repeats: int) -> None:
    from distributed import Client, LocalCluster

    def timed(sched: str, workers=None):
        best, res = np.inf, None
        for _ in range(repeats):
            t = time.perf_counter()
            res = reach_map(scenario, params, cells=cells, scheduler=sched, workers=workers)
            best = min(best, time.perf_counter() - t)
        return best, res

    n = cells[0] * cells[1]
    reach_map(scenario, params, cells=(2, 2), scheduler="serial")
    t_serial, serial = timed("serial")
    rows = [("serial (this process)", t_serial, serial.n_tasks)]
    for w in (1, 2):
        t = time.perf_counter()
        cluster = LocalCluster(n_workers=w, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50)
        client = Client(cluster)
        t_start = time.perf_counter() - t
        t = time.perf_counter()
        client.run(_warm_worker)  # every worker imports the planner and loads the kernels, as a long-lived one has
        t_warm = time.perf_counter() - t
        t_run, res = timed(cluster.scheduler_address)
        same = all(np.array_equal(getattr(res, k), getattr(serial, k), equal_nan=True)
                   for k in ("energy_J", "thrust", "pitch_rad")) and np.array_equal(res.kind, serial.kind)
        rows.append((f"Dask LocalCluster, {w} worker(s) (start {t_start:.1f} s, warm-up {t_warm:.1f} s)",
                     t_run, res.n_tasks))
        print(f"  {w} worker(s): results equal to serial: {same}")
        client.close()
        cluster.close()
    print(f"schedulers, {cells[0]} x {cells[1]} = {n} cells, {scenario.grid.n_pitch} x {scenario.grid.n_thrust} grid "
          f"(best of {repeats}; {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}):")
    for label, t, tasks in rows:
        print(f"  {label:<70} {t:7.2f} s  {n / t:7.1f} cells/s  ({tasks} tasks, x {t_serial / t:.2f} vs serial)")


def growth(scenario: Scenario, params: Params, cell_sizes, grids, base_cells) -> None:
    import dataclasses

    print("serial cost against the number of cells:")
    for c in cell_sizes:
        t = time.perf_counter()
        r = reach_map(scenario, params, cells=c, scheduler="serial")
        dt = time.perf_counter() - t
        print(f"  {c[0]:3d} x {c[1]:3d} = {r.n_cells:5d} cells: {dt:7.2f} s, {r.n_cells / dt:6.1f} cells/s, "
              f"{1e3 * dt / r.n_cells:6.2f} ms/cell")
    print(f"serial cost against the grid ({base_cells[0]} x {base_cells[1]} cells):")
    for g in grids:
        s = dataclasses.replace(scenario, grid=Grid(n_pitch=g[0], n_thrust=g[1]))
        reach_map(s, params, cells=(2, 2), scheduler="serial")
        t = time.perf_counter()
        r = reach_map(s, params, cells=base_cells, scheduler="serial")
        dt = time.perf_counter() - t
        print(f"  grid {g[0]:3d} x {g[1]:3d} = {g[0] * g[1]:5d} candidates: {dt:7.2f} s, {r.n_cells / dt:6.1f} cells/s, "
              f"{1e6 * dt / (r.n_cells * g[0] * g[1]):6.1f} us per cell and candidate")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller maps")
    ap.add_argument("--repeats", type=int, default=2, help="runs per scheduler, the best counts (default %(default)s)")
    ap.add_argument("--skip-dask", action="store_true", help="leave the Dask schedulers out")
    args = ap.parse_args()
    kernels.warm_up()
    params, scenario = Params(), Scenario()
    if args.quick:
        sharing(scenario, params, (6, 5))
        if not args.skip_dask:
            schedulers(scenario, params, (12, 10), args.repeats)
        growth(scenario, params, [(5, 4), (10, 8), (20, 16)], [(7, 5), (21, 17)], (6, 5))
    else:
        sharing(scenario, params, (10, 8))
        if not args.skip_dask:
            schedulers(scenario, params, (20, 15), args.repeats)
        growth(scenario, params, [(5, 4), (10, 8), (20, 16), (40, 32)], [(7, 5), (14, 10), (21, 17), (42, 34)], (10, 8))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
