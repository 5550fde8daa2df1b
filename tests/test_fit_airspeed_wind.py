"""Airspeed and the EKF's wind in the fit, on logs of known truth with wind (model.logs.synth).

With an airspeed column the coefficients are fitted against the airspeed and the wind of each segment
follows from ground speed minus airspeed: this beats the GPS-only wind fit. An EKF wind column
(north/east) loads through the schema and is shown beside the fitted wind.
"""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from model.cli.main import main
from model.flight.params import AeroCoefficients, Wind
from model.flight.presets import get_preset
from model.logs import FIELDS, load_log
from model.logs.schema import OPTIONAL_FIELDS
from model.logs.identify import fit, predict
from model.logs.synth import LogSpec, Phase, csv_text, generate

START = get_preset("calibrated")
TRUE_GLIDE = AeroCoefficients(Cd1=0.04, Cd2=0.02, CL1=0.0, CL2=0.8, CdL=25.0)
TRUTH = START.with_aero("glide", TRUE_GLIDE)
HEADWIND = Wind(-3.0, 0.0)


def _glides(pitches, dur=16.0):
    ph = [Phase("climb", 0.14, 1.0, 8.0)]
    for i, p in enumerate(pitches):
        ph.append(Phase("glide", p, 0.0, dur))
        if i < len(pitches) - 1:
            ph.append(Phase("climb", 0.14, 1.0, 6.0))
    return tuple(ph)


def _write(tmp, name, pitches, truth, seed, **kw):
    spec = LogSpec(name, "test log", _glides(pitches), truth, seed=seed, start_altitude_m=80.0, **kw)
    rows, flight = generate(spec)
    path = tmp / f"{name}.csv"
    path.write_text(csv_text(spec, rows), encoding="utf-8")
    return path, flight


def _rms_against_truth(log, flight, params):
    worst = np.zeros(2)
    for sp in predict(log, "glide", params):
        rms = np.sqrt([np.mean((sp.vx_m_s - np.interp(sp.t_s, flight.t_s, flight.vx_m_s)) ** 2),
                       np.mean((sp.vh_m_s - np.interp(sp.t_s, flight.t_s, flight.vh_m_s)) ** 2)])
        worst = np.maximum(worst, rms)
    return worst


@pytest.mark.parametrize("seed", [0, 1])
def test_airspeed_fit_beats_the_gps_only_wind_fit_on_a_windy_log(tmp_path, seed):
    windy_path, _ = _write(tmp_path, "windy", (-0.14, -0.09, -0.05), dataclasses.replace(TRUTH, wind=HEADWIND), 500 + seed,
                           with_airspeed=True)
    calm_path, calm_flight = _write(tmp_path, "calm", (-0.11, -0.04), TRUTH, 600 + seed)
    windy, calm = load_log(windy_path), load_log(calm_path)
    assert "airspeed_m_s" in windy.data.columns
    gps = fit(windy, "glide", START, wind=True, use_airspeed=False, cross=False)
    air = fit(windy, "glide", START, cross=False)  # the airspeed column is used when every log has one
    assert gps.channels == ("vx_m_s", "vh_m_s") and gps.wind_source == "fitted"
    assert air.channels == ("airspeed_m_s", "vh_m_s") and air.wind_source == "airspeed"
    # the wind: from ground speed minus airspeed it is known to a few cm/s, from GPS alone to about 1 m/s
    w_air, w_gps = air.wind[windy.name].x_m_s, gps.wind[windy.name].x_m_s
    assert abs(w_air - HEADWIND.x_m_s) < 0.1 and abs(w_air - HEADWIND.x_m_s) < abs(w_gps - HEADWIND.x_m_s)
    assert air.wind_stderr[windy.name].x_m_s < gps.wind_stderr[windy.name].x_m_s
    assert len(air.segment_wind) == 3 and all(abs(v - HEADWIND.x_m_s) < 0.2 for v, _ in air.segment_wind.values())
    # the set fitted on the windy log, flown on a calm flight from its first sample
    rms_air = _rms_against_truth(calm, calm_flight, air.params)
    rms_gps = _rms_against_truth(calm, calm_flight, gps.params)
    assert rms_air[0] < 0.2 and rms_air[0] < rms_gps[0], (rms_air, rms_gps)
    # its coefficients are closer to the truth where the glides determine them: the drag at their alpha
    a = 0.1
    drag = {k: r.coefficients["Cd1"] + a * r.coefficients["Cd2"] for k, r in (("air", air), ("gps", gps))}
    true_drag = TRUE_GLIDE.Cd1 + a * TRUE_GLIDE.Cd2
    assert abs(drag["air"] - true_drag) <= abs(drag["gps"] - true_drag) + 1e-4


