"""The Python API's front door: ``aris_ctl.synthesize`` and ``PartitionedPlant`` refuse bad
input with a ConfigError naming the option or block, the value and what was expected; what
they accept they design as python-control would (independent references)."""

import numpy as np
import pytest

import aris_ctl
from aris_ctl.core.errors import ConfigError, Infeasible
from aris_ctl.testing import catalog


@pytest.fixture(scope="module")
def sdof():
    return catalog.generalized("sdof")


# every value here was accepted before (the search ran to float resolution, gamma = nan was
# taken for "search the optimum", tol = nan ended at gamma 8e25, a negative gamma was exit 3
# 'infeasible', a truthy string allowed an unstable loop) or crashed with a TypeError
BAD_VALUES = [("hinf", "gamma", v) for v in (-1.0, 0.0, np.nan, np.inf, "5", True)] + [
    ("hinf", "tol", v) for v in (0.0, -1.0, 2.0, np.nan, "1e-3", 1e-300)] + [
    ("hinf", "allow_unstable", "no"), ("h2", "allow_unstable", 1), ("h2", "cancel_d11", "yes"),
    ("mixed", "gamma", np.nan), ("mixed", "order", -1), ("mixed", "order", 2.5),
    ("mixed", "lmi", "bogus"), ("mixsyn", "tol", 0.0), ("mu", "tol", np.nan)]


@pytest.mark.parametrize("method, key, value", BAD_VALUES)
def test_option_values_out_of_range_are_refused(sdof, method, key, value):
    with pytest.raises(ConfigError) as err:
        aris_ctl.synthesize(sdof, method=method, **{key: value})
    assert err.value.path == key and "expected" in err.value.message
    assert err.value.value is value


def test_option_values_in_range_are_used(sdof):
    """The edges of the ranges still work, and an infeasible gamma stays Infeasible (a
    question with the answer 'no', not bad input); numpy scalars are numbers."""
    loose = aris_ctl.synthesize(sdof, method="hinf", tol=1.0)
    tight = aris_ctl.synthesize(sdof, method="hinf", tol=np.float64(1e-12))
    assert tight.gamma <= loose.gamma <= 2 * tight.gamma * (1 + 1e-9)
    sub = aris_ctl.synthesize(sdof, method="hinf", gamma=np.float32(100.0),
                              allow_unstable=np.bool_(False))
    assert sub.gamma == pytest.approx(100.0) and sub.hinf_norm <= 100.0
    with pytest.raises(Infeasible):
        aris_ctl.synthesize(sdof, method="hinf", gamma=1.0)
