"""``robird plan``: the least-energy climb-glide plan from A to B, as a table or JSON.

With ``--home`` the leg is put on the map (:mod:`model.planning.geo`), ``--wind-speed``/``--wind-from``
give the wind as a forecast does (:mod:`model.planning.wind`), and ``--export`` writes the mission
files for ArduPlane (:mod:`model.planning.ardupilot_mission`, :mod:`model.planning.export`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from model.cli.options import (
    CliError,
    add_leg_options,
    add_scenario_options,
    fmt,
    leg_from_args,
    params_with_wind,
    scenario_from_args,
    wind_by_direction_from_args,
)
from model.flight.presets import DEFAULT_PRESET

__all__ = ["register", "format_plan"]


def _cmd_plan(args: argparse.Namespace) -> int:
    from model.planning.planner import plan

    scenario = scenario_from_args(args)
    params = params_with_wind(args)
    leg = leg_from_args(args)
    if leg is not None:
        scenario = leg.scenario(scenario)
    wind = wind_by_direction_from_args(args, params)
    track = leg.bearing_deg if leg is not None else args.heading
    if wind is not None:
        params = _with_wind_along(wind, track, params, scenario)
    exports = _export_formats(args, leg)
    if args.reference:
        print(f"planning {scenario.grid.n_pitch * scenario.grid.n_thrust} candidates with the reference "
              "integrator (about 0.4 s each) ...", file=sys.stderr)
    result = plan(scenario, params, integrator="reference" if args.reference else "fast", refine=not args.no_refine,
                  trajectories=args.trajectories)
    extra = _leg_outputs(args, result, leg, wind, track, exports)
    if args.json:
        print(json.dumps({**result.to_dict(trajectories=args.trajectories), **extra["json"]}, indent=2))
        return 0 if result.best is not None else 3
    print("\n".join([format_plan(result)] + extra["lines"]))
    return 0 if result.best is not None else 3


def _with_wind_along(wind, track: float, params, scenario):
    """``params`` with the along-track wind; refuses a crosswind the Robird cannot hold the track in."""
    from model.flight.params import validate_params
    from model.flight.steady import best_glide
    from model.planning.wind import check_crosswind

    params = validate_params(wind.applied_to(params, track))
    speeds = {"initial airspeed": scenario.airspeed_m_s}
    glide = best_glide(params, tuple(scenario.glide_pitch_range_rad))
    if glide.exists:
        speeds["best-glide airspeed"] = glide.airspeed_m_s
    check_crosswind(wind, track, speeds, name="--wind-speed")
    return params


def _export_formats(args: argparse.Namespace, leg) -> list[str]:
    from model.planning.export import check_export_path

    if not args.export:
        return []
    if leg is None:
        raise CliError("--export: needs --home LAT LON [ALT] with --heading DEG or --goal-geo LAT LON ALT, "
                       "to place the leg on the map")
    formats = [check_export_path(path, "--export") for path in args.export]
    for path in args.export:
        # refuse before planning: a plan can take seconds, a typo in the folder should not
        folder = Path(path).resolve().parent
        if not folder.is_dir():
            raise CliError(f"--export {path}: folder {str(folder)!r} does not exist")
    return formats


def _leg_outputs(args: argparse.Namespace, result, leg, wind, track, exports: list[str]) -> dict:
    """The leg, the crosswind, the mission and the written files: report lines and JSON keys."""
    from model.planning.wind import crosswind_report

    lines: list[str] = []
    out: dict = {}
    if leg is not None:
        lines += ["", f"  leg: {leg.describe()}"]
        out["leg"] = leg.to_dict()
    cross = None
    if wind is not None:
        cross = crosswind_report(result, wind, track)
        lines += [""] + [f"  {line}" for line in cross.describe()] + [f"  warning: {w}" for w in cross.warnings]
        out["crosswind"] = cross.to_dict()
    if not exports:
        return {"lines": lines, "json": out}
    from model.planning.export import export_text
    from model.planning.ardupilot_mission import ardupilot_mission
    from model.planning.soaring import soaring_polar

    if result.best is None:
        why = result.warnings[-1] if result.warnings else "no candidate reaches the goal"
        raise CliError(f"--export: the plan has no path to export ({result.kind}): {why}")
    if cross is not None and not cross.possible:
        raise CliError(f"--wind-speed: {cross.warnings[0]}")
    mission = ardupilot_mission(result, leg)
    polar = soaring_polar(result.params) if ".param" in exports else None
    source = args.params or f"preset {args.preset or DEFAULT_PRESET}"
    written = []
    for path in args.export:
        try:
            Path(path).write_text(export_text(path, mission, polar, source=source), encoding="utf-8")
        except OSError as exc:
            raise CliError(f"--export {path}: cannot write ({exc.strerror or exc})") from None
        written.append(str(path))
    lines += [""] + [f"  {line}" for line in mission.describe()]
    out["mission"] = [{"command": it.command, "frame": it.frame, "params": list(it.params), "label": it.label}
                      for it in mission.items]
    if polar is not None:
        lines += [""] + [f"  {line}" for line in polar.describe()]
        out["soaring_polar"] = polar.to_dict()
    lines += [""] + [f"  wrote {p}" for p in written]
    out["exported"] = written
    return {"lines": lines, "json": out}


def format_plan(result) -> str:
    """The readable report of ``robird plan``."""
    s = result.scenario
    lines = [
        f"Plan from A={tuple(s.start_m)} to B={tuple(s.goal_m)} m, initial airspeed {s.airspeed_m_s:g} m/s, "
        f"{s.power_model().describe()}",
        f"  best glide: pitch {fmt(result.glide.pitch_rad, 4)} rad, slope {fmt(result.glide.slope, 4)} "
        f"({_glide_ratio(result.glide)}), {fmt(result.glide.airspeed_m_s, 1)} m/s",
        f"  max climb slope {fmt(result.max_climb.slope, 3)} at pitch {fmt(result.max_climb.pitch_rad, 3)} rad; "
        f"steepest glide slope {fmt(result.steepest_glide.slope, 3)}; goal slope {fmt(result.goal_slope, 3)}",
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
            f"max airspeed {fmt(b.max_airspeed_m_s, 1)} m/s",
        ]
    if result.refined is not None:
        r = result.refined.candidate
        lines.append(f"  refined: pitch {r.pitch_rad:.4f} rad, throttle {r.thrust:.4f}, switch at {r.t_switch_s:.3f} s, "
                     f"energy {r.energy_J:.1f} J (saves {result.refined.saving_J:.2f} J, {result.refined.saving_pct:.2f} %)")
    for w in result.warnings:
        lines.append(f"  warning: {w}")
    lines += _findings_lines(result.findings)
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


def _glide_ratio(glide) -> str:
    """``glide ratio 6.40``; a glide that does not descend (lift stronger than the sink) has none."""
    if not glide.exists:
        return "no steady glide"
    if glide.slope >= 0:
        return "rises in this lift: no glide ratio"
    return f"glide ratio {glide.glide_ratio:.2f}"


def _findings_lines(findings) -> list[str]:
    from model.cli.params import format_findings

    if not findings:
        return ["  physical checks: none found anything"]
    return ["", f"  physical checks: {len(findings)} finding{'s' if len(findings) > 1 else ''}"] + format_findings(findings, "    ")


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan the least-energy climb-glide path from A to B")
    add_scenario_options(p)
    add_leg_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--no-refine", action="store_true", help="skip the continuous refinement of the best node")
    p.add_argument("--trajectories", action="store_true", help="include sampled trajectories in --json")
    p.set_defaults(func=_cmd_plan)
