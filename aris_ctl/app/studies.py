"""The study commands' pipelines: ``robustness``, ``export``, ``montecarlo``, ``sweep``,
``tradeoff`` (each returns its summary; the CLI prints it)."""

from __future__ import annotations

import math
from pathlib import Path

from ..core.errors import ConfigError, SynthesisError
from ..models import build_model_with_info
from .pipeline import (
    check_controller_config,
    config_hash_warning,
    load,
    load_controller_for,
    one_source,
)


def robustness(config_path, controller_path, out_dir=None, performance: bool = True) -> dict:
    """``robustness``: mu analysis of the loop over the config's ``uncertainty:`` section.

    With ``performance``, the worst-case transmissibility of every isolation axis at 0.01, 0.1, 1
    and 10 Hz against the isolation requirement (robust performance) too. With ``out_dir``:
    ``robustness.json`` and ``mu.png`` published there as one set
    (``robustness.manifest.json``).
    """
    import json

    from ..analysis.robustness import robust_stability
    from ..config import config_meta
    from ..config.sections.uncertainty import parse_uncertainty
    from ..core.fileset import check_outputs, publish_set
    from ..design.uncertainty import uncertain_model

    out = Path(out_dir) if out_dir is not None else None
    targets = [out / "robustness.json", out / "mu.png"] if out is not None else []
    inputs = [("CONFIG", config_path), ("--controller", controller_path)]
    manifest = out / "robustness.manifest.json" if out is not None else None
    check_outputs(files=[("-o", t) for t in targets], folders=[("-o", out)], inputs=inputs,
                  sets=[("-o", manifest, "robustness")] if out is not None else ())
    config = load(config_path)   # the uncertain model rebuilds the model itself
    controller = load_controller_for(config, controller_path)
    spec = parse_uncertainty(config)
    if spec is None:
        raise ConfigError("uncertainty", f"{config_path} has no uncertainty: section "
                          "(the ranges to analyse)")
    um = uncertain_model(config, spec)
    result = robust_stability(um, controller, config)
    summary = {"config": config.name, "source": spec.source,
               "blocks": [{"name": n, "size": s, "kind": k} for n, s, k in um.blocks],
               "robust_stability": result.to_dict(), "passed": result.robustly_stable}
    if performance and result.robustly_stable:
        from ..analysis.robustness import robust_isolation, robust_performance_summary
        from ..config.sections.requirements import parse_requirements

        cases = robust_isolation(um, controller, parse_requirements(config).isolation)
        summary["robust_performance"] = robust_performance_summary(cases)
        summary["passed"] = summary["passed"] and summary["robust_performance"]["passed"]
    if out is not None:
        from ..report.robustplot import mu_figure

        summary["files"] = [str(t) for t in targets]
        info = {"config_name": config.name, "config_sha256": config_meta(config)["sha256"]}
        with publish_set(targets, manifest, info, "robustness", inputs) as files:
            with open(files.stage(targets[0]), "w") as handle:
                json.dump(summary, handle, indent=2, default=float)
            mu_figure(result, config.name).savefig(files.stage(targets[1]), format="png",
                                                    dpi=110)
    return summary


