"""The studies' defaults that ``robird``'s parser shows in its help, in a module that imports nothing.

Building the parser reads them for every command (``robird --help`` included), so they live apart
from the studies' numpy code: the parser then needs none of the science stack. The study modules
re-export them (``model.studies.mission.DEFAULT_BATTERY_WH`` and so on).
"""

from __future__ import annotations

__all__ = ["DEFAULT_WORKERS", "DEFAULT_BATTERY_WH", "DEFAULT_REACH_CELLS", "DEFAULT_REACH_SAMPLES",
           "SERIAL_MAX_PLANS", "REACH_SCHEDULERS"]

#: Threads that run plans side by side. The fast integrator's kernels release the GIL, but a new
#: coefficient set first spends most of its plan (about 150 of 200 ms) in the planner's numpy
#: steady-flight search, which holds it; measured on 2 cores: 1.0-1.15x for new sets, so no pool
#: by default (see the README's studies section). Pass ``workers=2`` to try.
DEFAULT_WORKERS = 1

#: Default battery [Wh]: a 4S lithium-polymer pack of 2200 mAh at 14.8 V nominal = 32.56 Wh. The seed
#: gives no battery; this size is an assumption, chosen because at the seed's full-throttle 126 W it
#: lasts 15.5 min, about the flight time public descriptions of the Robird quote (~15 min). A parameter
#: everywhere (``--battery-wh``).
DEFAULT_BATTERY_WH = 4 * 3.7 * 2.2

#: Goal cells of a reach map along x and along the altitude.
DEFAULT_REACH_CELLS = (20, 15)

#: Monte Carlo draws of a reach map (each draw plans every cell once more).
DEFAULT_REACH_SAMPLES = 100

#: The ``auto`` scheduler runs a reach map in this process up to this many plans (cells x draws, about
#: 10-20 ms each) and on a local Dask cluster above it, where starting the workers (a few seconds:
#: each imports the science stack and loads the compiled kernels) is paid back.
SERIAL_MAX_PLANS = 1500

#: Scheduler names besides a cluster's address (``tcp://HOST:PORT``).
REACH_SCHEDULERS = ("auto", "serial", "local")
