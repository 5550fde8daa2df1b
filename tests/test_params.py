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
