"""Constraints every plan respects: a minimum altitude and a minimum arrival airspeed."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.flight.presets import DEFAULT_PRESET, get_preset
from model.planning.planner import CANDIDATE_STATUSES, Grid, Scenario, evaluate_candidates, plan

SEED = get_preset("seed-2018")
SMALL = Grid(n_pitch=9, n_thrust=5)


def ok_flights(r):
    out = [c for c in r.candidates if c.ok]
    if r.refined is not None:
        out.append(r.refined.candidate)
    return out


def test_new_statuses_are_known():
    assert {"below minimum altitude", "below minimum arrival speed"} <= set(CANDIDATE_STATUSES)


@settings(max_examples=12, deadline=None)
@given(h0=st.floats(5.0, 60.0), dx=st.floats(150.0, 400.0), dh=st.floats(-30.0, 40.0), below=st.floats(0.0, 0.3),
       preset=st.sampled_from(["seed-2018", DEFAULT_PRESET]))
def test_no_ok_candidate_goes_below_the_minimum_altitude(h0, dx, dh, below, preset):
    # a floor just under the start: climbs that dip at first and glides that sag are the cases it catches
    goal_h = max(h0 + dh, h0 - below)
    sc = Scenario(start_m=(0.0, h0), goal_m=(dx, goal_h), grid=SMALL, min_altitude_m=min(h0, goal_h) - below)
    r = plan(sc, get_preset(preset))
    for c in ok_flights(r):
        assert c.trajectory is not None
        assert c.trajectory.h_m.min() >= sc.min_altitude_m - 1e-9


def test_a_raised_floor_removes_the_candidates_that_dip():
    base = Scenario(start_m=(0.0, 20.0), goal_m=(300.0, 25.0))
    free = plan(dataclasses.replace(base, min_altitude_m=0.0), SEED)
    dips = [c for c in free.candidates if c.ok and c.trajectory.h_m.min() < 19.95]
    assert dips  # some climbs sink below the start before they climb
    floored = plan(dataclasses.replace(base, min_altitude_m=19.95), SEED)
    status = {(c.pitch_rad, c.thrust): c.status for c in floored.candidates}
    assert all(status[(c.pitch_rad, c.thrust)] == "below minimum altitude" for c in dips)
    # candidates that stay clearly above keep their status and energy (the check samples four times denser
    # than a Trajectory, so it also sees the few millimetres a sampled path can hide between its samples)
    keep = [c for c in free.candidates if c.ok and c.trajectory.h_m.min() >= 19.95 + 0.01]
    by_node = {(c.pitch_rad, c.thrust): c for c in floored.candidates}
    for c in keep:
        assert by_node[(c.pitch_rad, c.thrust)].ok and by_node[(c.pitch_rad, c.thrust)].energy_J == c.energy_J


def test_minimum_arrival_airspeed():
    sc = Scenario(start_m=(0.0, 20.0), goal_m=(300.0, 25.0), min_arrival_airspeed_m_s=11.0)
    r = plan(sc, SEED)
    assert any(c.status == "below minimum arrival speed" for c in r.candidates)
    for c in ok_flights(r):
        assert c.trajectory.airspeed_m_s[-1] >= 11.0
    free = plan(dataclasses.replace(sc, min_arrival_airspeed_m_s=None), SEED)
    assert r.best.energy_J >= free.best.energy_J  # a constraint never makes the plan cheaper


def test_glide_only_plan_that_breaks_a_constraint_says_so():
    sc = Scenario(start_m=(0.0, 60.0), goal_m=(300.0, 0.0), min_arrival_airspeed_m_s=20.0)
    r = plan(sc, SEED)
    assert r.best is None and "minimum arrival airspeed" in r.warnings[-1]


def test_evaluate_candidates_applies_the_constraints():
    sc = Scenario(start_m=(0.0, 20.0), goal_m=(300.0, 25.0), min_altitude_m=19.99)
    pitches = np.array([-0.2, 0.1])
    c = evaluate_candidates(sc, SEED, pitches, np.array([1.0, 1.0]), trajectories=True)
    for cand in c:
        assert cand.status in CANDIDATE_STATUSES
        if cand.ok:
            assert cand.trajectory.h_m.min() >= 19.99


@pytest.mark.parametrize("kw, name", [
    (dict(start_m=(0.0, 20.0), min_altitude_m=30.0), "start_m"),
    (dict(goal_m=(300.0, 5.0), min_altitude_m=10.0, start_m=(0.0, 20.0)), "goal_m"),
    (dict(min_altitude_m=math.nan), "min_altitude_m"),
    (dict(min_arrival_airspeed_m_s=-1.0), "min_arrival_airspeed_m_s"),
    (dict(min_arrival_airspeed_m_s=math.inf), "min_arrival_airspeed_m_s"),
])
def test_bad_constraints_are_named(kw, name):
    with pytest.raises(ValueError, match=name):
        plan(Scenario(**kw))


def test_cli_constraints(cli):
    code, _, err = cli("plan", "--min-altitude", "30")
    assert code == 1 and len(err.strip().splitlines()) == 1 and "start_m" in err and "Traceback" not in err
    code, out, _ = cli("plan", "--preset", "seed-2018", "--goal", "300", "25", "--min-arrival-speed", "11", "--pitches", "9",
                       "--thrusts", "5")
    assert code == 0 and "below minimum arrival speed" in out


@pytest.mark.parametrize("preset", ["seed-2018", DEFAULT_PRESET])
def test_a_glide_never_gains_energy_so_a_safe_glide_needs_no_sampling(preset):
    # the planner skips sampling glides that cannot dip below the floor: g h + V^2 / 2 never rises while
    # gliding with a drag along the airspeed that is nowhere negative (both presets' glide set)
    r = plan(Scenario(), get_preset(preset), refine=False)
    g = r.params.airframe.g_m_s2
    for c in ok_flights(r):
        tr = c.trajectory
        glide = tr.mode == 1
        e = g * tr.h_m[glide] + 0.5 * tr.airspeed_m_s[glide] ** 2
        assert np.all(np.diff(e) <= 1e-6 * e[0])
