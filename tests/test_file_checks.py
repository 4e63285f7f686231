"""Model, plant and controller files on reading (aris_ctl/core/filecheck.py, core/io.py).

A malformed file is bad input: exit 2, one stderr line naming the file, the key and the value
(it was an internal error, a synthesis failure, or silently accepted). The files aris-ctl
writes all load. A file's size is bounded from its headers before decompression. ``export``
keeps its test vector finite and refuses a rate that keeps none of the controller's dynamics;
``check`` judges a discrete controller at any rate (it crashed at 0.001 Hz and dt = 1e6 s).
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
import zipfile

import control as ct
import numpy as np
import pytest
from typer.testing import CliRunner

from aris_ctl.app.cli import app

from .conftest import ROOT

MIM = ROOT / "configs" / "mim.yaml"


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def refused(args, key: str, code: int = 2) -> str:
    """Run the CLI: exit ``code``, one stderr line holding ``key``, no internal error."""
    r = cli(*args)
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == code, (r.exit_code, r.stderr, r.stdout[-500:])
    assert len(lines) == 1, r.stderr
    assert key in lines[0] and "internal error" not in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    """The MIM h2 controller and the plant file beside it, as synthesize writes them."""
    folder = tmp_path_factory.mktemp("designed")
    r = cli("synthesize", "h2", MIM, "-o", folder / "K.npz", "--json")
    assert r.exit_code == 0, r.output
    return folder / "K.npz", folder / "K.plant.npz"


def crafted(src, dst, meta=None, drop=(), **arrays):
    """``src`` with some arrays replaced, meta keys updated (``meta``) or removed (``drop``;
    ``"meta"`` drops the whole meta)."""
    data = dict(np.load(src))
    old = json.loads(str(data["meta"]))
    data.update(arrays)
    new = {k: v for k, v in {**old, **(meta or {})}.items() if k not in drop}
    data["meta"] = np.array(json.dumps(new))
    if "meta" in drop:
        del data["meta"]
    np.savez(dst, **data)
    return dst


# --------------------------------------------------------------------------- controllers
def _controller_cases(k):
    d = dict(np.load(k))
    return {
        "duplicate outputs": ({"output_names": np.array(["u.coil1"] * 8)}, {},
                              "signal names must be unique: 'u.coil1'"),
        "duplicate inputs": ({"input_names": np.array(["y.rel_pos.x"] * 9)}, {},
                             "signal names must be unique: 'y.rel_pos.x'"),
        "numeric names": ({"input_names": np.arange(9)}, {}, "signal names (text)"),
        "an input as output": ({"output_names": np.array(["y.a"] + list(d["output_names"][1:]))},
                           {}, "output_names[0]"),
        "colon spelling": ({"input_names": np.array(["y:rel_pos:x"]
                                                    + list(d["input_names"][1:]))},
                           {}, "'y.<name>'"),
        "huge A": ({"A": d["A"] * 1e300}, {}, "array A has entries up to"),
        "kind banana": ({}, {"kind": "banana"}, "meta.kind"),
        "kind list": ({}, {"kind": ["model"]}, "meta.kind"),
        "config_name null": ({}, {"config_name": None}, "meta.config_name"),
        "gamma text": ({}, {"method": "mixed", "gamma": "abc"}, "meta.gamma"),
        "design text": ({}, {"design": "garbage"}, "meta.design"),
    }


CONTROLLER_CASES = ["duplicate outputs", "duplicate inputs", "numeric names", "an input as output",
                    "colon spelling", "huge A", "kind banana", "kind list", "config_name null",
                    "gamma text", "design text"]


@pytest.mark.parametrize("command", ["inspect", "check", "export", "report --compare"])
@pytest.mark.parametrize("case", CONTROLLER_CASES)
def test_malformed_controller_is_bad_input(designed, tmp_path, case, command):
    """Each was an internal error (can't multiply systems, ControlDimension, matmul, truth
    value of an array, 'numpy.float64' has no 'replace', SVD did not converge, Unknown format
    code 'g') or was accepted with exit 0."""
    k, _ = designed
    arrays, meta, key = _controller_cases(k)[case]
    bad = crafted(k, tmp_path / "bad.npz", meta, **arrays)
    args = {"inspect": ["inspect", bad], "check": ["check", MIM, "--controller", bad],
            "export": ["export", bad, "--rate", 1000, "-o", tmp_path / "e"],
            "report --compare": ["report", MIM, "--controller", k, "--compare", bad,
                                 "-o", tmp_path / "r" / "r.pdf"]}[command]
    line = refused(args, key)
    assert "bad.npz" in line
    assert not (tmp_path / "e").exists() and not (tmp_path / "r").exists()


def test_controller_without_meta_or_kind_is_taken_by_its_signals(designed, tmp_path):
    """A file made by hand (np.savez, no meta) or without meta.kind is what its signal names
    can only be (y. -> u.: a controller); judged with a warning that it names no config (a
    MIM controller on ARIS then fails on its merits, exit 1, not silently). Names that say
    nothing are refused."""
    k, _ = designed
    none = crafted(k, tmp_path / "none.npz", drop=("meta",))
    r = cli("check", ROOT / "configs" / "aris.yaml", "--controller", none)
    assert r.exit_code == 1 and "names no config" in r.stderr, r.output
    nokind = crafted(k, tmp_path / "nokind.npz", drop=("kind", "versions"))
    r = cli("check", MIM, "--controller", nokind)   # config_name kept: no warning
    assert r.exit_code == 0 and r.stderr == "", r.output
    assert cli("inspect", nokind).exit_code == 0
    unclear = crafted(k, tmp_path / "unclear.npz", drop=("kind",), input_names=np.array(
        ["a.E.x"] + [str(n) for n in np.load(k)["input_names"][1:]]))
    refused(["inspect", unclear], "the signal names do not say it")


def test_report_refuses_a_mixed_controller_with_text_gamma(designed, tmp_path):
    k, _ = designed
    bad = crafted(k, tmp_path / "m.npz", {"method": "mixed", "gamma": "abc"})
    refused(["report", MIM, "--controller", bad, "-o", tmp_path / "r" / "r.pdf"], "meta.gamma")


# --------------------------------------------------------------------------- plants
def _renamed(names, old: str, new: str):
    return np.array([new + n[len(old):] if n.startswith(old) else n for n in names])


def _plant_cases(p):
    d = dict(np.load(p))
    return {
        "gamma text": ({}, {"gamma": "abc"}, (), "meta.gamma"),
        "gamma negative": ({}, {"gamma": -1}, (), "meta.gamma"),
        "gamma nan": ({}, {"gamma": float("nan")}, (), "meta.gamma"),
        "pole region": ({}, {"pole_region": {"min_damping": 5, "max_natural_frequency": -1}},
                        (), "meta.pole_region"),
        "tolerance text": ({}, {"hinf_tolerance": "x"}, (), "meta.hinf_tolerance"),
        "design text": ({}, {"design": "garbage"}, (), "meta.design"),
        "no u": ({"input_names": _renamed(d["input_names"], "u.", "w.u_")}, {}, (),
                 "no 'u.' signal"),
        "no y": ({"output_names": _renamed(d["output_names"], "y.", "z.y_")}, {}, (),
                 "no 'y.' signal"),
        "mu options": ({}, {"mu": {"iterations": 0}}, (), "meta.mu.iterations"),
        "mu structure": ({}, {"mu_structure": {"blocks": [[3, "real"]], "n_perf_z": 1,
                                               "n_perf_w": 1}}, (), "meta.mu_structure"),
    }


PLANT_CASES = ["gamma text", "gamma negative", "gamma nan", "pole region", "tolerance text",
               "design text", "no u", "no y", "mu options",
               "mu structure"]


@pytest.mark.parametrize("method", ["mixed", "hinf"])
@pytest.mark.parametrize("case", PLANT_CASES)
def test_malformed_plant_is_bad_input(designed, tmp_path, case, method):
    """gamma -1 / NaN, a pole region of damping 5 and a plant without u or y exited 3 (a
    synthesis failure: 'no stabilizing central controller near gamma = 6.0e+06'); gamma
    'abc' was an internal error; the rest was accepted."""
    _, p = designed
    arrays, meta, drop, key = _plant_cases(p)[case]
    bad = crafted(p, tmp_path / "P.npz", meta, drop, **arrays)
    args = ["synthesize", method, "--plant", bad, "-o", tmp_path / "k.npz"]
    line = refused(args + (["--solver", "youla"] if method == "mixed" else []), key)
    assert "P.npz" in line and not (tmp_path / "k.npz").exists()


def test_model_file_meta_and_names_are_checked(tmp_path):
    model = tmp_path / "M.npz"
    assert cli("build-model", MIM, "-o", model).exit_code == 0
    assert cli("inspect", model).exit_code == 0
    refused(["inspect", crafted(model, tmp_path / "a.npz", {"system": 5})], "meta.system")
    names = dict(np.load(model))["input_names"]
    refused(["inspect", crafted(model, tmp_path / "b.npz",
                                input_names=_renamed(names, "u.", "y."))], "input_names[0]")
    d = dict(np.load(model))
    refused(["inspect", crafted(model, tmp_path / "c.npz", dt=np.array(0.001))],
            "only a controller file is discrete")
    assert "dt" not in d


# --------------------------------------------------------------------------- what loads
def test_files_written_through_the_api_are_labelled_and_load(tmp_path):
    """save_controller without meta and PartitionedPlant.save wrote no kind: now labelled."""
    from aris_ctl import synthesize
    from aris_ctl.core.io import load_controller, save_controller
    from aris_ctl.design.plant import load_plant
    from aris_ctl.testing.catalog import generalized

    plant = generalized("sdof")
    plant.save(tmp_path / "P.npz")
    assert json.loads(str(np.load(tmp_path / "P.npz")["meta"]))["kind"] == "plant"
    assert load_plant(tmp_path / "P.npz").sizes == plant.sizes
    result = synthesize(plant, method="h2")
    save_controller(tmp_path / "K.npz", result)
    k, meta = load_controller(tmp_path / "K.npz")
    assert meta["kind"] == "controller" and k.ninputs == len(plant.y)


def test_an_older_api_controller_without_kind_loads(tmp_path):
    """Before every file was labelled, save_controller(path, result) wrote no kind; its
    ``versions`` names the aris-ctl that wrote it, and its signals are a controller's."""
    from aris_ctl import synthesize
    from aris_ctl.core.io import load_controller, save_controller
    from aris_ctl.testing.catalog import generalized

    save_controller(tmp_path / "K.npz", synthesize(generalized("sdof"), method="h2"))
    old = crafted(tmp_path / "K.npz", tmp_path / "old.npz", drop=("kind",))
    assert "kind" not in json.loads(str(np.load(old)["meta"]))
    assert load_controller(old)[1]["versions"]["aris-ctl"]
    assert cli("inspect", old).exit_code == 0


