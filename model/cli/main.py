"""The ``robird`` command (also ``python -m model``): parse, call the model, print.

Bad input ends with one line on stderr and a non-zero exit status, never a traceback:
argparse usage errors exit 2, invalid values (``ValueError`` from the model) exit 1.

Sub-commands: ``params``, ``plan``, ``simulate`` (this module), ``inspect`` and ``fit`` (flight logs),
``study`` (sensitivity and thrust studies), and any registered through the ``robird.commands`` entry
point group (the dashboard registers ``robird dashboard`` that way, so model/ never imports it).
"""

from __future__ import annotations

import argparse
import gc
import re
import sys
from typing import Callable, Sequence

from model.cli.options import CliError

__all__ = ["main", "run", "build_parser", "CliError"]


# What argparse takes for a negative number rather than an option: its own pattern misses exponents
# and so refused ``--goal 300 -1e6`` as a missing argument; -inf and -nan reach the model's checks.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

#: Longest error line printed [characters]; the model caps what it quotes, this caps the rest.
MAX_MESSAGE_CHARS = 500


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) so scripts see a single clear line."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {_one_line(message)}\n")


def _one_line(message: str) -> str:
    """The first line of ``message``, cut to :data:`MAX_MESSAGE_CHARS`."""
    line = message.strip().splitlines()[0] if message.strip() else ""
    return line if len(line) <= MAX_MESSAGE_CHARS else line[:MAX_MESSAGE_CHARS - 3] + "..."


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
        msg = _one_line(str(exc)) or type(exc).__name__
        print(f"robird {args.command}: error: {msg}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("robird: interrupted", file=sys.stderr)
        return 130


#: Collections of the middle generation between two full ones while ``robird`` runs; Python's default is 10.
FULL_COLLECTION_EVERY = 100


def run() -> int:
    """The ``robird`` process (the console script and ``python -m model``): :func:`main`, with Python's
    garbage collector set for a process that is mostly start-up.

    Most objects of a command's process are made by its imports (numba's typing and lowering tables above
    all) and live until it ends, and every full collection traverses them all again: two during numba's
    start-up and one when the interpreter exits. So a full collection waits for 100 collections of the
    middle generation instead of 10 (cyclic garbage still goes, only later: a long ``robird dashboard``
    collects in full about every 700,000 net allocations of container objects instead of every 70,000),
    and what is left is frozen before the interpreter exits, whose final collection then skips it (the
    process's memory goes back to the system anyway). The seed set's 61 x 41 surface process takes a
    sixth less (``benchmarks/bench_startup.py``). :func:`main` itself, as tests call it in-process, keeps
    the collector as it finds it.
    """
    young, middle, _ = gc.get_threshold()
    gc.set_threshold(young, middle, FULL_COLLECTION_EVERY)
    try:
        return main()
    finally:
        gc.freeze()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(run())
