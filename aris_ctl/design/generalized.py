"""Assemble the generalized plant of a design from the physical model.

The physical model (docs/conventions.md) has inputs ``u:coil*``, ``w:a_in:*``, ``w:alpha_in:*``,
``w:a_d:*``, ``w:alpha_d:*`` and outputs ``a:<point>:*``, ``y:rel_pos:*``, ``y:rel_rot:*``,
``y:acc:*``, ``x:<state>:*``. Weights from the
:class:`~aris_ctl.config.sections.design.DesignSpec` are put around it and everything is
connected by signal name with :func:`control.interconnect`::

    w.a_in --[W_ain]--> model.w:a_in       model.a:E --[W_acc]--> z.acc
    w.a_d  --[W_ad ]--> model.w:a_d        model.y:rel_pos --[W_rs]--> z.rel_pos
    u      ------------> model.u ---------[W_u]--> z.u
    w.n.<g> --[W_n]--> (+) <-- model.y:<g>     ==> y.<g>

The accelerometer ``y.acc`` has feedthrough from the coil currents (D22 != 0); the synthesis
methods handle it by loop shifting.

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 1989.
"""

from __future__ import annotations

import control
import numpy as np

from ..config.sections.design import DesignSpec
from ..core.errors import ConfigError
from ..core.signals import group
from .plant import PartitionedPlant
from .weights import diag_weight


def _labels(model: control.StateSpace, prefix: str, kind: str) -> list[str]:
    names = model.input_labels if kind == "in" else model.output_labels
    return [names[i] for i in group(names, prefix)]


def _axes(names: list[str], axes: list[str]) -> list[str]:
    return [n for n in names if n.split(":")[-1] in axes]


class _Builder:
    """Collects weight blocks, external inputs and outputs for one interconnect call."""

    def __init__(self, model: control.StateSpace):
        self.model = model
        self.systems = [model]
        self.ext_in: list[tuple[str, str]] = []    # (internal name, plant name)
        self.ext_out: list[tuple[str, str]] = []

    def add_input(self, model_inputs: list[str], weight, plant_prefix: str) -> None:
        if not model_inputs:
            return
        ext = [f"ext_{i}_{n.replace(':', '_')}" for i, n in
               enumerate(model_inputs, start=len(self.ext_in))]
        self.systems.append(diag_weight(weight, len(ext), ext, model_inputs))
        for e, n in zip(ext, model_inputs, strict=True):
            self.ext_in.append((e, plant_prefix + ":" + n.split(":")[-1]))

    def add_output(self, model_outputs: list[str], weight, plant_names: list[str]) -> None:
        if not model_outputs:
            return
        outs = [f"zo_{len(self.ext_out) + i}" for i in range(len(model_outputs))]
        self.systems.append(diag_weight(weight, len(outs), model_outputs, outs))
        self.ext_out.extend(zip(outs, plant_names, strict=True))

    def add_measurement(self, model_outputs: list[str], weight, group_name: str) -> None:
        n = len(model_outputs)
        noise = [f"ext_n_{group_name}_{i}" for i in range(n)]
        shaped = [f"nw_{group_name}_{i}" for i in range(n)]
        self.systems.append(diag_weight(weight, n, noise, shaped))
        for i, (m, s) in enumerate(zip(model_outputs, shaped, strict=True)):
            out = f"meas_{group_name}_{i}"
            self.systems.append(control.summing_junction([m, s], out))
            axis = m.split(":")[-1]
            self.ext_in.append((noise[i], f"w:n:{group_name}:{axis}"))
            self.ext_out.append((out, f"y:{group_name}:{axis}"))

    def build(self, controls: list[str]) -> control.StateSpace:
        w_in = self.ext_in
        inplist = [e for e, _ in w_in] + controls
        names_in = [n for _, n in w_in] + controls
        z = [(e, n) for e, n in self.ext_out if n.startswith("z:")]
        y = [(e, n) for e, n in self.ext_out if n.startswith("y:")]
        outlist = [e for e, _ in z + y]
        names_out = [n for _, n in z + y]
        sys = control.interconnect(self.systems, inplist=inplist, outlist=outlist,
                                   inputs=names_in, outputs=names_out, check_unused=False,
                                   warn_duplicate=False)
        return control.ss(sys)


