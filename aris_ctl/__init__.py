"""aris-ctl: control-design workbench for microgravity vibration isolation (ARIS, MIM/MIM-2).

Public API (the pipeline config -> models -> design -> synthesis -> analysis -> report):

* :func:`load_config` - YAML file to a validated, SI-valued config;
* :func:`build_model` - linearized StateSpace of a config (MIM seed eqs. 96-127, ARIS seed);
* :func:`design_from_config` - the weighted generalized plant of a config's ``design:``;
* :func:`synthesize` - run ``h2``, ``lqg``, ``hinf``, ``mixed``, ``mixsyn`` or ``mu`` on a plant;
* :func:`synthesize_from_config` - the same from a config and its model;
* :func:`run_check` - closed-loop stability and requirements verdict;
* :func:`write_report` - the PDF/PNG/summary.json report;
* :class:`PartitionedPlant`, :class:`SynthesisResult`, :func:`load_controller`, and the
  errors :class:`ArisError` (base), :class:`ConfigError` (bad input), :class:`SynthesisError`
  (:class:`Infeasible`, :class:`AssumptionError`, :class:`UnstableDesign`).

Example (the README's "Python API" section runs this and more): the H2 design of a damped
mass (x' = -x/2 + u + w, z = [x; u], y = x + v: :func:`aris_ctl.testing.catalog.damped_mass`),
whose optimum has the closed form sqrt(X + X^3), X = (sqrt(5) - 1)/2 (both scalar Riccati
equations, X^2 + X - 1 = 0):

>>> import aris_ctl
>>> from aris_ctl.testing.catalog import damped_mass
>>> result = aris_ctl.synthesize(damped_mass(), method="h2")
>>> result.closed_loop_stable, result.K.input_labels, result.K.output_labels
(True, ['y:x'], ['u:f'])
>>> X = (5 ** 0.5 - 1) / 2
>>> abs(result.h2_norm - (X + X ** 3) ** 0.5) < 1e-9
True

The heavier entries are imported on first use (cvxpy and matplotlib load slowly).
"""

import os as _os
import sys as _sys

from .core.version import __version__

# Every matrix here is small (n < 200): a multithreaded BLAS only adds overhead, and on a
# loaded machine a lot of it (a 31 x 31 eigh: 0.2 ms on one thread, 27 ms on two busy cores).
# One thread unless the user chose otherwise; too late (no effect) if numpy is already loaded.
if "numpy" not in _sys.modules:
    for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        _os.environ.setdefault(_var, "1")

# Every entry, even load_config, is imported on first use: `aris-ctl --help` and a bad-input
# exit should not pay for pydantic, numpy and the schemas (~0.18 s).
_LAZY = {
    "load_config": ("aris_ctl.config", "load_config"),
    "build_model": ("aris_ctl.models", "build_model"),
    "design_from_config": ("aris_ctl.design.generalized", "design_from_config"),
    "synthesize": ("aris_ctl.synthesis", "synthesize"),
    "synthesize_from_config": ("aris_ctl.synthesis.problem", "synthesize_from_config"),
    "run_check": ("aris_ctl.analysis.check", "run_check"),
    "write_report": ("aris_ctl.report.pdf", "write_report"),
    "PartitionedPlant": ("aris_ctl.design.plant", "PartitionedPlant"),
    "SynthesisResult": ("aris_ctl.synthesis.result", "SynthesisResult"),
    "load_controller": ("aris_ctl.core.io", "load_controller"),
    **{name: ("aris_ctl.core.errors", name) for name in (
        "ArisError", "ConfigError", "SynthesisError", "Infeasible", "AssumptionError",
        "UnstableDesign")},
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'aris_ctl' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_LAZY])
