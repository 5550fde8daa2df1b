"""Physical checks: what each finds on sets of known physics, on the presets, and on plans."""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.flight.checks import (
    GLIDE_RATIO_RANGE,
    PLAN_CODES,
    SET_CODES,
    check_flight,
    check_grid_edge,
    check_params,
    drag_along_airspeed,
    energy_floor_J,
    thrust_work_J,
)
from model.flight.dynamics import mode_constants, rhs
from model.flight.integrate import Trajectory, simulate
from model.flight.params import AeroCoefficients, Envelope, Limits, ModeEnvelope, Params, Wind
from model.flight.power import POWER_KINDS, make_power_model
from model.flight.presets import DEFAULT_PRESET, get_preset
from model.flight.steady import best_glide
from model.planning.planner import Grid, Scenario, plan
from model.planning.scenario import SEED_2018_GRID

SEED = get_preset("seed-2018")
SMALL = Grid(n_pitch=7, n_thrust=5)


def codes(findings, mode="any"):
    return {f.code for f in findings if mode == "any" or f.mode == mode}


# --------------------------------------------------------------------------------------------------
# the drag along the airspeed is the aerodynamic force's power


@settings(max_examples=60, deadline=None)
@given(u=st.floats(1.0, 40.0), w=st.floats(-15.0, 15.0), pitch=st.floats(-0.6, 0.6),
       mode=st.sampled_from(["glide", "climb"]))
def test_drag_along_airspeed_is_minus_the_aerodynamic_power(u, w, pitch, mode):
    # rhs minus gravity and thrust leaves the aerodynamic acceleration; its power on (u, w) is -k V^3 Dw
    c = mode_constants(SEED, mode, np.array([pitch]), np.array([0.6]))
    d = rhs(np.array([[u], [w], [0.0], [0.0]]), c)
    aero_power = (d[0, 0] - c.ax0[0]) * u + (d[1, 0] - c.az0[0]) * w
    k = SEED.airframe.k_per_m
    dw = drag_along_airspeed(SEED.aero(mode), math.atan2(w, u))
    assert aero_power == pytest.approx(-k * math.hypot(u, w) ** 3 * float(dw), rel=1e-9, abs=1e-9)


def test_seed_climb_set_adds_energy_and_is_flagged():
    f = check_params(SEED)
    assert "drag-negative" in codes(f, "climb")
    # at throttle 0 the seed's climb set still climbs from (0, 20) to (300, 50): for 0 J, below m g dh
    r = plan(Scenario(grid=Grid(n_pitch=21, pitch_range_rad=(-0.4, 0.4), n_thrust=1, thrust_range=(0.0, 0.0))), SEED)
    assert r.best is not None and r.best.energy_J == 0.0
    assert "energy-below-floor" in codes(r.findings)


def test_seed_glide_set_passes_its_drag_check_though_its_axial_coefficient_turns_negative():
    # Cd1 + Cd2 alpha < 0 above 0.177 rad, but the normal force's backward component keeps the drag along
    # the airspeed positive: the glide set never adds energy
    g = SEED.glide
    alpha = np.linspace(-0.6, 0.6, 1201)
    assert np.any(g.Cd1 + g.Cd2 * alpha < 0)
    assert drag_along_airspeed(g, alpha).min() > 0
    assert "drag-negative" not in codes(check_params(SEED), "glide")


@pytest.mark.parametrize("power", POWER_KINDS)
def test_the_default_preset_passes_every_check(power):
    assert DEFAULT_PRESET != "seed-2018"
    assert check_params(get_preset(DEFAULT_PRESET), make_power_model(power), entry_airspeed_m_s=12.0) == []


def test_non_physical_coefficients_are_reported_not_refused():
    # the fitted set of the issue: a lift that falls with alpha; and an induced drag below zero
    glide = dataclasses.replace(SEED.glide, CL2=-5.6, CdL=-1.0)
    f = check_params(dataclasses.replace(SEED, glide=glide))
    assert {"lift-slope-negative", "induced-drag-negative"} <= codes(f, "glide")
    f = check_params(dataclasses.replace(SEED, climb=dataclasses.replace(SEED.climb, F_N=-1.0)))
    assert "thrust-negative" in codes(f, "climb")
    assert codes(f) <= set(SET_CODES)


