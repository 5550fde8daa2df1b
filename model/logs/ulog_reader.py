"""Reading a PX4 ULog (``.ulg``) with pyulog.

pyulog reads the file once, piece by piece, and keeps the samples of the topics asked for only (as
numpy arrays), so a long log costs the few topics a flight model needs. The fields
(:data:`SOURCES`, first one the log has wins; ``--columns KEY=topic.field`` picks another):

======================  ================================================================  =====
field                   topics, in order of preference                                    unit
======================  ================================================================  =====
pitch                   ``vehicle_attitude.q``: asin(2 (q0 q2 - q3 q1))                   rad
ground speed            north/east from ``vehicle_local_position.vx/vy``                  m/s
altitude                ``-vehicle_local_position.z`` (NED), ``vehicle_air_data.baro_alt_meter``  m
throttle                ``vehicle_thrust_setpoint.xyz[0]`` (PX4 1.14+), ``actuator_controls_0.control[3]``  0..1
airspeed                ``airspeed_validated.true_airspeed_m_s``                          m/s
battery                 ``battery_status.voltage_v``, ``battery_status.current_a``        V, A
EKF wind                ``wind.windspeed_north/east`` (``wind_estimate`` before PX4 1.13)  m/s
======================  ================================================================  =====

Time is each topic's ``timestamp`` [us since boot]; topics with several instances are read at
instance 0. Flight modes are ``vehicle_status.nav_state``, named as PX4 names them.
"""

from __future__ import annotations

import contextlib
import io
import os
from typing import BinaryIO

import numpy as np

from model.logs.detect import is_ulog
from model.logs.flight_log import FlightLog, LogError
from model.logs.message_log import Progress, Series, Source, build_log, pick_sources
from model.logs.source import source_path

__all__ = ["read_ulog", "SOURCES", "NAV_STATES"]

_S = Source
#: Field key -> the topic fields that can feed it, best first.
SOURCES: dict[str, tuple[Source, ...]] = {
    "pitch": (_S("pitch", "vehicle_attitude", "q", "rad", "pitch = asin(2 (q[0] q[2] - q[3] q[1])), q = (w, x, y, z) body to NED"),),
    "vn": (_S("vn", "vehicle_local_position", "vx", "m/s"),),
    "ve": (_S("ve", "vehicle_local_position", "vy", "m/s"),),
    "altitude": (_S("altitude", "vehicle_local_position", "z", "m", "altitude = -z (NED: z points down)"),
                 _S("altitude", "vehicle_air_data", "baro_alt_meter", "m")),
    "throttle": (_S("throttle", "vehicle_thrust_setpoint", "xyz[0]", "fraction"),
                 _S("throttle", "actuator_controls_0", "control[3]", "fraction")),
    "airspeed": (_S("airspeed", "airspeed_validated", "true_airspeed_m_s", "m/s"),),
    "voltage": (_S("voltage", "battery_status", "voltage_v", "V"),),
    "current": (_S("current", "battery_status", "current_a", "A"),),
    "wind_n": (_S("wind_n", "wind", "windspeed_north", "m/s"), _S("wind_n", "wind_estimate", "windspeed_north", "m/s")),
    "wind_e": (_S("wind_e", "wind", "windspeed_east", "m/s"), _S("wind_e", "wind_estimate", "windspeed_east", "m/s")),
}
#: PX4's vehicle_status.nav_state values -> names.
NAV_STATES = {0: "MANUAL", 1: "ALTCTL", 2: "POSCTL", 3: "AUTO_MISSION", 4: "AUTO_LOITER", 5: "AUTO_RTL", 6: "POSITION_SLOW",
              10: "ACRO", 12: "DESCEND", 13: "TERMINATION", 14: "OFFBOARD", 15: "STAB", 17: "AUTO_TAKEOFF", 18: "AUTO_LAND",
              19: "AUTO_FOLLOW_TARGET", 20: "AUTO_PRECLAND", 21: "ORBIT", 22: "AUTO_VTOL_TAKEOFF"}


