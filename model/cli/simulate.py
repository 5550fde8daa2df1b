"""``robird simulate``: one mode flown at a held pitch and throttle, as a table, CSV or JSON."""

from __future__ import annotations

import argparse
import json
import sys

from model.cli.options import CliError, add_params_options, params_with_wind

__all__ = ["register"]

_SIM_COLUMNS = ("t_s", "x_m", "h_m", "vx_m_s", "vh_m_s", "u_b_m_s", "w_b_m_s", "alpha_rad", "airspeed_m_s")


def _cmd_simulate(args: argparse.Namespace) -> int:
    import numpy as np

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


def register(sub) -> None:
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