def test_a_few_hundred_state_controller_is_within_the_bounds(tmp_path):
    from aris_ctl.core.io import save_npz

    n = 400
    rng = np.random.default_rng(1)
    save_npz(tmp_path / "K.npz", {"kind": "controller"},
             A=-np.eye(n) + 0.01 * rng.standard_normal((n, n)), B=rng.standard_normal((n, 2)),
             C=rng.standard_normal((1, n)), D=np.zeros((1, 2)),
             input_names=np.array(["y.a", "y.b"]), output_names=np.array(["u.c"]))
    r = cli("inspect", tmp_path / "K.npz", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["n_states"] == n


# --------------------------------------------------------------------------- size bounds
def _zip_with(path, members: dict[str, bytes]):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return path


def _npy(array) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()


def test_declared_shapes_are_bounded_before_decompression(tmp_path):
    """A 196 KB archive of zeros (A 5000 x 5000) took 450 MB to inspect."""
    k = tmp_path / "big.npz"
    np.savez_compressed(k, A=np.zeros((5000, 5000)), B=np.zeros((5000, 1)),
                        C=np.zeros((1, 5000)), D=np.zeros((1, 1)),
                        input_names=np.array(["y.a"]), output_names=np.array(["u.a"]),
                        meta=np.array(json.dumps({"kind": "controller"})))
    assert k.stat().st_size < 300_000
    # the peak resident memory of a fresh process (VmHWM: ru_maxrss survives the exec)
    code = ("import re, sys; from typer.testing import CliRunner; "
            "from aris_ctl.app.cli import app; "
            "r = CliRunner().invoke(app, ['inspect', sys.argv[1]]); "
            "hwm = re.search(r'VmHWM:\\s+(\\d+)', open('/proc/self/status').read()).group(1); "
            "print(r.exit_code, hwm); print(r.stderr.strip())")
    out = subprocess.run([sys.executable, "-c", code, str(k)], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    rc, rss_kb = map(int, out[0].split())
    assert rc == 2 and "declares shape (5000, 5000)" in out[1], out
    assert rss_kb < 200_000, rss_kb   # the interpreter and numpy; 450 MB before
    # a header claiming 10^10 entries over a few bytes of data is refused, not allocated
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (100000, 100000)})
    lying = _zip_with(tmp_path / "lying.npz", {"A.npy": header.getvalue() + b"\0" * 64})
    refused(["inspect", lying], "declares shape (100000, 100000)")
    text = io.BytesIO()
    np.lib.format.write_array_header_1_0(text, {"descr": "<U20000000", "fortran_order": False,
                                                "shape": ()})
    refused(["inspect", _zip_with(tmp_path / "t.npz", {"meta.npy": text.getvalue()})],
            "array meta declares shape ()")


