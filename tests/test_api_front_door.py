"""The Python API's front door: ``aris_ctl.synthesize`` and ``PartitionedPlant`` refuse bad
input with a ConfigError naming the option or block, the value and what was expected; what
they accept they design as python-control would (independent references)."""

import control
import numpy as np
import pytest

import aris_ctl
from aris_ctl.core.errors import ConfigError, Infeasible
from aris_ctl.testing import catalog

from .conftest import ROOT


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


@pytest.mark.parametrize("dt", [0.01, True])
@pytest.mark.parametrize("by", ["counts", "names"])
def test_a_discrete_time_statespace_is_refused(dt, by):
    """A sampled plant's A is a z-domain matrix: read as continuous it is another plant (the
    random plant of seed 3 at dt = 0.01 was designed without a word: 'closed loop stable',
    while the sampled loop with that controller stepped at dt has a pole at |z| = 2.37)."""
    p = catalog.random_plant(6, seed=3)
    P = p.to_statespace()
    Pd = control.c2d(P, 0.01) if dt is not True else control.ss(P.A, P.B, P.C, P.D, True)
    Pd = control.ss(Pd.A, Pd.B, Pd.C, Pd.D, Pd.dt, inputs=P.input_labels,
                    outputs=P.output_labels)
    counts = (len(p.y), len(p.u)) if by == "counts" else (None, None)
    with pytest.raises(ConfigError, match="discrete-time") as err:
        aris_ctl.synthesize(Pd, *counts, method="h2")
    assert err.value.path == "plant" and err.value.value == Pd.dt
    # the continuous plant of the same signals is designed (dt = 0 and dt = None)
    for cont in (P, control.ss(P.A, P.B, P.C, P.D, None, inputs=P.input_labels,
                               outputs=P.output_labels)):
        assert aris_ctl.synthesize(cont, *counts, method="h2").closed_loop_stable


@pytest.mark.parametrize("nmeas, ncon", [(True, 1), (2, True), (np.True_, 1)])
def test_counts_are_integers_not_booleans(sdof, nmeas, ncon):
    with pytest.raises(ConfigError, match="must be an integer"):
        aris_ctl.synthesize(sdof.to_statespace(), nmeas, ncon, method="h2")


@pytest.mark.parametrize("empty", ["w", "u", "z", "y"])
def test_a_plant_without_one_signal_group_is_refused(empty):
    """A plant with no u (or no y, w, z) gave a '1 y -> 0 u' controller; plant files and
    from_counts need at least one signal of each group, so does synthesize."""
    sizes = {"w": 1, "u": 1, "z": 1, "y": 1, empty: 0}
    nw, nu, nz, ny = (sizes[k] for k in "wuzy")
    z = np.zeros
    p = aris_ctl.PartitionedPlant(
        -np.eye(1), np.ones((1, nw)), np.ones((1, nu)), np.ones((nz, 1)), np.ones((ny, 1)),
        z((nz, nw)), np.ones((nz, nu)), np.ones((ny, nw)), z((ny, nu)),
        [f"w.{i}" for i in range(nw)], [f"u.{i}" for i in range(nu)],
        [f"z.{i}" for i in range(nz)], [f"y.{i}" for i in range(ny)])
    with pytest.raises(ConfigError, match="at least one w, u, z and y") as err:
        aris_ctl.synthesize(p, method="h2")
    assert err.value.path == empty


def test_a_transfer_function_is_refused_with_the_conversion():
    G = control.tf([1.0], [1.0, 1.0])
    with pytest.raises(ConfigError, match=r"control\.ss"):
        aris_ctl.synthesize(G, 1, 1)


def _blocks(**names):
    one = [[1.0]]
    blocks = dict(A=[[-1.0]], B1=one, B2=one, C1=one, C2=one, D11=[[0.0]], D12=one, D21=one,
                  D22=[[0.0]], w=["w.a"], u=["u.a"], z=["z.a"], y=["y.a"])
    return {**blocks, **names}


