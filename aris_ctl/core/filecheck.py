"""What a model, plant or controller file must hold beyond consistent arrays.

* a bounded size, read from the archive's headers before anything is decompressed
  (:func:`check_npz_size`): a few hundred KB of zeros must not become gigabytes;
* its ``meta.kind`` (:func:`file_kind`), the kind the command expects (:func:`check_kind`);
* well-formed, unique signal names with the prefixes of that kind (:func:`check_names`);
* a ``meta`` whose keys have the types aris-ctl writes (:func:`check_meta`).

Every file aris-ctl writes names its kind. A file without ``meta.kind`` (or without a
``meta``: made by hand with ``np.savez``) is taken for what its signal names can only be --
``y.`` -> ``u.`` a controller, ``w.``, ``u.`` -> ``z.``, ``y.`` a generalized plant -- and
refused otherwise; a controller that names no config is judged with a warning saying so.
"""

from __future__ import annotations

import functools
import math
import re
import zipfile

from .errors import ConfigError

KINDS = ("model", "plant", "controller")
MAX_STATES = 2000   # ~10x the largest legitimate file (a few-hundred-state controller)
MAX_ENTRIES = MAX_STATES ** 2            # entries of one array: A of a 2000-state system
MAX_BYTES = 64 << 20                     # bytes of one array (A of 2000 states: 32 MB)
MAX_TOTAL_BYTES = 2 * MAX_BYTES          # of all arrays of a file
MAX_MEMBERS = 64                         # np.savez writes 6-10
MAX_MAGNITUDE = 1e100   # entries beyond ~1e150 overflow the products every analysis forms

# the prefixes of (input_names, output_names) by kind (docs/conventions.md)
PREFIXES = {"controller": (("y",), ("u",)), "plant": (("w", "u"), ("z", "y")),
            "model": (("u", "w"), ("x", "a", "y", "f"))}
_PART = re.compile(r"[^\s.:]+")   # a dotted part: no space, no '.', no ':' (python-control's)
_DOTTED = re.compile(r"[^\s.:]+(?:\.[^\s.:]+)*")   # parts joined by single dots


# --------------------------------------------------------------------------- sizes
def check_npz_size(path) -> None:
    """Refuse an archive whose arrays, as declared in its headers, are too large to read.

    Reads the zip directory and the header of each ``.npy`` member (shape and dtype), so
    nothing is decompressed beyond the first block of each member. An archive that is not a
    zip file is left to ``numpy.load`` (which reports it).

    Raises
    ------
    ConfigError
        Naming the array, its declared shape or size and the bound.
    """
    try:
        archive = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, ValueError):
        return
    with archive:
        members = archive.infolist()
        if len(members) > MAX_MEMBERS:
            raise ConfigError("", f"{path} holds {len(members)} arrays; an aris-ctl file has "
                              f"at most {MAX_MEMBERS}")
        total = 0
        for info in members:
            total += _member_bytes(archive, info, path)
            if total > MAX_TOTAL_BYTES:
                raise ConfigError("", f"{path}: its arrays add up to more than "
                                  f"{MAX_TOTAL_BYTES >> 20} MiB; at most that is read")


def _member_bytes(archive: zipfile.ZipFile, info: zipfile.ZipInfo, path) -> int:
    """Declared size in bytes of one member: its npy header's shape and dtype (what numpy
    allocates), then the zip directory's uncompressed size (what is decompressed)."""
    import numpy as np

    key = info.filename.removesuffix(".npy")
    try:
        with archive.open(info) as handle:
            version = np.lib.format.read_magic(handle)
            read = np.lib.format.read_array_header_1_0 if version == (1, 0) else \
                np.lib.format.read_array_header_2_0
            shape, _, dtype = read(handle)
    except Exception:  # not an npy member, a corrupt header, an unsupported compression
        raise ConfigError(key, f"cannot read {path} as an .npz file (member "
                          f"{info.filename!r} is not a NumPy array)") from None
    entries = math.prod(shape)
    if entries > MAX_ENTRIES or entries * dtype.itemsize > MAX_BYTES:
        raise ConfigError(key, f"{path}: array {key} declares shape {tuple(shape)} of "
                          f"{dtype} ({entries * dtype.itemsize / 2**20:.0f} MiB); at most "
                          f"{MAX_ENTRIES:,} entries and {MAX_BYTES >> 20} MiB (a "
                          f"{MAX_STATES}-state system) are read")
    if info.file_size > MAX_BYTES:   # more data than its shape needs
        raise ConfigError(key, f"{path}: array {key} is {info.file_size / 2**20:.0f} MiB "
                          f"uncompressed; at most {MAX_BYTES >> 20} MiB are read")
    return entries * dtype.itemsize


