"""Geo-referenced legs: distances and bearings on WGS84, altitudes, the 2D scenario, bad input."""

import math

import numpy as np
import pytest

from model.planning.geo import EARTH_MEAN_RADIUS_M, GeoLeg, haversine_m, initial_bearing_deg
from model.planning.scenario import Scenario

# WGS84, from its defining constants (written out here so the test does not share the model's)
A_M, F = 6378137.0, 1 / 298.257223563
E2 = F * (2 - F)


def _radii(lat_deg):
    s2 = math.sin(math.radians(lat_deg)) ** 2
    return A_M * (1 - E2) / (1 - E2 * s2) ** 1.5, A_M / math.sqrt(1 - E2 * s2)


@pytest.mark.parametrize("lat", [0.0, 52.27, 69.0, -33.9])
@pytest.mark.parametrize("heading", [0.0, 45.0, 75.0, 90.0, 200.0, 315.0])
def test_a_short_leg_has_the_ellipsoids_length_and_azimuth(lat, heading):
    # over 200 m the ellipsoid is its tangent plane at the midpoint: a metre north is 1/M rad of
    # latitude, a metre east 1/(N cos lat) rad of longitude
    leg = GeoLeg.from_heading(lat, 6.87, heading, 200.0, 20.0, 50.0)
    mid = 0.5 * (lat + leg.goal_lat_deg)
    m, n = _radii(mid)
    north = math.radians(leg.goal_lat_deg - lat) * m
    dlon = math.radians((leg.goal_lon_deg - 6.87 + 180) % 360 - 180)
    east = dlon * n * math.cos(math.radians(mid))
    assert math.hypot(north, east) == pytest.approx(200.0, rel=2e-6)
    # the chord's azimuth is the midpoint's: the start's turned by the meridians' convergence
    chord = math.degrees(math.atan2(east, north) - 0.5 * dlon * math.sin(math.radians(mid))) % 360
    assert (chord - heading + 180) % 360 - 180 == pytest.approx(0.0, abs=2e-5)
    assert leg.distance_m == pytest.approx(200.0, rel=1e-9)
    assert (leg.bearing_deg - heading + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-7)


def test_the_mean_sphere_stays_within_its_documented_error():
    for lat in (0.0, 30.0, 52.27, 70.0):
        for heading in range(0, 360, 15):
            leg = GeoLeg.from_heading(lat, 6.87, heading, 5000.0, 20.0, 50.0)
            d = haversine_m(lat, 6.87, leg.goal_lat_deg, leg.goal_lon_deg, EARTH_MEAN_RADIUS_M)
            assert -0.0042 < d / 5000.0 - 1 < 0.0057


def test_from_points_and_from_heading_agree():
    a = GeoLeg.from_heading(52.2733, 6.875, 75.0, 3000.0, 20.0, 50.0, home_alt_amsl_m=34.0)
    b = GeoLeg.from_points(52.2733, 6.875, a.goal_lat_deg, a.goal_lon_deg, 20.0, 50.0, home_alt_amsl_m=34.0)
    assert b.distance_m == pytest.approx(3000.0, rel=1e-10)
    assert b.bearing_deg == pytest.approx(75.0, abs=1e-8)
    lat, lon = b.locate(np.array([0.0, 3000.0]))
    assert lat[0] == pytest.approx(52.2733, abs=1e-12) and lon[0] == pytest.approx(6.875, abs=1e-12)
    assert lat[1] == pytest.approx(a.goal_lat_deg, abs=1e-10) and lon[1] == pytest.approx(a.goal_lon_deg, abs=1e-10)


def test_positions_along_the_leg_lie_on_the_track_at_their_distance():
    leg = GeoLeg.from_heading(52.2733, 6.875, 120.0, 4000.0, 20.0, 50.0)
    x = np.linspace(0.0, 4000.0, 9)
    lat, lon, alt = leg.locate(x, np.full(9, 33.0))
    d = haversine_m(leg.home_lat_deg, leg.home_lon_deg, lat, lon, leg.radius_m)
    np.testing.assert_allclose(d, x, atol=1e-6)
    b = initial_bearing_deg(leg.home_lat_deg, leg.home_lon_deg, lat[1:], lon[1:])
    np.testing.assert_allclose(b, leg.sphere_bearing_deg, atol=1e-9)
    np.testing.assert_allclose(alt, 33.0)


def test_altitudes_are_kept_above_home_and_converted_from_amsl():
    home = GeoLeg.from_heading(52.0, 6.0, 90.0, 500.0, 20.0, 50.0, home_alt_amsl_m=34.0)
    amsl = GeoLeg.from_heading(52.0, 6.0, 90.0, 500.0, 54.0, 84.0, home_alt_amsl_m=34.0, alt_ref="amsl")
    assert (amsl.start_alt_m, amsl.goal_alt_m) == pytest.approx((20.0, 50.0))
    assert (home.start_alt_amsl_m, home.goal_alt_amsl_m) == pytest.approx((54.0, 84.0))


def test_the_leg_yields_the_2d_scenario():
    leg = GeoLeg.from_heading(52.0, 6.0, 33.0, 300.0, 20.0, 50.0)
    s = leg.scenario(Scenario(airspeed_m_s=13.0))
    assert s.start_m == (0.0, 20.0) and s.goal_m == pytest.approx((300.0, 50.0)) and s.airspeed_m_s == 13.0


def test_a_negative_distance_turns_the_heading_round():
    leg = GeoLeg.from_heading(52.0, 6.0, 30.0, -800.0, 20.0, 50.0)
    assert leg.bearing_deg == pytest.approx(210.0, abs=1e-7) and leg.distance_m == pytest.approx(800.0)


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(home_lat_deg=91.0), "home latitude"),
        (dict(home_lat_deg=-90.5), "home latitude"),
        (dict(home_lon_deg=181.0), "home longitude"),
        (dict(goal_lat_deg=95.0), "goal latitude"),
        (dict(goal_lat_deg=52.0, goal_lon_deg=6.0), "B is at home"),
        (dict(goal_lat_deg=53.0), "km long"),
        (dict(home_alt_amsl_m=math.nan), "home altitude"),
        (dict(alt_ref="agl"), "alt_ref"),
    ],
)
def test_bad_points_name_the_argument(kwargs, needle):
    args = dict(home_lat_deg=52.0, home_lon_deg=6.0, goal_lat_deg=52.001, goal_lon_deg=6.002, start_alt_m=20.0,
                goal_alt_m=50.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=needle):
        GeoLeg.from_points(**args)


def test_bad_headings_name_the_argument():
    with pytest.raises(ValueError, match="distance"):
        GeoLeg.from_heading(52.0, 6.0, 75.0, 0.0, 20.0, 50.0)
    with pytest.raises(ValueError, match="heading"):
        GeoLeg.from_heading(52.0, 6.0, math.inf, 100.0, 20.0, 50.0)
    with pytest.raises(ValueError, match="pole"):
        GeoLeg.from_heading(90.0, 6.0, 75.0, 100.0, 20.0, 50.0)
