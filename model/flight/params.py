"""Parameters of the Robird flight model: airframe, aerodynamic coefficient sets, wind and limits.

Every parameter is a frozen dataclass whose defaults are defined here once. Variants are made with
:func:`dataclasses.replace`; the named presets (the report's coefficient sets and others) are in :mod:`model.flight.presets`.

The JSON form (``robird params --dump``) is::

    {"airframe": {"mass_kg", "area_m2", "rho_kg_m3", "g_m_s2"},
     "glide":    {"Cd1", "Cd2", "CL1", "CL2", "CdL", "F_N"},
     "climb":    {"Cd1", "Cd2", "CL1", "CL2", "CdL", "F_N"},
     "wind":     {"x_m_s", "h_m_s"},
     "limits":   {"top_speed_m_s", "stall_alpha_rad"},        # optional section
     "envelope": {"glide": {"alpha_rad": [lo, hi], "airspeed_m_s": [lo, hi],
                            "pitch_rad": [lo, hi], "throttle": [lo, hi]} | null,
                  "climb": {...} | null}}                      # optional: fitted sets carry it

The first four sections are required and must be complete; ``limits`` may be left out (the defaults
below apply) but, when given, must be complete too; ``envelope`` is written by ``robird fit --out`` and
says where the coefficients were fitted. Unknown keys are errors.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from model.flight.input_bounds import listing, read_bounded, shown

__all__ = [
    "Airframe",
    "AeroCoefficients",
    "Wind",
    "Limits",
    "Params",
    "Envelope",
    "ModeEnvelope",
    "SEED_2018_GLIDE",
    "SEED_2018_CLIMB",
    "params_from_dict",
    "finite_float",
    "params_to_dict",
    "load_params",
    "dump_params",
    "BOUNDS",
    "WING_LOADING_KG_M2",
    "MAX_THRUST_TO_WEIGHT",
    "MAX_PARAMS_BYTES",
    "read_json",
]


@dataclass(frozen=True)
class Airframe:
    """Mass properties and the air the Robird flies in.

    The seed report does not state mass, reference area or air density; the defaults are documented
    public values and stay parameters.

    Attributes
    ----------
    mass_kg : float
        Flying mass [kg]. 0.73 kg: the Robird peregrine falcon as described by Folkertsma et al.,
        "Robird: a robotic bird of prey", IEEE Robotics & Automation Magazine 2017 (the seed's
        reference [2]); public descriptions give 0.73-0.75 kg.
    area_m2 : float
        Reference (wing) area used by the drag, lift and induced-drag terms [m^2]. 0.22 m^2: the wing
        area of a comparable robotic falcon of 1.12-1.2 m span (aspect ratio about 6, a falcon-like
        planform).
    rho_kg_m3 : float
        Air density [kg/m^3]. 1.225 kg/m^3: ISA sea level, 15 degC.
    g_m_s2 : float
        Gravitational acceleration [m/s^2]. 9.80665 m/s^2: standard gravity.
    """

    mass_kg: float = 0.73
    area_m2: float = 0.22
    rho_kg_m3: float = 1.225
    g_m_s2: float = 9.80665

    @property
    def k_per_m(self) -> float:
        """The common aerodynamic factor rho*A/(2m) of eqs 3.3-3.4 [1/m]."""
        return self.rho_kg_m3 * self.area_m2 / (2.0 * self.mass_kg)


@dataclass(frozen=True)
class AeroCoefficients:
    """One coefficient set of eqs 3.3-3.4 (one per flight mode).

    Drag ``Cd = Cd1 + Cd2*alpha`` along body x, lift ``CL = CL1 + CL2*alpha`` along body -z, induced
    drag ``CdL*W*|W|`` opposing body-z motion, all times ``rho*A/2``; thrust ``F_N * throttle`` along
    body x.

    Attributes
    ----------
    Cd1, Cd2 : float
        Drag coefficient and its slope [-], [1/rad].
    CL1, CL2 : float
        Lift coefficient and its slope [-], [1/rad].
    CdL : float
        Induced-drag coefficient on the body-z velocity [-]; must be >= 0 (it damps W).
    F_N : float
        Thrust at full throttle [N]; >= 0. Unused while gliding (the throttle is 0 there).
    """

    Cd1: float
    Cd2: float
    CL1: float
    CL2: float
    CdL: float
    F_N: float = 0.0

    def scaled(self, name: str, factor: float) -> "AeroCoefficients":
        """A copy with coefficient ``name`` multiplied by ``factor``."""
        if name not in COEFFICIENT_NAMES:
            raise ValueError(f"coefficient: unknown name {name!r}; expected one of {', '.join(COEFFICIENT_NAMES)}")
        return dataclasses.replace(self, **{name: getattr(self, name) * factor})


COEFFICIENT_NAMES: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(AeroCoefficients))


@dataclass(frozen=True)
class Wind:
    """A constant, uniform wind in the plane of flight.

    Attributes
    ----------
    x_m_s : float
        Horizontal wind along +x [m/s] (a tailwind when flying towards +x).
    h_m_s : float
        Vertical wind, positive upwards [m/s] (an updraft).
    """

    x_m_s: float = 0.0
    h_m_s: float = 0.0


@dataclass(frozen=True)
class Limits:
    """Airframe limits that stop or flag a run.

    Attributes
    ----------
    top_speed_m_s : float
        Top airspeed [m/s]; faster plans are flagged, not hidden. 80 km/h = 22.2 m/s, the Robird's
        top speed in public descriptions (Clear Flight Solutions).
    stall_alpha_rad : float
        Angle of attack at which a run stops as stalled [rad]; 0.6 rad as in the seed (section 3).
    """

    top_speed_m_s: float = 80.0 / 3.6
    stall_alpha_rad: float = 0.6


@dataclass(frozen=True)
class ModeEnvelope:
    """The ranges one mode's coefficients were fitted on: outside them the set is extrapolating.

    Each attribute is a closed range ``(low, high)``.

    Attributes
    ----------
    alpha_rad : (float, float)
        Angles of attack flown in the fitted data [rad].
    airspeed_m_s : (float, float)
        Airspeeds flown [m/s].
    pitch_rad : (float, float)
        Held pitches [rad].
    throttle : (float, float)
        Throttles [-] (0 for gliding).
    """

    alpha_rad: tuple[float, float]
    airspeed_m_s: tuple[float, float]
    pitch_rad: tuple[float, float]
    throttle: tuple[float, float]


ENVELOPE_RANGES: tuple[str, ...] = ("alpha_rad", "airspeed_m_s", "pitch_rad", "throttle")


@dataclass(frozen=True)
class Envelope:
    """The validity envelope of a fitted parameter set, per mode (None: that mode was not fitted)."""

    glide: ModeEnvelope | None = None
    climb: ModeEnvelope | None = None

    def of(self, mode: str) -> ModeEnvelope | None:
        """The envelope of ``mode`` ('glide' or 'climb')."""
        if mode not in ("glide", "climb"):
            raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")
        return getattr(self, mode)


@dataclass(frozen=True)
class Params:
    """Everything the flight model needs: airframe, glide and climb coefficient sets, wind, limits, and
    the validity envelope of fitted sets."""

    airframe: Airframe = field(default_factory=Airframe)
    glide: AeroCoefficients = field(default_factory=lambda: SEED_2018_GLIDE)
    climb: AeroCoefficients = field(default_factory=lambda: SEED_2018_CLIMB)
    wind: Wind = field(default_factory=Wind)
    limits: Limits = field(default_factory=Limits)
    #: Where the coefficients were fitted (None for sets not fitted to data, such as the seed's).
    envelope: Envelope | None = None

    def aero(self, mode: str) -> AeroCoefficients:
        """The coefficient set of ``mode`` ('glide' or 'climb')."""
        if mode == "glide":
            return self.glide
        if mode == "climb":
            return self.climb
        raise ValueError(f"mode: expected 'glide' or 'climb', got {mode!r}")

    def with_aero(self, mode: str, aero: AeroCoefficients) -> "Params":
        """A copy with the coefficient set of ``mode`` replaced."""
        self.aero(mode)  # validates the mode name
        return dataclasses.replace(self, **{mode: aero})


# The report's selected coefficient sets (section 3.2.1 and 3.2.2), exactly as printed.
SEED_2018_GLIDE = AeroCoefficients(Cd1=0.0424, Cd2=-0.2395, CL1=-0.0794, CL2=0.3813, CdL=28.4118, F_N=0.0)
SEED_2018_CLIMB = AeroCoefficients(Cd1=-0.0082, Cd2=-0.0830, CL1=0.6730, CL2=0.3987, CdL=25.8872, F_N=8.9438)

# --------------------------------------------------------------------------------------------------
# JSON round trip with validation

_SECTIONS: dict[str, type] = {
    "airframe": Airframe,
    "glide": AeroCoefficients,
    "climb": AeroCoefficients,
    "wind": Wind,
    "limits": Limits,
}
_OPTIONAL_SECTIONS = {"limits"}
_ENVELOPE = "envelope"


def finite_float(name: str, value: Any) -> float:
    """``value`` as a finite float; a ValueError names ``name`` otherwise."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {shown(value)}") from None
    except OverflowError:  # an int beyond the float range
        raise ValueError(f"{name}: must be finite, got an integer of about {int(value.bit_length() * 0.30103)} digits") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {shown(value)}")
    return v


