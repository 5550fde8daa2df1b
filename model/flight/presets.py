"""Named parameter presets: the one registry every part of the project reads.

* ``seed-2018``: the report's selected glide and climb sets (sections 3.2.1 and 3.2.2), exactly as
  printed, with the documented airframe of :class:`model.flight.params.Airframe`;
* ``calibrated`` (the default, :data:`DEFAULT_PRESET`): the seed's glide set and a climb set refitted
  to Table 4.1, read from ``model/data/calibrated.csv`` (written by ``python -m model.logs.calibration
  --write``, which fits; reading it here needs only the file, so this module imports nothing beyond
  :mod:`model.flight.params`).

Presets are built on first use and cached; :func:`register_preset` adds one at run time (a fitted set
loaded by the dashboard, say).
"""

from __future__ import annotations

import csv
import dataclasses
import io
from importlib import resources
from pathlib import Path
from typing import Callable

from model.flight.input_bounds import shown
from model.flight.params import SEED_2018_CLIMB, SEED_2018_GLIDE, AeroCoefficients, Params

__all__ = [
    "DEFAULT_PRESET",
    "CALIBRATED_FILE",
    "get_preset",
    "preset_names",
    "register_preset",
    "calibrated_data_path",
    "load_calibrated",
    "calibrated_meta",
]

#: The preset used where no ``--preset``/``--params`` is given (CLI, studies, ``plan()``, dashboard): the
#: calibrated set, which passes the physical checks of :mod:`model.flight.checks`. The seed's own set
#: (``seed-2018``) fails them: its climb set's aerodynamics add energy.
DEFAULT_PRESET = "calibrated"
CALIBRATED_FILE = "calibrated.csv"
_AERO_SECTIONS = ("glide", "climb")


def calibrated_data_path() -> Path:
    """Where the calibrated preset's numbers live (``model/data/calibrated.csv``)."""
    return Path(str(resources.files("model").joinpath("data").joinpath(CALIBRATED_FILE)))


def _read_rows(path: str | Path | None = None) -> list[dict[str, str]]:
    text = Path(calibrated_data_path() if path is None else path).read_text(encoding="utf-8")
    body = "\n".join(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))
    return list(csv.DictReader(io.StringIO(body)))


def load_calibrated(path: str | Path | None = None) -> Params:
    """The calibrated preset from ``model/data/calibrated.csv`` (or ``path``)."""
    sets: dict[str, dict[str, float]] = {s: {} for s in _AERO_SECTIONS}
    for r in _read_rows(path):
        if r["section"] in sets:
            sets[r["section"]][r["key"]] = float(r["value"])
    return dataclasses.replace(_seed_2018(), glide=AeroCoefficients(**sets["glide"]),
                               climb=AeroCoefficients(**sets["climb"]))


def calibrated_meta(path: str | Path | None = None) -> dict[str, float]:
    """The check numbers stored with the calibrated preset (RMS misfit, scatter, prior, standard errors)."""
    return {r["key"]: float(r["value"]) for r in _read_rows(path) if r["section"] == "meta"}


def _seed_2018() -> Params:
    return Params(glide=SEED_2018_GLIDE, climb=SEED_2018_CLIMB)


_BUILDERS: dict[str, Callable[[], Params]] = {"seed-2018": _seed_2018, "calibrated": load_calibrated}
_BUILT: dict[str, Params] = {}


def register_preset(name: str, params: Params) -> None:
    """Add (or replace) a named preset at run time."""
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"name: expected a non-empty preset name, got {name!r}")
    if not isinstance(params, Params):
        raise ValueError(f"params: expected Params, got {type(params).__name__}")
    _BUILDERS[name] = lambda: params
    _BUILT[name] = params


def get_preset(name: str) -> Params:
    """The preset called ``name``; a ValueError lists the known names otherwise."""
    if name not in _BUILT:
        try:
            builder = _BUILDERS[name]
        except (KeyError, TypeError):
            raise ValueError(f"preset: unknown name {shown(name)}; known presets: {', '.join(sorted(_BUILDERS))}") from None
        _BUILT[name] = builder()
    return _BUILT[name]


def preset_names() -> list[str]:
    """Names of every known preset, the seed's first."""
    return list(_BUILDERS)
