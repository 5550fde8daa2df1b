"""The glide polar as ArduPilot's soaring parameters ``SOAR_POLAR_K``, ``SOAR_POLAR_CD0``, ``SOAR_POLAR_B``.

ArduPilot's definition (its soaring library's variometer, ``calculate_aircraft_sinkrate``, and the
parameter documentation: ``POLAR_K`` "Cl factor 2*m*g/(rho*S)" in m.m/s/s, ``POLAR_CD0`` "zero lift
drag coefficient", ``POLAR_B`` "induced drag coefficient")::

    CL0 = K / V^2,  K = 2 m g / (rho S)                      [K in m^2/s^2]
    sink(V, bank) = V (CD0 / CL0 + B CL0 / cos(bank)^2)       [m/s, positive down]

so at wings level ``sink = CD0 V^3 / K + B K / V``: the polar of a drag ``CD = CD0 + B CL^2`` with lift
equal to weight. ArduPilot takes ``cos(bank) ~ 1 - bank^2/2`` and never evaluates the polar below
``V = sqrt(K / 1.5)`` (it holds the airspeed there, a lift coefficient of 1.5).

Derivation here: K from the airframe, by that definition. CD0 and B by least squares of ArduPilot's
wings-level sink rate against the glide set's steady still-air glides, uniformly over the flyable
speeds ``[sqrt(K / 1.5), top speed]``; the sink rate is linear in CD0 and B, so the normal equations
give them exactly. The steady glides come in closed form: at an angle of attack alpha the glide
balance of :mod:`model.flight.steady` (throttle 0) gives the pitch ``tan(theta) = -Cd(alpha)/D(alpha)``
with ``D = CL1 + CL2 alpha + CdL tan(alpha)|tan(alpha)|``, then ``u_b^2 = g cos(theta) / (k D)``,
``V = u_b / cos(alpha)`` and ``sink = -V sin(theta - alpha)``.

The model's polar is not a parabola (its lift and drag act on ``u_b^2``, its induced drag on the
body-z velocity) and ArduPilot's formula ignores the glide angle (lift ``= W``, not ``W cos(gamma)``):
the fit absorbs both. :func:`soaring_polar` therefore checks ArduPilot's formula with the fitted
values against the model's steady glides as :func:`model.flight.steady.steady_state` solves them and
reports that agreement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from model.flight.params import Params, Wind, validate_params
from model.flight.steady import best_glide, steady_state

__all__ = ["CL_MAX_ARDUPILOT", "SOAR_POLAR_RANGES", "SoaringPolar", "ardupilot_sink_rate_m_s", "polar_k",
           "steady_glide_polar", "soaring_polar"]

#: The lift coefficient at which ArduPilot's variometer stops lowering the airspeed it evaluates.
CL_MAX_ARDUPILOT = 1.5

#: The ranges ArduPilot's parameter documentation gives (advice, not limits the autopilot enforces).
SOAR_POLAR_RANGES = {"SOAR_POLAR_K": (20.0, 400.0), "SOAR_POLAR_CD0": (0.005, 0.5), "SOAR_POLAR_B": (0.005, 0.05)}


def polar_k(params: Params) -> float:
    """ArduPilot's ``SOAR_POLAR_K = 2 m g / (rho S)`` of the airframe [m^2/s^2]."""
    a = params.airframe
    return 2.0 * a.mass_kg * a.g_m_s2 / (a.rho_kg_m3 * a.area_m2)


def ardupilot_sink_rate_m_s(K: float, CD0: float, B: float, airspeed_m_s, bank_rad=0.0):
    """ArduPilot's still-air sink rate [m/s, positive down] at ``airspeed_m_s``, as its variometer computes it.

    Includes its two approximations: the airspeed held at ``sqrt(K / 1.5)`` or above, and
    ``cos(bank) ~ 1 - bank^2/2``. Arrays broadcast.
    """
    v = np.maximum(np.asarray(airspeed_m_s, dtype=float), math.sqrt(K / CL_MAX_ARDUPILOT))
    cl0 = K / (v * v)
    cosphi = 1.0 - np.asarray(bank_rad, dtype=float) ** 2 / 2.0
    return v * (CD0 / cl0 + B * cl0 / (cosphi * cosphi))