def read_ulog(source: str | os.PathLike | bytes, *, columns: dict[str, str], units: dict[str, str], name: str | None,
              max_bytes: int, max_gap_s: float, rate_hz: float | None, progress: Progress | None = None) -> FlightLog:
    """Read one PX4 ULog (the arguments of :func:`model.logs.load.load_log`, checked).

    ``columns`` names topic fields (``altitude=vehicle_air_data.baro_alt_meter``); ``units`` overrides their units.

    Raises
    ------
    LogError
        For a file that is not a ULog, one without the topics a flight model needs (naming them, and
        those the log has), and anything the shared checks refuse.
    """
    from pyulog import ULog
    from pyulog.core import ULogException

    with source_path(source, name, max_bytes, "ULog") as (label, path, size):
        with open(path, "rb") as f:
            head = f.read(16)
        if size == 0:
            raise LogError(f"{label}: empty file (no ULog header)")
        if not is_ulog(head):
            raise LogError(f"{label}: not a PX4 ULog: it starts with bytes {head[:7].hex(' ')}, not the ULog magic "
                           "55 4c 6f 67 01 12 35 ('ULog' 01 12 35)")
        topics = sorted({s.message for group in SOURCES.values() for s in group}
                        | {c.split(".")[0] for c in columns.values()} | {"vehicle_status"})
        said = io.StringIO()
        with open(path, "rb") as raw, contextlib.redirect_stdout(said):  # pyulog prints its warnings
            counted = _Counting(raw, size, progress)
            try:
                ulog = ULog(counted, message_name_filter_list=topics)
            except (ULogException, ValueError, KeyError, IndexError) as exc:
                raise LogError(f"{label}: not a readable ULog ({type(exc).__name__}: {exc})") from None
        return _read(label, ulog, columns, units, max_gap_s, rate_hz, said.getvalue())


def _read(label: str, ulog, columns: dict[str, str], units: dict[str, str], max_gap_s: float, rate_hz: float | None,
          said: str) -> FlightLog:
    data = {(d.name, d.multi_id): d for d in ulog.data_list}
    available: dict[str, list[str]] = {}
    for (topic, inst), d in data.items():
        if inst == 0:
            names = list(d.data)
            available[topic] = names + sorted({f.split("[")[0] for f in names if "[" in f})  # "q" for q[0]..q[3]
    sources, explicit = pick_sources(label, available, SOURCES, columns, units, "ULog")
    notes = [f"PX4 ULog: topics read {', '.join(sorted({s.message for s in sources.values()}))}"]
    for topic in sorted({s.message for s in sources.values()}):
        n_inst = sum(1 for (t, _) in data if t == topic)
        if n_inst > 1:
            notes.append(f"{topic}: instance 0 of {n_inst}")
    series: dict[str, Series] = {}
    n_read = 0
    for key, s in sources.items():
        d = data[(s.message, 0)].data
        t = d["timestamp"].astype(float) * 1e-6
        if s.message == "vehicle_attitude" and s.field == "q":
            q0, q1, q2, q3 = (d[f"q[{i}]"].astype(float) for i in range(4))
            v = np.arcsin(np.clip(2.0 * (q0 * q2 - q3 * q1), -1.0, 1.0))
        else:
            v = d[s.field].astype(float)
            if s.message == "vehicle_local_position" and s.field == "z":
                v = -v
        series[key] = Series(s, t, v)
        n_read += t.size
    modes: list[tuple[float, str]] = []
    if ("vehicle_status", 0) in data:
        st = data[("vehicle_status", 0)].data
        for ts, nav in zip(st["timestamp"].astype(float) * 1e-6, st["nav_state"].astype(int)):
            modes.append((float(ts), NAV_STATES.get(int(nav), f"nav_state {int(nav)}")))
    if ulog.file_corruption:
        notes.append("pyulog found corrupt data in the file and skipped it")
    lines = [ln.strip() for ln in said.splitlines() if ln.strip()]
    if lines:
        notes.append(f"pyulog reported {len(lines)} problem(s) reading the file, the first: {lines[0][:160]}")
    return build_log(label, series, explicit, modes=modes, time_source="timestamp", stamp=lambda t: f"timestamp {t * 1e6:.0f}",
                     messages_read=n_read, rate_hz=rate_hz, max_gap_s=max_gap_s, notes=notes)


class _Counting:
    """A read-only file that reports how far it has been read (pyulog reads in many small pieces)."""

    _EVERY = 4 * 2**20  # report every 4 MB

    def __init__(self, raw: BinaryIO, size: int, progress: Progress | None) -> None:
        self._raw = io.BufferedReader(raw, buffer_size=2**20) if not isinstance(raw, io.BufferedReader) else raw
        self._size = size
        self._progress = progress
        self._next = self._EVERY

    def read(self, n: int = -1) -> bytes:
        out = self._raw.read(n)
        if self._progress is not None:
            pos = self._raw.tell()
            if pos >= self._next:
                self._next = pos + self._EVERY
                self._progress(pos, self._size)
        return out

    def seek(self, offset: int, whence: int = 0) -> int:
        return self._raw.seek(offset, whence)

    def tell(self) -> int:
        return self._raw.tell()

    def close(self) -> None:  # pyulog closes what it read; the caller's ``with`` closes the file
        pass