def with_point_displacements(model: control.StateSpace, offsets: dict) -> control.StateSpace:
    """``model`` with outputs ``d:<point>:<axis>``: the relative displacement of each flotor
    point at ``offsets[point]`` from the position point, d = rel_pos + theta x r (small
    rotations, as the model's own outputs), a static map of ``y:rel_pos`` and ``y:rel_rot``.

    >>> import control, numpy as np
    >>> m = control.ss(-np.eye(6), np.eye(6), np.eye(6), np.zeros((6, 6)), outputs=[
    ...     *[f"y:rel_pos:{a}" for a in "xyz"], *[f"y:rel_rot:{a}" for a in "xyz"]])
    >>> d = with_point_displacements(m, {"top": np.array([0.0, 0.0, 2.0])})
    >>> float(d.C[list(d.output_labels).index("d:top:x"), 4])   # theta_y moves x at 2 m
    2.0
    """
    from ..models.kinematics import skew

    outs = list(model.output_labels)
    pos = [outs.index(f"y:rel_pos:{a}") for a in "xyz"]
    rot = [outs.index(f"y:rel_rot:{a}") for a in "xyz"]
    c, d = np.asarray(model.C, float), np.asarray(model.D, float)
    rows_c, rows_d, names = [c], [d], list(outs)
    for point, r in offsets.items():
        sk = skew(r)   # theta x r = -skew(r) theta
        rows_c.append(c[pos] - sk @ c[rot])
        rows_d.append(d[pos] - sk @ d[rot])
        names += [f"d:{point}:{a}" for a in "xyz"]
    return control.ss(model.A, model.B, np.vstack(rows_c), np.vstack(rows_d),
                      inputs=list(model.input_labels), outputs=names,
                      states=list(model.state_labels))


def with_design_points(config, model: control.StateSpace, spec: DesignSpec):
    """``model`` with the ``d:<point>:*`` outputs the design's rattlespace point penalties
    need (:func:`with_point_displacements`; unchanged when it has them or none is asked)."""
    penalties = spec.performance.rattlespace.points if spec.performance.rattlespace else []
    wanted = [p.point for p in [*penalties, *spec.lqg.point_weights]
              if f"d:{p.point}:x" not in list(model.output_labels)]
    if not wanted:
        return model
    from ..models import point_offsets

    offsets = point_offsets(config)
    return with_point_displacements(model, {p: offsets[p] for p in dict.fromkeys(wanted)})


def with_input_disturbance(model: control.StateSpace) -> control.StateSpace:
    """``model`` with inputs ``w:input:<coil>`` entering exactly like the coil currents."""
    ins = list(model.input_labels)
    if any(n.startswith("w:input:") for n in ins):
        return model
    coils = [i for i, n in enumerate(ins) if n.startswith("u:")]
    b = np.hstack([model.B, model.B[:, coils]])
    d = np.hstack([model.D, model.D[:, coils]])
    names = ins + ["w:input:" + ins[i].split(":", 1)[1] for i in coils]
    return control.ss(model.A, b, model.C, d, inputs=names, outputs=list(model.output_labels),
                      states=list(model.state_labels))


def build_generalized_plant(model: control.StateSpace, design: DesignSpec,
                            passthrough: tuple[str, ...] = ()) -> PartitionedPlant:
    """The partitioned generalized plant of ``design`` around the physical ``model``.

    Parameters
    ----------
    model : control.StateSpace
        Named physical model (docs/conventions.md).
    design : DesignSpec
        The ``design:`` section.
    passthrough : tuple of str
        Prefixes of model inputs and outputs that become w and z channels unweighted and
        first, under their own names (``("w:delta", "z:delta")``: the uncertainty channels of
        an :class:`~aris_ctl.design.uncertainty.UncertainModel`, for mu synthesis).

    Returns
    -------
    PartitionedPlant
        With the mixed channel split of ``design.mixed`` and a ``meta`` describing the groups.

    Raises
    ------
    ConfigError
        A requested signal group does not exist in the model.
    """
    b = _Builder(model)
    for prefix in passthrough:
        b.ext_in += [(n, n) for n in model.input_labels if n.startswith(prefix)]
        b.ext_out += [(n, n) for n in model.output_labels if n.startswith(prefix)]
    ax, rot = design.axes, design.rotations
    dist = design.disturbances
    for key, axes in (("a_in", ax), ("alpha_in", rot), ("a_d", ax), ("alpha_d", rot)):
        spec = getattr(dist, key)
        if spec is not None:
            b.add_input(_axes(_labels(model, f"w:{key}", "in"), axes), spec.weight, f"w:{key}")
    if dist.input is not None:
        model = with_input_disturbance(model)
        b.model = b.systems[0] = model
        b.add_input(_labels(model, "w:input", "in"), dist.input.weight, "w:input")
    controls = _labels(model, "u", "in")
    if not controls:
        raise ConfigError("design", "the model has no u.coil inputs")
    _add_performance(b, model, design, controls)
    for g in design.measurements:
        names = _labels(model, f"y:{g}", "out")
        names = _axes(names, rot if g == "rel_rot" else ax)
        if not names:
            raise ConfigError("design.measurements", f"the model has no y.{g} outputs", g)
        b.add_measurement(names, getattr(design.noise, g), g)
    sys = b.build(controls)
    plant = PartitionedPlant.from_statespace(sys)
    check_channel_lists(plant, design)
    return apply_channels(plant, design)


