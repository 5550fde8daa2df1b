"""The 'calibrated' preset: a climb set that reproduces the seed's Table 4.1, and the check behind it.

The seed's selected climb set (section 3.2.2), flown at Table 4.1's pitch and throttle, does not
climb at ~2 m/s: its drag ``Cd1 + Cd2 alpha`` nearly vanishes (0.004 at the alpha = -0.15 rad it
settles at), so it accelerates to a steady 102-121 m/s and climbs at 25-38 m/s (:func:`climb_check`
gives the numbers). The calibrated climb set keeps what Table 4.1 cannot tell and refits what it can:

* kept: the airframe, and the seed climb set's lift and induced drag ``CL1, CL2, CdL``. They set the
  airspeed (the body-z balance), and Table 4.1 has no speeds to refit them with; with them the steady
  climbs run at 8.4-10 m/s, plausible for the Robird (its top speed is 22 m/s);
* ``Cd2 = 0``: the table spans 0.13 rad of pitch and the steady angles of attack even less, too little
  to identify a drag slope, and the seed's negative slope is what let the drag vanish;
* fitted: ``Cd1`` and ``F_N`` by least squares on the six climb rates (steady states of
  :func:`model.flight.steady.steady_state`). Steady climbs constrain the thrust-to-drag balance, not the
  thrust itself: the misfit falls only from 0.59 m/s at 6 N to 0.53 m/s at 50 N with ever larger
  drag. So ``F_N`` carries a Gaussian prior centred on the seed's own log-fitted 8.9438 N with a 50 %
  standard deviation, which keeps it where the seed's flight data put it unless Table 4.1 says
  otherwise;
* the glide set stays the seed's (best glide 11 m/s at a glide ratio of 6.4: plausible).

"Within its scatter": the RMS misfit of the six rows must not exceed the scatter of the table itself,
the residual standard deviation of a straight line through the five full-throttle rows (SET 2 and
SET 5 differ by 1.7 m/s at pitches 0.009 rad apart, which no smooth model can fit).

The numbers live in ``model/data/calibrated.csv``, written by ``python -m model.logs.calibration --write``;
the preset itself is read by :mod:`model.flight.presets`; this module fits and writes.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from model.flight.params import AeroCoefficients, Params
from model.flight.presets import CALIBRATED_FILE, calibrated_data_path, get_preset, load_calibrated

__all__ = [
    "DATA_FILE",
    "FITTED",
    "F_PRIOR_SIGMA",
    "Calibration",
    "climb_check",
    "table_scatter_m_s",
    "calibrate",
    "write",
    "main",
]

DATA_FILE = CALIBRATED_FILE
FITTED = ("Cd1", "F_N")
F_PRIOR_SIGMA = 0.5  # prior standard deviation of F_N, as a fraction of the seed's value
_SECTIONS = ("glide", "climb")


# --------------------------------------------------------------------------------------------------
# the check and the fit (imports kept local: importing this module must stay cheap)


def climb_check(params: Params, table=None, start_airspeed_m_s: float = 11.0, after_s: float = 10.0):
    """Table 4.1's climbs flown by ``params``' climb set.

    Parameters
    ----------
    params : Params
    table : DataFrame, optional
        Table 4.1 (default) or a table with ``data_set``, ``climb_rate_m_s``, ``pitch_rad``,
        ``throttle``.
    start_airspeed_m_s, after_s : float
        Also fly each climb from level flight at this airspeed [m/s] for this long [s].

    Returns
    -------
    DataFrame
        Per row: ``measured_m_s``, ``steady_m_s`` (steady climb rate; NaN without a stable
        equilibrium), ``steady_airspeed_m_s``, ``steady_alpha_rad``, ``after_m_s`` and
        ``after_airspeed_m_s`` (climb rate and airspeed ``after_s`` into the climb).
    """
    import numpy as np

    from model.flight.dynamics import ground_velocity, initial_state, mode_constants
    from model.flight.integrate import FastIntegrator
    from model.flight.power import load_power_table
    from model.flight.steady import steady_state

    t = load_power_table() if table is None else table
    pitch = t["pitch_rad"].to_numpy(dtype=float)
    thr = t["throttle"].to_numpy(dtype=float)
    ss = steady_state(params, "climb", pitch, thr)
    c = mode_constants(params, "climb", pitch, thr)
    sol = FastIntegrator().solve(initial_state(0.0, 0.0, start_airspeed_m_s, pitch), c, after_s)
    y = sol.state_at(np.minimum(after_s, sol.t_end))
    _, vh = ground_velocity(y, c)
    out = t[["data_set", "pitch_rad", "throttle"]].copy()
    out["measured_m_s"] = t["climb_rate_m_s"].to_numpy(dtype=float)
    out["steady_m_s"] = np.where(ss.stable, ss.vh, np.nan)
    out["steady_airspeed_m_s"] = np.where(ss.stable, ss.airspeed_m_s, np.nan)
    out["steady_alpha_rad"] = np.where(ss.stable, ss.alpha_rad, np.nan)
    out["after_m_s"] = vh
    out["after_airspeed_m_s"] = np.hypot(y[0], y[1])
    return out


def table_scatter_m_s(table=None) -> float:
    """Residual standard deviation of a straight line climb rate(pitch) through the full-throttle rows [m/s]."""
    import numpy as np

    from model.flight.power import load_power_table

    t = load_power_table() if table is None else table
    full = t[t["throttle"] == t["throttle"].max()]
    x, y = full["pitch_rad"].to_numpy(dtype=float), full["climb_rate_m_s"].to_numpy(dtype=float)
    if x.size < 3:
        raise ValueError("table: the scatter needs at least three rows at the highest throttle")
    r = y - np.polyval(np.polyfit(x, y, 1), x)
    return float(np.sqrt(np.sum(r**2) / (x.size - 2)))


@dataclass(frozen=True)
class Calibration:
    """The calibrated preset and how it was obtained.

    Attributes
    ----------
    params : Params
        Seed glide set, calibrated climb set.
    values, stderr : dict
        Fitted climb coefficients (``FITTED``) and their standard errors (prior included).
    rms_m_s : float
        RMS misfit of the six climb rates [m/s].
    scatter_m_s : float
        Table 4.1's own scatter (:func:`table_scatter_m_s`) [m/s].
    success : bool
    message : str
    """

    params: Params
    values: dict[str, float]
    stderr: dict[str, float]
    rms_m_s: float
    scatter_m_s: float
    success: bool
    message: str


def calibrate(table=None, base: Params | None = None) -> Calibration:
    """Fit ``Cd1`` and ``F_N`` of the climb set to Table 4.1 (see the module docstring)."""
    import numpy as np
    from scipy.optimize import least_squares

    from model.flight.power import load_power_table
    from model.flight.steady import steady_state

    t = load_power_table() if table is None else table
    base = get_preset("seed-2018") if base is None else base
    pitch = t["pitch_rad"].to_numpy(dtype=float)
    thr = t["throttle"].to_numpy(dtype=float)
    measured = t["climb_rate_m_s"].to_numpy(dtype=float)
    scatter = table_scatter_m_s(t)
    f0 = base.climb.F_N
    f_sigma = F_PRIOR_SIGMA * f0

    def params_of(q) -> Params:
        return base.with_aero("climb", dataclasses.replace(base.climb, Cd1=float(q[0]), Cd2=0.0, F_N=float(q[1])))

    def misfit(q):
        ss = steady_state(params_of(q), "climb", pitch, thr)
        # a setting without a stable steady climb counts as missing it by 10 scatters
        return np.where(ss.stable, ss.vh - measured, 10.0 * scatter)

    def residuals(q):
        return np.concatenate([misfit(q) / scatter, [(q[1] - f0) / f_sigma]])

    # start at the prior's thrust, with a drag of the order that thrust needs
    res = least_squares(residuals, np.array([0.5, f0]), x_scale="jac", bounds=([-1.0, 0.0], [10.0, 200.0]))
    J = res.jac
    cov = np.linalg.pinv(J.T @ J)  # residuals are in units of their standard deviation
    se = np.sqrt(np.diag(cov))
    m = misfit(res.x)
    return Calibration(params=params_of(res.x), values={"Cd1": float(res.x[0]), "F_N": float(res.x[1])},
                       stderr={"Cd1": float(se[0]), "F_N": float(se[1])}, rms_m_s=float(np.sqrt(np.mean(m**2))),
                       scatter_m_s=scatter, success=bool(res.success), message=str(res.message))


def write(path: str | Path | None = None) -> Path:
    """Recompute the calibration and write it to ``model/data/calibrated.csv`` (or ``path``)."""
    cal = calibrate()
    p = calibrated_data_path() if path is None else Path(path)
    lines = [
        "# The 'calibrated' preset (model/logs/calibration.py): the seed's glide set and a climb set fitted to",
        "# Table 4.1. Written by `python -m model.logs.calibration --write`; do not edit by hand.",
        "section,key,value",
    ]
    for section in _SECTIONS:
        for f in dataclasses.fields(AeroCoefficients):
            lines.append(f"{section},{f.name},{getattr(cal.params.aero(section), f.name)!r}")
    meta = {"rms_m_s": cal.rms_m_s, "scatter_m_s": cal.scatter_m_s, "F_N_prior_N": get_preset("seed-2018").climb.F_N,
            "F_N_prior_sigma_N": F_PRIOR_SIGMA * get_preset("seed-2018").climb.F_N,
            **{f"stderr_{k}": v for k, v in cal.stderr.items()}}
    lines += [f"meta,{k},{v!r}" for k, v in meta.items()]
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m model.logs.calibration --write`` rewrites the stored preset; ``--check`` exits 1 if it is stale."""
    ap = argparse.ArgumentParser(prog="python -m model.logs.calibration", description="the calibrated preset")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help="recompute and write model/data/calibrated.csv")
    g.add_argument("--check", action="store_true", help="exit 1 if recomputing differs from the stored numbers")
    args = ap.parse_args(argv)
    if args.write:
        write()
        return 0
    fresh, stored = calibrate().params, load_calibrated()
    for section in _SECTIONS:
        for f in dataclasses.fields(AeroCoefficients):
            a, b = getattr(fresh.aero(section), f.name), getattr(stored.aero(section), f.name)
            if not math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9):
                return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
