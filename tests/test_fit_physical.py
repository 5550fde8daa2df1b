"""Fitting that stays physical, on logs of known truth (model.logs.synth).

A set fitted to two glides (or two climbs) predicts a third flight from its first sample and plans
like the true set; the coefficients keep their physical signs over noise draws; the fit says which
combinations the logs determine; segments are flown from their switch, transient included; the
validity envelope is written with the set; a set failing the physical checks is not written
without --force.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from model.cli.main import main
from model.flight import checks
from model.flight.params import AeroCoefficients, load_params
from model.flight.presets import get_preset
from model.flight.steady import best_glide
from model.logs import load_log
from model.logs.identify import fit, predict, simulate_segment
from model.logs.synth import LogSpec, Noise, Phase, csv_text, generate
from model.planning.planner import plan
from model.planning.scenario import Grid, Scenario

START = get_preset("calibrated")  # what `robird fit` starts from (and centres the prior on)
# physical known truths, different from the start: drag >= 0 from alpha -0.4 to the stall angle
TRUE_GLIDE = AeroCoefficients(Cd1=0.04, Cd2=0.02, CL1=0.0, CL2=0.8, CdL=25.0)
TRUE_CLIMB = AeroCoefficients(Cd1=0.55, Cd2=0.3, CL1=0.6, CL2=0.8, CdL=22.0, F_N=8.5)
GLIDE_TRUTH = START.with_aero("glide", TRUE_GLIDE)
CLIMB_TRUTH = START.with_aero("climb", TRUE_CLIMB)
GOALS = ((300.0, 50.0), (200.0, 10.0), (400.0, 30.0), (150.0, 40.0))
GRID = Grid(n_pitch=21, pitch_range_rad=(-0.4, 0.4), n_thrust=17, thrust_range=(0.2, 1.0))
QUIET = Noise(gps_speed_m_s=0.0, baro_m=0.0, pitch_rad=0.0, flap_speed_m_s=0.0, flap_pitch_rad=0.0, flap_heave_m=0.0)


def _write(tmp, name, phases, truth, seed, **kw):
    spec = LogSpec(name, "test log", phases, truth, seed=seed, **kw)
    rows, flight = generate(spec)
    path = tmp / f"{name}.csv"
    path.write_text(csv_text(spec, rows), encoding="utf-8")
    return load_log(path), flight


def _glide_log(tmp, name, pitch, seed, dur=24.0, truth=GLIDE_TRUTH, **kw):
    return _write(tmp, name, (Phase("climb", 0.14, 1.0, 8.0), Phase("glide", pitch, 0.0, dur)), truth, seed, **kw)


def _climb_log(tmp, name, pitch, throttle, seed, dur=20.0, truth=CLIMB_TRUTH, **kw):
    return _write(tmp, name, (Phase("glide", -0.03, 0.0, 5.0), Phase("climb", pitch, throttle, dur)), truth, seed, **kw)


def _rms_against_truth(log, flight, mode, params):
    """Worst RMS over the log's segments of the model flown from each segment's first sample, against the true flight."""
    worst = np.zeros(2)
    for sp in predict(log, mode, params):
        assert sp.status == "completed", sp.label
        true_vx = np.interp(sp.t_s, flight.t_s, flight.vx_m_s)
        true_vh = np.interp(sp.t_s, flight.t_s, flight.vh_m_s)
        rms = np.sqrt([np.mean((sp.vx_m_s - true_vx) ** 2), np.mean((sp.vh_m_s - true_vh) ** 2)])
        worst = np.maximum(worst, rms)
    return worst


def _energy(params, goal):
    r = plan(Scenario(goal_m=goal, grid=GRID), params, trajectories=False)
    c = r.refined.candidate if r.refined is not None else r.best
    assert c is not None, r.warnings
    return c.energy_J


@pytest.fixture(scope="module")
def truth_energy():
    return {mode: [_energy(p, g) for g in GOALS] for mode, p in (("glide", GLIDE_TRUTH), ("climb", CLIMB_TRUTH))}


# --------------------------------------------------------------------------------------------------
# done when: fitted to two flights, a set predicts a third and plans like the truth


@pytest.mark.parametrize("seed", [1, 4])
def test_glide_set_from_two_glides_predicts_a_third_and_plans_like_the_truth(tmp_path, truth_energy, seed):
    a, _ = _glide_log(tmp_path, "g05", -0.05, 100 + seed)
    b, _ = _glide_log(tmp_path, "g16", -0.16, 200 + seed)
    res = fit([a, b], "glide", START, cross=False)
    assert res.success, res.message
    for pitch, s in ((-0.10, 300), (-0.20, 400)):  # between and beside the fitted pitches
        log, flight = _glide_log(tmp_path, f"third{s}", pitch, s + seed)
        worst = _rms_against_truth(log, flight, "glide", res.params)
        assert np.all(worst < 0.3), (pitch, worst)
    for goal, e_true in zip(GOALS, truth_energy["glide"]):
        assert _energy(res.params, goal) == pytest.approx(e_true, rel=0.05), goal


@pytest.mark.parametrize("seed", [1, 6])
def test_climb_set_from_two_climbs_predicts_a_third_and_plans_like_the_truth(tmp_path, truth_energy, seed):
    a, _ = _climb_log(tmp_path, "c1", 0.15, 1.0, 100 + seed)
    b, _ = _climb_log(tmp_path, "c2", 0.30, 0.7, 200 + seed)
    res = fit([a, b], "climb", START, cross=False)
    assert res.success, res.message
    for (pitch, thr), s in (((0.22, 0.85), 300), ((0.35, 1.0), 400)):
        log, flight = _climb_log(tmp_path, f"third{s}", pitch, thr, s + seed)
        worst = _rms_against_truth(log, flight, "climb", res.params)
        assert np.all(worst < 0.3), (pitch, thr, worst)
    for goal, e_true in zip(GOALS, truth_energy["climb"]):
        assert _energy(res.params, goal) == pytest.approx(e_true, rel=0.05), goal


def test_short_glides_keep_physical_signs_and_a_plausible_polar_over_noise_draws(tmp_path):
    # the case of issue 13: two 14 s glides; without bounds and a prior about 3 in 10 draws give a
    # falling lift curve (CL2 < 0) and a "glide" that climbs
    for seed in range(6):
        a, _ = _glide_log(tmp_path, "s05", -0.05, 100 + seed, dur=14.0)
        b, _ = _glide_log(tmp_path, "s16", -0.16, 200 + seed, dur=14.0)
        res = fit([a, b], "glide", START, cross=False)
        c = res.coefficients
        assert c["Cd1"] >= 0 and c["CL2"] >= 0 and c["CdL"] >= 0, (seed, c)
        ratio = best_glide(res.params).glide_ratio
        true_ratio = best_glide(GLIDE_TRUTH).glide_ratio
        assert ratio == pytest.approx(true_ratio, rel=0.1), (seed, ratio, true_ratio)


# --------------------------------------------------------------------------------------------------
# identifiability


def test_identifiability_names_what_two_glides_determine_and_what_the_prior_holds(tmp_path):
    a, _ = _glide_log(tmp_path, "i05", -0.05, 11)
    b, _ = _glide_log(tmp_path, "i16", -0.16, 12)
    res = fit([a, b], "glide", START, cross=False)
    dirs = res.identifiability
    assert len(dirs) == len(res.names)
    assert dirs[0].status == "determined"
    assert any(d.status == "prior" for d in dirs), [d.words for d in dirs]
    held = [d for d in dirs if d.status == "prior"]
    assert all("the prior holds it" in d.words for d in held)
    # the best-determined combination is a drag at an angle of attack the glides fly
    best = dirs[0]
    assert set(best.weights) <= {"Cd1", "Cd2", "CL1", "CdL"} and "Cd1" in best.weights
    # the posterior of a combination the prior holds is about the prior's width; a determined one is far narrower
    assert all(d.stderr < 0.3 * d.prior_stderr for d in dirs if d.status == "determined")
    assert all(d.stderr > 0.8 * d.prior_stderr for d in held)
    d = res.to_dict()
    assert d["identifiability"][0]["status"] == "determined" and "correlated" in d


def test_more_pitches_determine_more(tmp_path):
    two = [_glide_log(tmp_path, f"m{i}", p, 20 + i)[0] for i, p in enumerate((-0.05, -0.16))]
    four = two + [_glide_log(tmp_path, f"m{i}", p, 20 + i)[0] for i, p in ((2, -0.10), (3, -0.02))]
    n_two = sum(d.status == "determined" for d in fit(two, "glide", START, cross=False).identifiability)
    n_four = sum(d.status == "determined" for d in fit(four, "glide", START, cross=False).identifiability)
    assert n_four >= n_two


# --------------------------------------------------------------------------------------------------
# transients


def test_from_the_switch_recovers_a_noiseless_climb_that_the_trimmed_start_biases(tmp_path):
    a, _ = _climb_log(tmp_path, "q1", 0.15, 1.0, 1, noise=QUIET)
    b, _ = _climb_log(tmp_path, "q2", 0.30, 0.7, 2, noise=QUIET)
    switch = fit([a, b], "climb", START, cross=False)
    trimmed = fit([a, b], "climb", START, cross=False, from_switch=False)
    assert switch.from_switch and not trimmed.from_switch
    err_s = abs(switch.coefficients["F_N"] / TRUE_CLIMB.F_N - 1)
    err_t = abs(trimmed.coefficients["F_N"] / TRUE_CLIMB.F_N - 1)
    assert err_s < 0.02 and err_s < err_t
    assert switch.coefficients["Cd1"] == pytest.approx(TRUE_CLIMB.Cd1, rel=0.03)


def test_the_true_set_flown_from_the_switch_follows_the_true_flight(tmp_path):
    # the seed's start (the mean of the first samples after the trim) lags behind the transient
    log, flight = _glide_log(tmp_path, "t20", -0.20, 5, noise=QUIET)
    worst = _rms_against_truth(log, flight, "glide", GLIDE_TRUTH)
    assert np.all(worst < 0.02), worst
    seg = log.segments(mode="glide")[0]
    t, vx, vh = simulate_segment(seg, GLIDE_TRUTH)
    seed_rms = np.sqrt(np.mean((vx - np.interp(t, flight.t_s, flight.vx_m_s)) ** 2))
    assert seed_rms > 5 * worst[0]
    # the prediction starts at the switch: the first sample of the stretch, not half a second later
    sp = predict(log, "glide", GLIDE_TRUTH)[0]
    assert sp.start == "switch" and sp.t_s[0] < seg.t0_s


# --------------------------------------------------------------------------------------------------
# envelope and physical checks


def test_the_envelope_is_stored_with_the_fitted_set(tmp_path):
    a, _ = _glide_log(tmp_path, "e05", -0.05, 31)
    b, _ = _glide_log(tmp_path, "e16", -0.16, 32)
    res = fit([a, b], "glide", START, cross=False)
    env = res.params.envelope.glide
    assert env == res.envelope and res.params.envelope.climb is None
    assert env.pitch_rad[0] == pytest.approx(-0.16, abs=0.01) and env.pitch_rad[1] == pytest.approx(-0.05, abs=0.01)
    assert env.throttle == (0.0, 0.0)
    assert env.alpha_rad[0] < 0.05 < env.alpha_rad[1]  # the steady glides fly alpha 0.07-0.17 rad
    assert 6.0 < env.airspeed_m_s[0] < env.airspeed_m_s[1] < 20.0
    # a later climb fit keeps the glide envelope and adds its own
    c, _ = _climb_log(tmp_path, "e_c", 0.15, 1.0, 33)
    both = fit(c, "climb", res.params, cross=False).params.envelope
    assert both.glide == env and both.climb is not None and both.climb.throttle[1] == pytest.approx(1.0)


def test_cli_writes_the_envelope_and_refuses_a_set_failing_the_checks(tmp_path, monkeypatch, capsys):
    a, _ = _glide_log(tmp_path, "w05", -0.05, 41)
    b, _ = _glide_log(tmp_path, "w16", -0.16, 42)
    paths = [str(tmp_path / "w05.csv"), str(tmp_path / "w16.csv")]
    out = tmp_path / "fitted.json"
    monkeypatch.setattr(checks, "check_params", lambda params, *a, **k: [])
    assert main(["fit", *paths, "--mode", "glide", "--no-cross", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "validity envelope" in text and "physical checks of the fitted glide set: pass" in text
    assert "what the logs determine" in text and "predicted from each segment's first sample" in text
    env = load_params(out).envelope.glide
    assert env is not None and env.pitch_rad[0] < -0.1

    bad = checks.Finding("glide", "drag-negative", "drag coefficient below 0 above alpha 0.2 rad")
    monkeypatch.setattr(checks, "check_params", lambda params, *a, **k: [bad])
    refused = tmp_path / "refused.json"
    assert main(["fit", *paths, "--mode", "glide", "--no-cross", "--out", str(refused)]) == 4
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and "drag-negative" in err[0] and "--force" in err[0] and not refused.exists()
    assert "FAIL" in captured.out and "drag coefficient below 0" in captured.out
    assert main(["fit", *paths, "--mode", "glide", "--no-cross", "--out", str(refused), "--force", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert refused.exists() and d["written"] == str(refused) and d["findings"][0]["code"] == "drag-negative"


def test_findings_concern_the_fitted_mode_only(tmp_path, monkeypatch):
    a, _ = _glide_log(tmp_path, "f05", -0.05, 51)
    both = [checks.Finding("climb", "drag-negative", "the climb set"), checks.Finding("glide", "lift-slope-negative", "x")]
    monkeypatch.setattr(checks, "check_params", lambda params, *a, **k: both)
    res = fit(a, "glide", START, cross=False)
    assert [f.code for f in res.findings] == ["lift-slope-negative"]


def test_sets_fitted_to_physical_truth_pass_the_physical_checks(tmp_path):
    a, _ = _glide_log(tmp_path, "p05", -0.05, 61)
    b, _ = _glide_log(tmp_path, "p16", -0.16, 62)
    res = fit([a, b], "glide", START, cross=False)
    assert res.findings == [], [f.message for f in res.findings]


def test_prior_scale_is_checked_and_zero_fits_without_a_prior(tmp_path):
    a, _ = _glide_log(tmp_path, "z05", -0.05, 71)
    with pytest.raises(ValueError, match="prior_scale"):
        fit(a, "glide", START, prior_scale=-1.0)
    res = fit(a, "glide", START, cross=False, prior_scale=0.0)
    assert res.prior is None and all(d.status in ("determined", "partly", "prior") for d in res.identifiability)
    assert fit(a, "glide", START, cross=False).prior["CL2"] == (START.glide.CL2, pytest.approx(0.3))
