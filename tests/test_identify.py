"""Fitting recovers known truth from synthetic logs; wind fit; cross table; power from logs; CLI."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from model.cli.main import main
from model.logs.identify import CLIMB_NAMES, GLIDE_NAMES, _sandwich_covariance, evaluate, fit, fit_power, power_table, simulate_segment
from model.logs import load_log
from model.flight.params import Wind, load_params
from model.flight.presets import get_preset
from model.logs.synth import LogSpec, Noise, Phase, csv_text, generate

TRUTH = dataclasses.replace(get_preset("seed-2018"), climb=get_preset("calibrated").climb)


def _glides(pitches, dur=12.0):
    ph = [Phase("climb", 0.14, 1.0, 6.0)]
    for i, p in enumerate(pitches):
        ph.append(Phase("glide", p, 0.0, dur))
        if i < len(pitches) - 1:
            ph.append(Phase("climb", 0.14, 1.0, 5.0))
    return tuple(ph)


def _climbs(sets, dur=12.0):
    ph = [Phase("glide", -0.03, 0.0, 4.0)]
    for i, (p, t) in enumerate(sets):
        ph.append(Phase("climb", p, t, dur))
        if i < len(sets) - 1:
            ph.append(Phase("glide", -0.03, 0.0, 4.0))
    return tuple(ph)


def _log(tmp_path, name, phases, truth=TRUTH, seed=1, **kw):
    spec = LogSpec(name, "test log", phases, truth, seed=seed, **kw)
    path = tmp_path / f"{name}.csv"
    path.write_text(csv_text(spec), encoding="utf-8")
    return load_log(path)


def _perturbed(params, mode, factor=1.15):
    aero = params.aero(mode)
    names = GLIDE_NAMES if mode == "glide" else CLIMB_NAMES
    return params.with_aero(mode, dataclasses.replace(aero, **{n: getattr(aero, n) * factor for n in names}))


def _z(result, truth_aero):
    return {n: (result.coefficients[n] - getattr(truth_aero, n)) / result.stderr[n] for n in result.names}


@pytest.fixture(scope="module")
def logs_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("logs")


@pytest.fixture(scope="module")
def glide_logs(logs_dir):
    a = _log(logs_dir, "glide_a", _glides((-0.10, -0.04, 0.02)), seed=11)
    b = _log(logs_dir, "glide_b", _glides((-0.07, -0.01)), seed=12)
    return a, b


@pytest.fixture(scope="module")
def glide_fit(glide_logs):
    return fit(glide_logs[0], "glide", _perturbed(TRUTH, "glide"), cross=False)


def test_glide_fit_recovers_truth_within_three_standard_errors(glide_fit):
    assert glide_fit.success, glide_fit.message
    z = _z(glide_fit, TRUTH.glide)
    assert all(abs(v) < 3.0 for v in z.values()), z
    assert glide_fit.names == GLIDE_NAMES
    assert glide_fit.covariance.shape == (5, 5)
    assert np.allclose(np.diag(glide_fit.correlation), 1.0)
    assert np.all(np.abs(glide_fit.correlation) <= 1.0 + 1e-9)


def test_glide_fit_predicts_an_unseen_flight_to_the_noise_level(glide_fit, glide_logs):
    # single coefficients are poorly identified; the prediction of another flight is what matters
    unseen = glide_logs[1]
    fitted = evaluate(unseen, "glide", glide_fit.params)
    noise = evaluate(unseen, "glide", TRUTH)  # the truth's own error is the noise level
    for v in ("vx_m_s", "vh_m_s"):
        assert fitted.mae[unseen.name][v] <= 1.2 * noise.mae[unseen.name][v], (fitted.mae, noise.mae)


def test_fitted_params_have_the_set_in_place(glide_fit):
    p = glide_fit.params
    for n in GLIDE_NAMES:
        assert getattr(p.glide, n) == glide_fit.coefficients[n]
    assert p.climb == TRUTH.climb and p.airframe == TRUTH.airframe


def test_climb_fit_recovers_truth_within_three_standard_errors(logs_dir):
    # a slow climb at low throttle (alpha 0.12 rad) makes the induced drag CdL visible
    log = _log(logs_dir, "climb_a", _climbs(((0.14, 1.0), (0.06, 1.0), (0.10, 0.75), (0.2, 0.6))), seed=21)
    res = fit(log, "climb", _perturbed(TRUTH, "climb", 1.1), cross=False)
    assert res.success, res.message
    z = _z(res, TRUTH.climb)
    assert all(abs(v) < 3.0 for v in z.values()), z
    # the thrust is the best-identified climb parameter: within 10 %
    assert res.coefficients["F_N"] == pytest.approx(TRUTH.climb.F_N, rel=0.1)


@pytest.fixture(scope="module")
def windy(logs_dir):
    wind = Wind(-3.0, 0.0)
    # four pitches: with only GPS and altitude, the wind is told from the airspeed by how the glide
    # polar bends, so it needs more pitches than the coefficients alone
    windy = _log(logs_dir, "windy", _glides((-0.14, -0.09, -0.05, -0.01), dur=14.0), dataclasses.replace(TRUTH, wind=wind),
                 seed=31)
    calm = _log(logs_dir, "calm", _glides((-0.09, -0.03)), seed=32)
    plain = fit(windy, "glide", TRUTH, cross=False)
    with_wind = fit(windy, "glide", TRUTH, wind=True, cross=False)
    return wind, windy, calm, plain, with_wind


def test_plain_fit_is_biased_on_a_windy_log_and_the_wind_fit_is_not(windy):
    wind, log, calm, plain, with_wind = windy
    # the plain fit learns the ground-relative glide: its drag is off by many standard errors ...
    z_plain = _z(plain, TRUTH.glide)
    assert max(abs(v) for v in z_plain.values()) > 3.0, z_plain
    # ... and it mispredicts a flight in still air by a systematic error above the noise
    noise = evaluate(calm, "glide", TRUTH).mae[calm.name]["vx_m_s"]
    plain_on_calm = evaluate(calm, "glide", plain.params)
    assert plain_on_calm.mae[calm.name]["vx_m_s"] > 2.0 * noise
    # the wind fit finds the wind and the true coefficients
    w, se = with_wind.wind[log.name], with_wind.wind_stderr[log.name]
    assert abs(w.x_m_s - wind.x_m_s) < 3.0 * se.x_m_s
    assert se.x_m_s < 2.0
    z_wind = _z(with_wind, TRUTH.glide)
    assert all(abs(v) < 3.0 for v in z_wind.values()), z_wind
    # it predicts the calm flight better than the plain fit (not to the noise: a wind known to
    # +-1 m/s from GPS alone leaves the airspeed that uncertain)
    wind_on_calm = evaluate(calm, "glide", with_wind.params)
    assert wind_on_calm.mae[calm.name]["vx_m_s"] < 0.7 * plain_on_calm.mae[calm.name]["vx_m_s"]


def test_cross_table_on_logs_with_known_truth(logs_dir):
    # two logs flown with different glide sets: each set fits its own log to the noise level and
    # the other's clearly worse, the joint fit sits in between (the seed's Table 3.1 pattern)
    other = dataclasses.replace(TRUTH, glide=dataclasses.replace(TRUTH.glide, Cd1=0.07))
    a = _log(logs_dir, "set_a", _glides((-0.10, -0.03)), seed=41)
    b = _log(logs_dir, "set_b", _glides((-0.10, -0.03)), other, seed=42)
    res = fit([a, b], "glide", TRUTH, names=("Cd1", "Cd2"))
    ct = res.cross_table
    assert ct.sets == ("fit on set_a.csv", "fit on set_b.csv", "joint")
    assert ct.logs == ("set_a.csv", "set_b.csv")
    frame = ct.to_frame()
    assert frame.shape == (2, 6)
    assert list(frame.columns.get_level_values(1)[:2]) == ["vx_m_s", "vh_m_s"]
    noise_a = evaluate(a, "glide", TRUTH).mae["set_a.csv"]
    noise_b = evaluate(b, "glide", other).mae["set_b.csv"]
    own_a, own_b = ct.mae["fit on set_a.csv"]["set_a.csv"], ct.mae["fit on set_b.csv"]["set_b.csv"]
    assert own_a["vx_m_s"] <= 1.1 * noise_a["vx_m_s"] and own_b["vx_m_s"] <= 1.1 * noise_b["vx_m_s"]
    assert ct.mae["fit on set_a.csv"]["set_b.csv"]["vx_m_s"] > 2 * own_b["vx_m_s"]
    assert ct.mae["fit on set_b.csv"]["set_a.csv"]["vx_m_s"] > 2 * own_a["vx_m_s"]
    assert ct.coefficients["fit on set_a.csv"]["Cd1"] == pytest.approx(TRUTH.glide.Cd1, abs=0.01)
    assert ct.coefficients["fit on set_b.csv"]["Cd1"] == pytest.approx(0.07, abs=0.01)
    # a cell is the set evaluated on that log with its initial state re-estimated
    ev = evaluate(b, "glide", TRUTH.with_aero("glide", dataclasses.replace(TRUTH.glide, **ct.coefficients["fit on set_a.csv"])))
    assert ct.mae["fit on set_a.csv"]["set_b.csv"]["vx_m_s"] == pytest.approx(ev.mae["set_b.csv"]["vx_m_s"], rel=1e-3)
    assert res.mae == ct.mae["joint"]
    d = ct.to_dict()
    assert set(d) == {"sets", "logs", "coefficients", "mae"}


def test_simulate_segment_reproduces_a_noiseless_flight(tmp_path):
    quiet = Noise(gps_speed_m_s=0.0, baro_m=0.0, pitch_rad=0.0, flap_speed_m_s=0.0, flap_pitch_rad=0.0, flap_heave_m=0.0)
    spec = LogSpec("quiet", "noiseless", _glides((-0.05,), dur=10.0), TRUTH, noise=quiet, gps_rate_hz=10.0)
    rows, truth = generate(spec)
    path = tmp_path / "quiet.csv"
    path.write_text(csv_text(spec, rows), encoding="utf-8")
    seg = load_log(path).segments(mode="glide")[0]
    i0 = int(np.searchsorted(truth.t_s, seg.t0_s))
    t, vx, vh = simulate_segment(seg, TRUTH, initial=(truth.vx_m_s[i0], truth.vh_m_s[i0]))
    assert np.array_equal(t, seg.t_s)
    true_vx = np.interp(t, truth.t_s, truth.vx_m_s)
    true_vh = np.interp(t, truth.t_s, truth.vh_m_s)
    assert np.max(np.abs(vx - true_vx)) < 2e-3
    assert np.max(np.abs(vh[10:-10] - true_vh[10:-10])) < 2e-2  # savgol edges aside


def test_power_model_from_voltage_and_current(logs_dir):
    log = _log(logs_dir, "power", _climbs(((0.14, 1.0), (0.10, 0.75)), dur=8.0), seed=51, with_power=True)
    table = power_table(log)
    assert list(table.columns) == ["data_set", "climb_rate_m_s", "pitch_rad", "power_W", "throttle"]
    assert table["power_W"].to_numpy() == pytest.approx([126.0, 79.0], abs=1.5)
    model = fit_power(log, "quadratic")
    assert model.power_W(1.0) == pytest.approx(126.0, abs=1.5)
    assert model.power_W(0.75) == pytest.approx(79.0, abs=1.5)
    with pytest.raises(ValueError, match="voltage and current"):
        power_table(_log(logs_dir, "nopower", _climbs(((0.14, 1.0),), dur=6.0), seed=52))


def test_sandwich_covariance_reduces_to_the_classic_one_for_white_residuals(rng):
    J = rng.normal(size=(4000, 3))
    r = rng.normal(0, 0.5, 4000)
    classic = 0.25 * np.linalg.inv(J.T @ J)
    hac = _sandwich_covariance(J, r, [(0, 2000), (2000, 4000)])
    assert np.allclose(np.sqrt(np.diag(hac)), np.sqrt(np.diag(classic)), rtol=0.15)
    # correlated residuals (a moving average over 20 samples) give honestly larger errors
    rc = np.convolve(rng.normal(0, 0.5, 4019), np.ones(20) / np.sqrt(20), mode="valid")
    Jc = np.repeat(rng.normal(size=(200, 3)), 20, axis=0)  # regressors as slow as the residuals
    naive = np.var(rc) * np.linalg.inv(Jc.T @ Jc)
    hac_c = _sandwich_covariance(Jc, rc, [(0, 4000)])
    assert np.all(np.sqrt(np.diag(hac_c)) > 2.0 * np.sqrt(np.diag(naive)))


def test_fit_validates_its_arguments(glide_logs):
    log = glide_logs[0]
    with pytest.raises(ValueError, match="mode"):
        fit(log, "hover", TRUTH)
    with pytest.raises(ValueError, match="names"):
        fit(log, "glide", TRUTH, names=("F_N",))
    with pytest.raises(ValueError, match="wind"):
        fit(log, "glide", TRUTH, wind="north")
    with pytest.raises(ValueError, match="logs"):
        fit([], "glide", TRUTH)
    with pytest.raises(ValueError, match="segment"):
        simulate_segment("not a segment", TRUTH)


def test_fit_needs_a_segment_of_the_mode(logs_dir):
    log = _log(logs_dir, "only_climb", (Phase("climb", 0.14, 1.0, 8.0),), seed=61)
    with pytest.raises(ValueError, match="only_climb.csv has no glide segment"):
        fit(log, "glide", TRUTH)


# --------------------------------------------------------------------------------------------------
# CLI


def test_cli_fit_json_and_out(glide_logs, logs_dir, tmp_path, capsys):
    out = tmp_path / "fitted.json"
    paths = [str(logs_dir / "glide_a.csv"), str(logs_dir / "glide_b.csv")]
    code = main(["fit", *paths, "--mode", "glide", "--names", "Cd1,Cd2", "--json", "--out", str(out)])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d["coefficients"]) == {"Cd1", "Cd2"} and set(d["stderr"]) == {"Cd1", "Cd2"}
    assert set(d["mae"]) == {"glide_a.csv", "glide_b.csv"}
    assert set(d["mae"]["glide_a.csv"]) == {"vx_m_s", "vh_m_s"}
    assert d["cross_table"]["sets"] == ["fit on glide_a.csv", "fit on glide_b.csv", "joint"]
    params = load_params(out)  # the robird params format, loadable by plan and the dashboard
    assert params.glide.Cd1 == d["coefficients"]["Cd1"]


def test_cli_fit_text_report_and_wind(logs_dir, capsys):
    code = main(["fit", str(logs_dir / "windy.csv"), "--mode", "glide", "--wind", "--names", "Cd1,Cd2", "--no-cross"])
    text = capsys.readouterr().out
    assert code == 0
    assert "Cd1" in text and "std err" in text and "wind on windy.csv: x = " in text and "MAE vx" in text


def test_cli_inspect_reports_mapping_and_segments(logs_dir, capsys):
    assert main(["inspect", str(logs_dir / "glide_a.csv")]) == 0
    text = capsys.readouterr().out
    assert "time_s" in text and "[s, alias]" in text and "segments" in text and "glide" in text
    assert main(["inspect", str(logs_dir / "glide_a.csv"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["mapping"]["pitch_rad"] == "pitch_rad" and d["segments"][0]["mode"] == "climb"


def test_cli_bad_log_is_one_line_on_stderr(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle\n0,10,1,0,0\n0.1,x,1,0,0\n")
    assert main(["inspect", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.csv" in err[0] and "ground_speed_m_s" in err[0] and "row 2" in err[0]
    assert main(["fit", str(bad), "--mode", "glide", "--columns", "time=nope"]) == 1
    assert "nope" in capsys.readouterr().err
