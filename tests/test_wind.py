"""Wind by direction: the components against a track, the crab, and what a crosswind costs a plan."""

import math

import numpy as np
import pytest

from model.flight.params import Params, Wind
from model.planning.planner import plan
from model.planning.scenario import Grid, Scenario
from model.planning.wind import WindByDirection, check_crosswind, crab, crosswind_report

SMALL = Scenario(grid=Grid(n_pitch=7, n_thrust=5))


def _velocity(speed, towards_deg):
    """(north, east) of a velocity heading ``towards_deg``."""
    return np.array([math.cos(math.radians(towards_deg)), math.sin(math.radians(towards_deg))]) * speed


@pytest.mark.parametrize("track", [0.0, 75.0, 200.0])
@pytest.mark.parametrize("from_deg", [0.0, 33.0, 90.0, 181.0, 300.0])
def test_components_are_the_wind_vector_on_the_track_axes(track, from_deg):
    w = WindByDirection(7.0, from_deg)
    along, cross = w.components(track)
    v = _velocity(7.0, from_deg + 180.0)  # a wind blows towards the opposite of where it comes from
    assert along == pytest.approx(float(v @ _velocity(1.0, track)), abs=1e-12)
    assert cross == pytest.approx(float(v @ _velocity(1.0, track + 90.0)), abs=1e-12)  # + to the right
    assert math.hypot(along, cross) == pytest.approx(7.0)


def test_head_and_tail_winds():
    assert WindByDirection(5.0, 75.0).components(75.0) == pytest.approx((-5.0, 0.0))  # from ahead: headwind
    assert WindByDirection(5.0, 255.0).components(75.0) == pytest.approx((5.0, 0.0), abs=1e-12)
    left, right = WindByDirection(5.0, 345.0).components(75.0), WindByDirection(5.0, 165.0).components(75.0)
    assert left[1] == pytest.approx(5.0) and right[1] == pytest.approx(-5.0)  # from the left pushes right


@pytest.mark.parametrize("cross", [-6.0, -1.0, 0.0, 2.5, 8.0])
def test_the_crab_holds_the_track(cross):
    v_air, track = 11.0, 40.0
    c = crab(v_air, cross)
    assert c.possible
    heading = track + c.crab_deg
    ground = _velocity(v_air, heading) + cross * _velocity(1.0, track + 90.0)
    assert float(ground @ _velocity(1.0, track + 90.0)) == pytest.approx(0.0, abs=1e-12)  # no drift off the track
    assert float(ground @ _velocity(1.0, track)) == pytest.approx(math.sqrt(v_air**2 - cross**2))
    assert c.along_air_m_s == pytest.approx(math.sqrt(v_air**2 - cross**2))
    assert c.cost_m_s == pytest.approx(v_air - c.along_air_m_s) and c.cost_m_s >= 0


def test_a_crosswind_as_fast_as_the_airspeed_is_impossible():
    for cross in (11.0, -11.0, 14.0):
        c = crab(11.0, cross)
        assert not c.possible and math.isnan(c.crab_deg) and math.isnan(c.along_air_m_s)
    with pytest.raises(ValueError, match="--wind-speed.*cannot hold the track"):
        check_crosswind(WindByDirection(12.0, 165.0), 75.0, {"best-glide airspeed": 11.0, "initial": 12.0},
                        name="--wind-speed")
    check_crosswind(WindByDirection(10.0, 165.0), 75.0, {"best-glide airspeed": 11.0})


def test_the_along_track_part_is_the_2d_wind():
    # a 4 m/s wind from 45 deg right of behind: the 2D plan is the one with its along-track part
    w = WindByDirection(4.0, 75.0 + 180.0 + 45.0)
    p_dir = w.applied_to(Params(), 75.0)
    p_x = Params(wind=Wind(x_m_s=4.0 * math.cos(math.radians(45.0)), h_m_s=0.0))
    assert p_dir.wind.x_m_s == pytest.approx(p_x.wind.x_m_s)
    a, b = plan(SMALL, p_dir, refine=False), plan(SMALL, Params(wind=Wind(p_dir.wind.x_m_s, 0.0)), refine=False)
    assert a.best.energy_J == pytest.approx(b.best.energy_J, rel=1e-12)


def test_the_crab_shortens_the_flight_along_the_track():
    w = WindByDirection(5.0, 75.0 - 90.0)  # from the left of a 75 deg track
    result = plan(SMALL, w.applied_to(Params(), 75.0))
    rep = crosswind_report(result, w, 75.0)
    assert rep.possible and rep.cross_m_s == pytest.approx(5.0) and rep.along_m_s == pytest.approx(0.0, abs=1e-12)
    tr = result.refined.candidate.trajectory
    v = np.abs(tr.vx_m_s)
    duration = tr.t_s[-1] - tr.t_s[0]
    cost = lambda s: s - math.sqrt(s * s - 25.0)  # falls as the airspeed rises
    assert duration * cost(v.max()) <= rep.shortfall_m <= duration * cost(v.min())
    assert rep.slowest.airspeed_m_s == pytest.approx(v.min())
    assert rep.slowest.crab_deg < 0  # a wind towards the right: head left into it


def test_a_crosswind_beating_the_flights_slowest_airspeed_is_reported():
    result = plan(SMALL, Params())  # a pure crosswind leaves the 2D plan as it is
    slowest = float(np.min(np.abs(result.refined.candidate.trajectory.vx_m_s)))
    w = WindByDirection(slowest + 0.05, 165.0)
    rep = crosswind_report(result, w, 75.0)
    assert not rep.possible and math.isnan(rep.shortfall_m)
    assert "cannot hold the track" in rep.warnings[0]
