"""Power models are fitted from Table 4.1's rows, not typed in."""

import numpy as np
import pandas as pd
import pytest

from model.flight.power import load_power_table, make_power_model, power_points


def test_table_4_1_ships_as_data():
    t = load_power_table()
    assert len(t) == 6
    assert set(t["throttle"]) == {1.0, 0.75}


def test_points_are_the_seeds_averages():
    x, p = power_points()
    np.testing.assert_allclose(x, [0.75, 1.0])
    np.testing.assert_allclose(p, [79.0, 126.0])  # 126 W: the mean of the five full-throttle rows


@pytest.mark.parametrize("kind", ["quadratic", "cubic"])
def test_polynomials_pass_through_all_three_points(kind):
    m = make_power_model(kind)
    np.testing.assert_allclose(m.power_W(np.array([0.0, 0.75, 1.0])), [0.0, 79.0, 126.0], atol=1e-9)


def test_linear_goes_through_zero_and_full_throttle():
    m = make_power_model("linear")
    np.testing.assert_allclose(m.power_W(np.array([0.0, 0.5, 1.0])), [0.0, 63.0, 126.0])


@pytest.mark.parametrize("a2", [-40.0, 0.0, 60.0])
def test_cubic_free_coefficient_keeps_the_points(a2):
    m = make_power_model("cubic", cubic_a2_W=a2)
    assert m.coefficients_W[1] == a2
    np.testing.assert_allclose(m.power_W(np.array([0.75, 1.0])), [79.0, 126.0], atol=1e-9)


def test_fits_follow_the_table():
    t = pd.DataFrame({"throttle": [1.0, 0.5], "power_W": [100.0, 30.0]})
    m = make_power_model("quadratic", t)
    np.testing.assert_allclose(m.power_W(np.array([0.5, 1.0])), [30.0, 100.0])


def test_bad_power_inputs():
    with pytest.raises(ValueError, match="power"):
        make_power_model("quartic")
    with pytest.raises(ValueError, match="cubic_a2_W"):
        make_power_model("cubic", cubic_a2_W=float("nan"))
    with pytest.raises(ValueError, match="power_W"):
        make_power_model("linear", pd.DataFrame({"throttle": [1.0], "watts": [100.0]}))
    with pytest.raises(ValueError, match="two throttle levels"):
        make_power_model("quadratic", pd.DataFrame({"throttle": [1.0], "power_W": [100.0]}))
