"""The seed report's studies of chapter 4.1, computed on the fast planner: pure computation, no printing.

Modules
-------
common
    What every study shares: :class:`Optimum`, one plan per flight model for every power model
    (``solve``, ``grid_optima``), ``run_all`` with ``progress(done, total)``, input checks, JSON helpers.
surface
    :func:`energy_surface`: energy over (pitch, throttle) for every power model (figures 4.5-4.7).
thrust
    :func:`thrust_study`: per throttle, the pitch of the shortest climb, that climb time and the energy
    of every power model (figures 4.8-4.10), and the seed's shortcut against the full plan.
sensitivity
    :func:`sensitivity_study`: coefficients changed one at a time by given percentages (Table 4.3)
    with a :func:`tornado` summary.
monte_carlo_study
    :func:`monte_carlo`, :func:`monte_carlo_from_fit`: the plan's spread under a fitted set's covariance.
mission
    :func:`mission_summary`, :func:`summarize_plan`: the best plan's energy against the physical floor
    and a battery.
reach
    :func:`reach_map`: the cheapest plan from A to every goal cell of the vertical plane, with Monte
    Carlo the probability of reaching each within the battery.
sweep
    :func:`run_tasks`: a study's tasks serially or on Dask (``dask.distributed``), in order.
defaults
    The defaults the CLI's parser shows (battery, workers, reach cells), free of imports.
report
    Plotly figures and self-contained HTML pages of the studies' results.

The public names of these modules can be imported from ``model.studies`` itself; each is imported on
first use, so importing the package stays cheap (no numpy, pandas, scipy or plotly until a name is used).
"""

from __future__ import annotations

from model._lazy import lazy_exports

#: Module (in this package) that defines each public name.
_MODULE_OF = {
    **dict.fromkeys(("Progress", "DEFAULT_WORKERS", "Optimum"), ".common"),
    **dict.fromkeys(("EnergySurface", "energy_surface"), ".surface"),
    **dict.fromkeys(("ThrustStudy", "thrust_study"), ".thrust"),
    **dict.fromkeys(("SEED_COEFFICIENTS", "SEED_CHANGES_PCT", "DEFAULT_CHANGES_PCT", "all_coefficients",
                     "parse_coefficient", "CoefficientChange", "SensitivityRow", "TornadoBar", "SensitivityStudy",
                     "sensitivity_study", "tornado"), ".sensitivity"),
    **dict.fromkeys(("MonteCarloStudy", "monte_carlo", "monte_carlo_from_fit"), ".monte_carlo_study"),
    **dict.fromkeys(("DEFAULT_BATTERY_WH", "MissionRow", "MissionSummary", "summarize_plan", "mission_summary"),
                    ".mission"),
    **dict.fromkeys(("REACH_KINDS", "MIN_TASK_CELLS", "MAX_TASK_CELLS", "ReachMap", "ReachTask", "CellResult",
                     "reach_map", "reach_tasks", "run_reach_task", "choose_scheduler", "default_ranges"), ".reach"),
    **dict.fromkeys(("DASK_HINT", "TaskOutcome", "SweepResult", "check_scheduler", "dask_available", "run_tasks"),
                    ".sweep"),
    **dict.fromkeys(("POWER_COLOURS", "make_surface_figure", "make_thrust_figure", "make_shortcut_table_figure",
                     "make_sensitivity_table_figure", "make_tornado_figure", "add_tornado_bars", "make_monte_carlo_figure",
                     "make_mission_figure", "make_reach_figure", "figures_for", "html_page", "write_html"), ".report"),
}

__all__ = list(_MODULE_OF)
__getattr__, __dir__ = lazy_exports(__name__, _MODULE_OF)
