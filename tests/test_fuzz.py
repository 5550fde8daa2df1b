"""Fuzzing ``robird`` with generated logs, parameter files and command lines (hypothesis).

Whatever the input, the command either does its job or refuses it with one line on stderr that is
at most :data:`limited_run.MAX_ERROR_CHARS` long and names the file or the argument at fault; it
never prints a traceback or a warning, never dies of a signal, and stays within the worker's
memory limit (``RLIMIT_AS``, 2 GiB) and the time given to a case (see ``limited_run.py``).

The cases are derandomized, so CI runs the same ones every time, in about 20-30 s on two shared
cores. For a longer, random search: ``ROBIRD_FUZZ_EXAMPLES=2000 ROBIRD_FUZZ_RANDOM=1 pytest
tests/test_fuzz.py``.
"""

from __future__ import annotations

import json
import os
import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from limited_run import check_refusal_or_success
from model.flight.params import BOUNDS, Params, params_to_dict

_SCALE = int(os.environ.get("ROBIRD_FUZZ_EXAMPLES", "0"))


def _settings(examples: int):
    return settings(max_examples=_SCALE or examples, deadline=None, database=None,
                    derandomize=not os.environ.get("ROBIRD_FUZZ_RANDOM"),
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                           HealthCheck.data_too_large])


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


# --------------------------------------------------------------------------------------------------
# pieces

# what a shell can pass: no NUL, no lone surrogates
_TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12)

_NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-1e3, max_value=1e3).map(lambda v: f"{v:g}"),
    st.integers(-10**6, 10**6).map(str),
    st.sampled_from(["-1e6", "1e308", "-1e308", "1e-320", "5e-324", "-0", "0", "nan", "-nan", "inf", "-inf",
                     "1e400", "9" * 400, "-.5", "1_000", "0x10", "", " ", "1e", "--json", "-h"]),
    _TEXT,
)

_KNOWN_COLUMNS = ["time_s", "ground_speed_m_s", "altitude_m", "pitch_rad", "throttle", "airspeed_m_s", "voltage_V",
                  "current_A", "TimeUS", "GPS.Spd", "BARO.Alt", "ATT.Pitch", "CTUN.ThO", "vn", "ve", "north", "east",
                  "lat", "lon", "Altitude [ft]", "speed (km/h)", "pitch_deg", "throttle_pct", "timestamp", "time_ms"]
_CANONICAL = ["time_s", "ground_speed_m_s", "altitude_m", "pitch_rad", "throttle"]
_TIME_STEPS_S = [1e-320, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 0.01, 0.04, 0.1, 0.5, 1.0, 1.5, 0.0, -0.1, 1e6]


@st.composite
def _header_name(draw):
    kind = draw(st.integers(0, 9))
    if kind < 6:
        return draw(st.sampled_from(_KNOWN_COLUMNS))
    if kind < 8:
        return draw(st.text(alphabet=string.ascii_letters + string.digits + " _.[]()#\"'", max_size=16))
    n = draw(st.integers(1, 3000))
    return draw(st.sampled_from(["(", "[", "x (", "a ["])) + " " * n + draw(st.sampled_from(["x", ")", "x]", ""]))


_CELL = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-100, max_value=100).map(lambda v: f"{v:.4g}"),
    st.integers(-10**30, 10**30).map(str),
    st.sampled_from(["", "nan", "NA", "null", "1e400", "-1e-320", "2018-05-03 10:15:02.250", "fast", '"1,5"', "1,5"]),
    _TEXT.filter(lambda s: "\n" not in s and "\r" not in s),
)