def test_use_airspeed_needs_the_column(tmp_path):
    path, _ = _write(tmp_path, "noair", (-0.1,), TRUTH, 3)
    log = load_log(path)
    with pytest.raises(ValueError, match="use_airspeed"):
        fit(log, "glide", START, use_airspeed=True)
    with pytest.raises(ValueError, match="use_airspeed"):
        fit(log, "glide", START, use_airspeed="yes")
    assert fit(log, "glide", START, cross=False).channels == ("vx_m_s", "vh_m_s")


def test_ekf_wind_columns_are_part_of_the_schema():
    assert FIELDS["wind_n"].canonical == "wind_n_m_s" and FIELDS["wind_e"].canonical == "wind_e_m_s"
    assert {"wind_n", "wind_e"} <= set(OPTIONAL_FIELDS)


@pytest.mark.parametrize("style", ["canonical", "ardupilot"])
def test_ekf_wind_loads_and_is_shown_beside_the_fitted_wind(tmp_path, style, capsys):
    truth = dataclasses.replace(TRUTH, wind=HEADWIND)
    path, _ = _write(tmp_path, f"ekf_{style}", (-0.14, -0.09, -0.05), truth, 7, style=style, with_ekf_wind=True)
    log = load_log(path)
    assert {"wind_n_m_s", "wind_e_m_s"} <= set(log.data.columns)
    heading = LogSpec("x", "x", (Phase("glide", -0.1, 0.0, 1.0),), truth).heading_rad
    assert np.mean(log.data["wind_n_m_s"]) == pytest.approx(HEADWIND.x_m_s * np.cos(heading), abs=0.05)
    res = fit(log, "glide", START, wind=True, cross=False)
    ekf = res.ekf_wind[log.name]
    assert ekf["along_track_m_s"] == pytest.approx(HEADWIND.x_m_s, abs=0.05)
    assert ekf["speed_m_s"] == pytest.approx(abs(HEADWIND.x_m_s), abs=0.05)
    assert main(["fit", str(path), "--mode", "glide", "--wind", "--no-cross"]) == 0
    text = capsys.readouterr().out
    line = next(ln for ln in text.splitlines() if ln.strip().startswith(f"wind on {log.name}"))
    m = re.search(r"EKF wind along the track ([-+.0-9]+) m/s", line)
    assert m and float(m.group(1)) == pytest.approx(-3.0, abs=0.05), line
    assert main(["fit", str(path), "--mode", "glide", "--no-cross", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["ekf_wind"][log.name]["along_track_m_s"] == pytest.approx(-3.0, abs=0.05)


def test_ekf_wind_without_a_track_direction_shows_its_speed(tmp_path, capsys):
    path, _ = _write(tmp_path, "ekf_notrack", (-0.12, -0.05), dataclasses.replace(TRUTH, wind=HEADWIND), 8, with_ekf_wind=True)
    text = path.read_text().replace("north_velocity_m_s", "vn_unused").replace("east_velocity_m_s", "ve_unused")
    path.write_text(text)
    res = fit(load_log(path), "glide", START, cross=False)
    ekf = res.ekf_wind[path.name]
    assert np.isnan(ekf["along_track_m_s"]) and ekf["speed_m_s"] == pytest.approx(3.0, abs=0.05)
    assert main(["fit", str(path), "--mode", "glide", "--no-cross"]) == 0
    assert "no track direction" in capsys.readouterr().out


def test_cli_uses_airspeed_and_no_airspeed_falls_back_to_gps(tmp_path, capsys):
    path, _ = _write(tmp_path, "air_cli", (-0.14, -0.09, -0.05), dataclasses.replace(TRUTH, wind=HEADWIND), 9,
                     with_airspeed=True)
    assert main(["fit", str(path), "--mode", "glide", "--no-cross"]) == 0
    text = capsys.readouterr().out
    m = re.search(r"\(ground speed minus airspeed\): x = ([-+.0-9]+) \+- ", text)
    assert "against airspeed" in text and m and float(m.group(1)) == pytest.approx(-3.0, abs=0.1) and "wind per segment" in text
    assert main(["fit", str(path), "--mode", "glide", "--no-cross", "--no-airspeed", "--wind"]) == 0
    text = capsys.readouterr().out
    assert "against GPS ground speed" in text and "(held)" in text
