"""PartitionedPlant: block-size checks, conversions, files, COMPleib."""

import json
from pathlib import Path

import control
import numpy as np
import pytest

from aris_ctl.core.errors import ConfigError
from aris_ctl.design.plant import PartitionedPlant, load_plant, save_plant
from aris_ctl.testing import catalog

COMPLEIB = Path(__file__).resolve().parent / "data" / "compleib"  # copy of ../shared


def _blocks(n=2, nw=2, nu=1, nz=2, ny=1):
    z = np.zeros
    return dict(A=-np.eye(n), B1=z((n, nw)), B2=z((n, nu)), C1=z((nz, n)), C2=z((ny, n)),
                D11=z((nz, nw)), D12=z((nz, nu)), D21=z((ny, nw)), D22=z((ny, nu)),
                w=[f"w.{i}" for i in range(nw)], u=[f"u.{i}" for i in range(nu)],
                z=[f"z.{i}" for i in range(nz)], y=[f"y.{i}" for i in range(ny)])


@pytest.mark.parametrize("block", ["A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"])
def test_wrong_block_size_names_the_block(block):
    b = _blocks()
    b[block] = np.zeros((b[block].shape[0] + 1, b[block].shape[1]))
    with pytest.raises(ConfigError, match=f"block {block} must be"):
        PartitionedPlant(**b)


@pytest.mark.parametrize("block", ["A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"])
def test_with_blocks_checks_what_it_replaces(block):
    """with_blocks: a block of its old size is checked alone (finite; the copy shares the
    names and channels, the original is unchanged), a new size goes through the constructor
    (a size inconsistent with the other blocks is refused, naming a block)."""
    p = PartitionedPlant(**_blocks(), h2_w=["w.1"])
    value = np.full(getattr(p, block).shape, 0.5)
    q = p.with_blocks(**{block: value.tolist()})
    assert isinstance(getattr(q, block), np.ndarray) and np.array_equal(getattr(q, block), value)
    assert q.w == p.w and q.h2_w == ["w.1"] and q.meta is p.meta
    assert not np.any(getattr(p, block) == 0.5) or block == "A"
    with pytest.raises(ConfigError, match=f"block {block} has non-finite entries"):
        p.with_blocks(**{block: np.full(value.shape, np.nan)})
    with pytest.raises(ConfigError, match="block .* must be"):
        p.with_blocks(**{block: np.zeros((value.shape[0] + 1, value.shape[1]))})


def test_unknown_channel_name():
    with pytest.raises(ConfigError, match="h2_w"):
        PartitionedPlant(**_blocks(), h2_w=["w.nope"])


def test_statespace_roundtrip_and_colon_names():
    p = catalog.generalized("rigid_body")
    sys = p.to_statespace()
    assert all(":" in s and "." not in s for s in sys.input_labels)
    q = PartitionedPlant.from_statespace(sys)
    assert q.w == p.w and q.y == p.y
    np.testing.assert_array_equal(q.D22, p.D22)
    assert np.abs(p.D22).max() > 0  # accelerometer feedthrough from the coils


def test_bad_prefix_and_order():
    sys = control.ss(-1, [[1, 1]], [[1]], [[0, 0]], inputs=["w:a", "q:b"], outputs=["y:c"])
    with pytest.raises(ConfigError, match="must start with"):
        PartitionedPlant.from_statespace(sys)
    sys = control.ss(-1, [[1, 1]], [[1]], [[0, 0]], inputs=["u:a", "w:b"], outputs=["y:c"])
    with pytest.raises(ConfigError, match="before"):
        PartitionedPlant.from_statespace(sys)


def test_file_roundtrip(tmp_path):
    p = catalog.generalized("sdof")
    f = tmp_path / "P.npz"
    save_plant(p, f, meta={"note": "x"})
    q = load_plant(f)
    for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"):
        np.testing.assert_array_equal(getattr(p, k), getattr(q, k))
    assert q.h2_w == p.h2_w and q.h2_z == p.h2_z and q.meta["note"] == "x"
    assert q.w[0] == "w.a_in.x"


@pytest.mark.skipif(not COMPLEIB.exists(), reason="COMPleib benchmark set not present")
def test_compleib_loads():
    files = sorted(COMPLEIB.glob("*.json"))
    assert files
    # against the file itself (MATLAB naming: B is B2, C is C2), not the loader's own shapes
    pairs = {"A": "A", "B1": "B1", "B2": "B", "C1": "C1", "C2": "C", "D11": "D11",
             "D12": "D12", "D21": "D21", "D22": "D22"}
    for f in files:
        p = PartitionedPlant.from_compleib_json(f)
        data = json.loads(f.read_text())
        assert (p.n, len(p.w), len(p.u), len(p.z), len(p.y)) == tuple(
            data[k] for k in ("nx", "nw", "nu", "nz", "ny"))
        for block, key in pairs.items():
            np.testing.assert_array_equal(getattr(p, block), np.array(data[key], float))
        assert p.meta["name"] == data["name"] == f.stem
