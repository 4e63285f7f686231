"""Mixed H2/H-infinity LMIs: reach the h2 and hinf optima, report infeasible gamma."""

import numpy as np
import pytest

from aris_ctl.core.errors import Infeasible, SynthesisError
from aris_ctl.design.plant import PartitionedPlant
from aris_ctl.synthesis.h2 import h2syn
from aris_ctl.synthesis.hinf import hinfsyn
from aris_ctl.synthesis.mixed import mixedsyn
from aris_ctl.testing import catalog

pytestmark = pytest.mark.lmi


def full(name):
    return catalog.generalized(name).with_blocks(h2_w=None, h2_z=None, hinf_w=None,
                                                 hinf_z=None)


@pytest.mark.parametrize("name", ["sdof", "two_mass"])
def test_loose_gamma_reaches_h2_optimum(name):
    p = full(name)
    ref = h2syn(p).h2_norm
    res = mixedsyn(p, gamma=1e3)
    assert res.closed_loop_stable
    # gamma = 1e3 is inactive: the mixed controller is the h2 one (measured 1.8e-13)
    assert res.h2_norm == pytest.approx(ref, rel=2e-12)


@pytest.mark.parametrize("name", ["sdof", "two_mass"])
def test_no_h2_channel_reaches_hinf_optimum(name):
    p = full(name)
    ref = hinfsyn(p).gamma
    res = mixedsyn(p.with_blocks(meta={"no_h2_channel": True}))
    assert res.h2_norm is None
    # measured +9.0e-5 (two_mass, the LMI solver's accuracy) and -9.4e-6 (sdof); hinfsyn's
    # gamma (tol 1e-4) lies within 1e-4 above the optimum the LMIs may reach
    assert ref * (1 - 2e-4) <= res.hinf_norm <= ref * (1 + 1e-3)


def test_channel_split_meets_bound():
    p = catalog.generalized("rigid_body")
    res = mixedsyn(p, gamma=12.0)
    assert res.closed_loop_stable and res.hinf_norm <= 12.0 * (1 + 1e-6)
    assert res.gamma == 12.0


def test_infeasible_gamma_reports_smallest():
    p = catalog.generalized("sdof")
    opt = hinfsyn(p.subplant(*p.channel("hinf"))).gamma
    with pytest.raises(Infeasible) as err:
        mixedsyn(p, gamma=0.8 * opt)
    assert err.value.smallest_feasible_gamma == pytest.approx(opt, rel=3e-12)  # measured 2.5e-13


# --------------------------------------------------------------------------- shipped MIM design
@pytest.fixture(scope="module")
def mim():
    from pathlib import Path

    from aris_ctl.config.loader import load_config
    from aris_ctl.design.generalized import design_from_config
    from aris_ctl.models import build_model

    config = load_config(Path(__file__).resolve().parents[1] / "configs" / "mim.yaml")
    plant = design_from_config(config, build_model(config))
    return plant, h2syn(plant.subplant(*plant.channel("h2")))


def _channel_values(plant, K):
    from aris_ctl.synthesis.result import channel_norms

    return channel_norms(plant, K, mixed=True)


@pytest.mark.parametrize("gamma", [None, 1e6])
def test_mim_design(mim, gamma):
    """Default gamma (active bound) and a loose gamma: stable, bound met, H2 near the h2 design.
    (The solve time is bench.bench_mixed's: MIM default design.)"""
    plant, ref = mim
    ref_h2 = _channel_values(plant, ref.controller)["h2_norm"]
    res = mixedsyn(plant, gamma=gamma)
    norms = _channel_values(plant, res.controller)
    assert res.closed_loop_stable and norms["closed_loop_stable"]
    assert norms["hinf_norm"] <= res.gamma * (1 + 1e-6)
    assert norms["h2_norm"] == pytest.approx(res.h2_norm, rel=1e-8)
    if gamma is None and plant.meta["gamma"] is not None:
        assert res.gamma == plant.meta["gamma"]
        assert ref.hinf_norm > res.gamma  # the bound is active for the shipped gamma
        _near_h2_optimum(norms["h2_norm"], ref_h2)
    elif gamma is None:
        # no gamma in the config: 1.1 x the channel optimum; for the shipped MIM design the
        # h2 controller already meets it, so mixed returns it (configs/mim.yaml comment)
        assert norms["h2_norm"] <= 1.0001 * ref_h2
    else:
        _near_h2_optimum(norms["h2_norm"], ref_h2)


def _near_h2_optimum(h2: float, optimum: float) -> None:
    """Not below the H2 optimum (to h2syn's accuracy: 1e-5, measured -4.2e-6 with the LU
    frequency responses), and within the Youla order search's own stopping tolerance above it
    (tol_gain = 1e-3 per order step; measured +6.1e-5 on MIM, which stops at a lower order
    with the Schur-path responses)."""
    assert optimum * (1 - 1e-5) <= h2 <= optimum * (1 + 1e-3)