def export(controller_path, out_dir, rate=None, order=None, method=None, prewarp=None,
           config_path=None):
    """``export``: reduce, discretize, (check), write the flight file set; return a summary.

    Nothing is written when the inputs are bad or ``--order auto`` finds no passing order.
    No file of the set may be an input (the folder may hold them under other names).
    """
    import hashlib

    from ..core.io import load_controller_file, named_statespace
    from ..digital.discretize import check_rate
    from ..digital.export import check_targets, file_set, precision_report, publish
    from ..digital.flight import flight_controller, parse_order
    from ..digital.sections import controller_sections

    inputs = [("CONTROLLER", controller_path), ("--config", config_path)]
    check_targets(out_dir, inputs)
    order = parse_order(order)
    data = load_controller_file(controller_path, "CONTROLLER")
    k = named_statespace(data, "controller")
    if k.isdtime(strict=True):
        raise ConfigError("controller", f"{controller_path} is already discrete (dt = "
                          f"{k.dt:g} s); export a continuous controller")
    config = model = None
    spec = None
    if config_path is not None:
        from ..config.sections.controller import parse_controller

        config = load(config_path)
        check_controller_config(data["meta"], config, controller_path, "--config")
        model = build_model_with_info(config)[0]
        spec = parse_controller(config)
    if rate is None and spec is None:
        raise ConfigError("--rate", "required (or give --config for controller.sample_rate)")
    rate = check_rate(rate) if rate is not None else spec.sample_rate_hz
    if spec is not None:   # the delay line of the loop check judges, refused before any work
        from ..analysis.sampled import checked_delay_samples

        delay = spec.computational_delay if spec.computational_delay is not None else 1 / rate
        checked_delay_samples(delay, 1 / rate, "--rate")
    method = method or (spec.discretization if spec else "tustin")
    if prewarp is None and spec is not None and method == "tustin":
        prewarp = spec.prewarp_hz
    fc = flight_controller(k, rate, order, method, prewarp, config, model)
    if order == "auto" and not fc.check.ok:
        return _export_summary(fc, controller_path, config, None, {}, written=False)
    sections = controller_sections(fc.discrete)
    precision = precision_report(fc.discrete, sections)
    if model is not None:
        precision.update(_float_loop(model, fc, spec))
    src = open(controller_path, "rb").read()
    meta = {**{kk: v for kk, v in (data.get("meta") or {}).items()
               if kk in ("method", "config_name", "config_sha256", "design")},
            "kind": "controller", "discrete": True,
            "source_file": str(controller_path),
            "source_sha256": hashlib.sha256(src).hexdigest()}
    summary = _export_summary(fc, controller_path, config, precision, meta, written=True)
    meta["export"] = summary
    files = publish(out_dir, file_set(fc.discrete, sections, meta,
                                      f"{Path(controller_path).name} at {rate:g} Hz"),
                    inputs=inputs)
    summary["files"] = files
    return summary


def _float_loop(model, fc, spec) -> dict:
    """Stability of the sampled loop with single-precision state-space coefficients."""
    from ..analysis.sampled_loop import sampled_loop
    from ..digital.export import rounded

    amp = spec.amplifier_bandwidth / (2 * math.pi) if spec.amplifier_bandwidth else None
    delay = spec.computational_delay if spec.computational_delay is not None else fc.discrete.dt
    from ..analysis.check import anti_alias_of

    zmax = sampled_loop(model, rounded(fc.discrete), delay, amp,
                        anti_alias_of(spec)).max_abs_pole()
    return {"float_loop_max_abs_pole": zmax, "float_loop_stable": bool(zmax < 1.0)}


def _export_summary(fc, controller_path, config, precision, meta, written) -> dict:
    from ..digital.export import vector_samples
    from ..digital.flight import max_abs_pole

    red = fc.reduction
    out = {"source": str(controller_path), "rate_hz": fc.rate_hz, "method": fc.method,
           "prewarp_hz": fc.prewarp_hz, "order": red.order, "full_order": red.full_order,
           "unstable_states_kept": red.unstable_states,
           "hankel_singular_values": [float(v) for v in red.hsv],
           "error_bound_inf": red.bound, "error_inf": red.error_inf,
           "error_peak_hz": red.error_hz, "controller_norm_inf": red.norm_inf,
           "orders_searched": [[int(o), bool(p)] for o, p in fc.searched],
           # an unstable controller (judged with --config) has a shorter test vector
           "controller_max_abs_pole": max_abs_pole(fc.discrete),
           "test_vector_samples": vector_samples(fc.discrete),
           "warnings": fc.warnings + _vector_warning(fc.discrete), "written": written}
    if config is not None:
        out["config"] = config.name
        out["isolation_lost_db"] = {f"{f:g} Hz": v for f, v in fc.isolation_lost_db.items()}
        out["check_passed"] = bool(fc.check.ok)
        out["check_failures"] = fc.check.failure_lines()
    if precision is not None:
        out["precision"] = precision
    return out


def _vector_warning(kd) -> list[str]:
    """The one-line warning of a test vector cut short (an unstable controller)."""
    from ..digital.export import VECTOR_GROWTH, VECTOR_ROWS, vector_samples
    from ..digital.flight import max_abs_pole

    rows = vector_samples(kd)
    if rows == VECTOR_ROWS:
        return []
    return [f"the discrete controller is unstable on its own (max |z| = {max_abs_pole(kd):.6g}):"
            f" the test vector holds its first {rows} samples (its free response grows by at "
            f"most {VECTOR_GROWTH:g} over them)"]