def test_glide_ratio_bounds():
    lo, hi = GLIDE_RATIO_RANGE
    assert lo <= best_glide(SEED, (-0.6, 0.6)).glide_ratio <= hi  # the seed's 6.4
    # a textbook wing (lift slope 4.8 /rad): zero-lift drag 0.02 glides at 11.4, plausible; 0.01 at 20, not
    wing = AeroCoefficients(Cd1=0.02, Cd2=0.0, CL1=0.2, CL2=4.8, CdL=0.0)
    assert not codes(check_params(dataclasses.replace(SEED, glide=wing)), "glide")
    slick = dataclasses.replace(wing, Cd1=0.01)
    f = [x for x in check_params(dataclasses.replace(SEED, glide=slick)) if x.code == "glide-ratio-implausible"]
    assert len(f) == 1 and f"above {hi:g}" in f[0].message
    brick = AeroCoefficients(Cd1=2.0, Cd2=0.0, CL1=0.0, CL2=0.3, CdL=0.5)
    f = [x for x in check_params(dataclasses.replace(SEED, glide=brick)) if x.code == "glide-ratio-implausible"]
    assert len(f) == 1 and ("below" in f[0].message or "cannot glide" in f[0].message)


def test_several_steady_states_say_which_the_planner_uses():
    # an S-shaped lift curve (linear lift plus the induced-drag term) can give two stable glides at one pitch
    s_curve = AeroCoefficients(Cd1=0.155, Cd2=0.68, CL1=0.59, CL2=1.83, CdL=17.9)
    f = [x for x in check_params(dataclasses.replace(SEED, glide=s_curve), entry_airspeed_m_s=12.0)
         if x.code == "equilibria-multiple"]
    assert len(f) == 1 and f[0].mode == "glide"
    assert f[0].message.count("(stable)") >= 2 and "the planner" in f[0].message and "settles at" in f[0].message
    # a stable state beside an unstable one (the seed's climb set at pitch 0.54, throttle 0.4) is no ambiguity
    from model.flight.steady import all_equilibria

    roots = all_equilibria(mode_constants(SEED, "climb", np.array([0.54]), np.array([0.4])))[0]
    assert [r[3] for r in roots] == [True, False]
    for preset in ("seed-2018", "calibrated"):
        assert not [x for x in check_params(get_preset(preset)) if x.code == "equilibria-multiple"]


def test_negative_power_is_flagged():
    pm = make_power_model("cubic", cubic_a2_W=400.0)
    assert float(np.min(pm.power_W(np.linspace(0, 1, 101)))) < 0
    f = check_params(get_preset(DEFAULT_PRESET), pm)
    assert codes(f) == {"power-negative"} and f[0].mode == "power"
    assert codes(check_params(get_preset(DEFAULT_PRESET), make_power_model("cubic", cubic_a2_W=-400.0))) == set()


def test_check_params_names_bad_arguments():
    with pytest.raises(ValueError, match="params"):
        check_params("seed")
    with pytest.raises(ValueError, match="alpha_range_rad"):
        check_params(SEED, alpha_range_rad=(0.5, -0.5))
    with pytest.raises(ValueError, match="entry_airspeed_m_s"):
        check_params(SEED, entry_airspeed_m_s=0.0)
    with pytest.raises(ValueError, match="glide.Cd1"):
        check_params(dataclasses.replace(SEED, glide=dataclasses.replace(SEED.glide, Cd1=math.nan)))


# --------------------------------------------------------------------------------------------------
# checks of a plan


@pytest.fixture(scope="module")
def seed_plan():
    return plan(Scenario(grid=SEED_2018_GRID), SEED)


def test_seed_plan_says_its_energy_is_not_honest(seed_plan):
    assert {"drag-negative", "efficiency-over-1", "energy-below-floor"} <= codes(seed_plan.findings)
    assert codes(seed_plan.findings) <= set(SET_CODES) | set(PLAN_CODES)
    d = seed_plan.to_dict()
    assert {"mode", "code", "message"} <= set(d["findings"][0])


