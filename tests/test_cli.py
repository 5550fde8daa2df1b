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
