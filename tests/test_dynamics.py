"""Physics of eqs 3.3-3.6: analytic limits, steady flight, wind and the mode switch."""

import dataclasses

import numpy as np
import pytest

from model.flight.dynamics import H_E, U_B, W_B, X_E, ground_velocity, initial_state, mode_constants, reproject, rhs
from model.flight.integrate import FastIntegrator, ReferenceIntegrator, RunStatus
from model.flight.params import AeroCoefficients, Limits, Params, Wind
from model.flight.steady import best_glide, steady_state

INTEGRATORS = [FastIntegrator(), ReferenceIntegrator()]
NO_AERO = AeroCoefficients(Cd1=0.0, Cd2=0.0, CL1=0.0, CL2=0.0, CdL=0.0, F_N=0.0)


@pytest.mark.parametrize("integ", INTEGRATORS, ids=lambda i: i.name)
@pytest.mark.parametrize("pitch", [-0.3, 0.0, 0.25])
def test_no_aero_is_a_projectile(integ, pitch):
    # without aerodynamic forces the body frame only rotates the free fall: x = V t, h = h0 - g t^2 / 2
    params = Params(glide=NO_AERO, climb=NO_AERO, limits=Limits(stall_alpha_rad=1.55))
    g = params.airframe.g_m_s2
    c = mode_constants(params, "glide", np.array([pitch]))
    y0 = initial_state(5.0, 100.0, 20.0, np.array([pitch]))
    t = np.array([0.5, 1.3, 2.0])
    sol = integ.solve(y0, c, 2.0)
    assert sol.status[0] == RunStatus.TIME_LIMIT
    y = np.stack([sol.state_at(np.array([ti]))[:, 0] for ti in t], axis=1)
    np.testing.assert_allclose(y[X_E], 5.0 + 20.0 * t, atol=1e-6)
    np.testing.assert_allclose(y[H_E], 100.0 - 0.5 * g * t**2, atol=1e-6)


@pytest.mark.parametrize("integ", INTEGRATORS, ids=lambda i: i.name)
def test_thrust_only_accelerates_along_the_body(integ):
    # with thrust and no aero at pitch theta: acceleration F/m along the body x axis plus gravity
    aero = dataclasses.replace(NO_AERO, F_N=5.0)
    params = Params(glide=NO_AERO, climb=aero, limits=Limits(stall_alpha_rad=1.55))
    m, g, th = params.airframe.mass_kg, params.airframe.g_m_s2, 0.2
    c = mode_constants(params, "climb", np.array([th]), np.array([1.0]))
    y0 = initial_state(0.0, 0.0, 10.0, np.array([th]))
    sol = integ.solve(y0, c, 1.5)
    t = sol.t_end[0]
    ax, ah = 5.0 / m * np.cos(th), 5.0 / m * np.sin(th) - g
    np.testing.assert_allclose(sol.y_end[X_E, 0], 10.0 * t + 0.5 * ax * t**2, atol=1e-6)
    np.testing.assert_allclose(sol.y_end[H_E, 0], 0.5 * ah * t**2, atol=1e-6)


def test_zero_thrust_climb_is_the_glide():
    params = Params(climb=dataclasses.replace(Params().glide, F_N=8.9))
    pitch = np.linspace(-0.3, 0.2, 6)
    cg = mode_constants(params, "glide", pitch)
    cc = mode_constants(params, "climb", pitch, np.zeros_like(pitch))
    y0 = initial_state(0.0, 50.0, 14.0, pitch)
    a = FastIntegrator().solve(y0, cg, 8.0)
    b = FastIntegrator().solve(y0, cc, 8.0)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.y_end, b.y_end, rtol=0, atol=1e-12)


@pytest.mark.parametrize("mode,throttle", [("glide", 0.0), ("climb", 0.4), ("climb", 1.0)])
def test_steady_flight_balances_forces(seed_params, mode, throttle):
    pitch = np.linspace(-0.4, 0.4, 17)
    ss = steady_state(seed_params, mode, pitch, throttle)
    assert ss.stable.any()
    c = mode_constants(seed_params, mode, pitch, throttle)
    y = np.stack([ss.u_b, ss.w_b, np.zeros_like(pitch), np.zeros_like(pitch)])
    d = rhs(y, c)
    ok = ss.exists
    scale = ss.u_b[ok] ** 2 * seed_params.airframe.k_per_m
    assert np.all(np.abs(d[U_B, ok]) <= 1e-9 * np.maximum(1, scale))
    assert np.all(np.abs(d[W_B, ok]) <= 1e-9 * np.maximum(1, scale))
    # the steady flight path slope is the ratio of the ground velocities
    vx, vh = ground_velocity(y, c)
    np.testing.assert_allclose(ss.slope[ok], vh[ok] / vx[ok])


