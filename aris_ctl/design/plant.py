"""Partitioned generalized plants ``P = [[P11, P12], [P21, P22]]``.

A :class:`PartitionedPlant` holds

.. math::

    \\dot x = A x + B_1 w + B_2 u, \\quad z = C_1 x + D_{11} w + D_{12} u,
    \\quad y = C_2 x + D_{21} w + D_{22} u

with the names of every w, u, z and y signal (dotted file spelling, ``w.a_in.x``) and, for
mixed H2/H-infinity synthesis, optional subsets of the w and z names that form the H2 and the
H-infinity channel. Every block size is checked when the plant is built.

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 1989.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from ..core.errors import ConfigError
from ..core.filecheck import name_pattern
from ..core.io import load_npz, save_npz
from ..core.signals import from_ct, from_ct_list, to_ct_list

_PREFIX = {"w": "w.", "u": "u.", "z": "z.", "y": "y."}


_BLOCKS = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")


def _checked_block(name: str, value, shape: tuple[int, int], n: int,
                   sizes: dict[str, int]) -> np.ndarray:
    """Block ``name`` as a float array of ``shape`` with finite entries.

    Raises
    ------
    ConfigError
        Naming the block: its size (with the plant's sizes) or non-finite entries.
    """
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == shape:
        arr = value   # what _as2d returns for it (np.asarray does not copy a float array)
    else:
        arr = _as2d(_real(name, value), *shape)
    if arr.shape != shape:
        raise ConfigError(name, f"block {name} must be {shape[0]}x{shape[1]} "
                          f"(n={n}, nw={sizes['w']}, nu={sizes['u']}, "
                          f"nz={sizes['z']}, ny={sizes['y']}), got "
                          f"{'x'.join(map(str, arr.shape))}")
    if not np.isfinite(arr).all():
        raise ConfigError(name, f"block {name} has non-finite entries")
    return arr


def _real(name: str, value):
    """``value`` as a real array: numbers only (a complex entry with a non-zero imaginary
    part is refused, not cut to its real part as ``np.asarray(dtype=float)`` does).

    Raises
    ------
    ConfigError
        Naming the block.
    """
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    try:
        arr = np.asarray(value)
        if np.iscomplexobj(arr):
            if np.any(arr.imag != 0):
                raise ConfigError(name, f"block {name} has complex entries; a state-space "
                                  "plant is real")
            arr = arr.real
        return arr.astype(float, copy=False)
    except (TypeError, ValueError):
        raise ConfigError(name, f"block {name} must be a matrix of real numbers",
                          type(value).__name__) from None


def _continuous(sys) -> None:
    """Refuse a discrete-time StateSpace: a PartitionedPlant is continuous-time (every
    synthesis method solves continuous Riccati equations and judges s-plane stability), and
    a z-domain A read as an s-domain one is another plant (a mode at z = 0.95 is stable,
    at s = 0.95 unstable).

    Raises
    ------
    ConfigError
        ``plant``, with the sample time.
    """
    if getattr(sys, "isdtime", None) is not None and sys.isdtime(strict=True):
        raise ConfigError("plant", "a discrete-time StateSpace (dt given); a generalized "
                          "plant is continuous-time: give the continuous-time plant (the "
                          "model before sampling) and discretize the controller after "
                          "(aris-ctl export)", sys.dt)


def _count_names(sys, nw: int, nz: int) -> list[list[str]]:
    """[w, u, z, y] names of a StateSpace split by counts: its own when each is a name of
    its part (unique within it), else ``w.1``, ``u.1``, ... for all four."""
    ins, outs = from_ct_list(sys.input_labels), from_ct_list(sys.output_labels)
    own = dict(zip("wuzy", [ins[:nw], ins[nw:], outs[:nz], outs[nz:]], strict=True))
    if all(len(set(group)) == len(group) and all(name_pattern((key,)).fullmatch(n)
                                                 for n in group)
           for key, group in own.items()):
        return list(own.values())
    return [[f"{key}.{i + 1}" for i in range(len(group))] for key, group in own.items()]


def _checked_names(key: str, names) -> list[str]:
    """The ``key`` signal names in dotted spelling: a list of text, each ``<key>.<name>``
    (colon spelling accepted), none twice; what :meth:`PartitionedPlant.save` writes must
    be what :meth:`PartitionedPlant.load` reads, and the prefix is how a StateSpace's
    signals are told apart.

    Raises
    ------
    ConfigError
        ``<key>[i]`` and the name, or ``key`` and a name given twice.
    """
    if isinstance(names, str) or not hasattr(names, "__iter__"):
        raise ConfigError(key, f"expected a list of {key} signal names", names)
    given = list(names)
    names = [from_ct(n) if isinstance(n, str) else n for n in given]
    form = name_pattern((key,))
    for i, name in enumerate(names):
        if not (isinstance(name, str) and form.fullmatch(name)):
            raise ConfigError(f"{key}[{i}]", f"expected a signal name '{key}.<name>' (dotted "
                              "or colon parts without spaces)", given[i])
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise ConfigError(key, f"duplicate {key} signal names", twice)
    return names


def _as2d(value, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.size == 0 and rows is not None and cols is not None:
        return np.zeros((rows, cols))
    return np.atleast_2d(arr)


@dataclass(frozen=True, eq=False)
class PartitionedPlant:
    """A generalized plant with named, size-checked blocks.

    Parameters
    ----------
    A, B1, B2, C1, C2, D11, D12, D21, D22 : array_like
        State-space blocks (``n`` states, ``nw``/``nu`` inputs, ``nz``/``ny`` outputs).
    w, u, z, y : list of str
        Signal names (dotted or colon spelling; stored dotted).
    h2_w, h2_z, hinf_w, hinf_z : list of str, optional
        Channel subsets for mixed synthesis (names among ``w`` and ``z``).
    meta : dict
        Free-form provenance, written as JSON.

    Raises
    ------
    ConfigError
        A block has the wrong size (the message names the block) or a channel name is unknown.
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    w: list[str]
    u: list[str]
    z: list[str]
    y: list[str]
    h2_w: list[str] | None = None
    h2_z: list[str] | None = None
    hinf_w: list[str] | None = None
    hinf_z: list[str] | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        for key in ("w", "u", "z", "y"):
            object.__setattr__(self, key, _checked_names(key, getattr(self, key)))
        a = _real("A", self.A)
        n = np.atleast_2d(a).shape[0] if a.size else 0
        sizes = {"w": len(self.w), "u": len(self.u), "z": len(self.z), "y": len(self.y)}
        shapes = {"A": (n, n), "B1": (n, sizes["w"]), "B2": (n, sizes["u"]),
                  "C1": (sizes["z"], n), "C2": (sizes["y"], n),
                  "D11": (sizes["z"], sizes["w"]), "D12": (sizes["z"], sizes["u"]),
                  "D21": (sizes["y"], sizes["w"]), "D22": (sizes["y"], sizes["u"])}
        for name, shape in shapes.items():
            object.__setattr__(self, name, _checked_block(name, getattr(self, name), shape,
                                                          n, sizes))
        for key, pool in (("h2_w", "w"), ("hinf_w", "w"), ("h2_z", "z"), ("hinf_z", "z")):
            sub = getattr(self, key)
            if sub is None:
                continue
            sub = from_ct_list(sub)
            unknown = [s for s in sub if s not in getattr(self, pool)]
            if unknown:
                raise ConfigError(key, f"channel names not among the {pool} signals", unknown)
            object.__setattr__(self, key, sub)

    # ----------------------------------------------------------------- sizes and views
    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def sizes(self) -> dict[str, int]:
        return {"n": self.n, "nw": len(self.w), "nu": len(self.u), "nz": len(self.z),
                "ny": len(self.y)}

    @property
    def B(self) -> np.ndarray:
        return np.hstack([self.B1, self.B2])

    @property
    def C(self) -> np.ndarray:
        return np.vstack([self.C1, self.C2])

    @property
    def D(self) -> np.ndarray:
        return np.block([[self.D11, self.D12], [self.D21, self.D22]])

    def channel(self, which: str) -> tuple[list[int], list[int]]:
        """Indices (into w, z) of the ``"h2"`` or ``"hinf"`` channel (all if not given)."""
        ws = getattr(self, f"{which}_w")
        zs = getattr(self, f"{which}_z")
        wi = list(range(len(self.w))) if ws is None else [self.w.index(s) for s in ws]
        zi = list(range(len(self.z))) if zs is None else [self.z.index(s) for s in zs]
        return wi, zi

    def subplant(self, w_idx: list[int], z_idx: list[int]) -> PartitionedPlant:
        """The plant restricted to some w and z signals (same u, y, states)."""
        return PartitionedPlant(
            self.A, self.B1[:, w_idx], self.B2, self.C1[z_idx, :], self.C2,
            self.D11[np.ix_(z_idx, w_idx)], self.D12[z_idx, :], self.D21[:, w_idx], self.D22,
            [self.w[i] for i in w_idx], self.u, [self.z[i] for i in z_idx], self.y,
            meta=dict(self.meta))

    def with_blocks(self, **blocks) -> PartitionedPlant:
        """A copy with some blocks (or names, channels, meta) replaced.

        Blocks of their old sizes are checked alone (finite, that size): the names and
        channels are those of this plant, checked already (a third of a small synthesis's
        set-up went into checking them again); anything else goes through the constructor.
        """
        if blocks.keys() <= set(_BLOCKS) and all(
                np.shape(v) == getattr(self, k).shape for k, v in blocks.items()):
            new = object.__new__(type(self))   # copy.copy's result, without its protocol
            new.__dict__.update(self.__dict__)
            sizes = {"w": len(self.w), "u": len(self.u), "z": len(self.z), "y": len(self.y)}
            for name, value in blocks.items():
                object.__setattr__(new, name, _checked_block(
                    name, value, getattr(self, name).shape, self.n, sizes))
            return new
        keys = _BLOCKS + ("w", "u", "z", "y", "h2_w", "h2_z", "hinf_w", "hinf_z", "meta")
        args = {k: blocks.get(k, getattr(self, k)) for k in keys}
        return PartitionedPlant(**args)

    # ------------------------------------------------------------------ conversions
    def to_statespace(self) -> control.StateSpace:
        """A named python-control StateSpace (inputs w then u, outputs z then y)."""
        return control.ss(self.A, self.B, self.C, self.D,
                          inputs=to_ct_list(self.w + self.u),
                          outputs=to_ct_list(self.z + self.y),
                          states=[f"xp{i}" for i in range(self.n)])

    @classmethod
    def from_statespace(cls, sys: control.StateSpace, **channels) -> PartitionedPlant:
        """Split a named StateSpace by signal prefix (``w:``/``u:`` inputs, ``z:``/``y:`` outputs).

        Raises
        ------
        ConfigError
            A signal name has none of the prefixes, or the inputs/outputs are not ordered
            w before u and z before y.
        """
        _continuous(sys)
        ins = from_ct_list(sys.input_labels)
        outs = from_ct_list(sys.output_labels)
        wi, ui = _split(ins, "w", "u", "inputs")
        zi, yi = _split(outs, "z", "y", "outputs")
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        return cls(A, B[:, wi], B[:, ui], C[zi, :], C[yi, :], D[np.ix_(zi, wi)],
                   D[np.ix_(zi, ui)], D[np.ix_(yi, wi)], D[np.ix_(yi, ui)],
                   [ins[i] for i in wi], [ins[i] for i in ui], [outs[i] for i in zi],
                   [outs[i] for i in yi], **channels)

    @classmethod
    def from_counts(cls, sys: control.StateSpace, nmeas: int, ncon: int) -> PartitionedPlant:
        """Partition a StateSpace by counts, as ``control.hinfsyn(P, nmeas, ncon)`` and MATLAB:
        the last ``ncon`` inputs are u, the last ``nmeas`` outputs y.

        The signals keep the StateSpace's names when every one of them is a name of its
        part (``w:``... for the first inputs, ``u:``... for the last ``ncon``, ``z:``/``y:``
        outputs; e.g. :meth:`to_statespace`'s), so the controller connects by name; else
        they are named ``w.1..``, ``u.1..``, ``z.1..``, ``y.1..``.

        Raises
        ------
        ConfigError
            ``nmeas`` or ``ncon`` is not an integer in [1, outputs - 1] / [1, inputs - 1].

        Examples
        --------
        >>> import control
        >>> P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
        >>> p = PartitionedPlant.from_counts(P, nmeas=1, ncon=1)
        >>> p.w, p.u, p.z, p.y
        (['w.1'], ['u.1'], ['z.1'], ['y.1'])
        """
        _continuous(sys)
        n_in, n_out = sys.ninputs, sys.noutputs
        for key, value, total in (("ncon", ncon, n_in), ("nmeas", nmeas, n_out)):
            if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool)
                    and 1 <= value < total):
                raise ConfigError(key, f"must be an integer in [1, {total - 1}] (the plant has "
                                  f"{total} {'inputs' if key == 'ncon' else 'outputs'})", value)
        A, B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (sys.A, sys.B, sys.C,
                                                                          sys.D))
        nw, nz = n_in - ncon, n_out - nmeas
        names = _count_names(sys, nw, nz)
        return cls(A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:],
                   D[nz:, :nw], D[nz:, nw:], *names)

    def save(self, path: str | Path, meta: dict | None = None) -> None:
        """Write the plant .npz of docs/conventions.md (atomically), labelled ``kind: plant``
        with the aris-ctl version (a file without its kind is refused on reading)."""
        from ..core.version import __version__

        arrays = {"A": self.A, "B": self.B, "C": self.C, "D": self.D,
                  "input_names": np.array(self.w + self.u),
                  "output_names": np.array(self.z + self.y)}
        for key, fname in (("h2_w", "h2_inputs"), ("h2_z", "h2_outputs"),
                           ("hinf_w", "hinf_inputs"), ("hinf_z", "hinf_outputs")):
            if getattr(self, key) is not None:
                arrays[fname] = np.array(getattr(self, key), dtype=str)
        save_npz(path, meta={**self.meta, **(meta or {}), "kind": "plant",
                             "aris_ctl_version": __version__}, **arrays)

    @classmethod
    def load(cls, path: str | Path, option: str = "--plant") -> PartitionedPlant:
        """Read a plant .npz (see :meth:`save`).

        Raises
        ------
        ConfigError
            The file is missing or malformed (arrays, names, meta: see
            :func:`~aris_ctl.core.io.load_npz`), not a plant, or its mu options or block
            structure do not fit it.
        """
        data = load_npz(path, required=("A", "B", "C", "D", "input_names", "output_names"),
                        kind="plant", option=option)
        _check_mu_meta(data, path)
        A = _as2d(data["A"])
        n = A.shape[0] if A.size else 0
        ins, outs = list(data["input_names"]), list(data["output_names"])
        B = _as2d(data["B"], n, len(ins))
        C = _as2d(data["C"], len(outs), n)
        D = _as2d(data["D"], len(outs), len(ins))
        sys = _Raw(A.reshape(n, n), B, C, D, ins, outs)
        ch = {k: data.get(f) for k, f in (("h2_w", "h2_inputs"), ("h2_z", "h2_outputs"),
                                          ("hinf_w", "hinf_inputs"), ("hinf_z", "hinf_outputs"))}
        return cls.from_statespace(sys, meta=data["meta"], **ch)

    @classmethod
    def from_compleib_json(cls, path: str | Path) -> PartitionedPlant:
        """Load a COMPleib problem (``B`` is B2 and ``C`` is C2 in MATLAB naming)."""
        data = json.loads(Path(path).read_text())
        nx, nw, nu, nz, ny = (int(data[k]) for k in ("nx", "nw", "nu", "nz", "ny"))

        def m(key, r, c):
            return _as2d(data[key], r, c)

        return cls(m("A", nx, nx), m("B1", nx, nw), m("B", nx, nu), m("C1", nz, nx),
                   m("C", ny, nx), m("D11", nz, nw), m("D12", nz, nu), m("D21", ny, nw),
                   m("D22", ny, nu), [f"w.{i + 1}" for i in range(nw)],
                   [f"u.{i + 1}" for i in range(nu)], [f"z.{i + 1}" for i in range(nz)],
                   [f"y.{i + 1}" for i in range(ny)],
                   meta={"source": "COMPleib", "name": data.get("name", Path(path).stem)})


