"""Config keys that name something (a point, a signal, an axis, a coil) are checked against
what exists, and every refusal names the key path and the value (audit F1, F6, F7, F9, F14,
F15).

A name that matches nothing used to be dropped silently: an unknown isolation ``point`` made
``check`` judge 25 requirements instead of 28 and pass, a typo in one ``design.mixed`` entry
dropped that channel. Each case here is refused at load (or, for a model that lacks the
signal, by ``check`` itself) in one line with exit code 2.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from aris_ctl.app.cli import app
from aris_ctl.config import parse_config
from aris_ctl.config.loader import config_meta, read_yaml
from aris_ctl.core.errors import ConfigError

from .conftest import ROOT

MIM = ROOT / "configs" / "mim.yaml"
ARIS = ROOT / "configs" / "aris.yaml"


@pytest.fixture(scope="module")
def mim_raw():
    return read_yaml(MIM)[0]


@pytest.fixture(scope="module")
def aris_raw():
    return read_yaml(ARIS)[0]


def refused(raw: dict, mutate) -> ConfigError:
    """The ConfigError of parsing ``raw`` after ``mutate`` (a copy is changed)."""
    data = copy.deepcopy(raw)
    mutate(data)
    with pytest.raises(ConfigError) as info:
        parse_config(data)
    return info.value


def _req(d: dict, **sections) -> None:
    d.setdefault("requirements", {}).update(sections)


def _design(d: dict, **keys) -> None:
    d.setdefault("design", {}).update(keys)


# --- F1: a point must be an acceleration output of the model ----------------------------------

POINTS = [
    (lambda d: _req(d, isolation={"point": "Q"}), "requirements.isolation.point", "Q"),
    (lambda d: _req(d, iss_vibratory={"point": "Q"}), "requirements.iss_vibratory.point", "Q"),
    (lambda d: _req(d, isolation={"point": "e"}), "requirements.isolation.point", "e"),
    (lambda d: d["design"]["performance"]["acceleration"].update(point="Q"),
     "design.performance.acceleration.point", "Q"),
]


@pytest.mark.parametrize("mutate,path,value", POINTS)
def test_an_unknown_point_is_refused_at_load(mim_raw, mutate, path, value):
    err = refused(mim_raw, mutate)
    assert err.path == path and err.value == value
    assert "expected one of E, cm" in str(err) and f"(got {value!r})" in str(err)


def test_a_case_typo_of_a_point_names_the_one_meant(mim_raw):
    err = refused(mim_raw, lambda d: _req(d, isolation={"point": "e"}))
    assert "did you mean 'E'?" in str(err)


def test_points_of_the_model_are_accepted(aris_raw):
    data = copy.deepcopy(aris_raw)
    _req(data, isolation={"point": "rack_top"}, iss_vibratory={"point": "cm"})
    cfg = parse_config(data)
    assert cfg.acceleration_points() == ["E", "cm", "rack_top"]
    err = refused(aris_raw, lambda d: _req(d, isolation={"point": "rack_tip"}))
    assert "E, cm, rack_top" in str(err)


def test_check_refuses_a_model_without_the_requirement_signal():
    """check judges every configured requirement or refuses: never fewer (a config object
    that was not validated against the model, e.g. from the Python API)."""
    from aris_ctl.analysis.check import run_check
    from aris_ctl.testing.examples import pd_controller, sdof_isolator

    from .test_analysis_requirements import _cfg

    model = sdof_isolator(fn_hz=0.001, zeta=0.0)
    wn = 2 * np.pi * 0.003
    k = pd_controller(kp=20 * wn**2, kd=2 * 0.7 * 20 * wn, kr=0.6 * wn**2,
                      krd=2 * 0.7 * 0.6 * wn)
    base = {"margins": {"enabled": False, "loosened": True}}
    assert run_check(_cfg(base), model, k).exit_code == 0
    for key in ("isolation", "iss_vibratory"):
        with pytest.raises(ConfigError) as info:
            run_check(_cfg({**base, key: {"point": "Q"}}), model, k)
        assert info.value.path == f"requirements.{key}.point" and "a.Q.x" in str(info.value)
    # a limit outside the analysis grid judged nothing either
    with pytest.raises(ConfigError) as info:
        run_check(_cfg({**base, "isolation": {"corner": "5 kHz", "end": "6 kHz",
                                              "f_max": "6 kHz", "loosened": True}}), model, k)
    assert info.value.path == "requirements.isolation" and "nothing to judge" in str(info.value)


def test_sine_current_coils_are_checked_at_load(aris_raw):
    def typo(d):
        d["simulation"]["scenarios"]["coil_drive"]["coils"] = {"coil9": 1.0}

    err = refused(aris_raw, typo)
    assert err.path == "simulation.scenarios.coil_drive.coils.coil9" and err.value == "coil9"


# --- F6: sensors.points names ------------------------------------------------------------------

@pytest.mark.parametrize("name,words", [("E", "reserved"), ("cm", "reserved"),
                                        ("a/b", "letters, digits"), ("a.b", "letters, digits"),
                                        ("1st", "letters, digits"), ("top rack", "letters")])
def test_sensor_point_names_are_identifiers_and_not_reserved(aris_raw, name, words):
    err = refused(aris_raw, lambda d: d["sensors"].update(points={name: [0, 0, 2]}))
    assert err.path == f"sensors.points.{name}" and err.value == name and words in str(err)


@pytest.mark.parametrize("key", ["actuators", "umbilicals"])
def test_member_names_become_signal_names_so_are_identifiers(mim_raw, key):
    err = refused(mim_raw, lambda d: d[key][0].update(name="coil.1"))
    assert err.path == f"{key}[0].name" and err.value == "coil.1"


# --- F7: no actuators --------------------------------------------------------------------------

@pytest.mark.parametrize("drop", [lambda d: d.update(actuators=[]), lambda d: d.pop("actuators")])
def test_no_actuators_is_refused_like_one_actuator(mim_raw, drop):
    err = refused(mim_raw, drop)
    assert err.path == "actuators" and "rank 0 of 6" in str(err)
    assert "actuators_underactuated: true" in str(err)


def test_no_actuators_builds_a_passive_model_when_said_so(mim_raw):
    from aris_ctl.models import build_model

    data = copy.deepcopy(mim_raw)
    data.update(actuators=[], actuators_underactuated=True)
    model = build_model(parse_config(data))
    assert not [n for n in model.input_labels if n.startswith("u:")]


# --- F9: axis lists and channel prefixes ---------------------------------------------------------

@pytest.mark.parametrize("mutate,path,words", [
    (lambda d: _design(d, axes=["x", "x", "z"]), "design.axes", "given twice"),
    (lambda d: _design(d, axes=[]), "design.axes", "at least one"),
    (lambda d: _design(d, rotations=["z", "z"]), "design.rotations", "given twice"),
    (lambda d: _req(d, isolation={"axes": ["y", "y"]}), "requirements.isolation.axes",
     "given twice"),
    (lambda d: _req(d, iss_vibratory={"axes": []}), "requirements.iss_vibratory.axes",
     "enabled: false"),
])
def test_axis_lists_have_each_axis_once(mim_raw, mutate, path, words):
    err = refused(mim_raw, mutate)
    assert err.path == path and words in str(err)
    if "twice" in words:
        assert err.entry == "[1]"


def _plant_error(raw, mutate) -> ConfigError:
    from aris_ctl.design.generalized import design_from_config
    from aris_ctl.models import build_model

    data = copy.deepcopy(raw)
    mutate(data)
    cfg = parse_config(data)
    with pytest.raises(ConfigError) as info:
        design_from_config(cfg, build_model(cfg))
    return info.value


@pytest.mark.parametrize("mutate,path,value", [
    (lambda d: d["design"]["mixed"]["hinf"].update(inputs=["w.a_dd", "w.alpha_d"]),
     "design.mixed.hinf.inputs", "w.a_dd"),
    (lambda d: d["design"]["mixed"]["hinf"].update(outputs=["z.u", "z.ac"]),
     "design.mixed.hinf.outputs", "z.ac"),
    (lambda d: d["design"]["mixed"].update(h2={"inputs": ["w.a_in"], "outputs": ["z.rel"]}),
     "design.mixed.h2.outputs", "z.rel"),
    (lambda d: d["design"].setdefault("mu", {}).update(
        performance={"inputs": ["w.a_in", "w.delta"]}), "design.mu.performance.inputs",
     "w.delta"),
])
def test_every_channel_prefix_must_match_a_signal(mim_raw, mutate, path, value):
    err = _plant_error(mim_raw, mutate)
    index = 1 if value in ("z.ac", "w.delta") else 0
    assert (err.path, err.entry, err.value) == (f"{path}[{index}]", "", value)
    assert "w.a_in" in str(err) or "z.acc" in str(err)  # what there is


def test_synthesize_mixed_with_a_typo_exits_2(tmp_path, mim_raw):
    data = copy.deepcopy(mim_raw)
    data["design"]["mixed"]["hinf"]["inputs"] = ["w.a_dd", "w.alpha_d"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data, sort_keys=False))
    r = CliRunner().invoke(app, ["synthesize", "mixed", str(bad)])
    assert r.exit_code == 2, r.output
    line = r.stderr.strip()
    assert len(line.splitlines()) == 1 and "design.mixed.hinf.inputs[0]" in line
    assert "'w.a_dd'" in line


# --- F14: messages name the key and the value --------------------------------------------------

MESSAGES = [
    (lambda d: d["controller"].update(sample_rate="-5 Hz"), "controller.sample_rate", "-5 Hz"),
    (lambda d: d["controller"].update(computational_delay="-1 ms"),
     "controller.computational_delay", "-1 ms"),
    (lambda d: d["controller"].update(accelerometer_noise_ug_rthz=-1.0),
     "controller.accelerometer_noise_ug_rthz", -1.0),
    (lambda d: d["controller"].update(force_constant_tolerance=1.5),
     "controller.force_constant_tolerance", 1.5),
    (lambda d: d["controller"].update(prewarp="600 Hz"), "controller.prewarp", "600 Hz"),
    (lambda d: d["controller"].update(anti_alias={"corner": "0 Hz"}),
     "controller.anti_alias.corner", "0 Hz"),
    (lambda d: d["requirements"]["budgets"].update(rattlespace="-1 cm"),
     "requirements.budgets.rattlespace", "-1 cm"),
    (lambda d: d["requirements"]["budgets"].update(current_limit=0),
     "requirements.budgets.current_limit", 0),
    (lambda d: d["requirements"]["budgets"].update(sigma=-3), "requirements.budgets.sigma", -3),
    (lambda d: _req(d, iss_vibratory={"level_ug": -1.8}), "requirements.iss_vibratory.level_ug",
     -1.8),
    (lambda d: d.update(disturbances={"environment": {"band_rms_ug": {
        "centers_hz": [1, 2, 3], "all": [1, 2]}}}),
     "disturbances.environment.band_rms_ug.all", [1.0, 2.0]),
    (lambda d: d["actuators"][2].update(name="coil1"), "actuators[2].name", "coil1"),
]


@pytest.mark.parametrize("mutate,path,value", MESSAGES)
def test_refusals_name_the_key_and_the_value(mim_raw, mutate, path, value):
    err = refused(mim_raw, mutate)
    assert (err.path, err.value) == (path, value)
    assert str(err).startswith(path + ": ") and f"(got {value!r})" in str(err)


def test_frequency_order_errors_give_the_values(mim_raw):
    err = refused(mim_raw, lambda d: _req(d, isolation={"end": "20 Hz"}))
    assert err.path == "requirements.isolation"
    assert "corner 0.01 Hz, end 20 Hz, f_max 10 Hz" in str(err)
    err = refused(mim_raw, lambda d: _req(d, iss_vibratory={"knee_low": "200 Hz"}))
    assert "knee_low 200 Hz, knee_high 100 Hz" in str(err)


def test_an_environment_column_error_names_its_list_and_entry(mim_raw):
    err = refused(mim_raw, lambda d: d.update(disturbances={"environment": {"band_rms_ug": {
        "centers_hz": [1, 2, 3], "all": [1, 2, 3], "y": [1, -2, 3]}}}))
    assert (err.path, err.entry, err.value) == ("disturbances.environment.band_rms_ug.y",
                                                "[1]", -2.0)


def test_duplicate_umbilical_names_name_the_entry(aris_raw):
    first = aris_raw["umbilicals"][0]["name"]
    err = refused(aris_raw, lambda d: d["umbilicals"][3].update(name=first))
    assert (err.path, err.value) == ("umbilicals[3].name", first)
    assert "umbilicals[0]" in str(err)


@pytest.mark.parametrize("body", ["arm", "pushrod"])
@pytest.mark.parametrize("key,value", [("principal", [-1.0, 1.0, 1.0]),
                                       ("inertia", [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])])
def test_assembly_inertia_errors_name_the_key_given(aris_raw, body, key, value):
    def bad(d):
        d["actuators"][0][body].pop("principal", None)
        d["actuators"][0][body].pop("inertia", None)
        d["actuators"][0][body][key] = value

    err = refused(aris_raw, bad)
    assert err.path == f"actuators[0].{body}.{key}" and err.value == value


def test_an_asymmetric_stiffness_warning_names_the_umbilical_and_the_gap(aris_raw):
    data = copy.deepcopy(aris_raw)
    k = np.asarray(parse_config(data).umbilicals[3].stiffness)  # SI
    k[0, 1] += 0.5
    data["umbilicals"][3]["stiffness"] = k.tolist()
    (warning,) = config_meta(parse_config(data))["warnings"]
    name = data["umbilicals"][3]["name"]
    assert warning.startswith(f"umbilicals[3].stiffness ({name}) is not symmetric")
    assert "|K - K^T| = 0.5 in SI units" in warning


def test_a_date_that_does_not_exist_gives_its_line(tmp_path):
    from aris_ctl.config import load_config

    f = tmp_path / "f_date.yaml"
    f.write_text("name: d\nsystem: mim\ndescription: 2024-13-01\n")
    with pytest.raises(ConfigError) as info:
        load_config(f)
    text = str(info.value)
    assert "at line 3, column 14" in text and "'2024-13-01'" in text
    assert "month must be in 1..12" in text


# --- F15: zero force constant, angle units, weight gains ----------------------------------------

@pytest.mark.parametrize("value", ["0 N/A", 0, "-2 N/A"])
def test_a_dead_or_negative_aris_coil_is_refused(aris_raw, value):
    err = refused(aris_raw, lambda d: d["actuators"][0].update(force_constant=value))
    assert err.path == "actuators[0].force_constant" and err.value == value


@pytest.mark.parametrize("angle", ["-157 percent", "-1.57 m/m", "3 ppm", "1 rad**2"])
def test_an_angle_needs_an_angle_unit(aris_raw, angle):
    def euler(d):
        d["actuators"][0]["cross_flexure"]["frame"] = {"euler": [angle, 0, 0]}

    err = refused(aris_raw, euler)
    assert err.path == "actuators[0].cross_flexure.frame.euler" and err.entry == "[0]"
    assert "is not an angle" in str(err)


def test_angle_units_and_bare_numbers_are_angles(aris_raw):
    from aris_ctl.config.quantities import ANGLE_UNITS, is_angle_unit

    data = copy.deepcopy(aris_raw)
    data["actuators"][0]["cross_flexure"]["frame"] = {"euler": ["0 deg", "0 mrad", "0"]}
    parse_config(data)
    # the spellings accepted without pint are angles by pint too
    is_angle_unit.cache_clear()
    for unit in ANGLE_UNITS:
        assert is_angle_unit.__wrapped__(unit + "*m/m"), unit
    assert is_angle_unit("arcminute") and is_angle_unit("grad")


def test_a_scenario_rotation_amplitude_needs_an_angle_unit(aris_raw):
    def bad(d):
        d["simulation"]["scenarios"]["base_rotation"]["amplitude"] = "0.1 percent"

    err = refused(aris_raw, bad)
    assert err.path == "simulation.scenarios.base_rotation.amplitude"


@pytest.mark.parametrize("mutate,path", [
    (lambda d: d["design"]["performance"]["acceleration"]["weight"].update(gain=-3e4),
     "design.performance.acceleration.weight.gain"),
    (lambda d: d["design"].setdefault("noise", {}).update(acc={"gain": -1e-6}),
     "design.noise.acc.gain"),
    (lambda d: d["design"]["disturbances"]["a_d"]["weight"].update(dc_gain=-1.0),
     "design.disturbances.a_d.weight.dc_gain"),
    (lambda d: d["design"]["disturbances"]["a_d"]["weight"].update(hf_gain=0.0),
     "design.disturbances.a_d.weight.hf_gain"),
    (lambda d: d["design"]["lqg"]["process_noise"]["a_in"].update(gain=0.0),
     "design.lqg.process_noise.a_in.gain"),
])
def test_weight_magnitudes_must_be_positive(mim_raw, mutate, path):
    err = refused(mim_raw, mutate)
    assert err.path == path and "must be positive" in str(err)
