"""The optimum's spread when a fitted set's coefficients are drawn from their covariance (Monte Carlo)."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from model.flight.params import COEFFICIENT_NAMES, Params, validate_params
from model.flight.power import POWER_KINDS
from model.planning.scenario import Scenario
from model.studies.common import (
    DEFAULT_WORKERS,
    Optimum,
    Progress,
    Solved,
    check_int,
    check_study_inputs,
    json_array,
    json_number,
    run_all,
    solve,
)

if TYPE_CHECKING:  # pandas only for to_frame: a study that prints JSON or text never loads it
    import pandas as pd

__all__ = ["MonteCarloStudy", "monte_carlo", "monte_carlo_from_fit"]

#: Most draws of one study: each is a plan (tens of ms), so 10,000 take minutes.
MAX_DRAWS = 10_000


@dataclass
class MonteCarloStudy:
    """The optimum's spread when a fitted set's coefficients are drawn from their covariance.

    Attributes
    ----------
    mode : str
        The sampled set ('glide' or 'climb').
    names : tuple of str
        The sampled coefficients.
    mean : ndarray, shape (k,)
        Their fitted values.
    covariance : ndarray, shape (k, k)
    samples : ndarray, shape (n, k)
        The drawn coefficient vectors.
    valid : ndarray of bool, shape (n,)
        Draws that give physical parameters (CdL >= 0, F_N >= 0); the others are not planned.
    powers : tuple of str
    energy_J, thrust, pitch_rad : ndarray, shape (K, n)
        The grid optimum of each power model per draw (NaN where invalid or infeasible).
    baseline : dict of str to Optimum or None
        The optimum at the fitted values.
    seed : int
    elapsed_s : float
    """

    mode: str
    names: tuple[str, ...]
    mean: np.ndarray
    covariance: np.ndarray
    samples: np.ndarray
    valid: np.ndarray
    powers: tuple[str, ...]
    energy_J: np.ndarray
    thrust: np.ndarray
    pitch_rad: np.ndarray
    baseline: dict[str, Optimum | None]
    seed: int
    elapsed_s: float = 0.0

    @property
    def n_samples(self) -> int:
        return int(self.samples.shape[0])

    def summary(self) -> list[dict]:
        """Per power model: feasible share and the energy's mean, standard deviation and 5/50/95 % points."""
        out = []
        for i, k in enumerate(self.powers):
            e = self.energy_J[i]
            ok = np.isfinite(e)
            row = {"power": k, "n_samples": self.n_samples, "n_valid": int(self.valid.sum()),
                   "n_feasible": int(ok.sum()),
                   "baseline_energy_J": None if self.baseline.get(k) is None else json_number(self.baseline[k].energy_J)}
            if ok.any():
                q5, q50, q95 = np.percentile(e[ok], [5, 50, 95])
                row.update(energy_mean_J=json_number(e[ok].mean()), energy_std_J=json_number(e[ok].std(ddof=1) if ok.sum() > 1 else 0.0),
                           energy_p5_J=json_number(q5), energy_p50_J=json_number(q50), energy_p95_J=json_number(q95),
                           thrust_mean=json_number(np.nanmean(self.thrust[i])), pitch_mean_rad=json_number(np.nanmean(self.pitch_rad[i])))
            else:
                row.update(energy_mean_J=None, energy_std_J=None, energy_p5_J=None, energy_p50_J=None, energy_p95_J=None,
                           thrust_mean=None, pitch_mean_rad=None)
            out.append(row)
        return out

    def to_dict(self) -> dict:
        return {"mode": self.mode, "names": list(self.names), "mean": json_array(self.mean),
                "covariance": json_array(self.covariance), "seed": self.seed, "summary": self.summary(),
                "elapsed_s": self.elapsed_s}

    def to_frame(self) -> pd.DataFrame:
        """One row per (draw, power model) with the drawn coefficients."""
        import pandas as pd

        parts = []
        for i, k in enumerate(self.powers):
            d = {"sample": np.arange(self.n_samples), "power": k, "valid": self.valid}
            d.update({name: self.samples[:, j] for j, name in enumerate(self.names)})
            d.update(thrust=self.thrust[i], pitch_rad=self.pitch_rad[i], energy_J=self.energy_J[i])
            parts.append(pd.DataFrame(d))
        return pd.concat(parts, ignore_index=True)


