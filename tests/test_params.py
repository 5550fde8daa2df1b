"""Parameters: the seed's presets exactly, JSON round trip, and every bad input named."""

import dataclasses
import json
import math
import re

import pytest

from model.flight.params import (
    Params,
    dump_params,
    load_params,
    params_from_dict,
    params_to_dict,
    validate_params,
)
from model.flight.presets import get_preset, preset_names


def test_seed_preset_is_the_report_exactly():
    p = get_preset("seed-2018")
    assert (p.glide.Cd1, p.glide.Cd2, p.glide.CL1, p.glide.CL2, p.glide.CdL) == (0.0424, -0.2395, -0.0794, 0.3813, 28.4118)
    assert (p.climb.Cd1, p.climb.Cd2, p.climb.CL1, p.climb.CL2, p.climb.CdL, p.climb.F_N) == (
        -0.0082, -0.0830, 0.6730, 0.3987, 25.8872, 8.9438)
    assert p == Params()  # the defaults are the seed's preset
    assert preset_names()[0] == "seed-2018"


def test_json_round_trip(tmp_path):
    p = dataclasses.replace(Params(), wind=dataclasses.replace(Params().wind, x_m_s=-3.5))
    path = tmp_path / "p.json"
    dump_params(p, path)
    assert load_params(path) == p
    assert params_from_dict(json.loads(dump_params(p))) == p


def test_limits_section_is_optional():
    d = params_to_dict(Params())
    del d["limits"]
    assert params_from_dict(d) == Params()


def _bad(mutate):
    d = params_to_dict(Params())
    mutate(d)
    return d


@pytest.mark.parametrize(
    "mutate,message",
    [
        (lambda d: d.update(extra={}), "unknown section"),
        (lambda d: d.pop("glide"), "missing section"),
        (lambda d: d["airframe"].update(span_m=1.1), "unknown key.*span_m"),
        (lambda d: d["climb"].pop("F_N"), "missing key.*F_N"),
        (lambda d: d["airframe"].update(mass_kg=0.0), "mass_kg.*> 0"),
        (lambda d: d["airframe"].update(rho_kg_m3=-1.0), "rho_kg_m3"),
        (lambda d: d["airframe"].update(area_m2=math.nan), "area_m2.*finite"),
        (lambda d: d["glide"].update(CdL=-1.0), "CdL"),
        (lambda d: d["climb"].update(F_N=-2.0), "F_N"),
        (lambda d: d["wind"].update(x_m_s="fast"), "x_m_s.*number"),
        (lambda d: d["wind"].update(h_m_s=math.inf), "h_m_s.*finite"),
        (lambda d: d["limits"].update(stall_alpha_rad=2.0), "stall_alpha_rad"),
        (lambda d: d.update(glide=[1, 2]), "glide.*object"),
    ],
)
def test_bad_params_are_named(mutate, message):
    with pytest.raises(ValueError, match=message):
        params_from_dict(_bad(mutate), source="test.json")


