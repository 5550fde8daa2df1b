"""What flight logs determine about a coefficient set, and what they leave to the prior, in plain words.

The information the logs carry about the coefficients is ``I = J^T W J`` of the noise-weighted
Jacobian, with the nuisance unknowns (initial speeds, wind) marginalised out (its Schur complement).
Measured in units of the prior widths, ``S = D I D`` (``D = diag(width)``), each eigenvector ``v`` of
``S`` is a combination ``q = sum_j (v_j / width_j) c_j`` of the coefficients whose prior standard
deviation is 1 and whose standard deviation from the logs alone is ``1 / sqrt(lambda)``. With the
prior, its posterior standard deviation is ``1 / sqrt(1 + lambda)`` prior widths:

* at most :data:`DETERMINED_RATIO` of the prior width: the logs determine it;
* at least :data:`PRIOR_RATIO`: they do not; the prior holds it where the fit started;
* in between: both matter.

A combination of only ``Cd1`` and ``Cd2`` is the drag coefficient at one angle of attack
(``Cd1 + a Cd2``), one of only ``CL1`` and ``CL2`` the lift at one: that is how they are named.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["DETERMINED_RATIO", "PRIOR_RATIO", "CORRELATION_LIMIT", "Direction", "directions", "correlated_pairs",
           "marginal_information", "percent"]

DETERMINED_RATIO = 0.3
PRIOR_RATIO = 0.8
#: Pairs of coefficients whose correlation from the logs alone is above this are told apart only as a combination.
CORRELATION_LIMIT = 0.95
_TERM = 0.2  # a coefficient takes part in a combination when its share of the unit eigenvector is above this
_PAIRS = {frozenset(("Cd1", "Cd2")): ("drag", "Cd1", "Cd2"), frozenset(("CL1", "CL2")): ("lift", "CL1", "CL2")}


@dataclass(frozen=True)
class Direction:
    """One combination of coefficients and how well the logs determine it.

    Attributes
    ----------
    weights : dict
        Coefficient name -> weight: the combination is ``sum(weights[n] * c_n)``, scaled so its
        leading coefficient has weight 1.
    value : float
        The combination at the estimate.
    stderr : float
        Its standard deviation after the fit (logs and prior).
    prior_stderr : float
        Its standard deviation under the prior alone.
    data_stderr : float
        Its standard deviation from the logs alone (inf when they carry no information on it).
    status : str
        'determined', 'partly' or 'prior' (see the module docstring).
    words : str
        The whole line in plain words.
    """

    weights: dict[str, float]
    value: float
    stderr: float
    prior_stderr: float
    data_stderr: float
    status: str
    words: str

    def to_dict(self) -> dict:
        return {"weights": self.weights, "value": self.value, "stderr": self.stderr, "prior_stderr": self.prior_stderr,
                "data_stderr": None if not np.isfinite(self.data_stderr) else self.data_stderr, "status": self.status,
                "words": self.words}


def marginal_information(A: np.ndarray, k: int) -> np.ndarray:
    """The information on the first ``k`` unknowns with the others marginalised out (Schur complement of ``A``)."""
    if A.shape[0] == k:
        return A.copy()
    a, b, d = A[:k, :k], A[:k, k:], A[k:, k:]
    return a - b @ np.linalg.pinv(d) @ b.T


def percent(ratio: float) -> str:
    """A ratio as a percentage: two significant digits below 10 % ("0.42 %"), whole numbers above ("97 %")."""
    pct = 100 * ratio
    return f"{pct:.0f} %" if pct >= 10 else f"{pct:.2g} %"


def _name(weights: dict[str, float], lead: str) -> tuple[str, str]:
    """(what the combination is, the formula) for a combination with leading coefficient ``lead``."""
    terms = list(weights)
    formula = lead + "".join(f" {'+' if w >= 0 else '-'} {abs(w):.3g} {n}" for n, w in weights.items() if n != lead)
    pair = _PAIRS.get(frozenset(terms))
    if pair is not None:
        what, c1, c2 = pair
        a = weights[c2] / weights[c1]  # q is proportional to c1 + a c2: the coefficient at alpha = a
        if abs(a) <= 1.0:
            return f"the {what} coefficient at alpha {a:+.3f} rad", f"{c1} {'+' if a >= 0 else '-'} {abs(a):.3f} {c2}"
        return f"mostly the {what} slope {c2}", formula
    if len(terms) == 1:
        return f"{lead} alone", lead
    return formula, formula


def directions(info: np.ndarray, names: Sequence[str], widths: np.ndarray, estimate: np.ndarray,
               with_prior: bool = True) -> list[Direction]:
    """The eigen-combinations of the logs' information, best determined first.

    Parameters
    ----------
    info : ndarray, shape (k, k)
        Information of the logs on the coefficients (noise-weighted, nuisance marginalised), in
        coefficient units.
    names : sequence of str, length k
    widths : ndarray, shape (k,)
        The prior's standard deviations (the scale of "determined").
    estimate : ndarray, shape (k,)
        The fitted coefficients.
    with_prior : bool
        Whether the fit used the prior (otherwise an undetermined combination is not held by anything).
    """
    names = tuple(names)
    D = np.diag(widths)
    S = D @ info @ D
    S = 0.5 * (S + S.T)
    lam, V = np.linalg.eigh(S)
    out = []
    for i in np.argsort(lam)[::-1]:
        lam_i = max(float(lam[i]), 0.0)
        v = V[:, i]
        lead = int(np.argmax(np.abs(v)))
        a = v / widths  # q = a . c has prior std 1
        keep = [j for j in range(len(names)) if abs(v[j]) >= _TERM]
        pair = _PAIRS.get(frozenset(names[j] for j in keep))
        if pair is not None and abs(a[names.index(pair[2])] / a[names.index(pair[1])]) <= 1.0:
            lead = names.index(pair[1])  # c1 + alpha c2: the coefficient at one angle of attack
        scale = a[lead]
        weights = {names[j]: float(a[j] / scale) for j in keep}
        value = float(sum(w * estimate[names.index(n)] for n, w in weights.items()))
        prior_sd = 1.0 / abs(scale)
        data_sd = (1.0 / np.sqrt(lam_i)) / abs(scale) if lam_i > 0 else float("inf")
        post_ratio = 1.0 / np.sqrt(1.0 + lam_i) if with_prior else (1.0 / np.sqrt(lam_i) if lam_i > 0 else float("inf"))
        sd = post_ratio / abs(scale)
        if post_ratio <= DETERMINED_RATIO:
            status = "determined"
        elif post_ratio >= PRIOR_RATIO:
            status = "prior"
        else:
            status = "partly"
        what, formula = _name(weights, names[lead])
        shown = f"{what} ({formula})" if formula != what else what
        sd_txt = f"{sd:.2g}" if np.isfinite(sd) else "inf"
        if status == "determined":
            tail = f"determined by the logs (to {percent(post_ratio)} of the prior width)" if with_prior else \
                "determined by the logs"
        elif status == "prior":
            tail = (f"not determined by these logs: the prior holds it (the logs narrow it only to "
                    f"{percent(post_ratio)} of the prior width)") if with_prior else \
                "not determined by these logs (no prior holds it: it is free to wander)"
        else:
            tail = f"partly determined (to {percent(post_ratio)} of the prior width; logs and prior both count)" \
                if with_prior else "weakly determined by the logs"
        words = f"{shown} = {value:.4g} +- {sd_txt}: {tail}"
        out.append(Direction(weights=weights, value=value, stderr=float(sd), prior_stderr=float(prior_sd),
                             data_stderr=float(data_sd), status=status, words=words))
    return out


def correlated_pairs(info: np.ndarray, names: Sequence[str], limit: float = CORRELATION_LIMIT) -> list[tuple[str, str, float]]:
    """Pairs of coefficients whose correlation from the logs alone exceeds ``limit`` in magnitude."""
    cov = np.linalg.pinv(0.5 * (info + info.T))
    d = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    out = []
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if d[i] > 0 and d[j] > 0:
                r = float(cov[i, j] / (d[i] * d[j]))
                if abs(r) > limit:
                    out.append((names[i], names[j], r))
    return out
