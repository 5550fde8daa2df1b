"""The synthetic flights of :mod:`model.logs.synth` written as autopilot logs: DataFlash, tlog, ULog.

:func:`sensor_streams` takes a :class:`model.logs.synth.LogSpec` and returns what an autopilot's
sensors would have measured, each stream at its own rate (attitude, barometer and throttle on every
row, GPS at its fix rate, airspeed, battery, the EKF's wind estimate, flight modes). The GPS,
barometer, pitch and battery samples are exactly the ones the CSV of the same spec holds (same seed,
same noise); the airspeed and wind estimate get noise of their own from a separate random stream,
so the CSV stays as it was. :func:`write_dataflash`, :func:`write_tlog` and :func:`write_ulog` then
write the streams as an ArduPlane-like DataFlash log (binary or text), as MAVLink telemetry (the
packets pymavlink's own encoder makes) and as a PX4 ULog; the readers in :mod:`model.logs` must
give back what went in, which the tests check.

``python -m model.logs.synth_autopilot [--out DIR]`` writes the ``.bin`` and ``.tlog`` versions of the
sample logs named in :data:`model.logs.synth.AUTOPILOT_SAMPLES` into ``sample_logs/``.
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from model.logs.dataflash_writer import DataFlashWriter, MessageFormat
from model.logs.synth import AUTOPILOT_SAMPLES, LogSpec, TrueFlight, generate, sample_specs

__all__ = ["write_sample_files", "main", "SensorStreams", "sensor_streams", "ARDUPLANE_MODES", "UNIX_AT_BOOT_S", "PX4_NAV_STATE", "ARDUPLANE_FORMATS", "dataflash_batch",
           "write_dataflash", "write_tlog", "write_ulog"]

#: ArduPlane flight-mode numbers (what MODE.Mode and HEARTBEAT.custom_mode carry).
ARDUPLANE_MODES = {"MANUAL": 0, "CIRCLE": 1, "STABILIZE": 2, "ACRO": 4, "FBWA": 5, "FBWB": 6, "CRUISE": 7,
                   "AUTO": 10, "RTL": 11, "LOITER": 12, "TAKEOFF": 13, "GUIDED": 15}

_BOOT_S = 95.412  # the flight starts this long after the autopilot booted (log time stamps are since boot)
_HOME = (52.2393, 6.8500, 30.0)  # lat [deg], lon [deg], altitude of the barometer's zero [m AMSL]
_EARTH_RADIUS_M = 6371008.8


@dataclass
class SensorStreams:
    """What the sensors of one synthetic flight measured; times since the autopilot booted [s], shape (n,) each.

    Attributes
    ----------
    spec : LogSpec
    truth : TrueFlight
        The flight behind it, at the row times (from 0 at the flight's start).
    row_t_s : ndarray
        Row times: attitude, barometer, throttle, battery, EKF.
    pitch_rad, altitude_m, throttle : ndarray
        Per row: measured pitch [rad], barometric altitude [m], throttle [0..1].
    gps_t_s, ground_speed_m_s, north_m, east_m : ndarray
        Per GPS fix: time, ground speed [m/s] and position from the start [m].
    airspeed_m_s : ndarray
        Per row: airspeed sensor [m/s].
    wind_n_m_s, wind_e_m_s : ndarray
        Per row: the EKF's wind estimate, blowing towards north and east [m/s].
    voltage_V, current_A : ndarray or None
        Per row: battery voltage [V] and current [A] (None without power).
    heading_rad : float
        Track, from north [rad].
    modes : list of (float, str)
        Flight-mode changes: time since boot [s] and ArduPlane mode name; the first at boot.
    """

    spec: LogSpec
    truth: TrueFlight
    row_t_s: np.ndarray
    pitch_rad: np.ndarray
    altitude_m: np.ndarray
    throttle: np.ndarray
    gps_t_s: np.ndarray
    ground_speed_m_s: np.ndarray
    north_m: np.ndarray
    east_m: np.ndarray
    airspeed_m_s: np.ndarray
    wind_n_m_s: np.ndarray
    wind_e_m_s: np.ndarray
    voltage_V: np.ndarray | None
    current_A: np.ndarray | None
    heading_rad: float
    modes: list[tuple[float, str]] = field(default_factory=list)

    def fix_index(self) -> np.ndarray:
        """For each row, the latest GPS fix at or before it (the value a telemetry stream repeats), shape (n,)."""
        return np.clip(np.searchsorted(self.gps_t_s, self.row_t_s + 1e-9, side="right") - 1, 0, self.gps_t_s.size - 1)


def sensor_streams(spec: LogSpec, modes: Sequence[tuple[float, str]] = ((0.0, "FBWA"),), airspeed_noise_m_s: float = 0.2,
                   wind_noise_m_s: float = 0.1) -> SensorStreams:
    """The sensor streams of ``spec`` (its CSV's samples, plus airspeed and the EKF wind).

    Parameters
    ----------
    spec : LogSpec
    modes : sequence of (float, str)
        Flight-mode changes: time from the flight's start [s] (0: at boot) and ArduPlane mode name.
    airspeed_noise_m_s, wind_noise_m_s : float
        Standard deviations of the airspeed sensor and of the wind estimate [m/s].
    """
    bad = [m for _, m in modes if m not in ARDUPLANE_MODES]
    if bad:
        raise ValueError(f"modes: unknown ArduPlane mode(s) {', '.join(bad)}; expected one of {', '.join(ARDUPLANE_MODES)}")
    rows, truth = generate(dataclasses.replace(spec, style="ardupilot"))
    t = rows["TimeUS"].to_numpy() * 1e-6 - 95.412 + _BOOT_S
    fix = rows["GPS.Spd"].notna().to_numpy()
    rng = np.random.default_rng(spec.seed + 7919)  # apart from the CSV's noise, which stays as it was
    n = t.size
    air = truth.airspeed_m_s + rng.normal(0, airspeed_noise_m_s, n)
    w = spec.truth.wind.x_m_s  # along the track, + tail wind
    wn = w * math.cos(spec.heading_rad) + rng.normal(0, wind_noise_m_s, n)
    we = w * math.sin(spec.heading_rad) + rng.normal(0, wind_noise_m_s, n)
    dist = np.concatenate([[0.0], np.cumsum(0.5 * (truth.vx_m_s[1:] + truth.vx_m_s[:-1]) * np.diff(truth.t_s))])
    with_power = "BAT.Volt" in rows
    return SensorStreams(
        spec=spec, truth=truth, row_t_s=t,
        pitch_rad=np.radians(rows["ATT.Pitch"].to_numpy()), altitude_m=rows["BARO.Alt"].to_numpy(),
        throttle=rows["CTUN.ThO"].to_numpy() / 100.0,  # the ardupilot style logs percent, as ArduPlane does
        gps_t_s=t[fix], ground_speed_m_s=rows["GPS.Spd"].to_numpy()[fix],
        north_m=dist[fix] * math.cos(spec.heading_rad), east_m=dist[fix] * math.sin(spec.heading_rad),
        airspeed_m_s=np.maximum(air, 0.0), wind_n_m_s=wn, wind_e_m_s=we,
        voltage_V=rows["BAT.Volt"].to_numpy() if with_power else None,
        current_A=rows["BAT.Curr"].to_numpy() if with_power else None,
        heading_rad=spec.heading_rad,
        modes=[(0.0 if ts == 0 else _BOOT_S + ts, m) for ts, m in modes],
    )


def _lat_lon(north_m: np.ndarray, east_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lat = _HOME[0] + np.degrees(north_m / _EARTH_RADIUS_M)
    lon = _HOME[1] + np.degrees(east_m / (_EARTH_RADIUS_M * math.cos(math.radians(_HOME[0]))))
    return lat, lon


# --------------------------------------------------------------------------------------------------
# DataFlash


def _f(type_id: int, name: str, fmt: str, cols: str) -> MessageFormat:
    return MessageFormat(type_id, name, fmt, tuple(cols.split(",")))


#: ArduPlane-like message formats (ids and field lists as ArduPlane 4.x logs them, close enough to
#: exercise the reader: centi-degree 'c' fields, instances, floats, strings).
ARDUPLANE_FORMATS = {f.name: f for f in (
    _f(129, "PARM", "QNff", "TimeUS,Name,Value,Default"),
    _f(130, "GPS", "QBBIHBcLLeffffB", "TimeUS,I,Status,GMS,GWk,NSats,HDop,Lat,Lng,Alt,Spd,GCrs,VZ,Yaw,U"),
    _f(131, "MSG", "QZ", "TimeUS,Message"),
    _f(132, "RCIN", "QHHHHHHHHHHHHHH", "TimeUS,C1,C2,C3,C4,C5,C6,C7,C8,C9,C10,C11,C12,C13,C14"),
    _f(133, "RCOU", "QHHHHHHHHHHHHHH", "TimeUS,C1,C2,C3,C4,C5,C6,C7,C8,C9,C10,C11,C12,C13,C14"),
    _f(134, "BARO", "QBffcfIffB", "TimeUS,I,Alt,Press,Temp,CRt,SMS,Offset,GndTemp,Health"),
    _f(135, "ATT", "QccccCCCCB", "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,ErrRP,ErrYaw,AEKF"),
    _f(136, "MODE", "QMBB", "TimeUS,Mode,ModeNum,Rsn"),
    _f(137, "CTUN", "Qccccfffffff", "TimeUS,NavRoll,Roll,NavPitch,Pitch,ThO,RdrOut,ThD,As,SAs,E2T,GU"),
    _f(138, "ARSP", "QBffcffBBfB", "TimeUS,I,Airspeed,DiffPress,Temp,RawPress,Offset,U,H,Hfp,Pri"),
    _f(139, "BAT", "QBfffffcfB", "TimeUS,Inst,Volt,VoltR,Curr,CurrTot,EnrgTot,Temp,Res,RemPct"),
    _f(140, "XKF1", "QBccCfffffffffff", "TimeUS,C,Roll,Pitch,Yaw,VN,VE,VD,dPD,PN,PE,PD,GX,GY,GZ,OH"),
    _f(141, "XKF2", "QBfffffffffff", "TimeUS,C,AX,AY,AZ,VWN,VWE,MN,ME,MD,MX,MY,MZ"),
    _f(142, "POS", "QLLfff", "TimeUS,Lat,Lng,Alt,RelHomeAlt,RelOriginAlt"),
)}


def _cols(fmt: MessageFormat, n: int, **values) -> dict[str, np.ndarray]:
    """Every column of ``fmt`` for ``n`` messages, shape (n,) each: the given ones (scalars repeated), zeros for the rest."""
    unknown = set(values) - set(fmt.columns)
    if unknown:
        raise ValueError(f"{fmt.name} has no column(s) {', '.join(sorted(unknown))}")
    out = {}
    for c in fmt.columns:
        v = np.asarray(values.get(c, 0.0))
        out[c] = np.broadcast_to(v, (n,)) if v.ndim == 0 else v
    return out


def dataflash_batch(st: SensorStreams, *, omit: Sequence[str] = (), throttle_from: str = "CTUN", bat_instance: str = "Inst",
                    second_instances: bool = False, ekf: str = "XKF", arsp_every: int = 1,
                    ekf_every: int = 1) -> tuple[list[MessageFormat], dict]:
    """The DataFlash messages of ``st``: the formats used and one batch for :meth:`DataFlashWriter.write`.

    Parameters
    ----------
    st : SensorStreams
    omit : sequence of str
        Message names to leave out (``ARSP``, ``BAT``, ...), for logs that lack them.
    throttle_from : str
        ``CTUN`` (``ThO`` in percent) or ``RCOU`` (channel 3 PWM between SERVO3_MIN/MAX, no ``CTUN.ThO``).
    bat_instance : str
        The battery's instance field, ``Inst`` or ``Instance`` (firmware versions differ).
    second_instances : bool
        Also write a second GPS, barometer, airspeed sensor, battery and EKF core (instance 1, with
        values off by a lot), which the reader must ignore.
    ekf : str
        ``XKF`` (EKF3) or ``NKF`` (EKF2) message names for the wind estimate.
    arsp_every, ekf_every : int
        ARSP, and the EKF messages, on every ``n``-th row only (ArduPilot logs them slower than ATT).
    """
    F = dict(ARDUPLANE_FORMATS)
    if bat_instance != "Inst":
        b = F["BAT"]
        F["BAT"] = MessageFormat(b.type_id, "BAT", b.format, tuple(bat_instance if c == "Inst" else c for c in b.columns))
    if ekf == "NKF":
        for k in ("XKF1", "XKF2"):
            x = F.pop(k)
            F["N" + k[1:]] = MessageFormat(x.type_id, "N" + k[1:], x.format, x.columns)
    us = lambda t: np.round(np.asarray(t) * 1e6)  # noqa: E731
    t, n = st.row_t_s, st.row_t_s.size
    g, ng = st.gps_t_s, st.gps_t_s.size
    lat, lon = _lat_lon(st.north_m, st.east_m)
    hdg = math.degrees(st.heading_rad) % 360
    truth_pitch = np.degrees(st.truth.pitch_rad)
    batch: dict[str, dict] = {}

    def add(name: str, n_: int, **values) -> None:
        if name not in omit:
            batch[name] = _cols(F[name], n_, **values)

    add("MSG", 1, TimeUS=us([1.0]), Message=["ArduPlane V4.5.7 (synthetic log, model.logs.synth_autopilot)"])
    params = [("RCMAP_THROTTLE", 3.0), ("SERVO3_MIN", 1000.0), ("SERVO3_MAX", 2000.0), ("ARSPD_TYPE", 1.0)]
    add("PARM", len(params), TimeUS=us(1.0 + 1e-3 * np.arange(len(params))), Name=[p for p, _ in params],
        Value=[v for _, v in params])
    mode_t = np.array([max(tm, 1.5) for tm, _ in st.modes])
    nums = np.array([ARDUPLANE_MODES[m] for _, m in st.modes])
    add("MODE", len(st.modes), TimeUS=us(mode_t), Mode=nums, ModeNum=nums, Rsn=1)
    add("ATT", n, TimeUS=us(t), DesPitch=truth_pitch, Pitch=np.degrees(st.pitch_rad), DesYaw=hdg, Yaw=hdg)
    thr_pct = st.throttle * 100.0
    add("CTUN", n, TimeUS=us(t), NavPitch=truth_pitch, Pitch=np.degrees(st.pitch_rad),
        ThO=thr_pct if throttle_from == "CTUN" else np.zeros(n), ThD=thr_pct, As=st.airspeed_m_s)
    if throttle_from == "RCOU":
        batch.get("CTUN", {}).pop("ThO", None)
        if "CTUN" in batch:  # a CTUN without ThO: drop the column from the format too
            c = F["CTUN"]
            keep = [i for i, col in enumerate(c.columns) if col != "ThO"]
            F["CTUN"] = MessageFormat(c.type_id, "CTUN", "".join(c.format[i] for i in keep), tuple(c.columns[i] for i in keep))
        add("RCOU", n, TimeUS=us(t), C1=1500.0, C2=1500.0, C3=1000.0 + 1000.0 * st.throttle, C4=1500.0)
    add("BARO", n, TimeUS=us(t), I=0, Alt=st.altitude_m, Press=101325.0 - 12.0 * st.altitude_m, Temp=15.0, Health=1)
    add("GPS", ng, TimeUS=us(g), I=0, Status=3, GMS=(g * 1e3) % 604_800_000, GWk=2300, NSats=14, HDop=0.8,
        Lat=lat, Lng=lon, Alt=_HOME[2] + np.interp(g, t, st.altitude_m), Spd=st.ground_speed_m_s, GCrs=hdg, U=1)
    a, e = slice(None, None, arsp_every), slice(None, None, ekf_every)
    add("ARSP", t[a].size, TimeUS=us(t[a]), I=0, Airspeed=st.airspeed_m_s[a], Temp=15.0, U=1, H=1, Pri=1)
    if st.voltage_V is not None:
        add("BAT", n, TimeUS=us(t), **{bat_instance: 0}, Volt=st.voltage_V, VoltR=st.voltage_V, Curr=st.current_A)
    vn = np.interp(t, g, st.ground_speed_m_s) * math.cos(st.heading_rad)
    ve = np.interp(t, g, st.ground_speed_m_s) * math.sin(st.heading_rad)
    k1, k2 = ("XKF1", "XKF2") if ekf == "XKF" else ("NKF1", "NKF2")
    add(k1, t[e].size, TimeUS=us(t[e]), C=0, Pitch=np.degrees(st.pitch_rad[e]), Yaw=hdg, VN=vn[e], VE=ve[e])
    add(k2, t[e].size, TimeUS=us(t[e]), C=0, VWN=st.wind_n_m_s[e], VWE=st.wind_e_m_s[e])
    if second_instances:  # instance 1 of everything, far off: a reader that mixes instances fails the tests
        for name, inst, over in (("GPS", "I", {"Spd": 50.0}), ("BARO", "I", {"Alt": 500.0}), ("ARSP", "I", {"Airspeed": 60.0}),
                                 (k1, "C", {"VN": 40.0, "VE": 40.0}), (k2, "C", {"VWN": 20.0, "VWE": -20.0})):
            if name in batch:
                second = {c: np.array(v, copy=True) for c, v in batch[name].items()}
                second[inst] = np.ones(len(second["TimeUS"]))
                second.update({c: np.full(len(second["TimeUS"]), v) for c, v in over.items()})
                batch[name + "#1"] = second
        if "BAT" in batch:
            second = {c: np.array(v, copy=True) for c, v in batch["BAT"].items()}
            second[bat_instance] = np.ones(n)
            second["Volt"] = np.full(n, 3.0)
            batch["BAT#1"] = second
    # instance-1 copies are messages of the same type: merge them in by time
    for key in [k for k in batch if "#" in k]:
        base = key.split("#")[0]
        merged = {c: np.concatenate([np.asarray(batch[base][c]), np.asarray(batch[key][c])]) for c in batch[base]}
        order = np.argsort(merged["TimeUS"], kind="stable")
        batch[base] = {c: v[order] for c, v in merged.items()}
        del batch[key]
    return [F[name] for name in F if name in batch], batch


def write_dataflash(st: SensorStreams, path: str | Path, *, text: bool = False, **options) -> Path:
    """Write ``st`` as a DataFlash log: binary (``.bin``) or, with ``text``, the text format (``.log``).

    ``options`` go to :func:`dataflash_batch`. Returns the path.
    """
    formats, batch = dataflash_batch(st, **options)
    path = Path(path)
    if text:
        out = io.StringIO()
        DataFlashWriter(out, formats, text=True).write(batch)
        path.write_text(out.getvalue(), encoding="ascii")
    else:
        with open(path, "wb") as f:
            DataFlashWriter(f, formats).write(batch)
    return path


# --------------------------------------------------------------------------------------------------
# MAVLink telemetry


#: Unix time when the synthetic autopilot booted (2024-05-06 12:00 UTC): a tlog's clock is Unix time.
UNIX_AT_BOOT_S = 1_714_996_800.0


def write_tlog(st: SensorStreams, path: str | Path, *, mavlink2: bool = True, omit: Sequence[str] = (),
               throttle_from: str = "VFR_HUD", wind_every: int = 2, status_hz: float = 2.0, airspeed_sensor: bool = True) -> Path:
    """Write ``st`` as the telemetry a ground station records: ArduPlane's streams plus the station's own heartbeat.

    Parameters
    ----------
    st : SensorStreams
    mavlink2 : bool
        MAVLink 2 framing (else MAVLink 1).
    omit : sequence of str
        Message names to leave out (``VFR_HUD``, ``SYS_STATUS``, ...).
    throttle_from : str
        ``VFR_HUD`` (``throttle`` in percent) or ``SERVO_OUTPUT_RAW`` (also ``servo3_raw`` PWM between
        the SERVO3_MIN/MAX sent as parameters).
    wind_every : int
        WIND on every ``wind_every``-th row.
    status_hz : float
        Rate of HEARTBEAT and SYS_STATUS [Hz].
    airspeed_sensor : bool
        Whether SYS_STATUS reports an airspeed (differential pressure) sensor; without one ArduPilot's
        ``VFR_HUD.airspeed`` is an estimate.

    Returns the path.
    """
    from model.logs.tlog_writer import TlogWriter

    path = Path(path)
    out = io.BytesIO()
    w = TlogWriter(out, mavlink2=mavlink2)
    d = w.dialect
    veh, gcs = w.encoder(1, 1), w.encoder(255, 190)
    t, n = st.row_t_s, st.row_t_s.size
    fix = st.fix_index()
    gs = st.ground_speed_m_s[fix]
    north = np.interp(t, st.gps_t_s, st.north_m)
    east = np.interp(t, st.gps_t_s, st.east_m)
    lat, lon = _lat_lon(north, east)
    yaw = math.atan2(math.sin(st.heading_rad), math.cos(st.heading_rad))
    hdg = math.degrees(st.heading_rad) % 360
    msgs: list[tuple[float, int, int, object]] = []  # time since boot [s], system, component, message

    def add(name: str, ts: float, system: int, component: int, msg: object) -> None:
        if name not in omit:
            msgs.append((ts, system, component, msg))

    mode_t = np.array([tm for tm, _ in st.modes])
    mode_n = [ARDUPLANE_MODES[m] for _, m in st.modes]
    beat_t = np.union1d(np.arange(0.5, t[-1] + 1e-9, 1.0 / status_hz), np.maximum(mode_t, 0.5))
    flags = d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | d.MAV_MODE_FLAG_SAFETY_ARMED | d.MAV_MODE_FLAG_STABILIZE_ENABLED
    for tb in beat_t:
        custom = mode_n[max(int(np.searchsorted(mode_t, tb, side="right")) - 1, 0)]
        add("HEARTBEAT", tb, 1, 1, veh.heartbeat_encode(d.MAV_TYPE_FIXED_WING, d.MAV_AUTOPILOT_ARDUPILOTMEGA, flags, custom,
                                                         d.MAV_STATE_ACTIVE))
        add("HEARTBEAT", tb + 0.01, 255, 190, gcs.heartbeat_encode(d.MAV_TYPE_GCS, d.MAV_AUTOPILOT_INVALID, 0, 0, 0))
    for k, (name, value) in enumerate((("RCMAP_THROTTLE", 3.0), ("SERVO3_MIN", 1000.0), ("SERVO3_MAX", 2000.0))):
        add("PARAM_VALUE", 2.0 + 0.01 * k, 1, 1, veh.param_value_encode(name.encode(), value, d.MAV_PARAM_TYPE_REAL32, 3, k))
    present = (d.MAV_SYS_STATUS_SENSOR_3D_GYRO | d.MAV_SYS_STATUS_SENSOR_3D_ACCEL | d.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
               | d.MAV_SYS_STATUS_SENSOR_GPS | (d.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE if airspeed_sensor else 0))
    for ts in np.arange(t[0], t[-1] + 1e-9, 1.0 / status_hz):
        i = int(np.argmin(np.abs(t - ts)))
        volt = int(round(st.voltage_V[i] * 1e3)) if st.voltage_V is not None else 65535
        curr = int(round(st.current_A[i] * 1e2)) if st.current_A is not None else -1
        add("SYS_STATUS", float(t[i]) + 1e-4, 1, 1, veh.sys_status_encode(present, present, present, 300, volt, curr, -1, 0, 0, 0, 0, 0, 0))
    for i in range(n):
        ts, ms = float(t[i]), int(round(t[i] * 1e3))
        add("ATTITUDE", ts, 1, 1, veh.attitude_encode(ms, 0.0, float(st.pitch_rad[i]), yaw, 0.0, 0.0, 0.0))
        add("VFR_HUD", ts, 1, 1, veh.vfr_hud_encode(float(st.airspeed_m_s[i]), float(gs[i]), int(round(hdg)),
                                                    int(round(st.throttle[i] * 100)), float(_HOME[2] + st.altitude_m[i]),
                                                    float(st.truth.vh_m_s[i])))
        vn, ve = gs[i] * math.cos(st.heading_rad), gs[i] * math.sin(st.heading_rad)
        add("GLOBAL_POSITION_INT", ts, 1, 1, veh.global_position_int_encode(
            ms, int(round(lat[i] * 1e7)), int(round(lon[i] * 1e7)), int(round((_HOME[2] + st.altitude_m[i]) * 1e3)),
            int(round(st.altitude_m[i] * 1e3)), int(round(vn * 100)), int(round(ve * 100)),
            int(round(-st.truth.vh_m_s[i] * 100)), int(round(hdg * 100)) % 36000))
        if throttle_from == "SERVO_OUTPUT_RAW":
            pwm = int(round(1000 + 1000 * st.throttle[i]))
            add("SERVO_OUTPUT_RAW", ts, 1, 1, veh.servo_output_raw_encode(int(round(t[i] * 1e6)) % 2**32, 0, 1500, 1500, pwm,
                                                                          1500, 0, 0, 0, 0))
        if i % wind_every == 0:
            wn, we = float(st.wind_n_m_s[i]), float(st.wind_e_m_s[i])
            wind_dir = math.degrees(math.atan2(-we, -wn)) % 360  # where the wind comes from
            add("WIND", ts + 1e-4, 1, 1, veh.wind_encode(wind_dir, math.hypot(wn, we), 0.0))
    msgs.sort(key=lambda m: m[0])
    for ts, system, component, msg in msgs:
        w.write(UNIX_AT_BOOT_S + ts, system, component, msg)
    path.write_bytes(out.getvalue())
    return path


# --------------------------------------------------------------------------------------------------
# PX4 ULog


#: PX4 navigation state (vehicle_status.nav_state) written for each ArduPlane mode: the closest PX4 mode.
PX4_NAV_STATE = {"MANUAL": 0, "FBWA": 1, "FBWB": 1, "CRUISE": 2, "AUTO": 3, "LOITER": 4, "CIRCLE": 4, "RTL": 5, "ACRO": 10,
                 "GUIDED": 14, "STABILIZE": 15, "TAKEOFF": 17}


def _ulog_topics():
    from model.logs.ulog_writer import Topic

    ts = ("uint64_t", "timestamp")
    sample = ("uint64_t", "timestamp_sample")
    f = lambda *names: tuple(("float", n) for n in names)  # noqa: E731
    return {t.name: t for t in (
        Topic("vehicle_attitude", (ts, sample, ("float[4]", "q"), ("float[4]", "delta_q_reset"), ("uint8_t", "quat_reset_counter"))),
        Topic("vehicle_local_position", (ts, sample, ("bool", "xy_valid"), ("bool", "z_valid"), ("bool", "v_xy_valid"),
                                         ("bool", "v_z_valid")) + f("x", "y", "z", "vx", "vy", "vz", "heading")),
        Topic("vehicle_air_data", (ts, sample) + f("baro_alt_meter", "baro_temp_celcius", "baro_pressure_pa", "rho")),
        Topic("airspeed_validated", (ts,) + f("indicated_airspeed_m_s", "calibrated_airspeed_m_s", "true_airspeed_m_s")
              + (("uint8_t", "selected_airspeed_index"),)),
        Topic("vehicle_thrust_setpoint", (ts, sample, ("float[3]", "xyz"))),
        Topic("actuator_controls_0", (ts, sample, ("float[8]", "control"))),
        Topic("battery_status", (ts,) + f("voltage_v", "voltage_filtered_v", "current_a", "current_filtered_a", "discharged_mah",
                                          "remaining") + (("uint8_t", "cell_count"), ("bool", "connected"))),
        Topic("vehicle_status", (ts, ("uint8_t", "nav_state"), ("uint8_t", "arming_state"), ("uint8_t", "vehicle_type"),
                                 ("bool", "is_vtol"))),
        Topic("wind", (ts, sample) + f("windspeed_north", "windspeed_east", "variance_north", "variance_east")),
    )}


def write_ulog(st: SensorStreams, path: str | Path, *, omit: Sequence[str] = (), throttle_from: str = "vehicle_thrust_setpoint",
               airspeed_every: int = 1) -> Path:
    """Write ``st`` as a PX4 ULog (a fixed-wing PX4's topics, modes as the closest PX4 navigation states).

    Parameters
    ----------
    st : SensorStreams
    omit : sequence of str
        Topics to leave out.
    throttle_from : str
        ``vehicle_thrust_setpoint`` (``xyz[0]``, PX4 1.14+) or ``actuator_controls_0`` (``control[3]``, older).
    airspeed_every : int
        ``airspeed_validated`` on every ``airspeed_every``-th row.

    Returns the path.
    """
    from model.logs.ulog_writer import ULogWriter

    topics = _ulog_topics()
    drop = set(omit) | ({"actuator_controls_0"} if throttle_from == "vehicle_thrust_setpoint" else {"vehicle_thrust_setpoint"})
    topics = {k: v for k, v in topics.items() if k not in drop}
    t, n = st.row_t_s, st.row_t_s.size
    us = np.round(t * 1e6).astype(np.int64)
    fix = st.fix_index()
    gs = st.ground_speed_m_s[fix]
    c, s = math.cos(st.heading_rad), math.sin(st.heading_rad)
    half_p, half_y = st.pitch_rad / 2, st.heading_rad / 2
    q = np.column_stack([np.cos(half_p) * math.cos(half_y), -np.sin(half_p) * math.sin(half_y),
                         np.sin(half_p) * math.cos(half_y), np.cos(half_p) * math.sin(half_y)])  # roll 0, then pitch, yaw
    z = np.zeros(n)
    data: dict[str, dict] = {
        "vehicle_attitude": {"timestamp": us, "timestamp_sample": us, "q": q, "delta_q_reset": np.zeros((n, 4)), "quat_reset_counter": z},
        "vehicle_local_position": {"timestamp": us, "timestamp_sample": us, "xy_valid": z + 1, "z_valid": z + 1, "v_xy_valid": z + 1,
                                   "v_z_valid": z + 1, "x": np.interp(t, st.gps_t_s, st.north_m),
                                   "y": np.interp(t, st.gps_t_s, st.east_m), "z": -st.altitude_m, "vx": gs * c, "vy": gs * s,
                                   "vz": -st.truth.vh_m_s, "heading": z + st.heading_rad},
        "vehicle_air_data": {"timestamp": us, "timestamp_sample": us, "baro_alt_meter": _HOME[2] + st.altitude_m,
                             "baro_temp_celcius": z + 15, "baro_pressure_pa": 101325 - 12 * st.altitude_m, "rho": z + 1.225},
        "vehicle_status": {},
        "wind": {"timestamp": us, "timestamp_sample": us, "windspeed_north": st.wind_n_m_s, "windspeed_east": st.wind_e_m_s,
                 "variance_north": z + 0.01, "variance_east": z + 0.01},
    }
    a = slice(None, None, airspeed_every)
    data["airspeed_validated"] = {"timestamp": us[a], "indicated_airspeed_m_s": st.airspeed_m_s[a],
                                  "calibrated_airspeed_m_s": st.airspeed_m_s[a], "true_airspeed_m_s": st.airspeed_m_s[a],
                                  "selected_airspeed_index": z[a] + 1}
    if throttle_from == "vehicle_thrust_setpoint":
        data["vehicle_thrust_setpoint"] = {"timestamp": us, "timestamp_sample": us, "xyz": np.column_stack([st.throttle, z, z])}
    else:
        ctl = np.zeros((n, 8))
        ctl[:, 3] = st.throttle
        data["actuator_controls_0"] = {"timestamp": us, "timestamp_sample": us, "control": ctl}
    if st.voltage_V is not None:
        data["battery_status"] = {"timestamp": us, "voltage_v": st.voltage_V, "voltage_filtered_v": st.voltage_V,
                                  "current_a": st.current_A, "current_filtered_a": st.current_A, "discharged_mah": z,
                                  "remaining": z + 0.8, "cell_count": z + 3, "connected": z + 1}
    else:
        topics.pop("battery_status", None)
    beats = np.union1d(np.arange(1.0, t[-1], 1.0), [max(tm, 1.0) for tm, _ in st.modes])
    mode_t = np.array([tm for tm, _ in st.modes])
    nav = np.array([PX4_NAV_STATE[st.modes[max(int(np.searchsorted(mode_t, b, side="right")) - 1, 0)][1]] for b in beats])
    data["vehicle_status"] = {"timestamp": np.round(beats * 1e6).astype(np.int64), "nav_state": nav,
                              "arming_state": np.full(beats.size, 2), "vehicle_type": np.full(beats.size, 2), "is_vtol": np.zeros(beats.size)}
    data = {k: v for k, v in data.items() if k in topics}
    path = Path(path)
    with open(path, "wb") as fh:
        w = ULogWriter(fh, list(topics.values()), start_us=int(us[0]) - 1000, info={"sys_name": "PX4", "ver_hw": "SYNTHETIC"})
        w.write(data)
    return path


# --------------------------------------------------------------------------------------------------
# the shipped samples


def write_sample_files(out_dir: str | Path) -> list[Path]:
    """Write the ``.bin`` and ``.tlog`` versions of the sample logs of :data:`AUTOPILOT_SAMPLES` into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for spec in sample_specs():
        if spec.name in AUTOPILOT_SAMPLES:
            st = sensor_streams(spec, modes=AUTOPILOT_SAMPLES[spec.name])
            # GPS is there: no EKF velocities; airspeed at ~10 Hz, the EKF's wind at ~5 Hz, as ArduPlane logs them
            written.append(write_dataflash(st, out / f"{spec.name}.bin", omit=("XKF1",), arsp_every=max(1, round(spec.row_rate_hz / 10)),
                                           ekf_every=max(1, round(spec.row_rate_hz / 5))))
            written.append(write_tlog(st, out / f"{spec.name}.tlog"))
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m model.logs.synth_autopilot [--out DIR]``: rewrite the sample logs' ``.bin`` and ``.tlog`` versions."""
    ap = argparse.ArgumentParser(prog="python -m model.logs.synth_autopilot", description=main.__doc__)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[2] / "sample_logs"),
                    help="directory to write (default: the repository's sample_logs/)")
    args = ap.parse_args(argv)
    write_sample_files(args.out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
