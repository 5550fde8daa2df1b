"""ArduPilot's soaring polar from the glide set: a hand calculation, and the agreement with the model."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from model.flight.params import Params, Wind
from model.flight.presets import get_preset
from model.flight.steady import steady_state
from model.planning.soaring import ardupilot_sink_rate_m_s, soaring_polar


def ardupilot_sink(K, CD0, B, v, phi=0.0):
    """As ArduPilot's variometer writes it: CL0 = K / V^2, C1 = CD0 / CL0, C2 = B CL0, cos(phi) ~ 1 - phi^2 / 2."""
    v = max(v, math.sqrt(K / 1.5))
    cl0 = K / (v * v)
    cosphi = 1 - phi * phi / 2
    return v * (CD0 / cl0 + B * cl0 / (cosphi * cosphi))


def hand_polar(p: Params, n=64):
    """K by ArduPilot's definition; CD0, B by least squares over the steady glides, from the equations of motion.

    Steady glide at angle of attack a: du/dt = 0 gives g sin(theta) = -k Cd(a) u^2 and dw/dt = 0 gives
    g cos(theta) = k (CL(a) + CdL tan(a)|tan(a)|) u^2, with w = u tan(a).
    """
    g, af = p.glide, p.airframe
    k = af.rho_kg_m3 * af.area_m2 / (2 * af.mass_kg)
    K = 2 * af.mass_kg * af.g_m_s2 / (af.rho_kg_m3 * af.area_m2)

    def glide(a):
        cd = g.Cd1 + g.Cd2 * a
        lift = g.CL1 + g.CL2 * a + g.CdL * math.tan(a) * abs(math.tan(a))
        theta = math.atan2(-cd, lift)
        u = math.sqrt(af.g_m_s2 * math.cos(theta) / (k * lift))
        v = u / math.cos(a)
        return v, -v * math.sin(theta - a)

    speeds = np.linspace(math.sqrt(K / 1.5), p.limits.top_speed_m_s, n)
    sinks = []
    for v in speeds:
        # the fast branch: the airspeed falls from a dive near D = 0+ to the slowest glide near a = 0.3
        a = brentq(lambda a: glide(a)[0] - v, 0.06, 0.3, xtol=1e-14)
        sinks.append(glide(a)[1])
    sinks = np.array(sinks)
    # minimise sum (CD0 x + B y - sink)^2 with x = V^3/K, y = K/V: the 2x2 normal equations
    x, y = speeds**3 / K, K / speeds
    m = np.array([[x @ x, x @ y], [x @ y, y @ y]])
    cd0, b = np.linalg.solve(m, [x @ sinks, y @ sinks])
    return K, cd0, b


@pytest.mark.parametrize("preset", ["seed-2018", "calibrated"])
def test_the_polar_is_the_hand_calculation(preset):
    p = get_preset(preset)
    K, cd0, b = hand_polar(p)
    pol = soaring_polar(p)
    assert K == pytest.approx(2 * 0.73 * 9.80665 / (1.225 * 0.22), rel=1e-12)  # 53.13 m^2/s^2
    assert pol.K == pytest.approx(K, rel=1e-12)
    assert pol.CD0 == pytest.approx(cd0, rel=1e-6) and pol.B == pytest.approx(b, rel=1e-6)


def test_the_polar_scales_as_ardupilot_defines_k():
    p = Params()
    heavy = dataclasses.replace(p, airframe=dataclasses.replace(p.airframe, mass_kg=2 * p.airframe.mass_kg))
    assert soaring_polar(heavy).K == pytest.approx(2 * soaring_polar(p).K)


def test_the_wind_does_not_enter_the_polar():
    a, b = soaring_polar(Params()), soaring_polar(Params(wind=Wind(5.0, 0.5)))
    assert (a.K, a.CD0, a.B) == (b.K, b.CD0, b.B)


def test_the_formula_is_ardupilots():
    for v in (4.0, 8.0, 11.0, 20.0):
        for phi in (0.0, 0.3, 0.6):
            assert ardupilot_sink_rate_m_s(53.1, 0.03, 0.17, v, phi) == pytest.approx(ardupilot_sink(53.1, 0.03, 0.17, v, phi))


def test_ardupilots_sink_rate_agrees_with_the_models_steady_glides_as_reported():
    p = get_preset("seed-2018")
    pol = soaring_polar(p)
    ss = steady_state(p, "glide", np.linspace(-0.3, 0.02, 321))
    lo, hi = pol.speed_range_m_s
    keep = ss.stable & (ss.airspeed_m_s >= lo) & (ss.airspeed_m_s <= hi)
    assert keep.sum() > 100
    diff = np.array([ardupilot_sink(pol.K, pol.CD0, pol.B, v) for v in ss.airspeed_m_s[keep]]) + ss.vh[keep]
    # the reported largest difference holds on another sample of the same steady glides (uniform in pitch)
    assert np.max(np.abs(diff)) <= pol.max_error_m_s * 1.01 + 1e-9
    assert np.max(np.abs(diff)) >= pol.max_error_m_s * 0.9
    # a parabola in ArduPilot's form follows this glide set to about a tenth of a metre per second (RMS),
    # worst at the slow end where the model's sink rate levels off at 1.3 m/s
    assert pol.rms_error_m_s < 0.12 and pol.max_rel_error < 0.3
    assert pol.best_glide_sink_ardupilot_m_s == pytest.approx(pol.best_glide_sink_m_s, rel=0.08)


def test_a_glide_set_without_steady_glides_is_refused():
    p = Params()
    flat = dataclasses.replace(p, glide=dataclasses.replace(p.glide, CL1=-5.0, CL2=0.0, CdL=0.0))
    with pytest.raises(ValueError, match="params.glide"):
        soaring_polar(flat)
