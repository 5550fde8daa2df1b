"""The robird command: outputs, and one clear line for every bad input."""

import json
import subprocess
import sys

import pytest

from model.flight.params import Params, dump_params


def test_plan_json_has_the_documented_keys(cli):
    code, out, _ = cli("plan", "--start", "0", "20", "--goal", "250", "45", "--speed", "12", "--power", "quadratic",
                       "--pitches", "7", "--thrusts", "5", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(d["best"]) >= {"pitch_rad", "thrust", "t_switch_s", "energy_J", "arrival_gap_m"}
    assert len(d["candidates"]) == 35
    assert set(d["candidates"][0]) >= {"pitch_rad", "thrust", "status", "t_switch_s", "energy_J"}
    assert set(d["glide"]) >= {"pitch_rad", "slope"}
    assert d["best"]["energy_J"] > 0 and d["refined"]["energy_J"] <= d["best"]["energy_J"]


def test_plan_table(cli):
    code, out, _ = cli("plan", "--pitches", "5", "--thrusts", "3")
    assert code == 0
    assert "best: pitch" in out and "energy" in out and "refined" in out


def test_plan_takes_params_files(cli, tmp_path):
    p = tmp_path / "p.json"
    p.write_text(dump_params(Params()))
    code, out, _ = cli("plan", "--params", str(p), "--pitches", "5", "--thrusts", "3", "--json")
    assert code == 0 and json.loads(out)["best"] is not None


def test_unreachable_goal_exits_non_zero_with_the_slopes(cli):
    code, out, _ = cli("plan", "--goal", "100", "500")
    assert code == 3
    assert "maximum steady climb slope" in out


def test_params_dump_round_trips(cli):
    code, out, _ = cli("params", "--dump", "--preset", "seed-2018")
    assert code == 0
    assert json.loads(out)["climb"]["F_N"] == 8.9438
    code, out, _ = cli("params", "--list")
    assert "seed-2018" in out.split()


def test_simulate_csv_and_json(cli):
    code, out, _ = cli("simulate", "--mode", "climb", "--pitch", "0.1", "--thrust", "0.4", "--speed", "12",
                       "--duration", "3", "--csv", "--samples", "7")
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].startswith("t_s,x_m,h_m") and len(lines) == 8
    code, out, _ = cli("simulate", "--mode", "glide", "--pitch", "0.3", "--speed", "12", "--duration", "30", "--json")
    assert json.loads(out)["status"] == "stalled"


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["plan", "--speed", "-3"], "airspeed_m_s"),
        (["plan", "--pitches", "x"], "--pitches"),
        (["plan", "--power", "quartic"], "--power"),
        (["plan", "--tol", "0"], "tol_m"),
        (["plan", "--thrust-range", "0.5", "2"], "thrust_range"),
        (["plan", "--params", "/nonexistent.json"], "not found"),
        (["plan", "--preset", "nope"], "preset"),
        (["plan", "--start", "0"], "--start"),
        (["simulate", "--mode", "climb", "--pitch", "0.1", "--speed", "12", "--duration", "3"], "--thrust"),
        (["simulate", "--mode", "glide", "--pitch", "0.1", "--thrust", "0.5", "--speed", "12", "--duration", "3"], "thrust"),
        (["simulate", "--mode", "climb", "--pitch", "9", "--thrust", "0.5", "--speed", "12", "--duration", "3"], "pitch"),
        (["simulate", "--mode", "glide", "--pitch", "0.1", "--speed", "12", "--duration", "0"], "duration"),
        (["bogus"], "invalid choice"),
    ],
)
def test_bad_arguments_give_one_line(cli, argv, needle):
    code, out, err = cli(*argv)
    assert code != 0
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0]
    assert "Traceback" not in err


def test_bad_params_file_is_one_line(cli, tmp_path):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps({"airframe": {"mass_kg": -1}}))
    code, _, err = cli("plan", "--params", str(p))
    assert code == 1 and len(err.strip().splitlines()) == 1 and "bad.json" in err


