"""Contract of every synthesis method on the catalog plants.

Stable closed loop; the norms reported equal the norms recomputed from the saved controller
and plant files; hinf gamma >= achieved ||Tzw||_inf (within tolerance); deterministic.
"""

import control
import numpy as np
import pytest

from aris_ctl.core.io import load_controller, save_controller
from aris_ctl.design.plant import load_plant, save_plant
from aris_ctl.synthesis import synthesize
from aris_ctl.synthesis.mixsyn import mixsyn_plant
from aris_ctl.synthesis.result import channel_norms
from aris_ctl.testing import catalog

METHODS = ["h2", "lqg", "hinf", "mixed", "mixsyn"]
PLANTS = list(catalog.MODELS)


def plant_for(method, name):
    if method != "mixsyn":
        return catalog.generalized(name)
    model = catalog.MODELS[name]()
    outs = [o for o in model.output_labels if o.startswith(("y:rel_pos", "y:rel_rot"))]
    ins = [i for i in model.input_labels if i.startswith("u:")]
    G = model[[model.output_labels.index(o) for o in outs],
              [model.input_labels.index(i) for i in ins]]
    w1 = {"shape": "lowpass", "corner": 0.5, "gain": 100.0}
    return mixsyn_plant(G, w1=w1, w2=0.1, w3={"shape": "highpass", "corner": 50.0})


def run(method, p):
    return synthesize(p, method=method)


def same(a, b, rel=1e-7):
    if a is None or b is None:
        return a is None and b is None
    return a == pytest.approx(b, rel=rel)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", PLANTS)
def test_contract(method, name, tmp_path):
    if method == "mixed":
        pytest.importorskip("cvxpy")
    p = plant_for(method, name)
    res = run(method, p)
    assert res.closed_loop_stable and res.max_real_pole < 0
    assert res.controller_order == res.controller.nstates
    kfile, pfile = tmp_path / "K.npz", tmp_path / "K.plant.npz"
    save_controller(kfile, res, meta={"config_sha256": "test"})
    save_plant(p, pfile)
    K, meta = load_controller(kfile)
    q = load_plant(pfile)
    assert list(K.input_labels) == [s.replace(".", ":") for s in q.y]
    norms = channel_norms(q, K, mixed=(method == "mixed"))
    assert same(norms["h2_norm"], res.h2_norm) and same(norms["hinf_norm"], res.hinf_norm)
    assert same(meta["h2_norm"], res.h2_norm) and meta["method"] == method
    if method in ("hinf", "mixsyn", "mixed"):
        assert res.hinf_norm <= res.gamma * (1 + 1e-4)
    again = run(method, p)
    assert same(again.h2_norm, res.h2_norm, 1e-6) and same(again.hinf_norm, res.hinf_norm, 1e-6)


def test_positive_feedback_convention():
    """u = K y with python-control's interconnect by name gives the same closed loop."""
    p = catalog.generalized("sdof")
    res = synthesize(p, method="h2")
    P = p.to_statespace()
    cl = control.interconnect([P, res.controller], inplist=[s.replace(".", ":") for s in p.w],
                              outlist=[s.replace(".", ":") for s in p.z])
    from aris_ctl.core.lti import h2_norm
    assert h2_norm(cl.A, cl.B, cl.C, cl.D) == pytest.approx(res.h2_norm, rel=1e-8)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0


def test_a_plant_without_states():
    """h2 and hinf design the static gain of a plant without states (here: z = [0; u], y = w
    + 0 u, so the optimum is K = 0 with both norms 0); the other methods refuse it in one
    sentence that names the two that apply, instead of failing inside their machinery."""
    from aris_ctl.core.errors import AssumptionError
    from aris_ctl.design.plant import PartitionedPlant

    p = PartitionedPlant(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((0, 1)), np.zeros((2, 0)),
                         np.zeros((1, 0)), np.zeros((2, 1)), [[0.0], [1.0]], [[1.0]],
                         [[0.0]], ["w.a"], ["u.a"], ["z.a", "z.b"], ["y.a"])
    for method in ("h2", "hinf"):
        res = synthesize(p, method=method)
        assert res.controller_order == 0 and res.closed_loop_stable
        assert res.h2_norm == 0.0 and res.hinf_norm == 0.0
        assert np.array_equal(res.controller.D, [[0.0]])
    for method in ("lqg", "mixed", "mixsyn", "mu"):
        with pytest.raises(AssumptionError, match=f"^{method}: the plant has no states.*h2 or "
                                                  "hinf"):
            synthesize(p, method=method)


def test_hinf_static_plant_with_feedthrough_reaches_parrotts_bound():
    """A stateless plant with D11 != 0 (and D22 != 0): hinf's static gain reaches Parrott's
    bound, the least ||D11 + D12 Q D21|| over all Q, max(||(I - P12) D11||, ||D11 (I - P21)||)
    with the orthogonal projectors P12 = D12 D12^+ and P21 = D21^+ D21 (was UnstableDesign:
    SLICOT SB10FD needs states). The loop-shifted Dk of D22 != 0 spans the same Q."""
    from aris_ctl.design.plant import PartitionedPlant

    rng = np.random.default_rng(2)
    for _ in range(12):
        nu, ny = rng.integers(1, 3, size=2)
        nz, nw = nu + rng.integers(0, 3), ny + rng.integers(0, 3)
        D11, D12 = rng.standard_normal((nz, nw)), rng.standard_normal((nz, nu))
        D21, D22 = rng.standard_normal((ny, nw)), 0.3 * rng.standard_normal((ny, nu))
        p = PartitionedPlant(np.zeros((0, 0)), np.zeros((0, nw)), np.zeros((0, nu)),
                             np.zeros((nz, 0)), np.zeros((ny, 0)), D11, D12, D21, D22,
                             [f"w.{i}" for i in range(nw)], [f"u.{i}" for i in range(nu)],
                             [f"z.{i}" for i in range(nz)], [f"y.{i}" for i in range(ny)])
        res = synthesize(p, method="hinf")
        Dk = res.controller.D
        achieved = np.linalg.norm(D11 + D12 @ np.linalg.solve(np.eye(nu) - Dk @ D22, Dk) @ D21,
                                  2)
        P12, P21 = D12 @ np.linalg.pinv(D12), np.linalg.pinv(D21) @ D21
        bound = max(np.linalg.norm((np.eye(nz) - P12) @ D11, 2),
                    np.linalg.norm(D11 @ (np.eye(nw) - P21), 2))
        assert bound * (1 - 1e-12) <= achieved <= bound * (1 + 1e-4) + 1e-12
        assert res.hinf_norm == pytest.approx(achieved, rel=1e-9, abs=1e-12)
        assert res.controller_order == 0 and res.closed_loop_stable