def test_members_that_are_not_arrays_and_too_many_members(tmp_path):
    """A non-npy member was returned as bytes (then an AttributeError on .dtype)."""
    odd = _zip_with(tmp_path / "odd.npz", {"A.npy": _npy(np.zeros((1, 1))),
                                           "notes.txt": b"hello"})
    refused(["inspect", odd], "is not a NumPy array")
    many = _zip_with(tmp_path / "many.npz", {f"x{i}.npy": _npy(np.zeros(1)) for i in range(65)})
    refused(["inspect", many], "holds 65 arrays")


# --------------------------------------------------------------------------- export
def _save_k(path, k, meta=None):
    from aris_ctl.core.io import save_npz
    from aris_ctl.core.signals import from_ct_list

    save_npz(path, {"kind": "controller", **(meta or {})}, A=k.A, B=k.B, C=k.C, D=k.D,
             input_names=from_ct_list(k.input_labels), output_names=from_ct_list(k.output_labels))
    return path


def test_export_of_a_static_gain(designed, tmp_path):
    """A 0-state controller (check_arrays allows it) was 'unexpected array size'."""
    k, _ = designed
    d = dict(np.load(k))
    static = crafted(k, tmp_path / "S.npz", A=np.zeros((0, 0)), B=np.zeros((0, 9)),
                     C=np.zeros((8, 0)), D=0.01 * np.ones((8, 9)))
    r = cli("export", static, "--rate", 1000, "-o", tmp_path / "e", "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    assert s["order"] == 0 and s["test_vector_samples"] == 1000
    rows = np.loadtxt(tmp_path / "e" / "test_vector.csv", delimiter=",", skiprows=1)
    assert rows.shape == (1000, 1 + 9 + 8) and np.isfinite(rows).all()
    assert np.allclose(rows[:, 10:], rows[:, 1:10] @ (0.01 * np.ones((8, 9))).T)
    assert cli("inspect", tmp_path / "e" / "K_d.npz").exit_code == 0
    assert len(d["input_names"]) == 9


def test_export_of_a_controller_too_ill_conditioned_to_reduce(designed, tmp_path):
    """A scaled by 1e50 (within the 1e100 bound, which check handles) made SLICOT fail to
    split off the stable part: SlycotArithmeticError, an internal error."""
    k, _ = designed
    bad = crafted(k, tmp_path / "B.npz", A=dict(np.load(k))["A"] * 1e50)
    refused(["export", bad, "--rate", 1000, "-o", tmp_path / "e"], "balanced truncation")
    assert not (tmp_path / "e").exists()


def test_export_of_an_unstable_controller(designed, tmp_path):
    """A += 1000 I: the set was published with 363 rows of nan/inf and six RuntimeWarnings.
    Without --config it is refused; with it the loop is judged and the vector is cut to the
    samples over which the controller's own response grows at most 1e6."""
    k, _ = designed
    d = dict(np.load(k))
    bad = crafted(k, tmp_path / "U.npz", A=d["A"] + 1000 * np.eye(len(d["A"])))
    refused(["export", bad, "--rate", 1000, "-o", tmp_path / "e"], "unstable on its own")
    assert not (tmp_path / "e").exists()
    r = cli("export", bad, "--rate", 1000, "--config", MIM, "-o", tmp_path / "e")
    assert r.exit_code == 1, r.output          # the check fails the loop
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "first 12 samples" in err[0] and "Warning" not in r.stderr, err
    rows = np.loadtxt(tmp_path / "e" / "test_vector.csv", delimiter=",", skiprows=1)
    assert rows.shape[0] == 12 and np.isfinite(rows).all()
    manifest = json.loads((tmp_path / "e" / "manifest.json").read_text())
    assert manifest["export"]["test_vector_samples"] == 12
    assert manifest["export"]["controller_max_abs_pole"] == pytest.approx(3.0, rel=1e-3)


def test_export_keeps_integrators_and_warns_of_a_rate_below_the_dynamics(designed, tmp_path):
    """An integrator (|z| = 1) exports with the whole test vector. At 0.001 Hz (Nyquist below
    every pole of the MIM design, which acts from 0.01 Hz up) export said nothing; without a
    config the loop cannot be judged, so it warns: the controller is flat below Nyquist."""
    pi = ct.ss([[0.0]], [[1.0]], [[2.0]], [[1.0]], inputs=["y:rel_pos:x"], outputs=["u:coil1"])
    k = _save_k(tmp_path / "PI.npz", pi)
    r = cli("export", k, "--rate", 1000, "-o", tmp_path / "e", "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    assert s["test_vector_samples"] == 1000 and s["warnings"] == []
    lag = ct.ss([[-2 * np.pi]], [[1.0]], [[1.0]], [[0.0]], inputs=["y:rel_pos:x"],
                outputs=["u:coil1"])     # a pole at 1 Hz
    k = _save_k(tmp_path / "L.npz", lag)
    r = cli("export", k, "--rate", 0.1, "-o", tmp_path / "e2")
    assert r.exit_code == 0 and r.stderr.count("\n") == 1, r.output
    assert "warning: the controller is flat below the Nyquist frequency 0.05 Hz" in r.stderr
    assert "slowest pole at 1 Hz" in r.stderr
    r = cli("export", k, "--rate", 2.5, "-o", tmp_path / "e3")
    assert r.exit_code == 0 and r.stderr == "", r.output
    r = cli("export", designed[0], "--rate", 0.001, "-o", tmp_path / "e4")
    assert r.exit_code == 0 and "flat below the Nyquist frequency 0.0005 Hz" in r.stderr


def test_vector_samples_of_unstable_and_marginal_controllers():
    from aris_ctl.digital.export import test_vector, vector_samples

    grow = ct.ss([[3.0]], [[1.0]], [[1.0]], [[0.0]], 1e-3)
    assert vector_samples(grow) == 12          # 3^12 = 5.3e5 <= 1e6 < 3^13
    assert vector_samples(ct.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]], 1e-3)) == 1000
    y, u = test_vector(grow)
    assert len(u) == 12 and np.isfinite(u).all()


