"""The fast (compiled Rosenbrock) and reference (solve_ivp) integrators agree."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.flight.dynamics import initial_state, mode_constants
from model.flight.integrate import FastIntegrator, ReferenceIntegrator, RunStatus, simulate
from model.flight.params import Params


def _random_runs(rng, n, params):
    mode = rng.choice(["glide", "climb"], n)
    pitch = rng.uniform(-0.4, 0.4, n)
    thr = np.where(mode == "climb", rng.uniform(0.0, 1.0, n), 0.0)
    speed = rng.uniform(6.0, 25.0, n)
    parts = [mode_constants(params, m, np.array([p]), np.array([t])) for m, p, t in zip(mode, pitch, thr)]
    from model.flight.dynamics import ModeConstants

    c = ModeConstants.concat(parts)
    y0 = np.concatenate([initial_state(0.0, 50.0, v, np.array([p])) for v, p in zip(speed, pitch)], axis=1)
    return y0, c


def test_fast_and_reference_agree_on_random_runs(seed_params, rng):
    n = 40
    y0, c = _random_runs(rng, n, seed_params)
    x_stop = rng.uniform(30.0, 300.0, n)
    fast = FastIntegrator().solve(y0, c, 12.0, x_stop)
    ref = ReferenceIntegrator().solve(y0, c, 12.0, x_stop)
    np.testing.assert_array_equal(fast.status, ref.status)
    # event times and end states
    np.testing.assert_allclose(fast.t_end, ref.t_end, atol=2e-4)
    scale = np.maximum(1.0, np.abs(ref.y_end))
    assert np.max(np.abs(fast.y_end - ref.y_end) / scale) < 2e-4
    # whole trajectories, through the dense outputs
    for frac in (0.1, 0.37, 0.8):
        t = frac * np.minimum(fast.t_end, ref.t_end)
        a, b = fast.state_at(t), ref.state_at(t)
        assert np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))) < 2e-4
    assert set(fast.status) >= {RunStatus.REACHED_X}


@settings(max_examples=15, deadline=None)
@given(pitch=st.floats(-0.4, 0.4), throttle=st.floats(0.0, 1.0), speed=st.floats(5.0, 30.0))
def test_climb_agrees_for_any_pitch_and_throttle(pitch, throttle, speed):
    params = Params()
    c = mode_constants(params, "climb", np.array([pitch]), np.array([throttle]))
    y0 = initial_state(0.0, 0.0, speed, np.array([pitch]))
    a = FastIntegrator().solve(y0, c, 6.0)
    b = ReferenceIntegrator().solve(y0, c, 6.0)
    assert a.status[0] == b.status[0]
    assert a.t_end[0] == pytest.approx(b.t_end[0], abs=2e-4)
    np.testing.assert_allclose(a.y_end[:, 0], b.y_end[:, 0], rtol=2e-4, atol=2e-3)


def test_dense_output_matches_the_end_state_and_start(seed_params, rng):
    y0, c = _random_runs(rng, 10, seed_params)
    sol = FastIntegrator().solve(y0, c, 5.0)
    np.testing.assert_allclose(sol.state_at(np.zeros(10)), y0)
    np.testing.assert_allclose(sol.state_at(sol.t_end), sol.y_end, atol=1e-12)
    # times past the end clip to the end
    np.testing.assert_allclose(sol.state_at(sol.t_end + 5.0), sol.y_end, atol=1e-12)


def test_long_runs_grow_their_records(seed_params):
    # a climb that takes far more than the initial record room still gives a full dense output
    fi = FastIntegrator(rtol=1e-10, atol=1e-10)
    c = mode_constants(seed_params, "climb", np.array([0.1]), np.array([1.0]))
    y0 = initial_state(0.0, 0.0, 10.0, np.array([0.1]))
    sol = fi.solve(y0, c, 20.0)
    assert sol.n_steps > 256
    ref = ReferenceIntegrator().solve(y0, c, 20.0)
    np.testing.assert_allclose(sol.state_at(np.array([13.7])), ref.state_at(np.array([13.7])), rtol=1e-6)


def test_runs_that_start_past_an_event_stop_at_once(seed_params):
    c = mode_constants(seed_params, "glide", np.array([0.0, 0.0, 0.0]))
    y0 = np.array([[-1.0, 5.0, 10.0], [0.0, 5.0, 0.0], [0.0, 0.0, 50.0], [0.0, 0.0, 0.0]])
    for integ in (FastIntegrator(), ReferenceIntegrator()):
        sol = integ.solve(y0, c, 10.0, x_stop=np.array([100.0, 100.0, 20.0]))
        assert list(sol.status) == [RunStatus.REVERSED, RunStatus.STALLED, RunStatus.REACHED_X]
        np.testing.assert_array_equal(sol.t_end, 0.0)


def test_simulate_reports_why_it_stopped(seed_params):
    s = simulate(seed_params, "glide", 0.3, 0.0, 12.0, 30.0)
    assert s.status == "stalled" and s.t_end_s < 30.0
    s = simulate(seed_params, "climb", 0.1, 0.5, 12.0, 5.0, n_samples=11)
    assert s.status == "completed" and s.t_end_s == pytest.approx(5.0)
    assert s.trajectory.t_s.size == 11


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(mode="hover"), "mode"),
        (dict(pitch_rad=2.0), "pitch"),
        (dict(throttle=1.5), "throttle"),
        (dict(airspeed_m_s=0.0), "speed"),
        (dict(duration_s=-1.0), "duration"),
        (dict(pitch_rad=float("nan")), "pitch"),
        (dict(mode="glide", throttle=0.5), "throttle"),
    ],
)
def test_simulate_rejects_bad_input(seed_params, kwargs, name):
    args = dict(mode="climb", pitch_rad=0.1, throttle=0.5, airspeed_m_s=12.0, duration_s=5.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        simulate(seed_params, **args)
