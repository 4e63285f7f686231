"""Disk cache of the sympy derivations (aris_ctl.models.derivation_cache)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import sympy as sp

from aris_ctl.core.cache import cache_dir
from aris_ctl.models import derivation_cache as cache
from aris_ctl.models import symbolic, symbolic_kane


def _function():
    x, y = sp.symbols("x y")
    return sp.lambdify([[x, y]], [sp.Matrix([[sp.sin(x) * y, x**2]]), sp.sqrt(x * y)],
                       modules="numpy", cse=True)


def test_store_load_round_trip_and_refusals(tmp_path, monkeypatch):
    monkeypatch.setenv("ARIS_CTL_CACHE", str(tmp_path / "c"))
    key = cache.cache_key("unit", n=1)
    assert cache.load(key) is None  # miss
    path = cache.store(key, {"f": _function()}, {"answer": [42]})
    assert oct(path.parent.stat().st_mode & 0o777) == "0o700"
    functions, data = cache.load(key)
    assert data == {"answer": [42]}
    for got, want in zip(functions["f"]([0.3, 0.4]), _function()([0.3, 0.4]), strict=True):
        np.testing.assert_array_equal(got, want)
    os.chmod(path, 0o664)  # writable by the group: not ours alone, not loaded
    assert cache.load(key) is None
    os.chmod(path, 0o600)
    entry = json.loads(path.read_text())
    entry["sources"]["f"] = entry["sources"]["f"].replace("sin", "cos")  # digest mismatch
    path.write_text(json.dumps(entry))
    assert cache.load(key) is None
    assert cache.cache_key("unit", n=2) != key
    monkeypatch.setenv("ARIS_CTL_CACHE", "off")
    assert cache_dir() is None and cache.store(key, {"f": _function()}, {}) is None


def test_second_derivation_comes_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ARIS_CTL_CACHE", str(tmp_path))
    fresh = symbolic._derive.__wrapped__(1, 1, False)  # the lru_cache bypassed
    assert len(list(tmp_path.glob("flotor-*.json"))) == 1

    def no_sympy(*args):
        raise AssertionError("derived again instead of loaded from the cache")

    monkeypatch.setattr(symbolic_kane, "derive_symbolic", no_sympy)
    again = symbolic._derive.__wrapped__(1, 1, False)  # served by the disk cache alone
    params = np.arange(1.0, 17.0) / 7.0  # m, J (6), coil point and force, umbilical point
    for a, b in zip(fresh.linear(params), again.linear(params), strict=True):
        np.testing.assert_array_equal(np.asarray(a, float), np.asarray(b, float))
    q, u = np.full(6, 0.1), np.full(6, -0.2)
    r = np.linspace(0.1, 1.0, 19)
    np.testing.assert_array_equal(fresh.forcing(q, u, r, params), again.forcing(q, u, r, params))
    assert again.lin_order == fresh.lin_order


def _global_names(code) -> set[str]:
    """Every global name a compiled function (and its nested code) looks up."""
    names = set(code.co_names)
    for const in code.co_consts:
        if hasattr(const, "co_names"):
            names |= _global_names(const)
    return names


def test_load_namespace_is_sympys_and_a_cached_derivation_needs_no_sympy(tmp_path):
    # the namespace a cached source runs in is built without sympy; on every name the
    # generated code of a real derivation uses it must hold sympy's own object
    deriv = symbolic._derive.__wrapped__(1, 1, False)
    ours = cache._namespace()
    theirs = sp.lambdify([], 0, modules="numpy").__globals__
    used = set().union(*(_global_names(getattr(deriv, name).__code__)
                         for name in symbolic._FUNCTIONS))
    assert used - set(theirs) == set()  # the test sees the names
    for name in used:
        assert ours[name] is theirs[name], name
    # a fresh process serves the derivation from the disk cache without importing sympy
    env = {**os.environ, "ARIS_CTL_CACHE": str(tmp_path)}
    script = ("import sys; from aris_ctl.models.symbolic import derive; d = derive(1, 1); "
              "print(d.mass is not None, 'sympy' in sys.modules)")
    first = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                           text=True, check=True)
    second = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                            text=True, check=True)
    assert first.stdout.split() == ["True", "True"]  # derived: sympy needed
    assert second.stdout.split() == ["True", "False"]
