"""Options and helpers shared by the ``robird`` sub-commands: parameters, scenario, formatting."""

from __future__ import annotations

import argparse
import math

from model.flight.params import Params, load_params, validate_params
from model.flight.presets import DEFAULT_PRESET, get_preset
from model.flight.power import POWER_KINDS

__all__ = ["CliError", "add_params_options", "params_from_args", "add_scenario_options", "scenario_from_args",
           "params_with_wind", "add_leg_options", "leg_from_args", "wind_by_direction_from_args", "fmt"]


class CliError(ValueError):
    """A user error detected by the CLI itself."""


def add_params_options(p: argparse.ArgumentParser) -> None:
    """``--params FILE`` or ``--preset NAME`` (default: :data:`~model.flight.presets.DEFAULT_PRESET`)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--params", metavar="FILE", help="parameters JSON (the `robird params --dump` format)")
    g.add_argument("--preset", metavar="NAME", help=f"named parameter preset (default {DEFAULT_PRESET}; "
                   "seed-2018 is the report's own set)")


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
    p.add_argument("--min-altitude", type=float, default=d.min_altitude_m, metavar="M",
                   help="no path may fly below this altitude [m] (default %(default)g: the datum)")
    p.add_argument("--min-arrival-speed", type=float, default=d.min_arrival_airspeed_m_s, metavar="V",
                   help="least airspeed at the goal [m/s] (default: no limit)")
    p.add_argument("--wind", nargs=2, type=float, metavar=("X", "H"), default=None,
                   help="override the wind of the parameters: horizontal (+x) and vertical (+up) [m/s]")
    p.add_argument("--reference", action="store_true", help="use the solve_ivp reference integrator (slow)")
    add_params_options(p)


def scenario_from_args(args: argparse.Namespace):
    from model.planning.scenario import Grid, Scenario

    grid = Grid(n_pitch=args.pitches, pitch_range_rad=tuple(args.pitch_range), n_thrust=args.thrusts,
                thrust_range=tuple(args.thrust_range))
    return Scenario(start_m=tuple(args.start), goal_m=tuple(args.goal), airspeed_m_s=args.speed, power=args.power,
                    cubic_a2_W=args.cubic_a2, grid=grid, tol_m=args.tol, min_altitude_m=args.min_altitude,
                    min_arrival_airspeed_m_s=args.min_arrival_speed)


def params_with_wind(args: argparse.Namespace) -> Params:
    import dataclasses

    from model.flight.params import Wind

    params = params_from_args(args)
    if getattr(args, "wind", None) is not None:
        params = dataclasses.replace(params, wind=Wind(*args.wind))
    return validate_params(params)


def add_leg_options(p: argparse.ArgumentParser) -> None:
    """The geo-referencing, wind-by-direction and export flags of ``robird plan``."""
    from model.planning.geo import ALT_REFS

    g = p.add_argument_group("the leg on the map, wind by direction, export to the autopilot")
    g.add_argument("--home", nargs="+", type=float, metavar=("LAT LON", "ALT"), default=None,
                   help="home, A's ground point: latitude and longitude [deg, WGS84] and its ground elevation "
                        "above mean sea level [m, default 0]; A flies at --start's altitude above it")
    track = g.add_mutually_exclusive_group()
    track.add_argument("--heading", type=float, metavar="DEG", default=None,
                       help="bearing of the track A -> B [deg, true]: B lies --goal X minus --start X along it "
                            "(also gives --wind-from its track without --home)")
    track.add_argument("--goal-geo", nargs=3, type=float, metavar=("LAT", "LON", "ALT"), default=None,
                       help="B by position [deg, deg, m per --alt-ref], instead of --goal")
    g.add_argument("--alt-ref", choices=ALT_REFS, default="home",
                   help="what the altitudes of --start, --goal and --goal-geo are measured from: above home's "
                        "ground or above mean sea level (default %(default)s; files store above home)")
    g.add_argument("--wind-speed", type=float, metavar="M_S", default=None,
                   help="horizontal wind speed [m/s], with --wind-from; replaces --wind's horizontal part")
    g.add_argument("--wind-from", type=float, metavar="DEG", default=None,
                   help="direction the wind blows from [deg, true, as forecasts give it]")
    g.add_argument("--export", action="append", metavar="FILE", default=[],
                   help="write the leg for the autopilot: .plan (QGroundControl), .waypoints (QGC WPL 110) or "
                        ".param (ArduPilot soaring polar); repeat for several; needs --home")


#: Which command-line flag a geo-referencing error is about, by the model's name for the argument.
_LEG_FLAGS = (("home ", "--home"), ("goal latitude", "--goal-geo"), ("goal longitude", "--goal-geo"),
              ("goal:", "--goal-geo"), ("heading", "--heading"), ("start altitude", "--start"), ("distance", "--goal"),
              ("alt_ref", "--alt-ref"))


def leg_from_args(args: argparse.Namespace):
    """The :class:`~model.planning.geo.GeoLeg` of ``--home`` with ``--heading`` or ``--goal-geo``.

    None without ``--home``; a :class:`CliError` names the flag of a bad value.
    """
    from model.planning.geo import GeoLeg

    if args.home is None:
        if args.goal_geo is not None:
            raise CliError("--goal-geo: needs --home LAT LON [ALT], A's ground point")
        if args.alt_ref != "home":
            raise CliError(f"--alt-ref {args.alt_ref}: needs --home LAT LON ALT, the home's ground elevation")
        return None
    if len(args.home) not in (2, 3):
        raise CliError(f"--home: expected LAT LON [ALT], got {len(args.home)} numbers")
    lat, lon = args.home[0], args.home[1]
    if args.alt_ref == "amsl" and len(args.home) < 3:
        raise CliError("--alt-ref amsl: give home's ground elevation above mean sea level as --home's ALT")
    home_alt = args.home[2] if len(args.home) == 3 else 0.0
    try:
        if args.goal_geo is not None:
            glat, glon, galt = args.goal_geo
            return GeoLeg.from_points(lat, lon, glat, glon, args.start[1], galt, home_alt, args.alt_ref)
        if args.heading is None:
            raise CliError("--home: needs --heading DEG or --goal-geo LAT LON ALT to place B")
        return GeoLeg.from_heading(lat, lon, args.heading, args.goal[0] - args.start[0], args.start[1], args.goal[1],
                                   home_alt, args.alt_ref)
    except CliError:
        raise
    except ValueError as exc:
        msg = str(exc)
        flags = _LEG_FLAGS + (("goal altitude", "--goal" if args.goal_geo is None else "--goal-geo"),)
        flag = next((f for prefix, f in flags if msg.startswith(prefix)), None)
        if flag is None:
            raise CliError(f"--home: {msg}") from None
        # the flag replaces the model's name for the argument
        raise CliError(f"{flag}: {msg.split(': ', 1)[-1]}") from None


def wind_by_direction_from_args(args: argparse.Namespace, params: Params):
    """The :class:`~model.planning.wind.WindByDirection` of ``--wind-speed``/``--wind-from`` (None without them).

    The vertical wind stays that of the parameters (or of ``--wind``'s H).
    """
    from model.planning.wind import WindByDirection

    if args.wind_speed is None and args.wind_from is None:
        return None
    if args.wind_speed is None or args.wind_from is None:
        raise CliError(f"{'--wind-from' if args.wind_speed is None else '--wind-speed'}: "
                       "give the wind as --wind-speed M_S and --wind-from DEG together")
    if args.wind is not None and args.wind[0] != 0.0:
        raise CliError("--wind-speed: the horizontal wind is given twice (--wind X H and --wind-speed/--wind-from); "
                       "keep --wind 0 H for a vertical wind")
    if not math.isfinite(args.wind_speed) or args.wind_speed < 0:
        raise CliError(f"--wind-speed: must be a finite speed >= 0, got {args.wind_speed:g}")
    if not math.isfinite(args.wind_from):
        raise CliError(f"--wind-from: must be finite, got {args.wind_from:g}")
    if args.home is None and args.heading is None:
        raise CliError("--wind-from: needs the track's bearing: --heading DEG, or --home with --goal-geo")
    return WindByDirection(speed_m_s=args.wind_speed, from_deg=args.wind_from, vertical_m_s=params.wind.h_m_s)


def fmt(v, nd: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{nd}f}"