@pytest.mark.parametrize("name", ["sdof", "two_mass"])
def test_infeasible_gamma_names_the_smallest_feasible(name):
    # catalog plants whose H-infinity channel is the whole (regular) plant: its optimum is
    # computable alone, and a gamma below it is refused before any LMI is set up
    from aris_ctl.testing.catalog import generalized

    plant = generalized(name)
    opt = hinfsyn(plant.subplant(*plant.channel("hinf"))).gamma
    with pytest.raises(Infeasible) as err:
        mixedsyn(plant, gamma=0.7 * opt)
    # measured 2.5e-13 (sdof), 3.1e-7 (two_mass)
    assert err.value.smallest_feasible_gamma == pytest.approx(opt, rel=4e-6)


# --------------------------------------------------------------------------- singular COMPleib
@pytest.mark.parametrize("name", ["HE1", "AC2", "DIS1"])
def test_compleib_rank_deficient_d12_d21(name):
    """D21 = 0 (noise-free measurements, D12/D21 rank-deficient): the Riccati assumptions fail,
    the SGC LMIs do not need them. gamma = 1.5 x the pure H-infinity LMI level. (The solve time
    is bench.bench_compleib's.)"""
    from pathlib import Path

    from aris_ctl.design.plant import PartitionedPlant
    from aris_ctl.synthesis.result import channel_norms

    path = Path(__file__).resolve().parent / "data" / "compleib" / f"{name}.json"
    plant = PartitionedPlant.from_compleib_json(path)
    level = mixedsyn(plant.with_blocks(meta={"no_h2_channel": True})).hinf_norm
    gamma = 1.5 * level
    res = mixedsyn(plant, gamma=gamma)
    norms = channel_norms(plant, res.controller, mixed=True)
    assert res.closed_loop_stable and norms["closed_loop_stable"]
    assert norms["hinf_norm"] <= gamma
    assert res.gamma == gamma and norms["h2_norm"] == pytest.approx(res.h2_norm, rel=1e-8)
    assert 0 < res.h2_norm < float("inf")


def test_singular_channel_level_from_the_lmis_is_a_stabilizing_controller():
    """COMPleib TMD (noise-free measurements: no Riccati level): the pure H-infinity LMI sits
    at the edge of feasibility, Clarabel ends 'inaccurate' and a reconstruction from a re-solve
    at the scaled level can lose stability (measured: a pole at +0.0059). The level must come
    from a controller that verifies, and the design at 1.2 x the level must meet it."""
    from pathlib import Path

    path = Path(__file__).resolve().parent / "data" / "compleib" / "TMD.json"
    p = PartitionedPlant.from_compleib_json(path)
    res = mixedsyn(p.with_blocks(meta={"no_h2_channel": True}))
    assert res.closed_loop_stable
    # an H-infinity level is never below the achieved norm of its controller
    assert res.gamma >= res.hinf_norm * (1 - 1e-9)
    # measured 2.14113; SCS reaches 2.17-2.35 at several eps, so the LMI optimum is below 2.2
    assert 2.0 < res.hinf_norm < 2.2
    g = 1.2 * res.hinf_norm
    mix = mixedsyn(p, gamma=g)
    assert mix.closed_loop_stable and mix.hinf_norm <= g * (1 + 1e-6)


def test_lmi_solver_refuses_where_the_lmis_cannot_be_resolved():
    """MIM design plant at an active gamma, solver lmi: no Riccati candidate meets gamma and
    the filter Riccati solution is numerically singular (lambda_max(XY) unbounded: inf); the
    LMI path says so at once instead of forcing the SGC LMIs (on ARIS that took 14 GB and
    > 10 min). Where lambda_max(XY) is unknown (no H2 optimum) it is NaN, not inf."""
    from pathlib import Path

    from aris_ctl.design.plant import load_plant
    from aris_ctl.synthesis.mixed_lmi import lmi_conditioning, lmi_normal_form

    p = load_plant(Path(__file__).resolve().parent / "data" / "regression"
                   / "mim_design_plant.npz")
    assert lmi_conditioning(lmi_normal_form(p).plant) == np.inf
    with pytest.raises(SynthesisError, match="cannot be resolved") as err:
        mixedsyn(p, gamma=0.79, solver="lmi")
    assert err.value.exit_code == 3
    tmd = PartitionedPlant.from_compleib_json(
        Path(__file__).resolve().parent / "data" / "compleib" / "TMD.json")
    assert np.isnan(lmi_conditioning(tmd))       # noise-free measurements: no H2 optimum
