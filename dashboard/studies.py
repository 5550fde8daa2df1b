"""The studies the dashboard runs, from :mod:`model.studies` (the dashboard computes no physics).

One place that knows where the studies live: :func:`study_api` finds a public name on the package
(one module per study, names re-exported lazily) or, before that split, in ``all_studies``.
"""

from __future__ import annotations

from typing import Any

__all__ = ["study_api", "summarize"]


def study_api(name: str) -> Any:
    """The public name ``name`` of :mod:`model.studies` (``summarize_plan``, ``sensitivity_study``, ...)."""
    import model.studies as pkg

    try:
        return getattr(pkg, name)
    except AttributeError:
        from model.studies import all_studies

        return getattr(all_studies, name)


def summarize(result: Any) -> Any:
    """The mission row of a plan (``summarize_plan``: battery share, flights per charge, the physical
    floor m g dh), None without a feasible plan."""
    if result is None or result.best is None:
        return None
    return study_api("summarize_plan")(result)

