"""``robird params``: print, list and (later) check parameter sets."""

from __future__ import annotations

import argparse
import sys

from model.cli.options import add_params_options, params_from_args
from model.flight.params import dump_params
from model.flight.presets import preset_names

__all__ = ["register"]


def _cmd_params(args: argparse.Namespace) -> int:
    if args.list:
        for name in preset_names():
            print(name)
        return 0
    params = params_from_args(args)
    # --dump (or no flag): print the parameters in the JSON form every --params accepts
    sys.stdout.write(dump_params(params))
    return 0


def register(sub) -> None:
    p = sub.add_parser("params", help="print parameters as JSON (the --params format)")
    p.add_argument("--dump", action="store_true", help="print the parameters (the default action)")
    p.add_argument("--list", action="store_true", help="list the named presets")
    add_params_options(p)
    p.set_defaults(func=_cmd_params)
