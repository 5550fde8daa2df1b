"""Run a study's independent tasks in this process or on Dask (``dask.distributed``), in order of the input.

A study cuts its work into tasks (a reach map: a block of goal cells) and hands them here with a
module-level function that runs one task. :func:`run_tasks` runs them

* ``serial``: one after the other in this process;
* ``local``: on a ``LocalCluster`` of worker processes on this machine (one thread each: the
  planner's numpy steady-flight searches hold the GIL);
* ``tcp://HOST:PORT``: on an existing Dask cluster (its workers need this package installed, the same
  version);

and returns every task's result or error in the order given, so a study's result does not depend on
where its tasks ran. A task that raises is recorded with its error (``"TypeName: message"``), not lost;
``progress(done, total)`` follows the finished work (in ``sizes`` units, default one per task) and
``should_stop()``, asked between tasks, cancels what has not run yet.

Dask is an optional extra (``pip install -e .[dask]``); importing this module needs none of it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["DASK_HINT", "TaskOutcome", "SweepResult", "check_scheduler", "dask_available", "run_tasks"]

#: How to get Dask, for the error message of ``local`` and cluster addresses without it.
DASK_HINT = "install it with `pip install -e .[dask]` (or `pip install distributed`)"


@dataclass
class TaskOutcome:
    """One task's result, or why it has none.

    Attributes
    ----------
    result : Any
        What the task function returned (None when it failed or did not run).
    error : str or None
        ``"TypeName: message"`` of the exception the task raised (or of a lost worker).
    ran : bool
        False when the sweep was stopped before the task finished.
    """

    result: Any = None
    error: str | None = None
    ran: bool = False


@dataclass
class SweepResult:
    """Every task's outcome, in the order of the tasks given, and where they ran.

    Attributes
    ----------
    outcomes : list of TaskOutcome
    scheduler : str
        'serial', 'local' or the cluster's address.
    workers : int
        Worker processes that ran the tasks (1 for serial).
    cancelled : bool
        ``should_stop()`` answered True before every task had finished.
    """

    outcomes: list[TaskOutcome] = field(default_factory=list)
    scheduler: str = "serial"
    workers: int = 1
    cancelled: bool = False


def dask_available() -> bool:
    """Whether ``dask.distributed`` can be imported."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def check_scheduler(scheduler: str) -> str:
    """'serial', 'local' or a ``tcp://HOST:PORT`` address, checked; ValueError naming ``scheduler`` otherwise."""
    if not isinstance(scheduler, str):
        raise ValueError(f"scheduler: expected 'serial', 'local' or tcp://HOST:PORT, got {scheduler!r}")
    if scheduler in ("serial", "local"):
        return scheduler
    if scheduler.startswith(("tcp://", "tls://", "ws://", "wss://", "inproc://")):
        rest = scheduler.split("://", 1)[1]
        if rest:
            return scheduler
    raise ValueError(f"scheduler: expected 'serial', 'local' or tcp://HOST:PORT, got {scheduler!r}")


def _error_text(exc: BaseException) -> str:
    msg = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


def run_tasks(
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    scheduler: str = "serial",
    workers: int | None = None,
    sizes: Sequence[int] | None = None,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> SweepResult:
    """Run ``fn(task)`` for every task, serially or on Dask; outcomes in the order of ``tasks``.

    Parameters
    ----------
    fn : callable
        A module-level function (Dask pickles it by name) taking one task.
    tasks : sequence
        Picklable task descriptions.
    scheduler : str
        'serial', 'local' (a ``LocalCluster`` of ``workers`` processes) or a cluster address.
    workers : int, optional
        Worker processes of a local cluster (default: this machine's cores).
    sizes : sequence of int, optional
        Units of work of each task for ``progress`` (cells of a reach map); default 1 each.
    progress : callable(done, total), optional
        Called at the start and after each finished task.
    should_stop : callable() -> bool, optional
        Asked before each task (serial) or after each finished one (Dask); True cancels the rest.

    Returns
    -------
    SweepResult
    """
    scheduler = check_scheduler(scheduler)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers: must be an integer >= 1, got {workers!r}")
    sizes = [1] * len(tasks) if sizes is None else [int(s) for s in sizes]
    if len(sizes) != len(tasks):
        raise ValueError(f"sizes: expected one per task ({len(tasks)}), got {len(sizes)}")
    total = sum(sizes)
    out = SweepResult(outcomes=[TaskOutcome() for _ in tasks], scheduler=scheduler)
    if progress:
        progress(0, total)
    if scheduler == "serial":
        done = 0
        for i, task in enumerate(tasks):
            if should_stop is not None and should_stop():
                out.cancelled = True
                break
            try:
                out.outcomes[i] = TaskOutcome(result=fn(task), ran=True)
            except Exception as exc:  # a failed task is recorded with its error, the others go on
                out.outcomes[i] = TaskOutcome(error=_error_text(exc), ran=True)
            done += sizes[i]
            if progress:
                progress(done, total)
        return out
    return _run_on_dask(fn, tasks, scheduler, workers, sizes, total, progress, should_stop, out)


def _client(scheduler: str, workers: int | None):
    """A Dask client (and the local cluster it owns, or None) for ``scheduler``."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError(f"scheduler {scheduler!r}: needs Dask (dask.distributed), which is not installed; "
                         f"{DASK_HINT}, or use --scheduler serial") from None
    if scheduler == "local":
        n = workers or os.cpu_count() or 1
        # one thread per worker: the numpy steady-flight searches hold the GIL; no web dashboard port
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=50)
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"scheduler {scheduler!r}: cannot connect ({_error_text(exc)})") from None


def _run_on_dask(fn, tasks, scheduler, workers, sizes, total, progress, should_stop, out: SweepResult) -> SweepResult:
    client, cluster = _client(scheduler, workers)  # first: it explains a missing Dask
    from distributed import as_completed

    try:
        out.workers = max(1, len(client.scheduler_info().get("workers", {})))
        futures = client.map(fn, list(tasks), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        done = 0
        pending = set(range(len(futures)))
        for fut in as_completed(futures):
            i = index[fut.key]
            pending.discard(i)
            if fut.status == "finished":
                out.outcomes[i] = TaskOutcome(result=fut.result(), ran=True)
            else:  # the task raised, or its worker was lost: record why
                exc = fut.exception()
                out.outcomes[i] = TaskOutcome(error=_error_text(exc) if exc is not None else fut.status, ran=True)
            done += sizes[i]
            if progress:
                progress(done, total)
            if pending and should_stop is not None and should_stop():
                client.cancel([futures[j] for j in pending])
                out.cancelled = True
                break
        return out
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
