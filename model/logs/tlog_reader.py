"""Reading a MAVLink telemetry log (``.tlog``) with pymavlink's mavutil.

A telemetry log holds what the ground station received: every packet with the time it arrived (8
bytes, microseconds of Unix time), from the vehicle and from the station itself. mavutil
memory-maps the file, indexes where each message type is, and decodes only the types asked for.
Only the vehicle's packets are used: the system and component of the first heartbeat that is not a
ground station's. The fields (:data:`SOURCES`, first one the log has wins; ``--columns
KEY=MESSAGE.field`` picks another):

======================  ===========================================================  ==========
field                   messages, in order of preference                             unit
======================  ===========================================================  ==========
pitch                   ``ATTITUDE.pitch``                                           rad
ground speed            ``VFR_HUD.groundspeed``, else ``GLOBAL_POSITION_INT.vx/vy``  m/s, cm/s
altitude                ``GLOBAL_POSITION_INT.relative_alt``, ``VFR_HUD.alt``        mm, m
throttle                ``VFR_HUD.throttle``, else ``SERVO_OUTPUT_RAW`` PWM          %, us
airspeed                ``VFR_HUD.airspeed`` (only with an airspeed sensor)          m/s
battery                 ``SYS_STATUS.voltage_battery/current_battery``,               mV, cA
                        ``BATTERY_STATUS.voltages[0]/current_battery``
EKF wind                ``WIND.direction/speed`` (ArduPilot)                         deg, m/s
======================  ===========================================================  ==========

Time is the arrival time of each packet, the only clock every message shares (``VFR_HUD`` carries
none of its own). ArduPilot sends ``VFR_HUD.airspeed`` even without an airspeed sensor (then an
estimate from the ground speed and the wind): it is used only when ``SYS_STATUS`` reports a
differential-pressure sensor. Flight modes come from the vehicle's ``HEARTBEAT``.
"""

from __future__ import annotations

import math
import os
from datetime import datetime, timezone

import numpy as np

from model.logs.detect import is_tlog
from model.logs.flight_log import FlightLog, LogError
from model.logs.message_log import Progress, Series, Source, build_log, pick_sources, pwm_throttle
from model.logs.source import source_path

__all__ = ["read_tlog", "SOURCES"]

_S = Source
_WIND_HOW_N = "-speed cos(direction), direction being where the wind comes from [deg]"
#: Field key -> the message fields that can feed it, best first.
SOURCES: dict[str, tuple[Source, ...]] = {
    "pitch": (_S("pitch", "ATTITUDE", "pitch", "rad"),),
    "speed": (_S("speed", "VFR_HUD", "groundspeed", "m/s"),),
    "vn": (_S("vn", "GLOBAL_POSITION_INT", "vx", "cm/s"),),
    "ve": (_S("ve", "GLOBAL_POSITION_INT", "vy", "cm/s"),),
    "altitude": (_S("altitude", "GLOBAL_POSITION_INT", "relative_alt", "mm"), _S("altitude", "VFR_HUD", "alt", "m")),
    "throttle": (_S("throttle", "VFR_HUD", "throttle", "percent"), _S("throttle", "SERVO_OUTPUT_RAW", "servo3_raw", "fraction"),
                 _S("throttle", "RC_CHANNELS", "chan3_raw", "fraction")),
    "airspeed": (_S("airspeed", "VFR_HUD", "airspeed", "m/s"),),
    "voltage": (_S("voltage", "SYS_STATUS", "voltage_battery", "mV"), _S("voltage", "BATTERY_STATUS", "voltages", "mV")),
    "current": (_S("current", "SYS_STATUS", "current_battery", "cA"), _S("current", "BATTERY_STATUS", "current_battery", "cA")),
    "wind_n": (_S("wind_n", "WIND", "speed", "m/s", _WIND_HOW_N),),
    "wind_e": (_S("wind_e", "WIND", "speed", "m/s", _WIND_HOW_N.replace("cos", "sin")),),
}
_UNKNOWN = {"voltage_battery": 65535, "current_battery": -1, "voltages": 65535}  # what MAVLink sends for "not measured"