# --------------------------------------------------------------------------- batch studies
def _png_bytes(fig, dpi: int = 110) -> bytes:
    import io as _io

    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


STUDY_MANIFEST = "manifest.json"
MONTECARLO_FILES = ("envelope.png", "pass_rates.png", "report.pdf", "summary.json")
SWEEP_FILES = ("pareto.png", "report.pdf", "summary.json")   # + pareto/point-NNNNN-<m>.yaml


def _check_study_outputs(out_dir, names, inputs, kind: str, folders=()) -> Path:
    """The output folder, once none of the files a study writes there (``names``; its table
    folder and ``folders`` inside it) is an input and each can be written, and its manifest
    is not another kind of set's; before any work."""
    from ..batch.engine import table_dir
    from ..core.fileset import check_outputs

    out = Path(out_dir)
    check_outputs(files=[("-o", out / name) for name in names],
                  folders=[("-o", out), ("-o", table_dir(out)),
                           *[("-o", out / name) for name in folders]], inputs=inputs,
                  sets=[("-o", out / STUDY_MANIFEST, kind)])
    return out


def _publish_study(out: Path, kind: str, contents: dict, info: dict, inputs) -> None:
    """Publish a study's figures, report, configs and summary (``contents``: path -> bytes
    or text) as one set with the table's part files recorded in it (``DIR/manifest.json``):
    a reader sees the summary together with the table it was made from, and a rerun's
    set replaces the previous one whole (a design no longer non-dominated loses its config).
    The part files themselves stay where the run streamed them (the resumable table)."""
    from ..batch.engine import part_files
    from ..core.fileset import publish_set

    with publish_set(list(contents), out / STUDY_MANIFEST, info, kind, inputs,
                     recorded=part_files(out)) as files:
        for path, data in contents.items():
            mode = "w" if isinstance(data, str) else "wb"
            with open(files.stage(path), mode) as handle:
                handle.write(data)


def _json_text(data) -> str:
    import json

    return json.dumps(data, indent=2, default=float) + "\n"


def _check_study_key(out, key: str) -> None:
    """Refuse an output folder whose table holds rows of another study (a rerun of this
    one resumes it)."""
    from ..batch.engine import read_results, table_dir

    table = read_results(out)
    if table is not None:
        other = set(table.column("study_key").to_pylist()) - {key}
        if other:
            raise ConfigError("-o", f"{table_dir(out)} holds the results of another study "
                              "(different config, controller, seed, sampling or grid); "
                              "give a new folder", str(out))


def _check_pareto_names(out: Path, study, inputs) -> None:
    """Refuse an input at the name of a non-dominated design's config (``pareto/``): which
    points those are is known at the end, the names each point may take are known now."""
    import re

    from ..core.fileset import refuse_input

    folder = (out / "pareto").resolve()
    for label, path in inputs:
        p = Path(path) if path is not None else None
        found = re.fullmatch(r"point-(\d{5,})-.+\.yaml", p.name) if p else None
        if found and p.resolve().parent == folder:
            k = int(found.group(1))
            if k < len(study.points) and p.name == f"point-{k:05d}-{study.points[k][0]}.yaml":
                refuse_input("-o", out / "pareto" / p.name, [(label, p)])


