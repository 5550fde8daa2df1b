"""Reach maps: every cell is the plan to that goal, shared climbs change nothing, Dask gives the serial
result, failed cells keep their error, Monte Carlo probabilities, cancelling, the CLI and the figure."""

import dataclasses
import json
import math
import sys

import numpy as np
import pytest

from model.flight.params import Params
from model.planning.planner import ClimbCache, Grid, Scenario, plan
from model.studies import reach as reach_mod
from model.studies.reach import MIN_TASK_CELLS, reach_map, reach_tasks
from model.studies.sweep import run_tasks

SMALL = Grid(n_pitch=7, n_thrust=5)
SCEN = Scenario(start_m=(0.0, 60.0), grid=SMALL)
RANGES = dict(x_range_m=(-150.0, 450.0), h_range_m=(0.0, 120.0), cells=(6, 4))  # x = 0 is straight above A


@pytest.fixture(scope="module")
def rmap():
    return reach_map(SCEN, Params(), scheduler="serial", **RANGES)


def test_every_cell_is_the_plan_to_that_goal(rmap):
    for j, h in enumerate(rmap.h_m):
        for i, x in enumerate(rmap.x_m):
            r = plan(dataclasses.replace(SCEN, goal_m=(float(x), float(h))), Params(), refine=False, trajectories=False)
            kind = r.kind if r.best is not None else "unreachable"
            assert rmap.kind[j, i] == kind
            if r.best is None:
                assert math.isnan(rmap.energy_J[j, i]) and math.isnan(rmap.battery_share[j, i])
            else:
                assert rmap.energy_J[j, i] == r.best.energy_J
                assert (rmap.thrust[j, i], rmap.pitch_rad[j, i]) == (r.best.thrust, r.best.pitch_rad)


def test_cells_obey_the_physics(rmap):
    climb = rmap.kind == "climb-glide"
    glide = rmap.kind == "glide-only"
    assert climb.any() and glide.any() and (rmap.kind == "unreachable").any()
    # gliding is free, climbing costs energy, and no goal below A needs a climb that one above A at the same x does not
    assert np.all(rmap.energy_J[glide] == 0) and np.all(rmap.energy_J[climb] > 0)
    assert np.all(rmap.h_m[np.nonzero(glide)[0]] < SCEN.start_m[1])
    # still air: a goal behind A costs what its mirror image ahead of A costs
    mirror = np.isclose(rmap.x_m[:, None], 2 * SCEN.start_m[0] - rmap.x_m[None, :])
    for i, k in zip(*np.nonzero(mirror)):
        np.testing.assert_allclose(rmap.energy_J[:, i], rmap.energy_J[:, k], rtol=1e-9, equal_nan=True)
    usable = rmap.battery_Wh * 3600 * rmap.usable_fraction
    np.testing.assert_allclose(rmap.battery_share[climb], rmap.energy_J[climb] / usable)
    assert rmap.shared_climbs > 0


def test_json_cells_have_the_documented_keys(rmap):
    d = json.loads(json.dumps(rmap.to_dict()))
    assert len(d["cells"]) == 24
    keys = {"x_m", "h_m", "energy_J", "thrust", "pitch_rad", "kind", "battery_share"}
    assert all(keys <= set(c) for c in d["cells"])
    assert {c["kind"] for c in d["cells"]} <= {"climb-glide", "glide-only", "unreachable"}
    assert all(c["energy_J"] is None for c in d["cells"] if c["kind"] == "unreachable")
    assert len(rmap.to_frame()) == 24


def test_shared_climbs_change_no_plan():
    cache = ClimbCache()
    for h in (35.0, 60.0, 80.0):
        s = dataclasses.replace(SCEN, goal_m=(260.0, h))
        a = plan(s, Params(), refine=True, trajectories=False)
        b = plan(s, Params(), refine=True, trajectories=False, climbs=cache)
        assert [c.status for c in a.candidates] == [c.status for c in b.candidates]
        assert [c.energy_J for c in a.candidates] == [c.energy_J for c in b.candidates]
        assert a.refined.candidate.energy_J == b.refined.candidate.energy_J
    assert cache.hits == 2  # the column's first plan flies the climbs, the other two reuse them