def read_tlog(source: str | os.PathLike | bytes, *, columns: dict[str, str], units: dict[str, str], name: str | None,
              max_bytes: int, max_gap_s: float, rate_hz: float | None, progress: Progress | None = None) -> FlightLog:
    """Read one MAVLink telemetry log (the arguments of :func:`model.logs.load.load_log`, checked).

    ``columns`` names message fields (``altitude=VFR_HUD.alt``); ``units`` overrides their units.

    Raises
    ------
    LogError
        For a file that is not a telemetry log, one without a vehicle or without the messages a
        flight model needs (naming them, and those the log has), and anything the shared checks refuse.
    """
    from pymavlink import mavutil

    with source_path(source, name, max_bytes, "MAVLink telemetry") as (label, path, size):
        with open(path, "rb") as f:
            head = f.read(4096)
        if size == 0:
            raise LogError(f"{label}: empty file (no MAVLink packets)")
        if not is_tlog(head):
            raise LogError(f"{label}: not a MAVLink telemetry log: it does not start with an 8-byte time stamp "
                           f"and a packet start byte fe/fd (found {head[:10].hex(' ')})")

        def indexed(pct: int) -> None:
            if progress is not None:
                progress(size * pct // 200, size)

        conn = mavutil.mavmmaplog(str(path), progress_callback=indexed)
        try:
            return _read(label, conn, mavutil, columns, units, max_gap_s, rate_hz, progress, size)
        finally:
            conn.close()


def _read(label: str, conn, mavutil, columns: dict[str, str], units: dict[str, str], max_gap_s: float,
          rate_hz: float | None, progress: Progress | None, size: int) -> FlightLog:
    available = {name: list(mavutil.mavlink.mavlink_map[mid].fieldnames) for name, mid in conn.name_to_id.items()
                 if conn.counts.get(mid, 0)}
    vehicle = _vehicle(label, conn, mavutil.mavlink)
    notes = [f"MAVLink telemetry: the vehicle is system {vehicle[0]}, component {vehicle[1]}"]
    table = dict(SOURCES)
    if "airspeed" not in columns and "SYS_STATUS" in available and not _has_airspeed_sensor(conn, vehicle, mavutil.mavlink):
        table.pop("airspeed")
        notes.append("VFR_HUD.airspeed left out: SYS_STATUS reports no airspeed sensor (ArduPilot then sends an estimate)")
    sources, explicit = pick_sources(label, available, table, columns, units, "MAVLink telemetry")
    if sources.get("airspeed") and "SYS_STATUS" not in available:
        notes.append("VFR_HUD.airspeed used without a SYS_STATUS to tell a sensor from ArduPilot's estimate")
    fields: dict[str, list[str]] = {}
    for s in sources.values():
        wanted = fields.setdefault(s.message, [])
        for f in (("direction", "speed") if s.message == "WIND" else (s.field,)):
            if f not in wanted:
                wanted.append(f)
    types = list(fields) + [t for t in ("HEARTBEAT", "PARAM_VALUE") if t in available and t not in fields]
    rows: dict[str, list[list[float]]] = {m: [] for m in fields}
    modes: list[tuple[float, str]] = []
    params: dict[str, float] = {}
    n = 0
    while True:
        m = conn.recv_match(type=types)
        if m is None:
            break
        if (m.get_srcSystem(), m.get_srcComponent()) != vehicle:
            continue
        n += 1
        kind = m.get_type()
        if kind == "HEARTBEAT":
            mode = mavutil.mode_string_v10(m)
            if not modes or modes[-1][1] != mode:
                modes.append((float(m._timestamp), mode))
        elif kind == "PARAM_VALUE":
            params[str(m.param_id).rstrip("\x00")] = float(m.param_value)
        if kind in rows:
            rows[kind].append([float(m._timestamp)] + [_value(m, f) for f in fields[kind]])
        if progress is not None and n % 4096 == 0:
            progress(size // 2 + int(conn.offset) * (size - size // 2) // max(size, 1), size)
    notes.insert(0, f"MAVLink telemetry log: {n} packets of the vehicle decoded ({', '.join(types)}) "
                    f"of {sum(conn.counts.values())} in the file")
    series: dict[str, Series] = {}
    for key, s in sources.items():
        a = np.asarray(rows[s.message], dtype=float).reshape(-1, 1 + len(fields[s.message]))
        if not a.size:
            raise LogError(f"{label}: no {s.message} packet from the vehicle (system {vehicle[0]}); the packets there are from other senders")
        t = a[:, 0]
        col = lambda f: a[:, 1 + fields[s.message].index(f)]  # noqa: E731
        if s.message == "WIND":
            toward = np.radians(col("direction")) + math.pi
            v = col("speed") * (np.cos(toward) if key == "wind_n" else np.sin(toward))
        else:
            v = col(s.field)
        if key == "throttle" and s.message in ("SERVO_OUTPUT_RAW", "RC_CHANNELS"):
            ch = int(params.get("RCMAP_THROTTLE", 3))
            prefix = f"SERVO{ch}_" if s.message == "SERVO_OUTPUT_RAW" else f"RC{ch}_"
            s, v = pwm_throttle(label, s, v, prefix + "MIN", prefix + "MAX", params)
        series[key] = Series(s, t, v)
    if sources["throttle"].message != "VFR_HUD" and "throttle" not in explicit:
        notes.append(f"throttle from {sources['throttle'].name}: the log has no VFR_HUD")

    def stamp(t: float) -> str:
        return "received " + datetime.fromtimestamp(t, timezone.utc).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3] + " UTC"

    return build_log(label, series, explicit, modes=modes, time_source="tlog arrival time", stamp=stamp,
                     messages_read=n, rate_hz=rate_hz, max_gap_s=max_gap_s, notes=notes)


def _value(m, f: str) -> float:
    """Field ``f`` of ``m`` as a float, NaN where MAVLink says "not measured"; of an array, its first element."""
    v = getattr(m, f)
    if isinstance(v, (list, tuple)):
        v = v[0] if v else float("nan")
    v = float(v)
    return float("nan") if _UNKNOWN.get(f) == v else v


def _vehicle(label: str, conn, dialect) -> tuple[int, int]:
    """System and component of the first heartbeat that is not a ground station's (the conn rewound after)."""
    found = None
    while True:
        m = conn.recv_match(type=["HEARTBEAT"])
        if m is None:
            break
        if m.type != dialect.MAV_TYPE_GCS and m.autopilot != dialect.MAV_AUTOPILOT_INVALID:
            found = (m.get_srcSystem(), m.get_srcComponent())
            break
    conn.rewind()
    if found is None:
        raise LogError(f"{label}: no vehicle in the log: no HEARTBEAT from an autopilot (only ground stations, or none)")
    return found


def _has_airspeed_sensor(conn, vehicle: tuple[int, int], dialect) -> bool:
    """Whether the vehicle's first SYS_STATUS reports a differential-pressure (airspeed) sensor, present and enabled."""
    found = False
    while True:
        m = conn.recv_match(type=["SYS_STATUS"])
        if m is None:
            break
        if (m.get_srcSystem(), m.get_srcComponent()) == vehicle:
            bit = dialect.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
            found = bool(m.onboard_control_sensors_present & m.onboard_control_sensors_enabled & bit)
            break
    conn.rewind()
    return found