def _check_mu_meta(data: dict, path) -> None:
    """``meta.mu`` valid mu options and ``meta.mu_structure`` blocks that fill the w and z
    channels they claim (what :func:`aris_ctl.synthesis.problem.mu_problem` writes).

    Raises
    ------
    ConfigError
        ``meta.mu...`` or ``meta.mu_structure``: the file, what was expected, the value.
    """
    from ..core.errors import validation_to_config_error

    meta = data["meta"]
    if "mu" in meta:
        import pydantic

        from ..config.sections.design import MuOptions

        try:
            MuOptions.model_validate(meta["mu"])
        except pydantic.ValidationError as exc:
            err = validation_to_config_error(exc, "meta.mu", MuOptions)
            raise ConfigError(err.path, f"{path}: {err.message}", err.value, err.entry) from None
    s = meta.get("mu_structure")
    if s is None:
        return
    nw = sum(n.startswith("w.") for n in data["input_names"])
    nz = sum(n.startswith("z.") for n in data["output_names"])
    if not _structure_fits(s, nw, nz):
        raise ConfigError("meta.mu_structure", f"{path}: expected {{blocks: [[size >= 1, "
                          "'real' or 'complex'], ...], n_perf_z, n_perf_w}} whose blocks and "
                          f"performance channels add up to the plant's {nw} w and {nz} z "
                          "signals", s)