def _plausible(name: str, i: int) -> str:
    """A value a flight could log in column ``name`` at row ``i``: glide for 20 rows, then climb."""
    climbing = (i // 20) % 2 == 1
    return {"ground_speed_m_s": "10.5", "altitude_m": f"{50 + (0.2 if climbing else -0.1) * i:.2f}",
            "pitch_rad": "0.15" if climbing else "0.02", "throttle": "0.6" if climbing else "0"}.get(name, f"{i % 7}")


@st.composite
def log_csv(draw) -> bytes:
    """A CSV log: mostly a plausible table (known columns, odd time steps and cells), sometimes garbage."""
    shape = draw(st.integers(0, 19))
    if shape == 0:
        return draw(st.binary(max_size=300))
    if shape == 1:
        return draw(st.text(max_size=300)).encode("utf-8", "surrogatepass")
    sep = draw(st.sampled_from([",", ",", ";", "\t"]))
    header = list(_CANONICAL) if draw(st.booleans()) else draw(st.lists(_header_name(), min_size=1, max_size=8))
    if shape == 2:  # very wide
        header += [f"c{i}" for i in range(draw(st.integers(100, 20000)))]
    if shape == 3:
        header += header[: draw(st.integers(1, len(header)))]  # duplicated names
    n_rows = draw(st.integers(0, 80))
    t = draw(st.sampled_from([0.0, 0.0, 1e9, -5.0, 1.7e15]))
    steps = (draw(st.lists(st.sampled_from(_TIME_STEPS_S), min_size=1, max_size=3)) if draw(st.booleans())
             else [draw(st.sampled_from([0.01, 0.04, 0.1]))])
    odd = draw(st.sampled_from([0, 0, 3, 10, 50]))  # one cell in `odd` is drawn from _CELL (0: none)
    lines = [sep.join(header)]
    for i in range(n_rows):
        t += steps[i % len(steps)]
        cells = [repr(t)] + [draw(_CELL) if odd and draw(st.integers(0, odd - 1)) == 0 else _plausible(name, i)
                             for name in header[1:]]
        lines.append(sep.join(cells))
    if draw(st.booleans()):
        lines.insert(0, "# a comment line")
    text = "\n".join(lines) + draw(st.sampled_from(["\n", "", "\r\n"]))
    return (b"\xef\xbb\xbf" if draw(st.integers(0, 9)) == 0 else b"") + text.encode("utf-8", "surrogatepass")


_LOG_OPTIONS = {
    "--rate": ("--rate", "rate_hz"),
    "--max-gap": ("--max-gap", "max_gap_s"),
    "--glide-throttle": ("--glide-throttle", "glide_throttle"),
    "--min-segment": ("--min-segment", "min_segment_s"),
    "--trim": ("--trim", "trim_s"),
    "--smooth": ("--smooth", "smooth_s"),
    "--n-initial": ("--n-initial", "n_initial"),
    "--units": ("--units",),
    "--columns": ("--columns",),
}
_MAPPING_TEXT = st.one_of(
    st.sampled_from(["time=us", "time=ms", "time=s", "altitude=ft", "pitch=deg", "throttle=percent", "speed=km/h",
                     "time=furlong", "height=alt", "time", "time=TimeUS", "time=time_s,time=x", ""]),
    _TEXT,
)


@st.composite
def log_options(draw) -> tuple[list[str], list[str]]:
    """Options of ``robird inspect`` (a few, some with odd values) and the names their errors may use."""
    argv: list[str] = []
    names: list[str] = []
    flags = draw(st.lists(st.sampled_from(sorted(_LOG_OPTIONS)), max_size=2, unique=True)) if draw(st.booleans()) else []
    for flag in flags:
        value = draw(_MAPPING_TEXT if flag in ("--units", "--columns") else
                     st.floats(0, 5).map(lambda v: f"{v:.3g}") | _NUMBER_TEXT)
        argv += [flag, value]
        names += _LOG_OPTIONS[flag]
    if draw(st.booleans()):
        argv.append("--json")
    return argv, names


# --------------------------------------------------------------------------------------------------
# logs


@_settings(120)
@given(content=log_csv(), options=log_options())
def test_any_log_file_is_read_or_refused_in_one_line(limited_robird, workdir, content, options):
    path = workdir / "fuzz_log.csv"
    path.write_bytes(content)
    argv, names = options
    o = limited_robird.run("inspect", str(path), *argv)
    check_refusal_or_success(o, ["fuzz_log.csv"] + names, (content[:200], argv))


_SAMPLE_LOG = os.path.join(os.path.dirname(__file__), os.pardir, "sample_logs", "synthetic_climb_calm.csv")
_EXTREME_TEXT = st.sampled_from(["1e308", "5e-324", "0", "1e30", "0.999999", "1" + "0" * 30])


@_settings(150)
@given(options=st.lists(st.sampled_from(sorted(k for k in _LOG_OPTIONS if k not in ("--units", "--columns"))),
                        min_size=1, max_size=3, unique=True),
       values=st.lists(st.one_of(_EXTREME_TEXT, _EXTREME_TEXT, _NUMBER_TEXT), min_size=3, max_size=3))
def test_any_log_option_on_a_good_log_is_used_or_refused_in_one_line(limited_robird, options, values):
    argv = [a for flag, v in zip(options, values) for a in (flag, v)]
    names = [n for flag in options for n in _LOG_OPTIONS[flag]]
    o = limited_robird.run("inspect", os.path.abspath(_SAMPLE_LOG), *argv)
    check_refusal_or_success(o, names, argv)


# --------------------------------------------------------------------------------------------------
# parameter files

_RAW_VALUES = st.one_of(
    st.sampled_from(["1e300", "-1e300", "1" + "0" * 400, "9" * 5000, "-" + "9" * 400, "NaN", "Infinity", "-Infinity",
                     "-0", "0", "true", "false", "null", '"text"', "{}", "[]", "[1, 2]", "1e-320",
                     "[" * 1000 + "]" * 1000, "[" * 100000 + "]" * 100000, '"' + "x" * 300000 + '"']),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(-10**30, 10**30).map(str),
    _TEXT.map(json.dumps),
)


@st.composite
def _bound_value(draw, section: str, name: str) -> str:
    table = BOUNDS["aero" if section in ("glide", "climb") else section]
    lo, hi = table.get(name, (-1e6, 1e6))
    inside = st.sampled_from([lo, hi, 0.5 * (lo + hi)]) | st.floats(lo, hi)
    outside = st.sampled_from([lo - 1e-9 * max(1.0, abs(lo)), hi + 1e-9 * max(1.0, abs(hi)), 10 * hi,
                               -10 * max(abs(lo), 1.0)])
    v = draw(outside if draw(st.integers(0, 2)) == 2 else inside)
    return repr(float(v))


@st.composite
def params_json(draw) -> bytes:
    """A params file: the valid one with a few values replaced (raw JSON text), keys added or removed."""
    if draw(st.integers(0, 14)) == 0:
        return draw(st.binary(max_size=200))
    d = params_to_dict(Params())
    raw: dict[str, str] = {}
    for k in range(draw(st.sampled_from([1, 1, 2, 3]))):
        section = draw(st.sampled_from(sorted(d)))
        what = draw(st.integers(0, 9))  # 0-5: a value about its bounds, 6: a section gone, 7: a key added, 8-9: odd JSON
        if what == 6:
            d.pop(section, None)
        elif what == 7 and isinstance(d.get(section), dict):
            d[section][draw(_TEXT)] = 1.0
        elif isinstance(d.get(section), dict) and d[section]:
            key = draw(st.sampled_from(sorted(d[section])))
            raw[f"@@{k}@@"] = draw(_bound_value(section, key)) if what < 6 else draw(_RAW_VALUES)
            d[section][key] = f"@@{k}@@"
        else:
            d[section] = f"@@{k}@@"
            raw[f"@@{k}@@"] = draw(_RAW_VALUES)
    text = json.dumps(d, indent=1)
    for marker, value in raw.items():
        text = text.replace(json.dumps(marker), value)
    return text.encode()


@_settings(80)
@given(content=params_json(), plan=st.integers(0, 3))
def test_any_params_file_is_used_or_refused_in_one_line(limited_robird, workdir, content, plan):
    path = workdir / "fuzz_params.json"
    path.write_bytes(content)
    if plan == 0:  # a plan within the bounds must end in bounded time, whatever the coefficients
        argv = ["plan", "--params", str(path), "--pitches", "5", "--thrusts", "4"]
    else:
        argv = ["params", "--params", str(path)]
    o = limited_robird.run(*argv)
    check_refusal_or_success(o, ["fuzz_params.json"], (content[:300], argv[0]))


# --------------------------------------------------------------------------------------------------
# command lines

_PAIR = st.tuples(_NUMBER_TEXT, _NUMBER_TEXT).map(list)
_LAT = st.floats(-90, 90).map(repr) | _NUMBER_TEXT
_LON = st.floats(-180, 180).map(repr) | _NUMBER_TEXT
_GRID_COUNT = st.one_of(st.integers(-2, 12).map(str), st.sampled_from(["401", "1" + "0" * 30, "1.5", "x", "-1"]))
_PLAN_FLAGS = {
    "--start": (_PAIR, ("--start", "start_m")),
    "--goal": (_PAIR, ("--goal", "goal_m")),
    "--speed": (_NUMBER_TEXT, ("--speed", "airspeed_m_s")),
    "--power": (st.sampled_from(["linear", "quadratic", "cubic", "quartic", ""]), ("--power",)),
    "--cubic-a2": (_NUMBER_TEXT, ("--cubic-a2", "cubic_a2_W")),
    "--pitches": (_GRID_COUNT, ("--pitches", "n_pitch")),
    "--pitch-range": (_PAIR, ("--pitch-range", "pitch_range_rad")),
    "--thrusts": (_GRID_COUNT, ("--thrusts", "n_thrust")),
    "--thrust-range": (_PAIR, ("--thrust-range", "thrust_range")),
    "--tol": (_NUMBER_TEXT, ("--tol", "tol_m")),
    "--wind": (_PAIR, ("--wind", "wind.x_m_s", "wind.h_m_s")),
    "--preset": (st.one_of(st.sampled_from(["seed-2018", "calibrated"]), _TEXT), ("--preset", "preset")),
    "--min-altitude": (_NUMBER_TEXT, ("--min-altitude", "min_altitude_m")),
    "--min-arrival-speed": (_NUMBER_TEXT, ("--min-arrival-speed", "min_arrival_airspeed_m_s")),
    # the leg on the map and the wind by direction (not --export: the fuzz writes no files)
    "--home": (st.one_of(st.tuples(_LAT, _LON).map(list), st.tuples(_LAT, _LON, _NUMBER_TEXT).map(list),
                         st.lists(_NUMBER_TEXT, min_size=1, max_size=4)), ("--home",)),
    "--heading": (_NUMBER_TEXT, ("--heading", "--home")),
    "--goal-geo": (st.one_of(st.tuples(_LAT, _LON, _NUMBER_TEXT).map(list), st.lists(_NUMBER_TEXT, min_size=3, max_size=3)),
                   ("--goal-geo", "--home", "goal_m")),
    "--wind-speed": (_NUMBER_TEXT, ("--wind-speed", "--wind-from", "wind")),
    "--wind-from": (_NUMBER_TEXT, ("--wind-from", "--wind-speed", "--heading")),
}
_SIMULATE_FLAGS = {
    "--pitch": (_NUMBER_TEXT, ("--pitch", "pitch")),
    "--thrust": (_NUMBER_TEXT, ("--thrust", "throttle")),
    "--speed": (_NUMBER_TEXT, ("--speed", "speed")),
    "--duration": (_NUMBER_TEXT, ("--duration", "duration")),
    "--samples": (st.one_of(st.integers(-5, 300).map(str), st.sampled_from(["100000000", "1e3", "x"])),
                  ("--samples", "n_samples")),
    "--start": (_PAIR, ("--start", "start")),
    "--wind": (_PAIR, ("--wind", "wind.x_m_s", "wind.h_m_s")),
    "--mode": (st.sampled_from(["glide", "climb", "hover"]), ("--mode",)),
}


def _flat(flag: str, value) -> list[str]:
    return [flag] + (value if isinstance(value, list) else [value])


@st.composite
def plan_argv(draw) -> tuple[list[str], list[str]]:
    argv = ["plan", "--pitches", "5", "--thrusts", "4"]
    names: list[str] = []
    for flag in draw(st.lists(st.sampled_from(sorted(_PLAN_FLAGS)), min_size=1, max_size=4, unique=True)):
        strategy, flag_names = _PLAN_FLAGS[flag]
        argv += _flat(flag, draw(strategy))
        names += flag_names
    argv += draw(st.sampled_from([[], ["--json"], ["--no-refine"], ["--json", "--trajectories"]]))
    return argv, names


@st.composite
def simulate_argv(draw) -> tuple[list[str], list[str]]:
    given_values = {"--mode": "climb", "--pitch": "0.1", "--thrust": "0.5", "--speed": "12", "--duration": "3"}
    names: list[str] = []
    for flag in draw(st.lists(st.sampled_from(sorted(_SIMULATE_FLAGS)), min_size=1, max_size=2, unique=True)):
        strategy, flag_names = _SIMULATE_FLAGS[flag]
        given_values[flag] = draw(strategy)
        names += flag_names
    if given_values["--mode"] == "glide" and "--thrust" not in names:
        given_values.pop("--thrust")
    argv = ["simulate"]
    for flag, value in given_values.items():
        argv += _flat(flag, value)
    argv += draw(st.sampled_from([[], ["--csv"], ["--json"]]))
    return argv, names


@_settings(100)
@given(case=plan_argv())
def test_any_plan_command_line_is_planned_or_refused_in_one_line(limited_robird, case):
    argv, names = case
    check_refusal_or_success(limited_robird.run(*argv), names, argv)


@_settings(60)
@given(case=simulate_argv())
def test_any_simulate_command_line_is_run_or_refused_in_one_line(limited_robird, case):
    argv, names = case
    check_refusal_or_success(limited_robird.run(*argv), names, argv)

