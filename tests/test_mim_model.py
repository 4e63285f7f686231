"""MIM / MIM-2 linear model (MIM seed eqs. 92-127) against closed forms and invariances."""

from __future__ import annotations

import numpy as np
import pytest

from aris_ctl.config import parse_config
from aris_ctl.core.signals import to_ct
from aris_ctl.models import build_model
from aris_ctl.models.statespace import mim_to_mim2

from .conftest import freqresp, single_umbilical_config


def _structural_frequencies(sys, corner):
    poles = sys.poles()
    poles = poles[np.abs(poles + corner) > 1e-6 * corner]  # drop the three filter poles
    return np.sort(np.abs(poles[poles.imag > 0]))


def test_single_umbilical_natural_frequencies_closed_form():
    # ARIS seed section 7 numbers in SI: k = 30 lbf/ft, m = 55.6 slug, J = 166.8 slug ft^2.
    k, kr = 437.8170881161911, 40.67453844994202
    m, j = 811.4210033086741, 226.15043378167763
    cfg = parse_config(single_umbilical_config(k_t=(k,) * 3, k_r=(kr,) * 3, mass=m,
                                               inertia=(j,) * 3))
    sys = build_model(cfg)
    wn = _structural_frequencies(sys, cfg.sensors.filter_corner)
    expected = np.sort([np.sqrt(kr / j)] * 3 + [np.sqrt(k / m)] * 3)
    np.testing.assert_allclose(wn, expected, rtol=1e-9)
    # The seed's rounded values: 0.7346 rad/s and 0.4241 rad/s.
    assert abs(np.sqrt(k / m) - 0.7346) < 5e-5 and abs(np.sqrt(kr / j) - 0.4241) < 5e-5


def test_mim_and_mim2_same_io_behaviour(mim_config):
    mim = build_model(mim_config, "mim")
    mim2 = build_model(mim_config, "mim2")
    w = np.logspace(-3, 4, 50)
    physical = slice(15, None)  # every output except the states themselves
    r1, r2 = freqresp(mim, w)[physical], freqresp(mim2, w)[physical]
    assert np.max(np.abs(r1 - r2)) <= 1e-9 * np.max(np.abs(r1))
    np.testing.assert_allclose(np.sort_complex(mim.poles()), np.sort_complex(mim2.poles()),
                               rtol=1e-9)


def test_mim2_states_follow_eqs_115_116(mim_config):
    # x_a^R = x_a^C + 2 x_d x r_Fu (eq. 115), x_b^R = x_b^C + 2 x_e x r_Fu (eq. 116).
    mim, mim2 = build_model(mim_config, "mim"), build_model(mim_config, "mim2")
    r_fu = np.array(mim_config.umbilicals[0].flotor_point) - np.array(
        mim_config.flotor.mass_center)
    w = np.logspace(-2, 2, 20)
    zr, zc = freqresp(mim, w)[:15], freqresp(mim2, w)[:15]
    predicted = np.einsum("ij,jkw->ikw", np.linalg.inv(mim_to_mim2(r_fu)), zc)
    assert np.max(np.abs(zr - predicted)) <= 1e-9 * np.max(np.abs(zr))
    assert np.max(np.abs(zr[:3] - zc[:3])) > 1e-6 * np.max(np.abs(zr[:3]))  # sets differ


def test_acceleration_filter_unit_dc_gain_and_corner(mim_config):
    sys = build_model(mim_config)
    corner = mim_config.sensors.filter_corner
    w = np.array([1e-4 * corner, corner, 10 * corner])
    out = sys.output_labels
    resp = freqresp(sys, w)
    inp = sys.input_labels.index(to_ct("w.a_d.y"))
    ratio = resp[out.index(to_ct("x.x_c.y")), inp] / resp[out.index(to_ct("a.E.y")), inp]
    np.testing.assert_allclose(ratio, corner / (1j * w + corner), rtol=1e-9)
    assert abs(abs(ratio[0]) - 1.0) < 1e-7
    assert abs(abs(ratio[1]) - 1 / np.sqrt(2)) < 1e-9


def test_base_acceleration_fully_transmitted_at_low_frequency(mim_config):
    # Below the suspension modes the flotor follows the stator: a_E / a_in -> 1 (eq. 40).
    sys = build_model(mim_config)
    resp = freqresp(sys, np.array([1e-5]))
    for axis in "xyz":
        o = sys.output_labels.index(to_ct(f"a.E.{axis}"))
        i = sys.input_labels.index(to_ct(f"w.a_in.{axis}"))
        assert abs(resp[o, i, 0] - 1.0) < 1e-6


def test_lorentz_force_direction_eq14():
    cfg = single_umbilical_config()
    cfg["actuators"] = [{"name": "coil1", "location": [0, 0, 0], "current_direction": [0, 0, 1],
                         "coil_length": 2.0, "flux_density": [0, 0.5, 0]}]
    sys = build_model(parse_config(cfg))
    # F = -I L l x B = -(2)(z x 0.5 y) = +1 N along x per ampere, so a_cm = 1/m at DC+.
    i = sys.input_labels.index("u:coil1")
    d = sys.D[sys.output_labels.index("a:cm:x"), i]
    assert d == pytest.approx(1.0 / 811.42, rel=1e-12)


def test_bias_shift_and_bias_input_agree():
    cfg = single_umbilical_config()
    cfg["umbilicals"][0]["bias_force"] = [3.0, 0.0, 0.0]
    shift = parse_config({**cfg, "model": {"bias": "shift"}})
    inp = parse_config({**cfg, "model": {"bias": "input"}})
    from aris_ctl.models import build_model_with_info

    _, info = build_model_with_info(shift)
    sys_in = build_model(inp)
    # DC response to the unit bias input equals the equilibrium shift K^-1 f_b.
    dc = sys_in.dcgain()[sys_in.output_labels.index("y:rel_pos:x"),
                         sys_in.input_labels.index("w:bias")]
    assert dc == pytest.approx(info.equilibrium[0], rel=1e-12)
    assert info.equilibrium[0] == pytest.approx(3.0 / 30.0, rel=1e-12)


def test_mim_bias_acts_at_the_mass_center_independent_equilibrium():
    # MIM seed eqs. 172, 174, 185-186: F_b, M_b at F*; the umbilical spring acts at F_U = r.
    # Independent: potential of the spring at r, rho = [d, theta], x_U = d + theta x r.
    from aris_ctl.models import build_model_with_info

    r = np.array([0.15, -0.05, 0.02])
    k = np.array([8.0, 9.0, 12.0, 0.5, 0.6, 0.4])
    fb, mb = np.array([0.01, -0.02, 0.03]), np.array([0.001, 0.0, -0.002])
    raw = single_umbilical_config(mass=20.0, inertia=(0.6, 0.55, 0.8))
    raw["umbilicals"][0].update(flotor_point=r.tolist(), stiffness=k.tolist(),
                                bias_force=fb.tolist(), bias_moment=mb.tolist())
    _, info = build_model_with_info(parse_config(raw))
    skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    t = np.block([[np.eye(3), -skew], [np.zeros((3, 3)), np.eye(3)]])
    stiffness = t.T @ np.diag(k) @ t
    expected = np.linalg.solve(stiffness, np.concatenate([fb, mb]))
    assert np.allclose(info.equilibrium, expected, rtol=1e-12, atol=1e-15)
    # the ARIS convention (F_b at F_U: an extra moment r x F_b) differs measurably here
    aris_like = np.linalg.solve(stiffness, t.T @ np.concatenate([fb, mb]))
    assert np.abs(aris_like - expected).max() > 1e-3 * np.abs(expected).max()
