"""Options and helpers shared by the ``robird`` sub-commands: parameters, scenario, formatting."""

from __future__ import annotations

import argparse
import math

from model.flight.params import Params, load_params, validate_params
from model.flight.presets import DEFAULT_PRESET, get_preset
from model.flight.power import POWER_KINDS

__all__ = ["CliError", "add_params_options", "params_from_args", "add_scenario_options", "scenario_from_args",
           "params_with_wind", "fmt"]


class CliError(ValueError):
    """A user error detected by the CLI itself."""


def add_params_options(p: argparse.ArgumentParser) -> None:
    """``--params FILE`` or ``--preset NAME`` (default: the seed-2018 preset)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--params", metavar="FILE", help="parameters JSON (the `robird params --dump` format)")
    g.add_argument("--preset", metavar="NAME", help="named parameter preset (default seed-2018)")


def params_from_args(args: argparse.Namespace) -> Params:
    if getattr(args, "params", None):
        return load_params(args.params)
    return get_preset(getattr(args, "preset", None) or DEFAULT_PRESET)


def add_scenario_options(p: argparse.ArgumentParser) -> None:
    """The scenario flags of ``robird plan`` (shared with ``robird study``)."""
    from model.planning.scenario import Grid, Scenario

    d, g = Scenario(), Grid()
    p.add_argument("--start", nargs=2, type=float, metavar=("X", "H"), default=list(d.start_m), help="start x and altitude [m]")
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "H"), default=list(d.goal_m), help="goal x and altitude [m]")
    p.add_argument("--speed", type=float, default=d.airspeed_m_s, metavar="V", help="initial horizontal airspeed [m/s]")
    p.add_argument("--power", choices=POWER_KINDS, default=d.power, help="power model (default %(default)s)")
    p.add_argument("--cubic-a2", type=float, default=d.cubic_a2_W, metavar="W", help="cubic power model's free t^2 coefficient [W]")
    p.add_argument("--pitches", type=int, default=g.n_pitch, metavar="N", help="number of climb pitches")
    p.add_argument("--pitch-range", nargs=2, type=float, default=list(g.pitch_range_rad), metavar=("LO", "HI"), help="pitch range [rad]")
    p.add_argument("--thrusts", type=int, default=g.n_thrust, metavar="M", help="number of throttles")
    p.add_argument("--thrust-range", nargs=2, type=float, default=list(g.thrust_range), metavar=("LO", "HI"), help="throttle range [0..1]")
    p.add_argument("--tol", type=float, default=d.tol_m, metavar="M", help="arrival tolerance above the goal [m]")
    p.add_argument("--wind", nargs=2, type=float, metavar=("X", "H"), default=None,
                   help="override the wind of the parameters: horizontal (+x) and vertical (+up) [m/s]")
    p.add_argument("--reference", action="store_true", help="use the solve_ivp reference integrator (slow)")
    add_params_options(p)


def scenario_from_args(args: argparse.Namespace):
    from model.planning.scenario import Grid, Scenario

    grid = Grid(n_pitch=args.pitches, pitch_range_rad=tuple(args.pitch_range), n_thrust=args.thrusts,
                thrust_range=tuple(args.thrust_range))
    return Scenario(start_m=tuple(args.start), goal_m=tuple(args.goal), airspeed_m_s=args.speed, power=args.power,
                    cubic_a2_W=args.cubic_a2, grid=grid, tol_m=args.tol)


def params_with_wind(args: argparse.Namespace) -> Params:
    import dataclasses

    from model.flight.params import Wind

    params = params_from_args(args)
    if getattr(args, "wind", None) is not None:
        params = dataclasses.replace(params, wind=Wind(*args.wind))
    return validate_params(params)


def fmt(v, nd: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{nd}f}"
