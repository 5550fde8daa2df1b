"""Autopilot logs: real DataFlash, tlog and ULog files written here, read back through load_log.

The files are written by the project's writers (a DataFlash writer following the format, pymavlink's
own MAVLink encoder, a minimal ULog writer) from a synthetic flight whose sensor samples are known;
the tests check that the values, units, modes and segments read back are what was written, that a
known-truth glide written as .bin is fitted as its CSV is, and that broken files are refused with a
message naming what is wrong.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from model.cli.main import main
from model.flight.presets import get_preset
from model.logs import LogError, SegmentOptions, load_log
from model.logs.identify import GLIDE_NAMES, fit
from model.logs.synth import LogSpec, Phase, csv_text
from model.logs.synth_autopilot import UNIX_AT_BOOT_S, sensor_streams, write_dataflash, write_tlog, write_ulog

TRUTH = dataclasses.replace(get_preset("seed-2018"), climb=get_preset("calibrated").climb)
MODES = ((0.0, "FBWA"), (40.0, "CRUISE"))  # a switch in the middle of the second climb (32.5-51.4 s)


def _climbs_spec(with_power=True, **kw):
    ph = [Phase("glide", -0.03, 0.0, 6.0)]
    for p, t in ((0.14, 1.0), (0.06, 1.0), (0.10, 0.75), (0.2, 0.6)):
        ph += [Phase("climb", p, t, 20.0), Phase("glide", -0.03, 0.0, 6.0)]
    return LogSpec("climbs", "test log", tuple(ph[:-1]), TRUTH, seed=5, with_power=with_power, **kw)


@pytest.fixture(scope="module")
def st():
    return sensor_streams(_climbs_spec(), modes=MODES)


@pytest.fixture(scope="module")
def bin_log(st, tmp_path_factory):
    path = write_dataflash(st, tmp_path_factory.mktemp("df") / "flight.bin", second_instances=True)
    return load_log(path)


def _sampled(log, canonical, st, times, values, clock_s=0.0):
    """Pairs (read, written) of ``canonical`` at the written sample ``times`` [s since boot]; the
    log's clock reads ``clock_s`` at boot (a tlog's is Unix time)."""
    raw = log.raw
    t = raw["time_s"].to_numpy()
    v = raw[canonical].to_numpy()
    want = np.asarray(times) + clock_s - log.source_t0_s
    keep = (want >= t[0] - 1e-9) & (want <= t[-1] + 1e-9)
    w = want[keep]
    hi = np.clip(np.searchsorted(t, w), 1, t.size - 1)
    idx = np.where(np.abs(t[hi] - w) < np.abs(t[hi - 1] - w), hi, hi - 1)  # the nearest row
    assert np.allclose(t[idx], want[keep], atol=2e-6), "a written sample time is missing from the log"
    return v[idx], np.asarray(values)[keep]


# --------------------------------------------------------------------------------------------------
# DataFlash


def test_dataflash_binary_reads_back_the_written_values_in_si(bin_log, st):
    log = bin_log
    assert log.mapping["pitch_rad"] == "ATT.Pitch" and log.units["pitch"] == "deg"
    assert log.mapping["ground_speed_m_s"] == "GPS.Spd" and log.mapping["altitude_m"] == "BARO.Alt"
    assert log.mapping["throttle"] == "CTUN.ThO" and log.units["throttle"] == "percent"
    assert log.mapping["airspeed_m_s"] == "ARSP.Airspeed" and log.mapping["voltage_V"] == "BAT.Volt"
    assert log.mapping["wind_n_m_s"] == "XKF2.VWN" and log.mapping["wind_e_m_s"] == "XKF2.VWE"
    assert log.mapping["time_s"] == "TimeUS" and set(log.mapping_origin.values()) == {"message"}
    # centi-degrees in ATT ('c' fields): 0.01 deg resolution
    got, want = _sampled(log, "pitch_rad", st, st.row_t_s, st.pitch_rad)
    assert np.max(np.abs(got - want)) <= math.radians(0.005) + 1e-9
    got, want = _sampled(log, "ground_speed_m_s", st, st.gps_t_s, st.ground_speed_m_s)
    assert np.allclose(got, want, atol=1e-5)  # float32; the second GPS (instance 1, +50 m/s) is ignored
    for col, values, tol in (("altitude_m", st.altitude_m, 1e-4), ("throttle", st.throttle, 1e-6),
                             ("airspeed_m_s", st.airspeed_m_s, 1e-5), ("voltage_V", st.voltage_V, 1e-5),
                             ("current_A", st.current_A, 1e-5), ("wind_n_m_s", st.wind_n_m_s, 1e-6),
                             ("wind_e_m_s", st.wind_e_m_s, 1e-6)):
        got, want = _sampled(log, col, st, st.row_t_s, values)
        assert np.allclose(got, want, atol=tol), col
    assert any("GPS: instance 0" in n for n in log.notes) and any("BAT: instance 0 (field Inst)" in n for n in log.notes)


def test_dataflash_time_base_and_duration_follow_timeus(bin_log, st):
    assert bin_log.source_rate_hz == pytest.approx(st.spec.row_rate_hz)
    assert bin_log.duration_s == pytest.approx(st.row_t_s[-2] - st.row_t_s[0], abs=0.11)


def test_dataflash_text_log_with_the_other_battery_field_and_ekf2(st, tmp_path):
    path = write_dataflash(st, tmp_path / "flight.log", text=True, bat_instance="Instance", ekf="NKF")
    log = load_log(path)
    assert log.mapping["voltage_V"] == "BAT.Volt" and any("BAT: instance 0 (field Instance)" in n for n in log.notes)
    assert log.mapping["wind_n_m_s"] == "NKF2.VWN"
    assert "text" in log.notes[0]
    got, want = _sampled(log, "pitch_rad", st, st.row_t_s, st.pitch_rad)
    assert np.max(np.abs(got - want)) <= math.radians(0.005) + 1e-9


def test_dataflash_throttle_from_rcou_pwm_between_the_logged_limits(st, tmp_path):
    log = load_log(write_dataflash(st, tmp_path / "pwm.bin", throttle_from="RCOU"))
    assert log.mapping["throttle"] == "RCOU.C3" and log.units["throttle"] == "fraction"
    assert any("no CTUN.ThO" in n for n in log.notes)
    assert any("SERVO3_MIN 1000 and SERVO3_MAX 2000 (logged)" in n for n in log.notes)
    got, want = _sampled(log, "throttle", st, st.row_t_s, st.throttle)
    assert np.allclose(got, want, atol=1e-3)  # PWM in whole microseconds


def test_dataflash_ground_speed_from_ekf_velocities_without_gps(st, tmp_path):
    log = load_log(write_dataflash(st, tmp_path / "nogps.bin", omit=("GPS",)))
    assert log.mapping["ground_speed_m_s"] == "hypot(XKF1.VN, XKF1.VE)"
    speed = np.interp(st.row_t_s, st.gps_t_s, st.ground_speed_m_s)
    got, want = _sampled(log, "north_velocity_m_s", st, st.row_t_s, speed * math.cos(st.heading_rad))
    assert np.allclose(got, want, atol=1e-4)


def test_explicit_message_fields_and_their_errors(st, tmp_path):
    path = write_dataflash(st, tmp_path / "f.bin")
    log = load_log(path, columns="altitude=GPS.Alt")
    assert log.mapping["altitude_m"] == "GPS.Alt" and log.mapping_origin["altitude"] == "explicit"
    with pytest.raises(LogError, match="no FOO message"):
        load_log(path, columns="altitude=FOO.Alt")
    with pytest.raises(LogError, match="GPS has no field 'Nope'"):
        load_log(path, columns="altitude=GPS.Nope")
    with pytest.raises(LogError, match="time is each message's own time stamp"):
        load_log(path, columns="time=TimeUS")
    with pytest.raises(LogError, match="MESSAGE.Field"):
        load_log(path, columns="altitude=Alt")


# --------------------------------------------------------------------------------------------------
# flight modes


def test_mode_changes_cut_segments_and_the_report_says_which_rule_cut_what(bin_log, tmp_path, capsys):
    log = bin_log
    assert [m.mode for m in log.modes] == ["FBWA", "CRUISE"] and log.modes[1].t_s == pytest.approx(40.0, abs=1e-3)
    segs = log.segments()
    plain = log.segments(SegmentOptions(split_on_mode=False))
    assert len(segs) == len(plain) + 1
    cut = [s for s in segs if "MODE" in s.cut_end]
    assert len(cut) == 1 and cut[0].cut_end == "MODE FBWA->CRUISE" and cut[0].flight_mode == "FBWA"
    after = segs[cut[0].index + 1]
    assert after.cut_start == "MODE FBWA->CRUISE" and after.flight_mode == "CRUISE" and after.mode == cut[0].mode == "climb"
    assert after.t0_s == pytest.approx(40.0 + SegmentOptions().trim_s, abs=0.11)  # trimmed at the mode cut too
    assert all(s.cut_start in ("log start", "throttle") for s in plain)
    assert any(s.flight_mode == "FBWA->CRUISE" for s in plain)  # without the mode rule a segment spans the switch
    # every other cut is the throttle rule, at the same places as in the CSV of the same flight
    csv = tmp_path / "same.csv"
    csv.write_text(csv_text(dataclasses.replace(sensor_streams(_climbs_spec()).spec, style="ardupilot")))
    csv_segs = load_log(csv).segments()
    assert [round(s.t0_s, 1) for s in plain] == [round(s.t0_s, 1) for s in csv_segs]
    path = tmp_path / "m.bin"
    write_dataflash(sensor_streams(_climbs_spec(), modes=MODES), path)
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "flight modes: FBWA from the start, CRUISE at 40.00 s" in out and "MODE FBWA->CRUISE" in out
    assert "[deg, message]" in out and "ATT.Pitch" in out
    assert main(["inspect", str(path), "--no-mode-split"]) == 0
    assert "not by MODE (--no-mode-split)" in capsys.readouterr().out


# --------------------------------------------------------------------------------------------------
# MAVLink telemetry


@pytest.mark.parametrize("mavlink2", [True, False])
def test_tlog_reads_back_the_vehicle_packets_in_si(st, tmp_path, mavlink2):
    path = write_tlog(st, tmp_path / "flight.tlog", mavlink2=mavlink2)
    assert path.read_bytes()[8] == (0xFD if mavlink2 else 0xFE)
    log = load_log(path)
    assert log.mapping["pitch_rad"] == "ATTITUDE.pitch" and log.units["pitch"] == "rad"
    assert log.mapping["altitude_m"] == "GLOBAL_POSITION_INT.relative_alt" and log.units["altitude"] == "mm"
    assert log.mapping["throttle"] == "VFR_HUD.throttle" and log.units["throttle"] == "percent"
    assert log.units["voltage"] == "mV" and log.units["current"] == "cA"
    assert [m.mode for m in log.modes] == ["FBWA", "CRUISE"]  # the ground station's heartbeats are not the vehicle's
    got, want = _sampled(log, "pitch_rad", st, st.row_t_s, st.pitch_rad, UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=1e-6)
    got, want = _sampled(log, "altitude_m", st, st.row_t_s, st.altitude_m, UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=5e-4)  # whole millimetres
    got, want = _sampled(log, "throttle", st, st.row_t_s, st.throttle, UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=0.005)  # whole percent
    got, want = _sampled(log, "ground_speed_m_s", st, st.row_t_s, st.ground_speed_m_s[st.fix_index()], UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=1e-5)
    got, want = _sampled(log, "airspeed_m_s", st, st.row_t_s, st.airspeed_m_s, UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=1e-5)
    # WIND says where the wind comes from: read back as the velocity it blows with
    t_w = st.row_t_s[::2] + 1e-4
    got, want = _sampled(log, "wind_n_m_s", st, t_w, st.wind_n_m_s[::2], UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=1e-5)
    got, want = _sampled(log, "wind_e_m_s", st, t_w, st.wind_e_m_s[::2], UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=1e-5)
    ok = log.raw["voltage_V"].notna().to_numpy()
    assert ok.sum() >= 2 * 0.9 * log.duration_s  # SYS_STATUS at 2 Hz
    assert np.all(np.abs(log.raw["voltage_V"].to_numpy()[ok] - 11.8) < 0.5)


def test_tlog_fallbacks_velocities_and_servo_pwm(st, tmp_path):
    log = load_log(write_tlog(st, tmp_path / "fb.tlog", omit=("VFR_HUD",), throttle_from="SERVO_OUTPUT_RAW"))
    assert log.mapping["ground_speed_m_s"] == "hypot(GLOBAL_POSITION_INT.vx, GLOBAL_POSITION_INT.vy)"
    assert log.units["vn"] == "cm/s" and log.mapping["throttle"] == "SERVO_OUTPUT_RAW.servo3_raw"
    assert "airspeed_m_s" not in log.data
    got, want = _sampled(log, "throttle", st, st.row_t_s, st.throttle, UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=1e-3)
    got, want = _sampled(log, "north_velocity_m_s", st, st.row_t_s,
                         st.ground_speed_m_s[st.fix_index()] * math.cos(st.heading_rad), UNIX_AT_BOOT_S)
    assert np.allclose(got, want, atol=0.006)  # whole cm/s


def test_tlog_airspeed_only_with_a_sensor_and_sparse_optional_fields_left_out(st, tmp_path):
    log = load_log(write_tlog(st, tmp_path / "est.tlog", airspeed_sensor=False))
    assert "airspeed_m_s" not in log.data and any("no airspeed sensor" in n for n in log.notes)
    sparse = load_log(write_tlog(st, tmp_path / "sparse.tlog", wind_every=15))  # WIND every 1.5 s
    assert "wind_n_m_s" not in sparse.data and "wind_e_m_s" not in sparse.data
    assert any(n.startswith("wind_n_m_s <- WIND.speed left out (a 1.5 s stretch without a sample") for n in sparse.notes)
    assert "wind_e_m_s <- WIND.speed left out with it" in sparse.notes


# --------------------------------------------------------------------------------------------------
# PX4 ULog


@pytest.mark.parametrize("throttle_from", ["vehicle_thrust_setpoint", "actuator_controls_0"])
def test_ulog_reads_back_the_topics_in_si(st, tmp_path, throttle_from):
    log = load_log(write_ulog(st, tmp_path / "flight.ulg", throttle_from=throttle_from))
    assert log.mapping["pitch_rad"] == "vehicle_attitude.q"
    assert log.mapping["throttle"] == ("vehicle_thrust_setpoint.xyz[0]" if throttle_from == "vehicle_thrust_setpoint"
                                       else "actuator_controls_0.control[3]")
    assert log.mapping["altitude_m"] == "vehicle_local_position.z" and any("-z" in n for n in log.notes)
    assert log.mapping["ground_speed_m_s"] == "hypot(vehicle_local_position.vx, vehicle_local_position.vy)"
    assert [m.mode for m in log.modes] == ["ALTCTL", "POSCTL"]
    got, want = _sampled(log, "pitch_rad", st, st.row_t_s, st.pitch_rad)
    assert np.allclose(got, want, atol=1e-6)  # from the float32 quaternion
    for col, values in (("altitude_m", st.altitude_m), ("throttle", st.throttle), ("airspeed_m_s", st.airspeed_m_s),
                        ("voltage_V", st.voltage_V), ("wind_e_m_s", st.wind_e_m_s)):
        got, want = _sampled(log, col, st, st.row_t_s, values)
        assert np.allclose(got, want, atol=1e-4), col


# --------------------------------------------------------------------------------------------------
# fitting a .bin as a CSV


def test_known_truth_glide_written_as_bin_is_fitted_as_its_csv(tmp_path):
    ph = [Phase("climb", 0.14, 1.0, 6.0)]
    for i, p in enumerate((-0.10, -0.04, 0.02)):
        ph.append(Phase("glide", p, 0.0, 12.0))
        if i < 2:
            ph.append(Phase("climb", 0.14, 1.0, 5.0))
    spec = LogSpec("glide_bin", "test log", tuple(ph), TRUTH, seed=11)
    log = load_log(write_dataflash(sensor_streams(spec), tmp_path / "glide.bin"))
    aero = TRUTH.glide
    start = TRUTH.with_aero("glide", dataclasses.replace(aero, **{n: getattr(aero, n) * 1.15 for n in GLIDE_NAMES}))
    res = fit(log, "glide", start, cross=False)
    assert res.success, res.message
    z = {n: (res.coefficients[n] - getattr(aero, n)) / res.stderr[n] for n in res.names}
    assert all(abs(v) < 3.0 for v in z.values()), z
    assert res.channels[0] == "airspeed_m_s"  # the .bin has an airspeed sensor: the fit uses it
    # the CSV with the same samples (GPS only at its fixes, as the .bin has it, and no airspeed): the
    # .bin fitted on the same channels gives the same coefficients within a tenth of a standard error
    # (the formats round differently)
    (tmp_path / "glide.csv").write_text(csv_text(dataclasses.replace(spec, style="ardupilot")))
    from_csv = fit(load_log(tmp_path / "glide.csv"), "glide", start, cross=False)
    res_gps = fit(log, "glide", start, cross=False, use_airspeed=False)
    for n in res.names:
        assert abs(res_gps.coefficients[n] - from_csv.coefficients[n]) < 0.1 * from_csv.stderr[n], n


# --------------------------------------------------------------------------------------------------
# detection and bad files


def test_content_decides_the_format_and_the_suffix_is_a_hint(bin_log, st, tmp_path):
    data = write_dataflash(st, tmp_path / "a.bin").read_bytes()
    named_csv = tmp_path / "flight.csv"
    named_csv.write_bytes(data)
    log = load_log(named_csv)
    assert log.mapping["pitch_rad"] == "ATT.Pitch" and "read as ArduPilot DataFlash (binary) by its content (named .csv)" in log.notes[0]
    upload = load_log(data)  # an upload without a name
    assert upload.name == "<upload>" and upload.mapping["pitch_rad"] == "ATT.Pitch"
    assert load_log(data, name="up.bin").name == "up.bin"
    ulog_as_bin = tmp_path / "px4.bin"
    ulog_as_bin.write_bytes(write_ulog(st, tmp_path / "x.ulg").read_bytes())
    assert load_log(ulog_as_bin).mapping["pitch_rad"] == "vehicle_attitude.q"
    text_bin = tmp_path / "export.bin"
    text_bin.write_text("time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle\n" +
                        "".join(f"{i / 10},10,{50 - i / 10},0.01,0\n" for i in range(30)))
    log = load_log(text_bin)
    assert log.mapping["pitch_rad"] == "pitch_rad" and "read as CSV text by its content (named .bin)" in log.notes[0]


@pytest.mark.parametrize("suffix, match", [(".bin", "not a DataFlash log: it starts with bytes 89 50 4e"),
                                           (".tlog", "not a MAVLink telemetry log"),
                                           (".ulg", "not a PX4 ULog: it starts with bytes 89 50 4e")])
def test_wrong_magic_names_what_was_expected(tmp_path, suffix, match):
    p = tmp_path / f"photo{suffix}"
    p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" * 10)
    with pytest.raises(LogError, match=match):
        load_log(p)
    empty = tmp_path / f"empty{suffix}"
    empty.write_bytes(b"")
    with pytest.raises(LogError, match="empty"):
        load_log(empty)


def test_truncated_logs_read_what_they_hold_or_say_what_is_missing(st, tmp_path):
    data = write_dataflash(st, tmp_path / "a.bin").read_bytes()
    cut = tmp_path / "cut.bin"
    cut.write_bytes(data[: len(data) * 6 // 10 + 7])
    log = load_log(cut)
    assert log.duration_s < 0.7 * (st.row_t_s[-1] - st.row_t_s[0])
    assert any("cut off (truncated)" in n for n in log.notes)
    head = tmp_path / "head.bin"
    head.write_bytes(data[:300])
    with pytest.raises(LogError, match="no data messages, only the formats"):
        load_log(head)
    udata = write_ulog(st, tmp_path / "a.ulg").read_bytes()
    ucut = tmp_path / "cut.ulg"
    ucut.write_bytes(udata[: len(udata) // 2 + 3])
    assert load_log(ucut).duration_s < 0.6 * (st.row_t_s[-1] - st.row_t_s[0])
    tdata = write_tlog(st, tmp_path / "a.tlog").read_bytes()
    tcut = tmp_path / "cut.tlog"
    tcut.write_bytes(tdata[: len(tdata) // 2 + 5])
    assert load_log(tcut).duration_s < 0.6 * (st.row_t_s[-1] - st.row_t_s[0])


def test_missing_messages_are_named_with_what_the_log_has(st, tmp_path):
    with pytest.raises(LogError) as ei:
        load_log(write_dataflash(st, tmp_path / "noatt.bin", omit=("ATT",)))
    msg = str(ei.value)
    assert "noatt.bin: missing pitch (from ATT.Pitch)" in msg and "it has ARSP, BARO" in msg and "--columns" in msg
    with pytest.raises(LogError, match=r"missing throttle \(from CTUN.ThO\)"):
        load_log(write_dataflash(st, tmp_path / "nothr.bin", omit=("CTUN",)))
    with pytest.raises(LogError, match=r"missing pitch \(from ATTITUDE.pitch\)"):
        load_log(write_tlog(st, tmp_path / "noatt.tlog", omit=("ATTITUDE",)))
    with pytest.raises(LogError, match="no vehicle in the log"):
        load_log(write_tlog(st, tmp_path / "gcs.tlog", omit=("HEARTBEAT",)))
    with pytest.raises(LogError, match=r"missing pitch \(from vehicle_attitude.q\)"):
        load_log(write_ulog(st, tmp_path / "noatt.ulg", omit=("vehicle_attitude",)))


def test_impossible_values_point_at_the_message_by_log_time_and_raw_stamp(st, tmp_path):
    bad = dataclasses.replace(st, pitch_rad=st.pitch_rad.copy())
    bad.pitch_rad[123] = math.radians(95)
    with pytest.raises(LogError) as ei:
        load_log(write_dataflash(bad, tmp_path / "p.bin"))
    t_us = round(st.row_t_s[123] * 1e6)
    assert str(ei.value) == f"p.bin: column 'ATT.Pitch' at 12.300 s (TimeUS {t_us}): |pitch| above 90 deg (95 deg)"


def test_a_restart_inside_the_log_is_refused(st, tmp_path):
    data = write_dataflash(st, tmp_path / "a.bin").read_bytes()
    twice = tmp_path / "twice.bin"
    twice.write_bytes(data + data)
    with pytest.raises(LogError, match=r"ATT.Pitch: time goes back from TimeUS \d+ to TimeUS \d+ .*restarted"):
        load_log(twice)


def test_corrupt_bytes_are_skipped_and_reported(st, tmp_path, capfd):
    data = bytearray(write_dataflash(st, tmp_path / "a.bin").read_bytes())
    mid = len(data) // 2
    data[mid:mid + 200] = b"\x00" * 200
    p = tmp_path / "corrupt.bin"
    p.write_bytes(bytes(data))
    log = load_log(p)
    assert any("bytes are not part of any message (corrupt data" in n for n in log.notes)
    out, err = capfd.readouterr()
    assert "bad header" not in out + err  # pymavlink's indexer would print a line per bad byte


def test_progress_is_reported_for_binary_logs(st, tmp_path):
    calls = []
    load_log(write_dataflash(st, tmp_path / "a.bin"), progress=lambda done, total: calls.append((done, total)))
    assert calls and all(0 <= d <= t for d, t in calls) and [d for d, _ in calls] == sorted(d for d, _ in calls)
    with pytest.raises(ValueError, match="progress"):
        load_log(tmp_path / "a.bin", progress=3)


def test_cli_bad_binary_log_is_one_line_on_stderr(st, tmp_path, capsys):
    p = tmp_path / "noatt.bin"
    write_dataflash(st, p, omit=("ATT",))
    assert main(["inspect", str(p)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "noatt.bin" in err[0] and "ATT.Pitch" in err[0]


# --------------------------------------------------------------------------------------------------
# the pre-filter of binary DataFlash logs


def test_the_filter_keeps_fmt_and_wanted_types_whatever_the_piece_size(st, tmp_path):
    import io

    from pymavlink import DFReader

    from model.logs.dataflash_filter import filter_dataflash

    path = write_dataflash(st, tmp_path / "a.bin", second_instances=True)
    data = path.read_bytes()
    full = DFReader.DFReader_binary(str(path))
    outs = []
    for chunk in (97, 4096, 8 * 2**20):  # pieces that cut messages anywhere, and one piece for all
        dst = io.BytesIO()
        res = filter_dataflash(io.BytesIO(data), dst, ["ATT", "GPS", "MODE"], len(data), chunk_bytes=chunk)
        outs.append(dst.getvalue())
        assert res.bytes_read == len(data) and res.bytes_skipped == 0 and res.cut_off == 0
        assert [int(c) for c in res.counts] == [int(c) for c in full.counts]  # every type counted, as pymavlink does
        assert res.columns["GPS"][:3] == ["TimeUS", "I", "Status"]
    assert outs[0] == outs[1] == outs[2]
    kept = tmp_path / "kept.bin"
    kept.write_bytes(outs[0])
    small = DFReader.DFReader_binary(str(kept))
    assert {small.id_to_name[t] for t in range(256) if small.counts[t] and t in small.id_to_name} == {"FMT", "ATT", "GPS", "MODE"}
    for name in ("ATT", "GPS", "MODE"):
        t = full.name_to_id[name]
        assert small.counts[t] == full.counts[t]
    # a zeroed stretch is skipped byte by byte, and the walk finds the messages after it
    broken = bytearray(data)
    broken[5000:5400] = bytes(400)
    res = filter_dataflash(io.BytesIO(bytes(broken)), io.BytesIO(), ["ATT"], len(broken), chunk_bytes=1000)
    # the messages lost are those that overlapped the stretch (the shortest here, MODE, is 14 bytes)
    assert 400 <= res.bytes_skipped < 400 + 255 and 0 < sum(full.counts) - res.counts.sum() <= 400 // 14 + 2


# --------------------------------------------------------------------------------------------------
# the shipped sample logs


def test_sample_autopilot_logs_are_up_to_date_and_segment_as_their_csv(tmp_path):
    from pathlib import Path

    from model.logs.synth import AUTOPILOT_SAMPLES
    from model.logs.synth_autopilot import write_sample_files

    samples = Path(__file__).resolve().parents[1] / "sample_logs"
    written = write_sample_files(tmp_path)  # `python -m model.logs.synth_autopilot` rewrites them byte for byte
    assert sorted(p.name for p in written) == sorted(f"{n}{s}" for n in AUTOPILOT_SAMPLES for s in (".bin", ".tlog"))
    for p in written:
        assert (samples / p.name).read_bytes() == p.read_bytes(), p.name
    readme = (samples / "README.md").read_text(encoding="utf-8")
    for name in AUTOPILOT_SAMPLES:
        csv = load_log(samples / f"{name}.csv")
        for suffix in (".bin", ".tlog"):
            assert f"`{name}{suffix}`" in readme
            log = load_log(samples / f"{name}{suffix}")
            segs, csv_segs = log.segments(), csv.segments()
            assert [s.mode for s in segs] == [s.mode for s in csv_segs], (name, suffix)
            assert np.allclose([s.t0_s for s in segs], [s.t0_s for s in csv_segs], atol=0.15)
            assert np.allclose([s.pitch_rad for s in segs], [s.pitch_rad for s in csv_segs], atol=2e-3)
            assert "airspeed_m_s" in log.data and "wind_n_m_s" in log.data
            assert [m.mode for m in log.modes] == [m for _, m in AUTOPILOT_SAMPLES[name]]
    assert "robird inspect sample_logs/synthetic_glide_wind.bin" in readme
