"""Whole-process speed of ``robird``: start-up and the first plan, as ratios to plain Python imports.

    python benchmarks/bench_startup.py                 # 7 rounds of every command
    python benchmarks/bench_startup.py --repeats 11 --importtime
    python benchmarks/bench_startup.py --reference     # also the 61 x 41 surface against the reference planner
    python benchmarks/bench_startup.py --only surface --reference --preset seed-2018 --pitch-range -0.4 0.4
    python benchmarks/bench_startup.py --before DIR    # also each robird command of another source tree

A user or a script meets ``robird`` as a whole process, so this times whole processes: each command
is run ``--repeats`` times, the commands interleaved round by round (a machine shared with other jobs
then slows every command alike), and the median wall time of each is compared with two baselines
measured in the same rounds: ``python -c "import numpy"`` and ``python -c "import numpy,
scipy.integrate"``. The targets (issue 12): ``robird --help`` and usage errors within the first
baseline, ``robird plan`` on the default grid within twice the second.

``--importtime`` adds, for each ``robird`` command, the heaviest imports of one run by ``python -X
importtime`` (cumulative microseconds). ``--reference`` times the reference planner (``solve_ivp``, the
seed's method) per candidate on a 7 x 5 sample of the surface's ranges in this process and reports how many of its candidates
fit into the time of the whole 61 x 41 surface process, per candidate; ``--preset`` and ``--pitch-range``
set both the surface's and the reference's (issue 12's figure is on the seed's set and grid range). ``--before DIR`` adds, for every
``robird`` command, the same command run as ``python -m model`` in another source tree (an export of an
earlier commit, say ``git archive COMMIT | tar -x -C DIR``), timed in the same rounds.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _robird() -> list[str]:
    """The installed ``robird`` script next to this interpreter, else ``python -m model``."""
    script = Path(sys.executable).with_name("robird")
    if script.exists():
        return [str(script)]
    found = shutil.which("robird")
    return [found] if found else [sys.executable, "-m", "model"]


def commands(surface_args: tuple[str, ...] = ()) -> dict[str, list[str]]:
    """Label -> argv of every process timed; the first two are the baselines.

    ``surface_args`` are added to the surface's command (a preset, a pitch range).
    """
    py, rb = sys.executable, _robird()
    surface = " ".join(("robird study surface --pitches 61 --thrusts 41", *surface_args, "--json"))
    return {
        "python -c 'import numpy'": [py, "-c", "import numpy"],
        "python -c 'import numpy, scipy.integrate'": [py, "-c", "import numpy, scipy.integrate"],
        "robird --help": rb + ["--help"],
        "robird plan --speed x (usage error)": rb + ["plan", "--speed", "x"],
        "robird study reach --help": rb + ["study", "reach", "--help"],
        "robird plan --json (default grid)": rb + ["plan", "--json"],
        "robird plan --preset calibrated --json": rb + ["plan", "--preset", "calibrated", "--json"],
        surface: rb + ["study", "surface", "--pitches", "61", "--thrusts", "41", *surface_args, "--json", "--quiet"],
        "robird study reach --cells 10 10 --json": rb + ["study", "reach", "--cells", "10", "10", "--json", "--quiet"],
    }


def _run(argv: list[str], cwd: Path = ROOT) -> float:
    t = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=cwd, env=_env(), check=False)
    return time.perf_counter() - t


def _cwd(label: str, before: Path | None) -> Path:
    return before if before is not None and label.startswith("before: ") else ROOT


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONPROFILEIMPORTTIME", None)
    return env


def heaviest_imports(argv: list[str], top: int = 8) -> list[tuple[str, float]]:
    """The ``top`` top-level imports of one run with the largest cumulative time [s]."""
    if argv[0] != sys.executable:
        argv = [sys.executable, "-X", "importtime", "-m", "model", *argv[1:]]
    else:
        argv = [sys.executable, "-X", "importtime", *argv[1:]]
    err = subprocess.run(argv, capture_output=True, text=True, cwd=ROOT, env=_env(), check=False).stderr
    rows = []
    for line in err.splitlines():
        if not line.startswith("import time:") or "|" not in line or "cumulative" in line:
            continue
        _, cum, name = line[len("import time:"):].split("|")
        if not name.startswith(" ") or name.startswith("  "):  # top level only: one space before the name
            continue
        rows.append((name.strip(), int(cum) * 1e-6))
    return sorted(rows, key=lambda r: -r[1])[:top]


def reference_seconds_per_candidate(n_pitch: int = 7, n_thrust: int = 5, preset: str | None = None,
                                    pitch_range: tuple[float, float] | None = None) -> float:
    """The reference planner's time per candidate on the surface's own ranges, sampled coarsely [s].

    The surface's 2501 candidates would take the reference minutes, so it plans a 7 x 5 grid over the
    same pitch and throttle ranges (default scenario; the surface's preset and pitch range, default
    the defaults): a sample of the same mix of candidates (stalled, never high enough, feasible), not
    only the cheap ones at the edges.
    """
    sys.path.insert(0, str(ROOT))
    from model.flight.presets import DEFAULT_PRESET, get_preset
    from model.planning.planner import Grid, Scenario, plan

    full = Grid()
    scenario = Scenario(grid=Grid(n_pitch=n_pitch, pitch_range_rad=pitch_range or full.pitch_range_rad, n_thrust=n_thrust,
                                  thrust_range=full.thrust_range))
    params = get_preset(preset or DEFAULT_PRESET)
    t = time.perf_counter()
    plan(scenario, params, integrator="reference", refine=False, trajectories=False)
    return (time.perf_counter() - t) / (n_pitch * n_thrust)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=7, help="rounds (default %(default)s)")
    ap.add_argument("--only", action="append", metavar="TEXT", help="time only the commands whose label contains TEXT "
                    "(repeatable; the baselines always run)")
    ap.add_argument("--importtime", action="store_true", help="also list the heaviest imports of each robird command")
    ap.add_argument("--reference", action="store_true", help="also time the reference planner per candidate (~20 s)")
    ap.add_argument("--before", metavar="DIR", type=Path, help="also time each robird command in this source tree")
    ap.add_argument("--preset", help="the surface's and the reference's preset (default: the default preset)")
    ap.add_argument("--pitch-range", nargs=2, type=float, metavar=("LO", "HI"),
                    help="the surface's and the reference's pitch range [rad] (default: the default grid's)")
    ap.add_argument("--json", action="store_true", help="print the medians as JSON")
    args = ap.parse_args()
    surface_args = ((("--preset", args.preset) if args.preset else ())
                    + (("--pitch-range", *(repr(v) for v in args.pitch_range)) if args.pitch_range else ()))
    cmds = commands(surface_args)
    labels = list(cmds)
    if args.only:
        labels = labels[:2] + [k for k in labels[2:] if any(t in k for t in args.only)]
    if args.before is not None:
        for label in labels[2:]:
            if "reach" not in label:  # the earlier tree has no reach command
                cmds[f"before: {label}"] = [sys.executable, "-m", "model", *cmds[label][len(_robird()):]]
        labels = labels[:2] + [x for k in labels[2:] for x in (f"before: {k}", k) if x in cmds]
    for label in labels:  # once untimed: compiled kernels and bytecode on disk, files in the page cache
        _run(cmds[label], _cwd(label, args.before))
    times: dict[str, list[float]] = {k: [] for k in labels}
    for _ in range(args.repeats):
        for label in labels:
            times[label].append(_run(cmds[label], _cwd(label, args.before)))
    med = {k: statistics.median(v) for k, v in times.items()}
    b1, b2 = med[labels[0]], med[labels[1]]
    print(f"whole processes, median of {args.repeats} interleaved rounds ({os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f})")
    print(f"  {'command':<58} {'median':>9} {'/ numpy':>8} {'/ numpy+scipy.integrate':>24}")
    for label in labels:
        print(f"  {label:<58} {med[label]:8.3f}s {med[label] / b1:7.2f}x {med[label] / b2:23.2f}x")
    out = {"repeats": args.repeats, "median_s": med, "ratio_numpy": {k: v / b1 for k, v in med.items()},
           "ratio_numpy_scipy_integrate": {k: v / b2 for k, v in med.items()}}
    if args.reference:
        ref = reference_seconds_per_candidate(preset=args.preset,
                                              pitch_range=tuple(args.pitch_range) if args.pitch_range else None)
        for surf in (k for k in labels if "surface" in k):  # this tree's, and the --before tree's
            per = med[surf] / (61 * 41)
            which = "the before tree's surface process" if surf.startswith("before: ") else "the surface process"
            print(f"  reference planner: {ref:.3f} s per candidate; {which}: {per * 1e3:.3f} ms per candidate, "
                  f"{ref / per:.0f} x the reference")
            key = "before_surface_process_vs_reference" if surf.startswith("before: ") else "surface_process_vs_reference"
            out["reference_s_per_candidate"] = ref
            out[key] = ref / per
    if args.importtime:
        for label in [k for k in labels[2:] if not k.startswith("before: ")]:
            rows = heaviest_imports(cmds[label])
            print(f"  heaviest imports of `{label}`: " + ", ".join(f"{n} {s * 1e3:.0f} ms" for n, s in rows))
    if args.json:
        print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