# --------------------------------------------------------------------------- kind
def file_kind(data: dict, source) -> str:
    """The kind of a loaded file: ``meta.kind``, or for an older controller of aris-ctl's
    Python API (``meta.versions`` names aris-ctl, no kind yet) the kind its signals show.

    Raises
    ------
    ConfigError
        ``meta.kind`` missing (and no aris-ctl version) or not one of :data:`KINDS`.
    """
    meta = data["meta"]
    if "kind" not in meta:
        # a hand-made file, or an older controller of the Python API: the signal names say
        # what it is when they can only be one thing (y. -> u.: a controller; w., u. ->
        # z., y.: a generalized plant); a model file always names its kind
        if _looks_like_controller(data):
            return "controller"
        if _looks_like_full_plant(data):
            return "plant"
        raise ConfigError("meta.kind", f"{source}: missing, and the signal names do not say "
                          "it (y. -> u.: a controller; w., u. -> z., y.: a plant); expected "
                          "'model', 'plant' or 'controller'")
    kind = meta["kind"]
    if not (isinstance(kind, str) and kind in KINDS):
        raise ConfigError("meta.kind", f"{source}: expected 'model', 'plant' or 'controller'",
                          kind)
    return kind


def _looks_like_controller(data: dict) -> bool:
    ins, outs = _names(data, "input_names"), _names(data, "output_names")
    return bool(ins and outs) and all(n.startswith("y.") for n in ins) and \
        all(n.startswith("u.") for n in outs)


def _looks_like_full_plant(data: dict) -> bool:
    ins, outs = _names(data, "input_names"), _names(data, "output_names")
    kinds_in = {n.split(".", 1)[0] for n in ins}
    kinds_out = {n.split(".", 1)[0] for n in outs}
    return kinds_in == {"w", "u"} and kinds_out == {"z", "y"}


def _names(data: dict, key: str) -> list[str]:
    names = data.get(key)
    return [n for n in names if isinstance(n, str)] if isinstance(names, list) else []


_WHAT = {"model": "a model file (build-model)", "plant": "a generalized plant (w, u -> z, y)",
         "controller": "a controller (y -> u)"}
_NOT = {"model": "a model (build-model)", "plant": "a generalized plant",
        "controller": "a controller (y -> u)"}


def check_kind(data: dict, kind: str, expected: str, source, option: str = "") -> None:
    """Refuse a file of another kind than the one the option reads.

    A file labelled a controller whose signals are a plant's (w. inputs or z. outputs) is
    called a plant: aris-ctl labelled its K.plant.npz so before 2026-12-24.

    Raises
    ------
    ConfigError
        Naming the option, the file, what it holds and what was expected.
    """
    if kind == "controller" and _looks_like_plant(data):   # our own K.plant.npz, older
        kind = "plant"
    what = _WHAT[kind]
    if kind == expected:
        return
    hint = "; expected a plant .npz, e.g. the K.plant.npz that synthesize writes beside K" \
        if expected == "plant" else ""
    raise ConfigError(option, f"{source} is {what}, not {_NOT[expected]}{hint}")


def _looks_like_plant(data: dict) -> bool:
    return any(n.startswith("w.") for n in data.get("input_names") or []) or \
        any(n.startswith("z.") for n in data.get("output_names") or [])


