"""Trade-off curve files: ``tradeoff`` writes them, ``report --tradeoff`` reads them back.

A curve is a set of three files published together (:func:`aris_ctl.core.fileset.publish_set`):
``curve.csv`` (one row per gamma, :data:`aris_ctl.synthesis.tradeoff.COLUMNS`), ``curve.png``
and ``curve.manifest.json``, which holds the bounds and the SHA-256 of the config (or of the
plant file) the curve was computed for. ``report`` draws a curve only for the config it was
computed for and only the CSV its manifest lists.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..core.errors import ConfigError

TEXT_COLUMNS = ("youla_status", "lmi_status")


def curve_files(output, option: str = "-o") -> tuple[Path, Path, Path]:
    """(CSV, PNG, manifest) of the curve whose CSV is ``output`` (given by ``option``).

    Raises
    ------
    ConfigError
        ``output`` is not a ``.csv`` path.
    """
    from ..core.fileset import expect_suffix, manifest_path_for

    out = Path(output)
    expect_suffix(option, out, ".csv", "the PNG and the manifest go beside it")
    return out, out.with_suffix(".png"), manifest_path_for(out)


def write_curve(output, rows: list[dict], info: dict, source: dict, inputs=()) -> None:
    """Publish the CSV, its figure and the manifest (``source``: config or plant SHA-256)
    as one set (``inputs``: the command's (label, path) input files, never touched)."""
    from ..core.fileset import publish_set
    from ..report.tradeoffplot import tradeoff_figure
    from ..synthesis.tradeoff import COLUMNS

    csv_path, png, manifest = curve_files(output)
    with publish_set([csv_path, png], manifest, {**source, "bounds": info}, "tradeoff curve",
                     inputs) as files:
        with open(files.stage(csv_path), "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=COLUMNS)
            writer.writeheader()
            for r in rows:
                writer.writerow({k: r.get(k) for k in COLUMNS})
        tradeoff_figure(rows, info).savefig(files.stage(png), format="png", dpi=120)


def read_curve(path, config_sha256: str) -> tuple[list[dict], dict]:
    """The rows and bounds of a curve computed for the config with ``config_sha256``.

    Raises
    ------
    ConfigError
        (key ``--tradeoff``) no such file, no manifest, a CSV that is not the one the
        manifest lists, a curve of another config or of a plant file, a malformed row.
    """
    from ..core.fileset import file_sha256, reading_set

    csv_path, _, manifest = curve_files(path, "--tradeoff")
    if not csv_path.is_file():
        raise ConfigError("--tradeoff", "no such file", str(csv_path))
    with reading_set(manifest) as man:
        if man is None or "bounds" not in man:
            raise ConfigError("--tradeoff", f"{manifest.name} is missing: write the curve with "
                              "'aris-ctl tradeoff CONFIG -o <curve>.csv'", str(csv_path))
        if man.get("members", {}).get(csv_path.name) != file_sha256(csv_path):
            raise ConfigError("--tradeoff", f"the CSV is not the one {manifest.name} lists "
                              "(edited, or from another run)", str(csv_path))
        if man.get("config_sha256") != config_sha256:
            raise ConfigError("--tradeoff", f"the curve was computed for "
                              f"{man.get('config_name') or 'a plant file'}, not for this config "
                              "(SHA-256 differs)", str(csv_path))
        rows = _parse_rows(csv_path)
    return rows, man["bounds"]


def _parse_rows(path: Path) -> list[dict]:
    from ..synthesis.tradeoff import COLUMNS

    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames is None or list(reader.fieldnames) != list(COLUMNS):
            raise ConfigError("--tradeoff", f"expected the columns {', '.join(COLUMNS)}",
                              str(path))
        rows = []
        for i, raw in enumerate(reader, start=2):
            row = {}
            for k in COLUMNS:
                if k in TEXT_COLUMNS:
                    row[k] = raw[k]
                    continue
                try:
                    row[k] = float(raw[k])
                except (TypeError, ValueError):
                    raise ConfigError(f"--tradeoff (line {i}, {k})", "expected a number",
                                      raw[k]) from None
            if not math.isfinite(row["gamma"]) or row["gamma"] <= 0:
                raise ConfigError(f"--tradeoff (line {i}, gamma)", "expected a positive bound",
                                  raw["gamma"])
            rows.append(row)
    return rows


def tradeoff_page_data(config, model, meta: dict | None, curve=None) -> dict | None:
    """What the report's trade-off page draws: the bounds of the config's mixed design plant,
    the curve (``curve``: ``read_curve``'s rows and bounds) and this design's point (mixed
    designs: the verified channel norms of the controller file). None when the design is not
    a mixed one and no curve is given."""
    meta = meta or {}
    mixed = meta.get("method") == "mixed"
    if not mixed and curve is None:
        return None
    if curve is not None:
        rows, info = curve
    else:
        from ..config.sections.design import parse_design
        from ..synthesis.problem import design_plant
        from ..synthesis.tradeoff import bounds

        spec = parse_design(getattr(config, "design", None))
        rows, info = [], bounds(design_plant("mixed", config, model, spec))
    design = None
    if mixed and meta.get("h2_norm") is not None and meta.get("hinf_norm") is not None:
        gamma = meta.get("gamma")
        design = {"h2_norm": float(meta["h2_norm"]), "hinf_norm": float(meta["hinf_norm"]),
                  "label": "this design" + (f" (gamma {gamma:.4g})" if gamma else "")}
    return {"rows": rows, "info": info, "design": design}


__all__ = ["curve_files", "write_curve", "read_curve", "tradeoff_page_data"]