def test_tasks_are_column_blocks_of_enough_cells():
    x, h = np.arange(10.0), np.arange(3.0)
    tasks = reach_tasks(SCEN, Params(), x, h, refine=False)
    assert all(len(t.goals) >= MIN_TASK_CELLS or t is tasks[-1] for t in tasks)
    cells = [(i, j) for t in tasks for i, j in zip(t.columns, t.rows)]
    assert sorted(cells) == [(i, j) for i in range(10) for j in range(3)]  # every cell once
    assert all(len(set(t.columns)) * 3 == len(t.goals) for t in tasks)  # whole columns


def test_a_failing_cell_is_recorded_with_its_error(monkeypatch):
    real = reach_mod._plan_cell

    def flaky(scenario, params, goal, refine, climbs):
        if goal[0] > 300:
            raise RuntimeError(f"no luck at {goal[0]:g} m")
        return real(scenario, params, goal, refine, climbs)

    monkeypatch.setattr(reach_mod, "_plan_cell", flaky)
    r = reach_map(SCEN, Params(), scheduler="serial", **RANGES)
    failed = r.kind == "failed"
    assert failed.any() and np.all(failed == (r.x_m[None, :] > 300))
    assert all(e.startswith("RuntimeError: no luck") for e in r.error[failed])
    assert (r.kind[~failed] != "cancelled").all() and r.feasible


def test_a_failing_task_is_recorded_not_lost():
    out = run_tasks(math.sqrt, [4.0, -1.0, 9.0])
    assert [o.result for o in out.outcomes] == [2.0, None, 3.0]
    assert out.outcomes[1].error == "ValueError: math domain error"