def _glide_at_alpha(params: Params, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pitch, airspeed, sink) of the still-air steady glide at each angle of attack; NaN where D <= 0."""
    g, af = params.glide, params.airframe
    ta = np.tan(alpha)
    cd = g.Cd1 + g.Cd2 * alpha
    d = g.CL1 + g.CL2 * alpha + g.CdL * ta * np.abs(ta)
    with np.errstate(divide="ignore", invalid="ignore"):
        theta = np.where(d > 0, np.arctan(-cd / d), np.nan)
        u = np.sqrt(af.g_m_s2 * np.cos(theta) / (af.k_per_m * d))
    v = u / np.cos(alpha)
    return theta, v, -v * np.sin(theta - alpha)


def steady_glide_polar(params: Params, airspeeds_m_s) -> tuple[np.ndarray, np.ndarray]:
    """The glide set's still-air steady glides at the given airspeeds, in closed form.

    Follows the fast branch of equilibria (from the fastest, a near-vertical dive where ``D`` turns
    positive, to the slowest steady glide); airspeeds outside it give NaN.

    Returns
    -------
    pitch_rad, sink_m_s : ndarray, shape like ``airspeeds_m_s``
        The pitch that holds each airspeed [rad] and the sink rate there [m/s, positive down].
    """
    v_want = np.asarray(airspeeds_m_s, dtype=float)
    alpha = np.linspace(-0.5, params.limits.stall_alpha_rad, 20001)
    theta, v, _ = _glide_at_alpha(params, alpha)
    ok = np.isfinite(v)
    if not ok.any():
        nan = np.full(v_want.shape, np.nan)
        return nan, nan.copy()
    # the fast branch: from the fastest steady glide (near a vertical dive where D turns positive)
    # the airspeed falls as alpha rises, down to the slowest one
    first = int(np.argmax(np.where(ok, v, -np.inf)))
    dv = np.diff(v[first:])
    rising = ~(dv < 0)
    stop = first + (int(np.argmax(rising)) if rising.any() else dv.size)
    a_br, v_br = alpha[first:stop + 1], v[first:stop + 1]
    a = np.interp(v_want, v_br[::-1], a_br[::-1], left=np.nan, right=np.nan)
    th, _, sink = _glide_at_alpha(params, a)
    return th, sink


@dataclass(frozen=True)
class SoaringPolar:
    """ArduPilot's soaring polar of a glide set, and how well it agrees with the model.

    Attributes
    ----------
    K : float
        ``SOAR_POLAR_K = 2 m g / (rho S)`` [m^2/s^2].
    CD0, B : float
        ``SOAR_POLAR_CD0`` and ``SOAR_POLAR_B`` [-], fitted.
    speed_range_m_s : (float, float)
        The flyable speeds the fit and the check span [m/s].
    max_error_m_s, rms_error_m_s : float
        ArduPilot's sink rate minus the model's steady glides (:func:`model.flight.steady.steady_state`),
        largest magnitude and RMS over the range [m/s].
    max_rel_error : float
        The largest magnitude of that difference over the model's sink rate [-].
    n_checked : int
        Steady glides compared.
    best_glide_sink_m_s, best_glide_sink_ardupilot_m_s : float
        At the model's best-glide airspeed: the model's sink rate and ArduPilot's [m/s].
    """

    K: float
    CD0: float
    B: float
    speed_range_m_s: tuple[float, float]
    max_error_m_s: float
    rms_error_m_s: float
    max_rel_error: float
    n_checked: int
    best_glide_airspeed_m_s: float
    best_glide_sink_m_s: float
    best_glide_sink_ardupilot_m_s: float

    def sink_rate_m_s(self, airspeed_m_s, bank_rad=0.0):
        """ArduPilot's sink rate with these parameters (:func:`ardupilot_sink_rate_m_s`)."""
        return ardupilot_sink_rate_m_s(self.K, self.CD0, self.B, airspeed_m_s, bank_rad)

    def parameters(self) -> dict[str, float]:
        """``{name: value}`` as ArduPilot names them."""
        return {"SOAR_POLAR_K": self.K, "SOAR_POLAR_CD0": self.CD0, "SOAR_POLAR_B": self.B}

    def out_of_documented_range(self) -> list[str]:
        """The parameters outside the ranges ArduPilot's documentation advises, as plain words."""
        out = []
        for name, v in self.parameters().items():
            lo, hi = SOAR_POLAR_RANGES[name]
            if not lo <= v <= hi:
                out.append(f"{name} = {v:.4g} is outside ArduPilot's documented range {lo:g}-{hi:g}")
        return out

    def describe(self) -> list[str]:
        lo, hi = self.speed_range_m_s
        return [
            f"ArduPilot soaring polar: SOAR_POLAR_K {self.K:.3f}, SOAR_POLAR_CD0 {self.CD0:.5f}, SOAR_POLAR_B {self.B:.5f}",
            f"  ArduPilot's sink rate against the model's {self.n_checked} steady glides at {lo:.1f}-{hi:.1f} m/s: "
            f"max |difference| {self.max_error_m_s:.3f} m/s ({100 * self.max_rel_error:.1f} %), RMS {self.rms_error_m_s:.3f} m/s",
            f"  at the still-air best glide ({self.best_glide_airspeed_m_s:.1f} m/s): model {self.best_glide_sink_m_s:.3f} m/s, "
            f"ArduPilot {self.best_glide_sink_ardupilot_m_s:.3f} m/s",
        ] + [f"  warning: {w}" for w in self.out_of_documented_range()]

    def to_dict(self) -> dict:
        return {**self.parameters(), "speed_range_m_s": list(self.speed_range_m_s), "max_error_m_s": self.max_error_m_s,
                "rms_error_m_s": self.rms_error_m_s, "max_rel_error": self.max_rel_error, "n_checked": self.n_checked,
                "best_glide_airspeed_m_s": self.best_glide_airspeed_m_s, "best_glide_sink_m_s": self.best_glide_sink_m_s,
                "best_glide_sink_ardupilot_m_s": self.best_glide_sink_ardupilot_m_s}


