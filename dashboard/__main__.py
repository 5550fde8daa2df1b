"""``python -m dashboard``: the same as ``robird dashboard``."""

import argparse
import sys

from dashboard.cli import add_arguments, run


class _Parser(argparse.ArgumentParser):
    """One-line usage errors (no usage dump), as ``robird`` gives."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv=None) -> int:
    p = _Parser(prog="python -m dashboard", description="Start the Robird dashboard and print its URL.")
    add_arguments(p)
    args = p.parse_args(argv)
    try:
        return run(args)
    except (ValueError, OSError) as exc:
        print(f"dashboard: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
