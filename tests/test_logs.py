"""Loading flight logs: schema, aliases and units, every bad input's message, preprocessing, segments."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import types

import numpy as np
import pytest

from model.logs import FIELDS, READERS, LogError, SegmentOptions, load_log, parse_mapping, parse_units

HEADER = "time_s,ground_speed_m_s,altitude_m,pitch_rad,throttle"


def _rows(n=30, dt=0.1, **over):
    """Rows of a steady glide: 10 m/s, sinking 1 m/s, pitch 0.02 rad."""
    out = []
    for i in range(n):
        row = {"time_s": f"{i * dt:.3f}", "ground_speed_m_s": "10.0", "altitude_m": f"{50 - i * dt:.3f}",
               "pitch_rad": "0.02", "throttle": "0"}
        row.update({k: v(i) if callable(v) else v for k, v in over.items()})
        out.append(",".join(row[c] for c in HEADER.split(",")))
    return out


def _write(tmp_path, lines, name="log.csv", header=HEADER):
    p = tmp_path / name
    p.write_text("\n".join([header] + list(lines)) + "\n", encoding="utf-8")
    return p


def _err(path_or_bytes, match, **kw):
    with pytest.raises(LogError, match=match) as ei:
        load_log(path_or_bytes, **kw)
    return str(ei.value)


# --------------------------------------------------------------------------------------------------
# the canonical log


def test_canonical_log_loads_in_si_on_a_uniform_time_base(tmp_path):
    log = load_log(_write(tmp_path, _rows()))
    assert log.name == "log.csv"
    assert list(log.data.columns[:5]) == ["time_s", "ground_speed_m_s", "altitude_m", "pitch_rad", "throttle"]
    assert log.rate_hz == pytest.approx(10.0) and log.duration_s == pytest.approx(2.9)
    assert np.allclose(np.diff(log.data["time_s"]), 0.1)
    assert log.mapping["altitude_m"] == "altitude_m" and log.units["pitch"] == "rad"
    assert log.rows_dropped == {} and log.rows_read == 30
    # the smoothed derivative of a straight altitude ramp is its slope
    assert np.allclose(log.data["vertical_speed_m_s"], -1.0, atol=1e-9)


def test_bytes_source_with_comments_and_optional_columns(tmp_path):
    hdr = HEADER + ",voltage_V,current_A,airspeed_m_s"
    text = "# a comment\n# another\n" + hdr + "\n" + "\n".join(r + ",11.1,10,10.5" for r in _rows(10)) + "\n"
    log = load_log(text.encode(), name="upload.csv")
    assert log.name == "upload.csv" and log.has_power
    assert log.data["voltage_V"].iloc[0] == pytest.approx(11.1) and "airspeed_m_s" in log.data


def test_ekf_wind_columns_are_optional_canonical_columns(tmp_path):
    hdr = HEADER + ",wind_n_m_s,XKF2.VWE"
    text = hdr + "\n" + "\n".join(r + ",-2.5,1.0" for r in _rows(10)) + "\n"
    log = load_log(text.encode(), name="wind.csv")
    assert log.data["wind_n_m_s"].iloc[0] == pytest.approx(-2.5) and log.data["wind_e_m_s"].iloc[-1] == pytest.approx(1.0)
    assert log.mapping["wind_e_m_s"] == "XKF2.VWE" and log.units["wind_n"] == "m/s"


def test_explicit_mapping_and_units_convert_to_si(tmp_path):
    header = "TimeUS,GPS.Spd,BARO.Alt,ATT.Pitch,CTUN.ThO"
    lines = [f"{1_000_000 + i * 100_000},{36.0},{100 - i * 0.1 / 0.3048:.4f},{2.0},{50}" for i in range(20)]
    p = _write(tmp_path, lines, header=header)
    log = load_log(p, columns="time=TimeUS,speed=GPS.Spd,altitude=BARO.Alt,pitch=ATT.Pitch,throttle=CTUN.ThO",
                   units="time=us,speed=km/h,altitude=ft,pitch=deg,throttle=percent")
    d = log.data
    assert d["time_s"].iloc[0] == 0.0 and log.rate_hz == pytest.approx(10.0)
    assert d["ground_speed_m_s"].iloc[0] == pytest.approx(10.0)
    assert d["altitude_m"].iloc[0] == pytest.approx(30.48, rel=1e-4)
    assert d["pitch_rad"].iloc[0] == pytest.approx(math.radians(2.0))
    assert d["throttle"].iloc[0] == pytest.approx(0.5)
    assert np.allclose(d["vertical_speed_m_s"], -1.0, atol=1e-4)  # the ft column has 4 decimals
    assert log.mapping == {"time_s": "TimeUS", "ground_speed_m_s": "GPS.Spd", "altitude_m": "BARO.Alt",
                           "pitch_rad": "ATT.Pitch", "throttle": "CTUN.ThO"}
    assert set(log.mapping_origin.values()) == {"explicit"}
    assert log.units == {"time": "us", "speed": "km/h", "altitude": "ft", "pitch": "deg", "throttle": "percent"}


def test_aliases_and_bracket_units(tmp_path):
    header = "TimeMS,Speed (km/h),Altitude [ft],pitch_deg,throttle_pct"
    lines = [f"{i * 100},{36},{100},{1.0},{0}" for i in range(10)]
    log = load_log(_write(tmp_path, lines, header=header))
    assert log.units == {"time": "ms", "speed": "km/h", "altitude": "ft", "pitch": "deg", "throttle": "percent"}
    assert log.mapping_origin["speed"] == "header" and log.mapping_origin["time"] == "alias"
    assert log.data["ground_speed_m_s"].iloc[0] == pytest.approx(10.0)
    assert log.data["altitude_m"].iloc[0] == pytest.approx(30.48)


def test_datetime_time_stamps(tmp_path):
    header = "timestamp,ground_speed_m_s,altitude_m,pitch_rad,throttle"
    lines = [f"2018-05-03 10:15:{i // 10:02d}.{i % 10}00,10,50,0.01,0" for i in range(20)]
    log = load_log(_write(tmp_path, lines, header=header))
    assert log.units["time"] == "datetime" and log.duration_s == pytest.approx(1.9)


def test_ground_speed_from_velocities_positions_and_lat_lon(tmp_path):
    n = 40
    vel = ["t,vn,ve,alt,pitch,throttle"] + [f"{i * 0.1:.1f},6,8,50,0,0" for i in range(n)]
    log = load_log("\n".join(vel).encode(), name="vel.csv")
    assert np.allclose(log.data["ground_speed_m_s"], 10.0) and log.mapping["ground_speed_m_s"] == "hypot(vn, ve)"
    pos = ["t,north_m,east_m,alt,pitch,throttle"] + [f"{i * 0.1:.1f},{0.6 * i:.2f},{0.8 * i:.2f},50,0,0" for i in range(n)]
    log = load_log("\n".join(pos).encode(), name="pos.csv")
    assert np.allclose(log.data["ground_speed_m_s"], 10.0, atol=1e-6)
    # 10 m/s due north: 1 m per 0.1 s is 1/111195 deg of latitude
    dlat = 1.0 / (6371008.8 * math.pi / 180.0)
    ll = ["t,lat,lon,alt,pitch,throttle"] + [f"{i * 0.1:.1f},{52.0 + i * dlat:.9f},6.85,50,0,0" for i in range(n)]
    log = load_log("\n".join(ll).encode(), name="ll.csv")
    assert np.allclose(log.data["ground_speed_m_s"], 10.0, rtol=1e-3)


def test_sparse_sensor_columns_are_interpolated_and_reported(tmp_path):
    lines = _rows(30, ground_speed_m_s=lambda i: "10.0" if i % 5 == 0 else "")
    lines[-1] = lines[-1].replace(",,", ",10.0,")
    log = load_log(_write(tmp_path, lines))
    assert np.allclose(log.data["ground_speed_m_s"], 10.0)
    assert any("empty cells" in n for n in log.notes)


def test_dropped_rows_are_counted(tmp_path):
    rows = _rows(20)
    lines = rows[:5] + [""] + rows[5:6] + rows[5:6] + rows[6:]  # a blank line and an exact duplicate
    log = load_log(_write(tmp_path, lines))
    assert log.rows_dropped == {"blank line": 1, "duplicate row": 1}
    assert len(log.raw) == 20


def test_rows_with_the_same_time_and_complementary_cells_are_merged(tmp_path):
    rows = _rows(20)
    t, v, h, p, thr = rows[4].split(",")
    lines = rows[:4] + [f"{t},{v},,{p},{thr}", f"{t},,{h},,"] + rows[5:]
    log = load_log(_write(tmp_path, lines))
    assert log.rows_dropped == {"merged into a row with the same time stamp": 1}
    assert log.raw["altitude_m"].iloc[4] == pytest.approx(float(h))


# --------------------------------------------------------------------------------------------------
# bad input: each gets a message naming the file, column and row


def test_missing_required_columns_lists_what_was_found(tmp_path):
    p = _write(tmp_path, ["0,10,50", "0.1,10,50"], header="time_s,speed_mystery,altitude_m")
    msg = _err(p, "missing required column")
    assert "log.csv" in msg and "pitch" in msg and "throttle" in msg and "speed" in msg
    assert "'speed_mystery'" in msg and "--columns" in msg


def test_unknown_explicit_column_or_unit(tmp_path):
    p = _write(tmp_path, _rows(5))
    assert "no such column" in _err(p, "Nope", columns={"time": "Nope"})
    with pytest.raises(LogError, match="unknown unit 'furlong'"):
        load_log(p, units="altitude=furlong")
    with pytest.raises(LogError, match="unknown field 'height'"):
        parse_mapping("height=alt")
    with pytest.raises(LogError, match="FIELD=VALUE"):
        parse_units("time")


def test_non_numeric_cell_names_column_and_row(tmp_path):
    lines = _rows(10)
    lines[6] = lines[6].replace(",10.0,", ",fast,")
    msg = _err(_write(tmp_path, lines), "not a number")
    assert "log.csv" in msg and "'ground_speed_m_s'" in msg and "row 7 (line 8)" in msg and "'fast'" in msg


def test_empty_file_header_only_and_single_row(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    assert "empty.csv" in _err(empty, "empty file")
    comments = tmp_path / "comments.csv"
    comments.write_text("# nothing but a comment\n\n")
    _err(comments, "empty file")
    _err(_write(tmp_path, [], name="head.csv"), "no data rows")
    _err(_write(tmp_path, _rows(1), name="one.csv"), "single data row")


def test_decreasing_and_duplicated_time(tmp_path):
    rows = _rows(10)
    dec = rows[:5] + [rows[3]] + rows[6:]
    msg = _err(_write(tmp_path, dec), "time decreases")
    assert "'time_s'" in msg and "row 6" in msg
    dup = list(rows)
    dup[5] = dup[4].replace(",10.0,", ",11.0,")  # same time as row 5, another speed
    msg = _err(_write(tmp_path, dup, name="dup.csv"), "duplicated with different values")
    assert "dup.csv" in msg and "'ground_speed_m_s'" in msg and "rows 5 and 6" in msg


def test_time_gap_and_missing_value_runs(tmp_path):
    rows = _rows(30)
    gap = rows[:10] + [r.replace(r.split(",")[0], f"{float(r.split(',')[0]) + 5:.3f}", 1) for r in rows[10:]]
    msg = _err(_write(tmp_path, gap), "time gap of 5.1 s")
    assert "row 10" in msg and "row 11" in msg and "max_gap_s" in msg
    assert load_log(_write(tmp_path, gap, name="ok.csv"), max_gap_s=10.0).duration_s == pytest.approx(7.9)
    nan_run = _rows(40, altitude_m=lambda i: "" if 10 <= i < 30 else f"{50 - i * 0.1:.3f}")
    msg = _err(_write(tmp_path, nan_run, name="nan.csv"), "no value from")
    assert "nan.csv" in msg and "'altitude_m'" in msg and "row 11" in msg and "row 30" in msg


def test_impossible_values(tmp_path):
    neg = _rows(10, throttle=lambda i: "-0.2" if i == 3 else "0")
    msg = _err(_write(tmp_path, neg), "negative throttle")
    assert "'throttle'" in msg and "row 4" in msg
    pct = _rows(10, throttle="75")
    assert "--units throttle=percent" in _err(_write(tmp_path, pct, name="pct.csv"), "throttle above 100 %")
    deg = _rows(10, pitch_rad="5.0")
    msg = _err(_write(tmp_path, deg, name="deg.csv"), r"\|pitch\| above 90 deg")
    assert "--units pitch=deg" in msg and "row 1" in msg
    assert load_log(_write(tmp_path, deg, name="deg2.csv"), units="pitch=deg").data["pitch_rad"].iloc[0] == pytest.approx(math.radians(5))
    far = _rows(10, pitch_rad=lambda i: "120" if i == 2 else "5")
    _err(_write(tmp_path, far, name="far.csv"), r"row 3 .*\|pitch\| above 90 deg \(120 deg\)", units="pitch=deg")
    _err(_write(tmp_path, _rows(10, ground_speed_m_s="-3"), name="neg.csv"), "negative speed")
    _err(_write(tmp_path, _rows(10, altitude_m="inf"), name="inf.csv"), "not a finite number")


def test_huge_file_is_refused_before_reading(tmp_path):
    p = _write(tmp_path, _rows(200))
    msg = _err(p, "over the limit", max_bytes=1000)
    assert "log.csv" in msg and "max_bytes" in msg
    _err(p.read_bytes(), "over the limit", max_bytes=1000)


def test_not_a_csv_file(tmp_path):
    # .bin is a DataFlash log now (tests/test_autopilot_logs.py): binary content under another suffix is still refused as CSV
    binary = tmp_path / "log.dat"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" * 10)
    assert "log.dat" in _err(binary, "not a CSV file")
    text = tmp_path / "notes.txt"
    text.write_text("This is a flight report and not a table.\nIt has no delimiters\n")
    _err(text, "does not look like CSV")
    ragged = tmp_path / "ragged.csv"
    ragged.write_text(HEADER + "\n0,10,50,0,0\n0.1,10,50,0,0,1,2,3\n")
    _err(ragged, "not a valid CSV table")
    _err(tmp_path / "absent.csv", "file not found")
    _err(tmp_path, "directory")


def test_argument_validation(tmp_path):
    p = _write(tmp_path, _rows(10))
    with pytest.raises(ValueError, match="max_gap_s"):
        load_log(p, max_gap_s=0)
    with pytest.raises(ValueError, match="rate_hz"):
        load_log(p, rate_hz=-1)
    with pytest.raises(ValueError, match="glide_throttle"):
        SegmentOptions(glide_throttle=1.5)
    with pytest.raises(ValueError, match="mode"):
        load_log(p).segments(mode="hover")


def test_parse_helpers():
    assert parse_mapping("time=TimeUS, speed=GPS.Spd") == {"time": "TimeUS", "speed": "GPS.Spd"}
    assert parse_mapping("altitude_m=BARO.Alt") == {"altitude": "BARO.Alt"}
    assert parse_units("time=us,speed=kmh,throttle=%,pitch=degrees") == {"time": "us", "speed": "km/h",
                                                                          "throttle": "percent", "pitch": "deg"}
    assert parse_mapping(None) == {} and set(FIELDS) >= {"time", "speed", "altitude", "pitch", "throttle"}


def test_the_suffix_picks_the_reader_and_anything_else_is_csv(tmp_path, monkeypatch):
    calls = []
    fake = types.ModuleType("fake_reader")
    fake.read = lambda source, **kw: calls.append((source, kw)) or "a FlightLog"
    monkeypatch.setitem(sys.modules, "fake_reader", fake)
    monkeypatch.setitem(READERS, ".fake", "fake_reader:read")
    p = tmp_path / "flight.FAKE"
    p.write_bytes(b"\x00 not csv")
    assert load_log(p, columns="time=TimeUS", units="time=us", rate_hz=20.0) == "a FlightLog"
    (source, kw), = calls
    assert source == p and kw["columns"] == {"time": "TimeUS"} and kw["units"] == {"time": "us"} and kw["rate_hz"] == 20.0
    assert load_log(b"\x00", name="upload.fake") == "a FlightLog"  # an upload: the suffix of its name
    # other suffixes and nameless uploads are CSV
    text = "\n".join([HEADER] + _rows(30)) + "\n"
    other = tmp_path / "flight.log"
    other.write_text(text)
    assert load_log(other).rows_read == 30
    assert load_log(text.encode()).name == "<upload>"
    assert len(calls) == 2


def test_importing_the_package_loads_nothing_heavy():
    code = ("import sys, model.logs; from model.logs import load_log, FlightLog, FIELDS; "
            "print('pandas' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


# --------------------------------------------------------------------------------------------------
# segments


def _flight(tmp_path, n_glide=80, n_climb=60):
    # glide at pitch 0.0 sinking 1 m/s, then climb at pitch 0.15 and throttle 0.8 rising 2 m/s
    lines, h = [], 100.0
    for i in range(n_glide + n_climb):
        climb = i >= n_glide
        h += (2.0 if climb else -1.0) * 0.1
        lines.append(f"{i * 0.1:.1f},{9.0 if climb else 11.0},{h:.3f},{0.15 if climb else 0.0},{0.8 if climb else 0.0}")
    return load_log(_write(tmp_path, lines, name="flight.csv"))


def test_segments_split_by_throttle_with_held_pitch_and_initial_condition(tmp_path):
    log = _flight(tmp_path)
    segs = log.segments(SegmentOptions(trim_s=0.0, smooth_s=0.5))
    assert [s.mode for s in segs] == ["glide", "climb"]
    g, c = segs
    assert g.t0_s == 0.0 and g.t1_s == pytest.approx(7.9) and c.t0_s == pytest.approx(8.0)
    assert g.pitch_rad == pytest.approx(0.0) and c.pitch_rad == pytest.approx(0.15) and c.throttle == pytest.approx(0.8)
    assert g.throttle == 0.0
    assert g.vx0_m_s == pytest.approx(11.0) and g.vh0_m_s == pytest.approx(-1.0, abs=1e-6)
    assert np.allclose(c.vh_m_s, 2.0, atol=1e-6) and c.climb_rate_m_s == pytest.approx(2.0)
    assert log.segments(mode="climb")[0].mode == "climb"
    # the default trims half a second at each end
    t = log.segments()[0]
    assert t.t0_s == pytest.approx(0.5) and t.t1_s == pytest.approx(7.4)


def test_short_segments_are_skipped_and_listed(tmp_path):
    log = _flight(tmp_path, n_glide=80, n_climb=20)
    segs, skipped = log.split(SegmentOptions(min_segment_s=3.0))
    assert [s.mode for s in segs] == ["glide"]
    assert len(skipped) == 1 and skipped[0].mode == "climb" and "shorter than 3 s" in skipped[0].reason


def test_initial_condition_averages_the_first_samples(tmp_path):
    lines = [f"{i * 0.1:.1f},{10 + (i % 2) * 0.2:.1f},{50 - i * 0.1:.2f},0,0" for i in range(400)]
    log = load_log(_write(tmp_path, lines))
    seg = log.segments(SegmentOptions(trim_s=0.0, n_initial=100))[0]
    assert seg.vx0_m_s == pytest.approx(10.1)  # the mean of 100 alternating samples
    # capped at a tenth of the segment
    short = log.segments(SegmentOptions(trim_s=0.0, n_initial=1000))[0]
    assert short.vx0_m_s == pytest.approx(10.1)


# --------------------------------------------------------------------------------------------------
# hardening (issue 9): each input that once crashed, froze or flooded, refused in bounded time and memory


def _log_with_steps(tmp_path, name, times):
    return _write(tmp_path, [f"{t!r},10,{50 - i * 0.1:.2f},0.02,0" for i, t in enumerate(times)], name=name)


@pytest.mark.parametrize("step_s", [1e-320, 1e-12, 1e-9, 1e-7])
def test_rows_faster_than_any_log_are_refused_naming_the_time_unit(tmp_path, limited_robird, step_s):
    # five tiny steps set the median (the rate) and one long one the span: once an OverflowError,
    # a 7 TiB allocation, 23 GB of memory or a segfault in the smoothing filter
    p = _log_with_steps(tmp_path, "tiny_steps.csv", [0, step_s, 2 * step_s, 3 * step_s, 4 * step_s, 0.5, 1.0])
    o = limited_robird.run("inspect", str(p))
    assert o.crash is None and o.code == 1, o
    assert "tiny_steps.csv" in o.stderr and "finer than any logger" in o.stderr and "--units time" in o.stderr
    with pytest.raises(LogError, match="check the time column's unit"):
        load_log(p)


def test_a_fast_source_is_resampled_at_the_highest_rate_of_the_time_base(tmp_path):
    from model.logs.resample import MAX_RATE_HZ

    t = np.arange(4001) / 4000.0  # 4 kHz rows for 1 s, altitude falling 1 m/s
    log = load_log(_write(tmp_path, [f"{ti:.6f},10,{50 - ti:.6f},0.02,0" for ti in t]))
    assert log.source_rate_hz == 4000.0 and log.rate_hz == MAX_RATE_HZ
    assert np.allclose(np.diff(log.data["time_s"]), 1.0 / MAX_RATE_HZ)
    assert np.allclose(log.data["altitude_m"], 50 - log.data["time_s"], atol=1e-6)
    assert any("resampled" in n for n in log.notes)
    with pytest.raises(ValueError, match="rate_hz"):
        load_log(_write(tmp_path, _rows(10)), rate_hz=MAX_RATE_HZ * 2)


def test_a_time_base_longer_than_the_limit_is_refused(tmp_path, limited_robird):
    from model.logs.resample import MAX_SAMPLES

    # 1 ms steps for the rate and a long gap allowed by --max-gap: the span asks for 10^9 samples
    p = _log_with_steps(tmp_path, "long.csv", [0, 1e-3, 2e-3, 3e-3, 4e-3, 5e5, 1e6])
    o = limited_robird.run("inspect", str(p), "--max-gap", "1e6")
    assert o.crash is None and o.code == 1, o
    assert "long.csv" in o.stderr and f"{MAX_SAMPLES:,}" in o.stderr and "--rate" in o.stderr


def test_a_header_unit_in_brackets_is_found_in_linear_time(tmp_path, limited_robird):
    from model.logs.schema import _bracket_unit

    assert _bracket_unit("Altitude [ft]") == ("Altitude", "ft")
    assert _bracket_unit("speed ( km/h )") == ("speed", "km/h")
    assert _bracket_unit("a (b) (c)") == ("a (b)", "c")
    assert _bracket_unit("plain") is None and _bracket_unit("x ()") is None
    # "(", 20,000 spaces and "x": the regular expression this replaced took 22 s at 2,000 spaces
    p = _write(tmp_path, [r + ",1" for r in _rows(10)], name="spaces.csv", header=HEADER + ",(" + " " * 20000 + "x")
    o = limited_robird.run("inspect", str(p), timeout_s=20)
    assert o.crash is None and o.code == 0, o


def test_thirty_thousand_columns_are_checked_and_listed_briefly(tmp_path, limited_robird):
    # 15,000 names, each twice ("c7 " and "c7" are one name once stripped): the duplicate check
    # once counted every name against all others, 26 s for 30,000 columns
    n = 15000
    p = tmp_path / "wide.csv"
    p.write_text(",".join(f"c{i} ,c{i}" for i in range(n)) + "\n" + ",".join("1" for _ in range(2 * n)) + "\n")
    o = limited_robird.run("inspect", str(p), timeout_s=20)
    assert o.crash is None and o.code == 1, o
    line, = o.stderr.splitlines()
    assert "wide.csv" in line and "more than once" in line and f"(and {n - 12} more)" in line
    assert len(line) < 400
    header = ",".join(f"c{i}" for i in range(2 * n))
    p.write_text(header + "\n" + ",".join("1" for _ in range(2 * n)) + "\n")
    line, = limited_robird.run("inspect", str(p), timeout_s=20).stderr.splitlines()
    assert "missing required column" in line and f"(and {2 * n - 12} more)" in line and len(line) < 400


def test_messages_quote_a_huge_cell_or_many_names_briefly(tmp_path):
    lines = _rows(10)
    lines[3] = lines[3].replace(",10.0,", "," + "x" * 5_000_000 + ",")
    msg = _err(_write(tmp_path, lines, name="cell.csv"), "not a number")
    assert "cell.csv" in msg and "5000000 characters" in msg and len(msg) < 300
    many = ",".join(f"unknown{i}" for i in range(20000))
    msg = _err(_write(tmp_path, ["1," * 19999 + "1"], name="many.csv", header=many), "missing required")
    assert "many.csv" in msg and "(and 19988 more)" in msg and len(msg) < 400


def test_devices_and_pipes_are_read_within_the_limit(tmp_path, limited_robird):
    # st_size is 0 for a device or a pipe: the size check alone let /dev/zero fill the memory
    # (in the limited worker: a regression must not take the test run down with it)
    o = limited_robird.run("inspect", "/dev/zero")
    assert o.crash is None and o.code == 1 and "zero" in o.stderr and "limit" in o.stderr, o
    _err("/dev/null", "empty file")
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", f"yes 0.1,10,50,0,0 > {fifo}"])
    try:
        o = limited_robird.run("inspect", str(fifo))
        assert o.crash is None and o.code == 1 and "pipe.csv" in o.stderr and "limit" in o.stderr, o
    finally:
        writer.kill()
        writer.wait()


def test_segment_options_bound_the_smoothing_cost():
    from model.logs.flight_log import MAX_POLYORDER, MAX_SMOOTH_S

    with pytest.raises(ValueError, match="smooth_s"):
        SegmentOptions(smooth_s=MAX_SMOOTH_S * 10)
    with pytest.raises(ValueError, match="polyorder"):
        SegmentOptions(polyorder=MAX_POLYORDER + 1)
    with pytest.raises(ValueError, match="n_initial"):
        SegmentOptions(n_initial=math.inf)


def test_a_trim_longer_than_the_log_leaves_no_segment(tmp_path):
    # issue 9 fuzzing: --trim 1e308 overflowed converting the trim to samples
    log = _flight(tmp_path)
    segs, skipped = log.split(SegmentOptions(trim_s=1e308))
    assert segs == [] and len(skipped) == 2 and all("trimming" in s.reason for s in skipped)
