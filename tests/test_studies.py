"""The seed's studies: one plan serves every power model, Table 4.3's rows, Monte Carlo, mission, report."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from model.flight.params import Params
from model.planning.planner import Grid, Scenario, plan
from model.flight.power import POWER_KINDS, make_power_model
from model.studies.mission import mission_summary
from model.studies.monte_carlo_study import monte_carlo, monte_carlo_from_fit
from model.studies.sensitivity import (
    SEED_COEFFICIENTS,
    SensitivityRow,
    all_coefficients,
    parse_coefficient,
    sensitivity_study,
    tornado,
)
from model.studies.surface import energy_surface
from model.studies.thrust import thrust_study

SMALL = Grid(n_pitch=7, n_thrust=5)
SCEN = Scenario(grid=SMALL)


@pytest.fixture(scope="module")
def surface():
    calls = []
    s = energy_surface(SCEN, Params(), refine=True, progress=lambda d, t: calls.append((d, t)))
    s.progress_calls = calls  # one plan per power model with refine
    return s


@pytest.fixture(scope="module")
def thrust():
    return thrust_study(SCEN, Params(), refine=False)


@pytest.fixture(scope="module")
def sens():
    # the seed's raise, our lowering, and a 0 % change that must reproduce the baseline
    return sensitivity_study(SCEN, Params(), changes_pct=(30.0, -30.0, 0.0))


# --------------------------------------------------------------------------------------------------
# energy surface and thrust study


def test_surface_reuses_one_plan_for_every_power_model(surface):
    # E = P(throttle) * t_switch: the shared switch-time grid gives each model's own plan exactly
    assert surface.kind == "climb-glide" and surface.feasible
    for k in POWER_KINDS:
        own = plan(dataclasses.replace(SCEN, power=k), Params(), refine=False, trajectories=False)
        np.testing.assert_allclose(surface.energy(k), own.energy_grid(), rtol=1e-12, equal_nan=True)
        assert surface.optimum[k].energy_J == pytest.approx(own.best.energy_J, rel=1e-12)
        assert (surface.optimum[k].pitch_rad, surface.optimum[k].thrust) == (own.best.pitch_rad, own.best.thrust)
        assert surface.refined[k].energy_J <= surface.optimum[k].energy_J
    assert surface.progress_calls == [(0, 3), (1, 3), (2, 3), (3, 3)]


def test_energy_optimal_pitch_is_the_shortest_climb_at_every_thrust(surface, thrust):
    t_sw = surface.switch_time_s
    for j in range(t_sw.shape[1]):
        col = t_sw[:, j]
        if not np.isfinite(col).any():
            assert np.isnan(thrust.min_switch_time_s[j])
            continue
        shortest = int(np.nanargmin(col))
        assert thrust.best_pitch_rad[j] == surface.pitches_rad[shortest]
        assert thrust.min_switch_time_s[j] == col[shortest]
        for k in surface.powers:
            e = surface.energy(k)[:, j]
            assert int(np.nanargmin(e)) == shortest
            assert thrust.energy_J[surface.powers.index(k), j] == pytest.approx(np.nanmin(e), rel=1e-12)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(coeffs=st.lists(st.floats(0.1, 500.0), min_size=1, max_size=4))
def test_any_throttle_only_power_curve_keeps_the_shortest_climb_optimal(surface, coeffs):
    # power depending on the throttle alone scales a throttle column, so the column's best pitch stays put
    pm = dataclasses.replace(make_power_model("linear"), coefficients_W=tuple(coeffs))
    e = pm.power_W(surface.thrusts)[None, :] * surface.switch_time_s
    for j in range(e.shape[1]):
        if np.isfinite(e[:, j]).any():
            assert np.nanargmin(e[:, j]) == np.nanargmin(surface.switch_time_s[:, j])


def test_thrust_study_shortcut_against_the_plan(thrust):
    for i, k in enumerate(thrust.powers):
        grid_min = np.nanmin(thrust.energy_J[i])
        # with the grid plan the shortcut at grid throttles is the plan itself
        assert thrust.plan_optimum[k].source == "grid"
        assert thrust.plan_optimum[k].energy_J == pytest.approx(grid_min, rel=1e-12)
        # the interpolated curve passes through the grid values and its minimum is no worse
        ok = np.isfinite(thrust.energy_J[i])
        at_nodes = np.interp(thrust.thrusts[ok], thrust.fine_thrusts, thrust.fine_energy_J[i])
        np.testing.assert_allclose(at_nodes[[0, -1]], thrust.energy_J[i][ok][[0, -1]], rtol=1e-9)
        assert thrust.shortcut[k].energy_J <= grid_min + 1e-9
    for row in thrust.comparison():
        assert row["difference_J"] == pytest.approx(row["shortcut_energy_J"] - row["plan_energy_J"])


def test_thrust_study_refined_plan_is_no_worse_than_the_grid():
    t = thrust_study(SCEN, Params(), powers=("linear",), refine=True)
    assert t.plan_optimum["linear"].source == "refined"
    assert t.plan_optimum["linear"].energy_J <= t.grid_optimum["linear"].energy_J


def test_glide_only_scenario_needs_no_energy():
    calls = []
    s = energy_surface(dataclasses.replace(SCEN, goal_m=(100.0, 0.0)), Params(), refine=True,
                       progress=lambda d, t: calls.append((d, t)))
    assert calls[-1] == (3, 3)  # nothing to refine, the progress still completes
    assert s.kind == "glide-only"
    for k in POWER_KINDS:
        assert s.optimum[k].energy_J == 0.0 and s.optimum[k].source == "glide-only"


def test_unreachable_scenario_has_no_optimum():
    s = energy_surface(dataclasses.replace(SCEN, goal_m=(10.0, 200.0)), Params())
    assert s.kind == "unreachable" and not s.feasible and s.warnings


# --------------------------------------------------------------------------------------------------
# sensitivity


def test_sensitivity_table_has_every_row_of_the_seed(sens):
    have = {(r.mode, r.coefficient, r.change_pct, r.power) for r in sens.rows}
    for mode, name in SEED_COEFFICIENTS:  # Table 4.3: +30 % of climb CL1, climb Cd1, glide CL2
        for k in ("linear", "quadratic", "cubic"):
            assert (mode, name, 30.0, k) in have
            assert (mode, name, -30.0, k) in have
    assert {(r.power, r.change_pct) for r in sens.rows if r.mode is None} == {(k, 0.0) for k in POWER_KINDS}
    assert len(sens.rows) == 3 + 3 * 3 * 3


def test_zero_change_changes_nothing(sens):
    for r in sens.rows:
        if r.mode is not None and r.change_pct == 0.0:
            b = sens.baseline(r.power)
            assert (r.thrust, r.pitch_rad, r.energy_J) == (b.thrust, b.pitch_rad, b.energy_J)
            assert (r.grid_thrust, r.grid_pitch_rad, r.grid_energy_J) == (b.grid_thrust, b.grid_pitch_rad, b.grid_energy_J)
            assert r.energy_change_pct == 0.0


def test_baseline_equals_the_plan(sens):
    for k in POWER_KINDS:
        p = plan(dataclasses.replace(SCEN, power=k), Params(), trajectories=False)
        b = sens.baseline(k)
        assert (b.thrust, b.pitch_rad, b.energy_J) == (p.refined.candidate.thrust, p.refined.candidate.pitch_rad,
                                                       p.refined.candidate.energy_J)
        assert (b.grid_thrust, b.grid_pitch_rad, b.grid_energy_J) == (p.best.thrust, p.best.pitch_rad, p.best.energy_J)


def test_changes_act_on_the_signed_coefficient(sens):
    base = Params().climb.Cd1  # negative in the seed's climb set
    r = next(r for r in sens.rows if (r.mode, r.coefficient, r.change_pct) == ("climb", "Cd1", 30.0))
    assert r.value == pytest.approx(1.3 * base) and r.value < base < 0


def test_grid_optimum_mode_needs_one_plan_per_variant():
    s = sensitivity_study(SCEN, Params(), coefficients=["climb.CL1"], changes_pct=(30.0,), refine=False)
    assert s.n_plans == 2
    assert all(r.optimum == "grid" and r.energy_J == r.grid_energy_J for r in s.rows)


def test_progress_reports_every_variant():
    calls = []
    sensitivity_study(SCEN, Params(), coefficients=[("glide", "CL2")], changes_pct=(10.0, -10.0), refine=False,
                      progress=lambda d, t: calls.append((d, t)))
    assert calls[0] == (0, 3) and calls[-1] == (3, 3)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_threads_give_the_same_rows():
    kw = dict(coefficients=[("climb", "CL1"), ("glide", "CL2")], changes_pct=(20.0,), refine=False)
    one = sensitivity_study(SCEN, Params(), workers=1, **kw)
    two = sensitivity_study(SCEN, Params(), workers=2, **kw)
    assert [r.to_dict() for r in one.rows] == [r.to_dict() for r in two.rows]


def _row(power, mode, coef, pct, energy, base):
    return SensitivityRow(mode=mode, coefficient=coef, change_pct=pct, power=power, value=None, thrust=0.2,
                          pitch_rad=0.0, energy_J=energy, energy_change_pct=None if mode is None else 100 * (energy - base) / base,
                          grid_thrust=0.2, grid_pitch_rad=0.0, grid_energy_J=energy, optimum="grid", kind="climb-glide")


@given(swings=st.lists(st.floats(0.0, 50.0), min_size=1, max_size=6, unique=True))
def test_tornado_ranks_by_swing(swings):
    base = 100.0
    rows = [_row("linear", None, None, 0.0, base, base)]
    for i, s in enumerate(swings):
        rows += [_row("linear", "climb", f"c{i}", -30.0, base + s / 2, base), _row("linear", "climb", f"c{i}", 30.0, base - s / 2, base)]
    bars = tornado(rows)
    assert [b.rank for b in bars] == list(range(1, len(swings) + 1))
    got = [b.swing_J for b in bars]
    assert got == sorted(got, reverse=True)
    np.testing.assert_allclose(sorted(got), sorted(swings), atol=1e-9)


def test_sensitivity_bad_input():
    with pytest.raises(ValueError, match="coefficient"):
        sensitivity_study(SCEN, Params(), coefficients=["climb.XX"])
    with pytest.raises(ValueError, match="coefficient"):
        parse_coefficient("CL1")
    with pytest.raises(ValueError, match="changes_pct"):
        sensitivity_study(SCEN, Params(), changes_pct=(math.nan,))
    with pytest.raises(ValueError, match="CdL"):  # a -150 % change makes the induced drag negative
        sensitivity_study(SCEN, Params(), coefficients=["climb.CdL"], changes_pct=(-150.0,))
    with pytest.raises(ValueError, match="powers"):
        sensitivity_study(SCEN, Params(), powers=("quartic",))
    with pytest.raises(ValueError, match="workers"):
        sensitivity_study(SCEN, Params(), workers=0)
    assert ("glide", "F_N") not in all_coefficients() and ("climb", "F_N") in all_coefficients()


# --------------------------------------------------------------------------------------------------
# Monte Carlo


def test_monte_carlo_without_spread_reproduces_the_fitted_plan():
    p = Params()
    mc = monte_carlo(SCEN, p, "climb", ("CL1", "Cd1"), [p.climb.CL1, p.climb.Cd1], np.zeros((2, 2)), n_samples=3, seed=1,
                     powers=("linear", "cubic"))
    assert mc.valid.all()
    for i, k in enumerate(mc.powers):
        np.testing.assert_allclose(mc.energy_J[i], mc.baseline[k].energy_J, rtol=1e-12)
        s = mc.summary()[i]
        assert s["n_feasible"] == 3 and s["energy_std_J"] == pytest.approx(0.0, abs=1e-9)


def test_monte_carlo_draws_are_reproducible_and_unphysical_draws_are_not_planned():
    p = Params()
    # CdL's standard error as large as its value: some draws go negative and must be set aside
    kw = dict(mode="climb", names=("CdL",), mean=[p.climb.CdL], covariance=[[p.climb.CdL ** 2]], n_samples=6,
              powers=("linear",))
    a = monte_carlo(SCEN, p, seed=3, **kw)
    b = monte_carlo(SCEN, p, seed=3, **kw)
    np.testing.assert_array_equal(a.samples, b.samples)
    np.testing.assert_array_equal(a.energy_J, b.energy_J)
    assert np.all(a.valid == (a.samples[:, 0] >= 0))
    assert np.all(np.isnan(a.energy_J[0][~a.valid]))
    assert len(a.to_frame()) == 6


def test_monte_carlo_from_a_fit_like_object():
    p = Params()
    fit = SimpleNamespace(mode="glide", names=("CL2",), coefficients={"CL2": p.glide.CL2}, covariance=np.array([[1e-4]]),
                          params=p)
    mc = monte_carlo_from_fit(fit, SCEN, n_samples=2, seed=0, powers=("quadratic",))
    assert mc.mode == "glide" and mc.samples.shape == (2, 1)
    with pytest.raises(ValueError, match="fit"):
        monte_carlo_from_fit(SimpleNamespace(mode="glide"), SCEN)


def test_monte_carlo_bad_input():
    p = Params()
    with pytest.raises(ValueError, match="covariance"):
        monte_carlo(SCEN, p, "climb", ("CL1", "Cd1"), [0.6, 0.0], [[1.0, 2.0], [2.0, 1.0]], n_samples=1)
    with pytest.raises(ValueError, match="covariance"):
        monte_carlo(SCEN, p, "climb", ("CL1",), [0.6], [[1.0, 0.0], [0.0, 1.0]], n_samples=1)
    with pytest.raises(ValueError, match="names"):
        monte_carlo(SCEN, p, "climb", ("XX",), [0.6], [[1.0]], n_samples=1)
    with pytest.raises(ValueError, match="mode"):
        monte_carlo(SCEN, p, "hover", ("CL1",), [0.6], [[1.0]], n_samples=1)
    with pytest.raises(ValueError, match="n_samples"):
        monte_carlo(SCEN, p, "climb", ("CL1",), [0.6], [[1.0]], n_samples=0)


# --------------------------------------------------------------------------------------------------
# mission


@pytest.fixture(scope="module")
def mission():
    return mission_summary(SCEN, Params(), battery_Wh=30.0, usable_fraction=0.8, powers=("linear", "quadratic"))


def test_mission_floor_and_battery(mission):
    air = Params().airframe
    dh = SCEN.goal_m[1] - SCEN.start_m[1]
    for r in mission.rows:
        assert r.floor_J == pytest.approx(air.mass_kg * air.g_m_s2 * dh)
        assert r.floor_ratio == pytest.approx(r.energy_J / r.floor_J)
        assert r.below_floor == (r.energy_J < r.floor_J)
        assert r.battery_fraction * r.flights_per_charge == pytest.approx(1.0)
        assert r.battery_fraction == pytest.approx(r.energy_J / (30.0 * 3600 * 0.8))
        assert r.endurance_min == pytest.approx(r.flights_per_charge * r.flight_time_s / 60)
        # the mechanical energy gained includes the height, plus what the Robird arrives faster with
        assert r.mechanical_J is not None
    # a plan cheaper than lifting the mass is physically impossible: it must be flagged
    assert all(any(r.power in w for w in mission.warnings) for r in mission.rows if r.below_floor)


def test_mission_glide_only_and_descent():
    m = mission_summary(dataclasses.replace(SCEN, goal_m=(100.0, 0.0)), Params(), powers=("linear",))
    r = m.rows[0]
    assert r.source == "glide-only" and r.energy_J == 0.0 and r.floor_J == 0.0
    assert r.flights_per_charge == math.inf and r.floor_ratio is None and not r.below_floor


def test_mission_bad_battery():
    with pytest.raises(ValueError, match="battery_Wh"):
        mission_summary(SCEN, Params(), battery_Wh=0.0)
    with pytest.raises(ValueError, match="usable_fraction"):
        mission_summary(SCEN, Params(), usable_fraction=1.5)


# --------------------------------------------------------------------------------------------------
# data forms and report


def test_tables_and_json_forms(surface, thrust, sens, mission):
    import json

    assert len(surface.to_frame()) == 3 * SMALL.n_pitch * SMALL.n_thrust
    assert len(thrust.to_frame()) == 3 * SMALL.n_thrust
    assert set(sens.to_frame().columns) >= {"mode", "coefficient", "change_pct", "power", "thrust", "pitch_rad", "energy_J"}
    for obj in (surface, thrust, sens, mission):
        text = json.dumps(obj.to_dict(), allow_nan=False)  # NaN must become null
        assert json.loads(text)["study"] in ("surface", "thrust", "sensitivity", "mission")


def test_report_pages_are_self_contained(surface, thrust, sens, mission, tmp_path):
    from model.studies.report import figures_for, make_monte_carlo_figure, write_html

    p = Params()
    mc = monte_carlo(SCEN, p, "glide", ("CL2",), [p.glide.CL2], [[1e-4]], n_samples=2, powers=("linear",))
    figs = [f for r in (surface, thrust, sens, mission) for f in figures_for(r)] + [make_monte_carlo_figure(mc)]
    assert all(len(f.data) > 0 for f in figs)
    path = write_html(tmp_path / "study.html", figs, "All studies")
    text = path.read_text(encoding="utf-8")
    assert text.count("<script src=") == 0  # plotly.js is embedded, the page opens offline
    assert text.count("Plotly.newPlot") == len(figs)
    with pytest.raises(ValueError):
        figures_for(object())