def test_thrust_work_matches_a_dense_simulation_of_the_climb(seed_plan):
    c = seed_plan.refined.candidate
    w = thrust_work_J(SEED, c.trajectory, c.thrust)
    sim = simulate(SEED, "climb", c.pitch_rad, c.thrust, airspeed_m_s=12.0, duration_s=c.t_switch_s, n_samples=4001)
    tr = sim.trajectory
    dense = SEED.climb.F_N * c.thrust * float(np.sum(0.5 * (tr.u_b_m_s[1:] + tr.u_b_m_s[:-1]) * np.diff(tr.t_s)))
    assert w == pytest.approx(dense, rel=2e-3)
    assert w > c.energy_J  # the seed's thrust constant and power curve imply an efficiency above 1


def _level_trajectory(h0, h1, v0, v1, t1=10.0, n=11):
    t = np.linspace(0.0, t1, n)
    z = np.zeros(n)
    v = np.linspace(v0, v1, n)
    return Trajectory(t_s=t, x_m=t * 10, h_m=np.linspace(h0, h1, n), vx_m_s=v, vh_m_s=z, u_b_m_s=v, w_b_m_s=z,
                      alpha_rad=z, airspeed_m_s=v, mode=np.zeros(n, int), energy_J=z)


def test_energy_floor_is_m_g_dh_in_still_air_and_credits_speed_and_updraft():
    af = SEED.airframe
    floor, parts = energy_floor_J(SEED, _level_trajectory(20.0, 50.0, 12.0, 12.0))
    assert floor == pytest.approx(af.mass_kg * af.g_m_s2 * 30.0)
    slower, _ = energy_floor_J(SEED, _level_trajectory(20.0, 50.0, 12.0, 10.0))
    assert slower == pytest.approx(floor - 0.5 * af.mass_kg * (144.0 - 100.0))
    up, _ = energy_floor_J(dataclasses.replace(SEED, wind=Wind(h_m_s=1.0)), _level_trajectory(20.0, 50.0, 12.0, 12.0))
    assert up == pytest.approx(floor - af.mass_kg * af.g_m_s2 * 1.0 * 10.0)
    assert energy_floor_J(SEED, _level_trajectory(50.0, 20.0, 12.0, 12.0))[0] == 0.0  # a descent needs nothing


def test_glide_only_plans_have_no_energy_findings():
    r = plan(Scenario(start_m=(0.0, 100.0), goal_m=(300.0, 20.0)))
    assert r.kind == "glide-only"
    assert not codes(r.findings) & {"efficiency-over-1", "energy-below-floor"}


def test_outside_envelope(seed_plan):
    c = seed_plan.refined.candidate
    wide = ModeEnvelope(alpha_rad=(-1.5, 1.5), airspeed_m_s=(0.0, 200.0), pitch_rad=(-1.0, 1.0), throttle=(0.0, 1.0))
    narrow = ModeEnvelope(alpha_rad=(0.0, 0.1), airspeed_m_s=(8.0, 12.0), pitch_rad=(0.1, 0.2), throttle=(0.8, 1.0))
    kw = dict(climb_pitch_rad=c.pitch_rad, throttle=c.thrust, glide_pitch_rad=seed_plan.glide.pitch_rad,
              energy_J=c.energy_J)
    for env, expect in ((None, set()), (Envelope(glide=wide, climb=wide), set()),
                        (Envelope(climb=narrow), {"climb"}), (Envelope(glide=narrow, climb=narrow), {"glide", "climb"})):
        f = check_flight(dataclasses.replace(SEED, envelope=env), c.trajectory, **kw)
        assert {x.mode for x in f if x.code == "outside-envelope"} == expect
    f = check_flight(dataclasses.replace(SEED, envelope=Envelope(climb=narrow)), c.trajectory, **kw)
    msg = next(x.message for x in f if x.code == "outside-envelope")
    assert "throttle 0.200" in msg and "pitch" in msg and "airspeed" in msg
    # and the planner fills it in from params.envelope
    r = plan(Scenario(grid=SMALL), dataclasses.replace(SEED, envelope=Envelope(climb=narrow)))
    assert "outside-envelope" in codes(r.findings, "climb")


