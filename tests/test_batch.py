"""Batch studies on a real Dask LocalCluster (2 worker processes): Monte Carlo and sweep.

One cluster for the module; each test that needs it runs its study on it (``client=`` or
``--scheduler``), the serial references run in this process (``n_workers=0``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import cloudpickle
import numpy as np
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from aris_ctl.app import pipeline, studies
from aris_ctl.app.cli import app
from aris_ctl.batch import engine
from aris_ctl.batch.montecarlo import MonteCarloStudy, clopper_pearson, lhs_design
from aris_ctl.batch.sweep import pareto_front

from .conftest import ROOT

MIM = str(ROOT / "configs" / "mim.yaml")
ARIS_CTL = [sys.executable, "-m", "aris_ctl"]
VOLATILE = ["seconds"]  # wall time of a point: the only column allowed to differ


@pytest.fixture(scope="module")
def client():
    c = engine.make_client(2, None)
    yield c
    engine.close_client(c)


@pytest.fixture(scope="module")
def mim_h2(tmp_path_factory):
    path = tmp_path_factory.mktemp("k") / "mim_h2.npz"
    pipeline.synthesize_and_save("h2", MIM, output=path)
    return str(path)


@pytest.fixture(scope="module")
def reference(client, mim_h2, tmp_path_factory):
    """An uninterrupted 8-sample Monte Carlo on the cluster."""
    out = tmp_path_factory.mktemp("mc_ref")
    summary = studies.montecarlo(MIM, mim_h2, out, 8, seed=7, client=client, chunk_size=3,
                                  progress=False)
    return out, summary


def _table(out):
    return engine.read_results(out).drop_columns(VOLATILE)


def test_montecarlo_on_cluster_equals_serial_to_the_bit(reference, mim_h2, tmp_path):
    out, summary = reference
    table = pq.read_table(out / "results.parquet")  # the dataset reads back as one table
    assert table.num_rows == 8 and table.schema.field("passed").type == "bool"
    assert summary["run"]["workers"] == 2 and summary["run"]["chunks"] == 3
    assert summary["errors"] == 0 and all(e is None for e in table.column("error").to_pylist())
    k = summary["passed"]
    assert summary["yield"] == k / 8 and summary["yield_ci95"] == list(clopper_pearson(k, 8))
    assert (out / "envelope.png").stat().st_size > 10_000
    assert json.loads((out / "summary.json").read_text())["study_key"] == summary["study_key"]
    # Same seed, serial in this process, other chunking: identical numbers, every column.
    serial = studies.montecarlo(MIM, mim_h2, tmp_path, 8, seed=7, workers=0, chunk_size=8,
                                 progress=False)
    assert serial["run"]["workers"] == 0
    assert _table(tmp_path).equals(_table(out))
    scales = np.array(engine.read_results(out).column("scale:umbilical_stiffness.all"))
    assert np.all((scales >= 0.5) & (scales <= 2.0)) and len(set(scales)) == 8


def test_resume_after_subset_and_after_a_kill(reference, client, mim_h2, tmp_path):
    ref, _ = reference
    # (1) a run of the first 4 samples, then the full 8: only the last 4 run.
    first = studies.montecarlo(MIM, mim_h2, tmp_path / "a", 4, seed=7, client=client,
                                chunk_size=2, progress=False)
    assert first["run"]["points"] == 4
    (tmp_path / "a" / "results.parquet" / ".part-half-written.parquet.tmp").write_bytes(b"xx")
    again = studies.montecarlo(MIM, mim_h2, tmp_path / "a", 8, seed=7, client=client,
                                chunk_size=2, progress=False)
    assert again["run"]["skipped"] == 4 and again["run"]["points"] == 4
    assert _table(tmp_path / "a").equals(_table(ref))
    # (2) a CLI run killed once some chunks are written, then rerun: the same table.
    out = tmp_path / "b"
    cmd = ARIS_CTL + ["montecarlo", MIM, "--controller", mim_h2, "--samples", "8", "--seed",
                      "7", "--chunk-size", "1", "--scheduler", client.scheduler.address,
                      "-o", str(out), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 60
    while time.time() < deadline and len(list(out.glob("results.parquet/part-*"))) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    parts = len(list(out.glob("results.parquet/part-*")))
    assert 2 <= parts < 8, "the kill should land mid-run"
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["run"]["skipped"] == parts
    assert _table(out).equals(_table(ref))


class FailingStudy(MonteCarloStudy):
    """Sample 2 raises (a stand-in for a point whose rebuild or check blows up)."""

    def run_point(self, index):
        if index == 2:
            raise FloatingPointError("injected failure")
        return super().run_point(index)


def test_a_failing_point_is_recorded_and_the_rest_finish(client, mim_h2, tmp_path):
    import sys as _sys

    from aris_ctl.batch.montecarlo import montecarlo_study
    from aris_ctl.config import load_config
    from aris_ctl.config.loader import read_yaml
    from aris_ctl.core.io import load_controller

    cloudpickle.register_pickle_by_value(_sys.modules[__name__])
    config = load_config(MIM)
    base = montecarlo_study(config, read_yaml(MIM)[0], load_controller(mim_h2)[0], 5, seed=1)
    study = FailingStudy(**{f: getattr(base, f) for f in base.__dataclass_fields__})
    stats = engine.run_study(study, tmp_path, client=client, chunk_size=2, progress=False)
    assert stats["points"] == 5
    rows = engine.read_results(tmp_path).to_pylist()
    assert [r["index"] for r in rows] == [0, 1, 2, 3, 4]
    bad = rows[2]
    assert "FloatingPointError: injected failure" in bad["error"] and bad["passed"] is False
    assert bad["scale:umbilical_stiffness.all"] is not None  # its inputs are still recorded
    good = [r for r in rows if r["index"] != 2]
    assert [r["error"] for r in good] == [None] * 4
    # sample 3 shares a chunk (and a part file) with the failed one: its metrics are all there
    assert all(r["stable"] is True and r["margin_db:isolation.x"] is not None for r in good)


def test_sweep_three_points_pareto_and_configs(client, tmp_path):
    grid = tmp_path / "grid.yaml"
    grid.write_text("grid:\n  design.performance.rattlespace.weight.gain: [3.0, 10.0, 30.0]\n")
    out = tmp_path / "sweep"
    r = CliRunner().invoke(app, ["sweep", MIM, "--grid", str(grid), "--method", "h2", "-o",
                                 str(out), "--scheduler", client.scheduler.address, "--json"])
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    table = engine.read_results(out)
    assert table.num_rows == 3 and summary["errors"] == 0
    assert table.column("param:design.performance.rattlespace.weight.gain").to_pylist() == [
        3.0, 10.0, 30.0]
    assert (out / "pareto.png").exists() and summary["non_dominated"]
    from aris_ctl.config import load_config

    for path in summary["files"]["pareto_configs"]:
        cfg = load_config(path)  # a written design is a valid config with its override
        i = int(path.split("point-")[1][:5])
        assert cfg.design["performance"]["rattlespace"]["weight"]["gain"] == [3.0, 10.0,
                                                                              30.0][i]
    assert grid.read_text().startswith("grid:")  # inputs untouched
    data = _manifest(out)
    assert data["set_kind"] == "sweep study"
    configs = {os.path.relpath(p, out) for p in summary["files"]["pareto_configs"]}
    assert configs and configs <= set(data["members"])
    # the config of a design the previous set named, not named now, goes with that set;
    # a file the user put there stays
    from aris_ctl.core.fileset import file_sha256

    old = out / "pareto" / "point-00009-h2.yaml"
    old.write_text("# from an earlier set\n")
    data["members"]["pareto/point-00009-h2.yaml"] = file_sha256(old)
    (out / "manifest.json").write_text(json.dumps(data))
    mine = out / "pareto" / "notes.yaml"
    mine.write_text("mine\n")
    r = CliRunner().invoke(app, ["sweep", MIM, "--grid", str(grid), "--method", "h2", "-o",
                                 str(out), "--workers", "0", "--json"])
    assert r.exit_code == 0, r.output
    assert not old.exists() and mine.read_text() == "mine\n"
    assert json.loads(r.stdout)["run"]["skipped"] == 3 and _manifest(out)


@pytest.mark.parametrize("key, expect", [
    ("design.performance.ratlespace.weight.gain", "design.performance has no 'ratlespace'"),
    ("design.performance.rattlespace.weight.gian", "design.performance.rattlespace.weight.gian"),
])
def test_bad_grid_key_exits_2_naming_it_before_any_work(tmp_path, key, expect):
    grid = tmp_path / "grid.yaml"
    grid.write_text(f"grid:\n  design.performance.rattlespace.weight.gain: [3.0]\n"
                    f"  {key}: [1.0, 2.0]\n")
    r = CliRunner().invoke(app, ["sweep", MIM, "--grid", str(grid), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.stderr.count("\n") == 1 and f"grid.{key}" in r.stderr and expect in r.stderr
    assert not (tmp_path / "o").exists()


def test_bad_value_and_bad_samples_exit_2(tmp_path, mim_h2):
    grid = tmp_path / "grid.yaml"
    grid.write_text("design.performance.rattlespace.weight.shape: [constant, wobbly]\n")
    r = CliRunner().invoke(app, ["sweep", MIM, "--grid", str(grid), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and "grid.design.performance.rattlespace.weight.shape" in r.stderr
    assert "'wobbly'" in r.stderr
    r = CliRunner().invoke(app, ["montecarlo", MIM, "--controller", mim_h2, "--samples", "0",
                                 "-o", str(tmp_path / "m")])
    assert r.exit_code == 2 and "--samples" in r.stderr


@pytest.mark.parametrize("text, key, expect", [
    ("grid:\n  flotor.mass: {low: 1 kg, high: 30 kg}\n", "grid.flotor.mass", "plain numbers"),
    ("methods: [h7]\ngrid:\n  flotor.mass: [10 kg]\n", "grid.yaml: methods", "'h7'"),
])
def test_grid_range_of_quantities_and_unknown_method_say_so(tmp_path, text, key, expect):
    """A range of quantities was refused as 'expected low < high'; a grid file's unknown
    method was said of 'method' (the CLI option's name)."""
    grid = tmp_path / "grid.yaml"
    grid.write_text(text)
    r = CliRunner().invoke(app, ["sweep", MIM, "--grid", str(grid), "--random", "2",
                                 "--workers", "0", "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1, r.output
    assert key in r.stderr and expect in r.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command, option, value", [
    ("montecarlo", "--samples", "100000000"), ("montecarlo", "--seed", "-5"),
    ("sweep", "--random", "1000000000"), ("sweep", "--seed", "-1")])
def test_study_size_and_seed_refused_before_any_work(tmp_path, mim_h2, command, option,
                                                     value):
    """--samples 1e8 and --random 1e9 hung in setting the study up; a negative seed ended in
    numpy's 'expected non-negative integer' as an internal error."""
    grid = tmp_path / "grid.yaml"
    grid.write_text("grid:\n  flotor.mass: {low: 10, high: 30}\n")
    args = (["montecarlo", MIM, "--controller", mim_h2] if command == "montecarlo" else
            ["sweep", MIM, "--grid", str(grid), "--random", "2"])
    r = CliRunner().invoke(app, [*args, option, value, "--workers", "0",
                                 "-o", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and r.stderr.startswith(f"aris-ctl: error: {option}:")
    assert not (tmp_path / "o").exists()


def test_montecarlo_refuses_a_controller_of_another_config(tmp_path):
    """An ARIS controller sampled on the MIM config ran (exit 0); check, report, robustness
    and simulate refuse it, and so does montecarlo now."""
    k = tmp_path / "K.npz"
    np.savez(k, A=np.zeros((0, 0)), B=np.zeros((0, 1)), C=np.zeros((1, 0)), D=np.zeros((1, 1)),
             input_names=np.array(["y.acc.x"]), output_names=np.array(["u.coil1"]),
             meta=np.array(json.dumps({"kind": "controller",
                                       "config_name": "aris-ispr-representative"})))
    r = CliRunner().invoke(app, ["montecarlo", MIM, "--controller", str(k), "--samples", "2",
                                 "--workers", "0", "-o", str(tmp_path / "o")])
    assert r.exit_code == 2 and "aris-ispr-representative" in r.stderr, r.output
    assert r.stderr.count("\n") == 1 and not (tmp_path / "o").exists()


def test_a_grid_product_beyond_the_limit_is_refused():
    from aris_ctl.batch.sweep import _points
    from aris_ctl.core.errors import ConfigError

    grid = {f"k{i}": list(range(10)) for i in range(6)}     # 1e6 x 2 methods
    with pytest.raises(ConfigError, match="got 2000000"):
        _points(grid, ["h2", "hinf"], None, 0)
    assert len(_points({"a": [1, 2], "b": [3]}, ["h2"], None, 0)) == 2


def test_lhs_is_stratified_and_statistics():
    u = lhs_design(10, 3, seed=4)
    assert np.array_equal(np.sort(np.floor(u * 10), axis=0), np.tile(np.arange(10.0), (3, 1)).T)
    assert np.array_equal(u, lhs_design(10, 3, seed=4))
    lo, hi = clopper_pearson(8, 10)
    assert abs(lo - 0.4439045) < 1e-6 and abs(hi - 0.9747893) < 1e-6  # tabulated
    assert clopper_pearson(0, 5)[0] == 0.0 and clopper_pearson(5, 5)[1] == 1.0
    front = pareto_front(np.array([1, 2, 3, 2, np.nan]), np.array([3, 1, 0, 2, 0]))
    assert front.tolist() == [True, True, True, False, False]


def test_workers_beyond_four_per_core_refused_before_any_process(mim_h2, tmp_path):
    """--workers 999 started 999 interpreters (~0.3 GB each) and the machine killed the
    run; now one line, exit 2, no folder. Within the range, no more processes start than
    there are points to run."""
    top = engine.max_local_workers()
    for bad in (-1, top + 1, 999):
        r = CliRunner().invoke(app, ["montecarlo", MIM, "--controller", mim_h2, "--samples",
                                     "2", "--workers", str(bad), "-o", str(tmp_path / "mc")])
        assert r.exit_code == 2, r.output
        line = r.stderr.strip()
        assert "--workers" in line and str(bad) in line and len(line.splitlines()) == 1
        assert not (tmp_path / "mc").exists()
    summary = studies.montecarlo(MIM, mim_h2, tmp_path / "ok", 1, seed=3, workers=top,
                                 progress=False)
    assert summary["run"]["workers"] == 1


def test_study_table_reads_whole_with_pyarrow_when_a_chunk_failed(tmp_path):
    """A part of failed rows has fewer columns and a text error where the others have nulls;
    pyarrow.parquet.read_table takes the first part's schema (it refused the cast, or dropped
    the metrics). After unify_parts every part has the union schema."""
    import pyarrow.parquet as pq

    from aris_ctl.batch.engine import unify_parts, write_part

    meta = {"study_key": "k"}
    write_part(tmp_path, [{"index": 0, "error": "AssumptionError: x", "passed": False}], meta)
    write_part(tmp_path, [{"index": 1, "error": None, "passed": True, "isolation_1hz_db": -41.5}],
               meta)
    unify_parts(tmp_path)
    table = pq.read_table(tmp_path / "results.parquet").sort_by("index")
    assert table.column("isolation_1hz_db").to_pylist() == [None, -41.5]
    assert table.column("error").to_pylist() == ["AssumptionError: x", None]


def test_an_unreadable_part_of_a_study_table_is_bad_input(tmp_path):
    from aris_ctl.batch.engine import read_results, write_part
    from aris_ctl.core.errors import ConfigError

    part = write_part(tmp_path, [{"index": 0, "error": None, "passed": True}], {"study_key": "k"})
    part.write_bytes(part.read_bytes()[:100])       # truncated
    with pytest.raises(ConfigError, match="not a readable part of a study table"):
        read_results(tmp_path)


def test_montecarlo_warns_for_a_controller_of_another_version_of_the_config(tmp_path):
    """As check does: the controller came from an edited copy of this config."""
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    from .conftest import ROOT

    k = tmp_path / "K.npz"
    r = CliRunner().invoke(app, ["synthesize", "h2", str(ROOT / "configs" / "mim.yaml"),
                                 "-o", str(k)])
    assert r.exit_code == 0, r.output
    edited = tmp_path / "mim.yaml"
    edited.write_text((ROOT / "configs" / "mim.yaml").read_text().replace(
        "sample_rate: 1000 Hz", "sample_rate: 2000 Hz"))
    r = CliRunner().invoke(app, ["montecarlo", str(edited), "--controller", str(k),
                                 "--samples", "2", "--workers", "0", "-o", str(tmp_path / "mc")])
    assert r.exit_code == 0, r.output
    assert "another version of 'mim-representative'" in r.stderr


# --------------------------------------------------------------------------- one set per study
def _manifest(out):
    from aris_ctl.core.fileset import file_sha256

    data = json.loads((out / "manifest.json").read_text())
    for name, digest in data["members"].items():   # every member as recorded
        assert file_sha256(out / name) == digest, name
    return data


def test_a_study_folder_is_one_published_set_with_its_table(reference, mim_h2, tmp_path,
                                                            monkeypatch):
    out, summary = reference
    data = _manifest(out)
    assert data["set_kind"] == "montecarlo study" and data["study_key"] == summary["study_key"]
    parts = {f"results.parquet/{p.name}" for p in engine.part_files(out)}
    assert len(parts) == 3 and parts <= set(data["members"])
    assert {"summary.json", "envelope.png", "pass_rates.png", "report.pdf"} <= set(
        data["members"])
    # a rerun of fewer samples says which rows it summarized, and the manifest too
    fewer = studies.montecarlo(MIM, mim_h2, out, 5, seed=7, workers=0, progress=False)
    assert fewer["run"]["points"] == 0 and fewer["samples"] == 5 and fewer["table_rows"] == 8
    assert _manifest(out)["summarized_rows"] == 5
    # a publication that fails leaves the previous set whole (nothing half-written)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    import aris_ctl.report.batch as batch_report

    def broken(figures):
        raise RuntimeError("injected: the PDF could not be drawn")

    monkeypatch.setattr(batch_report, "pdf_bytes", broken)
    with pytest.raises(RuntimeError, match="injected"):
        studies.montecarlo(MIM, mim_h2, out, 8, seed=7, workers=0, progress=False)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert not list(out.glob(".aris-*")), "staging left behind"
    assert json.loads((out / "summary.json").read_text())["samples"] == 5


def test_a_study_is_not_published_over_another_kind_of_set(mim_h2, tmp_path):
    folder = tmp_path / "png"
    folder.mkdir()
    (folder / "01_title.png").write_bytes(b"png")
    (folder / "manifest.json").write_text(json.dumps(
        {"kind": "aris-ctl file set", "set_kind": "report", "members": {}}))
    r = CliRunner().invoke(app, ["montecarlo", MIM, "--controller", mim_h2, "--samples", "2",
                                 "--workers", "0", "-o", str(folder)])
    assert r.exit_code == 2, r.output
    assert "another set" in r.output and "'report'" in r.output
    assert not (folder / "results.parquet").exists()   # refused before any work