def test_steady_glide_is_an_attractor(seed_params):
    bg = best_glide(seed_params)
    c = mode_constants(seed_params, "glide", np.array([bg.pitch_rad]))
    y0 = initial_state(0.0, 100.0, 20.0, np.array([bg.pitch_rad]))
    sol = ReferenceIntegrator(rtol=1e-9, atol=1e-9).solve(y0, c, 200.0)
    assert np.hypot(sol.y_end[U_B, 0], sol.y_end[W_B, 0]) == pytest.approx(bg.airspeed_m_s, rel=1e-6)
    # and the best glide is the best: neighbouring pitches glide steeper
    for dp in (-0.02, 0.02):
        s = steady_state(seed_params, "glide", np.array([bg.pitch_rad + dp]))
        assert s.slope[0] < bg.slope


def test_wind_only_adds_to_the_ground_velocity(seed_params):
    wind = Wind(x_m_s=-4.0, h_m_s=1.5)
    pitch = np.array([-0.1, 0.05])
    y0 = initial_state(0.0, 30.0, 13.0, pitch)
    calm = FastIntegrator().solve(y0, mode_constants(seed_params, "glide", pitch), 6.0)
    windy = FastIntegrator().solve(y0, mode_constants(dataclasses.replace(seed_params, wind=wind), "glide", pitch), 6.0)
    np.testing.assert_allclose(windy.y_end[[U_B, W_B]], calm.y_end[[U_B, W_B]], atol=1e-12)
    np.testing.assert_allclose(windy.y_end[X_E] - calm.y_end[X_E], wind.x_m_s * 6.0, atol=1e-9)
    np.testing.assert_allclose(windy.y_end[H_E] - calm.y_end[H_E], wind.h_m_s * 6.0, atol=1e-9)


def test_mode_switch_conserves_the_inertial_velocity(seed_params, rng):
    y = np.stack([rng.uniform(5, 40, 20), rng.uniform(-5, 5, 20), rng.uniform(0, 100, 20), rng.uniform(0, 100, 20)])
    p_from, p_to = rng.uniform(-0.4, 0.4, 20), rng.uniform(-0.4, 0.4, 20)
    z = reproject(y, p_from, p_to)
    v_from = ground_velocity(y, mode_constants(seed_params, "glide", p_from))
    v_to = ground_velocity(z, mode_constants(seed_params, "glide", p_to))
    np.testing.assert_allclose(v_from, v_to, atol=1e-12)
    np.testing.assert_array_equal(z[[X_E, H_E]], y[[X_E, H_E]])


def test_initial_state_is_horizontal_at_the_given_airspeed(seed_params):
    pitch = np.array([-0.3, 0.0, 0.35])
    y = initial_state(1.0, 2.0, 11.0, pitch)
    vx, vh = ground_velocity(y, mode_constants(seed_params, "glide", pitch))
    np.testing.assert_allclose(vx, 11.0)
    np.testing.assert_allclose(vh, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.arctan2(y[W_B], y[U_B]), pitch)  # alpha starts equal to the pitch


@pytest.mark.parametrize("integ", INTEGRATORS, ids=lambda i: i.name)
def test_events_stop_runs(seed_params, integ):
    # a slow nose-high glide stalls; a stop line is reached exactly on the line
    c = mode_constants(seed_params, "glide", np.array([0.3, -0.1]))
    y0 = initial_state(0.0, 100.0, 12.0, np.array([0.3, -0.1]))
    sol = integ.solve(y0, c, 60.0, x_stop=np.array([np.inf, 80.0]))
    assert sol.status[0] == RunStatus.STALLED
    assert np.arctan2(sol.y_end[W_B, 0], sol.y_end[U_B, 0]) == pytest.approx(seed_params.limits.stall_alpha_rad, abs=1e-6)
    assert sol.status[1] == RunStatus.REACHED_X
    assert sol.y_end[X_E, 1] == pytest.approx(80.0, abs=1e-9)


def test_reverse_flight_stops_a_run():
    # heavy drag stops u_b within ~0.2 s while weak induced drag leaves w_b negative (alpha < 0, far
    # from stall): the run must stop on reverse flight, not on stall
    aero = AeroCoefficients(Cd1=10.0, Cd2=0.0, CL1=0.0, CL2=0.0, CdL=0.01)
    params = Params(glide=aero)
    c = mode_constants(params, "glide", np.array([0.5]))
    y0 = np.array([[2.0], [-5.0], [0.0], [100.0]])
    for integ in INTEGRATORS:
        sol = integ.solve(y0, c, 30.0)
        assert sol.status[0] == RunStatus.REVERSED
        assert sol.y_end[U_B, 0] == pytest.approx(0.0, abs=1e-7)
        assert sol.y_end[W_B, 0] < 0