def _check_distribution(mode: str, names: Sequence[str], mean, covariance) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    if mode not in ("glide", "climb"):
        raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")
    names = tuple(names)
    if not names:
        raise ValueError("names: at least one coefficient to sample")
    bad = [n for n in names if n not in COEFFICIENT_NAMES]
    if bad:
        raise ValueError(f"names: unknown coefficient(s) {', '.join(map(repr, bad))}; expected some of {', '.join(COEFFICIENT_NAMES)}")
    if len(set(names)) != len(names):
        raise ValueError(f"names: each coefficient once, got {', '.join(names)}")
    k = len(names)
    try:
        mu = np.asarray(mean, dtype=float).reshape(-1)
        cov = np.asarray(covariance, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("mean, covariance: expected numbers") from None
    if mu.shape != (k,) or not np.all(np.isfinite(mu)):
        raise ValueError(f"mean: expected {k} finite values (one per name), got shape {mu.shape}")
    if cov.shape != (k, k) or not np.all(np.isfinite(cov)):
        raise ValueError(f"covariance: expected a finite {k} x {k} matrix, got shape {cov.shape}")
    if not np.allclose(cov, cov.T, rtol=1e-8, atol=1e-12 * max(1.0, float(np.abs(cov).max()))):
        raise ValueError("covariance: must be symmetric")
    w = np.linalg.eigvalsh(cov)
    if w.min() < -1e-9 * max(1.0, float(w.max())):
        raise ValueError(f"covariance: must be positive semi-definite (smallest eigenvalue {w.min():.3g})")
    return names, mu, cov


def _with_values(params: Params, mode: str, names: Sequence[str], values: np.ndarray) -> Params:
    """``params`` with coefficients ``names`` of set ``mode`` set to ``values`` (not validated)."""
    aero = dataclasses.replace(params.aero(mode), **{n: float(v) for n, v in zip(names, values)})
    return params.with_aero(mode, aero)


def _draw(params: Params, mode: str, names: tuple[str, ...], mu: np.ndarray, cov: np.ndarray, n_samples: int,
          seed: int) -> tuple[np.ndarray, list[Params | None]]:
    """Coefficient draws, shape (n_samples, k), and the parameters of each (None where non-physical)."""
    rng = np.random.default_rng(seed)
    # eigh handles the singular covariances of fits with exactly dependent coefficients
    samples = rng.multivariate_normal(mu, cov, size=n_samples, method="eigh")
    sample_params: list[Params | None] = []
    for s in samples:
        try:
            sample_params.append(validate_params(_with_values(params, mode, names, s)))
        except ValueError:
            sample_params.append(None)
    return samples, sample_params


def _grid_optimum_arrays(solved: Sequence[Solved | None], powers: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each draw's grid optimum per power model: energy [J], throttle [-], pitch [rad], each shape (K, n).

    NaN where a draw was not planned (None) or has no feasible plan for that power model.
    """
    k, n = len(powers), len(solved)
    energy, thrust, pitch = np.full((k, n), np.nan), np.full((k, n), np.nan), np.full((k, n), np.nan)
    for j, s in enumerate(solved):
        if s is None:
            continue
        for i, kind in enumerate(powers):
            o = s.grid.get(kind)
            if o is not None:
                energy[i, j], thrust[i, j], pitch[i, j] = o.energy_J, o.thrust, o.pitch_rad
    return energy, thrust, pitch


def monte_carlo(
    scenario: Scenario | None,
    params: Params | None,
    mode: str,
    names: Sequence[str],
    mean,
    covariance,
    n_samples: int = 200,
    seed: int = 0,
    powers: Sequence[str] = POWER_KINDS,
    integrator: str = "fast",
    workers: int = DEFAULT_WORKERS,
    progress: Progress | None = None,
) -> MonteCarloStudy:
    """Plan under coefficient draws from a fitted set's normal distribution (beyond a flat 30 %).

    Each draw replaces coefficients ``names`` of set ``mode`` in ``params`` and is planned once
    (grid optimum, no refinement: the spread of the energy is wanted, and one plan gives every power
    model). Draws that make the set non-physical (CdL < 0 or F_N < 0) are counted, not planned.

    Parameters
    ----------
    scenario : Scenario or None
    params : Params or None
        The other coefficients (the fitted set in place, or not: ``mean`` is put in).
    mode : {'glide', 'climb'}
    names : sequence of str, length k
        Coefficient names, e.g. ``('Cd1', 'CL2', 'F_N')``.
    mean : array_like, shape (k,)
        Fitted values, in the order of ``names``.
    covariance : array_like, shape (k, k)
        Their covariance (standard errors squared on the diagonal); symmetric positive semi-definite.
    n_samples : int
        Draws, 1 to :data:`MAX_DRAWS`.
    seed : int
        Seed of the random generator (reproducible draws).
    powers, integrator, workers, progress
        As :func:`model.studies.sensitivity.sensitivity_study`; progress counts draws.

    Returns
    -------
    MonteCarloStudy
    """
    t0 = time.perf_counter()
    scenario, params, powers, workers = check_study_inputs(scenario, params, powers, workers)
    names, mu, cov = _check_distribution(mode, names, mean, covariance)
    n_samples, seed = check_int("n_samples", n_samples, 1), check_int("seed", seed, 0)
    if n_samples > MAX_DRAWS:
        raise ValueError(f"n_samples: at most {MAX_DRAWS:,} draws, got {n_samples:,}")

    base_params = validate_params(_with_values(params, mode, names, mu))
    samples, sample_params = _draw(params, mode, names, mu, cov, n_samples, seed)
    valid = np.array([p is not None for p in sample_params], dtype=bool)

    def job(p: Params | None):
        return None if p is None else solve(scenario, p, powers, False, integrator, checks=False)

    solved = run_all([lambda p=base_params: job(p)] + [lambda p=p: job(p) for p in sample_params], workers, progress)
    energy, thrust, pitch = _grid_optimum_arrays(solved[1:], powers)
    return MonteCarloStudy(mode=mode, names=names, mean=mu, covariance=cov, samples=samples, valid=valid, powers=powers,
                           energy_J=energy, thrust=thrust, pitch_rad=pitch, baseline=solved[0].grid, seed=seed,
                           elapsed_s=time.perf_counter() - t0)


def monte_carlo_from_fit(fit: Any, scenario: Scenario | None = None, **kwargs) -> MonteCarloStudy:
    """:func:`monte_carlo` for a fitted set (``model.logs.identify.FitResult`` or anything shaped like it).

    ``fit`` needs ``.mode``, ``.names``, ``.coefficients`` (name to value), ``.covariance`` (k x k) and
    ``.params`` (Params with the fitted set in place); other keyword arguments go to :func:`monte_carlo`.
    """
    missing = [a for a in ("mode", "names", "coefficients", "covariance", "params") if not hasattr(fit, a)]
    if missing:
        raise ValueError(f"fit: expected a FitResult-like object, missing {', '.join(missing)}")
    if fit.covariance is None:
        raise ValueError("fit: this fit carries no covariance (no standard errors to sample)")
    names = tuple(fit.names)
    try:
        mean = [fit.coefficients[n] for n in names]
    except (KeyError, TypeError):
        raise ValueError("fit: coefficients must give a value for every name") from None
    return monte_carlo(scenario, fit.params, fit.mode, names, mean, fit.covariance, **kwargs)
