"""Synthetic flight logs from known coefficients: the generator behind ``sample_logs/``.

A log is a sequence of phases (glide or climb at a held pitch and throttle) flown by the model itself
(:mod:`model.flight.integrate`, tight tolerances) from level flight, switching modes the seed's way
(inertial velocity conserved, :func:`model.flight.dynamics.reproject`), in a constant wind. The truth is
then measured the way the Robird's sensors would:

* GPS ground speed at ``gps_rate_hz`` (5 Hz) with white noise; between fixes the cell is left empty
  (export styles) or the last fix is repeated (the canonical style, like a logger that writes the
  latest value on every row);
* barometric altitude on every row with white noise;
* pitch with white jitter (the autopilot holding it);
* while climbing, the flapping oscillation: a sinusoid at ``flap_hz`` on pitch, GPS speed and
  altitude. It is superposed on the measurements with zero mean, which is exactly the seed's
  assumption (section 3.0.2: the stroke-averaged force is what moves the bird), so the coefficients
  behind a log are recoverable;
* battery voltage and current (optional) from a power model P(throttle) and a battery with internal
  resistance, with noise;
* airspeed (optional): the true airspeed with white noise and, while climbing, the flapping surge;
* the autopilot EKF's wind estimate (optional): the true wind as north/east components (moving-to,
  along the constant track ``heading_rad``) with white noise, and beside it the GPS velocity
  components, so a reader knows the track.

Three column styles write the same flight the way different exports do: ``canonical`` (the schema of
:mod:`model.logs.schema`, SI), ``ardupilot`` (``TimeUS``, ``GPS.Spd``, ``BARO.Alt``, ``ATT.Pitch`` in degrees,
``CTUN.ThO``, ``BAT.Volt``, ``BAT.Curr``; loads through the alias table) and ``custom`` (names no alias
knows, north/east velocities in km/h, altitude in ft, throttle in percent: it needs ``--columns`` and
``--units``, given in :data:`STYLE_OPTIONS`).

``python -m model.logs.synth [--out DIR]`` rewrites ``sample_logs/`` deterministically (fixed seeds);
the DataFlash and telemetry versions of the logs named in :data:`AUTOPILOT_SAMPLES` are written by
``python -m model.logs.synth_autopilot`` (:mod:`model.logs.synth_autopilot`, which builds on this module).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from model.flight.dynamics import ground_velocity, initial_state, mode_constants, reproject
from model.flight.integrate import FastIntegrator, RunStatus
from model.logs.schema import SCHEMA_MARKDOWN
from model.flight.params import Params, Wind, params_to_dict, validate_params
from model.flight.presets import get_preset
from model.flight.power import PowerModel, make_power_model

__all__ = [
    "Phase",
    "Noise",
    "LogSpec",
    "TrueFlight",
    "fly",
    "generate",
    "csv_text",
    "STYLES",
    "STYLE_OPTIONS",
    "AUTOPILOT_SAMPLES",
    "sample_specs",
    "write_sample_logs",
    "main",
]

STYLES = ("canonical", "ardupilot", "custom")

#: The ``columns`` and ``units`` arguments of :func:`model.logs.load.load_log` each style needs (the
#: canonical and ArduPilot styles load through the alias table alone).
STYLE_OPTIONS: dict[str, dict[str, str]] = {
    "canonical": {},
    "ardupilot": {},
    "custom": {
        "columns": "time=clock_ms,vn=vel_n_kmh,ve=vel_e_kmh,altitude=baro_ft,pitch=nose_deg,throttle=motor_pct",
        "units": "time=ms,vn=km/h,ve=km/h,altitude=ft,pitch=deg,throttle=percent",
    },
}

#: Sample logs also shipped as ArduPilot DataFlash (.bin) and MAVLink telemetry (.tlog), with the
#: flight modes written into them: time from the flight's start [s] (0: at boot) and ArduPlane mode.
#: The switch to CRUISE comes with the start of a climb, so the segments are the CSV's.
AUTOPILOT_SAMPLES: dict[str, tuple[tuple[float, str], ...]] = {
    "synthetic_glide_wind": ((0.0, "FBWA"),),
    "synthetic_climb_calm": ((0.0, "FBWA"), (32.0, "CRUISE")),
}

_SYNTH_INTEGRATOR = FastIntegrator(rtol=1e-9, atol=1e-9)


@dataclass(frozen=True)
class Phase:
    """One stretch of flight at a held pitch and throttle.

    Attributes
    ----------
    mode : str
        'glide' or 'climb'.
    pitch_rad : float
        Held pitch [rad].
    throttle : float
        Throttle [-], 0 for a glide.
    duration_s : float
        Length [s].
    """

    mode: str
    pitch_rad: float
    throttle: float
    duration_s: float

    def __post_init__(self) -> None:
        if self.mode not in ("glide", "climb"):
            raise ValueError(f"mode: expected 'glide' or 'climb', got {self.mode!r}")
        if not abs(self.pitch_rad) < math.pi / 2:
            raise ValueError(f"pitch_rad: must lie in (-pi/2, pi/2), got {self.pitch_rad!r}")
        if self.mode == "glide" and self.throttle != 0:
            raise ValueError("throttle: a glide has throttle 0")
        if self.mode == "climb" and not 0 < self.throttle <= 1:
            raise ValueError(f"throttle: a climb needs a throttle in (0, 1], got {self.throttle!r}")
        if not self.duration_s > 0:
            raise ValueError(f"duration_s: must be > 0, got {self.duration_s!r}")


@dataclass(frozen=True)
class Noise:
    """Sensor noise and the flapping oscillation (standard deviations unless stated).

    Attributes
    ----------
    gps_speed_m_s : GPS ground-speed noise [m/s]
    baro_m : barometric altitude noise [m]
    pitch_rad : attitude jitter [rad]
    flap_hz : flapping frequency while climbing [Hz]
    flap_pitch_rad, flap_speed_m_s, flap_heave_m : flapping amplitudes on pitch [rad], ground speed
        [m/s] and altitude [m]
    time_jitter_s : jitter of the row time stamps (uniform, +-) [s]
    voltage_V, current_A : battery sensor noise [V], [A]
    airspeed_m_s : airspeed sensor noise [m/s]
    ekf_wind_m_s : noise of the EKF's wind estimate, per component [m/s]
    """

    gps_speed_m_s: float = 0.15
    baro_m: float = 0.25
    pitch_rad: float = math.radians(0.7)
    flap_hz: float = 3.5
    flap_pitch_rad: float = math.radians(2.5)
    flap_speed_m_s: float = 0.3
    flap_heave_m: float = 0.02
    time_jitter_s: float = 0.0
    voltage_V: float = 0.03
    current_A: float = 0.2
    airspeed_m_s: float = 0.3
    ekf_wind_m_s: float = 0.3


@dataclass(frozen=True)
class LogSpec:
    """Everything behind one synthetic log.

    Attributes
    ----------
    name : str
        File stem.
    title : str
        One line saying what the log shows.
    phases : tuple of Phase
    truth : Params
        The coefficient sets and the wind the flight is flown with.
    seed : int
        Random seed of the measurement noise.
    style : str
        Column style, one of :data:`STYLES`.
    row_rate_hz, gps_rate_hz : float
        Row rate and GPS fix rate [Hz]; the ratio must be an integer.
    start_airspeed_m_s, start_altitude_m : float
        Level flight at the start [m/s], [m].
    heading_rad : float
        Constant track (for the north/east velocities of the custom style) [rad from north].
    with_power : bool
        Write battery voltage and current.
    with_airspeed : bool
        Write an airspeed column (``airspeed_m_s``; ``ARSP.Airspeed``; ``airspeed_kmh`` in km/h).
    with_ekf_wind : bool
        Write the EKF's wind (``wind_n_m_s``, ``wind_e_m_s``; ``XKF2.VWN``, ``XKF2.VWE``; ``wind_n``,
        ``wind_e``) and, in the canonical and ArduPilot styles, the GPS velocity north and east
        (``north_velocity_m_s``, ``east_velocity_m_s``; ``GPS.VelN``, ``GPS.VelE``) beside the speed.
    noise : Noise
    battery_V, battery_ohm : float
        Open-circuit voltage [V] and internal resistance [ohm] of the battery.
    """

    name: str
    title: str
    phases: tuple[Phase, ...]
    truth: Params
    seed: int = 0
    style: str = "canonical"
    row_rate_hz: float = 10.0
    gps_rate_hz: float = 5.0
    start_airspeed_m_s: float = 11.0
    start_altitude_m: float = 60.0
    heading_rad: float = 0.6
    with_power: bool = False
    with_airspeed: bool = False
    with_ekf_wind: bool = False
    noise: Noise = field(default_factory=Noise)
    battery_V: float = 11.8
    battery_ohm: float = 0.03

    def __post_init__(self) -> None:
        if self.style not in STYLES:
            raise ValueError(f"style: expected one of {', '.join(STYLES)}, got {self.style!r}")
        if not self.phases:
            raise ValueError("phases: a log needs at least one phase")
        ratio = self.row_rate_hz / self.gps_rate_hz
        if not (self.row_rate_hz > 0 and self.gps_rate_hz > 0 and abs(ratio - round(ratio)) < 1e-9 and ratio >= 1):
            raise ValueError("row_rate_hz / gps_rate_hz: must be an integer >= 1")
        validate_params(self.truth)

    @property
    def duration_s(self) -> float:
        return float(sum(p.duration_s for p in self.phases))


@dataclass
class TrueFlight:
    """The flight behind a log, sampled at the row times, arrays of shape (n,).

    Attributes
    ----------
    t_s : time [s]
    vx_m_s, vh_m_s : ground velocity [m/s]
    altitude_m : altitude [m]
    pitch_rad, throttle : held pitch [rad] and throttle [-]
    airspeed_m_s : airspeed [m/s]
    phase : index of the phase
    """

    t_s: np.ndarray
    vx_m_s: np.ndarray
    vh_m_s: np.ndarray
    altitude_m: np.ndarray
    pitch_rad: np.ndarray
    throttle: np.ndarray
    airspeed_m_s: np.ndarray
    phase: np.ndarray


def _power_model() -> PowerModel:
    # the seed's quadratic through 0 W, 79 W at 75 % and 126 W at 100 % (Table 4.1)
    return make_power_model("quadratic")


def fly(spec: LogSpec, t_s: np.ndarray) -> TrueFlight:
    """Fly the phases of ``spec`` and sample the truth at times ``t_s`` (shape (n,), from 0) [s].

    Raises
    ------
    ValueError
        If a phase stalls, flies backwards or fails to integrate (the spec is not flyable).
    """
    t_s = np.asarray(t_s, dtype=float)
    ends = np.cumsum([p.duration_s for p in spec.phases])
    starts = ends - np.array([p.duration_s for p in spec.phases])
    out = {k: np.empty(t_s.size) for k in ("vx", "vh", "h", "pitch", "thr", "air")}
    phase_of = np.clip(np.searchsorted(ends, t_s, side="right"), 0, len(spec.phases) - 1)
    p0 = spec.phases[0]
    y = initial_state(0.0, spec.start_altitude_m, spec.start_airspeed_m_s, np.array([p0.pitch_rad]))
    prev_pitch = p0.pitch_rad
    for i, ph in enumerate(spec.phases):
        y = reproject(y, np.array([prev_pitch]), np.array([ph.pitch_rad]))
        c = mode_constants(spec.truth, ph.mode, np.array([ph.pitch_rad]), np.array([ph.throttle]))
        sol = _SYNTH_INTEGRATOR.solve(y, c, ph.duration_s)
        if sol.status[0] != RunStatus.TIME_LIMIT:
            raise ValueError(f"{spec.name}: phase {i} ({ph.mode} at pitch {ph.pitch_rad:g} rad) ends "
                             f"{RunStatus(int(sol.status[0])).name.lower()} at {sol.t_end[0]:.2f} s; choose another pitch")
        sel = np.flatnonzero(phase_of == i)
        local = t_s[sel] - starts[i]
        ys = sol.state_at(local, np.zeros(sel.size, dtype=int))
        cc = c.take(np.zeros(sel.size, dtype=int))
        vx, vh = ground_velocity(ys, cc)
        out["vx"][sel], out["vh"][sel], out["h"][sel] = vx, vh, ys[3]
        out["air"][sel] = np.hypot(ys[0], ys[1])
        out["pitch"][sel], out["thr"][sel] = ph.pitch_rad, ph.throttle
        y = sol.y_end.copy()
        prev_pitch = ph.pitch_rad
    return TrueFlight(t_s=t_s, vx_m_s=out["vx"], vh_m_s=out["vh"], altitude_m=out["h"], pitch_rad=out["pitch"],
                      throttle=out["thr"], airspeed_m_s=out["air"], phase=phase_of)


def generate(spec: LogSpec) -> tuple[pd.DataFrame, TrueFlight]:
    """The rows of the log of ``spec`` (columns and units of its style) and the true flight behind it."""
    rng = np.random.default_rng(spec.seed)
    nz = spec.noise
    n = int(round(spec.duration_s * spec.row_rate_hz))
    t = np.arange(n) / spec.row_rate_hz
    if nz.time_jitter_s > 0:
        t = t + rng.uniform(-nz.time_jitter_s, nz.time_jitter_s, n)
        t[0] = 0.0
    truth = fly(spec, t)
    climbing = truth.throttle > 0
    flap = np.sin(2 * math.pi * nz.flap_hz * t) * climbing
    flap_q = np.cos(2 * math.pi * nz.flap_hz * t) * climbing  # the surge leads the heave by a quarter stroke

    every = int(round(spec.row_rate_hz / spec.gps_rate_hz))
    fix = (np.arange(n) % every) == 0
    gps = truth.vx_m_s + rng.normal(0, nz.gps_speed_m_s, n) + nz.flap_speed_m_s * flap_q
    baro = truth.altitude_m + rng.normal(0, nz.baro_m, n) + nz.flap_heave_m * flap
    pitch = truth.pitch_rad + rng.normal(0, nz.pitch_rad, n) + nz.flap_pitch_rad * flap
    thr = truth.throttle.copy()
    if spec.style == "canonical":
        held = np.maximum.accumulate(np.where(fix, np.arange(n), 0))
        gps_col = gps[held]
    else:
        gps_col = np.where(fix, gps, np.nan)

    cols: dict[str, np.ndarray] = {}
    if spec.style == "canonical":
        cols["time_s"] = np.round(t, 4)
        cols["ground_speed_m_s"] = np.round(gps_col, 3)
        cols["altitude_m"] = np.round(baro, 3)
        cols["pitch_rad"] = np.round(pitch, 5)
        cols["throttle"] = np.round(thr, 3)
    elif spec.style == "ardupilot":
        cols["TimeUS"] = np.round(t * 1e6 + 95_412_000).astype(np.int64)
        cols["GPS.Spd"] = np.round(gps_col, 3)
        cols["BARO.Alt"] = np.round(baro, 3)
        cols["ATT.Pitch"] = np.round(np.degrees(pitch), 3)
        cols["CTUN.ThO"] = np.round(thr * 100.0, 1)  # ArduPlane logs its scaled output throttle in percent
    else:
        cols["clock_ms"] = np.round(t * 1e3 + 4_210_000).astype(np.int64)
        kmh = gps_col * 3.6
        cols["vel_n_kmh"] = np.round(kmh * math.cos(spec.heading_rad), 3)
        cols["vel_e_kmh"] = np.round(kmh * math.sin(spec.heading_rad), 3)
        cols["baro_ft"] = np.round(baro / 0.3048, 3)
        cols["nose_deg"] = np.round(np.degrees(pitch), 3)
        cols["motor_pct"] = np.round(thr * 100.0, 2)
    if spec.with_airspeed:
        air = truth.airspeed_m_s + rng.normal(0, nz.airspeed_m_s, n) + nz.flap_speed_m_s * flap_q
        name = {"canonical": "airspeed_m_s", "ardupilot": "ARSP.Airspeed", "custom": "airspeed_kmh"}[spec.style]
        cols[name] = np.round(air * (3.6 if spec.style == "custom" else 1.0), 3)
    if spec.with_ekf_wind:
        cn, ce = math.cos(spec.heading_rad), math.sin(spec.heading_rad)
        wx = spec.truth.wind.x_m_s
        names = {"canonical": ("wind_n_m_s", "wind_e_m_s"), "ardupilot": ("XKF2.VWN", "XKF2.VWE"), "custom": ("wind_n", "wind_e")}[spec.style]
        cols[names[0]] = np.round(wx * cn + rng.normal(0, nz.ekf_wind_m_s, n), 3)
        cols[names[1]] = np.round(wx * ce + rng.normal(0, nz.ekf_wind_m_s, n), 3)
        if spec.style != "custom":  # the custom style already writes north/east velocities
            vel = {"canonical": ("north_velocity_m_s", "east_velocity_m_s"), "ardupilot": ("GPS.VelN", "GPS.VelE")}[spec.style]
            cols[vel[0]] = np.round(gps_col * cn, 3)
            cols[vel[1]] = np.round(gps_col * ce, 3)
    if spec.with_power:
        p_w = _power_model().power_W(thr)
        r, v0 = spec.battery_ohm, spec.battery_V
        current = (v0 - np.sqrt(v0 * v0 - 4 * r * p_w)) / (2 * r)  # I with V = v0 - r I and V I = P
        volt = v0 - r * current
        names = {"canonical": ("voltage_V", "current_A"), "ardupilot": ("BAT.Volt", "BAT.Curr"), "custom": ("vbat", "ibat")}[spec.style]
        cols[names[0]] = np.round(volt + rng.normal(0, nz.voltage_V, n), 3)
        cols[names[1]] = np.round(current + rng.normal(0, nz.current_A, n) * (thr > 0), 3)
    return pd.DataFrame(cols), truth


def csv_text(spec: LogSpec, rows: pd.DataFrame | None = None) -> str:
    """The CSV file of ``spec``: a comment header that says it is synthetic, then the rows."""
    rows = generate(spec)[0] if rows is None else rows
    head = [
        f"# SYNTHETIC flight log '{spec.name}', not a real flight: {spec.title}",
        f"# generated by `python -m model.logs.synth` (seed {spec.seed}); the truth behind it is in sample_logs/README.md",
    ]
    body = rows.to_csv(index=False, lineterminator="\n", na_rep="")
    return "\n".join(head) + "\n" + body


def truth_dict(spec: LogSpec) -> dict:
    """The truth behind ``spec`` as JSON-ready data (coefficients, wind, phases, sensors)."""
    d = params_to_dict(spec.truth)
    out = {
        "file": f"{spec.name}.csv",
        "title": spec.title,
        "style": spec.style,
        "seed": spec.seed,
        "row_rate_hz": spec.row_rate_hz,
        "gps_rate_hz": spec.gps_rate_hz,
        "glide": d["glide"],
        "climb": d["climb"],
        "wind": d["wind"],
        "airframe": d["airframe"],
        "phases": [dataclasses.asdict(p) for p in spec.phases],
        "noise": {k: v for k, v in dataclasses.asdict(spec.noise).items()  # the sensors the log has
                  if (k != "airspeed_m_s" or spec.with_airspeed) and (k != "ekf_wind_m_s" or spec.with_ekf_wind)},
        "start": {"airspeed_m_s": spec.start_airspeed_m_s, "altitude_m": spec.start_altitude_m},
    }
    if spec.with_power:
        out["power"] = {"model": _power_model().describe(), "battery_V": spec.battery_V, "battery_ohm": spec.battery_ohm}
    out.update({k: v for k, v in STYLE_OPTIONS[spec.style].items()})
    if spec.name in AUTOPILOT_SAMPLES:
        out["autopilot_files"] = [f"{spec.name}.bin", f"{spec.name}.tlog"]
        out["flight_modes"] = [{"t_s": t, "mode": m} for t, m in AUTOPILOT_SAMPLES[spec.name]]
    return out


# --------------------------------------------------------------------------------------------------
# the shipped sample logs


def _truth(wind: Wind | None = None) -> Params:
    # glides: the seed's selected glide set; climbs: the calibrated climb set (model.logs.calibration),
    # the one that reproduces Table 4.1 at plausible speeds
    cal = get_preset("calibrated")
    return dataclasses.replace(get_preset("seed-2018"), climb=cal.climb, wind=wind or Wind())


def sample_specs() -> tuple[LogSpec, ...]:
    """The logs of ``sample_logs/``: two glide and two climb logs, one of each with wind."""
    g, c = "glide", "climb"
    glide_phases = lambda pitches: (  # a climb to altitude, then glides at each pitch
        Phase(c, 0.14, 1.0, 12.0),
        *sum(((Phase(g, p, 0.0, 16.0), Phase(c, 0.14, 1.0, 8.0)) for p in pitches[:-1]), ()),
        Phase(g, pitches[-1], 0.0, 16.0),
    )
    # climbs at Table 4.1-like settings, short glides between; the slow low-throttle climb (alpha
    # 0.12 rad) is what makes the induced drag CdL visible in a climb
    climb_phases = lambda sets: (
        Phase(g, -0.03, 0.0, 6.0),
        *sum(((Phase(c, p, t, 20.0), Phase(g, -0.03, 0.0, 6.0)) for p, t in sets[:-1]), ()),
        Phase(c, sets[-1][0], sets[-1][1], 20.0),
    )
    return (
        LogSpec("synthetic_glide_calm", "three glides (pitch -0.10, -0.03, +0.03 rad) in still air, canonical columns",
                glide_phases((-0.10, -0.03, 0.03)), _truth(), seed=101, style="canonical", start_altitude_m=40.0),
        LogSpec("synthetic_glide_wind", "four glides (pitch -0.14, -0.09, -0.05, -0.01 rad) into a 3 m/s headwind, "
                "ArduPilot-style columns, 25 Hz rows, 5 Hz GPS",
                glide_phases((-0.14, -0.09, -0.05, -0.01)), _truth(Wind(-3.0, 0.0)), seed=102, style="ardupilot",
                row_rate_hz=25.0, start_altitude_m=40.0, noise=Noise(time_jitter_s=0.002)),
        LogSpec("synthetic_climb_calm", "four climbs (pitch/throttle 0.14/1.0, 0.06/1.0, 0.10/0.75, 0.20/0.60) in still air, "
                "canonical columns with battery voltage and current",
                climb_phases(((0.14, 1.0), (0.06, 1.0), (0.10, 0.75), (0.20, 0.6))), _truth(), seed=103, style="canonical",
                with_power=True),
        LogSpec("synthetic_climb_wind", "four climbs (pitch/throttle 0.15/1.0, 0.19/1.0, 0.10/0.75, 0.22/0.60) with a 2.5 m/s "
                "tailwind, custom column names and units (north/east velocities in km/h, altitude in ft, "
                "throttle in percent)",
                climb_phases(((0.15, 1.0), (0.19, 1.0), (0.10, 0.75), (0.22, 0.6))), _truth(Wind(2.5, 0.0)), seed=104,
                style="custom", with_power=True),
    )


def _table_4_1_copy() -> str:
    src = resources.files("model").joinpath("data").joinpath("seed_table_4_1.csv").read_text(encoding="utf-8")
    return ("# GENERATED copy of model/data/seed_table_4_1.csv (the single source) by `python -m model.logs.synth`;\n"
            "# edit that file, not this one.\n" + src)


def _fmt_coeffs(d: dict) -> str:
    return ", ".join(f"{k} = {v:.6g}" for k, v in d.items())


def _readme(specs: Sequence[LogSpec]) -> str:
    lines = [
        "# Sample flight logs (SYNTHETIC)",
        "",
        "Every log here is **synthetic**: generated by `python -m model.logs.synth` from known coefficients, "
        "not flown. They are in the formats real logs come in, so `robird inspect` and `robird fit` can be "
        "tried on them, and the tests check that fitting recovers the truth written below. This file is "
        "generated too (edit `model/logs/synth.py`).",
        "",
        SCHEMA_MARKDOWN,
        "",
        "## How the logs were made",
        "",
        "The model (eqs 3.3-3.6) is flown phase by phase from level flight, switching modes the seed's way "
        "(inertial velocity conserved), in a constant wind (no turbulence). The measurements then get: GPS "
        "ground speed at 5 Hz with 0.15 m/s noise (empty cells between fixes in the export styles, the last "
        "fix repeated in the canonical style); barometric altitude on every row with 0.25 m noise; pitch with "
        "0.7 deg jitter; while climbing, the flapping oscillation at 3.5 Hz (2.5 deg on pitch, 0.3 m/s on "
        "GPS speed, 2 cm on altitude), superposed with zero mean as the seed assumes; battery voltage and "
        "current from the seed's quadratic power model through Table 4.1 "
        f"({_power_model().describe()}) and a {specs[0].battery_V:g} V battery with "
        f"{specs[0].battery_ohm * 1e3:g} mOhm internal resistance.",
        "",
        "## The truth behind each log",
        "",
    ]
    for s in specs:
        tr = truth_dict(s)
        lines += [f"### `{s.name}.csv`", "", f"{s.title}.", ""]
        lines.append(f"- style `{s.style}`, rows at {s.row_rate_hz:g} Hz, GPS at {s.gps_rate_hz:g} Hz, noise seed {s.seed}")
        lines.append(f"- wind: x = {s.truth.wind.x_m_s:+g} m/s (negative: headwind), h = {s.truth.wind.h_m_s:+g} m/s")
        lines.append(f"- glide set: {_fmt_coeffs(tr['glide'])}")
        lines.append(f"- climb set: {_fmt_coeffs(tr['climb'])}")
        phases = "; ".join(f"{p.mode} {p.duration_s:g} s at pitch {p.pitch_rad:+.2f} rad"
                           + (f", throttle {p.throttle:g}" if p.mode == "climb" else "") for p in s.phases)
        lines.append(f"- phases (from level flight at {s.start_airspeed_m_s:g} m/s, {s.start_altitude_m:g} m): {phases}")
        if "columns" in tr:
            lines.append(f"- load with `--columns {tr['columns']} --units {tr['units']}`")
        else:
            lines.append("- loads through the alias table (no `--columns` needed)")
        lines.append("")
    lines += [
        "## DataFlash and telemetry versions",
        "",
        "The same flights as ArduPilot logs: `.bin` (DataFlash, as the autopilot's SD card holds it) and `.tlog` "
        "(MAVLink telemetry, as a ground station records it), written by `python -m model.logs.synth_autopilot` from "
        "the samples of the CSV (same seed) plus an airspeed sensor (0.2 m/s noise) and the EKF's wind estimate "
        "(the true wind with 0.1 m/s noise). The `.bin` carries ATT, GPS (5 Hz), BARO, CTUN, ARSP, BAT, XKF2, MODE, PARM "
        "and MSG messages; the `.tlog` the vehicle's HEARTBEAT, ATTITUDE, VFR_HUD, GLOBAL_POSITION_INT, SYS_STATUS "
        "(2 Hz), WIND and PARAM_VALUE packets beside a ground station's heartbeat. They load like the CSVs, detected by "
        "their content:",
        "",
    ]
    for s in specs:
        if s.name in AUTOPILOT_SAMPLES:
            modes = ", ".join(f"{m} " + ("from the start" if t == 0 else f"from {t:g} s") for t, m in AUTOPILOT_SAMPLES[s.name])
            lines.append(f"- `{s.name}.bin`, `{s.name}.tlog` (flight modes: {modes})")
    first = next(n for n in AUTOPILOT_SAMPLES)
    lines += [
        "",
        "```sh",
        f"robird inspect sample_logs/{first}.bin            # mapping (message, field, unit), modes, segments",
        f"robird inspect sample_logs/{first}.tlog",
        f"robird fit sample_logs/{first}.bin --mode glide --wind",
        "```",
        "",
        "## Table 4.1",
        "",
        "`table_4_1.csv` is a generated copy of `model/data/seed_table_4_1.csv`, the seed report's Table 4.1 "
        "(the single source; edit that one). `truth.json` holds everything above as data.",
        "",
    ]
    return "\n".join(lines)


def write_sample_logs(out_dir: str | Path) -> list[Path]:
    """Write the sample logs, ``truth.json``, ``table_4_1.csv`` and ``README.md`` into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    specs = sample_specs()
    written = []
    for s in specs:
        p = out / f"{s.name}.csv"
        p.write_text(csv_text(s), encoding="utf-8")
        written.append(p)
    truth = {s.name: truth_dict(s) for s in specs}
    (out / "truth.json").write_text(json.dumps(truth, indent=2) + "\n", encoding="utf-8")
    (out / "table_4_1.csv").write_text(_table_4_1_copy(), encoding="utf-8")
    (out / "README.md").write_text(_readme(specs), encoding="utf-8")
    return written + [out / "truth.json", out / "table_4_1.csv", out / "README.md"]


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m model.logs.synth [--out DIR]``: regenerate the sample logs (silently)."""
    ap = argparse.ArgumentParser(prog="python -m model.logs.synth", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[2] / "sample_logs"),
                    help="directory to write (default: the repository's sample_logs/)")
    args = ap.parse_args(argv)
    write_sample_logs(args.out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