def _structure_fits(s, nw: int, nz: int) -> bool:
    def count(v):
        return isinstance(v, int) and not isinstance(v, bool) and v >= 0

    blocks = s.get("blocks") if isinstance(s, dict) else None
    if not isinstance(blocks, list) or not all(
            isinstance(b, list) and len(b) == 2 and count(b[0]) and b[0] >= 1
            and b[1] in ("real", "complex") for b in blocks):
        return False
    n_delta = sum(b[0] for b in blocks)
    zp, wp = s.get("n_perf_z"), s.get("n_perf_w")
    return count(zp) and count(wp) and n_delta + wp == nw and n_delta + zp == nz


class _Raw:
    """Minimal StateSpace-like holder used when reading files."""

    def __init__(self, A, B, C, D, ins, outs):
        self.A, self.B, self.C, self.D = A, B, C, D
        self.input_labels, self.output_labels = ins, outs


def _split(names: list[str], first: str, second: str, what: str) -> tuple[list[int], list[int]]:
    a = [i for i, s in enumerate(names) if s.startswith(_PREFIX[first])]
    b = [i for i, s in enumerate(names) if s.startswith(_PREFIX[second])]
    other = [names[i] for i in range(len(names)) if i not in a and i not in b]
    if other:
        raise ConfigError(what, f"signal names must start with '{first}.' or '{second}.'",
                          other)
    if a and b and max(a) > min(b):
        raise ConfigError(what, f"'{first}.' signals must come before '{second}.' signals")
    return a, b


def save_plant(plant: PartitionedPlant, path: str | Path, meta: dict | None = None) -> None:
    """Write ``plant`` to ``path`` (plant .npz of docs/conventions.md)."""
    plant.save(path, meta)


def load_plant(path: str | Path, option: str = "--plant") -> PartitionedPlant:
    """Read a plant .npz written by :func:`save_plant` (errors name ``option``)."""
    return PartitionedPlant.load(path, option)


def names_ct(names: list[str]) -> list[str]:
    """Colon spelling of dotted names (helper for interconnections)."""
    return to_ct_list(names)


__all__ = ["PartitionedPlant", "save_plant", "load_plant", "from_ct"]
