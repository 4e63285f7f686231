"""Model files: their meta, writing and reading (summaries of any file: core.summary)."""

from __future__ import annotations

import numpy as np

from ..core.io import load_npz, named_statespace, save_npz
from ..core.signals import from_ct_list
from ..core.version import __version__


def model_meta(config, info) -> dict:
    from ..config import config_meta  # not needed by inspect: it would import the schemas

    meta = config_meta(config)
    return {
        "kind": "model",
        "config_name": config.name,
        "config_sha256": meta["sha256"],
        "config_source": meta["source"],
        "units": config.units,
        "system": info.system,
        "state_set": info.states,
        "bias_mode": info.bias_mode,
        "equilibrium_rho": info.equilibrium,
        "filter_corner_rad_s": info.filter_corner,
        "actuation": info.actuation,
        "state_point_umbilical": info.state_point_umbilical,
        "aris_ctl_version": __version__,
    }


def save_model(path, sys, meta: dict) -> None:
    """Write a model .npz: A, B, C, D, state/input/output names (dotted), meta JSON (its
    ``kind`` always ``model``: the loader reads a file by its kind)."""
    save_npz(path, meta={**meta, "kind": "model"}, A=sys.A, B=sys.B, C=sys.C, D=sys.D,
             state_names=np.array(from_ct_list(sys.state_labels)),
             input_names=np.array(from_ct_list(sys.input_labels)),
             output_names=np.array(from_ct_list(sys.output_labels)))


def load_model(path):
    """Read a model .npz back into a named StateSpace and its meta."""
    data = load_npz(path, required=("A", "B", "C", "D", "input_names", "output_names"))
    return named_statespace(data, "model"), data["meta"]