def test_bad_files(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_params(tmp_path / "missing.json")
    p = tmp_path / "broken.json"
    p.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_params(p)
    p.write_text("[1, 2]")
    with pytest.raises(ValueError, match="JSON object"):
        load_params(p)


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(ValueError, match="seed-2018"):
        get_preset("nope")


def test_validate_catches_code_built_params():
    bad = dataclasses.replace(Params(), airframe=dataclasses.replace(Params().airframe, mass_kg=-1.0))
    with pytest.raises(ValueError, match="mass_kg"):
        validate_params(bad)


def test_scaled_coefficient():
    p = Params()
    assert p.climb.scaled("CL1", 1.3).CL1 == pytest.approx(0.6730 * 1.3)
    with pytest.raises(ValueError, match="coefficient"):
        p.climb.scaled("CL9", 1.3)


def test_envelope_round_trips_and_is_optional():
    from model.flight.params import Envelope, ModeEnvelope

    base = get_preset("seed-2018")
    assert "envelope" not in params_to_dict(base)
    env = Envelope(glide=ModeEnvelope(alpha_rad=(0.05, 0.2), airspeed_m_s=(9.0, 13.0), pitch_rad=(-0.2, 0.0),
                                      throttle=(0.0, 0.0)))
    p = dataclasses.replace(base, envelope=env)
    d = json.loads(dump_params(p))
    assert d["envelope"]["climb"] is None
    assert params_from_dict(d) == p


@pytest.mark.parametrize("bad, message", [
    ({"glide": {"alpha_rad": [0.2, 0.1], "airspeed_m_s": [1, 2], "pitch_rad": [0, 0], "throttle": [0, 0]}},
     "envelope.glide.alpha_rad: low 0.2 is above high 0.1"),
    ({"glide": {"alpha_rad": [0.1], "airspeed_m_s": [1, 2], "pitch_rad": [0, 0], "throttle": [0, 0]}},
     "envelope.glide.alpha_rad: expected [low, high]"),
    ({"glide": {"alpha_rad": [0, 1]}}, "envelope.glide: expected the keys"),
    ({"cruise": None}, "envelope: unknown key(s) cruise"),
    ([1, 2], "envelope: must be an object"),
])
def test_bad_envelopes_are_named(bad, message):
    d = params_to_dict(get_preset("seed-2018"))
    d["envelope"] = bad
    with pytest.raises(ValueError, match=re.escape(message)):
        params_from_dict(d, source="f.json")


# --------------------------------------------------------------------------------------------------
# hardening (issue 9): plausible bounds, and files that once crashed or flooded


def _file(tmp_path, text, name="p.json"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _seed_text(**raw):
    """The seed's params JSON with some values replaced by raw JSON text (``mass_kg="1e400"``)."""
    d = params_to_dict(Params())
    for key, text in raw.items():
        section = next(s for s in d if key in d[s])
        d[section][key] = f"@@{key}@@"
    out = json.dumps(d)
    for key, text in raw.items():
        out = out.replace(f'"@@{key}@@"', text)
    return out


@pytest.mark.parametrize("raw", ["1" + "0" * 400, "9" * 5000, "-" + "9" * 4400])
def test_integers_beyond_any_float_are_refused_naming_the_file(tmp_path, raw):
    with pytest.raises(ValueError, match=r"big\.json: airframe\.mass_kg: must be finite"):
        load_params(_file(tmp_path, _seed_text(mass_kg=raw), "big.json"))
    d = params_to_dict(Params())
    d["airframe"]["mass_kg"] = int(raw[:300])  # a Python int from code: no OverflowError either
    with pytest.raises(ValueError, match="mass_kg"):
        params_from_dict(d, source="code")


def test_deep_nesting_and_huge_strings_are_refused_briefly(tmp_path):
    with pytest.raises(ValueError, match=r"deep\.json.*nested too deeply"):
        load_params(_file(tmp_path, _seed_text(mass_kg="[" * 1000 + "]" * 1000), "deep.json"))
    with pytest.raises(ValueError, match=r"huge\.json.*limit"):
        load_params(_file(tmp_path, _seed_text(mass_kg='"' + "x" * 5_000_000 + '"'), "huge.json"))
    long = _file(tmp_path, _seed_text(mass_kg='"' + "x" * 500_000 + '"'), "long.json")
    with pytest.raises(ValueError, match=r"long\.json.*expected a number") as ei:
        load_params(long)
    assert len(str(ei.value)) < len(str(long)) + 150 and "500000 characters" in str(ei.value)
    d = params_to_dict(Params())
    d["glide"].update({f"k{i}": 1 for i in range(20000)})
    with pytest.raises(ValueError, match=r"\(and 19988 more\)") as ei:
        params_from_dict(d, source="f.json")
    assert len(str(ei.value)) < 300


def test_a_device_is_read_within_the_limit(limited_robird):
    o = limited_robird.run("params", "--params", "/dev/zero")  # limited: a regression reads without end
    assert o.crash is None and o.code == 1 and "/dev/zero: more than" in o.stderr, o
    with pytest.raises(ValueError, match=r"/dev/null: not valid JSON"):
        load_params("/dev/null")


@pytest.mark.parametrize("where", ["glide.CdL", "climb.Cd1", "climb.CL2", "climb.Cd2"])
def test_absurd_coefficients_are_refused(tmp_path, where):
    # 1e300 in these made a plan run for minutes (climb.Cd2: 7.5 GB, then a MemoryError)
    mode, name = where.split(".")
    d = params_to_dict(Params())
    d[mode][name] = 1e300
    with pytest.raises(ValueError, match=rf"x\.json: {where}: 1e\+300 is outside the plausible range"):
        params_from_dict(d, source="x.json")
    with pytest.raises(ValueError, match=where):
        validate_params(Params().with_aero(mode, dataclasses.replace(Params().aero(mode), **{name: 1e300})))


def test_the_bounds_hold_every_preset_and_refuse_just_beyond():
    from model.flight.params import BOUNDS

    for name in preset_names():
        validate_params(get_preset(name))
    base = Params()
    for section, table in BOUNDS.items():
        for name, (lo, hi) in table.items():
            for mode in (("glide", "climb") if section == "aero" else (section,)):
                obj = getattr(base, mode)
                for beyond in (lo - 1e-6 * max(1.0, abs(lo)), hi + 1e-6 * max(1.0, abs(hi))):
                    bad = dataclasses.replace(base, **{mode: dataclasses.replace(obj, **{name: beyond})})
                    with pytest.raises(ValueError, match=rf"{mode}\.{name}"):
                        validate_params(bad)


def test_wing_loading_and_thrust_over_weight_are_bounded():
    light = dataclasses.replace(Params().airframe, mass_kg=0.001, area_m2=2.0)  # 0.5 g/m^2: a kite of paper
    with pytest.raises(ValueError, match="wing loading"):
        validate_params(dataclasses.replace(Params(), airframe=light))
    tiny = dataclasses.replace(Params().airframe, mass_kg=0.01, area_m2=0.005)  # 2 kg/m^2, weight 0.098 N
    rocket = Params(airframe=tiny, climb=dataclasses.replace(Params().climb, F_N=5.0))
    with pytest.raises(ValueError, match="thrust over weight"):
        validate_params(rocket)
    d = params_to_dict(rocket)
    with pytest.raises(ValueError, match=r"r\.json: climb\.F_N: thrust over weight"):
        params_from_dict(d, source="r.json")


def test_plans_at_the_corners_of_the_bounds_end_within_the_limits(tmp_path, limited_robird):
    # the slowest corners of a search of 300 random corners (each under 4 s here, at most 0.5 GB)
    from model.flight.params import Airframe, AeroCoefficients, Wind

    corners = [
        Params(airframe=Airframe(25.0, 2.0, 2.0), glide=AeroCoefficients(5.0, 50.0, -5.0, -10.7, 1000.0, 500.0),
               climb=AeroCoefficients(5.0, -50.0, -2.75, -50.0, 289.0, 0.0), wind=Wind(0.0, -50.0)),
        Params(airframe=Airframe(12.3, 2.0, 1.28), glide=AeroCoefficients(0.93, -50.0, 5.0, -50.0, 1000.0, 0.0),
               climb=AeroCoefficients(-5.0, 50.0, 5.0, 50.0, 0.0, 0.0)),
        Params(airframe=Airframe(0.001, 0.0001, 2.0), glide=AeroCoefficients(1.86, 50.0, 5.0, 50.0, 791.0, 300.0),
               climb=AeroCoefficients(5.0, -50.0, 5.0, -30.9, 0.0, 0.0)),
    ]
    for i, p in enumerate(corners):
        path = tmp_path / f"corner{i}.json"
        dump_params(validate_params(p), path)
        o = limited_robird.run("plan", "--params", str(path), "--json")
        assert o.crash is None and o.code in (0, 3), o
