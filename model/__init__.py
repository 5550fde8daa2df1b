"""robird-planner's flight model: pure computation (no GUI, no printing outside ``model.cli``).

The subpackages, in the direction data flows (each depends only on those above it):

* :mod:`model.flight`: parameters and presets, dynamics (eqs 3.3-3.6), kernels and integrators,
  steady flight, power models;
* :mod:`model.logs`: flight logs in, segments, coefficient fitting, synthetic logs, calibration;
* :mod:`model.planning`: the seed's chapter 4 climb-glide planner and its refinement;
* :mod:`model.studies`: the studies (surface, thrust, sensitivity, Monte Carlo, mission) and their figures;
* :mod:`model.cli`: the ``robird`` command.

The everyday names are importable from here: ``from model import plan, Scenario, Params, load_log, fit``.
They are loaded on first use, so ``import model`` stays cheap.
"""

from __future__ import annotations

from model._lazy import lazy_exports

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_PUBLIC = {
    "Params": "model.flight.params",
    "Airframe": "model.flight.params",
    "AeroCoefficients": "model.flight.params",
    "Wind": "model.flight.params",
    "Limits": "model.flight.params",
    "load_params": "model.flight.params",
    "dump_params": "model.flight.params",
    "get_preset": "model.flight.presets",
    "preset_names": "model.flight.presets",
    "simulate": "model.flight.integrate",
    "Scenario": "model.planning.scenario",
    "Grid": "model.planning.scenario",
    "PlanResult": "model.planning.result",
    "Candidate": "model.planning.result",
    "plan": "model.planning.planner",
    "refine_plan": "model.planning.planner",
    "load_log": "model.logs.load",
    "FlightLog": "model.logs.flight_log",
    "fit": "model.logs.identify",
    "FitResult": "model.logs.identify",
}

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = lazy_exports(__name__, _PUBLIC)
