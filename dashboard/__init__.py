"""The Robird dashboard: a viser web app over :mod:`model` (``robird dashboard``, ``python -m dashboard``).

A thin view: it plans with :func:`model.planning.planner.plan` and draws the result; it computes no physics.
See :mod:`dashboard.app` for the wiring and :mod:`dashboard.session` for the newest-wins worker.
"""
