"""``robird dashboard``: the sub-command the model's CLI loads through the ``robird.commands`` entry point.

Where to listen is checked before viser starts (it reports a bad port or host only from its server
thread, and then keeps a process with no listener): the port must lie in 0..65535, the host must be
non-empty, resolvable and an address of this machine. Listening beyond loopback prints a warning:
the dashboard has no authentication.
"""

from __future__ import annotations

import argparse
import ipaddress
import socket
import sys

__all__ = ["register", "add_arguments", "run", "port_number", "check_host"]


def port_number(text: str) -> int:
    """argparse type of ``--port``: an integer in 0..65535 (0 picks a free port)."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {text[:40]!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {port}")
    return port


def check_host(host: str) -> tuple[str, bool]:
    """``--host`` checked: (host, whether it reaches beyond this machine). ValueError names it."""
    if not isinstance(host, str) or not host.strip():
        raise ValueError("--host: empty; use 127.0.0.1 (this machine only) or 0.0.0.0 (every interface)")
    host = host.strip()
    if len(host) > 253:
        raise ValueError("--host: longer than a host name can be")
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError, OSError) as exc:
        raise ValueError(f"--host {host[:60]}: cannot be resolved ({exc})") from None
    family, _, _, _, addr = infos[0]
    try:  # viser would fail in its server thread and leave a process with no listener
        with socket.socket(family, socket.SOCK_STREAM) as s:
            s.bind((addr[0], 0))
    except OSError as exc:
        raise ValueError(f"--host {host[:60]}: not an address of this machine ({exc.strerror or exc})") from None
    try:
        beyond = not all(ipaddress.ip_address(i[4][0].split("%")[0]).is_loopback for i in infos)
    except ValueError:
        beyond = True
    return host, beyond


def add_arguments(p: argparse.ArgumentParser) -> None:
    from dashboard.app import DEFAULT_HOST, DEFAULT_PORT

    p.add_argument("--host", default=DEFAULT_HOST,
                   help="interface to listen on (default %(default)s, this machine only; 0.0.0.0 for every interface)")
    p.add_argument("--port", type=port_number, default=DEFAULT_PORT,
                   help="port 0..65535 (default %(default)s; the next free one if busy; 0 for any free port)")
    p.add_argument("--params", metavar="FILE", help="start with these parameters (the `robird params --dump` JSON)")
    p.add_argument("--log", metavar="CSV", action="append", default=None,
                   help="flight log(s) to overlay (repeatable; default: a shipped sample log from sample_logs/)")
    p.add_argument("--no-log", action="store_true", help="start without a flight log")


def run(args: argparse.Namespace) -> int:
    from dashboard.app import serve

    host, beyond = check_host(args.host)
    if beyond:
        print(f"warning: listening on {host}, beyond this machine: anyone who can reach it can use the dashboard "
              "(it has no authentication)", file=sys.stderr, flush=True)
    logs = [] if args.no_log else args.log
    return serve(host=host, port=args.port, params_path=args.params, log_paths=logs)


def register(sub) -> None:
    """Add ``dashboard`` to the argparse sub-parsers ``sub`` of ``robird``."""
    p = sub.add_parser("dashboard", help="start the web dashboard (plans live in the browser)",
                       description="Start the Robird dashboard, a viser web app, and print its URL.")
    add_arguments(p)
    p.set_defaults(func=run)
