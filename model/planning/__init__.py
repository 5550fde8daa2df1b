"""The climb-glide planner of the seed's chapter 4: ``scenario`` (the question), ``result`` (what a plan
says), ``planner`` (``plan``, ``refine_plan``, ``evaluate_candidates``). Depends on :mod:`model.flight`."""
