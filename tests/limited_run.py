"""``robird`` under resource limits, for the fuzz suite and the hardening regression tests.

A worker process, started with an address-space limit (``RLIMIT_AS``) and a CPU-time limit, runs
one command line after another in-process (``model.cli.main.main``), so a case costs the command
and not a Python start-up. Each case comes back as an :class:`Outcome`: exit status, stderr, wall
time, and ``crash`` when the worker died of a signal, exceeded the time given to a case, or an
exception escaped ``main`` (a MemoryError under the limit included). The worker is replaced after a
crash, so one bad case does not hide the next.
"""

from __future__ import annotations

import json
import os
import resource
import select
import subprocess
import sys
import time
from pathlib import Path
from typing import NamedTuple, Sequence

ROOT = Path(__file__).resolve().parents[1]

#: Address space of the worker [bytes]: a worker that has planned and read logs maps about 0.55 GB.
MEMORY_LIMIT_BYTES = 2 << 30
#: CPU time of one worker [s] (its whole life; a worker is restarted after a crash).
CPU_LIMIT_S = 900
#: Wall time one case may take [s], generous for two shared cores; cases take milliseconds to seconds.
CASE_TIMEOUT_S = 60.0
#: Longest error line: ``robird COMMAND: error: `` and the CLI's 500-character cap.
MAX_ERROR_CHARS = 540


class Outcome(NamedTuple):
    """One case: exit status (None after a crash), stderr, characters on stdout, wall time, crash."""

    code: int | None
    stderr: str
    stdout_chars: int
    wall_s: float
    crash: str | None


def _limit() -> None:  # runs in the child before exec
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, MEMORY_LIMIT_BYTES))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT_S, CPU_LIMIT_S + 5))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


_SERVE = r"""
import contextlib, io, json, sys, time, traceback, warnings
from model.cli.main import main
warnings.simplefilter("always")  # every warning of every case reaches its stderr, as in a fresh process
out = sys.stdout
for line in sys.stdin:
    argv = json.loads(line)
    err, res = io.StringIO(), io.StringIO()
    crash, code = None, None
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(res), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:
        crash = traceback.format_exc(limit=-8)
    out.write(json.dumps({"code": code, "stderr": err.getvalue(), "stdout_chars": len(res.getvalue()),
                          "wall_s": time.perf_counter() - t0, "crash": crash}) + "\n")
    out.flush()
"""


class LimitedRobird:
    """Runs ``robird ARGV...`` cases in a resource-limited worker; :meth:`close` ends it."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None

    def _start(self) -> subprocess.Popen:
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        return subprocess.Popen([sys.executable, "-c", _SERVE], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env, preexec_fn=_limit)

    def run(self, *argv: str, timeout_s: float = CASE_TIMEOUT_S) -> Outcome:
        if self._proc is None or self._proc.poll() is not None:
            self._proc = self._start()
        proc = self._proc
        t0 = time.perf_counter()
        proc.stdin.write(json.dumps([str(a) for a in argv]) + "\n")
        proc.stdin.flush()
        ready, _, _ = select.select([proc.stdout], [], [], timeout_s + 30.0)  # + the worker's start-up
        line = proc.stdout.readline() if ready else ""
        if line:
            d = json.loads(line)
            return Outcome(d["code"], d["stderr"], d["stdout_chars"], d["wall_s"], d["crash"])
        wall = time.perf_counter() - t0
        if not ready:
            proc.kill()
            why = f"no answer within {timeout_s + 30.0:.0f} s"
        else:
            rc = proc.wait(timeout=10)
            why = f"worker died: {'signal ' + str(-rc) if rc < 0 else 'exit ' + str(rc)}; {proc.stderr.read()[-2000:]}"
        self._proc = None
        return Outcome(None, "", 0, wall, why)

    def close(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            self._proc.stdin.close()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
        self._proc = None


def check_refusal_or_success(o: Outcome, names: Sequence[str], case: object, ok_codes: Sequence[int] = (0, 3)) -> None:
    """The contract for any input: no crash, within time; success, or one capped line naming one of ``names``.

    ``ok_codes`` are the statuses of a run that did its job (3: no feasible plan, or a fit that did
    not converge). Warnings and tracebacks on stderr fail either way.
    """
    assert o.crash is None, f"{case!r}: {o.crash}"
    assert o.wall_s < CASE_TIMEOUT_S, f"{case!r}: took {o.wall_s:.1f} s"
    assert "Traceback" not in o.stderr and "Warning" not in o.stderr, f"{case!r}: {o.stderr[-2000:]}"
    if o.code in ok_codes:
        return
    assert o.code in (1, 2), f"{case!r}: exit {o.code}"
    lines = o.stderr.splitlines()
    assert len(lines) == 1, f"{case!r}: {len(lines)} lines on stderr: {o.stderr[:2000]!r}"
    assert len(lines[0]) <= MAX_ERROR_CHARS, f"{case!r}: {len(lines[0])} characters: {lines[0][:200]!r}..."
    assert any(n in lines[0] for n in names), f"{case!r}: names none of {list(names)}: {lines[0]!r}"
