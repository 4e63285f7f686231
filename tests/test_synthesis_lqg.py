"""Hampton's LQG equals H2 on the equivalent generalized plant (norm and both gains)."""

import control
import numpy as np
import pytest

from aris_ctl.config.sections.design import DesignSpec
from aris_ctl.core.errors import AssumptionError
from aris_ctl.design.weights import weight
from aris_ctl.synthesis.h2 import h2syn
from aris_ctl.synthesis.lqg import lqg_design
from aris_ctl.synthesis.result import close_loop_abcd
from aris_ctl.testing import catalog


def spec(measurements):
    return DesignSpec.model_validate({
        "measurements": measurements,
        "lqg": {"state_weights": {"x_a": 10.0, "x_b": 1.0, "x_d": 1.0, "x_e": 0.1},
                "current_weight": 0.5, "process_noise": {"a_in": 1.0, "a_d": 0.1},
                "sensor_noise": {"rel_pos": 1e-4, "rel_rot": 1e-4, "acc": 1e-3}}})


@pytest.mark.parametrize("name, meas", [("sdof", ["rel_pos", "acc"]),
                                        ("rigid_body", ["rel_pos", "rel_rot", "acc"]),
                                        ("two_mass", ["rel_pos", "acc"])])
def test_lqg_equals_h2(name, meas):
    model = catalog.MODELS[name]()
    res, plant = lqg_design(model, spec(meas))
    assert res.closed_loop_stable
    assert np.any(plant.D22) or name == "two_mass"
    ref = h2syn(plant)
    assert res.h2_norm == pytest.approx(ref.h2_norm, rel=1e-8)
    # same gains in the model's coordinates: u = F x = -K_lqr x, filter L = -L_kf
    np.testing.assert_allclose(ref.info["F"], -res.info["K_lqr"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(ref.info["L"], -res.info["L_kf"], rtol=1e-6, atol=1e-9)


def test_lqg_needs_sensor_noise():
    s = spec(["rel_pos", "acc"]).model_copy(deep=True)
    bad = s.model_validate({**s.model_dump(), "lqg": {**s.lqg.model_dump(),
                                                      "process_noise": {"a_in": 1.0},
                                                      "sensor_noise": {"rel_pos": 1e-4}}})
    with pytest.raises(AssumptionError, match="sensor noise"):
        lqg_design(catalog.sdof(), bad)


SHAPED = {"state_weights": {"x_a": 10.0, "x_d": 1.0,
                            "x_b": {"shape": "bandpass", "low": "0.02 Hz", "high": "1 Hz",
                                    "gain": 3.0}},
          "current_weight": {"shape": "zpk", "zeros": ["-0.5 Hz"], "poles": ["-20 Hz"],
                             "gain": 0.7},
          "process_noise": {"a_in": {"shape": "lowpass", "corner": "2 Hz", "gain": 1.0},
                            "a_d": 0.1},
          "sensor_noise": {"rel_pos": 1e-4, "rel_rot": 1e-4, "acc": 1e-3}}


def _spec(meas, lqg):
    return DesignSpec.model_validate({"measurements": meas, "lqg": lqg})


@pytest.mark.parametrize("name, meas", [("sdof", ["rel_pos", "acc"]),
                                        ("rigid_body", ["rel_pos", "rel_rot", "acc"])])
def test_shaped_lqg_equals_h2(name, meas):
    """Frequency-shaped LQG (weight specs) is still LQG: the control.lqr gains give the H2
    optimum of the augmented plant found by the independent Hamiltonian solver."""
    res, plant = lqg_design(catalog.MODELS[name](), _spec(meas, SHAPED))
    assert res.closed_loop_stable
    assert plant.n > catalog.MODELS[name]().nstates      # weight states were added
    assert res.h2_norm == pytest.approx(h2syn(plant).h2_norm, rel=1e-7)


def test_constant_weight_spec_is_the_square_root_of_an_intensity():
    """A constant weight of gain g and the intensity g**2 pose the same problem."""
    as_numbers = {"state_weights": {"x_a": 4.0, "x_b": 0.25}, "current_weight": 0.5,
                  "process_noise": {"a_in": 2.0}, "sensor_noise": {"rel_pos": 1e-4, "acc": 1e-3}}
    as_specs = {key: ({k: {"shape": "constant", "gain": float(np.sqrt(v))} for k, v in val.items()}
                      if isinstance(val, dict) else {"shape": "constant",
                                                     "gain": float(np.sqrt(val))})
                for key, val in as_numbers.items()}
    model = catalog.sdof()
    a, _ = lqg_design(model, _spec(["rel_pos", "acc"], as_numbers))
    b, _ = lqg_design(model, _spec(["rel_pos", "acc"], as_specs))
    assert a.h2_norm == pytest.approx(b.h2_norm, rel=1e-10)
    pa = np.sort_complex(np.linalg.eigvals(a.controller.A))
    pb = np.sort_complex(np.linalg.eigvals(b.controller.A))
    np.testing.assert_allclose(pa, pb, rtol=1e-8)


def test_shaped_cost_is_the_weighted_spectrum_integral():
    """The shaped LQG cost equals (1/2pi) int ||W_z T W_w||_F^2 dw of the *unshaped* loop
    (unit intensities, same controller), integrated numerically: checks the augmentation
    independently of the state-space builder."""
    model = catalog.sdof()
    lqg = {"state_weights": {"x_a": 10.0, "x_b": SHAPED["state_weights"]["x_b"]},
           "current_weight": SHAPED["current_weight"],
           "process_noise": {"a_in": SHAPED["process_noise"]["a_in"]},
           "sensor_noise": {"rel_pos": 1e-4, "acc": 1e-3}}
    unit = {"state_weights": {"x_a": 1.0, "x_b": 1.0}, "current_weight": 1.0,
            "process_noise": {"a_in": 1.0}, "sensor_noise": {"rel_pos": 1.0, "acc": 1.0}}
    res, shaped = lqg_design(model, _spec(["rel_pos", "acc"], lqg))
    _, plain = lqg_design(model, _spec(["rel_pos", "acc"], unit))
    # the shaped controller sees the augmented plant; on the plain plant it is the same u = K y
    cl = control.ss(*close_loop_abcd(plain, res.controller))
    wz = [weight(lqg["state_weights"]["x_a"] ** 0.5) if z.startswith("z.x.x_a") else
          weight(lqg["state_weights"]["x_b"]) if z.startswith("z.x.x_b") else
          weight(lqg["current_weight"]) for z in plain.z]
    ww = [weight(lqg["process_noise"]["a_in"]) if w.startswith("w.a_in") else
          weight(1e-2) if w.startswith("w.n.rel_pos") else weight(1e-3 ** 0.5) for w in plain.w]
    f = np.logspace(-5, 5, 40001) * 2 * np.pi
    T = cl.frequency_response(f).complex                 # (nz, nw, nf)
    Wz = np.array([w(1j * f) for w in wz])
    Ww = np.array([w(1j * f) for w in ww])
    power = np.sum(np.abs(Wz[:, None] * T * Ww[None, :]) ** 2, axis=(0, 1))
    cost = np.trapezoid(power, f) / np.pi               # two-sided integral over 2 pi
    assert res.h2_norm ** 2 == pytest.approx(cost, rel=2e-3)


@pytest.mark.parametrize("key, value", [("state_weights", {"x_q": 1.0}),
                                        ("process_noise", {"a_out": 1.0}),
                                        ("sensor_noise", {"gyro": 1.0})])
def test_unknown_lqg_group_is_a_config_error(key, value):
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.core.errors import ConfigError

    with pytest.raises(ConfigError, match=f"design.lqg.{key}"):
        parse_design({"lqg": {key: value}})
