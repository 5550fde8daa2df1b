"""The climb-glide planner: properties, the seed's branches, agreement with the reference, bad input."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.flight.params import Params, Wind
from model.planning.planner import (CANDIDATE_STATUSES, Grid, PlanCancelled, Scenario, evaluate_candidates, plan,
                                    refine_plan)
from model.planning.scenario import SEED_2018_GRID

SMALL = Grid(n_pitch=7, n_thrust=5)


@pytest.fixture(scope="module")
def default_plan():
    return plan(Scenario(grid=SEED_2018_GRID), Params())


def test_default_plan_arrives_within_tolerance(default_plan):
    r = default_plan
    assert r.kind == "climb-glide" and r.best is not None
    tol = r.scenario.tol_m
    ok = [c for c in r.candidates if c.ok]
    assert len(ok) > 10
    for c in ok:
        assert c.energy_J >= 0
        assert 0.0 <= c.arrival_gap_m <= tol
        tr = c.trajectory
        assert tr.x_m[-1] == pytest.approx(r.scenario.goal_m[0], abs=1e-6)
        assert 0.0 <= tr.h_m[-1] - r.scenario.goal_m[1] <= tol
        # energy grows during the climb only, at the candidate's power
        assert np.all(np.diff(tr.energy_J) >= -1e-9)
        assert tr.energy_J[-1] == pytest.approx(c.energy_J)
    assert {c.status for c in r.candidates} <= set(CANDIDATE_STATUSES)
    assert r.best.energy_J == min(c.energy_J for c in ok)


def test_seed_climb_set_speeds_are_flagged(default_plan):
    # the seed's climb set keeps accelerating: the plan must say so, not hide it
    assert default_plan.best.over_top_speed
    assert any("top speed" in w for w in default_plan.warnings)


def test_refined_optimum_is_never_worse(default_plan):
    ref = default_plan.refined
    assert ref is not None and ref.candidate.ok
    assert ref.candidate.energy_J <= default_plan.best.energy_J
    assert ref.saving_J >= 0


def test_energy_grid_layout(default_plan):
    g = default_plan.scenario.grid
    e = default_plan.energy_grid()
    assert e.shape == (g.n_pitch, g.n_thrust)
    i, j = np.unravel_index(np.nanargmin(e), e.shape)
    assert g.pitches()[i] == pytest.approx(default_plan.best.pitch_rad)
    assert g.thrusts()[j] == pytest.approx(default_plan.best.thrust)
    # energy = P(throttle) * switch time, cell by cell
    p = default_plan.scenario.power_model().power_W(g.thrusts())
    np.testing.assert_allclose(e, default_plan.switch_time_grid() * p[None, :])


@settings(max_examples=12, deadline=None)
@given(dx=st.floats(150.0, 450.0), dh=st.floats(5.0, 45.0), x0=st.floats(-200.0, 200.0))
def test_mirrored_goal_mirrors_the_path(dx, dh, x0):
    base = Scenario(start_m=(x0, 20.0), goal_m=(x0 + dx, 20.0 + dh), grid=SMALL)
    mirror = dataclasses.replace(base, goal_m=(x0 - dx, 20.0 + dh))
    a = plan(base, refine=False)
    b = plan(mirror, refine=False)
    assert b.mirrored and not a.mirrored
    assert [c.status for c in a.candidates] == [c.status for c in b.candidates]
    if a.best is None:
        return
    assert b.best.energy_J == pytest.approx(a.best.energy_J, rel=1e-9)
    np.testing.assert_allclose(b.best.trajectory.x_m - x0, -(a.best.trajectory.x_m - x0), atol=1e-9)
    np.testing.assert_allclose(b.best.trajectory.h_m, a.best.trajectory.h_m, atol=1e-9)
    np.testing.assert_allclose(b.best.trajectory.vx_m_s, -a.best.trajectory.vx_m_s, atol=1e-9)


def test_mirror_with_wind_needs_the_wind_mirrored_too():
    sc = Scenario(goal_m=(300.0, 50.0), grid=SMALL)
    head = Params(wind=Wind(x_m_s=-3.0))
    a = plan(sc, head, refine=False)
    b = plan(dataclasses.replace(sc, goal_m=(-300.0, 50.0)), Params(wind=Wind(x_m_s=3.0)), refine=False)
    assert b.best.energy_J == pytest.approx(a.best.energy_J, rel=1e-9)
    # and a headwind costs more than a calm day
    assert a.best.energy_J > plan(sc, Params(), refine=False).best.energy_J


@settings(max_examples=10, deadline=None)
@given(dx=st.floats(150.0, 450.0), dh=st.floats(5.0, 60.0), power=st.sampled_from(["linear", "quadratic", "cubic"]))
def test_energy_is_non_negative_and_refinement_never_loses(dx, dh, power):
    r = plan(Scenario(goal_m=(dx, 20.0 + dh), grid=SMALL, power=power))
    for c in r.candidates:
        if c.ok:
            assert c.energy_J >= 0 and 0 <= c.arrival_gap_m <= r.scenario.tol_m
    if r.best is not None:
        assert r.refined.candidate.energy_J <= r.best.energy_J


@pytest.mark.slow
def test_fast_and_reference_planners_agree():
    sc = Scenario(grid=Grid(n_pitch=3, pitch_range_rad=(-0.1, 0.3), n_thrust=3))
    fast = plan(sc, refine=False, trajectories=False)
    ref = plan(sc, integrator="reference", refine=False, trajectories=False)
    assert [c.status for c in fast.candidates] == [c.status for c in ref.candidates]
    for a, b in zip(fast.candidates, ref.candidates):
        if a.ok:
            assert a.energy_J == pytest.approx(b.energy_J, rel=5e-3)


def test_goal_steeper_than_the_best_climb_is_unreachable(default_plan):
    r = plan(Scenario(goal_m=(100.0, 500.0)))
    assert r.kind == "unreachable" and r.best is None
    assert "maximum steady climb slope" in r.warnings[0]
    assert f"{r.max_climb.slope:.3f}" in r.warnings[0]


def test_goal_below_the_steepest_glide_is_unreachable():
    r = plan(Scenario(start_m=(0.0, 300.0), goal_m=(100.0, 0.0)))
    assert r.kind == "unreachable"
    assert "steepest steady glide" in r.warnings[0] and f"{r.steepest_glide.slope:.3f}" in r.warnings[0]


def test_goal_straight_above_is_unreachable():
    r = plan(Scenario(start_m=(10.0, 20.0), goal_m=(10.0, 60.0)))
    assert r.kind == "unreachable" and "straight above" in r.warnings[0]


def test_goal_below_the_glide_line_is_reached_by_gliding():
    sc = Scenario(start_m=(0.0, 100.0), goal_m=(300.0, 20.0))  # slope -0.27, below the best glide's -0.156
    r = plan(sc)
    assert r.kind == "glide-only"
    assert r.best.energy_J == 0.0 and r.best.thrust == 0.0
    assert 0.0 <= r.best.arrival_gap_m <= sc.tol_m
    assert r.best.pitch_rad < r.glide.pitch_rad  # steeper than the best glide
    assert any("below the best-glide line" in w for w in r.warnings)
    with pytest.raises(ValueError, match="gliding alone"):
        evaluate_candidates(sc, Params(), np.array([0.1]), np.array([0.5]))


def test_a_set_that_stalls_everything_says_so():
    # a stall angle below every climb pitch: each climb starts (alpha = pitch) already stalled
    from model.flight.params import Limits

    sc = Scenario(grid=Grid(n_pitch=4, pitch_range_rad=(0.15, 0.4), n_thrust=3))
    r = plan(sc, Params(limits=Limits(stall_alpha_rad=0.1)))
    assert r.best is None
    assert all(c.status == "stalled" for c in r.candidates)
    assert any("stalls every candidate" in w for w in r.warnings)


def test_evaluate_candidates_matches_the_grid(default_plan):
    c = default_plan.best
    (e,) = evaluate_candidates(default_plan.scenario, Params(), np.array([c.pitch_rad]), np.array([c.thrust]))
    assert e.energy_J == pytest.approx(c.energy_J, rel=1e-12)


def test_to_dict_has_the_issue_keys(default_plan):
    d = default_plan.to_dict()
    assert set(d["best"]) >= {"pitch_rad", "thrust", "t_switch_s", "energy_J", "arrival_gap_m"}
    assert set(d["glide"]) >= {"pitch_rad", "slope"}
    assert len(d["candidates"]) == 21 * 17
    assert set(d["candidates"][0]) >= {"pitch_rad", "thrust", "status", "t_switch_s", "energy_J"}


@pytest.mark.parametrize(
    "scenario,name",
    [
        (Scenario(airspeed_m_s=0.0), "airspeed_m_s"),
        (Scenario(airspeed_m_s=math.nan), "airspeed_m_s"),
        (Scenario(tol_m=0.0), "tol_m"),
        (Scenario(power="quartic"), "power"),
        (Scenario(start_m=(0.0, math.inf)), "start_m"),
        (Scenario(goal_m=(1.0,)), "goal_m"),
        (Scenario(grid=Grid(n_pitch=0)), "n_pitch"),
        (Scenario(grid=Grid(n_thrust=2.5)), "n_thrust"),
        (Scenario(grid=Grid(pitch_range_rad=(0.4, -0.4))), "pitch_range_rad"),
        (Scenario(grid=Grid(pitch_range_rad=(-2.0, 0.4))), "pitch_range_rad"),
        (Scenario(grid=Grid(thrust_range=(0.2, 1.5))), "thrust_range"),
        (Scenario(grid=Grid(thrust_range=(0.5, 0.5))), "grid"),
        (Scenario(max_time_s=-1.0), "max_time_s"),
    ],
)
def test_bad_scenarios_are_named(scenario, name):
    with pytest.raises(ValueError, match=name):
        plan(scenario)


def test_unreachable_messages_in_strong_vertical_wind_say_which_way_the_air_moves():
    # issue 9: in a 50 m/s updraft the goal above the start was said to "lie below the start"
    from model.flight.presets import get_preset

    up = plan(Scenario(), dataclasses.replace(Params(), wind=Wind(0.0, 50.0)), refine=False)
    assert up.kind == "unreachable" and up.steepest_glide.slope > 0 < up.goal_slope  # every glide rises
    assert "below the start" not in up.warnings[0] and "updraft" in up.warnings[0]
    assert f"{up.steepest_glide.slope:.3f}" in up.warnings[0]
    down = plan(Scenario(goal_m=(300.0, 25.0)), dataclasses.replace(get_preset("calibrated"), wind=Wind(0.0, -8.0)),
                refine=False)
    assert down.kind == "unreachable" and down.max_climb.slope < 0 < down.goal_slope  # every climb sinks
    assert "downdraft" in down.warnings[0] and f"{down.max_climb.slope:.3f}" in down.warnings[0]


def test_a_grid_is_bounded_in_candidates_not_only_per_axis():
    # issue 9: 400 x 400 candidates took 70 s and 3.4 GB
    from model.planning.scenario import MAX_GRID_CANDIDATES, validate_scenario

    with pytest.raises(ValueError, match="n_pitch x n_thrust"):
        validate_scenario(Scenario(grid=Grid(n_pitch=400, n_thrust=400)))
    validate_scenario(Scenario(grid=Grid(n_pitch=400, n_thrust=MAX_GRID_CANDIDATES // 400)))


def test_a_phase_time_too_short_to_step_is_refused():
    # issue 9 fuzzing: 5e-324 s made the integrator's first step divide by zero
    from model.planning.scenario import validate_scenario

    with pytest.raises(ValueError, match="max_time_s"):
        validate_scenario(Scenario(max_time_s=5e-324))


# --------------------------------------------------------------------------------------------------
# cooperative cancellation (should_stop)


def _counting(limit):
    """A should_stop that returns True from its ``limit``-th call on, counting every call."""
    calls = []

    def should_stop():
        calls.append(1)
        return len(calls) >= limit
    return should_stop, calls


def test_should_stop_never_true_changes_nothing():
    stop, calls = _counting(10**9)
    free = plan(Scenario(), Params())
    r = plan(Scenario(), Params(), should_stop=stop)
    assert len(calls) > 5, "asked between the batched integrator calls"
    assert r.best.energy_J == free.best.energy_J
    assert r.refined.candidate.energy_J == free.refined.candidate.energy_J


@pytest.mark.parametrize("limit", [1, 3, 12])
def test_should_stop_cancels_the_plan_between_integrator_calls(limit):
    stop, calls = _counting(limit)
    with pytest.raises(PlanCancelled):
        plan(Scenario(), Params(), should_stop=stop)
    assert len(calls) == limit, "stops at the first True, calls nothing more"


def test_should_stop_cancels_the_refinement():
    r = plan(Scenario(), Params(), refine=False)
    stop, calls = _counting(2)
    with pytest.raises(PlanCancelled):
        refine_plan(r, should_stop=stop)
    assert refine_plan(r, should_stop=lambda: False).candidate.energy_J <= r.best.energy_J


def test_should_stop_must_be_callable():
    with pytest.raises(ValueError, match="should_stop"):
        plan(Scenario(), Params(), should_stop=True)