def montecarlo(config_path, controller_path, out_dir, samples: int, seed: int = 0,
               lhs: bool = False, workers: int = 2, scheduler: str | None = None,
               checks: str = "light", chunk_size: int | None = None, progress: bool = True,
               client=None) -> dict:
    """``montecarlo``: sample the uncertainty section, run, plot the envelope, write summary.

    Returns the summary dict (also ``DIR/summary.json``); the table is ``DIR/results.parquet``,
    the envelope ``DIR/envelope.png``; the figures, report and summary are one set with the
    table's parts recorded (``DIR/manifest.json``, :func:`_publish_study`).
    """
    import numpy as np

    from ..batch.engine import read_results, run_study
    from ..batch.metrics import envelope_grid
    from ..batch.montecarlo import montecarlo_study, summarize
    from ..config.loader import read_yaml
    from ..config.sections.requirements import parse_requirements
    from ..core.io import load_controller
    from ..report.batch import envelope_figure, pass_rate_figure, pdf_bytes

    inputs = [("CONFIG", config_path), ("--controller", controller_path)]
    out = _check_study_outputs(out_dir, MONTECARLO_FILES, inputs, "montecarlo study")
    config = load(config_path)
    raw, _ = read_yaml(config_path)
    controller, meta = load_controller(controller_path)
    check_controller_config(meta, config, controller_path, "--controller")
    stale = config_hash_warning(config, {"meta": meta}, controller_path)   # as check says it
    study = montecarlo_study(config, raw, controller, samples, seed, lhs, checks)
    _check_study_key(out, study.key)
    stats = run_study(study, out, workers, scheduler, chunk_size, progress, client,
                      meta={"config_sha256": study.sha256})
    table = read_results(out, study.key)
    rows_in_table = table.num_rows   # a run of more samples before leaves its rows (resume)
    table = table.filter(np.asarray(table.column("index").to_pylist()) < samples)
    summary = summarize(table, study, stats)
    summary["table_rows"] = rows_in_table
    summary["warnings"] = [stale] if stale else []
    f = envelope_grid(config)
    curves = {}
    for col in table.column_names:
        if col.startswith("T_db:"):
            good = [v for v in table.column(col).to_pylist() if v is not None]
            curves[col.removeprefix("T_db:")] = np.array(good).reshape(len(good), len(f))
    iso = parse_requirements(config).isolation
    title = (f"{config.name}: transmissibility over {table.num_rows} uncertain models\n"
             f"{summary['yield_text']}")
    fig = envelope_figure(f, curves, iso.limit_db(f) if iso.enabled else None, title)
    rates = pass_rate_figure(summary, f"{config.name}: requirements over the samples")
    summary["files"] = {"table": str(out / "results.parquet"),
                        "envelope": str(out / "envelope.png"),
                        "pass_rates": str(out / "pass_rates.png"),
                        "report": str(out / "report.pdf"),
                        "summary": str(out / "summary.json"),
                        "manifest": str(out / STUDY_MANIFEST)}
    contents = {out / "envelope.png": _png_bytes(fig), out / "pass_rates.png": _png_bytes(rates),
                out / "report.pdf": pdf_bytes([fig, rates]),
                out / "summary.json": _json_text(summary)}
    _publish_study(out, "montecarlo study", contents, _study_info(study, table.num_rows),
                   inputs)
    return summary


def _study_info(study, summarized: int) -> dict:
    """What a study's manifest records beside its members."""
    return {"study_key": study.key, "config_sha256": study.sha256,
            "summarized_rows": summarized,
            "table_note": "rows with index < summarized_rows of the study key are the ones "
                          "summarized; a longer run before may have left more (resume)"}


