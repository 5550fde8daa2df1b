"""The ``robird`` command: ``main`` (parser and dispatch), ``options`` (shared flags), and one module per
command family: ``params``, ``plan``, ``simulate``, ``logs`` (inspect, fit), ``studies``."""