# --------------------------------------------------------------------------- names
def check_names(data: dict, kind: str, source) -> None:
    """Signal names unique, dotted and with the prefixes of ``kind`` (state names unique);
    a plant has w. then u. inputs and z. then y. outputs, at least one of each.

    Raises
    ------
    ConfigError
        Naming the name list, the offending name and what was expected.
    """
    where = f"{source}: "
    ins, outs = PREFIXES[kind]
    for array, prefixes in (("input_names", ins), ("output_names", outs),
                            ("state_names", None)):
        names, key = data.get(array), f"{kind}.{array}"   # as the check names them
        if names is None:
            continue
        if not names and array != "state_names":
            raise ConfigError(key, f"{where}no signals; a {kind} file has at least one")
        for i, name in enumerate(names):
            _check_form(name, prefixes, kind, f"{key}[{i}]", where)
        _unique(names, key, where)
        if kind == "plant" and prefixes is not None:
            _ordered(names, prefixes, key, where)


@functools.cache
def name_pattern(prefixes: tuple[str, ...] | None = None) -> re.Pattern:
    """The compiled form of a dotted signal name (parts without spaces, '.' or ':') whose
    first part is one of ``prefixes`` followed by at least one more part (None: any name)."""
    if prefixes is None:
        return _DOTTED
    heads = "|".join(re.escape(p) for p in prefixes)
    return re.compile(rf"(?:{heads})(?:\.{_PART.pattern})+")


def dotted_name_ok(name, prefixes=None) -> bool:
    """True for a name :func:`name_pattern` of ``prefixes`` matches (text only)."""
    return isinstance(name, str) and bool(name_pattern(
        None if prefixes is None else tuple(prefixes)).fullmatch(name))


def _check_form(name: str, prefixes, kind: str, key: str, where: str) -> None:
    if dotted_name_ok(name, prefixes):
        return
    form = " or ".join(f"'{p}.<name>'" for p in prefixes) if prefixes else "a dotted name"
    raise ConfigError(key, f"{where}expected {form} in a {kind} file (dotted parts without "
                      "spaces or ':')", name)


def _unique(names: list[str], key: str, where: str) -> None:
    first = {}
    for i, name in enumerate(names):
        if name in first:
            raise ConfigError(key, f"{where}signal names must be unique: {name!r} names "
                              f"signals {first[name]} and {i}")
        first[name] = i


def _ordered(names: list[str], prefixes: tuple[str, str], key: str, where: str) -> None:
    """A plant's w. (z.) signals first, then its u. (y.) signals, at least one of each."""
    kinds = [n.split(".", 1)[0] for n in names]
    for prefix in prefixes:
        if prefix not in kinds:
            raise ConfigError(key, f"{where}no '{prefix}.' signal: a generalized plant has "
                              "w. and u. inputs and z. and y. outputs")
    if prefixes[0] in kinds[kinds.index(prefixes[1]):]:
        raise ConfigError(key, f"{where}'{prefixes[0]}.' signals must come before "
                          f"'{prefixes[1]}.' signals")


# --------------------------------------------------------------------------- meta
def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _optional(test):
    return lambda v: v is None or test(v)


def _text(v) -> bool:
    return isinstance(v, str)


def _name(v) -> bool:
    return isinstance(v, str) and v != ""


def _flag(v) -> bool:
    return isinstance(v, bool)


def _mapping(v) -> bool:
    return isinstance(v, dict)


def _texts(v) -> bool:
    return isinstance(v, list) and all(isinstance(x, str) for x in v)


def _positive(v) -> bool:
    return _number(v) and v > 0


def _nonnegative(v) -> bool:
    return _number(v) and v >= 0