def sweep(config_path, grid_path, out_dir, method: str | None = None,
          n_random: int | None = None, seed: int = 0, workers: int = 2,
          scheduler: str | None = None, checks: str = "light", chunk_size: int | None = None,
          progress: bool = True, client=None) -> dict:
    """``sweep``: synthesize and check every grid point; Pareto plot and non-dominated configs.

    Every path and value of the grid is validated before any point runs.
    """
    import numpy as np

    from ..batch.engine import read_results, run_study, to_numpy
    from ..batch.sweep import pareto_configs, pareto_front, sweep_study
    from ..report.batch import pareto_figure, pdf_bytes

    inputs = [("CONFIG", config_path), ("--grid", grid_path)]
    out = _check_study_outputs(out_dir, SWEEP_FILES, inputs, "sweep study", ["pareto"])
    study = sweep_study(config_path, grid_path, method, n_random, seed, checks)
    _check_pareto_names(out, study, inputs)
    _check_study_key(out, study.key)
    stats = run_study(study, out, workers, scheduler, chunk_size, progress, client,
                      meta={"config_sha256": study.sha256})
    table = read_results(out, study.key)
    x, y = to_numpy(table, "isolation_1hz_db"), to_numpy(table, "rattlespace_3sigma_m")
    ok = np.array([e is None for e in table.column("error").to_pylist()])
    passed = np.array(table.column("passed").to_pylist(), bool)
    front = pareto_front(np.where(ok, x, np.nan), np.where(ok, y, np.nan))
    front_ok = pareto_front(np.where(passed, x, np.nan), np.where(passed, y, np.nan))
    index = table.column("index").to_pylist()
    fig = pareto_figure(x, y, front, passed, index,
                        f"{Path(config_path).name}: {len(index)} designs, "
                        f"{int(front.sum())} non-dominated, {int(front_ok.sum())} among "
                        f"those passing the {study.checks} gate", front_ok)
    configs = pareto_configs(study, table, front | front_ok, out)
    files = {"table": str(out / "results.parquet"), "pareto_plot": str(out / "pareto.png"),
             "report": str(out / "report.pdf"), "pareto_configs": [str(p) for p in configs],
             "summary": str(out / "summary.json"), "manifest": str(out / STUDY_MANIFEST)}
    rows = table.to_pylist()

    def entries(mask):
        return [{"index": index[i], "method": rows[i]["method"],
                 "isolation_1hz_db": float(x[i]), "rattlespace_3sigma_m": float(y[i]),
                 "passed": bool(passed[i]), "overrides": study.points[index[i]][1]}
                for i in np.flatnonzero(mask)]

    summary = {"config": str(config_path), "grid": str(grid_path), "study_key": study.key,
               "points": len(rows), "checks": study.checks, "passed": int(passed.sum()),
               "errors": int((~ok).sum()),
               "first_errors": [f"point {r['index']}: {r['error']}" for r in rows
                                if r["error"]][:5],
               "pareto_axes": ["isolation_1hz_db (worst axis |T(1 Hz)|, dB)",
                               "rattlespace_3sigma_m (worst axis, m)"],
               "non_dominated": entries(front),
               "non_dominated_meeting_requirements": entries(front_ok),
               "run": stats, "files": files}
    contents = {out / "pareto.png": _png_bytes(fig), out / "report.pdf": pdf_bytes([fig]),
                **configs, out / "summary.json": _json_text(summary)}
    _publish_study(out, "sweep study", contents, _study_info(study, len(rows)), inputs)
    return summary


def tradeoff(config_path=None, plant_path=None, output=None, gammas=None, points: int = 10,
             youla_options: dict | None = None):
    """``tradeoff``: the mixed design plant (config or plant file) -> curve CSV + PNG +
    manifest, published as one set (``youla_options``: per-point Youla options, e.g.
    ``order``, ``time_budget``). The outputs are checked before the sweep starts."""
    from ..config import config_meta
    from ..config.sections.design import parse_design
    from ..core.fileset import check_outputs, file_sha256
    from ..design.plant import load_plant
    from ..synthesis import tradeoff as tr
    from ..synthesis.problem import design_plant
    from .curves import curve_files, write_curve

    one_source(config_path, plant_path)
    csv_path, png, manifest = curve_files(output)
    inputs = [("CONFIG", config_path), ("--plant", plant_path)]
    check_outputs(files=[("-o", csv_path), ("-o (its figure)", png),
                         ("-o (its manifest)", manifest)], inputs=inputs,
                  sets=[("-o", manifest, "tradeoff curve")])
    if plant_path is not None:
        plant = load_plant(plant_path)
        source = {"plant_file": str(plant_path), "plant_sha256": file_sha256(plant_path)}
    else:
        config = load(config_path)
        spec = parse_design(getattr(config, "design", None))
        plant = design_plant("mixed", config, build_model_with_info(config)[0], spec)
        source = {"config_name": config.name, "config_sha256": config_meta(config)["sha256"]}
    rows, info = tr.tradeoff_curve(plant, gammas=gammas, points=points,
                                   youla_options=youla_options)
    if not info["verified_points"]:   # a curve of failures would replace a good one
        reasons = "; ".join(f"{r['gamma']:.6g}: {r['youla_status']}" for r in rows)
        raise SynthesisError(f"tradeoff: no point of the curve was verified ({reasons[:300]}); "
                             "nothing written")
    write_curve(csv_path, rows, info, source, inputs)
    return rows, {**info, "csv": str(csv_path), "png": str(png)}