# --------------------------------------------------------------------------- check
def test_check_judges_a_controller_sampled_far_too_slowly(designed, tmp_path):
    """Exported at 0.001 Hz (Nyquist below every requirement): 'argmax of an empty
    sequence', then a singular solve in the scenario runs; now judged: FAIL, exit 1."""
    from aris_ctl.core.io import load_controller
    from aris_ctl.digital.discretize import discretize
    from aris_ctl.digital.export import npz_bytes

    k, _ = designed
    kd = discretize(load_controller(k)[0], 0.001)
    (tmp_path / "K_d.npz").write_bytes(npz_bytes(kd, {"kind": "controller", "discrete": True,
                                                          "config_name": "mim-representative"}))
    r = cli("check", MIM, "--discrete", tmp_path / "K_d.npz")
    assert r.exit_code == 1 and "internal error" not in r.output, r.output
    assert "FAIL" in r.stdout and r.stderr == ""


def test_check_judges_a_sample_time_of_a_million_seconds(designed, tmp_path):
    """dt = 1e6 s: 'Number of samples, -129' (the margin grid started at 1e-5 Hz)."""
    k, _ = designed
    bad = crafted(k, tmp_path / "dt.npz", dt=np.array(1e6))
    r = cli("check", MIM, "--controller", bad)
    assert r.exit_code == 1 and "FAIL stability" in r.stdout, r.output
    assert r.stderr == ""


