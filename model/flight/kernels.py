"""Compiled inner loops of the fast integrator (numba, ``nogil`` so threads can run them side by side).

One adaptive Rosenbrock 4(3) integration per run, all runs of a batch in one call. The method is
Shampine's (ACM TOMS 8, 1982; the coefficient set of Numerical Recipes' ``stiff``), gamma = 1/2, on
the body velocities (u_b, w_b) with the analytic 2x2 Jacobian; positions are the exact integral of
eq 3.6 over the step's cubic Hermite velocity interpolant, fourth order like the step. Events
(u_b through 0, alpha through the stall angle, x_e through a stop line) are detected at step ends
and located on the Hermite interpolant by the Illinois method.

Why compiled: each run needs only ~40 stiff steps, so a numpy version that advances all runs in
lock step is dominated by per-step interpreter overhead (measured: 45 ms for the 357 climbs of the
default grid against 4 ms here).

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
def _f(u, w, ax0, az0, kd1, kd2, kl1, kl2, kdl):
    a = math.atan2(w, u)
    u2 = u * u
    return ax0 - (kd1 + kd2 * a) * u2, az0 - (kl1 + kl2 * a) * u2 - kdl * w * abs(w), a


@njit(cache=True, nogil=True, inline="always")
def _herm(y0, f0, y1, f1, h, s):
    s2 = s * s
    s3 = s2 * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * f0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * f1


@njit(cache=True, nogil=True, inline="always")
def _record(rec_t, rec_y, rec_f, i, k, t, u, w, x, hh, fu, fw, fx, fh):
    rec_t[i, k] = t
    rec_y[i, k, 0] = u
    rec_y[i, k, 1] = w
    rec_y[i, k, 2] = x
    rec_y[i, k, 3] = hh
    rec_f[i, k, 0] = fu
    rec_f[i, k, 1] = fw
    rec_f[i, k, 2] = fx
    rec_f[i, k, 3] = fh


@njit(cache=True, nogil=True)
def _event_at(k, s, u0, w0, x0, fu0, fw0, fx0, u1, w1, x1, fu1, fw1, fx1, h, stall, xs):
    u = _herm(u0, fu0, u1, fu1, h, s)
    if k == 0:
        return -u
    w = _herm(w0, fw0, w1, fw1, h, s)
    if k == 1:
        return math.atan2(w, u) - stall
    return _herm(x0, fx0, x1, fx1, h, s) - xs


@njit(cache=True, nogil=True)
def solve_runs(C, Y0, t_max, x_stop, rtol, atol, h0, max_steps, cap, rec_t, rec_y, rec_f, rec_n,
               out_status, out_t, out_y, out_steps, out_vmax):
    """Integrate every column of ``Y0`` (4, N); results go into the ``out_*`` and ``rec_*`` arrays.

    ``out_vmax`` receives the highest airspeed at the step ends (start and stop included).

    With ``cap > 0`` every accepted step end (t, state, derivative) of run i is recorded in
    ``rec_t[i, :rec_n[i]]``, ``rec_y[i, :, ...]``, ``rec_f[i, :, ...]``; a run that would need more
    than ``cap`` records stops with status OVERFLOW (the caller repeats it with more room).
    """
    n = Y0.shape[1]
    for i in range(n):
        sp = C[1, i]
        cp = C[2, i]
        ax0 = C[3, i]
        az0 = C[4, i]
        kd1 = C[5, i]
        kd2 = C[6, i]
        kl1 = C[7, i]
        kl2 = C[8, i]
        kdl = C[9, i]
        wx = C[10, i]
        wh = C[11, i]
        stall = C[12, i]
        xs = x_stop[i]
        tm = t_max[i]
        u = Y0[0, i]
        w = Y0[1, i]
        x = Y0[2, i]
        hh = Y0[3, i]
        fu, fw, a = _f(u, w, ax0, az0, kd1, kd2, kl1, kl2, kdl)
        t = 0.0
        steps = 0
        status = TIME_LIMIT
        nrec = 0
        vmax = math.hypot(u, w)
        if cap > 0:
            _record(rec_t, rec_y, rec_f, i, 0, 0.0, u, w, x, hh, fu, fw, cp * u + sp * w + wx, sp * u - cp * w + wh)
            nrec = 1
        # runs starting on or past an event boundary stop at once
        if u <= 0.0:
            status = REVERSED
            tm = 0.0
        elif a >= stall:
            status = STALLED
            tm = 0.0
        elif x >= xs:
            status = REACHED_X
            tm = 0.0
        h = min(h0, tm) if tm > 0 else 0.0
        while t < tm:
            if h > tm - t:
                h = tm - t
            # Rosenbrock 4(3) step of (u, w)
            v2 = u * u + w * w
            if v2 < 1e-300:
                v2 = 1e-300
            cd2 = kd2 * u * u / v2
            cl2 = kl2 * u * u / v2
            juu = cd2 * w - 2.0 * u * (kd1 + kd2 * a)
            juw = -cd2 * u
            jwu = cl2 * w - 2.0 * u * (kl1 + kl2 * a)
            jww = -cl2 * u - 2.0 * kdl * abs(w)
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
            f2u, f2w, _ = _f(u + _A21 * g1u, w + _A21 * g1w, ax0, az0, kd1, kd2, kl1, kl2, kdl)
            r2u = f2u + _C21 / h * g1u
            r2w = f2w + _C21 / h * g1w
            g2u = m11 * r2u + m12 * r2w
            g2w = m21 * r2u + m22 * r2w
            f3u, f3w, _ = _f(u + _A31 * g1u + _A32 * g2u, w + _A31 * g1w + _A32 * g2w, ax0, az0, kd1, kd2, kl1, kl2, kdl)
            r3u = f3u + (_C31 * g1u + _C32 * g2u) / h
            r3w = f3w + (_C31 * g1w + _C32 * g2w) / h
            g3u = m11 * r3u + m12 * r3w
            g3w = m21 * r3u + m22 * r3w
            r4u = f3u + (_C41 * g1u + _C42 * g2u + _C43 * g3u) / h
            r4w = f3w + (_C41 * g1w + _C42 * g2w + _C43 * g3w) / h
            g4u = m11 * r4u + m12 * r4w
            g4w = m21 * r4u + m22 * r4w
            u1 = u + _B1 * g1u + _B2 * g2u + _B3 * g3u + _B4 * g4u
            w1 = w + _B1 * g1w + _B2 * g2w + _B3 * g3w + _B4 * g4w
            eu = _E1 * g1u + _E2 * g2u + _E4 * g4u
            ew = _E1 * g1w + _E2 * g2w + _E4 * g4w
            su = atol + rtol * max(abs(u), abs(u1))
            sw = atol + rtol * max(abs(w), abs(w1))
            err = math.sqrt(0.5 * ((eu / su) ** 2 + (ew / sw) ** 2))
            if not (err <= 1.0):  # rejected (or not finite)
                if err != err or math.isinf(err):
                    h *= 0.25
                else:
                    h *= min(0.9, max(0.1, 0.9 * err ** (-1.0 / 3.0)))
                if h < 1e-12:
                    status = FAILED
                    break
                continue
            fu1, fw1, a1 = _f(u1, w1, ax0, az0, kd1, kd2, kl1, kl2, kdl)
            # positions: exact integral of the Hermite velocity interpolant over the step
            iu = 0.5 * h * (u + u1) + h * h / 12.0 * (fu - fu1)
            iw = 0.5 * h * (w + w1) + h * h / 12.0 * (fw - fw1)
            x1 = x + cp * iu + sp * iw + wx * h
            h1 = hh + sp * iu - cp * iw + wh * h
            fx0 = cp * u + sp * w + wx
            fx1 = cp * u1 + sp * w1 + wx
            hit = u1 <= 0.0 or a1 >= stall or x1 >= xs
            if hit:
                # earliest event inside the step, by Illinois on the interpolant
                best_s = 2.0
                best_k = -1
                for k in range(3):
                    e0 = _event_at(k, 0.0, u, w, x, fu, fw, fx0, u1, w1, x1, fu1, fw1, fx1, h, stall, xs)
                    e1 = _event_at(k, 1.0, u, w, x, fu, fw, fx0, u1, w1, x1, fu1, fw1, fx1, h, stall, xs)
                    if not (e0 < 0.0 and e1 >= 0.0):
                        continue
                    lo, hi, glo, ghi = 0.0, 1.0, e0, e1
                    side = 0
                    for _ in range(100):
                        s = hi - ghi * (hi - lo) / (ghi - glo)
                        if not (s > lo and s < hi):
                            s = 0.5 * (lo + hi)
                        gs = _event_at(k, s, u, w, x, fu, fw, fx0, u1, w1, x1, fu1, fw1, fx1, h, stall, xs)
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
                    if hi < best_s:
                        best_s = hi
                        best_k = k
                s = best_s
                ue = _herm(u, fu, u1, fu1, h, s)
                we = _herm(w, fw, w1, fw1, h, s)
                xe = _herm(x, fx0, x1, fx1, h, s)
                he = _herm(hh, sp * u - cp * w + wh, h1, sp * u1 - cp * w1 + wh, h, s)
                if best_k == 2:
                    xe = xs  # exactly on the stop line
                u, w, x, hh = ue, we, xe, he
                vmax = max(vmax, math.hypot(u, w))
                fu, fw, a = _f(u, w, ax0, az0, kd1, kd2, kl1, kl2, kdl)
                t = t + s * h
                status = (REVERSED, STALLED, REACHED_X)[best_k]
                steps += 1
                if cap > 0:
                    if nrec >= cap:
                        status = OVERFLOW
                        break
                    _record(rec_t, rec_y, rec_f, i, nrec, t, u, w, x, hh, fu, fw, cp * u + sp * w + wx, sp * u - cp * w + wh)
                    nrec += 1
                break
            u, w, x, hh, fu, fw, a = u1, w1, x1, h1, fu1, fw1, a1
            vmax = max(vmax, math.hypot(u, w))
            t += h
            steps += 1
            if cap > 0:
                if nrec >= cap:
                    status = OVERFLOW
                    break
                _record(rec_t, rec_y, rec_f, i, nrec, t, u, w, x, hh, fu, fw, fx1, sp * u - cp * w + wh)
                nrec += 1
            if steps >= max_steps:
                status = FAILED
                break
            h *= min(5.0, max(0.2, 0.9 * err ** -0.25)) if err > 0 else 5.0
        out_status[i] = status
        out_t[i] = t
        out_y[0, i] = u
        out_y[1, i] = w
        out_y[2, i] = x
        out_y[3, i] = hh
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
