"""Transmissibility, closed loop and margins on canonical single-DOF systems."""

import numpy as np
import pytest

from aris_ctl.analysis.closed_loop import close_loop, closed_loop_poles
from aris_ctl.analysis.freqresp import frequency_data
from aris_ctl.analysis.margins import margin_data
from aris_ctl.analysis.robust_margins import disk_from_alpha
from aris_ctl.testing.examples import pd_controller, sdof_isolator, zero_controller

FN, ZETA = 0.05, 0.1


def transmissibility_closed_form(r, zeta):
    # Den Hartog, Mechanical Vibrations, sec. 2.7: |T| = sqrt((1+(2 z r)^2)/((1-r^2)^2+(2 z r)^2))
    return np.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))


@pytest.mark.parametrize("zeta", [0.05, 0.1, 0.707])
def test_sdof_transmissibility_closed_form(zeta):
    model = sdof_isolator(fn_hz=FN, zeta=zeta)
    ratios = np.array([0.1, 1.0, 5.0, 10.0])
    data = frequency_data(model, zero_controller(model), f_hz=ratios * FN)
    expected = transmissibility_closed_form(ratios, zeta)
    names = [r.name for r in data.transmissibility]
    assert names == ["x", "y", "z", "rx", "ry", "rz"]  # rotational from the derived a:alpha
    for resp in data.transmissibility:
        np.testing.assert_allclose(np.abs(resp.closed), expected, rtol=1e-9)
        np.testing.assert_allclose(np.abs(resp.open), expected, rtol=1e-9)


def test_sdof_compliance_closed_form():
    # a_F / a_d = (2 z r j + 1) ... direct disturbance: a_F = a_d + x_a'', x_a = a_d/(s^2+..)
    model = sdof_isolator(fn_hz=FN, zeta=ZETA)
    r = np.array([0.1, 1.0, 10.0])
    data = frequency_data(model, zero_controller(model), f_hz=r * FN)
    expected = np.abs(r**2 / (1 - r**2 + 2j * ZETA * r))
    np.testing.assert_allclose(np.abs(data.compliance[0].closed), expected, rtol=1e-9)


def test_close_loop_matches_state_feedback_formula():
    model = sdof_isolator(fn_hz=FN, zeta=ZETA)
    kp, kd = 3.0, 4.0
    k = pd_controller(kp, kd, tau=1e-3)  # the filter's tau, in the reference below
    cl = close_loop(model, k)
    assert list(cl.input_labels) == [n for n in model.input_labels if n.startswith("w:")]
    assert cl.output_labels[-6:] == [f"u:coil{i}" for i in range(1, 7)]
    # translational axis x: m x'' + c x' + k x = f, f = -(kp x + kd s/(tau s + 1) x): the
    # derivative filter included, (tau s + 1)(m s^2 + c s + k + kp) + kd s = 0
    m, wn, tau = 20.0, 2 * np.pi * FN, 1e-3
    s = np.roots(np.polyadd(np.polymul([tau, 1], [m, 2 * ZETA * wn * m, m * wn**2 + kp]),
                            [kd, 0]))
    poles = closed_loop_poles(cl)
    for p in s:
        assert np.min(np.abs(poles - p)) < 3e-13 * abs(p)  # measured 2.6e-14


def test_acceleration_feedthrough_is_solved_exactly():
    # a controller that feeds y:acc through D makes an algebraic loop with the plant
    model = sdof_isolator(fn_hz=FN, zeta=ZETA)
    ka = 20.0  # N per m/s^2: effective added mass, m_eff = m + ka
    cl = close_loop(model, pd_controller(0.0, 0.0, ka=ka))
    wn_eff = 2 * np.pi * FN * np.sqrt(20.0 / (20.0 + ka))
    poles = closed_loop_poles(cl)
    assert np.min(np.abs(np.abs(poles) - wn_eff)) < 1e-9


def test_margins_of_known_loop():
    model = sdof_isolator(fn_hz=FN, zeta=ZETA)
    k = pd_controller(kp=1.0, kd=10.0, kr=0.1, krd=1.0)
    data = margin_data(model, k, close_loop(model, k), np.geomspace(1e-4, 1e3, 2000))
    assert data.max_real_pole < 0
    assert len(data.loops) == 6
    for loop in data.loops:
        assert 0 < loop.phase_margin_deg <= 180
        assert loop.disk_alpha > data.multiloop_disk_alpha * (1 - 1e-9)
    gm, pm = disk_from_alpha(1.0)
    assert gm == pytest.approx(20 * np.log10(3.0))
    assert pm == pytest.approx(np.degrees(2 * np.arctan(0.5)))


def test_pairs_in_one_response_equal_one_response_per_pair():
    """axis_responses evaluates all pairs in one solve per frequency; each pair must equal
    its own SISO response (the batching is an evaluation order, not an approximation)."""
    from aris_ctl.analysis.closed_loop import open_loop
    from aris_ctl.analysis.freqresp import axis_responses, isolation_pairs, response
    from aris_ctl.testing.examples import soft_pd

    model, k = sdof_isolator(fn_hz=0.002, zeta=0.05), soft_pd()
    cl, ol = close_loop(model, k), open_loop(model)
    trans, comp = isolation_pairs(list(cl.output_labels), list(cl.input_labels), "E")
    f = np.geomspace(1e-4, 10, 57)
    got = axis_responses(ol, cl, trans + comp, f, "-")
    assert len(got) == len(trans + comp) >= 2
    for r in got:
        for sys, h in ((ol, r.open), (cl, r.closed)):
            ref = response(sys, [r.output], [r.input], f)[:, 0, 0]
            # measured <= 3.3e-12 of the peak: the modal evaluation is accurate to about
            # cond(V) eps (the eigenvector condition is allowed up to 1e6), and 1 or 6
            # columns at once round differently within it
            assert np.abs(h - ref).max() <= 1e-10 * np.abs(ref).max()


def test_shared_input_loop_gives_each_channels_own_margins():
    """margin_data evaluates L = -K P once and takes every channel's L_i (others closed) by a
    Schur complement; the margins must equal those of each channel's own loop-at-a-time
    state-space (measured 4e-13 relative on the ARIS h2 design)."""
    from aris_ctl.analysis.margins import InputLoopResponse, loop_margin
    from aris_ctl.testing.examples import soft_pd

    model, k = sdof_isolator(fn_hz=0.002, zeta=0.05), soft_pd()
    f = np.geomspace(1e-4, 1e3, 700)
    shared = InputLoopResponse.of(model, k, f)
    for u in k.output_labels:
        alone, both = loop_margin(model, k, u, f), loop_margin(model, k, u, f, shared)
        for field in ("gain_margin_db", "phase_margin_deg", "phase_margin_hz", "disk_alpha"):
            a, b = getattr(alone, field), getattr(both, field)
            assert (a == b) or a == pytest.approx(b, rel=1e-9), (u, field)
        assert both.disk_frequency_hz == alone.disk_frequency_hz
