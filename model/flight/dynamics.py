"""The longitudinal rigid-body model of the seed report (eqs 3.3-3.6), vectorised over candidates.

State layout (rows of a ``(4, N)`` array, one column per candidate)::

    u_b  body-x airspeed [m/s]             (forward)
    w_b  body-z airspeed [m/s]             (body z points down)
    x_e  horizontal ground position [m]    (inertial x, forward)
    h_e  altitude [m]                      (h = -Z, inertial Z points down)

Pitch is held by the autopilot within a mode (Q = 0, eq 3.5), so::

    du_b/dt = F*throttle/m - g sin(theta) - k (Cd1 + Cd2 alpha) u_b^2
    dw_b/dt = g cos(theta) - k (CL1 + CL2 alpha) u_b^2 - k CdL w_b |w_b|
    dx_e/dt = cos(theta) u_b + sin(theta) w_b + wind_x
    dh_e/dt = sin(theta) u_b - cos(theta) w_b + wind_h

with ``k = rho A / (2 m)`` and ``alpha = atan2(w_b, u_b)``. The velocities are airspeeds (what the
aerodynamic terms see); a constant wind only adds to the ground velocity, eq 3.6 plus wind.

Events that stop a run: ``u_b`` falls through 0 (the Robird cannot fly backwards), ``alpha`` rises
through the stall angle, and ``x_e`` reaches a stop line.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from model.flight.params import AeroCoefficients, Params

__all__ = [
    "STATE_NAMES",
    "U_B",
    "W_B",
    "X_E",
    "H_E",
    "ModeConstants",
    "mode_constants",
    "rhs",
    "jacobian_uw",
    "angle_of_attack",
    "airspeed",
    "ground_velocity",
    "body_from_air_velocity",
    "initial_state",
    "reproject",
    "EVENT_REVERSED",
    "EVENT_STALLED",
    "EVENT_REACHED_X",
    "event_values",
]

STATE_NAMES = ("u_b", "w_b", "x_e", "h_e")
U_B, W_B, X_E, H_E = range(4)


@dataclass(frozen=True)
class ModeConstants:
    """Per-candidate constants of one flight mode, each an array of shape ``(N,)``.

    Built once per batch by :func:`mode_constants` so the right-hand side is a handful of array
    operations.

    Attributes
    ----------
    pitch_rad : pitch held in this mode [rad]
    sin_p, cos_p : its sine and cosine
    ax0 : thrust minus the along-body gravity component, F*throttle/m - g sin(theta) [m/s^2]
    az0 : body-z gravity component g cos(theta) [m/s^2]
    kd1, kd2 : k*Cd1, k*Cd2 [1/m], [1/(m rad)]
    kl1, kl2 : k*CL1, k*CL2 [1/m], [1/(m rad)]
    kdl : k*CdL [1/m]
    wind_x, wind_h : wind [m/s]
    stall_alpha : stall angle of attack [rad]
    """

    pitch_rad: np.ndarray
    sin_p: np.ndarray
    cos_p: np.ndarray
    ax0: np.ndarray
    az0: np.ndarray
    kd1: np.ndarray
    kd2: np.ndarray
    kl1: np.ndarray
    kl2: np.ndarray
    kdl: np.ndarray
    wind_x: np.ndarray
    wind_h: np.ndarray
    stall_alpha: np.ndarray

    @property
    def size(self) -> int:
        return int(self.pitch_rad.shape[0])

    def take(self, index: np.ndarray) -> "ModeConstants":
        """The constants of the candidates at ``index``."""
        return ModeConstants(*(getattr(self, f.name)[index] for f in fields(self)))

    @staticmethod
    def concat(parts: "list[ModeConstants]") -> "ModeConstants":
        """Candidates of several batches side by side."""
        return ModeConstants(*(np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(ModeConstants)))

    def is_uniform(self) -> bool:
        """True when every candidate shares the same constants (one glide for all)."""
        return all(np.all(getattr(self, f.name) == getattr(self, f.name)[0]) for f in fields(self))


def mode_constants(
    params: Params,
    mode: str,
    pitch_rad: np.ndarray | float,
    throttle: np.ndarray | float = 0.0,
    aero: AeroCoefficients | None = None,
) -> ModeConstants:
    """Constants of ``mode`` ('glide' or 'climb') for candidates with the given pitch and throttle.

    Parameters
    ----------
    params : Params
        Airframe, coefficient sets, wind and limits.
    mode : str
        'glide' (throttle forced to 0) or 'climb'.
    pitch_rad : array_like, shape (N,) or scalar
        Pitch held during the mode [rad].
    throttle : array_like, shape (N,) or scalar
        Throttle in [0, 1] [-]; ignored while gliding.
    aero : AeroCoefficients, optional
        Overrides the coefficient set of ``mode`` (sensitivity studies, fits).
    """
    aero = params.aero(mode) if aero is None else aero
    pitch = np.atleast_1d(np.asarray(pitch_rad, dtype=float))
    thr = np.zeros_like(pitch) if mode == "glide" else np.atleast_1d(np.asarray(throttle, dtype=float))
    pitch, thr = np.broadcast_arrays(pitch, thr)
    pitch = np.array(pitch, dtype=float)
    thr = np.array(thr, dtype=float)
    af = params.airframe
    k = af.k_per_m
    sin_p, cos_p = np.sin(pitch), np.cos(pitch)
    full = np.ones_like(pitch)
    return ModeConstants(
        pitch_rad=pitch,
        sin_p=sin_p,
        cos_p=cos_p,
        ax0=aero.F_N * thr / af.mass_kg - af.g_m_s2 * sin_p,
        az0=af.g_m_s2 * cos_p,
        kd1=k * aero.Cd1 * full,
        kd2=k * aero.Cd2 * full,
        kl1=k * aero.CL1 * full,
        kl2=k * aero.CL2 * full,
        kdl=k * aero.CdL * full,
        wind_x=params.wind.x_m_s * full,
        wind_h=params.wind.h_m_s * full,
        stall_alpha=params.limits.stall_alpha_rad * full,
    )


def angle_of_attack(u_b: np.ndarray, w_b: np.ndarray) -> np.ndarray:
    """alpha = atan2(w_b, u_b) [rad]."""
    return np.arctan2(w_b, u_b)


def airspeed(u_b: np.ndarray, w_b: np.ndarray) -> np.ndarray:
    """|(u_b, w_b)| [m/s]."""
    return np.hypot(u_b, w_b)


def rhs(y: np.ndarray, c: ModeConstants, out: np.ndarray | None = None) -> np.ndarray:
    """Time derivative of the state, eqs 3.3-3.6 with Q = 0.

    Parameters
    ----------
    y : ndarray, shape (4, N)
        State columns ``(u_b, w_b, x_e, h_e)``.
    c : ModeConstants
        Constants of the N candidates.
    out : ndarray, shape (4, N), optional
        Where to write the result.

    Returns
    -------
    ndarray, shape (4, N)
        ``(du_b, dw_b, dx_e, dh_e)`` [m/s^2, m/s^2, m/s, m/s].
    """
    u_b, w_b = y[U_B], y[W_B]
    alpha = np.arctan2(w_b, u_b)
    u2 = u_b * u_b
    if out is None:
        out = np.empty_like(y)
    out[U_B] = c.ax0 - (c.kd1 + c.kd2 * alpha) * u2
    out[W_B] = c.az0 - (c.kl1 + c.kl2 * alpha) * u2 - c.kdl * w_b * np.abs(w_b)
    out[X_E] = c.cos_p * u_b + c.sin_p * w_b + c.wind_x
    out[H_E] = c.sin_p * u_b - c.cos_p * w_b + c.wind_h
    return out


def jacobian_uw(y: np.ndarray, c: ModeConstants) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The 2x2 block d(du_b, dw_b)/d(u_b, w_b) of the Jacobian, each entry shape (N,).

    The position rows depend on (u_b, w_b) only through the constant rotation of eq 3.6, and nothing
    depends on (x_e, h_e), so this block is all a stiff integrator has to factor.
    """
    u_b, w_b = y[U_B], y[W_B]
    alpha = np.arctan2(w_b, u_b)
    v2 = u_b * u_b + w_b * w_b
    v2 = np.where(v2 > 0.0, v2, 1e-300)
    da_du = -w_b / v2
    da_dw = u_b / v2
    u2 = u_b * u_b
    cd = c.kd1 + c.kd2 * alpha
    cl = c.kl1 + c.kl2 * alpha
    j_uu = -c.kd2 * da_du * u2 - 2.0 * cd * u_b
    j_uw = -c.kd2 * da_dw * u2
    j_wu = -c.kl2 * da_du * u2 - 2.0 * cl * u_b
    j_ww = -c.kl2 * da_dw * u2 - 2.0 * c.kdl * np.abs(w_b)
    return j_uu, j_uw, j_wu, j_ww


