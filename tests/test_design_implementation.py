"""Design-plant augmentations: implementation lag, roll-off filter, input disturbance; and the
controller: section's validation."""

import control as ct
import numpy as np
import pytest

from aris_ctl.config.sections.controller import parse_controller
from aris_ctl.core.errors import ConfigError
from aris_ctl.design.generalized import with_input_disturbance
from aris_ctl.design.implementation import (
    delayed_model,
    filtered_model,
    lag_filter,
    with_output_filter,
)


def _model(seed=0):
    g = ct.rss(4, 2, 3, strictly_proper=False)
    return ct.ss(g.A, g.B, g.C, g.D, inputs=["u:c1", "u:c2", "w:a"], outputs=["y:a", "y:b"])


@pytest.mark.parametrize("w", [0.3, 3.0, 300.0])
def test_filtered_model_is_the_filter_in_series_on_the_coils_only(w):
    m = _model()
    f = ct.tf([1.0], [1 / 50.0, 1.0])
    fm = filtered_model(m, f)
    h, h0, fj = fm(1j * w), m(1j * w), complex(f(1j * w))
    assert np.allclose(h[:, :2], h0[:, :2] * fj, rtol=1e-12)
    assert np.allclose(h[:, 2], h0[:, 2], rtol=1e-12)
    assert list(fm.input_labels) == list(m.input_labels)


def test_lag_matches_the_delay_phase_slope_and_has_no_sign_flip():
    tau = 1.5e-3
    lag = lag_filter(tau)
    w = 1.0  # rad/s, w tau << 1: phase ~ -w tau
    assert np.angle(complex(lag(1j * w))) == pytest.approx(-w * tau, rel=1e-6)
    assert abs(complex(lag(1j * 1e7))) < 1e-6  # strictly proper (a Pade block tends to -1)
    assert delayed_model(_model(), 0.0).nstates == 4


def test_output_filter_appends_the_filter_to_every_controller_output():
    k = ct.ss(ct.rss(3, 2, 2))
    k = ct.ss(k.A, k.B, k.C, k.D, inputs=["y:a", "y:b"], outputs=["u:c1", "u:c2"])
    f = ct.tf([100.0**2], [1, 140.0, 100.0**2])
    kf = with_output_filter(k, f)
    for w in (1.0, 100.0):
        assert np.allclose(kf(1j * w), k(1j * w) * complex(f(1j * w)), rtol=1e-10)
    assert list(kf.output_labels) == ["u:c1", "u:c2"]


def test_input_disturbance_enters_exactly_like_the_coils():
    m = with_input_disturbance(_model())
    names = list(m.input_labels)
    assert names[-2:] == ["w:input:c1", "w:input:c2"]
    assert np.array_equal(m.B[:, -2:], m.B[:, :2]) and np.array_equal(m.D[:, -2:], m.D[:, :2])
    assert with_input_disturbance(m).ninputs == m.ninputs  # idempotent


def test_controller_section_defaults_and_units():
    spec = parse_controller({"sample_rate": "2 kHz", "computational_delay": "0.25 ms"})
    assert spec.sample_rate_hz == pytest.approx(2000.0)
    assert spec.delay_s == pytest.approx(2.5e-4)
    assert spec.required_delay_margin_s == pytest.approx(2 * 2.5e-4 + 0.5 / 2000)
    assert parse_controller({}).delay_s == pytest.approx(1e-3)  # one sample at 1 kHz


@pytest.mark.parametrize(("data", "key"), [
    ({"sample_rate": "-5 Hz"}, "controller"),
    ({"sample_rate": ".inf"}, "controller"),
    ({"computational_delay": "3 m"}, "controller.computational_delay"),
    ({"accelerometer_noise_ug_rthz": 0}, "controller"),
    ({"force_constant_tolerance": 1.5}, "controller"),
    ({"prewarp": "600 Hz"}, "controller"),
    ({"sampel_rate": "1 kHz"}, "controller.sampel_rate"),
])
def test_controller_section_rejects_bad_values(data, key):
    with pytest.raises(ConfigError) as err:
        parse_controller(data)
    assert err.value.path.startswith(key)


def test_time_domain_scenario_must_exist(tmp_path):
    import subprocess
    import sys

    import yaml

    from .conftest import ROOT

    d = yaml.safe_load((ROOT / "configs" / "mim.yaml").read_text())
    d["requirements"]["time_domain"]["scenarios"] = ["crew_pushoff", "no_such_run"]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(d))
    run = subprocess.run([sys.executable, "-m", "aris_ctl", "build-model", str(path)],
                         capture_output=True, text=True)
    assert run.returncode == 2
    line = run.stderr.strip().splitlines()
    assert len(line) == 1 and "requirements.time_domain.scenarios[1]" in line[0]
    assert "no_such_run" in line[0]