def _add_performance(b: _Builder, model, design: DesignSpec, controls: list[str]) -> None:
    perf = design.performance
    if perf.acceleration is not None:
        point = perf.acceleration.point
        names = _axes(_labels(model, f"a:{point}", "out"), design.axes)
        if not names:
            raise ConfigError("design.performance.acceleration.point",
                              f"the model has no a.{point} outputs", point)
        b.add_output(names, perf.acceleration.weight,
                     [f"z:acc:{n.split(':')[-1]}" for n in names])
    if perf.rattlespace is not None:
        names = _axes(_labels(model, "y:rel_pos", "out"), design.axes)
        b.add_output(names, perf.rattlespace.weight,
                     [f"z:rel_pos:{n.split(':')[-1]}" for n in names])
        if perf.rattlespace.rotation_weight is not None:
            names = _axes(_labels(model, "y:rel_rot", "out"), design.rotations)
            b.add_output(names, perf.rattlespace.rotation_weight,
                         [f"z:rel_rot:{n.split(':')[-1]}" for n in names])
        _add_point_outputs(b, model, perf.rattlespace.points,
                           "design.performance.rattlespace.points", lambda w: w)
    if perf.current is not None:
        b.add_output(controls, perf.current.weight,
                     [f"z:u:{c.split(':', 1)[1]}" for c in controls])


def _add_point_outputs(b: _Builder, model, penalties, key: str, as_weight) -> None:
    """z.point_pos.<point>.<axis>: each penalty's weight (``as_weight`` of it) on the model's
    ``d:<point>:*`` outputs (:func:`with_design_points`) on its axes."""
    for pen in penalties:
        names = _axes(_labels(model, f"d:{pen.point}", "out"), pen.axes)
        if not names:
            raise ConfigError(key, f"the design model has no d.{pen.point} outputs "
                              "(with_design_points)", pen.point)
        b.add_output(names, as_weight(pen.weight),
                     [f"z:point_pos:{pen.point}:{n.split(':')[-1]}" for n in names])


def _select(names: list[str], prefixes: list[str]) -> list[str] | None:
    if not prefixes:
        return None
    idx = sorted({i for p in prefixes for i in group(names, p)})
    return [names[i] for i in idx]


def _groups(names: list[str]) -> list[str]:
    """``w.a_in.x, w.a_in.y, w.n.acc.x`` -> ``w.a_in, w.n.acc``: the prefixes a list may use."""
    return list(dict.fromkeys(n.replace(":", ".").rsplit(".", 1)[0] for n in names))


def check_each_prefix(names: list[str], prefixes: list[str], key: str,
                      where: str = "the design plant") -> None:
    """Every entry of a signal-prefix list matches at least one of ``names`` (of ``where``).

    A typo in one entry would otherwise drop that channel silently while the other entries
    still match (``[w.a_dd, w.alpha_d]`` was the alpha_d channel alone).

    Raises
    ------
    ConfigError
        At ``key[i]`` for the first entry that matches nothing, listing the groups there are.
    """
    for i, prefix in enumerate(prefixes):
        if not group(names, prefix):
            raise ConfigError(f"{key}[{i}]", f"matches no signal of {where}; expected a prefix "
                              f"of one of {', '.join(_groups(names))}", prefix)


