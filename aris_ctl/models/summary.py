"""Model summaries (states, signals, open-loop modes) and model files."""

from __future__ import annotations

import numpy as np

from ..core.io import load_npz, named_statespace, save_npz
from ..core.signals import from_ct_list
from ..core.version import __version__


def modes(a: np.ndarray, dt: float = 0) -> list[dict]:
    """Open-loop modes: one entry per real pole or complex pair, sorted by frequency.

    With a sample time ``dt`` (a discrete file) the poles z are given as s = ln(z)/dt.
    """
    out = []
    poles = np.linalg.eigvals(a)
    if dt:
        poles = np.log(np.where(np.abs(poles) > 1e-300, poles, 1e-300).astype(complex)) / dt
    for p in poles:
        if p.imag < -1e-12 * max(1.0, abs(p)):
            continue  # keep one of each conjugate pair
        wn = float(abs(p))
        zeta = float(-p.real / wn) if wn > 0 else 1.0
        out.append({"wn_rad_s": wn, "wn_hz": wn / (2 * np.pi), "zeta": zeta,
                    "real": float(p.real), "imag": float(abs(p.imag))})
    return sorted(out, key=lambda m: (m["wn_rad_s"], m["zeta"]))


def summary_of(a, state_names, input_names, output_names, dt: float = 0) -> dict:
    """The ``--json`` summary of a model or any LTI file (``dt``: sample time of a discrete
    file, whose modes are the equivalent continuous ones s = ln(z)/dt)."""
    out = {
        "n_states": int(np.asarray(a).shape[0]),
        "states": list(state_names),
        "inputs": list(input_names),
        "outputs": list(output_names),
        "modes": modes(np.asarray(a), dt) if np.asarray(a).size else [],
    }
    if dt:
        out["dt"] = float(dt)
    return out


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
    """Write a model .npz: A, B, C, D, state/input/output names (dotted), meta JSON."""
    save_npz(path, meta=meta, A=sys.A, B=sys.B, C=sys.C, D=sys.D,
             state_names=np.array(from_ct_list(sys.state_labels)),
             input_names=np.array(from_ct_list(sys.input_labels)),
             output_names=np.array(from_ct_list(sys.output_labels)))


def load_model(path):
    """Read a model .npz back into a named StateSpace and its meta."""
    data = load_npz(path, required=("A", "B", "C", "D", "input_names", "output_names"))
    return named_statespace(data, "model"), data["meta"]


def file_summary(path) -> dict:
    """Summary of any aris-ctl LTI file (model, plant or controller)."""
    data = load_npz(path)
    a = data["A"]
    states = data.get("state_names") or [f"x{i}" for i in range(a.shape[0])]
    inputs = data.get("input_names") or [f"in{i}" for i in range(data["B"].shape[1])]
    outputs = data.get("output_names") or [f"out{i}" for i in range(data["C"].shape[0])]
    from ..core.io import sample_time

    out = summary_of(a, states, inputs, outputs, sample_time(data, str(path)))
    out["meta"] = data["meta"]
    return out