def ground_velocity(y: np.ndarray, c: ModeConstants) -> tuple[np.ndarray, np.ndarray]:
    """Ground velocity (vx_e, vh_e) [m/s]: the air velocity rotated by eq 3.6, plus the wind."""
    u_b, w_b = y[U_B], y[W_B]
    return (c.cos_p * u_b + c.sin_p * w_b + c.wind_x, c.sin_p * u_b - c.cos_p * w_b + c.wind_h)


def body_from_air_velocity(vx_air: np.ndarray, vh_air: np.ndarray, pitch_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Body airspeeds (u_b, w_b) of an inertial air velocity (vx, vh) at the given pitch.

    The inverse of eq 3.6 with h = -Z: ``u_b = cos(theta) vx + sin(theta) vh``,
    ``w_b = sin(theta) vx - cos(theta) vh``.
    """
    s, co = np.sin(pitch_rad), np.cos(pitch_rad)
    return co * vx_air + s * vh_air, s * vx_air - co * vh_air


def initial_state(x_e: float, h_e: float, airspeed_m_s: float, pitch_rad: np.ndarray) -> np.ndarray:
    """States ``(4, N)`` flying horizontally through the air at ``airspeed_m_s`` with the given pitches.

    The initial velocity is horizontal relative to the air, along +x, so alpha starts equal to the pitch.
    """
    pitch = np.atleast_1d(np.asarray(pitch_rad, dtype=float))
    u_b, w_b = body_from_air_velocity(np.full_like(pitch, airspeed_m_s), np.zeros_like(pitch), pitch)
    return np.stack([u_b, w_b, np.full_like(pitch, x_e), np.full_like(pitch, h_e)])


def reproject(y: np.ndarray, from_pitch: np.ndarray, to_pitch: np.ndarray) -> np.ndarray:
    """States with the same inertial air velocity and position, seen from a new pitch.

    This is the seed's instantaneous mode switch: the inertial velocity is conserved and the body
    velocity is re-projected onto the new pitch (with a constant wind, conserving the ground
    velocity and conserving the air velocity are the same thing).
    """
    s, co = np.sin(from_pitch), np.cos(from_pitch)
    vx_air = co * y[U_B] + s * y[W_B]
    vh_air = s * y[U_B] - co * y[W_B]
    u_b, w_b = body_from_air_velocity(vx_air, vh_air, to_pitch)
    return np.stack([u_b, w_b, y[X_E], y[H_E]])


EVENT_REVERSED, EVENT_STALLED, EVENT_REACHED_X = range(3)


def event_values(y: np.ndarray, c: ModeConstants, x_stop: np.ndarray) -> np.ndarray:
    """Event functions, shape (3, N); a run stops where one crosses zero from below.

    Rows: ``-u_b`` (reverse flight), ``alpha - stall_alpha`` (stall), ``x_e - x_stop`` (stop line).
    """
    return np.stack([-y[U_B], np.arctan2(y[W_B], y[U_B]) - c.stall_alpha, y[X_E] - x_stop])