def check_channel_lists(plant: PartitionedPlant, design: DesignSpec) -> None:
    """The prefix lists of ``design.mixed`` and ``design.mu.performance`` against ``plant``.

    The mu performance channels are chosen among the design's own w and z (the uncertainty
    channels ``w.delta*`` / ``z.delta*`` never are: aris_ctl.synthesis.problem.mu_problem).
    """
    mixed = design.mixed
    lists = [("design.mixed.hinf", mixed.hinf, plant.w, plant.z)]
    if mixed.h2 is not None:
        lists.append(("design.mixed.h2", mixed.h2, plant.w, plant.z))
    own = lambda names: [n for n in names if not n.startswith(("w.delta", "z.delta"))]  # noqa: E731
    lists.append(("design.mu.performance", design.mu.performance, own(plant.w), own(plant.z)))
    for key, channel, w, z in lists:
        check_each_prefix(w, channel.inputs, f"{key}.inputs")
        check_each_prefix(z, channel.outputs, f"{key}.outputs")


def apply_channels(plant: PartitionedPlant, design: DesignSpec) -> PartitionedPlant:
    """Attach the mixed H2 / H-infinity channel split of ``design.mixed`` to ``plant``."""
    mixed = design.mixed
    chans = {}
    if mixed.h2 is not None:
        chans["h2_w"] = _select(plant.w, mixed.h2.inputs)
        chans["h2_z"] = _select(plant.z, mixed.h2.outputs)
    chans["hinf_w"] = _select(plant.w, mixed.hinf.inputs)
    chans["hinf_z"] = _select(plant.z, mixed.hinf.outputs)
    for key, val in chans.items():
        if val == []:
            raise ConfigError("design.mixed", f"{key}: no signal matches the prefixes")
    meta = {**plant.meta, "no_h2_channel": mixed.h2 is None,
            "gamma": mixed.gamma, "hinf_tolerance": design.hinf.tolerance,
            "pole_region": {"min_damping": mixed.min_damping,
                            "max_natural_frequency": mixed.max_natural_frequency}}
    return plant.with_blocks(meta=meta, **chans)


def design_from_config(config, model: control.StateSpace) -> PartitionedPlant:
    """Generalized plant of a loaded config (its ``design:`` section) around ``model``.

    Raises
    ------
    ConfigError
        ``config`` is not a loaded config (a path, a mapping, None), or a bad design key.
    """
    from ..config.loader import require_config
    from ..config.sections.design import parse_design

    require_config(config)

    section = getattr(config, "design", None)
    if isinstance(section, DesignSpec):
        spec = section
    else:
        spec = parse_design(section)
    plant = build_generalized_plant(with_design_points(config, model, spec), spec)
    return plant.with_blocks(meta={**plant.meta, "config": getattr(config, "name", "")})


def _lqg_weight(value):
    """An LQG intensity (number) as the constant amplitude weight sqrt(value); specs as is."""
    return float(np.sqrt(value)) if isinstance(value, (int, float)) else value


def lqg_generalized_plant(model: control.StateSpace, design: DesignSpec) -> PartitionedPlant:
    """Hampton's LQG problem as an H2 generalized plant.

    z = [W_i x_i ; W_r u], w = [W_j process inputs ; W_k sensor noise], y = model
    measurements + W_k v, where an intensity q (a number in ``design.lqg``) is the constant
    weight sqrt(q) and a weight spec is a filter (frequency-shaped cost, coloured noise; see
    :class:`~aris_ctl.config.sections.design.Lqg`). The closed-loop H2 norm squared of this
    plant is the LQG cost E[x'Qx + u'Ru] for white noises of the given intensities. Zero
    intensities drop their channel. D11 = 0 always: the cost reads states and currents, never
    the noise.
    """
    lq = design.lqg
    if "input" in lq.process_noise:
        model = with_input_disturbance(model)
    b = _Builder(model)
    for key, w in lq.process_noise.items():
        names = _labels(model, f"w:{key}", "in")
        if w != 0:
            b.add_input(names, _lqg_weight(w), f"w:{key}")
    for state, q in lq.state_weights.items():
        names = _labels(model, f"x:{state}", "out")
        if q != 0:
            b.add_output(names, _lqg_weight(q), ["z:" + n for n in names])
    _add_point_outputs(b, model, [p for p in lq.point_weights if p.weight != 0],
                       "design.lqg.point_weights", _lqg_weight)
    controls = _labels(model, "u", "in")
    b.add_output(controls, _lqg_weight(lq.current_weight),
                 [f"z:u:{c.split(':', 1)[1]}" for c in controls])
    for g in design.measurements:
        names = _labels(model, f"y:{g}", "out")
        b.add_measurement(names, _lqg_weight(lq.sensor_noise.get(g, 0.0)), g)
    plant = PartitionedPlant.from_statespace(b.build(controls))
    return plant.with_blocks(meta={**plant.meta, "lqg": lq.model_dump()})
