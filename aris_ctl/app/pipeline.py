"""One function per CLI command: config -> models -> design -> synthesis -> analysis -> report.

The CLI only parses arguments, calls one of these and prints what they return.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

from ..config import load_config
from ..core.errors import ConfigError
from ..core.signals import from_ct_list
from ..core.summary import summary_of
from ..models import build_model_with_info
from ..models.summary import model_meta, save_model

_last = {}


def last_config():
    """The config loaded by the last pipeline call (for printing its warnings)."""
    return _last.get("config")


def load(path: str | Path):
    config = load_config(path)
    _last["config"] = config
    return config


def build_and_save_model(config_path, output=None, states=None):
    """``build-model``: load, build, optionally save; return (NamedMatrices, summary dict).

    The model is :class:`~aris_ctl.models.statespace.NamedMatrices` (``.to_control()`` gives
    the StateSpace): this command never imports python-control.
    """
    from ..core.fileset import check_outputs, expect_suffix

    check_outputs(files=[("-o", output)], inputs=[("CONFIG", config_path)])
    expect_suffix("-o", output, ".npz", "the model is written as a NumPy .npz archive")
    config = load(config_path)
    sys, info = build_model_with_info(config, states, matrices_only=True)
    if output is not None:
        save_model(output, sys, model_meta(config, info))
    summary = summary_of(sys.A, from_ct_list(sys.state_labels), from_ct_list(sys.input_labels),
                         from_ct_list(sys.output_labels))
    return sys, {"name": config.name, **summary, "actuation": info.actuation}


def _controller_path_meta(config, method: str, plant_file: str | None) -> dict:
    from ..config import config_meta

    meta = {"kind": "controller", "method": method}
    if config is not None:
        meta.update(config_name=config.name, config_sha256=config_meta(config)["sha256"])
        if config.design:
            meta["design"] = config.design  # the weights, shown in the report's design summary
    if plant_file:
        meta["plant_file"] = str(plant_file)
    return meta


def plant_path_for(controller_path) -> Path:
    """``K.npz`` -> ``K.plant.npz`` (the generalized plant written next to a controller)."""
    p = Path(controller_path)
    return p.with_name(p.stem + ".plant.npz")


def one_source(config_path, plant_path) -> None:
    """A command of a config or a plant file gets exactly one of them.

    Raises
    ------
    ConfigError
        Saying which way it is wrong: neither given, or both.
    """
    if config_path is None and plant_path is None:
        raise ConfigError("", "give a CONFIG or --plant P.npz (neither was given)")
    if config_path is not None and plant_path is not None:
        raise ConfigError("", "give a CONFIG or --plant P.npz, not both")


def synthesize_and_save(method: str, config_path=None, plant_path=None, output=None,
                        **options):
    """``synthesize``: config or plant file -> controller file (+ plant file); return result.

    Nothing is written unless the synthesis succeeds with a stable closed loop (or
    ``allow_unstable``).
    """
    from ..core.fileset import check_outputs, expect_suffix, manifest_path_for

    one_source(config_path, plant_path)
    if output is not None:
        plant_file = [("-o (its plant file)", plant_path_for(output))] if config_path else []
        check_outputs(files=[("-o", output), *plant_file,
                             ("-o (its manifest)", manifest_path_for(output))],
                      inputs=[("CONFIG", config_path), ("--plant", plant_path)],
                      sets=[("-o", manifest_path_for(output), "controller")])
        expect_suffix("-o", output, ".npz", "the controller is written as a NumPy .npz "
                      "archive")
    options = {k: v for k, v in options.items() if v is not None}
    with _named_as_options(options):
        result, plant, config = _synthesize(method, config_path, plant_path, options)
    if output is not None:
        _publish_controller(output, result, plant if config is not None else None, config,
                            method, plant_path, config_path)
    return result


@contextmanager
def _named_as_options(options: dict):
    """A refusal of one of the command's options names it as typed (``--gamma``, not the
    API keyword ``gamma``), without the API's list of keywords the CLI does not have."""
    try:
        yield
    except ConfigError as err:
        if err.path not in options:
            raise
        flag = "--" + err.path.replace("_", "-")
        raise ConfigError(flag, err.message.split("; expected one of")[0].replace(
            f"option {err.path!r}", flag), err.value) from None


def _synthesize(method, config_path, plant_path, options):
    """(result, design plant, config or None) of ``synthesize`` from a config or a plant."""
    from ..design.plant import load_plant
    from ..synthesis import synthesize
    from ..synthesis.problem import synthesize_from_config

    config = None
    if plant_path is not None:
        if method == "mu" and options.pop("solver", "dk") == "dgq":
            raise ConfigError("--solver", "dgq starts from a config's mixed design, "
                              "uncertainty and isolation requirement: give the CONFIG", "dgq")
        plant = load_plant(plant_path)
        result = synthesize(plant, method=method, **options)
    else:
        config = load(config_path)
        model = build_model_with_info(config)[0]
        result, plant = synthesize_from_config(method, config, model, **options)
        result.info["verdict"] = _verdict(config, model, result.controller)
    return result, plant, config


