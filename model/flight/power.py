"""Electrical power drawn in the climb as a function of throttle, from the seed's Table 4.1.

The seed assumes power depends on throttle alone and uses three curves through its points
(0 W at 0 %, 79 W at 75 %, 126 W at 100 %, the last the mean of the five full-throttle rows):

* linear:    P = a1 t, through the origin and the full-throttle mean;
* quadratic: P = a1 t + a2 t^2, through all three points;
* cubic:     P = a1 t + a2 t^2 + a3 t^3 through the three points. Three points leave one coefficient
  free; it is exposed as ``cubic_a2_W`` (the t^2 coefficient). Its default 0 is the solution MATLAB's
  ``polyfit(x, y, 3)`` returns for three points (the basic solution of the underdetermined Vandermonde
  system by column-pivoted QR keeps the columns 1, t, t^3 and zeroes t^2), which is what the seed most
  likely plotted in its figure 4.1.

The curves are fitted from the table's rows (``model/data/seed_table_4_1.csv``), never typed in.
With more than two throttle levels in a table the fits become least squares through the origin.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy and pandas are imported where used: `robird --help` needs neither
    import numpy as np
    import pandas as pd

__all__ = ["POWER_KINDS", "PowerModel", "load_power_table", "power_points", "make_power_model"]

POWER_KINDS = ("linear", "quadratic", "cubic")
_TABLE = "seed_table_4_1.csv"


@lru_cache(maxsize=None)
def _default_table() -> pd.DataFrame:
    import pandas as pd

    with resources.files("model").joinpath("data").joinpath(_TABLE).open("r", encoding="utf-8") as fh:
        return pd.read_csv(fh, comment="#")


@lru_cache(maxsize=None)
def _default_columns() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Throttle and power columns of the shipped Table 4.1, read without pandas (every plan needs them)."""
    with resources.files("model").joinpath("data").joinpath(_TABLE).open("r", encoding="utf-8") as fh:
        rows = list(csv.DictReader(line for line in fh if line.strip() and not line.lstrip().startswith("#")))
    cols = tuple(tuple(float(r[c]) for r in rows) for c in ("throttle", "power_W"))
    if not all(math.isfinite(v) for col in cols for v in col):
        raise ValueError(f"power table {_TABLE}: columns 'throttle' and 'power_W' must be numeric and finite")
    return cols[0], cols[1]


def load_power_table(path: str | Path | None = None) -> pd.DataFrame:
    """Table 4.1 (or a table of the same columns: ``throttle``, ``power_W``, ...)."""
    import pandas as pd

    return _checked(_default_table().copy() if path is None else pd.read_csv(path, comment="#"))


def _checked(table: pd.DataFrame) -> pd.DataFrame:
    import numpy as np
    import pandas as pd

    for col in ("throttle", "power_W"):
        if col not in table.columns:
            raise ValueError(f"power table: missing column {col!r} (found {', '.join(map(str, table.columns))})")
        if not np.all(np.isfinite(pd.to_numeric(table[col], errors="coerce"))):
            raise ValueError(f"power table: column {col!r} must be numeric and finite")
    return table


def power_points(table: pd.DataFrame | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Mean power per throttle level [W] (the seed averages the five full-throttle rows), origin excluded."""
    import numpy as np

    if table is None:
        throttle, power = (np.asarray(c, dtype=float) for c in _default_columns())
    else:
        table = _checked(table)
        throttle, power = (table[c].to_numpy(dtype=float) for c in ("throttle", "power_W"))
    levels = np.unique(throttle)
    levels = levels[levels > 0]
    return levels, np.array([power[throttle == t].mean() for t in levels])


@dataclass(frozen=True)
class PowerModel:
    """P(throttle) = sum_k coefficients_W[k] * throttle**(k+1) [W]; P(0) = 0.

    Attributes
    ----------
    kind : str
        'linear', 'quadratic' or 'cubic'.
    coefficients_W : tuple of float
        Coefficients of throttle, throttle^2, ... [W].
    """

    kind: str
    coefficients_W: tuple[float, ...]

    def power_W(self, throttle: np.ndarray | float) -> np.ndarray:
        """Electrical power at ``throttle`` in [0, 1] [W]."""
        import numpy as np

        t = np.asarray(throttle, dtype=float)
        return sum(c * t ** (k + 1) for k, c in enumerate(self.coefficients_W))

    def describe(self) -> str:
        terms = " + ".join(f"{c:.4g} t^{k + 1}" if k else f"{c:.4g} t" for k, c in enumerate(self.coefficients_W))
        return f"{self.kind}: P = {terms} W"


def make_power_model(kind: str, table: pd.DataFrame | None = None, cubic_a2_W: float = 0.0) -> PowerModel:
    """Fit power model ``kind`` to the throttle levels of ``table`` (default: the seed's Table 4.1).

    Parameters
    ----------
    kind : {'linear', 'quadratic', 'cubic'}
    table : DataFrame, optional
        Rows with ``throttle`` and ``power_W``.
    cubic_a2_W : float
        The cubic's free t^2 coefficient [W]; see the module docstring for the default.
    """
    import numpy as np

    if kind not in POWER_KINDS:
        raise ValueError(f"power: expected one of {', '.join(POWER_KINDS)}, got {kind!r}")
    if not np.isfinite(cubic_a2_W):
        raise ValueError(f"cubic_a2_W: must be finite, got {cubic_a2_W!r}")
    x, p = power_points(table)
    if x.size == 0:
        raise ValueError("power table: needs at least one row with throttle > 0")
    if kind == "linear":
        # through the origin and the highest throttle level (the seed's 126 W at 100 %)
        return PowerModel(kind, (float(p[-1] / x[-1]),))
    if x.size < 2:
        raise ValueError(f"power: a {kind} fit needs two throttle levels besides 0, the table has {x.size}")
    if kind == "quadratic":
        a, *_ = np.linalg.lstsq(np.column_stack([x, x**2]), p, rcond=None)
        return PowerModel(kind, (float(a[0]), float(a[1])))
    a, *_ = np.linalg.lstsq(np.column_stack([x, x**3]), p - cubic_a2_W * x**2, rcond=None)
    return PowerModel(kind, (float(a[0]), float(cubic_a2_W), float(a[1])))