def soaring_polar(params: Params, n_fit: int = 64, n_check: int = 129) -> SoaringPolar:
    """ArduPilot's soaring polar of ``params``' glide set, fitted and checked (still air).

    Parameters
    ----------
    params : Params
        The airframe (mass, area, density, g), the glide set and the top speed; the wind is ignored.
    n_fit : int
        Airspeeds of the least-squares fit, uniform over the flyable range.
    n_check : int
        Airspeeds of the check against :func:`model.flight.steady.steady_state`, uniform over the
        range (each solved there at the pitch that holds it).

    Raises
    ------
    ValueError
        ``params.glide`` when the glide set has no steady glide over the flyable speeds.
    """
    params = replace(validate_params(params), wind=Wind())
    K = polar_k(params)
    lo, hi = math.sqrt(K / CL_MAX_ARDUPILOT), params.limits.top_speed_m_s
    v = np.linspace(lo, hi, n_fit)
    pitch, sink = steady_glide_polar(params, v)
    ok = np.isfinite(sink)
    if ok.sum() < 3:
        raise ValueError(f"params.glide: no steady glide between {lo:.1f} and {hi:.1f} m/s to fit a soaring polar to")
    v, pitch, sink = v[ok], pitch[ok], sink[ok]
    # sink = CD0 (V^3 / K) + B (K / V): linear least squares, uniform in airspeed
    a = np.stack([v**3 / K, K / v], axis=1)
    (cd0, b), *_ = np.linalg.lstsq(a, sink, rcond=None)
    # the check: the model's own equilibrium solver at the pitches that hold a finer grid of speeds
    # uniform over the range (a grid uniform in pitch would leave out the slow end, where the
    # airspeed changes fastest with the pitch)
    check_pitch, _ = steady_glide_polar(params, np.linspace(v.min(), v.max(), n_check))
    ss = steady_state(params, "glide", check_pitch[np.isfinite(check_pitch)])
    keep = ss.stable & np.isfinite(ss.vh) & (ss.airspeed_m_s >= v.min() - 1e-6) & (ss.airspeed_m_s <= v.max() + 1e-6)
    v_ss, sink_ss = ss.airspeed_m_s[keep], -ss.vh[keep]
    err = ardupilot_sink_rate_m_s(K, cd0, b, v_ss) - sink_ss
    bg = best_glide(params)
    bg_sink = -bg.vh_m_s if bg.exists else math.nan
    bg_ap = float(ardupilot_sink_rate_m_s(K, cd0, b, bg.airspeed_m_s)) if bg.exists else math.nan
    return SoaringPolar(K=float(K), CD0=float(cd0), B=float(b), speed_range_m_s=(float(v.min()), float(v.max())),
                        max_error_m_s=float(np.max(np.abs(err))) if err.size else math.nan,
                        rms_error_m_s=float(np.sqrt(np.mean(err**2))) if err.size else math.nan,
                        max_rel_error=float(np.max(np.abs(err) / sink_ss)) if err.size else math.nan,
                        n_checked=int(err.size), best_glide_airspeed_m_s=float(bg.airspeed_m_s),
                        best_glide_sink_m_s=float(bg_sink), best_glide_sink_ardupilot_m_s=bg_ap)