def test_discrete_loop_grid_below_a_tiny_nyquist():
    from aris_ctl.analysis.robust_margins import loop_grid

    g = loop_grid(ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 1e6), 100)
    assert g.size > 100 and g[-1] < 0.5e-6 and g[0] == pytest.approx(5e-12, rel=1e-6)
    g = loop_grid(ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 1e-3), 100)
    assert g[0] == pytest.approx(1e-5)        # unchanged at ordinary rates


def test_response_from_rest_matches_the_closed_form():
    """The recursion used when (lam I - F) is singular equals the closed form elsewhere:
    z_k = Z xi_k + F^k (0 - Z xi_0), Z = (lam I - F)^-1 G."""
    from aris_ctl.analysis.sampled_time import _from_rest

    rng = np.random.default_rng(3)
    f = 0.3 * rng.standard_normal((4, 4))
    g = rng.standard_normal(4).astype(complex)
    lam, coef, ks = 0.9 * np.exp(0.2j), 1.5 - 0.5j, np.array([0, 1, 2, 5, 9])
    zp = np.linalg.solve(lam * np.eye(4) - f, g)
    want = np.array([zp * coef * lam**k - np.linalg.matrix_power(f, k) @ zp * coef
                     for k in ks])
    assert np.allclose(_from_rest(f, g, coef, lam, ks), want)
