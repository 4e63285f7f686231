"""Independent robustness probe of a saved model + controller (no aris_ctl imports).

Used by the tests of the shipped designs and as a script::

    python tests/robust_probe.py MODEL.npz K.npz

It rebuilds the loop from the files with python-control only: P_yu (the controller's
measurements from the coil currents) and K (u = K y, positive feedback), puts a diagonal
perturbation Delta(s) = diag(g_i) e^{-s tau} (delay as a Pade approximant of order 8) at the
plant input and returns the largest real part of the closed-loop poles.
"""

from __future__ import annotations

import json
import sys

import control as ct
import numpy as np


def _load(path):
    z = np.load(path, allow_pickle=False)
    names = lambda k: [str(s) for s in z[k]]  # noqa: E731
    a, b, c, d = (np.atleast_2d(z[k]).astype(float) for k in "ABCD")
    n = a.shape[0] if a.size else 0
    a = a.reshape(n, n)
    b = b.reshape(n, -1) if n else np.zeros((0, len(names("input_names"))))
    c = c.reshape(-1, n) if n else np.zeros((len(names("output_names")), 0))
    d = d.reshape(len(names("output_names")), len(names("input_names")))
    return a, b, c, d, names("input_names"), names("output_names")


def loop_parts(model_path, controller_path):
    """(G, K): G from the controller's outputs (coils) to its inputs (measurements)."""
    a, b, c, d, ins, outs = _load(model_path)
    ak, bk, ck, dk, kin, kout = _load(controller_path)
    iu = [ins.index(n) for n in kout]
    iy = [outs.index(n) for n in kin]
    g = ct.ss(a, b[:, iu], c[iy], d[np.ix_(iy, iu)])
    k = ct.ss(ak, bk, ck, dk) if ak.size else ct.ss([], [], [], dk)
    return g, k


def perturbed_max_real(g, k, gains=None, delay=0.0, pade_order=8):
    """Largest real part of the closed-loop poles with Delta = diag(gains) e^{-s delay}."""
    nu = k.noutputs
    gains = np.ones(nu) if gains is None else np.broadcast_to(np.asarray(gains, float), (nu,))
    if delay > 0:
        num, den = ct.pade(delay, pade_order)
        blocks = [ct.ss(ct.tf(num, den)) * gi for gi in gains]
        delta = ct.append(*blocks)
    else:
        delta = ct.ss([], [], [], np.diag(gains))
    loop = ct.feedback(g * delta, k, sign=+1)
    return float(np.max(np.linalg.eigvals(loop.A).real)) if loop.nstates else -np.inf


def standard_cases(nu):
    """The perturbations of the flyable-design acceptance: name -> (gains, delay)."""
    cases = {"nominal": (np.ones(nu), 0.0), "all x0.5": (0.5 * np.ones(nu), 0.0),
             "all x2": (2.0 * np.ones(nu), 0.0), "delay 1 ms": (np.ones(nu), 1e-3),
             "delay 1 ms, x0.7": (0.7 * np.ones(nu), 1e-3),
             "delay 1 ms, x1.4": (1.4 * np.ones(nu), 1e-3)}
    for i in range(nu):
        for f in (0.5, 2.0):
            g = np.ones(nu)
            g[i] = f
            cases[f"coil {i} x{f:g}"] = (g, 0.0)
    return cases


def input_disk_alpha(g, k, f_hz=None):
    """Balanced multiloop disk size at the plant input on a dense grid: 1/max sigma(S - I/2)."""
    f_hz = np.logspace(-5, 4, 6000) if f_hz is None else f_hz
    gj = g(2j * np.pi * f_hz)          # (ny, nu, nf)
    kj = k(2j * np.pi * f_hz)          # (nu, ny, nf)
    worst = 0.0
    for i in range(f_hz.size):
        ki = np.atleast_2d(kj[..., i]).reshape(k.noutputs, k.ninputs)
        gi = np.atleast_2d(gj[..., i]).reshape(g.noutputs, g.ninputs)
        s = np.linalg.inv(np.eye(k.noutputs) - ki @ gi)   # positive feedback u = K y
        worst = max(worst, np.linalg.svd(s - 0.5 * np.eye(k.noutputs), compute_uv=False)[0])
    return 1.0 / worst


def probe(model_path, controller_path):
    g, k = loop_parts(model_path, controller_path)
    out = {name: perturbed_max_real(g, k, gains, delay)
           for name, (gains, delay) in standard_cases(k.noutputs).items()}
    return {"max_real": out, "input_disk_alpha": input_disk_alpha(g, k),
            "all_stable": all(v < 0 for v in out.values())}


if __name__ == "__main__":
    res = probe(sys.argv[1], sys.argv[2])
    bad = {k: v for k, v in res["max_real"].items() if v >= 0}
    print(json.dumps({"all_stable": res["all_stable"], "input_disk_alpha": res["input_disk_alpha"],
                      "unstable": bad, "nominal": res["max_real"]["nominal"]}, indent=1))
