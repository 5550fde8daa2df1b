"""The compiled steady-state scan against the numpy one, and both against the balance they solve."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from model.flight import steady, steady_kernels
from model.flight.dynamics import ModeConstants, jacobian_uw, mode_constants
from model.flight.presets import get_preset


def _compiled(c: ModeConstants, n_scan: int = 801):
    col = lambda x: np.ascontiguousarray(x, dtype=float)  # noqa: E731
    return steady_kernels.steady_roots(col(c.ax0), col(c.az0), col(c.kd1), col(c.kd2), col(c.kl1), col(c.kl2), col(c.kdl),
                                       col(c.stall_alpha), n_scan)


def _sorted(roots):
    ci, a = roots[0], roots[1]
    order = np.lexsort((a, ci))
    return tuple(x[order] for x in roots)


def _sets():
    """Both presets, and variants of them with every coefficient of both sets and the stall angle moved."""
    rng = np.random.default_rng(12)
    for name in ("calibrated", "seed-2018"):
        base = get_preset(name)
        yield base
        for _ in range(6):
            def moved(aero):
                return dataclasses.replace(aero, **{k: getattr(aero, k) * (1 + 0.4 * rng.standard_normal())
                                                    for k in ("Cd1", "Cd2", "CL1", "CL2", "CdL")})
            p = dataclasses.replace(base, glide=moved(base.glide), climb=moved(base.climb))
            yield dataclasses.replace(p, limits=dataclasses.replace(p.limits, stall_alpha_rad=float(rng.uniform(0.1, 1.3))))


@pytest.mark.parametrize("mode", ["glide", "climb"])
def test_compiled_scan_finds_the_numpy_scans_equilibria(mode):
    pp, tt = np.meshgrid(np.linspace(-1.4, 1.4, 57), np.linspace(0.0, 1.0, 5), indexing="ij")
    n_roots = 0
    for params in _sets():
        c = mode_constants(params, mode, pp.ravel(), tt.ravel())
        for n_scan in (801, 97):
            ci0, a0, u0, w0, s0 = _sorted(steady._all_roots_numpy(c, n_scan))
            ci1, a1, u1, w1, s1 = _compiled(c, n_scan)
            np.testing.assert_array_equal(ci1, ci0)  # the same roots of the same candidates, in order
            np.testing.assert_array_equal(s1, s0)
            np.testing.assert_allclose(a1, a0, rtol=0, atol=1e-12)
            # near D(alpha) = 0 the speeds run away (u^2 ~ 1/D), so compare them relative to themselves
            np.testing.assert_allclose(u1, u0, rtol=1e-8)
            np.testing.assert_allclose(w1, w0, rtol=1e-8, atol=1e-9)
            n_roots += ci0.size
    assert n_roots > 1000  # the comparison saw plenty of equilibria


def test_compiled_roots_are_steady_and_their_stability_is_the_jacobians():
    params = get_preset("calibrated")
    pp, tt = np.meshgrid(np.linspace(-0.6, 0.6, 31), np.linspace(0.0, 1.0, 6), indexing="ij")
    c = mode_constants(params, "climb", pp.ravel(), tt.ravel())
    ci, a, u, w, stable = _compiled(c)
    assert ci.size >= pp.size / 2
    sub = c.take(ci)
    # du_b/dt and dw_b/dt of eqs 3.3-3.4 vanish at every equilibrium, relative to the terms that balance
    du = sub.ax0 - (sub.kd1 + sub.kd2 * a) * u * u
    dw = sub.az0 - (sub.kl1 + sub.kl2 * a) * u * u - sub.kdl * w * np.abs(w)
    np.testing.assert_allclose(du, 0.0, atol=1e-9 * np.max(np.abs(sub.ax0)))
    np.testing.assert_allclose(dw, 0.0, atol=1e-9 * np.max(np.abs(sub.az0)))
    np.testing.assert_allclose(np.arctan2(w, u), a, atol=1e-12)
    j_uu, j_uw, j_wu, j_ww = jacobian_uw(np.stack([u, w, 0 * u, 0 * u]), sub)
    np.testing.assert_array_equal(stable, (j_uu + j_ww < 0) & (j_uu * j_ww - j_uw * j_wu > 0))


def test_a_stall_angle_below_the_scan_or_nan_has_no_equilibrium():
    params = get_preset("calibrated")
    c = mode_constants(params, "glide", np.array([0.0, 0.0, 0.0]))
    c = dataclasses.replace(c, stall_alpha=np.array([-2.0, np.nan, params.limits.stall_alpha_rad]))
    ci, *_ = _compiled(c)
    assert set(ci.tolist()) == {2}
    assert set(steady._all_roots_numpy(c, 801)[0].tolist()) == {2}