@pytest.mark.parametrize("key, names", [
    ("w", ["u.a"]), ("u", ["w.a"]), ("z", ["y.a"]), ("y", ["u.a"]), ("w", ["d"]),
    ("w", [1]), ("y", ["y.a b"]), ("z", ["z."]), ("u", "u.a")])
def test_signal_names_need_their_groups_prefix(key, names, tmp_path):
    """A plant whose names lack their group's prefix was accepted, designed (a controller
    driving 'w:a'), saved, and then refused by its own load: now refused when built."""
    with pytest.raises(ConfigError, match=f"{key}.<name>|list of {key}") as err:
        aris_ctl.PartitionedPlant(**_blocks(**{key: names}))
    assert err.value.path.startswith(key)


def test_names_of_a_built_plant_survive_its_file(tmp_path):
    p = aris_ctl.PartitionedPlant(**_blocks(w=["w:a_in:x"], y=["y.acc.x"]))
    assert p.w == ["w.a_in.x"]
    p.save(tmp_path / "P.npz")
    q = aris_ctl.PartitionedPlant.load(tmp_path / "P.npz")
    assert (q.w, q.u, q.z, q.y) == (p.w, p.u, p.z, p.y)


@pytest.mark.parametrize("block, value, match", [
    ("A", [[-1.0 + 1.0j]], "complex entries"), ("B2", np.array([[1.0 + 1e-3j]]), "complex"),
    ("A", "abc", "real numbers"), ("C1", [[1.0, [2.0]]], "real numbers"),
    ("D12", [[None]], "non-finite|real numbers"), ("A", np.zeros((1, 1, 1)), "got 1x1x1")])
def test_blocks_must_be_real_matrices(block, value, match):
    """A complex or non-numeric block raised TypeError / ValueError (a complex numpy block
    would lose its imaginary part with a warning); a 3-D block was reported as '1x1'."""
    with pytest.raises(ConfigError, match=match) as err:
        aris_ctl.PartitionedPlant(**_blocks(**{block: value}))
    assert err.value.path == block


def test_a_complex_block_with_zero_imaginary_part_is_its_real_part():
    p = aris_ctl.PartitionedPlant(**_blocks(A=np.array([[-2.0 + 0.0j]])))
    assert p.A.dtype == np.float64 and p.A[0, 0] == -2.0


@pytest.mark.parametrize("method, option", [
    ("h2", ["--gamma", "5"]), ("lqg", ["--tol", "1e-3"]),
    ("mu", ["--allow-unstable"])])   # mu takes no --allow-unstable (always a stable loop)
def test_cli_names_a_refused_option_as_typed(sdof, tmp_path, method, option):
    """The CLI said 'gamma: h2 takes no option 'gamma'; expected one of ['allow_unstable',
    'cancel_d11']': the API's keywords, which the command does not have."""
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    plant = tmp_path / "P.npz"
    sdof.save(plant)
    result = CliRunner().invoke(app, ["synthesize", method, "--plant", str(plant), *option])
    assert result.exit_code == 2
    line = result.output.strip().splitlines()[-1]
    assert line == f"aris-ctl: error: {option[0]}: {method} takes no {option[0]}"


def test_a_named_statespace_split_by_counts_keeps_its_names():
    """README's flow (plant.to_statespace(), then synthesize by counts) gave a controller
    on 'y:1'.. -> 'u:1'..: run_check refused it ('controller.input_names: not outputs of the
    model'); the names of a StateSpace whose parts carry their prefixes are kept now."""
    config = aris_ctl.load_config(ROOT / "configs" / "mim.yaml")
    model = aris_ctl.build_model(config)
    by_config, plant = aris_ctl.synthesize_from_config("h2", config, model)
    P = plant.to_statespace()
    r = aris_ctl.synthesize(P, nmeas=len(plant.y), ncon=len(plant.u), method="h2")
    assert r.K.input_labels == by_config.K.input_labels
    assert r.K.output_labels == by_config.K.output_labels
    assert r.h2_norm == pytest.approx(by_config.h2_norm, rel=1e-9)
    assert aris_ctl.run_check(config, model, r.K).ok


