"""The climb-glide planner of the seed's chapter 4: ``scenario`` (the question), ``result`` (what a plan
says), ``planner`` (``plan``, ``refine_plan``, ``evaluate_candidates``). Depends on :mod:`model.flight`.

From plan to flight: ``geo`` (a leg on the map, ``GeoLeg``), ``wind`` (wind by speed and direction, the
crab), ``soaring`` (ArduPilot's soaring polar of a glide set), ``ardupilot_mission`` (the leg as ArduPlane
flies it) and ``export`` (the ``.plan``, ``.waypoints`` and ``.param`` texts)."""
