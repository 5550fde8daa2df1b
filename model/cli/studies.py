"""``robird study surface|thrust|sensitivity|mission|reach``: the seed's studies, and reach maps, from the command line.

Every study takes the scenario flags of ``robird plan`` and prints a readable report, or ``--json`` /
``--csv``; ``--html FILE`` also writes a self-contained plotly page (:mod:`model.studies.report`). Progress
goes to stderr (a live line on a terminal), results to stdout. Exit status 0, or 3 when the
scenario has no feasible plan (as ``robird plan``); bad input raises ValueError (one line, exit 1).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

from model.cli.options import add_scenario_options, params_with_wind, scenario_from_args
from model.flight.params import params_from_dict, read_json
from model.flight.input_bounds import listing

__all__ = ["register", "load_fit_json", "format_surface", "format_thrust", "format_sensitivity", "format_monte_carlo",
           "format_mission", "format_reach"]


# --------------------------------------------------------------------------------------------------
# shared


def _f(v: Any, fmt: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt)


class _Progress:
    """``progress(done, total)`` printing to stderr: a live line on a terminal, nothing in a pipe."""

    def __init__(self, label: str, unit: str, enabled: bool):
        self.label, self.unit = label, unit
        self.live = enabled and sys.stderr.isatty()
        self.t0 = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        if self.live:
            end = "\n" if done >= total else ""
            print(f"\r{self.label}: {done}/{total} {self.unit} ({time.perf_counter() - self.t0:.1f} s)",
                  end=end, file=sys.stderr, flush=True)


def _add_output_options(p: argparse.ArgumentParser) -> None:
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print the result as JSON")
    out.add_argument("--csv", action="store_true", help="print the result's table as CSV")
    p.add_argument("--html", metavar="FILE", help="also write a self-contained plotly page to FILE")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _integrator(args) -> str:
    if args.reference:
        print("robird study: the reference integrator takes about 0.4 s per candidate; this will be slow",
              file=sys.stderr)
        return "reference"
    return "fast"


def _emit(args, result, text: str, frame, title: str, feasible: bool, notes=()) -> int:
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
    elif args.csv:
        sys.stdout.write((frame() if callable(frame) else frame).to_csv(index=False))  # pandas only for --csv
    else:
        print(text)
    if args.html:
        from model.studies.report import figures_for, write_html

        notes = list(notes) + [f"Physical check {f.code}{f' ({f.mode})' if f.mode else ''}: {f.message}"
                               for f in getattr(result, "findings", ())]
        path = write_html(args.html, figures_for(result), title, notes)
        print(f"wrote {path}", file=sys.stderr)
    return 0 if feasible else 3


def _warnings(lines: list[str], warnings) -> None:
    for w in warnings:
        lines.append(f"  warning: {w}")


def _findings(lines: list[str], findings) -> None:
    from model.cli.params import format_findings

    if findings:
        lines += ["", f"  physical checks: {len(findings)} finding{'s' if len(findings) > 1 else ''}"]
        lines += format_findings(findings, "    ")


def _header(s) -> str:
    g = s.grid
    return (f"A=({s.start_m[0]:g}, {s.start_m[1]:g}) m to B=({s.goal_m[0]:g}, {s.goal_m[1]:g}) m, initial airspeed "
            f"{s.airspeed_m_s:g} m/s, {g.n_pitch}x{g.n_thrust} grid")


# --------------------------------------------------------------------------------------------------
# surface


def format_surface(r) -> str:
    lines = [f"Energy surface, {_header(r.scenario)}: {r.kind}, {r.elapsed_s * 1e3:.0f} ms",
             "  power      model                                       optimum: throttle  pitch [rad]  climb [s]  energy [J]"]
    for k in r.powers:
        for o in (r.optimum.get(k), r.refined.get(k)):
            if o is None:
                continue
            lines.append(f"  {k:<10} {r.power_descriptions[k]:<44} {o.source:>8}: {o.thrust:8.4f}  {o.pitch_rad:+11.4f}"
                         f"  {o.switch_time_s:9.3f}  {o.energy_J:10.1f}")
        if r.optimum.get(k) is None:
            lines.append(f"  {k:<10} no feasible candidate")
    ok = int(sum(s == "ok" for s in r.status.ravel()))
    lines.append(f"  {ok} of {r.status.size} candidates arrive; --json or --csv for the whole surface")
    _warnings(lines, r.warnings)
    _findings(lines, r.findings)
    return "\n".join(lines)


def _cmd_surface(args) -> int:
    from model.studies.surface import energy_surface

    scenario, params = scenario_from_args(args), params_with_wind(args)
    r = energy_surface(scenario, params, refine=args.refine, integrator=_integrator(args),
                       progress=_Progress("surface", "plans", not args.quiet))
    return _emit(args, r, format_surface(r), r.to_frame, "Robird: climb energy over pitch and throttle", r.feasible)


# --------------------------------------------------------------------------------------------------
# thrust


def format_thrust(r) -> str:
    lines = [f"Thrust study, {_header(r.scenario)}: {r.kind}, {r.elapsed_s * 1e3:.0f} ms",
             "  throttle  shortest-climb pitch [rad]  climb [s]  " + "  ".join(f"{k + ' [J]':>14}" for k in r.powers)]
    for j, t in enumerate(r.thrusts):
        lines.append(f"  {t:8.3f}  {_f(float(r.best_pitch_rad[j]), '+26.4f')}  {_f(float(r.min_switch_time_s[j]), '9.3f')}  "
                     + "  ".join(f"{_f(float(r.energy_J[i, j]), '14.1f')}" for i in range(len(r.powers))))
    lines += ["", "  shortcut (power x shortest climb) against the full plan, shortcut minus plan:",
              ("  power       shortcut: throttle  pitch [rad]  energy [J]   plan: throttle  pitch [rad]  energy [J]"
               "   difference")]
    for c in r.comparison():
        lines.append(f"  {c['power']:<10} {_f(c['shortcut_thrust'], '19.4f')}  {_f(c['shortcut_pitch_rad'], '+11.4f')}  "
                     f"{_f(c['shortcut_energy_J'], '10.1f')}  {_f(c['plan_thrust'], '15.4f')}  "
                     f"{_f(c['plan_pitch_rad'], '+11.4f')}  {_f(c['plan_energy_J'], '10.1f')}   "
                     f"{_f(c['difference_J'], '+.2f')} J ({_f(c['difference_pct'], '+.2f')} %)")
    _warnings(lines, r.warnings)
    _findings(lines, r.findings)
    return "\n".join(lines)


def _cmd_thrust(args) -> int:
    from model.studies.thrust import thrust_study

    scenario, params = scenario_from_args(args), params_with_wind(args)
    r = thrust_study(scenario, params, refine=not args.no_refine, integrator=_integrator(args),
                     progress=_Progress("thrust study", "plans", not args.quiet))
    return _emit(args, r, format_thrust(r), r.to_frame, "Robird: thrust study", r.feasible)


# --------------------------------------------------------------------------------------------------
# sensitivity (and Monte Carlo)

MAX_FIT_JSON_BYTES = 16 << 20  # `robird fit --json` of a few logs is tens of KB


def load_fit_json(path: str | Path) -> dict:
    """A fitted set with its uncertainty from JSON, checked at the edge.

    Accepts the output of ``robird fit --json`` (``mode``, ``names``, ``coefficients``, ``stderr``,
    ``correlation``) or the same with ``covariance`` instead of ``stderr`` and ``correlation`` (the
    attributes of ``model.logs.identify.FitResult``); optionally ``"params"`` in the ``robird params
    --dump`` form, which then replaces the command's parameters. Returns keyword arguments for
    :func:`model.studies.monte_carlo_study.monte_carlo` (``mode, names, mean, covariance`` and ``params`` when given).
    """
    import numpy as np

    path = Path(path)
    where = f"--monte-carlo {path}"
    data = read_json(path, where, MAX_FIT_JSON_BYTES)
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected a JSON object")
    missing = [k for k in ("mode", "names", "coefficients") if k not in data]
    if "covariance" not in data and not ("stderr" in data and "correlation" in data):
        missing.append("covariance (or stderr and correlation)")
    if missing:
        raise ValueError(f"{where}: missing key(s) {', '.join(missing)}")
    names, coefs = data["names"], data["coefficients"]
    if not isinstance(names, list) or not isinstance(coefs, dict):
        raise ValueError(f"{where}: 'names' must be a list and 'coefficients' an object")
    if not all(isinstance(n, str) for n in names):
        raise ValueError(f"{where}: 'names' must be a list of coefficient names (strings)")
    absent = [n for n in names if n not in coefs]
    if absent:
        raise ValueError(f"{where}: 'coefficients' has no value for {listing(absent, quote=False)}")
    if "covariance" in data:
        cov = data["covariance"]
    else:
        se = data["stderr"]
        if not isinstance(se, dict) or any(n not in se for n in names):
            raise ValueError(f"{where}: 'stderr' must give a standard error for every name")
        try:
            sd = np.array([se[n] for n in names], dtype=float)
            corr = np.array(data["correlation"], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: 'stderr' and 'correlation' must be numbers") from None
        if corr.shape != (len(names), len(names)):
            raise ValueError(f"{where}: 'correlation' must be {len(names)} x {len(names)}, got shape {corr.shape}")
        cov = (sd[:, None] * corr * sd[None, :]).tolist()
    out = {"mode": data["mode"], "names": tuple(names), "mean": [coefs[n] for n in names], "covariance": cov}
    if data.get("params") is not None:
        out["params"] = params_from_dict(data["params"], source=f"{path} params")
    return out


def format_sensitivity(r) -> str:
    which = "refined optimum" if r.refine else "best grid node"
    lines = [f"Sensitivity ({which}), {_header(r.scenario)}: {r.n_plans} plans in {r.elapsed_s:.2f} s",
             "  change                         power       throttle  pitch [rad]  energy [J]  vs baseline"]
    for row in r.rows:
        label = "baseline" if row.mode is None else f"{row.mode} {row.coefficient} {row.change_pct:+g} % (= {row.value:.5g})"
        lines.append(f"  {label:<30} {row.power:<10} {_f(row.thrust, '9.4f')}  {_f(row.pitch_rad, '+11.4f')}  "
                     f"{_f(row.energy_J, '10.1f')}  {_f(row.energy_change_pct, '+9.2f')} %")
    for power in dict.fromkeys(b.power for b in r.bars):
        bars = [b for b in r.bars if b.power == power]
        lines += ["", f"  tornado ({power}): optimal energy vs baseline at the lowest / highest change"]
        for b in bars:
            sides = [f"{pct:+5g} %: {_f(e, '+7.2f')} %" for pct, e in ((b.low_change_pct, b.low_energy_change_pct),
                                                                       (b.high_change_pct, b.high_energy_change_pct))
                     if pct is not None]
            lines.append(f"    {b.rank:2d}. {b.mode} {b.coefficient:<4} {'   '.join(sides)}   swing {_f(b.swing_J, '.1f')} J")
    _warnings(lines, r.warnings)
    _findings(lines, r.findings)
    return "\n".join(lines)


def format_monte_carlo(mc) -> str:
    lines = [(f"Monte Carlo: {mc.n_samples} draws of the {mc.mode} set's {', '.join(mc.names)} (seed {mc.seed}), "
              f"{mc.elapsed_s:.1f} s"),
             "  power       valid  feasible  fitted [J]   mean [J]   std [J]    5 % [J]   50 % [J]   95 % [J]"]
    for s in mc.summary():
        lines.append(f"  {s['power']:<10} {s['n_valid']:5d}  {s['n_feasible']:4d}/{s['n_samples']:<4d}"
                     f"{_f(s['baseline_energy_J'], '10.1f')} "
                     f"{_f(s['energy_mean_J'], '10.1f')} {_f(s['energy_std_J'], '9.2f')} {_f(s['energy_p5_J'], '10.1f')} "
                     f"{_f(s['energy_p50_J'], '10.1f')} {_f(s['energy_p95_J'], '10.1f')}")
    return "\n".join(lines)


def _cmd_sensitivity(args) -> int:
    from model.studies.monte_carlo_study import monte_carlo
    from model.studies.sensitivity import (
        DEFAULT_CHANGES_PCT,
        SEED_COEFFICIENTS,
        all_coefficients,
        parse_coefficient,
        sensitivity_study,
    )

    scenario, params = scenario_from_args(args), params_with_wind(args)
    integ = _integrator(args)
    if args.all_coefficients and args.coefficient:
        raise ValueError("--coefficient: give either --coefficient or --all-coefficients")
    coefs = (all_coefficients() if args.all_coefficients else
             [parse_coefficient(c) for c in args.coefficient] if args.coefficient else SEED_COEFFICIENTS)
    changes = args.change if args.change else DEFAULT_CHANGES_PCT
    fit = load_fit_json(args.monte_carlo) if args.monte_carlo else None
    r = sensitivity_study(scenario, params, coefficients=coefs, changes_pct=changes, refine=not args.grid_optimum,
                          integrator=integ, workers=args.workers, progress=_Progress("sensitivity", "variants", not args.quiet))
    mc = None
    if fit is not None:
        mc = monte_carlo(scenario, fit.pop("params", params), n_samples=args.samples, seed=args.seed, integrator=integ,
                         workers=args.workers, progress=_Progress("monte carlo", "draws", not args.quiet), **fit)
    if not args.quiet:
        print(f"sensitivity: {r.n_plans} plans in {r.elapsed_s:.2f} s"
              + (f"; monte carlo: {mc.n_samples} draws in {mc.elapsed_s:.2f} s" if mc else ""), file=sys.stderr)
    feasible = any(row.energy_J is not None for row in r.rows if row.mode is None)
    if args.json:
        d = r.to_dict()
        if mc is not None:
            d["monte_carlo"] = mc.to_dict()
        print(json.dumps(d, indent=2))
    elif args.csv:
        sys.stdout.write(r.to_frame().to_csv(index=False))
    else:
        print(format_sensitivity(r) + ("\n\n" + format_monte_carlo(mc) if mc is not None else ""))
    if args.html:
        from model.studies.report import figures_for, write_html

        figs = figures_for(r) + (figures_for(mc) if mc is not None else [])
        notes = [f"Physical check {f.code}{f' ({f.mode})' if f.mode else ''}: {f.message}" for f in r.findings]
        print(f"wrote {write_html(args.html, figs, 'Robird: sensitivity of the optimum', notes)}", file=sys.stderr)
    return 0 if feasible else 3


# --------------------------------------------------------------------------------------------------
# mission


def format_mission(m) -> str:
    lines = [f"Mission, {_header(m.scenario)}: battery {m.battery_Wh:.2f} Wh x {m.usable_fraction:g} usable",
             f"  floor m g height = {m.rows[0].floor_J:.1f} J" if m.rows else "  no feasible plan",
             "  power       energy [J]  / floor  / (potential+kinetic)  battery [%]  flights/charge  endurance [min]"]
    for r in m.rows:
        lines.append(f"  {r.power:<10} {r.energy_J:11.1f}  {_f(r.floor_ratio, '7.2f')}  {_f(r.mechanical_ratio, '21.2f')}"
                     f"  {100 * r.battery_fraction:11.3f}  {_f(r.flights_per_charge, '14.0f')}  {_f(r.endurance_min, '15.1f')}")
    if m.rows:
        lines.append(f"  (the battery lasts {m.rows[0].full_throttle_endurance_min:.1f} min at full throttle; "
                     "endurance = flights per charge x flight time)")
    _warnings(lines, m.warnings)
    _findings(lines, m.findings)
    return "\n".join(lines)


def _cmd_mission(args) -> int:
    from model.studies.mission import mission_summary

    scenario, params = scenario_from_args(args), params_with_wind(args)
    m = mission_summary(scenario, params, battery_Wh=args.battery_wh, usable_fraction=args.usable,
                        refine=not args.no_refine, integrator=_integrator(args),
                        progress=_Progress("mission", "plans", not args.quiet))
    return _emit(args, m, format_mission(m), m.to_frame, "Robird: mission energy", bool(m.rows))


# --------------------------------------------------------------------------------------------------
# reach


#: Characters of the text map: the cheapest plan's battery share in tenths of the map's highest, and the kinds.
_REACH_DIGITS = "0123456789"
_REACH_MARKS = {"glide-only": "g", "unreachable": ".", "failed": "x", "cancelled": " "}


def format_reach(r) -> str:
    """The readable report of ``robird study reach``: counts, the cheapest and dearest cells, a text map."""
    import numpy as np

    s = r.scenario
    lines = [f"Reach from A=({s.start_m[0]:g}, {s.start_m[1]:g}) m, initial airspeed {s.airspeed_m_s:g} m/s, "
             f"{s.power} power, {s.grid.n_pitch}x{s.grid.n_thrust} grid, {'refined optimum' if r.refine else 'grid optimum'}: "
             f"{r.x_m.size} x {r.h_m.size} cells over x {r.x_m[0]:g}..{r.x_m[-1]:g} m, altitude {r.h_m[0]:g}..{r.h_m[-1]:g} m "
             f"(cell centres)",
             f"  {r.n_cells} cells in {r.elapsed_s:.1f} s ({r.scheduler}, {r.workers} worker(s), {r.n_tasks} tasks): "
             + ", ".join(f"{n} {k}" for k, n in r.counts().items()),
             f"  battery {r.battery_Wh:.2f} Wh x {r.usable_fraction:g} usable"]
    climb = np.where(r.kind == "climb-glide", r.energy_J, np.nan)
    if np.isfinite(climb).any():
        top = float(np.nanmax(climb))
        j, i = np.unravel_index(int(np.nanargmax(climb)), climb.shape)
        lines.append(f"  dearest cell ({r.x_m[i]:g}, {r.h_m[j]:g}) m: {top:.1f} J, {100 * r.battery_share[j, i]:.2f} % of "
                     f"the battery, throttle {r.thrust[j, i]:.3f}, pitch {r.pitch_rad[j, i]:+.4f} rad")
        lines.append(f"  map (altitude down the rows, x along them): digit d = climb-glide at d/10..(d+1)/10 of "
                     f"{top:.0f} J, g glide-only, . unreachable, x failed")
        for j in range(r.h_m.size - 1, -1, -1):
            row = "".join(_REACH_DIGITS[min(9, int(10 * r.energy_J[j, i] / top))] if r.kind[j, i] == "climb-glide"
                          else _REACH_MARKS.get(str(r.kind[j, i]), "?") for i in range(r.x_m.size))
            lines.append(f"  {r.h_m[j]:8.1f} m |{row}|")
    if r.probability is not None:
        p = r.probability
        lines.append(f"  Monte Carlo: {r.n_valid} valid of {r.n_samples} draws of the {r.monte_carlo['mode']} set's "
                     f"{', '.join(r.monte_carlo['names'])}; cells reached in every draw: {int(np.sum(p >= 1))}, in none: "
                     f"{int(np.sum(p <= 0))}, in between: {int(np.sum((p > 0) & (p < 1)))}")
    failed = [(r.x_m[i], r.h_m[j], r.error[j, i]) for j, i in zip(*np.nonzero(r.kind == "failed"))]
    for x, h, e in failed[:5]:
        lines.append(f"  failed cell ({x:g}, {h:g}) m: {e}")
    if len(failed) > 5:
        lines.append(f"  ... and {len(failed) - 5} more failed cells (--json lists every error)")
    for n in r.notes:
        lines.append(f"  note: {n}")
    lines.append("  --json, --csv or --html for every cell")
    return "\n".join(lines)


def _cmd_reach(args) -> int:
    from model.studies.reach import reach_map

    scenario, params = scenario_from_args(args), params_with_wind(args)
    fit = load_fit_json(args.monte_carlo) if args.monte_carlo else None
    if fit is not None:
        params = fit.pop("params", params)
    if args.reference:
        raise ValueError("--reference: a reach map plans every cell; use the fast integrator")
    r = reach_map(scenario, params, x_range_m=args.x_range, h_range_m=args.h_range, cells=tuple(args.cells),
                  battery_Wh=args.battery_wh, usable_fraction=args.usable, refine=args.refine, monte_carlo=fit,
                  n_samples=args.samples, seed=args.seed, scheduler=args.scheduler, workers=args.workers,
                  progress=_Progress("reach", "cells", not args.quiet))
    n_failed = int((r.kind == "failed").sum())
    if not args.quiet:
        print(f"reach: {r.n_cells} cells in {r.elapsed_s:.2f} s on {r.scheduler}"
              + (f"; {n_failed} cells failed (see their error)" if n_failed else ""), file=sys.stderr)
    return _emit(args, r, format_reach(r), r.to_frame, "Robird: reach map", r.feasible)


def _scheduler_arg(text: str) -> str:
    from model.studies.defaults import REACH_SCHEDULERS

    if text in REACH_SCHEDULERS or "://" in text:
        return text
    raise argparse.ArgumentTypeError(f"expected one of {', '.join(REACH_SCHEDULERS)} or tcp://HOST:PORT, got {text!r}")


def _add_reach_parser(ss) -> None:
    from model.studies.defaults import DEFAULT_BATTERY_WH, DEFAULT_REACH_CELLS, DEFAULT_REACH_SAMPLES, SERIAL_MAX_PLANS

    r = ss.add_parser("reach", help="the cheapest plan from A to every goal cell of the vertical plane (a reach map)",
                      description="For every goal cell (cell centres over --x-range x --h-range) the cheapest plan from "
                      "--start: its kind, energy, throttle, pitch and battery share; with --monte-carlo the probability "
                      "of reaching each cell within the battery. --goal only marks B in the --html figure.")
    add_scenario_options(r)
    r.add_argument("--x-range", nargs=2, type=float, metavar=("LO", "HI"), default=None,
                   help="goal x range [m] (default: 150 m behind A to 450 m ahead)")
    r.add_argument("--h-range", nargs=2, type=float, metavar=("LO", "HI"), default=None,
                   help="goal altitude range [m] (default: the lowest allowed altitude, 0 m, to 80 m above A)")
    r.add_argument("--cells", nargs=2, type=int, metavar=("NX", "NH"), default=list(DEFAULT_REACH_CELLS),
                   help="cells along x and altitude (default %(default)s)")
    r.add_argument("--battery-wh", type=float, default=DEFAULT_BATTERY_WH, metavar="WH",
                   help="battery energy [Wh] (default %(default).2f: a 4S 2200 mAh LiPo, an assumption)")
    r.add_argument("--usable", type=float, default=1.0, metavar="F", help="usable share of the battery (default 1)")
    r.add_argument("--refine", action="store_true", help="each cell's refined optimum (slower) instead of its best grid node")
    r.add_argument("--monte-carlo", metavar="FIT.json", help="also the probability of reaching each cell, from a fitted "
                   "set's uncertainty (the `robird fit --json` output, see the README)")
    r.add_argument("--samples", type=int, default=DEFAULT_REACH_SAMPLES, metavar="N",
                   help="Monte Carlo draws (default %(default)s; each plans every cell)")
    r.add_argument("--seed", type=int, default=0, metavar="S", help="Monte Carlo random seed (default %(default)s)")
    r.add_argument("--scheduler", type=_scheduler_arg, default="auto", metavar="S",
                   help=f"serial, local (a Dask LocalCluster on this machine's cores) or tcp://HOST:PORT (a running "
                   f"Dask cluster); default auto: serial up to {SERIAL_MAX_PLANS} plans, else local. Dask is the "
                   "optional extra `pip install -e .[dask]`")
    r.add_argument("--workers", type=int, default=None, metavar="N", help="worker processes of --scheduler local "
                   "(default: the machine's cores)")
    _add_output_options(r)
    r.set_defaults(func=_cmd_reach)


# --------------------------------------------------------------------------------------------------
# registration


def register(sub) -> None:
    """Add ``robird study`` with its sub-commands to the argparse sub-parsers ``sub``."""
    from model.studies.defaults import DEFAULT_BATTERY_WH, DEFAULT_WORKERS

    p = sub.add_parser("study", help="the seed's studies: energy surface, thrust study, sensitivity, mission; reach maps",
                       description="The seed report's studies (chapter 4.1) on the fast planner. Every study "
                       "computes all three power models (--power has no effect here; --cubic-a2 sets the cubic's "
                       "free coefficient).")
    ss = p.add_subparsers(dest="study", metavar="STUDY", parser_class=type(p))
    ss.required = True

    s = ss.add_parser("surface", help="energy over pitch x throttle for every power model (figs 4.5-4.7)")
    add_scenario_options(s)
    s.add_argument("--refine", action="store_true", help="also find each power model's continuous optimum")
    _add_output_options(s)
    s.set_defaults(func=_cmd_surface)

    t = ss.add_parser("thrust", help="shortest climb and energy per throttle; the seed's shortcut vs the plan (figs 4.8-4.10)")
    add_scenario_options(t)
    t.add_argument("--no-refine", action="store_true", help="compare the shortcut with the best grid node, not the refined optimum")
    _add_output_options(t)
    t.set_defaults(func=_cmd_thrust)

    v = ss.add_parser("sensitivity", help="optimum under coefficient changes (Table 4.3), tornado, Monte Carlo")
    add_scenario_options(v)
    v.add_argument("--coefficient", action="append", metavar="MODE.NAME",
                   help="coefficient to change, e.g. climb.CL1 (repeatable; default climb.CL1 climb.Cd1 glide.CL2)")
    v.add_argument("--all-coefficients", action="store_true", help="change every coefficient of both sets")
    v.add_argument("--change", action="append", type=float, metavar="PCT",
                   help="change in percent, e.g. 30 or -30 (repeatable; default +30 and -30)")
    v.add_argument("--grid-optimum", action="store_true",
                   help="report the best grid node (one plan per variant) instead of the refined optimum")
    v.add_argument("--monte-carlo", metavar="FIT.json",
                   help="also spread the plan under a fitted set's covariance (see the README)")
    v.add_argument("--samples", type=int, default=200, metavar="N", help="Monte Carlo draws (default %(default)s)")
    v.add_argument("--seed", type=int, default=0, metavar="S", help="Monte Carlo random seed (default %(default)s)")
    v.add_argument("--workers", type=int, default=DEFAULT_WORKERS, metavar="N",
                   help="threads planning side by side (default %(default)s; see the README)")
    _add_output_options(v)
    v.set_defaults(func=_cmd_sensitivity)

    m = ss.add_parser("mission", help="the best plan's energy against m g height and a battery")
    add_scenario_options(m)
    m.add_argument("--battery-wh", type=float, default=DEFAULT_BATTERY_WH, metavar="WH",
                   help="battery energy [Wh] (default %(default).2f: a 4S 2200 mAh LiPo, an assumption)")
    m.add_argument("--usable", type=float, default=1.0, metavar="F", help="usable share of the battery (default 1)")
    m.add_argument("--no-refine", action="store_true", help="use the best grid node, not the refined optimum")
    _add_output_options(m)
    m.set_defaults(func=_cmd_mission)

    _add_reach_parser(ss)