def _check_value(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: expected a number, got {shown(value)}")
    return finite_float(where, value)


# --------------------------------------------------------------------------------------------------
# plausible ranges

#: Plausible range (low, high) of every parameter, inclusive, by section (``aero``: both the glide
#: and the climb set): what a bird-sized airframe, flapping or fixed wing, of 1 g to 25 kg can have,
#: with a wide margin. Values beyond are refused: they are slips or a fit gone astray, and they make
#: the flight equations so fast or stiff that a plan runs for minutes (1e300 in ``climb.Cd2`` asked
#: for 7.5 GB). ``> 0`` and ``>= 0`` are checked first, with their own messages.
BOUNDS: dict[str, dict[str, tuple[float, float]]] = {
    "airframe": {
        "mass_kg": (0.001, 25.0),  # a 2 g hummingbird to the heaviest flying birds (great bustard, ~20 kg)
        "area_m2": (1e-4, 2.0),  # 1 cm^2 to the largest bird wings (albatross, condor: ~1 m^2)
        "rho_kg_m3": (0.1, 2.0),  # air at 17 km (birds are seen up to 11 km: 0.36) to cold sea-level air (1.4)
        "g_m_s2": (9.5, 10.5),  # Earth: 9.78 at the equator to 9.83 at the poles; room for a rounded 10
    },
    "aero": {
        "Cd1": (-5.0, 5.0),  # a flat plate broadside has Cd 2; negative: flapping thrust fitted into the drag
        "Cd2": (-50.0, 50.0),  # [1/rad]: Cd changes by a few at most over the 0.6 rad to the stall
        "CL1": (-5.0, 5.0),  # wings stall at CL 1.5-2.5; flapping wings reach 3-5 briefly
        "CL2": (-50.0, 50.0),  # [1/rad]: thin-airfoil theory gives 2 pi
        "CdL": (0.0, 1000.0),  # the seed fitted 26-28; 1000 settles the body-z velocity within milliseconds
        "F_N": (0.0, 500.0),  # [N]: twice the weight of a 25 kg airframe
    },
    "wind": {
        "x_m_s": (-50.0, 50.0),  # hurricane force is 33 m/s; no bird flies in 50
        "h_m_s": (-50.0, 50.0),  # thermals and ridge lift stay under 10 m/s; storm updrafts reach ~50
    },
    "limits": {
        "top_speed_m_s": (0.0, 150.0),  # a stooping peregrine reaches about 90 m/s
        "stall_alpha_rad": (0.0, math.pi / 2),
    },
}
#: Wing loading, mass over wing area [kg/m^2]: flying birds span about 1 (swallows) to 25 (swans);
#: a 1 g airframe on 2 m^2 of wing made the plan's equations stiff enough to take 15 s.
WING_LOADING_KG_M2 = (0.5, 50.0)
#: Highest climb thrust over weight at full throttle [-]: the Robird has 1.25, racing drones about 5.
MAX_THRUST_TO_WEIGHT = 10.0
#: Largest parameters JSON file [bytes]; one is about 1 KB.
MAX_PARAMS_BYTES = 1 << 20


def _check_bounds(where: str, section: str, obj: Any) -> None:
    """Each value of ``obj`` (of ``section``) inside :data:`BOUNDS`; ``where`` starts the name in the error."""
    table = BOUNDS["aero" if isinstance(obj, AeroCoefficients) else section]
    for name, (lo, hi) in table.items():
        v = getattr(obj, name)
        if not lo <= v <= hi:
            raise ValueError(f"{where}.{name}: {v:.6g} is outside the plausible range [{lo:g}, {hi:g}] "
                             "for a bird-sized airframe")


def _check_combined(where: str, params: "Params") -> None:
    """Wing loading and thrust over weight, which the per-value bounds alone do not keep plausible."""
    af = params.airframe
    lo, hi = WING_LOADING_KG_M2
    loading = af.mass_kg / af.area_m2
    if not lo <= loading <= hi:
        raise ValueError(f"{where}airframe: wing loading mass_kg / area_m2 = {loading:.4g} kg/m^2 is outside the "
                         f"plausible range [{lo:g}, {hi:g}] for a flying airframe")
    tw = params.climb.F_N / (af.mass_kg * af.g_m_s2)
    if tw > MAX_THRUST_TO_WEIGHT:
        raise ValueError(f"{where}climb.F_N: thrust over weight F_N / (mass_kg g_m_s2) = {tw:.4g} is above the "
                         f"plausible {MAX_THRUST_TO_WEIGHT:g}")


def _check_physical(section: str, obj: Any) -> None:
    positive = {
        "airframe": ("mass_kg", "area_m2", "rho_kg_m3", "g_m_s2"),
        "limits": ("top_speed_m_s", "stall_alpha_rad"),
    }.get(section, ())
    for name in positive:
        if getattr(obj, name) <= 0:
            raise ValueError(f"{section}.{name}: must be > 0, got {getattr(obj, name)!r}")
    if isinstance(obj, AeroCoefficients):
        if obj.CdL < 0:
            raise ValueError(f"{section}.CdL: must be >= 0 (it damps the body-z velocity), got {obj.CdL!r}")
        if obj.F_N < 0:
            raise ValueError(f"{section}.F_N: thrust must be >= 0, got {obj.F_N!r}")
    if isinstance(obj, Limits) and obj.stall_alpha_rad >= math.pi / 2:
        raise ValueError(f"limits.stall_alpha_rad: must be < pi/2, got {obj.stall_alpha_rad!r}")


def validate_params(params: Params) -> Params:
    """Check a :class:`Params` built in code the way JSON input is checked; returns it unchanged."""
    if not isinstance(params, Params):
        raise ValueError(f"params: expected a Params, got {type(params).__name__}")
    for section, cls in _SECTIONS.items():
        obj = getattr(params, section)
        if not isinstance(obj, cls):
            raise ValueError(f"params.{section}: expected {cls.__name__}, got {type(obj).__name__}")
        for f in dataclasses.fields(cls):
            _check_value(f"{section}.{f.name}", getattr(obj, f.name))
        _check_physical(section, obj)
        _check_bounds(section, section, obj)
    _check_combined("", params)
    if params.envelope is not None:
        if not isinstance(params.envelope, Envelope):
            raise ValueError(f"params.envelope: expected Envelope or None, got {type(params.envelope).__name__}")
        _envelope_from_dict(_envelope_to_dict(params.envelope), "params")
    return params


def params_from_dict(data: Mapping[str, Any], source: str = "params") -> Params:
    """Build validated :class:`Params` from the JSON structure described in the module docstring.

    Raises
    ------
    ValueError
        Naming ``source`` and the offending key for unknown or missing keys and for non-finite or
        non-physical values.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: expected a JSON object at the top level, got {type(data).__name__}")
    unknown = sorted(map(str, set(data) - set(_SECTIONS) - {_ENVELOPE}))
    if unknown:
        raise ValueError(f"{source}: unknown section(s) {listing(unknown, quote=False)}; expected {', '.join(_SECTIONS)}"
                         f" (and optionally {_ENVELOPE})")
    missing = [s for s in _SECTIONS if s not in data and s not in _OPTIONAL_SECTIONS]
    if missing:
        raise ValueError(f"{source}: missing section(s) {', '.join(missing)}")
    built: dict[str, Any] = {}
    for section, cls in _SECTIONS.items():
        if section not in data:
            continue
        body = data[section]
        if not isinstance(body, Mapping):
            raise ValueError(f"{source}: section {section!r} must be an object, got {type(body).__name__}")
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(map(str, set(body) - set(names)))
        if unknown:
            raise ValueError(f"{source}: unknown key(s) in {section}: {listing(unknown, quote=False)}; "
                             f"expected {', '.join(names)}")
        missing = [n for n in names if n not in body]
        if missing:
            raise ValueError(f"{source}: missing key(s) in {section}: {', '.join(missing)}")
        obj = cls(**{n: _check_value(f"{source}: {section}.{n}", body[n]) for n in names})
        try:
            _check_physical(section, obj)
            _check_bounds(section, section, obj)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None
        built[section] = obj
    if data.get(_ENVELOPE) is not None:
        built[_ENVELOPE] = _envelope_from_dict(data[_ENVELOPE], source)
    params = Params(**built)
    _check_combined(f"{source}: ", params)
    return params


def _range_of(where: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{where}: expected [low, high], got {shown(value)}")
    lo, hi = (_check_value(where, v) for v in value)
    if lo > hi:
        raise ValueError(f"{where}: low {lo!r} is above high {hi!r}")
    return lo, hi


def _envelope_from_dict(body: Any, source: str) -> Envelope:
    where = f"{source}: {_ENVELOPE}"
    if not isinstance(body, Mapping):
        raise ValueError(f"{where}: must be an object, got {type(body).__name__}")
    unknown = sorted(set(body) - {"glide", "climb"})
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {listing(map(str, unknown), quote=False)}; expected glide, climb")
    modes: dict[str, ModeEnvelope | None] = {}
    for mode in ("glide", "climb"):
        m = body.get(mode)
        if m is None:
            modes[mode] = None
            continue
        if not isinstance(m, Mapping):
            raise ValueError(f"{where}.{mode}: must be an object or null, got {type(m).__name__}")
        extra = sorted(set(m) - set(ENVELOPE_RANGES))
        missing = [k for k in ENVELOPE_RANGES if k not in m]
        if extra or missing:
            raise ValueError(f"{where}.{mode}: expected the keys {', '.join(ENVELOPE_RANGES)}"
                             + (f"; unknown {listing(map(str, extra), quote=False)}" if extra else "")
                             + (f"; missing {', '.join(missing)}" if missing else ""))
        modes[mode] = ModeEnvelope(**{k: _range_of(f"{where}.{mode}.{k}", m[k]) for k in ENVELOPE_RANGES})
    return Envelope(**modes)


def _envelope_to_dict(env: Envelope) -> dict:
    return {mode: None if getattr(env, mode) is None else {k: list(getattr(getattr(env, mode), k)) for k in ENVELOPE_RANGES}
            for mode in ("glide", "climb")}


def params_to_dict(params: Params) -> dict[str, Any]:
    """The JSON structure of ``params`` (every section, ``limits`` included; ``envelope`` when set)."""
    out: dict[str, Any] = {section: dataclasses.asdict(getattr(params, section)) for section in _SECTIONS}
    if params.envelope is not None:
        out[_ENVELOPE] = _envelope_to_dict(params.envelope)
    return out


def load_params(path: str | Path) -> Params:
    """Read and validate a params JSON file (at most :data:`MAX_PARAMS_BYTES`); errors name the file."""
    path = Path(path)
    data = read_json(path, f"--params {path}", MAX_PARAMS_BYTES)
    return params_from_dict(data, source=str(path))


def read_json(path: Path, where: str, max_bytes: int) -> Any:
    """The JSON value in the file at ``path``, read within ``max_bytes``; errors start with ``where``.

    Integers too long for a float become infinite floats (refused as not finite by the checks),
    not Python's digit-limit ValueError; nesting too deep for the parser is refused by name.
    """
    try:
        blob = read_bounded(path, max_bytes)
    except FileNotFoundError:
        raise ValueError(f"{where}: file not found") from None
    except OSError as exc:
        raise ValueError(f"{where}: cannot read ({exc.strerror or exc})") from None
    if len(blob) > max_bytes:
        raise ValueError(f"{where}: more than {max_bytes:,} bytes, the limit for this file")
    try:
        text = blob.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{where}: not UTF-8 text (byte {exc.start})") from None
    try:
        return json.loads(text, parse_int=_json_int)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{where}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise ValueError(f"{where}: not valid JSON (nested too deeply)") from None


def _json_int(digits: str) -> int | float:
    # Python refuses ints of over 4,300 digits with a ValueError naming no file; any int past 309
    # digits is beyond the float range anyway, and float() makes it inf
    return int(digits) if len(digits) <= 300 else float(digits)


def dump_params(params: Params, path: str | Path | None = None) -> str:
    """The JSON text of ``params``; also written to ``path`` when given."""
    text = json.dumps(params_to_dict(params), indent=2) + "\n"
    if path is not None:
        Path(path).write_text(text, encoding="utf-8")
    return text
