"""The ``robird`` command (also ``python -m model``): parse, call the model, print.

Bad input ends with one line on stderr and a non-zero exit status, never a traceback:
argparse usage errors exit 2, invalid values (``ValueError`` from the model) exit 1.

Sub-commands: ``params``, ``plan``, ``simulate`` (this module), ``inspect`` and ``fit`` (flight logs),
``study`` (sensitivity and thrust studies), and any registered through the ``robird.commands`` entry
point group (the dashboard registers ``robird dashboard`` that way, so model/ never imports it).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from importlib.metadata import entry_points
from typing import Callable, Sequence

import numpy as np

from model.flight.params import Params, dump_params, get_preset, load_params, preset_names, validate_params
from model.flight.power import POWER_KINDS

__all__ = ["main", "build_parser", "CliError"]


class CliError(ValueError):
    """A user error detected by the CLI itself."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) so scripts see a single clear line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


# --------------------------------------------------------------------------------------------------
# shared options


def add_params_options(p: argparse.ArgumentParser) -> None:
    """``--params FILE`` or ``--preset NAME`` (default: the seed-2018 preset)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--params", metavar="FILE", help="parameters JSON (the `robird params --dump` format)")
    g.add_argument("--preset", metavar="NAME", help="named parameter preset (default seed-2018)")


def params_from_args(args: argparse.Namespace) -> Params:
    if getattr(args, "params", None):
        return load_params(args.params)
    return get_preset(getattr(args, "preset", None) or "seed-2018")


def add_scenario_options(p: argparse.ArgumentParser) -> None:
    """The scenario flags of ``robird plan`` (shared with ``robird study``)."""
    from model.plan.planner import Grid, Scenario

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
    from model.plan.planner import Grid, Scenario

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


def _fmt(v, nd: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{nd}f}"


# --------------------------------------------------------------------------------------------------
# params


def _cmd_params(args: argparse.Namespace) -> int:
    if args.list:
        for name in preset_names():
            print(name)
        return 0
    params = params_from_args(args)
    # --dump (or no flag): print the parameters in the JSON form every --params accepts
    sys.stdout.write(dump_params(params))
    return 0


def _add_params(sub) -> None:
    p = sub.add_parser("params", help="print parameters as JSON (the --params format)")
    p.add_argument("--dump", action="store_true", help="print the parameters (the default action)")
    p.add_argument("--list", action="store_true", help="list the named presets")
    add_params_options(p)
    p.set_defaults(func=_cmd_params)


# --------------------------------------------------------------------------------------------------
# plan


def _cmd_plan(args: argparse.Namespace) -> int:
    from model.plan.planner import plan

    scenario = scenario_from_args(args)
    params = params_with_wind(args)
    if args.reference:
        print(f"planning {scenario.grid.n_pitch * scenario.grid.n_thrust} candidates with the reference "
              "integrator (about 0.4 s each) ...", file=sys.stderr)
    result = plan(scenario, params, integrator="reference" if args.reference else "fast", refine=not args.no_refine,
                  trajectories=args.trajectories)
    if args.json:
        print(json.dumps(result.to_dict(trajectories=args.trajectories), indent=2))
        return 0 if result.best is not None else 3
    print(format_plan(result))
    return 0 if result.best is not None else 3


def format_plan(result) -> str:
    """The readable report of ``robird plan``."""
    s = result.scenario
    lines = [
        f"Plan from A={tuple(s.start_m)} to B={tuple(s.goal_m)} m, initial airspeed {s.airspeed_m_s:g} m/s, "
        f"{s.power_model().describe()}",
        f"  best glide: pitch {_fmt(result.glide.pitch_rad, 4)} rad, slope {_fmt(result.glide.slope, 4)} "
        f"(glide ratio {result.glide.glide_ratio:.2f}), {_fmt(result.glide.airspeed_m_s, 1)} m/s",
        f"  max climb slope {_fmt(result.max_climb.slope, 3)} at pitch {_fmt(result.max_climb.pitch_rad, 3)} rad; "
        f"steepest glide slope {_fmt(result.steepest_glide.slope, 3)}; goal slope {_fmt(result.goal_slope, 3)}",
        f"  {result.kind}{' (goal behind A: mirrored)' if result.mirrored else ''}, {result.integrator} integrator, "
        f"{result.elapsed_s * 1e3:.0f} ms",
    ]
    b = result.best
    if b is not None:
        lines += [
            "",
            f"  best: pitch {b.pitch_rad:.4f} rad ({math.degrees(b.pitch_rad):.2f} deg), throttle {b.thrust:.3f}, "
            f"switch at {b.t_switch_s:.3f} s, energy {b.energy_J:.1f} J",
            f"        flight time {b.flight_time_s:.2f} s, arrival {b.arrival_gap_m:.3f} m above the goal, "
            f"max airspeed {_fmt(b.max_airspeed_m_s, 1)} m/s",
        ]
    if result.refined is not None:
        r = result.refined.candidate
        lines.append(f"  refined: pitch {r.pitch_rad:.4f} rad, throttle {r.thrust:.4f}, switch at {r.t_switch_s:.3f} s, "
                     f"energy {r.energy_J:.1f} J (saves {result.refined.saving_J:.2f} J, {result.refined.saving_pct:.2f} %)")
    for w in result.warnings:
        lines.append(f"  warning: {w}")
    if result.kind == "climb-glide" and result.candidates:
        counts: dict[str, int] = {}
        for c in result.candidates:
            counts[c.status] = counts.get(c.status, 0) + 1
        lines.append("")
        lines.append("  candidates: " + ", ".join(f"{n} {k}" for k, n in counts.items()))
        ok = sorted((c for c in result.candidates if c.ok), key=lambda c: c.energy_J)[:10]
        if ok:
            lines.append("  ten cheapest:   pitch [rad]  throttle  t_switch [s]  energy [J]")
            for c in ok:
                lines.append(f"                 {c.pitch_rad:+11.4f}  {c.thrust:8.3f}  {c.t_switch_s:12.3f}  {c.energy_J:10.1f}")
    return "\n".join(lines)


def _add_plan(sub) -> None:
    p = sub.add_parser("plan", help="plan the least-energy climb-glide path from A to B")
    add_scenario_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--no-refine", action="store_true", help="skip the continuous refinement of the best node")
    p.add_argument("--trajectories", action="store_true", help="include sampled trajectories in --json")
    p.set_defaults(func=_cmd_plan)


# --------------------------------------------------------------------------------------------------
# simulate


_SIM_COLUMNS = ("t_s", "x_m", "h_m", "vx_m_s", "vh_m_s", "u_b_m_s", "w_b_m_s", "alpha_rad", "airspeed_m_s")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from model.flight.integrate import simulate

    params = params_with_wind(args)
    if args.mode == "glide" and args.thrust not in (None, 0.0):
        raise CliError("--thrust: gliding has no thrust; use --mode climb")
    thrust = 0.0 if args.thrust is None else args.thrust
    if args.mode == "climb" and args.thrust is None:
        raise CliError("--thrust: required with --mode climb (throttle in [0, 1])")
    sim = simulate(params, args.mode, args.pitch, thrust, args.speed, args.duration, start_m=tuple(args.start),
                   n_samples=args.samples, integrator="reference" if args.reference else "fast")
    tr = sim.trajectory
    cols = {name: getattr(tr, name) for name in _SIM_COLUMNS}
    if args.json:
        print(json.dumps({"status": sim.status, "t_end_s": sim.t_end_s, "mode": args.mode, "pitch_rad": args.pitch,
                          "thrust": thrust, **{k: np.asarray(v).tolist() for k, v in cols.items()}}, indent=2))
    elif args.csv:
        print(",".join(_SIM_COLUMNS))
        for row in zip(*cols.values()):
            print(",".join(f"{v:.6g}" for v in row))
        print(f"# status: {sim.status} at t = {sim.t_end_s:.4f} s", file=sys.stderr)
    else:
        print(f"{args.mode} at pitch {args.pitch:g} rad, throttle {thrust:g}, from {args.speed:g} m/s: "
              f"{sim.status} at t = {sim.t_end_s:.3f} s")
        print("   t [s]     x [m]     h [m]  vx [m/s]  vh [m/s]  airspeed  alpha [rad]")
        step = max(1, (tr.t_s.size - 1) // 20)
        for i in list(range(0, tr.t_s.size, step)) + ([tr.t_s.size - 1] if (tr.t_s.size - 1) % step else []):
            print(f"{tr.t_s[i]:8.3f} {tr.x_m[i]:9.2f} {tr.h_m[i]:9.2f} {tr.vx_m_s[i]:9.3f} {tr.vh_m_s[i]:9.3f} "
                  f"{tr.airspeed_m_s[i]:9.3f} {tr.alpha_rad[i]:12.4f}")
        top = params.limits.top_speed_m_s
        if np.max(tr.airspeed_m_s) > top:
            print(f"warning: airspeed reaches {np.max(tr.airspeed_m_s):.1f} m/s, past the top speed of {top:.1f} m/s")
    return 0


def _add_simulate(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one mode at a held pitch and throttle")
    p.add_argument("--mode", choices=("glide", "climb"), required=True)
    p.add_argument("--pitch", type=float, required=True, metavar="P", help="held pitch [rad]")
    p.add_argument("--thrust", type=float, default=None, metavar="T", help="throttle [0..1] (climb)")
    p.add_argument("--speed", type=float, required=True, metavar="V", help="initial horizontal airspeed [m/s]")
    p.add_argument("--duration", type=float, required=True, metavar="S", help="duration [s]")
    p.add_argument("--start", nargs=2, type=float, default=[0.0, 0.0], metavar=("X", "H"), help="start [m]")
    p.add_argument("--samples", type=int, default=101, metavar="N", help="output samples (default %(default)s)")
    p.add_argument("--wind", nargs=2, type=float, metavar=("X", "H"), default=None, help="wind [m/s]")
    p.add_argument("--reference", action="store_true", help="use the solve_ivp reference integrator")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--csv", action="store_true", help="print CSV")
    out.add_argument("--json", action="store_true", help="print JSON")
    add_params_options(p)
    p.set_defaults(func=_cmd_simulate)


# --------------------------------------------------------------------------------------------------
# registration


#: Functions that add sub-commands to the parser; modules of the model append theirs here.
REGISTRARS: list[Callable] = [_add_params, _add_plan, _add_simulate]


def _model_registrars() -> list[Callable]:
    regs = list(REGISTRARS)
    for module, attr in (("model.cli.logs", "register"), ("model.cli.studies", "register")):
        try:
            mod = __import__(module, fromlist=[attr])
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            continue
        regs.append(getattr(mod, attr))
    return regs


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; plugins are imported only when ``argv`` names them (or asks for help)."""
    parser = _Parser(prog="robird", description="Energy-efficient climb-glide planning for the Robird ornithopter.")
    parser.add_argument("--version", action="version", version="robird-planner 0.1.0")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for reg in _model_registrars():
        reg(sub)
    words = [a for a in (argv or []) if not a.startswith("-")]
    wanted = None if argv is None else (words[0] if words else None)
    for ep in entry_points(group="robird.commands"):
        if wanted is not None and ep.name != wanted:
            # keep `robird plan` from importing the dashboard's GUI stack; `robird -h` lists it
            sub.add_parser(ep.name, help=f"(plugin; run `robird {ep.name} -h`)")
            continue
        try:
            ep.load()(sub)
        except Exception as exc:  # a broken plugin must not take the model's commands down
            print(f"robird: warning: command plugin {ep.name!r} failed to load ({exc})", file=sys.stderr)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"robird {args.command}: error: {msg}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("robird: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