def test_progress_and_cancelling():
    calls = []
    stop_after = {"n": 0}

    def should_stop():
        stop_after["n"] += 1
        return stop_after["n"] > 1  # let one task run

    r = reach_map(SCEN, Params(), x_range_m=(0.0, 400.0), h_range_m=(0.0, 60.0), cells=(8, 4), scheduler="serial",
                  progress=lambda d, t: calls.append((d, t)), should_stop=should_stop)
    assert r.cancelled and (r.kind == "cancelled").any() and (r.kind != "cancelled").any()
    assert calls[0] == (0, 32) and all(t == 32 for _, t in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    full = []
    reach_map(SCEN, Params(), x_range_m=(0.0, 400.0), h_range_m=(0.0, 60.0), cells=(8, 4), scheduler="serial",
              progress=lambda d, t: full.append(d))
    assert full[-1] == 32


def _narrow_fit(scale: float) -> dict:
    p = Params()
    names = ("CL1", "Cd1")
    mean = [p.climb.CL1, p.climb.Cd1]
    return {"mode": "climb", "names": names, "mean": mean, "covariance": np.diag([(scale * abs(m)) ** 2 for m in mean])}


def test_monte_carlo_probability_follows_the_battery():
    kw = dict(monte_carlo=_narrow_fit(1e-9), n_samples=3, seed=1, scheduler="serial", **RANGES)
    big = reach_map(SCEN, Params(), **kw)
    reachable = np.isin(big.kind, ("climb-glide", "glide-only"))
    # draws all but equal to the fitted set: reached in every draw where the nominal plan reaches, never elsewhere
    np.testing.assert_array_equal(big.probability, reachable.astype(float))
    assert big.n_valid == 3
    tiny = reach_map(SCEN, Params(), battery_Wh=1e-4, **kw)  # 0.36 J: no climb fits, gliding is still free
    np.testing.assert_array_equal(tiny.probability, (tiny.kind == "glide-only").astype(float))
    d = tiny.to_dict()
    assert d["monte_carlo"]["n_samples"] == 3 and all(c["probability"] in (0.0, 1.0) for c in d["cells"])


def test_monte_carlo_spread_gives_probabilities_between():
    r = reach_map(SCEN, Params(), monte_carlo=_narrow_fit(0.15), n_samples=6, seed=3, scheduler="serial",
                  x_range_m=(100.0, 400.0), h_range_m=(40.0, 120.0), cells=(3, 3))
    p = r.probability
    assert np.all((p >= 0) & (p <= 1)) and r.n_valid <= 6
    assert np.all(p[r.kind == "unreachable"] <= 1)


def test_bad_reach_inputs():
    with pytest.raises(ValueError, match="cells"):
        reach_map(SCEN, Params(), cells=(0, 3))
    with pytest.raises(ValueError, match="x_range"):
        reach_map(SCEN, Params(), x_range_m=(10.0, 10.0))
    with pytest.raises(ValueError, match="h_range.*min_altitude_m"):
        reach_map(SCEN, Params(), h_range_m=(-10.0, 50.0), cells=(2, 2))
    with pytest.raises(ValueError, match="scheduler"):
        reach_map(SCEN, Params(), cells=(2, 2), scheduler="nowhere")
    with pytest.raises(ValueError, match="battery_Wh"):
        reach_map(SCEN, Params(), cells=(2, 2), battery_Wh=0.0)
    with pytest.raises(ValueError, match="monte_carlo"):
        reach_map(SCEN, Params(), cells=(2, 2), monte_carlo={"mode": "climb"})


def test_local_without_dask_says_how_to_get_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now raises ImportError
    with pytest.raises(ValueError, match=r"pip install -e \.\[dask\]"):
        reach_map(SCEN, Params(), cells=(2, 2), scheduler="local")
    assert reach_mod.choose_scheduler("auto", 10**6)[0] == "serial"


def test_dask_gives_the_serial_result(rmap):
    pytest.importorskip("distributed")
    r = reach_map(SCEN, Params(), scheduler="local", workers=2, **RANGES)
    assert r.scheduler == "local" and r.workers == 2
    np.testing.assert_array_equal(r.kind, rmap.kind)
    for name in ("energy_J", "thrust", "pitch_rad", "battery_share"):
        np.testing.assert_array_equal(getattr(r, name), getattr(rmap, name))
    out = run_tasks(math.sqrt, [4.0, -1.0], scheduler="local", workers=1)
    assert out.outcomes[0].result == 2.0 and out.outcomes[1].error.startswith("ValueError")


def test_reach_cli_json_and_errors(cli, tmp_path):
    code, out, _ = cli("study", "reach", "--cells", "3", "2", "--pitches", "7", "--thrusts", "5", "--json", "--quiet")
    assert code == 0
    d = json.loads(out)
    assert len(d["cells"]) == 6 and d["scheduler"] == "serial"
    code, out, _ = cli("study", "reach", "--cells", "3", "2", "--pitches", "7", "--thrusts", "5", "--quiet")
    assert code == 0 and "map (altitude down the rows" in out
    code, _, err = cli("study", "reach", "--cells", "3", "0")
    assert code == 1 and err.count("\n") == 1 and "cells" in err
    code, _, err = cli("study", "reach", "--scheduler", "bogus")
    assert code == 2 and "scheduler" in err
    page = tmp_path / "reach.html"
    code, _, _ = cli("study", "reach", "--cells", "2", "2", "--pitches", "5", "--thrusts", "3", "--html", str(page), "--quiet")
    assert code == 0 and page.stat().st_size > 10_000


def test_reach_figure_marks_a_and_b(rmap):
    from model.studies.report import figures_for, make_reach_figure

    fig = make_reach_figure(rmap)
    heat = [t for t in fig.data if t.type == "heatmap"]
    assert len(heat) == 1 and np.asarray(heat[0].z).shape == (4, 6)
    names = {t.name for t in fig.data}
    assert {"start A", "goal B"} <= names
    assert len(figures_for(rmap)) == 1
    mc = reach_map(SCEN, Params(), monte_carlo=_narrow_fit(1e-9), n_samples=2, scheduler="serial",
                   x_range_m=(100.0, 300.0), h_range_m=(30.0, 60.0), cells=(2, 2))
    assert sum(t.type == "heatmap" for t in make_reach_figure(mc, goal_m=(200.0, 45.0)).data) == 2
