"""The flotor's compiled one-state functions (aris_ctl.simulation.compiled) against the
lambdified ones they are generated from."""

import os

import numpy as np
import pytest

from aris_ctl.config import load_config
from aris_ctl.simulation.compiled import compiled_flotor, module_source
from aris_ctl.simulation.nonlinear import NonlinearModel

FAKE = {name: f"def _lambdifygenerated(_Dummy_1, _Dummy_2):\n    [q0] = _Dummy_1\n"
              f"    return array([[q0 + {k}]])\n"
        for k, name in enumerate(("mass", "forcing", "qdot", "twist"))}


@pytest.mark.parametrize("path", ["configs/aris.yaml", "configs/mim.yaml"])
def test_compiled_derivatives_are_the_lambdified_ones(path):
    """At random states and inputs of the flotor's range (mm, mrad, their rates) the
    compiled right-hand side equals the lambdified one to rounding (measured 1.4e-15 on ARIS,
    0 on MIM): the same source, compiled. Batches keep the lambdified path."""
    if os.environ.get("ARIS_CTL_CACHE", "").lower() in ("off", "0", "no"):
        pytest.skip("no disk cache: no compiled set")
    model = NonlinearModel(load_config(path))
    assert model._one is not None
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.normal(size=12) * np.r_[[1e-3] * 6, [1e-2] * 6]
        w = rng.normal(size=model.n_inputs) * 1e-2
        fast = model.derivatives(x, w)
        one, model._one = model._one, None
        try:
            slow = model.derivatives(x, w)
        finally:
            model._one = one
        for a, b in zip(fast, slow, strict=True):
            assert np.max(np.abs(a - b)) <= 1e-13 * max(np.max(np.abs(b)), 1e-300)
    batch = model.derivatives(np.zeros((3, 12)), np.zeros((3, model.n_inputs)))
    assert batch[1].shape == (3, 6)


def test_no_disk_cache_no_compiled_set(monkeypatch):
    monkeypatch.setenv("ARIS_CTL_CACHE", "off")
    assert compiled_flotor("flotor-0123") is None


def test_a_module_others_may_write_is_not_imported(tmp_path, monkeypatch):
    """The generated module is code run on import: like the cache entry it comes from, it
    must be this user's and not writable by others, else there is no compiled set."""
    from aris_ctl.core.cache import write_entry

    monkeypatch.setenv("ARIS_CTL_CACHE", str(tmp_path / "c"))
    key = "flotor-fake0000"
    write_entry(f"{key}.json", {"sources": FAKE})
    module = compiled_flotor(key)
    assert module is not None and hasattr(module, "twist_all")
    path = tmp_path / "c" / f"{key}_jit.py"
    os.chmod(path, 0o666)
    monkeypatch.delitem(__import__("sys").modules, f"aris_ctl_jit_{key.replace('-', '_')}")
    assert compiled_flotor(key) is None


def test_the_module_renames_each_function_and_refuses_a_foreign_source():
    text = module_source("flotor-x", FAKE)
    for name in ("mass", "forcing", "qdot", "twist", "twist_all"):
        assert f"\ndef {name}(" in text
    assert "_lambdifygenerated" not in text
    with pytest.raises(ValueError, match="not one lambdified function"):
        module_source("flotor-x", {**FAKE, "mass": "x = 1\n"})


def test_functions_that_fail_to_run_leave_the_lambdified_ones(monkeypatch):
    """A compiled set whose functions raise when first called (numba cannot type them, or
    its cached code is damaged) is not used: the model keeps the lambdified functions."""
    import types

    from aris_ctl.simulation import compiled

    def broken(*_args):
        raise RuntimeError("damaged cache")

    fake = types.SimpleNamespace(mass=broken, forcing=broken, qdot=broken, twist_all=broken)
    monkeypatch.setattr(compiled, "compiled_flotor", lambda key: fake)
    derivation = types.SimpleNamespace(n_umbilicals=1, n_actuators=0, full=False)
    assert compiled.one_state(derivation, np.zeros((1, 3)), None, [1.0], lambda w: w, None,
                              3) is None