def _publish_controller(output, result, plant, config, method, plant_path,
                        config_path=None) -> None:
    """K.npz (and K.plant.npz) as one set with ``K.manifest.json``: both or neither."""
    from ..config import config_meta
    from ..core.fileset import manifest_path_for, publish_set
    from ..core.io import save_controller
    from ..design.plant import save_plant

    output = Path(output)
    targets = [output] + ([plant_path_for(output)] if plant is not None else [])
    info = {"method": method}
    if config is not None:
        info.update(config_name=config.name, config_sha256=config_meta(config)["sha256"])
    # the --plant read is never removed, though the old set of this name may list it
    inputs = [("CONFIG", config_path), ("--plant", plant_path)]
    with publish_set(targets, manifest_path_for(output), info, "controller", inputs) as files:
        if plant is not None:
            save_plant(plant, files.stage(targets[1]),
                       meta={**_controller_path_meta(config, method, None), "kind": "plant"})
        save_controller(files.stage(output), result, meta=_controller_path_meta(
            config, method, targets[1] if plant is not None else plant_path))


def _verdict(config, model, controller) -> dict:
    """The config's requirements judged on a new controller (what ``check`` would say)."""
    from ..analysis.check import run_check

    result = run_check(config, model, controller)
    return {"meets_requirements": result.ok, "failures": result.failure_lines()}


def load_controller_for(config, controller_path, option: str = "--controller") -> dict:
    """A controller file, refused when it was synthesized from another config.

    The controller's ``meta`` names the config it came from (``config_name``,
    ``config_sha256``); a controller of another config (a MIM controller judged on ARIS) has
    signals that may even match by name, so the name is compared, not only the signals. An
    edited copy of the same config (same name, other hash) is accepted: that is re-checking
    a design against changed requirements.

    Raises
    ------
    ConfigError
        Naming the option, the file and both configs.
    """
    from ..core.io import load_controller_file

    controller = load_controller_file(controller_path, option)
    check_controller_config(controller["meta"], config, controller_path, option)
    return controller


def _distinct_designs(controller_path, compare) -> None:
    """Each --compare names another design (an overlay of a design with itself says nothing)."""
    seen = [Path(controller_path).resolve()]
    for path in compare:
        here = Path(path).resolve()
        if here in seen:
            what = "the --controller" if here == seen[0] else "given twice"
            raise ConfigError("--compare", f"{path} is {what}; compare other designs", str(path))
        seen.append(here)


def _summary_not_a_page(summary_json, png: Path, pages) -> None:
    """--summary may not be a file of the PNG set (a page or its manifest): both are written;
    refused before the pages are drawn (it was refused after, naming a temporary file)."""
    if summary_json is None:
        return
    target = Path(summary_json).resolve()
    for name in sorted(pages) + ["manifest.json"]:
        if target == (png / name).resolve():
            raise ConfigError("--summary", f"{summary_json} is a file of the report's PNG set "
                              f"({png}/{name}); give another path")


def check_controller_config(meta: dict, config, controller_path, option: str) -> None:
    """Refuse a controller file whose ``meta`` names another config (``config_name``; see
    :func:`load_controller_for`).

    Raises
    ------
    ConfigError
        Naming the option, the file and both configs.
    """
    made_from = (meta or {}).get("config_name")
    if made_from is not None and made_from != config.name:
        raise ConfigError(option, f"{controller_path} was synthesized from config "
                          f"{made_from!r}, not from {config.name!r} (its signals and "
                          "requirements belong to that config)")


def check_controller_signals(model, controller: dict, controller_path,
                             option: str = "--controller") -> None:
    """Refuse a controller whose signals are not the model's (the first mismatch named).

    A controller reads model outputs (``input_names``) and drives model inputs
    (``output_names``); a renamed sensor or a coil removed from the config makes the saved
    controller meaningless for this model even when the config name still matches.

    Raises
    ------
    ConfigError
        Naming the option, the file, the first unknown signal and how many there are.
    """
    outputs = set(from_ct_list(model.output_labels))
    inputs = set(from_ct_list(model.input_labels))
    for key, names, known, what in (("input_names", controller["input_names"], outputs,
                                     "an output"), ("output_names", controller["output_names"],
                                                    inputs, "an input")):
        unknown = [n for n in names if n not in known]
        if unknown:
            more = f" (and {len(unknown) - 1} more)" if len(unknown) > 1 else ""
            raise ConfigError(f"{option}.{key}", f"{controller_path}: {unknown[0]!r} is not "
                              f"{what} of this config's model{more}")


