"""The synthetic-log generator and the shipped sample logs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from model.logs import load_log
from model.flight.presets import get_preset
from model.logs.synth import STYLE_OPTIONS, LogSpec, Noise, Phase, csv_text, generate, sample_specs, write_sample_logs

SAMPLE_DIR = Path(__file__).resolve().parent.parent / "sample_logs"
QUIET = Noise(gps_speed_m_s=0.0, baro_m=0.0, pitch_rad=0.0, flap_speed_m_s=0.0, flap_pitch_rad=0.0, flap_heave_m=0.0)


def _spec(**kw):
    phases = (Phase("climb", 0.14, 1.0, 6.0), Phase("glide", -0.05, 0.0, 8.0))
    return LogSpec("t", "test", phases, get_preset("calibrated"), **kw)


def test_generation_is_deterministic():
    a, _ = generate(_spec(seed=3))
    b, _ = generate(_spec(seed=3))
    c, _ = generate(_spec(seed=4))
    assert a.equals(b) and not a.equals(c)


def test_noiseless_measurements_are_the_truth():
    rows, truth = generate(_spec(noise=QUIET, gps_rate_hz=10.0))
    assert np.allclose(rows["ground_speed_m_s"], truth.vx_m_s, atol=1e-3)
    assert np.allclose(rows["altitude_m"], truth.altitude_m, atol=1e-3)
    assert np.allclose(rows["pitch_rad"], truth.pitch_rad, atol=1e-5)
    # the model's glide: sinking, inertial velocity continuous across the mode switch
    glide = truth.phase == 1
    assert np.all(truth.vh_m_s[glide][20:] < 0)
    i = int(np.argmax(glide))
    assert abs(truth.vx_m_s[i] - truth.vx_m_s[i - 1]) < 0.2


def test_sensor_noise_and_flapping_oscillation():
    spec = _spec(seed=5, row_rate_hz=25.0)
    rows, truth = generate(spec)
    climb = truth.throttle > 0
    err = rows["pitch_rad"].to_numpy() - truth.pitch_rad
    # while climbing the pitch error carries the flapping frequency; while gliding it is white
    f = np.fft.rfftfreq(int(climb.sum()), 1 / 25.0)
    spec_c = np.abs(np.fft.rfft(err[climb]))
    assert f[np.argmax(spec_c[1:]) + 1] == pytest.approx(spec.noise.flap_hz, abs=0.2)
    assert np.std(err[~climb]) == pytest.approx(spec.noise.pitch_rad, rel=0.2)
    baro = rows["altitude_m"].to_numpy() - truth.altitude_m
    assert np.std(baro[~climb]) == pytest.approx(spec.noise.baro_m, rel=0.2)
    # GPS: a new fix every 5 rows of 25 Hz, repeated in between (canonical style)
    v = rows["ground_speed_m_s"].to_numpy()
    assert np.all(v[1:5] == v[0]) and v[5] != v[4]


def test_export_styles_write_the_same_flight():
    base = dict(seed=7, noise=QUIET, gps_rate_hz=10.0, with_power=True)
    canon, _ = generate(_spec(**base))
    ardu, _ = generate(_spec(style="ardupilot", **base))
    cust, _ = generate(_spec(style="custom", **base))
    assert list(ardu.columns) == ["TimeUS", "GPS.Spd", "BARO.Alt", "ATT.Pitch", "CTUN.ThO", "BAT.Volt", "BAT.Curr"]
    assert np.allclose(np.radians(ardu["ATT.Pitch"]), canon["pitch_rad"], atol=1e-4)
    assert np.allclose(np.hypot(cust["vel_n_kmh"], cust["vel_e_kmh"]) / 3.6, canon["ground_speed_m_s"], atol=1e-3)
    assert np.allclose(cust["baro_ft"] * 0.3048, canon["altitude_m"], atol=1e-3)
    assert np.allclose(cust["motor_pct"] / 100, canon["throttle"])


def test_unflyable_spec_is_refused():
    with pytest.raises(ValueError, match="stalled"):
        generate(LogSpec("s", "stall", (Phase("glide", 0.3, 0.0, 10.0),), get_preset("calibrated")))
    with pytest.raises(ValueError, match="throttle"):
        Phase("climb", 0.1, 0.0, 5.0)
    with pytest.raises(ValueError, match="integer"):
        _spec(row_rate_hz=10.0, gps_rate_hz=3.0)


def test_sample_logs_are_up_to_date(tmp_path):
    # `python -m model.logs.synth` regenerates sample_logs/ byte for byte
    write_sample_logs(tmp_path)
    for p in sorted(tmp_path.iterdir()):
        assert (SAMPLE_DIR / p.name).read_text(encoding="utf-8") == p.read_text(encoding="utf-8"), p.name


def test_sample_logs_cover_glides_climbs_and_wind():
    specs = sample_specs()
    truth = json.loads((SAMPLE_DIR / "truth.json").read_text())
    kinds = {"glide": 0, "climb": 0}
    windy = set()
    for s in specs:
        path = SAMPLE_DIR / f"{s.name}.csv"
        assert path.read_text().startswith("# SYNTHETIC")
        log = load_log(path, **STYLE_OPTIONS[s.style])
        main_mode = "glide" if "glide" in s.name else "climb"
        kinds[main_mode] += 1
        assert len(log.segments(mode=main_mode)) >= 3
        if s.truth.wind.x_m_s != 0:
            windy.add(main_mode)
        assert truth[s.name]["wind"]["x_m_s"] == s.truth.wind.x_m_s
    assert kinds["glide"] >= 2 and kinds["climb"] >= 2 and windy == {"glide", "climb"}
    readme = (SAMPLE_DIR / "README.md").read_text()
    assert "SYNTHETIC" in readme and "time_s" in readme and all(s.name in readme for s in specs)


def test_table_4_1_copy_is_generated_from_the_single_source():
    src = (Path(__file__).resolve().parent.parent / "model" / "data" / "seed_table_4_1.csv").read_text()
    copy = (SAMPLE_DIR / "table_4_1.csv").read_text()
    assert copy.endswith(src) and copy.startswith("# GENERATED copy")


def test_csv_text_is_labelled_synthetic():
    text = csv_text(_spec(seed=1))
    assert text.splitlines()[0].startswith("# SYNTHETIC") and text.splitlines()[2].startswith("time_s,")