def test_python_dash_m_model_runs():
    r = subprocess.run([sys.executable, "-m", "model", "plan", "--preset", "seed-2018", "--pitches", "3", "--thrusts", "2",
                        "--json"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["kind"] == "climb-glide"
    r = subprocess.run([sys.executable, "-m", "model", "plan", "--speed", "0"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "Traceback" not in r.stderr


# --------------------------------------------------------------------------------------------------
# hardening (issue 9)


@pytest.mark.parametrize("argv", [["plan", "--goal", "300", "-1e6"], ["plan", "--start", "-1E2", "20"],
                                  ["plan", "--wind", "-3", "-.5"], ["plan", "--goal", "-300", "-50"]])
def test_negative_numbers_with_exponents_are_values(cli, argv):
    code, out, err = cli(*argv, "--min-altitude", "-2e6", "--pitches", "3", "--thrusts", "2", "--no-refine")
    assert code in (0, 3) and not err, err  # planned (3: unreachable), not "expected 2 arguments"
    assert "Plan from A=" in out


def test_goal_a_million_metres_below_is_unreachable_by_its_fall(cli):
    code, out, _ = cli("plan", "--goal", "300", "-1e6", "--min-altitude", "-1e6", "--no-refine")
    assert code == 3 and "falls" in out and "steepest steady glide slope" in out


def test_an_updraft_stronger_than_the_sink_is_named_not_a_goal_below(cli):
    # every glide rises in a 50 m/s updraft: the goal, 30 m above the start, is below every glide path
    code, out, err = cli("plan", "--wind", "0", "50", "--no-refine")
    assert code == 3 and not err
    assert "below the start" not in out and "inf" not in out
    assert "updraft" in out and "rises in this lift" in out
    code, out, _ = cli("plan", "--wind", "0", "-50", "--goal", "300", "100", "--no-refine")
    assert "below the start" not in out and "inf" not in out


def test_simulate_samples_are_bounded(limited_robird):
    o = limited_robird.run("simulate", "--mode", "glide", "--pitch", "0", "--speed", "12", "--duration", "2",
                           "--samples", "100000000")  # once 21 GB
    assert o.crash is None and o.code == 1, o
    assert len(o.stderr.strip().splitlines()) == 1 and "n_samples" in o.stderr and "100,000" in o.stderr


@pytest.mark.parametrize("argv, needle", [
    (["params", "--params", "/dev/zero"], "/dev/zero"),
    (["inspect", "/dev/zero"], "zero"),
    (["plan", "--preset", "x" * 100000], "preset"),
    (["plan", "--speed", "1e300"], "airspeed_m_s"),
    (["plan", "--wind", "0", "1e300"], "wind.h_m_s"),
    (["plan", "--goal", "1e300", "0"], "goal_m"),
])
def test_bad_inputs_are_one_short_line_in_a_limited_process(limited_robird, argv, needle):
    from limited_run import check_refusal_or_success

    o = limited_robird.run(*argv)
    assert o.code == 1, o
    check_refusal_or_success(o, [needle], argv)


def test_a_real_process_exits_with_one_line_and_no_signal(tmp_path):
    # the worker runs main() in-process; this is the same through a fresh interpreter
    from limited_run import _limit

    p = tmp_path / "tiny_steps.csv"
    p.write_text("time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle\n"
                 + "".join(f"{t!r},10,50,0.02,0.5\n" for t in (0, 1e-7, 2e-7, 3e-7, 0.2)))
    r = subprocess.run([sys.executable, "-m", "model", "inspect", str(p)], capture_output=True, text=True,
                       timeout=120, preexec_fn=_limit)
    assert r.returncode == 1, r.stderr  # once a segfault (-11) after 13 s and 2 GB
    assert len(r.stderr.strip().splitlines()) == 1 and "tiny_steps.csv" in r.stderr


@pytest.mark.parametrize("argv, needle", [
    (["simulate", "--mode", "climb", "--pitch", "0.1", "--thrust", "0.5", "--speed", "12", "--duration", "5e-324"],
     "duration"),  # divided by zero in the integrator's first step
    (["inspect", "sample_logs/synthetic_climb_calm.csv", "--n-initial", "9" * 400], None),  # overflowed a float check
    (["inspect", "sample_logs/synthetic_climb_calm.csv", "--trim", "1e308"], None),  # overflowed the trim in samples
])
def test_fuzz_findings_end_cleanly(limited_robird, argv, needle):
    from limited_run import ROOT, check_refusal_or_success

    argv = [str(ROOT / a) if a.startswith("sample_logs/") else a for a in argv]
    o = limited_robird.run(*argv)
    check_refusal_or_success(o, [needle] if needle else [], argv)
    assert (o.code == 1) == (needle is not None)
