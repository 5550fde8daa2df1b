"""The flight model: parameters and presets, dynamics, integrators, steady flight and power.

Modules: ``params`` (the frozen parameter dataclasses, JSON load/dump with validation), ``presets`` (the
named sets), ``dynamics`` (eqs 3.3-3.6 vectorised, Jacobian, events), ``kernels`` (the compiled
Rosenbrock loop), ``integrate`` (the reference and fast integrators, ``simulate``), ``steady`` (equilibria,
best and steepest glide, steepest climb), ``power`` (the three power models of Table 4.1), ``input_bounds`` (bounded reads of users' files and
capped quotations of their values, for every reader in :mod:`model`). Depends on nothing else in
:mod:`model`.
"""
