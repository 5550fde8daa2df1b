"""Compiled inner loops of the fast integrator (numba, ``nogil`` so threads can run them side by side).

One adaptive Rosenbrock 4(3) integration per run, all runs of a batch in one call. The method is
Shampine's (ACM TOMS 8, 1982; the coefficient set of Numerical Recipes' ``stiff``), gamma = 1/2, on
the body velocities (u_b, w_b) with the analytic 2x2 Jacobian; positions are the exact integral of
eq 3.6 over the step's cubic Hermite velocity interpolant, fourth order like the step. Events
(u_b through 0, alpha through the stall angle, x_e through a stop line) are detected at step ends
and located on the Hermite interpolant by the Illinois method.

Why compiled: each run needs only ~40 stiff steps, so a numpy version that advances all runs in
lock step is dominated by per-step interpreter overhead (about 10x slower for the 357 climbs of the
default grid; ``benchmarks/bench_planner.py`` measures it).

Layout: :func:`solve_runs` loops over the runs, :func:`_solve_run` is one run's step loop, and the
helpers above it are one concept each (a run's constants, the right-hand side, one Rosenbrock step,
its error norm, step-size control, positions over a step, event location, recording). The helpers
called on every step are ``inline="always"`` (inlined by numba before LLVM sees them): left to
LLVM, the Rosenbrock step stays a call and the climbs run about 1 % slower. Event location runs
once per run and stays a plain call, as does ``_solve_run``; neither shows in the timings.

Constant rows of ``C`` (shape (13, N)) follow :class:`model.flight.dynamics.ModeConstants`: pitch, sin, cos,
ax0, az0, kd1, kd2, kl1, kl2, kdl, wind_x, wind_h, stall.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# status codes, as model.flight.integrate.RunStatus
TIME_LIMIT, REACHED_X, REVERSED, STALLED, FAILED, OVERFLOW = 0, 1, 2, 3, 4, 5

_G = 0.5
_A21 = 2.0
_A31, _A32 = 48.0 / 25.0, 6.0 / 25.0
_C21 = -8.0
_C31, _C32 = 372.0 / 25.0, 12.0 / 5.0
_C41, _C42, _C43 = -112.0 / 125.0, -54.0 / 125.0, -2.0 / 5.0
_B1, _B2, _B3, _B4 = 19.0 / 9.0, 0.5, 25.0 / 108.0, 125.0 / 108.0
_E1, _E2, _E4 = 17.0 / 54.0, 7.0 / 36.0, 125.0 / 108.0


@njit(cache=True, nogil=True, inline="always")
def _run_constants(C, i):
    """Run ``i``'s constants from ``C`` (13, N), grouped as the helpers below take them.

    Returns ``aero`` = (ax0, az0, kd1, kd2, kl1, kl2, kdl), the constants of the (u_b, w_b)
    equations; ``kin`` = (sin, cos of pitch, wind_x, wind_h), those of eq 3.6; and the stall
    angle of attack [rad].
    """
    aero = (C[3, i], C[4, i], C[5, i], C[6, i], C[7, i], C[8, i], C[9, i])
    kin = (C[1, i], C[2, i], C[10, i], C[11, i])
    return aero, kin, C[12, i]


@njit(cache=True, nogil=True, inline="always")
def _f(u, w, aero):
    """Body accelerations (du_b/dt, dw_b/dt) [m/s^2] and the angle of attack [rad]."""
    ax0, az0, kd1, kd2, kl1, kl2, kdl = aero
    a = math.atan2(w, u)
    u2 = u * u
    return ax0 - (kd1 + kd2 * a) * u2, az0 - (kl1 + kl2 * a) * u2 - kdl * w * abs(w), a


@njit(cache=True, nogil=True, inline="always")
def _state_rates(u, w, fu, fw, kin):
    """Derivative of the state (u_b, w_b, x_e, h_e) as a 4-tuple, given its body accelerations (fu, fw).

    The position rates are the ground velocity of eq 3.6 plus the wind [m/s].
    """
    sp, cp, wx, wh = kin
    return fu, fw, cp * u + sp * w + wx, sp * u - cp * w + wh


@njit(cache=True, nogil=True, inline="always")
def _jacobian(u, w, a, aero):
    """The 2x2 Jacobian d(du_b, dw_b)/d(u_b, w_b) at angle of attack ``a``, as :func:`jacobian_uw`."""
    _, _, kd1, kd2, kl1, kl2, kdl = aero
    v2 = u * u + w * w
    if v2 < 1e-300:
        v2 = 1e-300  # d(alpha)/d(u, w) is singular at zero airspeed; keep it finite
    cd2 = kd2 * u * u / v2
    cl2 = kl2 * u * u / v2
    juu = cd2 * w - 2.0 * u * (kd1 + kd2 * a)
    juw = -cd2 * u
    jwu = cl2 * w - 2.0 * u * (kl1 + kl2 * a)
    jww = -cl2 * u - 2.0 * kdl * abs(w)
    return juu, juw, jwu, jww


@njit(cache=True, nogil=True, inline="always")
def _rosenbrock_step(u, w, fu, fw, a, h, aero):
    """One Rosenbrock 4(3) step of (u_b, w_b) over ``h`` [s] from a state with derivative (fu, fw).

    Returns the fourth-order end state (u1, w1) [m/s] and the embedded error estimate (eu, ew) [m/s].
    """
    juu, juw, jwu, jww = _jacobian(u, w, a, aero)
    # every stage solves with the same matrix I/(gamma h) - J: invert the 2x2 once
    inv = 1.0 / (_G * h)
    aa = inv - juu
    dd = inv - jww
    det = aa * dd - juw * jwu
    m11 = dd / det
    m12 = juw / det
    m21 = jwu / det
    m22 = aa / det
    g1u = m11 * fu + m12 * fw
    g1w = m21 * fu + m22 * fw
    f2u, f2w, _ = _f(u + _A21 * g1u, w + _A21 * g1w, aero)
    r2u = f2u + _C21 / h * g1u
    r2w = f2w + _C21 / h * g1w
    g2u = m11 * r2u + m12 * r2w
    g2w = m21 * r2u + m22 * r2w
    f3u, f3w, _ = _f(u + _A31 * g1u + _A32 * g2u, w + _A31 * g1w + _A32 * g2w, aero)
    r3u = f3u + (_C31 * g1u + _C32 * g2u) / h
    r3w = f3w + (_C31 * g1w + _C32 * g2w) / h
    g3u = m11 * r3u + m12 * r3w
    g3w = m21 * r3u + m22 * r3w
    # the fourth stage evaluates f where the third did (a4j = a3j in this set), so it reuses f3
    r4u = f3u + (_C41 * g1u + _C42 * g2u + _C43 * g3u) / h
    r4w = f3w + (_C41 * g1w + _C42 * g2w + _C43 * g3w) / h
    g4u = m11 * r4u + m12 * r4w
    g4w = m21 * r4u + m22 * r4w
    u1 = u + _B1 * g1u + _B2 * g2u + _B3 * g3u + _B4 * g4u
    w1 = w + _B1 * g1w + _B2 * g2w + _B3 * g3w + _B4 * g4w
    eu = _E1 * g1u + _E2 * g2u + _E4 * g4u
    ew = _E1 * g1w + _E2 * g2w + _E4 * g4w
    return u1, w1, eu, ew


@njit(cache=True, nogil=True, inline="always")
def _error_norm(u, w, u1, w1, eu, ew, rtol, atol):
    """RMS of the error estimate scaled by ``atol + rtol * |state|``; the step is accepted at <= 1."""
    su = atol + rtol * max(abs(u), abs(u1))
    sw = atol + rtol * max(abs(w), abs(w1))
    return math.sqrt(0.5 * ((eu / su) ** 2 + (ew / sw) ** 2))


@njit(cache=True, nogil=True, inline="always")
def _step_after_rejection(h, err):
    """The retry step [s] after a step of ``h`` with scaled error ``err`` > 1 or not finite."""
    if err != err or math.isinf(err):
        return h * 0.25
    return h * min(0.9, max(0.1, 0.9 * err ** (-1.0 / 3.0)))


@njit(cache=True, nogil=True, inline="always")
def _step_after_acceptance(h, err):
    """The next step [s] after an accepted step of ``h`` with scaled error ``err`` <= 1."""
    return h * (min(5.0, max(0.2, 0.9 * err ** -0.25)) if err > 0 else 5.0)


@njit(cache=True, nogil=True, inline="always")
def _positions_after(u, w, fu, fw, u1, w1, fu1, fw1, x, alt, h, kin):
    """Ground position x_e [m] and altitude h_e [m] after a step of ``h`` [s] from (x, alt).

    The exact integral of eq 3.6 over the step's cubic Hermite velocity interpolant, so the
    positions are fourth order like the velocities.
    """
    sp, cp, wx, wh = kin
    iu = 0.5 * h * (u + u1) + h * h / 12.0 * (fu - fu1)
    iw = 0.5 * h * (w + w1) + h * h / 12.0 * (fw - fw1)
    return x + cp * iu + sp * iw + wx * h, alt + sp * iu - cp * iw + wh * h


@njit(cache=True, nogil=True, inline="always")
def _herm(y0, f0, y1, f1, h, s):
    """Cubic Hermite between value ``y0``, slope ``f0`` at s = 0 and ``y1``, ``f1`` at s = 1 of a step of ``h``."""
    s2 = s * s
    s3 = s2 * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * f0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * f1


@njit(cache=True, nogil=True, inline="always")
def _state_at(s, y0, f0, y1, f1, h):
    """State (u_b, w_b, x_e, h_e) at the fraction ``s`` of a step of ``h`` [s] on its Hermite interpolant.

    ``y0, f0, y1, f1`` are the states and derivatives at the step's ends, each a 4-tuple.
    """
    return (_herm(y0[0], f0[0], y1[0], f1[0], h, s), _herm(y0[1], f0[1], y1[1], f1[1], h, s),
            _herm(y0[2], f0[2], y1[2], f1[2], h, s), _herm(y0[3], f0[3], y1[3], f1[3], h, s))


@njit(cache=True, nogil=True)
def _event_at(k, s, y0, f0, y1, f1, h, stall, xs):
    """Event function ``k`` (0: -u_b, 1: alpha - stall, 2: x_e - x_stop) at the fraction ``s`` of the step."""
    u = _herm(y0[0], f0[0], y1[0], f1[0], h, s)
    if k == 0:
        return -u
    w = _herm(y0[1], f0[1], y1[1], f1[1], h, s)
    if k == 1:
        return math.atan2(w, u) - stall
    return _herm(y0[2], f0[2], y1[2], f1[2], h, s) - xs


@njit(cache=True, nogil=True)
def _crossing(k, e0, e1, y0, f0, y1, f1, h, stall, xs):
    """Where event ``k`` crosses zero from below in the step, given its values ``e0 < 0 <= e1`` at the ends.

    Illinois (regula falsi that halves the retained end's value when the same end stays twice),
    with bisection as a fallback; returns the upper end of the final bracket, on or just past the
    event, so the run stops at the event and not short of it.
    """
    lo, hi, glo, ghi = 0.0, 1.0, e0, e1
    side = 0
    for _ in range(100):
        s = hi - ghi * (hi - lo) / (ghi - glo)
        if not (s > lo and s < hi):
            s = 0.5 * (lo + hi)
        gs = _event_at(k, s, y0, f0, y1, f1, h, stall, xs)
        if gs < 0.0:
            lo, glo = s, gs
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi, ghi = s, gs
            if side == 1:
                glo *= 0.5
            side = 1
        if hi - lo < 1e-13 or abs(gs) < 1e-14:
            break
    return hi


@njit(cache=True, nogil=True)
def _first_event(y0, f0, y1, f1, h, stall, xs):
    """The earliest event inside a step: its fraction ``s`` of the step and its index ``k`` (-1: none)."""
    best_s = 2.0
    best_k = -1
    for k in range(3):
        e0 = _event_at(k, 0.0, y0, f0, y1, f1, h, stall, xs)
        e1 = _event_at(k, 1.0, y0, f0, y1, f1, h, stall, xs)
        if not (e0 < 0.0 and e1 >= 0.0):
            continue
        s = _crossing(k, e0, e1, y0, f0, y1, f1, h, stall, xs)
        if s < best_s:
            best_s = s
            best_k = k
    return best_s, best_k


@njit(cache=True, nogil=True, inline="always")
def _record(rec_t, rec_y, rec_f, i, k, t, y, f):
    """Store record ``k`` of run ``i``: time ``t`` [s], state ``y`` and derivative ``f`` (4-tuples)."""
    rec_t[i, k] = t
    rec_y[i, k, 0] = y[0]
    rec_y[i, k, 1] = y[1]
    rec_y[i, k, 2] = y[2]
    rec_y[i, k, 3] = y[3]
    rec_f[i, k, 0] = f[0]
    rec_f[i, k, 1] = f[1]
    rec_f[i, k, 2] = f[2]
    rec_f[i, k, 3] = f[3]


@njit(cache=True, nogil=True)
def _solve_run(C, Y0, i, t_max, x_stop, rtol, atol, h0, max_steps, cap, rec_t, rec_y, rec_f):
    """Integrate run ``i`` (column ``i`` of ``C`` and ``Y0``) to its first event or to ``t_max`` [s].

    Returns (status, t_end [s], end state as a 4-tuple, accepted steps, highest airspeed at the
    step ends [m/s], records written).
    """
    aero, kin, stall = _run_constants(C, i)
    u, w, x, alt = Y0[0, i], Y0[1, i], Y0[2, i], Y0[3, i]
    fu, fw, a = _f(u, w, aero)
    t = 0.0
    steps = 0
    status = TIME_LIMIT
    nrec = 0
    vmax = math.hypot(u, w)
    if cap > 0:
        _record(rec_t, rec_y, rec_f, i, 0, 0.0, (u, w, x, alt), _state_rates(u, w, fu, fw, kin))
        nrec = 1
    # runs starting on or past an event boundary stop at once
    if u <= 0.0:
        status = REVERSED
        t_max = 0.0
    elif a >= stall:
        status = STALLED
        t_max = 0.0
    elif x >= x_stop:
        status = REACHED_X
        t_max = 0.0
    h = min(h0, t_max) if t_max > 0 else 0.0
    while t < t_max:
        if h > t_max - t:
            h = t_max - t
        u1, w1, eu, ew = _rosenbrock_step(u, w, fu, fw, a, h, aero)
        err = _error_norm(u, w, u1, w1, eu, ew, rtol, atol)
        if not (err <= 1.0):  # rejected (or not finite)
            h = _step_after_rejection(h, err)
            if h < 1e-12:
                status = FAILED
                break
            continue
        fu1, fw1, a1 = _f(u1, w1, aero)
        x1, alt1 = _positions_after(u, w, fu, fw, u1, w1, fu1, fw1, x, alt, h, kin)
        dt = h
        event = -1
        if u1 <= 0.0 or a1 >= stall or x1 >= x_stop:
            # stop at the earliest event inside the step, on the step's interpolant
            y0, f0 = (u, w, x, alt), _state_rates(u, w, fu, fw, kin)
            y1, f1 = (u1, w1, x1, alt1), _state_rates(u1, w1, fu1, fw1, kin)
            s, event = _first_event(y0, f0, y1, f1, h, stall, x_stop)
            u1, w1, x1, alt1 = _state_at(s, y0, f0, y1, f1, h)
            if event == 2:
                x1 = x_stop  # exactly on the stop line
            fu1, fw1, a1 = _f(u1, w1, aero)
            dt = s * h
        u, w, x, alt, fu, fw, a = u1, w1, x1, alt1, fu1, fw1, a1
        vmax = max(vmax, math.hypot(u, w))
        t += dt
        steps += 1
        if cap > 0:
            if nrec >= cap:
                status = OVERFLOW
                break
            _record(rec_t, rec_y, rec_f, i, nrec, t, (u, w, x, alt), _state_rates(u, w, fu, fw, kin))
            nrec += 1
        if event >= 0:
            status = (REVERSED, STALLED, REACHED_X)[event]
            break
        if steps >= max_steps:
            status = FAILED
            break
        h = _step_after_acceptance(h, err)
    return status, t, (u, w, x, alt), steps, vmax, nrec


@njit(cache=True, nogil=True)
def solve_runs(C, Y0, t_max, x_stop, rtol, atol, h0, max_steps, cap, rec_t, rec_y, rec_f, rec_n,
               out_status, out_t, out_y, out_steps, out_vmax):
    """Integrate every column of ``Y0`` (4, N); results go into the ``out_*`` and ``rec_*`` arrays.

    ``out_vmax`` receives the highest airspeed at the step ends (start and stop included).

    With ``cap > 0`` every accepted step end (t, state, derivative) of run i is recorded in
    ``rec_t[i, :rec_n[i]]``, ``rec_y[i, :, ...]``, ``rec_f[i, :, ...]``; a run that would need more
    than ``cap`` records stops with status OVERFLOW (the caller repeats it with more room).
    """
    for i in range(Y0.shape[1]):
        status, t, y, steps, vmax, nrec = _solve_run(C, Y0, i, t_max[i], x_stop[i], rtol, atol, h0, max_steps, cap,
                                                     rec_t, rec_y, rec_f)
        out_status[i] = status
        out_t[i] = t
        out_y[0, i] = y[0]
        out_y[1, i] = y[1]
        out_y[2, i] = y[2]
        out_y[3, i] = y[3]
        out_steps[i] = steps
        out_vmax[i] = vmax
        if cap > 0:
            rec_n[i] = nrec


@njit(cache=True, nogil=True)
def dense_eval(rec_t, rec_y, rec_f, rec_n, runs, t, out):
    """States (4, M) of runs ``runs`` at times ``t`` by cubic Hermite between recorded step ends."""
    for m in range(runs.size):
        i = runs[m]
        n = rec_n[i]
        tq = t[m]
        if n <= 1 or tq <= rec_t[i, 0]:
            for r in range(4):
                out[r, m] = rec_y[i, 0, r]
            continue
        if tq >= rec_t[i, n - 1]:
            for r in range(4):
                out[r, m] = rec_y[i, n - 1, r]
            continue
        lo, hi = 0, n - 1  # binary search: rec_t[i, lo] <= tq < rec_t[i, hi]
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if rec_t[i, mid] <= tq:
                lo = mid
            else:
                hi = mid
        h = rec_t[i, hi] - rec_t[i, lo]
        s = (tq - rec_t[i, lo]) / h if h > 0 else 0.0
        for r in range(4):
            out[r, m] = _herm(rec_y[i, lo, r], rec_f[i, lo, r], rec_y[i, hi, r], rec_f[i, hi, r], h, s)


def warm_up() -> None:
    """Compile (or load from the on-disk cache) the kernels on a tiny problem."""
    C = np.zeros((13, 1))
    C[2, 0] = 1.0
    C[4, 0] = 9.8
    C[9, 0] = 0.1
    C[12, 0] = 0.6
    Y0 = np.array([[10.0], [0.0], [0.0], [0.0]])
    cap = 4
    rec_t = np.zeros((1, cap))
    rec_y = np.zeros((1, cap, 4))
    rec_f = np.zeros((1, cap, 4))
    rec_n = np.zeros(1, dtype=np.int64)
    st = np.zeros(1, dtype=np.int64)
    ot = np.zeros(1)
    oy = np.zeros((4, 1))
    os_ = np.zeros(1, dtype=np.int64)
    vm = np.zeros(1)
    solve_runs(C, Y0, np.array([0.01]), np.array([np.inf]), 1e-4, 1e-4, 1e-2, 10, cap, rec_t, rec_y, rec_f, rec_n, st, ot, oy,
               os_, vm)
    out = np.zeros((4, 1))
    dense_eval(rec_t, rec_y, rec_f, rec_n, np.zeros(1, dtype=np.int64), np.zeros(1), out)