def _count(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _tolerance(v) -> bool:
    return _number(v) and 1e-12 <= v <= 1.0


def _region(v) -> bool:
    if not isinstance(v, dict) or set(v) - {"min_damping", "max_natural_frequency"}:
        return False
    zeta, wmax = v.get("min_damping"), v.get("max_natural_frequency")
    return (zeta is None or (_number(zeta) and 0 <= zeta <= 1)) and \
        (wmax is None or _positive(wmax))


# key -> (test, what was expected); the keys aris-ctl's writers put in each kind of file
# (other keys, e.g. notes of the user, are kept as they are)
_COMMON = {
    "config_name": (_name, "the name of the config the file was made from (text)"),
    "config_sha256": (_text, "the config's SHA-256 (text)"),
    "method": (_name, "a synthesis method (text)"),
    "design": (_mapping, "the config's design section (a mapping)"),
    "versions": (_mapping, "package versions (a mapping)"),
    "aris_ctl_version": (_name, "a version (text)"),
}
_SPECS = {
    "controller": {
        "gamma": (_optional(_positive), "a positive, finite H-infinity bound or null"),
        "h2_norm": (_optional(_nonnegative), "a norm (a finite number >= 0) or null"),
        "hinf_norm": (_optional(_nonnegative), "a norm (a finite number >= 0) or null"),
        "max_real_pole": (_optional(_number), "a finite number (1/s) or null"),
        "closed_loop_stable": (_flag, "true or false"),
        "meets_requirements": (_flag, "true or false"),
        "failed_requirements": (_texts, "a list of requirement names"),
        "controller_order": (_count, "a number of states (an integer >= 0)"),
        "solve_seconds": (_nonnegative, "a time in s (a finite number >= 0)"),
        "discrete": (_flag, "true or false"),
        "plant_file": (_text, "a file name (text)"),
        "source_file": (_text, "a file name (text)"),
        "source_sha256": (_text, "a SHA-256 (text)"),
        "export": (_mapping, "the export summary (a mapping)"),
    },
    "plant": {
        "gamma": (_optional(_positive), "a positive, finite H-infinity bound or null"),
        "no_h2_channel": (_flag, "true or false"),
        "hinf_tolerance": (_optional(_tolerance), "a relative tolerance in [1e-12, 1] or null"),
        "pole_region": (_region, "{min_damping: null or a number in [0, 1], "
                                 "max_natural_frequency: null or a positive number (rad/s)}"),
        "config": (_text, "a config name (text)"),
        "lqg": (_mapping, "the LQG options (a mapping)"),
        "mu": (_mapping, "the mu synthesis options (a mapping)"),
        "mu_structure": (_mapping, "the uncertainty block structure (a mapping)"),
        "mixsyn_inputs": (_texts, "a list of signal prefixes"),
        "mixsyn_outputs": (_texts, "a list of signal prefixes"),
        "mixsyn_plant_inputs": (_texts, "a list of signal names"),
        "mixsyn_plant_outputs": (_texts, "a list of signal names"),
    },
    "model": {
        "config_source": (_text, "the config's file name (text)"),
        "units": (_text, "a unit system (text)"),
        "system": (_name, "'mim' or 'aris'"),
        "state_set": (_name, "a state set (text)"),
        "bias_mode": (_name, "a bias mode (text)"),
        "filter_corner_rad_s": (_optional(_positive), "a positive frequency (rad/s) or null"),
        "actuation": (_optional(_mapping), "a mapping or null"),
        "state_point_umbilical": (_optional(_text), "an umbilical name or null"),
    },
}


def check_meta(meta: dict, kind: str, source) -> None:
    """Each key aris-ctl writes in a ``kind`` file has the type it writes.

    Raises
    ------
    ConfigError
        ``meta.<key>``: the file, what was expected and the value.
    """
    for key, (test, expected) in {**_COMMON, **_SPECS[kind]}.items():
        if key in meta and not test(meta[key]):
            null = ", got null" if meta[key] is None else ""   # None is not echoed
            raise ConfigError(f"meta.{key}", f"{source}: expected {expected}{null}", meta[key])


__all__ = ["KINDS", "MAX_MAGNITUDE", "check_npz_size", "file_kind", "check_kind",
           "check_names", "check_meta"]
