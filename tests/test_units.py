"""to_si without one pint Quantity per value: the same floats as pint's conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aris_ctl.core.units import DIMENSIONS, registry, to_si, unit_factor


def _pint_to_si(value, dimension: str, system: str) -> float:
    """The former conversion: one pint Quantity per value."""
    ureg = registry()
    si_unit, us_unit = DIMENSIONS[dimension]
    if not isinstance(value, str):
        return float(ureg.Quantity(float(value), us_unit if system == "us" else si_unit)
                     .to(si_unit).magnitude)
    number, _, unit = value.partition(" ")
    quantity = ureg.Quantity(float(number), ureg.parse_units(unit))
    if dimension == "frequency" and "hertz" in f"{quantity.units}":
        return float(2.0 * math.pi * quantity.to("Hz").magnitude)
    return float(quantity.to(si_unit).magnitude)


@pytest.mark.parametrize("system", ["si", "us"])
def test_bare_numbers_identical(system):
    values = np.random.default_rng(0).standard_normal(50) * 10.0 ** np.arange(-12, 13, 0.5)
    for dimension in DIMENSIONS:
        for v in [0, 1, -3, 150, *values.tolist()]:
            assert to_si(v, dimension, system) == _pint_to_si(v, dimension, system)


@pytest.mark.parametrize("text, dimension", [
    ("30 lbf/ft", "stiffness"), ("2.4e-3 m/s**2", "acceleration"), ("100 1/s", "frequency"),
    ("0.05 Hz", "frequency"), ("-3000 Hz", "frequency"), ("60 rpm", "frequency"),
    ("20 lbf ft", "moment"), ("-90.0 deg", "angle"), ("55.6 slug", "mass"), ("200 s", "time"),
    ("3 ug", "acceleration"), ("12 mm", "length"), ("7.5 lbf*s/ft", "damping"),
])
def test_unit_strings_identical(text, dimension):
    for system in ("si", "us"):
        assert to_si(text, dimension, system) == _pint_to_si(text, dimension, system)


def test_unit_errors_still_raised():
    with pytest.raises(ValueError, match="wrong dimension"):
        to_si("3 kg", "length")
    with pytest.raises(ValueError, match=r"expected length \(e\.g\. m or ft\)"):
        to_si("3 kg", "length")
    with pytest.raises(ValueError, match=r"expected time \(e\.g\. s\)$"):   # not "s or s"
        to_si("3 kg", "time")
    with pytest.raises(ValueError, match="unknown unit"):
        to_si("3 furlongz", "length")
    with pytest.raises(ValueError, match="expected '<number> <unit>'"):
        to_si("9**9**9 kg", "mass")
    assert unit_factor("ft", "length") == (0.30479999999999996, None)


@pytest.mark.parametrize("text, hz", [
    ("6000 rpm", 100.0), ("60 rpm", 1.0), ("3 rps", 3.0), ("120 revolutions/min", 2.0),
    ("2 cycle/s", 2.0), ("2 turn/s", 2.0), ("720 deg/s", 2.0), ("0.5 Hz", 0.5),
    ("2 kHz", 2000.0), ("40 mHz", 0.04), ("6.283185307179586 rad/s", 1.0),
    ("6.283185307179586 1/s", 1.0),
])
def test_frequency_units_in_rad_per_s(text, hz):
    """Closed forms: a frequency is 2 pi f rad/s whatever the unit. The units that carry their
    angle (rpm, rps, turn/s: pint's turn is 2 pi rad) are not multiplied by 2 pi again, as
    rpm and rps were (6000 rpm read as 628 Hz)."""
    assert to_si(text, "frequency") == pytest.approx(2.0 * math.pi * hz, rel=1e-14)


def test_count_rate_is_not_a_frequency():
    with pytest.raises(ValueError, match="count rate"):   # pint's cps: counts per second
        to_si("100 cps", "frequency")


@pytest.mark.parametrize("text, tesla", [
    ("2000 gauss", 0.2), ("2000 G", 0.2), ("3.5 kG", 0.35), ("250 mG", 2.5e-5),
    ("1e4 maxwell/cm**2", 1.0), ("0.35 T", 0.35), ("350 mT", 0.35),
])
def test_gauss_is_a_ten_thousandth_tesla(text, tesla):
    """pint's gauss is CGS-Gaussian (its own dimension; its Gaussian context gives
    0.99999999993e-4 T): as a flux density in SI it is 1e-4 T exactly, as magnet data give it."""
    assert to_si(text, "flux_density") == pytest.approx(tesla, rel=1e-15)
    with pytest.raises(ValueError, match="wrong dimension: expected force"):
        to_si(text, "force")


_LOAD = ("import sys, numpy as np; from aris_ctl import build_model, load_config; "
         "m = build_model(load_config(sys.argv[1])); "
         "np.save(sys.argv[2], np.hstack([m.A.ravel(), m.B.ravel(), m.C.ravel()])); "
         "print('pint' in sys.modules)")


def _load_in_fresh_process(tmp_path, cache: str, tag: str, config: str = "configs/aris.yaml"):
    import os
    import subprocess
    import sys

    from .conftest import ROOT

    out = tmp_path / f"{tag}.npy"
    r = subprocess.run([sys.executable, "-c", _LOAD, str(ROOT / config), str(out)],
                       capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "ARIS_CTL_CACHE": cache}, check=True)
    return r.stdout.strip() == "True", np.load(out)


def test_stored_unit_factors_skip_pint_and_change_nothing(tmp_path):
    """A config whose unit texts pint converted once loads without importing pint, to the
    same matrices bit for bit as with the cache off (aris.yaml: 15 unit texts)."""
    cache = str(tmp_path / "cache")
    used_pint, reference = _load_in_fresh_process(tmp_path, "off", "off")
    assert used_pint
    assert _load_in_fresh_process(tmp_path, cache, "first")[0]      # pint, then stored
    used_pint, stored = _load_in_fresh_process(tmp_path, cache, "second")
    assert not used_pint
    assert np.array_equal(stored, reference)


def test_untrusted_or_malformed_stored_factors_are_ignored(tmp_path):
    import json

    cache = tmp_path / "cache"
    _load_in_fresh_process(tmp_path, str(cache), "first")
    (entry,) = cache.glob("unit-factors-pint-*.json")
    data = json.loads(entry.read_text())
    _, reference = _load_in_fresh_process(tmp_path, "off", "off")
    # a wrong factor in a file others may write is not read (and pint is used)
    data["factors"] = {k: [v[0] * 2.0, v[1]] for k, v in data["factors"].items()}
    entry.write_text(json.dumps(data))
    entry.chmod(0o666)
    used_pint, values = _load_in_fresh_process(tmp_path, str(cache), "foreign")
    assert used_pint and np.array_equal(values, reference)
    # malformed values in a private file are skipped one by one
    entry.chmod(0o644)
    entry.write_text(json.dumps({**data, "factors": {k: ["x", None] for k in data["factors"]}}))
    used_pint, values = _load_in_fresh_process(tmp_path, str(cache), "malformed")
    assert used_pint and np.array_equal(values, reference)