@pytest.mark.parametrize("nmeas, ncon", [(1, 1), (3, 1), (2, 2)])
def test_counts_that_cut_across_the_names_give_numbered_signals(sdof, nmeas, ncon):
    """Counts other than the names' partition (or unnamed signals) number every signal."""
    P = sdof.to_statespace()
    p = aris_ctl.PartitionedPlant.from_counts(P, nmeas, ncon)
    assert p.u == [f"u.{i + 1}" for i in range(ncon)]
    assert p.y == [f"y.{i + 1}" for i in range(nmeas)]
    unnamed = control.ss(P.A, P.B, P.C, P.D)
    assert aris_ctl.PartitionedPlant.from_counts(unnamed, 2, 1).w == ["w.1", "w.2", "w.3"]


@pytest.mark.parametrize("entry, given", [
    (entry, given) for entry in ("synthesize_from_config", "design_from_config", "build_model",
                                 "run_check")
    for given in ("configs/mim.yaml", "path", {"system": "mim"}, None)
    if (entry, given) != ("run_check", None)])
def test_the_config_entries_refuse_what_is_not_a_config(mim_config, given, entry):
    """synthesize_from_config('configs/mim.yaml', ...) (or a dict, or None) designed with
    the default weights without a word: H2 5.11194 instead of the config's 7.11770;
    build_model and run_check raised AttributeError on a path. run_check(None, ...) keeps
    its meaning (the default requirements)."""
    from pathlib import Path

    if given == "path":
        given = Path(ROOT / "configs" / "mim.yaml")
    model = aris_ctl.build_model(mim_config)
    call = {"synthesize_from_config": lambda: aris_ctl.synthesize_from_config("h2", given,
                                                                              model),
            "design_from_config": lambda: aris_ctl.design_from_config(given, model),
            "build_model": lambda: aris_ctl.build_model(given),
            "run_check": lambda: aris_ctl.run_check(given, model, None)}[entry]
    with pytest.raises(ConfigError, match="expected a config from aris_ctl.load_config") as e:
        call()
    assert e.value.path == "config"
    if isinstance(given, (str, Path)):
        assert "aris_ctl.load_config(" in e.value.message


def test_a_partitioned_plant_is_never_built_from_a_sampled_statespace(tmp_path):
    """from_statespace / from_counts made a PartitionedPlant of a dt = 0.01 system (the dt
    dropped), whose save() wrote a plant file every command then read as continuous."""
    P = catalog.generalized("sdof").to_statespace()
    Pd = control.c2d(P, 0.01)
    Pd = control.ss(Pd.A, Pd.B, Pd.C, Pd.D, 0.01, inputs=P.input_labels,
                    outputs=P.output_labels)
    for build in (lambda: aris_ctl.PartitionedPlant.from_statespace(Pd),
                  lambda: aris_ctl.PartitionedPlant.from_counts(Pd, 2, 1)):
        with pytest.raises(ConfigError, match="discrete-time"):
            build()


@pytest.mark.parametrize("command", ["synthesize", "tradeoff"])
def test_cli_says_whether_the_plant_source_is_missing_or_doubled(sdof, tmp_path, command):
    """With neither CONFIG nor --plant the refusal said '(not both)'."""
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    plant = tmp_path / "P.npz"
    sdof.save(plant)
    head = ["synthesize", "h2"] if command == "synthesize" else ["tradeoff"]
    tail = [] if command == "synthesize" else ["-o", str(tmp_path / "c.csv")]
    neither = CliRunner().invoke(app, [*head, *tail])
    both = CliRunner().invoke(app, [*head, str(ROOT / "configs" / "mim.yaml"), "--plant",
                                    str(plant), *tail])
    assert neither.exit_code == both.exit_code == 2
    assert neither.output.strip().splitlines()[-1].endswith("(neither was given)")
    assert both.output.strip().splitlines()[-1].endswith("not both")
