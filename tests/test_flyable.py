"""Flyable designs: the shipped configs' designs pass check with every default requirement,
and -- independently of aris-ctl's margin code -- their closed loops survive the perturbations
of the "Flyable designs" acceptance, rebuilt from the saved model and controller files
(tests/robust_probe.py): all coils x0.5 and x2, each coil alone x0.5 and x2, a 1 ms delay on
every coil, and 1 ms with x0.7 and x1.4.

Designs that do not (yet) meet every requirement of check are listed in NOT_YET with the
reason; there the check test is a strict xfail, so one that starts passing must be moved out.
Every design, those included, must pass the perturbation test.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from aris_ctl.app.cli import app

from .conftest import ROOT
from .robust_probe import probe

DESIGNS = [("mim.yaml", "h2"), ("mim.yaml", "mixed"), ("mim.yaml", "lqg"),
           ("aris.yaml", "h2"), ("aris.yaml", "mixed"), ("aris.yaml", "lqg")]
NOT_YET: dict[tuple[str, str], str] = {}


def _run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    cache = {}

    def get(config: str, method: str):
        key = (config, method)
        if key not in cache:
            out = tmp_path_factory.mktemp("flyable")
            cfg = ROOT / "configs" / config
            model, k = out / "model.npz", out / f"K_{method}.npz"
            assert _run("build-model", cfg, "-o", model).exit_code == 0
            r = _run("synthesize", method, cfg, "-o", k, "--json")
            assert r.exit_code == 0, r.output
            cache[key] = (cfg, model, k, json.loads(r.stdout))
        return cache[key]
    return get


def _params(expected_failures=None):
    for key in DESIGNS:
        why = (expected_failures or {}).get(key)
        marks = [pytest.mark.xfail(reason=why, strict=True)] if why else []
        yield pytest.param(*key, marks=marks, id=f"{key[0]}-{key[1]}")


@pytest.mark.slow
@pytest.mark.parametrize(("config", "method"), list(_params(NOT_YET)))
def test_design_passes_check_with_margins_judged(built, config, method):
    cfg, _, k, summary = built(config, method)
    assert summary["meets_requirements"] is True, summary.get("failed_requirements")
    r = _run("check", cfg, "--controller", k, "--json")
    assert r.exit_code == 0, r.output
    names = {q["name"] for q in json.loads(r.stdout)["requirements"]}
    assert {"margins.gain", "margins.phase", "margins.disk_input", "margins.delay",
            "margins.sampled_data"} <= names
    assert any(n.startswith("time_domain.crew_pushoff") for n in names)


# every shipped design, the LQG ones included (robust, if not isolating), must survive these
@pytest.mark.slow
@pytest.mark.parametrize(("config", "method"), list(_params()))
def test_design_survives_independent_perturbations(built, config, method):
    _, model, k, _ = built(config, method)
    res = probe(model, k)
    unstable = {name: v for name, v in res["max_real"].items() if v >= 0}
    assert not unstable, unstable
    assert res["input_disk_alpha"] >= 0.665  # 6 dB / 35 deg, on a dense grid


@pytest.mark.slow
def test_simulate_with_controller_matches_the_time_domain_check(built, tmp_path):
    cfg, _, k, _ = built("mim.yaml", "h2")
    r = _run("simulate", cfg, "--scenario", "crew_pushoff", "--controller", k, "-o", tmp_path,
             "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    linear = out["peaks"]["closed loop (linear)"]
    saturated = next(v for key, v in out["peaks"].items() if key.startswith("currents saturated"))
    # the limit is not reached in this scenario: the saturated (ODE) run equals the exact one
    assert saturated["saturated_fraction"] == 0.0
    assert saturated["rel_pos_m"] == pytest.approx(linear["rel_pos_m"], rel=1e-4)
    chk = json.loads(_run("check", cfg, "--controller", k, "--json").stdout)
    td = next(q for q in chk["requirements"]
              if q["name"] == "time_domain.crew_pushoff.rattlespace")
    assert td["value"] == pytest.approx(linear["rel_pos_m"], rel=1e-9)
    assert all((tmp_path / f).exists() for f in map(lambda p: p.split("/")[-1], out["files"]))


# The default designs as flight code: reduced (smallest order that passes check), discretized at
# the config's rate and judged on the sampled-data loop (1 ms delay, ZOH plant, amplifier).
EXPORTED = [("mim.yaml", "h2"), ("mim.yaml", "lqg"), ("aris.yaml", "h2"), ("aris.yaml", "lqg")]
# Designs whose flight code does not (yet) pass, with the reason (a strict xfail). Empty since
# the ARIS redesign for the sampled loop (configs/aris.yaml, design comments).
NOT_YET_DISCRETE: dict[tuple[str, str], str] = {}


@pytest.mark.slow
@pytest.mark.parametrize(("config", "method"), [
    pytest.param(*key, id=f"{key[0]}-{key[1]}", marks=[pytest.mark.xfail(
        reason=NOT_YET_DISCRETE[key], strict=True)] if key in NOT_YET_DISCRETE else [])
    for key in EXPORTED])
def test_default_design_exports_to_a_reduced_discrete_controller_that_passes_check(
        built, config, method, tmp_path):
    cfg, _, k, _ = built(config, method)
    r = _run("export", k, "--config", cfg, "--order", "auto", "-o", tmp_path / "x", "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    kd = tmp_path / "x" / "K_d.npz"
    assert summary["order"] < summary["full_order"]
    chk = _run("check", cfg, "--discrete", kd, "--json")
    assert chk.exit_code == 0, chk.output
    judged = {q["name"]: q for q in json.loads(chk.stdout)["requirements"]}
    assert judged["margins.disk_input"]["value"] >= 6.0
    assert "sampled-data loop" in judged["stability"]["where"]
