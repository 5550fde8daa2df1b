"""``robird study``: outputs of every sub-command, agreement with ``robird plan``, one-line errors."""

import json

import pytest

from model.cli.main import main
from model.flight.params import Params

SMALL = ("--pitches", "7", "--thrusts", "5")


@pytest.fixture(scope="module")
def sensitivity_json():
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        code = main(["study", "sensitivity", *SMALL, "--json"])
    assert code == 0
    return json.loads(buf.getvalue())


def test_sensitivity_json_rows(sensitivity_json):
    rows = sensitivity_json["rows"]
    keys = {"mode", "coefficient", "change_pct", "power", "thrust", "pitch_rad", "energy_J"}
    assert all(keys <= set(r) for r in rows)
    base = [r for r in rows if r["change_pct"] == 0]
    assert {r["power"] for r in base} == {"linear", "quadratic", "cubic"}
    assert all(r["mode"] is None and r["coefficient"] is None for r in base)
    # the seed's three coefficients raised and lowered by 30 %, for every power model
    changed = {(r["mode"], r["coefficient"], r["change_pct"], r["power"]) for r in rows if r["change_pct"] != 0}
    assert len(changed) == 3 * 2 * 3 and ("glide", "CL2", 30.0, "cubic") in changed
    assert sensitivity_json["optimum"] == "refined" and sensitivity_json["tornado"]


@pytest.mark.parametrize("power", ["linear", "quadratic", "cubic"])
def test_baseline_equals_robird_plan(cli, sensitivity_json, power):
    code, out, _ = cli("plan", *SMALL, "--power", power, "--json")
    assert code == 0
    p = json.loads(out)
    b = next(r for r in sensitivity_json["rows"] if r["change_pct"] == 0 and r["power"] == power)
    assert (b["thrust"], b["pitch_rad"], b["energy_J"]) == (p["refined"]["thrust"], p["refined"]["pitch_rad"],
                                                            p["refined"]["energy_J"])
    assert (b["grid_thrust"], b["grid_pitch_rad"], b["grid_energy_J"]) == (p["best"]["thrust"], p["best"]["pitch_rad"],
                                                                           p["best"]["energy_J"])


def test_sensitivity_text_and_user_choices(cli):
    code, out, err = cli("study", "sensitivity", *SMALL, "--coefficient", "climb.F_N", "--change", "10",
                         "--change", "-5", "--grid-optimum")
    assert code == 0
    assert "climb F_N +10 %" in out and "climb F_N -5 %" in out and "tornado (linear)" in out
    assert "best grid node" in out
    assert "plans in" in err


def test_sensitivity_csv(cli):
    code, out, _ = cli("study", "sensitivity", *SMALL, "--coefficient", "glide.CL2", "--change", "30", "--csv",
                       "--grid-optimum", "--quiet")
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].split(",")[:8] == ["mode", "coefficient", "change_pct", "power", "value", "thrust", "pitch_rad", "energy_J"]
    assert len(lines) == 1 + 3 + 3


def test_sensitivity_monte_carlo(cli, tmp_path):
    p = Params()
    fit = {"mode": "climb", "names": ["CL1", "F_N"], "coefficients": {"CL1": p.climb.CL1, "F_N": p.climb.F_N},
           "covariance": [[1e-4, 0.0], [0.0, 0.01]]}
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(fit))
    code, out, _ = cli("study", "sensitivity", *SMALL, "--coefficient", "climb.CL1", "--change", "30",
                       "--grid-optimum", "--monte-carlo", str(path), "--samples", "3", "--json", "--quiet")
    assert code == 0
    mc = json.loads(out)["monte_carlo"]
    assert mc["names"] == ["CL1", "F_N"] and {s["power"] for s in mc["summary"]} == {"linear", "quadratic", "cubic"}
    assert all(s["n_samples"] == 3 for s in mc["summary"])


def test_monte_carlo_takes_robird_fit_json(cli, tmp_path):
    # `robird fit --json` gives standard errors and correlations, not the covariance
    p = Params()
    fit = {"mode": "glide", "names": ["CL2", "Cd1"], "coefficients": {"CL2": p.glide.CL2, "Cd1": p.glide.Cd1},
           "stderr": {"CL2": 0.01, "Cd1": 0.002}, "correlation": [[1.0, 0.5], [0.5, 1.0]], "mae": {}}
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(fit))
    code, out, _ = cli("study", "sensitivity", *SMALL, "--coefficient", "glide.CL2", "--change", "10",
                       "--grid-optimum", "--monte-carlo", str(path), "--samples", "2", "--quiet")
    assert code == 0 and "Monte Carlo: 2 draws of the glide set's CL2, Cd1" in out
    fit["correlation"] = [[1.0]]
    path.write_text(json.dumps(fit))
    code, _, err = cli("study", "sensitivity", *SMALL, "--monte-carlo", str(path))
    assert code == 1 and "correlation" in err


def test_surface_outputs(cli, tmp_path):
    code, out, _ = cli("study", "surface", *SMALL, "--json", "--quiet")
    assert code == 0
    d = json.loads(out)
    assert len(d["pitches_rad"]) == 7 and len(d["thrusts"]) == 5
    assert set(d["powers"]) == {"linear", "quadratic", "cubic"}
    assert len(d["powers"]["cubic"]["energy_J"]) == 7 and d["powers"]["linear"]["optimum"]["energy_J"] > 0
    html = tmp_path / "surface.html"
    code, out, err = cli("study", "surface", *SMALL, "--csv", "--html", str(html))
    assert code == 0 and len(out.strip().splitlines()) == 1 + 3 * 35
    assert html.exists() and "Plotly.newPlot" in html.read_text(encoding="utf-8") and str(html) in err


def test_thrust_text(cli):
    code, out, _ = cli("study", "thrust", *SMALL, "--quiet")
    assert code == 0
    assert "shortest-climb pitch" in out and "shortcut" in out and "difference" in out


def test_mission_json(cli):
    code, out, _ = cli("study", "mission", *SMALL, "--battery-wh", "20", "--usable", "0.8", "--json", "--quiet")
    assert code == 0
    d = json.loads(out)
    assert d["battery_Wh"] == 20 and len(d["rows"]) == 3
    assert {"floor_J", "battery_fraction", "flights_per_charge", "endurance_min"} <= set(d["rows"][0])


def test_unreachable_goal_exits_3(cli):
    code, out, _ = cli("study", "thrust", *SMALL, "--goal", "10", "200", "--quiet")
    assert code == 3 and "warning" in out


@pytest.mark.parametrize("argv, needle", [
    (("study", "sensitivity", "--coefficient", "climb.XX"), "coefficient"),
    (("study", "sensitivity", "--change", "nan"), "changes_pct"),
    (("study", "sensitivity", "--coefficient", "climb.CdL", "--change", "-200"), "CdL"),
    (("study", "sensitivity", "--monte-carlo", "/nonexistent/fit.json"), "--monte-carlo"),
    (("study", "mission", "--battery-wh", "-1"), "battery_Wh"),
    (("study", "surface", "--pitches", "0"), "n_pitch"),
])
def test_bad_input_is_one_line(cli, argv, needle):
    code, out, err = cli(*argv, *SMALL[2:])
    assert code == 1 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err and err.startswith("robird study: error:")


def test_study_needs_a_sub_command(cli):
    code, _, err = cli("study")
    assert code == 2 and len(err.strip().splitlines()) == 1
