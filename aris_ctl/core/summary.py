"""Summaries of LTI files of any kind (model, plant, controller): states, signals, modes.

In core, not models: ``aris-ctl inspect`` reads any file with numpy alone, without importing
the model builders (~17 ms of start-up).
"""

from __future__ import annotations

import numpy as np

from .io import load_npz, sample_time


def modes(a: np.ndarray, dt: float = 0) -> list[dict]:
    """Open-loop modes: one entry per real pole or complex pair, sorted by frequency.

    With a sample time ``dt`` (a discrete file) the poles z are given as s = ln(z)/dt.

    Examples
    --------
    >>> m = modes(np.array([[0.0, 1.0], [-4.0, -0.4]]))   # s^2 + 0.4 s + 4: wn 2, zeta 0.1
    >>> [(round(x["wn_rad_s"], 12), round(x["zeta"], 12)) for x in m]
    [(2.0, 0.1)]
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


def file_summary(path) -> dict:
    """Summary of any aris-ctl LTI file (model, plant or controller)."""
    data = load_npz(path)
    a = data["A"]
    states = data.get("state_names") or [f"x{i}" for i in range(a.shape[0])]
    inputs = data.get("input_names") or [f"in{i}" for i in range(data["B"].shape[1])]
    outputs = data.get("output_names") or [f"out{i}" for i in range(data["C"].shape[0])]
    out = summary_of(a, states, inputs, outputs, sample_time(data, str(path)))
    out["meta"] = data["meta"]
    return out
