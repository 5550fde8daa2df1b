"""``robird plan``: the least-energy climb-glide plan from A to B, as a table or JSON."""

from __future__ import annotations

import argparse
import json
import math
import sys

from model.cli.options import add_scenario_options, fmt, params_with_wind, scenario_from_args

__all__ = ["register", "format_plan"]


def _cmd_plan(args: argparse.Namespace) -> int:
    from model.planning.planner import plan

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
        f"  best glide: pitch {fmt(result.glide.pitch_rad, 4)} rad, slope {fmt(result.glide.slope, 4)} "
        f"(glide ratio {result.glide.glide_ratio:.2f}), {fmt(result.glide.airspeed_m_s, 1)} m/s",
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


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan the least-energy climb-glide path from A to B")
    add_scenario_options(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--no-refine", action="store_true", help="skip the continuous refinement of the best node")
    p.add_argument("--trajectories", action="store_true", help="include sampled trajectories in --json")
    p.set_defaults(func=_cmd_plan)
