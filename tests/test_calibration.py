"""The calibrated preset and the Table 4.1 check of the seed's climb set."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from model.flight.presets import calibrated_meta as stored_meta
from model.flight.presets import get_preset, preset_names
from model.flight.presets import load_calibrated as load_stored
from model.logs.calibration import FITTED, calibrate, climb_check, table_scatter_m_s


def test_preset_is_registered_from_the_stored_numbers():
    assert "calibrated" in preset_names()
    assert get_preset("calibrated") == load_stored()


def test_recomputing_reproduces_the_stored_file():
    fresh = calibrate()
    stored = load_stored()
    assert fresh.success, fresh.message
    for section in ("glide", "climb"):
        for name in ("Cd1", "Cd2", "CL1", "CL2", "CdL", "F_N"):
            assert getattr(fresh.params.aero(section), name) == pytest.approx(getattr(stored.aero(section), name), rel=1e-6, abs=1e-9)
    assert stored_meta()["rms_m_s"] == pytest.approx(fresh.rms_m_s, rel=1e-6)


def test_seed_climb_set_is_far_from_table_4_1():
    chk = climb_check(get_preset("seed-2018"))
    # measured ~2 m/s at full throttle; the seed's set settles at 100+ m/s climbing at 25-38 m/s
    assert np.all(chk["steady_m_s"] > 10 * np.maximum(chk["measured_m_s"].abs(), 0.5))
    assert np.all(chk["steady_airspeed_m_s"] > 90)
    assert np.all(chk["after_airspeed_m_s"] > 70)  # and is already there ten seconds into a climb


def test_calibrated_climb_set_reproduces_table_4_1_within_its_scatter_at_plausible_speeds():
    p = get_preset("calibrated")
    chk = climb_check(p)
    assert np.all(np.isfinite(chk["steady_m_s"]))  # a stable steady climb at every row
    rms = float(np.sqrt(np.mean((chk["steady_m_s"] - chk["measured_m_s"]) ** 2)))
    assert rms <= table_scatter_m_s()
    assert np.all((chk["steady_airspeed_m_s"] > 6) & (chk["steady_airspeed_m_s"] < p.limits.top_speed_m_s))
    # ten seconds into each climb from 11 m/s it is at its steady climb rate
    assert np.allclose(chk["after_m_s"], chk["steady_m_s"], atol=0.1)
    # higher pitch climbs faster at full throttle; less throttle climbs slower
    full = chk[chk["throttle"] == 1].sort_values("pitch_rad")
    assert np.all(np.diff(full["steady_m_s"]) > 0)


def test_what_is_kept_and_what_is_fitted():
    seed, cal = get_preset("seed-2018"), get_preset("calibrated")
    assert cal.glide == seed.glide and cal.airframe == seed.airframe
    for name in ("CL1", "CL2", "CdL"):
        assert getattr(cal.climb, name) == getattr(seed.climb, name)
    assert cal.climb.Cd2 == 0.0 and FITTED == ("Cd1", "F_N")
    assert cal.climb.Cd1 > 0 and 0 < cal.climb.F_N < 20


def test_import_is_cheap():
    code = "import sys, model.logs.calibration; print('scipy.optimize' in sys.modules, 'pandas' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_check_command_agrees_with_the_stored_file():
    r = subprocess.run([sys.executable, "-m", "model.logs.calibration", "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
