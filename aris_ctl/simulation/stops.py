"""The MIM flotor's stops: where the nonlinear model ends (``stops.gap`` of the config).

A MIM flotor floats in its stator with a clearance (the representative MIM: +-1 cm). The
nonlinear model of :mod:`.nonlinear` holds for any pose, so without a stop a large push moves
the flotor's magnets through the stator and the run goes on. With ``stops.gap`` the run ends
(:class:`~aris_ctl.core.errors.OutOfReach`, exit 1 of ``simulate``) where any flotor point the
model knows -- the actuators' locations (the magnets in their coil gaps), the umbilical
attachments, E, the position point, the mass centre, ``sensors.points`` -- has moved farther
than the gap from home along a stator axis; the ARIS model ends where its assembly chains lose
their reach (:mod:`aris_ctl.models.assembly_batch`).

A point at body vector b from the mass centre is displaced by q[:3] + (R(q[3:]) - I) b, with
q[:3] the mass centre's displacement and R the flotor frame of the body-fixed 1-2-3 angles
q[3:] (the derivation's kinematics: its umbilical twist, eq. 36 of the ARIS seed, gives the
same translation; ``tests/test_mim_stops.py``).
"""

from __future__ import annotations

import numpy as np

from ..core.constants import AXES
from ..core.errors import OutOfReach
from ..models.kinematics import body123_matrix


def stop_points(config) -> tuple[list[str], np.ndarray, float] | None:
    """(names, body vectors from the mass centre (k, 3), gap) of the points a MIM config's
    ``stops.gap`` holds (:class:`~aris_ctl.config.schema.Stops`); None without stops."""
    stops = getattr(config, "stops", None)
    if stops is None:
        return None
    from ..models import sensor_points

    cm = np.asarray(config.flotor.mass_center, float)
    accel, position, named = sensor_points(config)
    body = {f"actuators.{a.name}": np.asarray(a.location) - cm for a in config.actuators}
    body.update({f"umbilicals.{u.name}": np.asarray(u.flotor_point) - cm
                 for u in config.umbilicals})
    body.update({"E": accel, "position point": position, "mass centre": np.zeros(3),
                 **{f"sensors.points.{k}": v for k, v in named.items()}})
    return list(body), np.array(list(body.values()), float), float(stops.gap)


def point_displacements(x, body: np.ndarray) -> np.ndarray:
    """Displacements from home (k, 3), S components, of the flotor points at body vectors
    ``body`` (k, 3) from the mass centre, at state x ([q, u]: q the mass centre's displacement
    and the body-fixed 1-2-3 angles): q[:3] + (R(q[3:]) - I) b."""
    return x[:3] + body @ (body123_matrix(x[3:6]) - np.eye(3)).T


def check_stops(x, names: list[str], body: np.ndarray, gap: float) -> None:
    """Raise OutOfReach when a point moved farther than ``gap`` from home along a stator axis
    at state x (:func:`point_displacements`)."""
    moved = point_displacements(x, body)
    i, j = divmod(int(np.argmax(np.abs(moved))), 3)
    if abs(moved[i, j]) > gap:
        raise OutOfReach(f"{names[i]} moved {moved[i, j] * 1e3:.4g} mm along {AXES[j]}, "
                         f"beyond the {gap * 1e3:.4g} mm of stops.gap")
