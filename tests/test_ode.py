"""core.ode: LSODA on a sample grid against closed forms, its failures and exceptions."""

import numpy as np
import pytest

from aris_ctl.core.ode import IntegrationError, integrate, lsoda


@pytest.mark.parametrize("method", ["LSODA", "Radau"])
def test_a_run_starting_before_the_first_sample_matches_the_closed_form(method):
    """x' = A x, x(0) = x0 with A a damped oscillator (stiff enough for LSODA to switch):
    x(t) = expm(A t) x0 at samples that start after t_span[0]."""
    from scipy.linalg import expm

    a = np.array([[0.0, 1.0], [-4.0e4, -3.0e2]])
    x0 = np.array([1.0, 0.0])
    t = np.linspace(0.5, 2.0, 7)
    got_t, x, _ = integrate(lambda ti, x: a @ x, x0, (0.0, 2.0), t, method, 1e-10, 1e-14,
                            jac=lambda ti, x: a)
    exact = np.array([expm(a * ti) @ x0 for ti in t])
    assert np.array_equal(got_t, t)
    assert np.max(np.abs(x - exact)) <= 1e-9 * np.max(np.abs(x0))


def test_a_failing_run_raises_with_lsodas_message():
    """x' = x^2 from 1 blows up at t = 1: LSODA gives up (its message, not a warning)."""
    with pytest.raises(IntegrationError, match="[A-Za-z]{4}"):
        with np.errstate(over="ignore"):
            lsoda(lambda t, x: x ** 2, np.ones(1), [0.0, 2.0], 1e-8, 1e-12)


def test_a_non_finite_state_is_an_error_not_a_success():
    """odeint calls a NaN right-hand side 'Integration successful.'"""
    with pytest.raises(IntegrationError, match="not finite from t = 0.5"):
        lsoda(lambda t, x: np.full_like(x, np.nan if t > 0.4 else 0.0), np.ones(2),
              [0.0, 0.5, 1.0], 1e-8, 1e-12)


def test_an_exception_of_the_right_hand_side_propagates():
    """The nonlinear model's OutOfReach ends the run as itself (the flotor on its stops)."""
    class Stop(Exception):
        pass

    def fun(t, x):
        if t > 0.3:
            raise Stop("past 0.3 s")
        return -x

    with pytest.raises(Stop, match="0.3 s"):
        lsoda(fun, np.ones(1), np.linspace(0.0, 1.0, 5), 1e-8, 1e-12)
