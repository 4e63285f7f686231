"""Shared fixtures: small configs built in code, so tests state their own numbers."""

from __future__ import annotations

import copy
import os
from pathlib import Path

# one BLAS thread, as aris_ctl sets for itself when it is imported before numpy (here numpy
# comes first): the matrices are small, and a threaded BLAS on a busy machine made the D-G
# bound 10x slower
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def single_umbilical_config(k_t=(30.0, 30.0, 30.0), k_r=(30.0, 30.0, 30.0), c=0.0,
                            mass=811.42, inertia=(226.15, 226.15, 226.15), units="si"):
    """Flotor with one umbilical at its mass center, frame aligned (ARIS seed section 7)."""
    return {
        "name": "single-umbilical",
        "system": "mim",
        "units": units,
        "flotor": {"mass": mass, "principal": list(inertia)},
        "umbilicals": [{"name": "u1", "flotor_point": [0, 0, 0],
                        "stiffness": list(k_t) + list(k_r), "damping": [c] * 6}],
        # tests add one or two coils to this passive fixture: partial layouts on purpose
        "actuators_underactuated": True,
    }


@pytest.fixture
def mim_config():
    from aris_ctl import load_config

    return load_config(ROOT / "configs" / "mim.yaml")


@pytest.fixture
def config_dict():
    return copy.deepcopy(single_umbilical_config())


def freqresp(sys, w):
    """Complex frequency response array (outputs x inputs x freqs)."""
    return np.asarray(sys.frequency_response(w).frdata)
