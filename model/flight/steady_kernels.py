"""Compiled root scan of the steady-flight balance of :mod:`model.flight.steady` (numba, ``nogil``).

One call finds every equilibrium of every candidate: per candidate a scan of the residual over alpha in
(-pi/2, min(1, stall)) brackets the roots, each bracket is refined to its root, and each root gets its
airspeeds and its stability: the same brackets and roots (to ~1e-16 rad) as the vectorised numpy scan
(:func:`model.flight.steady._all_roots_numpy`, which a process uses until it has loaded numba), whose
~60 array passes per call made a new coefficient set's steady searches cost more than the plan's
climbs. The scan's nodes are shared by all candidates (a linspace clipped at each candidate's stall
angle), so their tangents are computed once per call; the residual is grouped so that a node costs two
multiply-adds; each bracket is refined by safeguarded Newton steps (about six residuals) instead of 60
bisections.

Why compiled: a coefficient slider re-plans with a new set at every step, and each plan runs the
steepest-climb search (224 candidates in four calls) and the physical checks' scans of the climb set
(186 candidates); compiled they cost well under a millisecond instead of several.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from model.flight.kernels import _jacobian

#: Most steps of the root refinement per bracket: bisections alone (a scan step of ~3e-3 rad halved 60
#: times) get below the resolution of a double.
MAX_STEPS = 60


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
def _balance(a, tt, lin0, lin1, quad):
    """Residual of the steady balance at alpha ``a`` (``tt = tan(a) |tan(a)|``): ``Cd(a) az0 - D(a) ax0``.

    The body-x balance times ``g cos(theta)`` minus the body-z balance times the along-body force,
    free of the pole at D = 0 where the climb set's steady speeds run away; grouped by powers as
    ``lin0 + lin1 a + quad tt`` (:func:`_coefficients`), two multiply-adds per node of the scan.
    """
    return lin0 + lin1 * a + quad * tt


@njit(cache=True, nogil=True, inline="always")
def _coefficients(ax0, az0, kd1, kd2, kl1, kl2, kdl):
    """``(lin0, lin1, quad)`` of :func:`_balance` from one candidate's constants."""
    return kd1 * az0 - kl1 * ax0, kd2 * az0 - kl2 * ax0, -kdl * ax0


@njit(cache=True, nogil=True, inline="always")
def _refine(lo, hi, flo, lin0, lin1, quad):
    """The root of :func:`_balance` in the bracket [lo, hi] (``flo`` the residual at ``lo``) [rad].

    Newton steps kept inside the bracket (a step that leaves it bisects instead), each shrinking the
    bracket by the residual's sign; it stops once a step is below 1e-15 rad, where Newton's quadratic
    convergence has the root to the last bits. Five or six residuals where plain bisection needs ~55
    (a bracket of the scan's 3e-3 rad halved to a double's resolution), with the same root to ~1e-16
    rad; a root where the residual only touches zero converges linearly, and :data:`MAX_STEPS` bounds it.
    """
    x = 0.5 * (lo + hi)
    for _ in range(MAX_STEPS):
        t = math.tan(x)
        f = _balance(x, t * abs(t), lin0, lin1, quad)
        if f == 0.0:
            return x
        if _sign(f) == _sign(flo):
            lo, flo = x, f
        else:
            hi = x
        df = lin1 + 2.0 * quad * abs(t) * (1.0 + t * t)  # d(tan|tan|)/da = 2 |tan| sec^2
        step = f / df if df != 0.0 else math.nan
        xn = x - step
        if not (lo < xn < hi):  # also for a NaN step
            xn = 0.5 * (lo + hi)
            if xn == lo or xn == hi:
                return xn  # the bracket is down to adjacent doubles
        elif abs(step) <= 1e-15:
            return xn
        x = xn
    return x


@njit(cache=True, nogil=True, inline="always")
def _brackets(nodes, tt_nodes, ax0, az0, kd1, kd2, kl1, kl2, kdl, stall, b_ci, b_lo, b_flo, b_hi):
    """Bracket every candidate's roots over the scan nodes clipped at its stall angle.

    Writes each bracket (candidate, low end, its residual, high end) into the ``b_*`` arrays and returns
    their number, or -1 when they do not fit (the caller retries with larger arrays).
    """
    n_scan = nodes.shape[0]
    cap = b_ci.shape[0]
    r = np.empty(n_scan + 1)
    nb = 0
    for j in range(ax0.shape[0]):
        s = stall[j]
        # nodes below the stall angle (none for a NaN one); the last interval ends at the stall angle itself
        m = np.searchsorted(nodes, s) if s == s else 0
        if m == 0:
            continue  # a stall angle below the scan: no interval to scan
        lin0, lin1, quad = _coefficients(ax0[j], az0[j], kd1[j], kd2[j], kl1[j], kl2[j], kdl[j])
        for k in range(m):  # a loop without branches
            r[k] = _balance(nodes[k], tt_nodes[k], lin0, lin1, quad)
        if m < n_scan:
            ts = math.tan(s)
            r[m] = _balance(s, ts * abs(ts), lin0, lin1, quad)
        n_int = m if m < n_scan else m - 1  # every node below the stall: the scan ends at the last node
        for k in range(n_int):
            r0, r1 = r[k], r[k + 1]
            # np.sign(r0) * np.sign(r1) <= 0 (a zero at either end brackets; NaN brackets nothing), without branches
            if ((r0 <= 0.0) & (r1 >= 0.0)) | ((r0 >= 0.0) & (r1 <= 0.0)):
                if nb == cap:
                    return -1
                b_ci[nb], b_lo[nb], b_flo[nb] = j, nodes[k], r0
                b_hi[nb] = nodes[k + 1] if k + 1 < m else s
                nb += 1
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
    tt_nodes = np.empty(n_scan)
    for k in range(n_scan):
        t = math.tan(nodes[k])
        tt_nodes[k] = t * abs(t)
    # one pass into arrays sized for two brackets a candidate (most have one or two), repeated with
    # larger ones when they do not fit: growing arrays inside the scan compiles into a far slower loop
    cap = 2 * n + 16
    while True:
        b_ci = np.empty(cap, np.int64)
        b_lo = np.empty(cap)
        b_flo = np.empty(cap)
        b_hi = np.empty(cap)
        nb = _brackets(nodes, tt_nodes, ax0, az0, kd1, kd2, kl1, kl2, kdl, stall, b_ci, b_lo, b_flo, b_hi)
        if nb >= 0:
            break
        cap *= 4
    alpha = np.empty(nb)
    u_b = np.empty(nb)
    w_b = np.empty(nb)
    stable = np.zeros(nb, np.bool_)
    keep = np.zeros(nb, np.bool_)
    for m in range(nb):
        j = b_ci[m]
        c = (ax0[j], az0[j], kd1[j], kd2[j], kl1[j], kl2[j], kdl[j])
        lin0, lin1, quad = _coefficients(ax0[j], az0[j], kd1[j], kd2[j], kl1[j], kl2[j], kdl[j])
        a = _refine(b_lo[m], b_hi[m], b_flo[m], lin0, lin1, quad)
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