def test_default_pitch_grid_covers_what_the_bird_can_fly():
    # a climb starts level, so alpha starts at the pitch: the grid reaches the stall angle
    g = Grid()
    assert g.pitch_range_rad[1] >= Limits().stall_alpha_rad and g.pitch_range_rad[0] <= -Limits().stall_alpha_rad
    assert set(np.round(SEED_2018_GRID.pitches(), 9)) <= set(np.round(g.pitches(), 9))  # the seed's nodes kept


def test_optimum_on_the_grid_edge_is_said_and_the_default_grid_lowers_it():
    cal = get_preset("calibrated")
    narrow = plan(Scenario(grid=SEED_2018_GRID), cal)
    edge = [f for f in narrow.findings if f.code == "optimum-on-grid-edge"]
    assert len(edge) == 1 and "highest pitch" in edge[0].message
    wide = plan(Scenario(), cal)
    assert "optimum-on-grid-edge" not in codes(wide.findings)
    assert wide.refined.candidate.energy_J < 0.95 * narrow.refined.candidate.energy_J
    # physical limits are not grid edges: throttle 1, and a top pitch at the stall angle
    assert check_grid_edge(0.6, 1.0, (-0.6, 0.6), 31, (0.2, 1.0), 17, 0.6) == []
    assert len(check_grid_edge(0.0, 0.2, (-0.6, 0.6), 31, (0.2, 1.0), 17, 0.6)) == 1  # lowest throttle 0.2 > 0
    assert check_grid_edge(0.4, 0.5, (0.4, 0.4), 1, (0.5, 0.5), 1, 0.6) == []  # one node is a choice


# --------------------------------------------------------------------------------------------------
# CLI


def test_params_check_exit_codes(cli):
    code, out, _ = cli("params", "--check")
    assert code == 0 and "passes" in out
    code, out, _ = cli("params", "--check", "--preset", "seed-2018", "--json")
    d = json.loads(out)
    assert code == 4 and d["ok"] is False and "drag-negative" in {f["code"] for f in d["findings"]}
    code, out, _ = cli("params", "--check", "--cubic-a2", "400")
    assert code == 4 and "power-negative" in out
    code, out, _ = cli("params", "--check", "--power", "quadratic", "--json")
    assert code == 0 and json.loads(out) == {"ok": True, "findings": []}


def test_params_check_flags_are_checked(cli):
    code, _, err = cli("params", "--power", "cubic")
    assert code == 1 and len(err.strip().splitlines()) == 1 and "--check" in err
    code, _, err = cli("params", "--check", "--list")
    assert code == 1 and "--check" in err


def test_plan_prints_findings_in_plain_words(cli):
    code, out, _ = cli("plan", "--preset", "seed-2018", "--pitches", "7", "--thrusts", "5")
    assert code == 0 and "physical checks:" in out and "drag-negative (climb):" in out
    code, out, _ = cli("plan", "--power", "cubic", "--cubic-a2", "400", "--pitches", "7", "--thrusts", "5", "--json")
    assert "power-negative" in {f["code"] for f in json.loads(out)["findings"]}


def test_study_reports_carry_findings(cli):
    code, out, _ = cli("study", "mission", "--preset", "seed-2018", "--pitches", "7", "--thrusts", "5", "--json", "--quiet")
    assert code == 0 and "energy-below-floor" in {f["code"] for f in json.loads(out)["findings"]}
    code, out, _ = cli("study", "thrust", "--preset", "seed-2018", "--pitches", "7", "--thrusts", "5", "--quiet")
    assert code == 0 and "drag-negative (climb):" in out


# --------------------------------------------------------------------------------------------------
# one default everywhere, and it is the physical one


def test_plan_studies_and_cli_default_to_the_default_preset(cli):
    from model.flight.params import dump_params
    from model.studies.common import check_study_inputs

    default = get_preset(DEFAULT_PRESET)
    assert plan(Scenario(grid=SMALL)).params == default
    assert check_study_inputs(None, None, POWER_KINDS)[1] == default
    code, out, _ = cli("params", "--dump")
    assert code == 0 and out == dump_params(default)
    code, out, _ = cli("params", "--list")
    assert "seed-2018" in out.split()  # the report's set stays one flag away
