"""From a continuous design to flight code: order reduction, discretization, export.

Layering: this package uses :mod:`aris_ctl.analysis` (the gate, the sampled-data loop) and is
used by the CLI and the pipeline only.

* order reduction: :mod:`aris_ctl.synthesis.reduction` (balanced truncation; it lives in the
  synthesis layer, which reduces the mu controllers too).
* :mod:`.discretize`: Tustin (pre-warped), ZOH, matched pole-zero at a sample rate.
* :mod:`.sections`: second-order sections of every SISO channel of a discrete controller.
* :mod:`.export`: the exported file set (npz, JSON, C header and reference code, test vector).
"""
