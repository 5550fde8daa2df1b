"""Speed of the planner against the project's own reference, printed as ratios.

    python benchmarks/bench_planner.py            # default 21 x 17 grid; the reference takes ~2.5 min
    python benchmarks/bench_planner.py --quick    # a 7 x 5 grid for a quick look
    python benchmarks/bench_planner.py --no-reference   # the fast figures alone (no ratio), for A/B timing

It plans one scenario with the reference integrator (solve_ivp RK45, rtol = atol = 1e-10, one call per
candidate and per switch-time iterate, the seed's method) and with the fast one (compiled Rosenbrock
4(3), all candidates per call), and prints candidates per second for each, their ratio, the largest
energy difference over candidates feasible in both, and the feasibility verdicts that differ (with
whether each lies within 1 % of the grid's ranges of a verdict boundary of the reference). Then it
times the 61 x 41 energy surface, and the climb of the default grid with the same Rosenbrock method
advanced in lock step by numpy instead of compiled, the measurement behind the numba dependency, and
what the constraint check of every feasible path (minimum altitude, arrival airspeed) costs a plan of
the seed's set and of the default preset, and what a new coefficient set costs a plan: the dashboard's
re-plan (default preset, scenario and grid, ``refine=False``) with the climb's CL1 changed before every
plan, as a slider does, against the same plan with an unchanged set (``--new-set-only`` runs that alone).

The grid is the seed's 21 x 17 over pitches -0.4 to 0.4 rad (the figures in the README's model
section), not the default grid; the set is ``--preset`` (default seed-2018).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model.flight import kernels  # noqa: E402
from model.flight.dynamics import initial_state, jacobian_uw, mode_constants  # noqa: E402
from model.flight.integrate import FastIntegrator  # noqa: E402
from model.flight.params import Params  # noqa: E402
from model.flight.presets import DEFAULT_PRESET, get_preset  # noqa: E402
from model.planning import planner  # noqa: E402
from model.planning.planner import Grid, Scenario, evaluate_candidates, plan  # noqa: E402
from model.planning.scenario import SEED_2018_GRID, SEED_2018_PITCH_RANGE_RAD  # noqa: E402


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def _numpy_lockstep_climb(params: Params, scenario: Scenario, rtol: float = 1e-5) -> tuple[float, int]:
    """The fast integrator's Rosenbrock 4(3) climb to the goal's x, vectorised over candidates in numpy."""
    from model.flight.kernels import _A21, _A31, _A32, _B1, _B2, _B3, _B4, _C21, _C31, _C32, _C41, _C42, _C43, _E1, _E2, _E4, _G

    g = scenario.grid
    p, t = (a.ravel() for a in np.meshgrid(g.pitches(), g.thrusts(), indexing="ij"))
    c = mode_constants(params, "climb", p, t)
    y = initial_state(0.0, scenario.start_m[1], scenario.airspeed_m_s, p)
    x_goal = scenario.goal_m[0] - scenario.start_m[0]

    def f(u, w, cc):
        a = np.arctan2(w, u)
        return cc.ax0 - (cc.kd1 + cc.kd2 * a) * u * u, cc.az0 - (cc.kl1 + cc.kl2 * a) * u * u - cc.kdl * w * np.abs(w)

    start = time.perf_counter()
    u, w, x = y[0].copy(), y[1].copy(), y[2].copy()
    fu, fw = f(u, w, c)
    h = np.full(u.size, 1e-2)
    alive = np.ones(u.size, dtype=bool)
    iterations = 0
    while alive.any():
        iterations += 1
        idx = np.nonzero(alive)[0]
        cc = c.take(idx)
        uu, ww, ffu, ffw, hh = u[idx], w[idx], fu[idx], fw[idx], h[idx]
        j_uu, j_uw, j_wu, j_ww = jacobian_uw(np.stack([uu, ww]), cc)
        inv = 1 / (_G * hh)
        a_, d_ = inv - j_uu, inv - j_ww
        det = a_ * d_ - j_uw * j_wu
        m = (d_ / det, j_uw / det, j_wu / det, a_ / det)

        def sol(ru, rw, m=m):
            return m[0] * ru + m[1] * rw, m[2] * ru + m[3] * rw

        g1 = sol(ffu, ffw)
        f2 = f(uu + _A21 * g1[0], ww + _A21 * g1[1], cc)
        g2 = sol(f2[0] + _C21 / hh * g1[0], f2[1] + _C21 / hh * g1[1])
        f3 = f(uu + _A31 * g1[0] + _A32 * g2[0], ww + _A31 * g1[1] + _A32 * g2[1], cc)
        g3 = sol(f3[0] + (_C31 * g1[0] + _C32 * g2[0]) / hh, f3[1] + (_C31 * g1[1] + _C32 * g2[1]) / hh)
        g4 = sol(f3[0] + (_C41 * g1[0] + _C42 * g2[0] + _C43 * g3[0]) / hh, f3[1] + (_C41 * g1[1] + _C42 * g2[1] + _C43 * g3[1]) / hh)
        u1 = uu + _B1 * g1[0] + _B2 * g2[0] + _B3 * g3[0] + _B4 * g4[0]
        w1 = ww + _B1 * g1[1] + _B2 * g2[1] + _B3 * g3[1] + _B4 * g4[1]
        eu = _E1 * g1[0] + _E2 * g2[0] + _E4 * g4[0]
        ew = _E1 * g1[1] + _E2 * g2[1] + _E4 * g4[1]
        err = np.sqrt(0.5 * ((eu / (rtol + rtol * np.abs(u1))) ** 2 + (ew / (rtol + rtol * np.abs(w1))) ** 2))
        acc = err <= 1
        fu1, fw1 = f(u1, w1, cc)
        x1 = x[idx] + cc.cos_p * 0.5 * hh * (uu + u1) + cc.sin_p * 0.5 * hh * (ww + w1)
        ai = idx[acc]
        u[ai], w[ai], x[ai], fu[ai], fw[ai] = u1[acc], w1[acc], x1[acc], fu1[acc], fw1[acc]
        h[idx] = np.where(acc, hh * np.clip(0.9 * err ** -0.25, 0.2, 5), hh * np.clip(0.9 * err ** (-1 / 3), 0.1, 0.9))
        alive[ai] = (x[ai] < x_goal) & (u[ai] > 0) & (np.arctan2(w[ai], u[ai]) < params.limits.stall_alpha_rad)
        if iterations > 100000:
            break
    return time.perf_counter() - start, iterations


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="7 x 5 grid instead of the default 21 x 17")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--no-reference", action="store_true",
                    help="skip the reference planner (~3 min): fast figures only, no ratio or agreement")
    ap.add_argument("--preset", default="seed-2018", help="coefficient set (default %(default)s, the README's figures)")
    ap.add_argument("--new-set-only", action="store_true", help="only the new-set-per-plan figures (seconds, not minutes)")
    args = ap.parse_args()
    if args.new_set_only:
        kernels.warm_up()
        _print_new_set_cost(max(args.repeats, 21))
        return 0
    params = get_preset(args.preset)
    grid = Grid(n_pitch=7, n_thrust=5, pitch_range_rad=SEED_2018_PITCH_RANGE_RAD) if args.quick else SEED_2018_GRID
    scenario = Scenario(grid=grid)
    n = grid.n_pitch * grid.n_thrust

    t = time.perf_counter()
    kernels.warm_up()
    print(f"numba kernels ready in {time.perf_counter() - t:.2f} s (compiled, or loaded from the on-disk cache)")
    plan(scenario, params, refine=False, trajectories=False)

    print(f"scenario: A={scenario.start_m}, B={scenario.goal_m}, {scenario.airspeed_m_s} m/s, grid {grid.n_pitch} x "
          f"{grid.n_thrust} = {n} candidates, {scenario.power} power")
    t_fast = _median_time(lambda: plan(scenario, params, refine=False, trajectories=False), args.repeats)
    fast = plan(scenario, params, refine=False, trajectories=False)
    t_full = _median_time(lambda: plan(scenario, params), args.repeats)
    print(f"fast:      {t_fast * 1e3:8.1f} ms {n / t_fast:10.1f} candidates/s  (median of {args.repeats})")
    print(f"fast plan with refinement and every trajectory sampled: {t_full * 1e3:.1f} ms")
    if not args.no_reference:
        _compare_with_reference(scenario, params, fast, t_fast)
    _surface_and_lockstep(scenario, params, args.repeats)
    for name, sc in (("seed-2018", scenario), (DEFAULT_PRESET, Scenario(grid=grid if args.quick else Grid()))):
        with_c, without = _constraint_cost(sc, get_preset(name), args.repeats)
        print(f"constraint check, {name} on a {sc.grid.n_pitch} x {sc.grid.n_thrust} grid: plan {with_c * 1e3:.1f} ms "
              f"with it, {without * 1e3:.1f} ms without: {with_c / without:.2f} x")
    _print_new_set_cost(max(args.repeats, 21))
    return 0


def _compare_with_reference(scenario: Scenario, params: Params, fast, t_fast: float) -> None:
    grid, n = scenario.grid, scenario.grid.n_pitch * scenario.grid.n_thrust
    t = time.perf_counter()
    ref = plan(scenario, params, integrator="reference", refine=False, trajectories=False)
    t_ref = time.perf_counter() - t
    print(f"reference: {t_ref:8.2f} s  {n / t_ref:10.1f} candidates/s")
    print(f"ratio fast/reference: {t_ref / t_fast:.0f} x")

    both = [(a, b) for a, b in zip(fast.candidates, ref.candidates) if a.ok and b.ok]
    rel = [abs(a.energy_J - b.energy_J) / b.energy_J for a, b in both if b.energy_J > 0]
    print(f"largest energy difference over {len(both)} candidates feasible in both: {100 * max(rel, default=0):.5f} %")
    worst = max(both, key=lambda ab: abs(ab[0].energy_J - ab[1].energy_J), default=None)
    if worst is not None:
        print(f"  (largest absolute: {abs(worst[0].energy_J - worst[1].energy_J):.4f} J at pitch {worst[0].pitch_rad:.3f}, "
              f"throttle {worst[0].thrust:.3f})")
    differ = [(a, b) for a, b in zip(fast.candidates, ref.candidates) if a.status != b.status]
    print(f"verdicts that differ: {len(differ)} of {n}")
    dp = 0.01 * (grid.pitch_range_rad[1] - grid.pitch_range_rad[0])
    dt = 0.01 * (grid.thrust_range[1] - grid.thrust_range[0])
    for a, b in differ:
        pp = np.array([a.pitch_rad - dp, a.pitch_rad + dp, a.pitch_rad, a.pitch_rad])
        tt = np.array([a.thrust, a.thrust, max(a.thrust - dt, 0.0), min(a.thrust + dt, 1.0)])
        near = evaluate_candidates(scenario, params, pp, tt, integrator="reference")
        at_boundary = any(c.status != b.status for c in near)
        print(f"  pitch {a.pitch_rad:+.3f} throttle {a.thrust:.3f}: fast {a.status!r}, reference {b.status!r}; "
              f"{'within' if at_boundary else 'NOT within'} 1 % of a reference boundary")


def _surface_and_lockstep(scenario: Scenario, params: Params, repeats: int) -> None:
    surf = Scenario(grid=Grid(n_pitch=61, pitch_range_rad=SEED_2018_PITCH_RANGE_RAD, n_thrust=41))
    plan(surf, params, refine=False, trajectories=False)
    t_surf = _median_time(lambda: plan(surf, params, refine=False, trajectories=False), max(3, repeats // 2))
    print(f"61 x 41 energy surface: {t_surf * 1e3:.0f} ms ({2501 / t_surf:.0f} candidates/s)")

    fi = FastIntegrator()
    p, th = (a.ravel() for a in np.meshgrid(SEED_2018_GRID.pitches(), SEED_2018_GRID.thrusts(), indexing="ij"))
    c = mode_constants(params, "climb", p, th)
    y0 = initial_state(0.0, scenario.start_m[1], scenario.airspeed_m_s, p)
    x_goal = scenario.goal_m[0] - scenario.start_m[0]
    t_kernel = _median_time(lambda: fi.solve(y0, c, 300.0, x_goal, record=False), repeats)
    t_numpy, iters = _numpy_lockstep_climb(params, Scenario(grid=SEED_2018_GRID))
    print(f"climbs of the default grid, same Rosenbrock 4(3), rtol 1e-5: compiled {t_kernel * 1e3:.1f} ms, numpy lock step "
          f"{t_numpy * 1e3:.1f} ms ({iters} iterations): compiled is {t_numpy / t_kernel:.0f} x faster")



def _constraint_cost(scenario: Scenario, params: Params, repeats: int) -> tuple[float, float]:
    """Median plan time with the constraint check and with it switched off (interleaved runs) [s]."""
    real = planner._apply_constraints
    with_c, without = [], []
    for _ in range(repeats):
        for out, check in ((with_c, real), (without, lambda *a, **k: None)):
            planner._apply_constraints = check
            try:
                out.append(_median_time(lambda: plan(scenario, params), 1))
            finally:
                planner._apply_constraints = real
    return float(np.median(with_c)), float(np.median(without))


def _new_set_cost(repeats: int) -> tuple[float, float]:
    """Median dashboard re-plan with an unchanged set and with a new climb CL1 each time (interleaved) [s].

    Each new set is a step of a slider: CL1 grows by 0.1 % of itself per plan, so every plan sees a set
    that no cache has met (the steady-flight searches and the physical checks run again).
    """
    import dataclasses

    params = get_preset(DEFAULT_PRESET)
    scenario = Scenario()
    plan(scenario, params, refine=False)
    same, new = [], []
    for i in range(repeats):
        climb = dataclasses.replace(params.climb, CL1=params.climb.CL1 * (1.0 + 1e-3 * (i + 1)))
        changed = dataclasses.replace(params, climb=climb)
        new.append(_median_time(lambda: plan(scenario, changed, refine=False), 1))
        same.append(_median_time(lambda: plan(scenario, params, refine=False), 1))
    return float(np.median(same)), float(np.median(new))


def _print_new_set_cost(repeats: int) -> None:
    same, new = _new_set_cost(repeats)
    g = Scenario().grid
    print(f"new set per plan ({DEFAULT_PRESET}, {g.n_pitch} x {g.n_thrust} default grid, refine=False, median of {repeats}): "
          f"{new * 1e3:.1f} ms with a new climb CL1 each plan, {same * 1e3:.1f} ms with the set unchanged: {new / same:.2f} x")


if __name__ == "__main__":
    raise SystemExit(main())
