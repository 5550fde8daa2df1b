"""``robird params``: print, list and check parameter sets."""

from __future__ import annotations

import argparse
import json
import sys

from model.cli.options import CliError, add_params_options, params_from_args
from model.flight.params import dump_params
from model.flight.power import POWER_KINDS
from model.flight.presets import DEFAULT_PRESET, preset_names

__all__ = ["register", "format_findings", "EXIT_FINDINGS"]

#: Exit status of ``robird params --check`` when a check finds something.
EXIT_FINDINGS = 4


def format_findings(findings, indent: str = "  ") -> list[str]:
    """One readable line per finding: ``code (mode): message``."""
    return [f"{indent}{f.code}{f' ({f.mode})' if f.mode else ''}: {f.message}" for f in findings]


def _cmd_check(args: argparse.Namespace) -> int:
    from model.flight.checks import check_params
    from model.flight.power import make_power_model
    from model.planning.scenario import Scenario

    params = params_from_args(args)
    power = args.power or ("cubic" if args.cubic_a2 is not None else None)
    model = None if power is None else make_power_model(power, cubic_a2_W=0.0 if args.cubic_a2 is None else args.cubic_a2)
    findings = check_params(params, model, entry_airspeed_m_s=Scenario().airspeed_m_s)
    if args.json:
        print(json.dumps({"ok": not findings, "findings": [f.to_dict() for f in findings]}, indent=2))
    else:
        name = args.params or args.preset or DEFAULT_PRESET
        what = name + ("" if model is None else f" with {model.describe()}")
        if findings:
            print(f"{what}: {len(findings)} finding{'s' if len(findings) > 1 else ''}")
            print("\n".join(format_findings(findings)))
        else:
            print(f"{what}: passes the physical checks (drag along the airspeed, lift slope, induced drag, thrust, "
                  "glide ratio, steady states" + (", power" if model is not None else "") + ")")
    return EXIT_FINDINGS if findings else 0


def _cmd_params(args: argparse.Namespace) -> int:
    if args.check:
        if args.list or args.dump:
            raise CliError("--check: give --check alone (not with --list or --dump)")
        return _cmd_check(args)
    if args.power is not None or args.cubic_a2 is not None or args.json:
        raise CliError("--power, --cubic-a2 and --json go with --check")
    if args.list:
        for name in preset_names():
            print(name)
        return 0
    params = params_from_args(args)
    # --dump (or no flag): print the parameters in the JSON form every --params accepts
    sys.stdout.write(dump_params(params))
    return 0


def register(sub) -> None:
    p = sub.add_parser("params", help="print, list or check parameter sets (the --params format)")
    p.add_argument("--dump", action="store_true", help="print the parameters (the default action)")
    p.add_argument("--list", action="store_true", help="list the named presets")
    p.add_argument("--check", action="store_true",
                   help=f"run the physical checks; exit 0 when the set passes, {EXIT_FINDINGS} when not")
    p.add_argument("--power", choices=POWER_KINDS, default=None, help="with --check: also check this power model")
    p.add_argument("--cubic-a2", type=float, default=None, metavar="W",
                   help="with --check: the cubic power model's free t^2 coefficient [W] (implies --power cubic)")
    p.add_argument("--json", action="store_true", help='with --check: print {"ok": bool, "findings": [...]}')
    add_params_options(p)
    p.set_defaults(func=_cmd_params)
