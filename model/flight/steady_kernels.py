"""Compiled root scan of the steady-flight balance of :mod:`model.flight.steady` (numba, ``nogil``).

One call finds every equilibrium of every candidate: per candidate a scan of the residual over alpha in
(-pi/2, min(1, stall)) brackets the roots, each bracket is bisected, and each root gets its airspeeds
and its stability, the same steps (and the same 60 bisections) as the vectorised numpy version this
replaced, whose ~60 array passes per call made a new coefficient set's steady searches cost more
than the plan's climbs. The scan's nodes are shared by all candidates (a linspace clipped at each
candidate's stall angle), so their tangents are computed once per call.

Why compiled: a coefficient slider re-plans with a new set at every step, and each plan runs the
steepest-climb search (225 candidates in four calls) and the physical checks' scans (186 climb
candidates); compiled they cost a millisecond or two instead of tens.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from model.flight.kernels import _jacobian

#: Bisections per bracket: a scan step of ~3e-3 rad halved 60 times is below the resolution of a double.
BISECTIONS = 60


@njit(cache=True, nogil=True, inline="always")
def _sign(x):
    """np.sign: -1, 0 or 1, NaN for NaN (so a NaN residual brackets nothing)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    if x == 0.0:
        return 0.0
    return math.nan


@njit(cache=True, nogil=True, inline="always")
def _balance(a, ta, aero):
    """Residual of the steady balance at alpha ``a`` (``ta = tan(a)``): ``Cd(a) az0 - D(a) ax0``.

    ``aero`` = (ax0, az0, kd1, kd2, kl1, kl2, kdl), as the integrator's kernels group them.

    The body-x balance times ``g cos(theta)`` minus the body-z balance times the along-body force,
    free of the pole at D = 0 where the climb set's steady speeds run away.
    """
    ax0, az0, kd1, kd2, kl1, kl2, kdl = aero
    return (kd1 + kd2 * a) * az0 - (kl1 + kl2 * a + kdl * ta * abs(ta)) * ax0


@njit(cache=True, nogil=True, inline="always")
def _scan(nodes, tan_nodes, s, aero, j, nb, record, b_ci, b_lo, b_flo, b_hi):
    """Bracket candidate ``j``'s roots over the scan nodes clipped at its stall angle ``s``.

    Counts the brackets onto ``nb`` and returns the new count; with ``record`` also writes each one
    (candidate, low end, its residual, high end) at its index of the ``b_*`` arrays.
    """
    if not nodes[0] < s:
        return nb  # a stall angle below the scan: no interval to scan
    r0 = _balance(nodes[0], tan_nodes[0], aero)
    for k in range(nodes.shape[0] - 1):
        if not nodes[k] < s:
            break
        if nodes[k + 1] < s:
            a1, t1 = nodes[k + 1], tan_nodes[k + 1]
        else:
            a1, t1 = s, math.tan(s)  # the last interval ends at the stall angle
        r1 = _balance(a1, t1, aero)
        if _sign(r0) * _sign(r1) <= 0.0:
            if record:
                b_ci[nb], b_lo[nb], b_flo[nb], b_hi[nb] = j, nodes[k], r0, a1
            nb += 1
        r0 = r1
    return nb


@njit(cache=True, nogil=True)
def steady_roots(ax0, az0, kd1, kd2, kl1, kl2, kdl, stall, n_scan):
    """Every equilibrium of every candidate.

    Parameters
    ----------
    ax0, az0, kd1, kd2, kl1, kl2, kdl, stall : ndarray, shape (N,)
        The candidates' constants, as :class:`model.flight.dynamics.ModeConstants` (stall = its
        ``stall_alpha`` [rad]).
    n_scan : int
        Nodes of the alpha scan over (-pi/2, 1] rad (clipped at each candidate's stall angle).

    Returns
    -------
    ci : ndarray of int64, shape (R,)
        The candidate of each root, in increasing candidate and then alpha.
    alpha, u_b, w_b : ndarray, shape (R,)
        Its angle of attack [rad] and body airspeeds [m/s].
    stable : ndarray of bool, shape (R,)
        Negative trace and positive determinant of its 2x2 Jacobian.

    Only roots with ``D(alpha) > 0`` and ``g cos(theta) > 0`` are equilibria (``u_b^2 = g cos(theta)
    / (k D)``); a root on a scan node is bracketed by both intervals beside it and kept once.
    """
    n = ax0.shape[0]
    nodes = np.linspace(-np.pi / 2 + 1e-3, 1.0, n_scan)
    tan_nodes = np.tan(nodes)
    # two passes of the scan, one to count the brackets and one to fill them: cheaper than growing
    # the arrays inside the loop, which numba compiles into a far slower loop
    nb = 0
    no_ci, no_x = np.empty(0, np.int64), np.empty(0)
    for j in range(n):
        nb = _scan(nodes, tan_nodes, stall[j], (ax0[j], az0[j], kd1[j], kd2[j], kl1[j], kl2[j], kdl[j]), j, nb, False,
                   no_ci, no_x, no_x, no_x)
    b_ci = np.empty(nb, np.int64)
    b_lo = np.empty(nb)
    b_flo = np.empty(nb)
    b_hi = np.empty(nb)
    nb = 0
    for j in range(n):
        nb = _scan(nodes, tan_nodes, stall[j], (ax0[j], az0[j], kd1[j], kd2[j], kl1[j], kl2[j], kdl[j]), j, nb, True,
                   b_ci, b_lo, b_flo, b_hi)
    alpha = np.empty(nb)
    u_b = np.empty(nb)
    w_b = np.empty(nb)
    stable = np.zeros(nb, np.bool_)
    keep = np.zeros(nb, np.bool_)
    for m in range(nb):
        j = b_ci[m]
        c = (ax0[j], az0[j], kd1[j], kd2[j], kl1[j], kl2[j], kdl[j])
        lo, hi, flo = b_lo[m], b_hi[m], b_flo[m]
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            fm = _balance(mid, math.tan(mid), c)
            if _sign(fm) == _sign(flo):
                lo, flo = mid, fm
            else:
                hi = mid
        a = 0.5 * (lo + hi)
        alpha[m] = a
        ta = math.tan(a)
        d = kl1[j] + kl2[j] * a + kdl[j] * ta * abs(ta)
        ok = d > 0.0 and az0[j] > 0.0
        if m > 0 and b_ci[m - 1] == j and abs(a - alpha[m - 1]) < 1e-9:
            ok = False  # the twin of the previous root, from a scan node
        if ok:
            u = math.sqrt(az0[j] / d)
            w = u * ta
            juu, juw, jwu, jww = _jacobian(u, w, math.atan2(w, u), c)
            u_b[m], w_b[m] = u, w
            stable[m] = juu + jww < 0.0 and juu * jww - juw * jwu > 0.0
            keep[m] = True
    idx = np.nonzero(keep)[0]
    return b_ci[idx], alpha[idx], u_b[idx], w_b[idx], stable[idx]
