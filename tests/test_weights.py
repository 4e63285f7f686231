"""Weights: shapes, units (Hz vs rad/s, dB), schema errors."""

import control
import numpy as np
import pytest
from pydantic import ValidationError

from aris_ctl.config.sections.design import parse_design
from aris_ctl.config.sections.weights import WeightSpec
from aris_ctl.core.errors import ConfigError
from aris_ctl.design import weights as W


def mag(sys, w):
    return float(np.abs(control.evalfr(sys, 1j * w)))


def test_frequency_units():
    assert W.frequency(2.0) == 2.0
    assert W.frequency("1 Hz") == pytest.approx(2 * np.pi)
    assert W.frequency("3 rad/s") == 3.0
    with pytest.raises(ValueError):
        W.frequency("3 furlongs")


def test_shapes():
    wc = 2 * np.pi * 0.1
    lp = W.lowpass("0.1 Hz", gain=10.0)
    assert mag(lp, 1e-6) == pytest.approx(10.0)
    assert mag(lp, wc) == pytest.approx(10.0 / np.sqrt(2))
    hp = W.highpass(1.0, gain=2.0, order=2)
    assert mag(hp, 1e6) == pytest.approx(2.0, rel=1e-6)
    assert mag(hp, 1.0) == pytest.approx(1.0)
    bp = W.bandpass(0.01, 100.0)
    assert mag(bp, 1.0) == pytest.approx(1.0, rel=1e-3)
    sh = W.shelf(1.0, dc_gain=100.0, hf_gain=0.01)
    assert mag(sh, 1e-8) == pytest.approx(100.0) and mag(sh, 1e8) == pytest.approx(0.01)
    z = W.zpk(["-1 Hz"], [-100.0], gain=3.0)
    assert mag(z, 2 * np.pi) == pytest.approx(3.0 * np.sqrt(2) * 2 * np.pi / abs(100 + 2j * np.pi))


def test_schema_db_and_tf():
    w = WeightSpec(shape="lowpass", corner="1 Hz", gain_db=60)
    assert mag(W.weight(w), 1e-6) == pytest.approx(1e3)
    t = WeightSpec(shape="tf", num=[1, 2], den=[1, 4])
    assert mag(W.weight(t), 0.0) == pytest.approx(0.5)
    assert mag(W.weight({"shape": "constant", "gain": 4}), 1.0) == 4.0
    d = W.diag_weight(W.lowpass(1.0), 3, ["a", "b", "c"], ["x", "y", "z"])
    assert d.ninputs == 3 and d.nstates == 3


@pytest.mark.parametrize("bad, msg", [
    ({"shape": "lowpass"}, "needs 'corner'"),
    ({"shape": "zpk", "poles": [1.0]}, "stable"),
    ({"shape": "zpk", "zeros": [-1.0, -2.0], "poles": [-1.0]}, "proper"),
    ({"shape": "constant", "gain": 1, "gain_db": 0}, "not both"),
    ({"shape": "constant", "colour": 1}, "Extra inputs"),
    ({"shape": "lowpass", "corner": -1.0}, "positive"),
])
def test_schema_errors(bad, msg):
    with pytest.raises(ValidationError, match=msg):
        WeightSpec(**bad)


def test_millihertz_through_pint():
    # one unit path: a weight's frequencies are read by pint like every other quantity
    spec = WeightSpec(shape="lowpass", corner="100 mHz")
    assert spec.corner == pytest.approx(2 * np.pi * 0.1)
    assert W.frequency("100 mHz") == pytest.approx(2 * np.pi * 0.1)
    design = parse_design({"performance": {"acceleration": {
        "weight": {"shape": "lowpass", "corner": "100 mHz", "gain": 2.0}}}})
    w = design.performance.acceleration.weight
    assert w.corner == pytest.approx(2 * np.pi * 0.1)
    assert mag(W.weight(w), 2 * np.pi * 0.1) == pytest.approx(2.0 / np.sqrt(2))


@pytest.mark.parametrize("section, path", [
    ({"performance": {"acceleration": {"weight": {"shape": "lowpass", "corner": "3 kg"}}}},
     "design.performance.acceleration.weight.corner"),
    ({"noise": {"acc": {"shape": "zpk", "zeros": ["-1 Hz"], "poles": ["-1 Hz", "3 kg"]}}},
     "design.noise.acc.poles[1]"),
])
def test_wrong_frequency_unit_names_the_key(section, path):
    with pytest.raises(ConfigError) as err:
        parse_design(section)
    assert err.value.path == path
    assert "wrong dimension" in err.value.message and "frequency" in err.value.message