def config_hash_warning(config, controller: dict, controller_path) -> str | None:
    """A one-line warning when the controller came from an edited copy of the config."""
    from ..config import config_meta

    meta = controller.get("meta") or {}
    made_from = meta.get("config_sha256")
    if not made_from and not meta.get("config_name"):
        return (f"{controller_path} names no config (meta.config_name): not known to be a "
                f"design of {config.name!r}; judged against it as it is")
    if made_from and made_from != config_meta(config)["sha256"]:
        return (f"{controller_path} was synthesized from another version of {config.name!r} "
                "(config hash differs): judged against the config as it is now")
    return None


def load_model_and_controller(config_path, controller_path):
    """Config, model and controller, checked to belong together (see above)."""
    config = load(config_path)
    controller = load_controller_for(config, controller_path)
    model = build_model_with_info(config)[0]
    check_controller_signals(model, controller, controller_path)
    warning = config_hash_warning(config, controller, controller_path)
    _last["warnings"] = [warning] if warning else []
    return config, model, controller


def last_warnings() -> list[str]:
    """Warnings of the last :func:`load_model_and_controller` (the CLI prints them)."""
    return list(_last.get("warnings", []))


def check(config_path, controller_path, discrete: bool = False):
    """``check``: closed-loop stability and every configured requirement.

    A controller file with ``dt`` is judged on the sampled-data loop; ``discrete=True``
    (``--discrete``) requires such a file.
    """
    from ..analysis.check import run_check
    from ..core.errors import ConfigError

    config, model, controller = load_model_and_controller(config_path, controller_path)
    if discrete and "dt" not in controller:
        raise ConfigError("--discrete", f"{controller_path} has no 'dt' (a continuous "
                          "controller); export it first or use --controller")
    return run_check(config, model, controller)


def default_jobs() -> int:
    """Processes a report draws its pages in by default: 2 (this one and a helper,
    :class:`~aris_ctl.report.pages.PageWriter`) where this process may use two CPUs."""
    from ..report.pages import MAX_JOBS

    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:   # no affinity call (macOS, Windows)
        cpus = os.cpu_count() or 1
    return min(MAX_JOBS, cpus)


def report(config_path, controller_path, out_pdf, png_dir=None, summary_json=None,
           compare=(), tradeoff=None, jobs: int | None = None):
    """``report``: the PDF, one PNG per figure and summary.json (+ an overlay of ``compare``;
    + the trade-off page for a mixed design or a ``tradeoff`` curve of this config).
    ``jobs``: processes drawing the pages (default :func:`default_jobs`)."""
    from ..config import config_meta
    from ..core.errors import ConfigError
    from ..core.fileset import check_outputs, expect_suffix
    from ..report.pages import MAX_JOBS
    from ..report.pdf import possible_png_names, write_report
    from .curves import read_curve, tradeoff_page_data

    if jobs is not None and not 1 <= jobs <= MAX_JOBS:
        raise ConfigError("--jobs", f"expected 1 or {MAX_JOBS} processes", jobs)
    out_pdf = Path(out_pdf)
    png = Path(png_dir) if png_dir else out_pdf.with_name(out_pdf.stem + "_png")
    inputs = [("CONFIG", config_path), ("--controller", controller_path),
              ("--tradeoff", tradeoff)] + [("--compare", c) for c in compare]
    check_outputs(files=[("-o", out_pdf), ("--summary", Path(summary_json) if summary_json
                                            else png / "summary.json")],
                  folders=[("--png-dir", png)], inputs=inputs,
                  possible=[("--png-dir", png / name) for name in sorted(possible_png_names())],
                  sets=[("--png-dir", png / "manifest.json", "report")])
    _summary_not_a_page(summary_json, png, possible_png_names())
    expect_suffix("-o", out_pdf, ".pdf", "the report is written as a PDF")
    config, model, controller = load_model_and_controller(config_path, controller_path)
    if "dt" in controller:
        raise ConfigError("--controller", f"{controller_path} is discrete (dt); the report "
                          "draws continuous designs: judge it with check --discrete")
    _distinct_designs(controller_path, compare)
    others = []
    for path in compare:
        k = load_controller_for(config, path, "--compare")
        others.append(((k.get("meta") or {}).get("method", Path(path).stem), k))
    curve = read_curve(tradeoff, config_meta(config)["sha256"]) if tradeoff is not None else None
    page = tradeoff_page_data(config, model, controller.get("meta"), curve)
    return write_report(config, model, controller, controller.get("meta"), out_pdf,
                        png_dir=png_dir, summary_json=summary_json, compare=others,
                        tradeoff=page, jobs=default_jobs() if jobs is None else jobs,
                        inputs=inputs)
