"""The ``robird`` command (also ``python -m model``): parse, call the model, print.

Bad input ends with one line on stderr and a non-zero exit status, never a traceback:
argparse usage errors exit 2, invalid values (``ValueError`` from the model) exit 1.

Sub-commands: ``params``, ``plan``, ``simulate`` (this module), ``inspect`` and ``fit`` (flight logs),
``study`` (sensitivity and thrust studies), and any registered through the ``robird.commands`` entry
point group (the dashboard registers ``robird dashboard`` that way, so model/ never imports it).
"""

from __future__ import annotations

import argparse
import sys
from typing import Callable, Sequence

from model.cli.options import CliError

__all__ = ["main", "build_parser", "CliError"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) so scripts see a single clear line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


# --------------------------------------------------------------------------------------------------
# registration

#: The modules whose ``register(sub)`` adds the model's sub-commands, one module per command family.
COMMAND_MODULES = ("model.cli.params", "model.cli.plan", "model.cli.simulate", "model.cli.logs", "model.cli.studies")


def _model_registrars() -> list[Callable]:
    import importlib

    return [importlib.import_module(name).register for name in COMMAND_MODULES]


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; plugins are imported only when ``argv`` names them (all of them when ``argv`` is None)."""
    parser = _Parser(prog="robird", description="Energy-efficient climb-glide planning for the Robird ornithopter.")
    parser.add_argument("--version", action="version", version="robird-planner 0.1.0")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for reg in _model_registrars():
        reg(sub)
    words = [a for a in (argv or []) if not a.startswith("-")]
    wanted = None if argv is None else (words[0] if words else "")
    if wanted and wanted in sub.choices:
        return parser  # one of the model's commands: no plugin needed (scanning the installed packages takes 50-150 ms)
    from importlib.metadata import entry_points

    for ep in entry_points(group="robird.commands"):
        if wanted is not None and ep.name != wanted:
            # keep `robird plan` and `robird -h` from importing the dashboard's GUI stack; `robird -h` lists it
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
