"""Benchmark helpers: medians of repeated runs, machine description, JSON results."""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from importlib import metadata
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


REPEAT = 5
MAX_REPEAT = 400         # timed runs of a sub-millisecond call (see repeats_for)


def repeats_for(seconds: float) -> int:
    """Timed runs for a call of about ``seconds``: ``REPEAT``, or as many as span ~0.2 s (at
    most ``MAX_REPEAT``), the same rule for ours and the peer or floor beside it. At 5 runs
    the median of a sub-millisecond call moved by up to 30 % between two runs of a bench."""
    return max(REPEAT, min(MAX_REPEAT, int(0.2 / max(seconds, 1e-9))))


def median_time(func, repeat: int = 5, warmup: int = 1) -> tuple[float, object]:
    """Median wall time of ``func()`` over ``repeat`` runs, and its last result."""
    result = None
    for _ in range(warmup):
        result = func()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def machine() -> dict:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for pkg in ("control", "slycot", "numpy", "scipy", "cvxpy", "clarabel", "scs", "sympy"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {"cores": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "versions": versions}


def _python_loop() -> int:
    total = 0
    for i in range(1_000_000):
        total += i
    return total


def _small_solves(a, b) -> None:
    import numpy as np

    for _ in range(10_000):
        np.linalg.solve(a, b)


def machine_speed() -> dict:
    """The machine's speed now, by three fixed pieces of work (medians of 5): a pure-Python
    loop of 10^6 additions, 10^4 numpy solves of a 3 x 3 system (the per-call overhead that
    small-plant synthesis and the nonlinear simulation spend most of their time in) and the
    eigenvalues of a fixed 200 x 200 matrix (LAPACK, one thread).

    Taken at the start and the end of ``make bench``: a run whose readings are 1.5 x
    another's ran on a 1.5 x slower machine, whatever the code did (this machine's speed has
    varied by 2 x within a day)."""
    import numpy as np

    a = np.random.default_rng(0).standard_normal((200, 200))
    small = (np.eye(3) * 2.0 + 0.1, np.ones(3))
    loop, _ = median_time(_python_loop)
    calls, _ = median_time(lambda: _small_solves(*small))
    lapack, _ = median_time(lambda: np.linalg.eigvals(a))
    return {"python_loop_s": loop, "numpy_small_solves_s": calls, "eigvals_200_s": lapack}


def speed_text(speed: dict) -> str:
    """One line of a :func:`machine_speed` reading."""
    return (f"Python loop of 10^6 additions {speed['python_loop_s']:.3f} s, 10^4 numpy "
            f"3 x 3 solves {speed['numpy_small_solves_s']:.3f} s, eigvals of a 200 x 200 "
            f"matrix {speed['eigvals_200_s']:.3f} s")


def write_result(name: str, rows: list[dict], extra: dict | None = None) -> Path:
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.json"
    payload = {"benchmark": name, "machine": machine(), "rows": rows, **(extra or {})}
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(payload, indent=2, default=float))
    os.replace(tmp, path)
    return path


def print_table(title: str, rows: list[dict], columns: list[str]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for c in columns:
        table.add_column(c, justify="right")
    for r in rows:
        table.add_row(*[_fmt(r.get(c)) for c in columns])
    Console(width=max(100, 16 * len(columns))).print(table)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


# --------------------------------------------------------------------------- subprocess runs
# one BLAS thread per subprocess: the matrices are small, two runs go side by side on two
# cores, and oversubscribed OpenBLAS threads spin (a 0.1 s hinfsyn run was seen taking 10 s)
SUBPROCESS_ENV = {"MPLBACKEND": "Agg", "PYTHONWARNINGS": "ignore",
                  **{v: os.environ.get(v, "1") for v in ("OPENBLAS_NUM_THREADS",
                                                         "OMP_NUM_THREADS", "MKL_NUM_THREADS")}}


def run_bounded(cmd: list[str], timeout: float, cwd: str | Path | None = None) -> dict:
    """Run ``cmd``; return {"rc", "stdout", "stderr", "wall", "timeout"} (killed on timeout)."""
    import subprocess

    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=cwd, start_new_session=True,
                            env={**os.environ, **SUBPROCESS_ENV})
    try:
        out, err = proc.communicate(timeout=timeout)
        return {"rc": proc.returncode, "stdout": out, "stderr": err,
                "wall": time.perf_counter() - t0, "timeout": False}
    except subprocess.TimeoutExpired:
        import signal

        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.communicate()
        return {"rc": None, "stdout": "", "stderr": "", "wall": time.perf_counter() - t0,
                "timeout": True}


def worker(method: str, plant, timeout: float, workdir: str | Path, tag: str,
           options: dict | None = None) -> dict:
    """One synthesis in a subprocess (bench._worker); returns its JSON plus the controller
    tuple under "K" (or None) and "status" ("ok", "timeout", "failed: ...")."""
    import sys

    import numpy as np

    workdir = Path(workdir)
    plant_path = workdir / f"{tag}.plant.npz"
    if not plant_path.exists():
        plant.save(plant_path)
    out = workdir / f"{tag}.{method}.K.npz"
    cmd = [sys.executable, "-m", "bench._worker", method, str(plant_path), str(out)]
    if options:
        cmd.append(json.dumps(options))
    r = run_bounded(cmd, timeout, cwd=Path(__file__).resolve().parents[1])
    if r["timeout"]:
        return {"status": "timeout", "K": None, "seconds": None, "gamma": None,
                "wall": r["wall"]}
    try:
        res = json.loads(r["stdout"].strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        tail = (r["stderr"].strip().splitlines() or ["crashed"])[-1]
        return {"status": f"failed: {tail[:120]}", "K": None, "seconds": None, "gamma": None,
                "wall": r["wall"]}
    K = None
    if res["ok"]:
        with np.load(out) as data:
            K = tuple(np.atleast_2d(data[k]) for k in "ABCD")
        res["status"] = "ok"
    else:
        res["status"] = f"failed: {res['error']}"
    res["K"] = K
    res["wall"] = r["wall"]
    return res


def achieved(plant, K, mixed: bool = False) -> dict:
    """Closed-loop norms of ``plant`` with controller tuple ``K`` (None -> all None), by
    aris_ctl's own verification (the loop rebuilt, Lyapunov, AB13DD): for comparisons of our
    methods with each other (bench_mixed, bench_youla). A peer's controller is judged by
    :mod:`bench.independent` instead (AB13DD misreads some of hinfsyn's loops)."""
    if K is None:
        return {"h2_norm": None, "hinf_norm": None, "closed_loop_stable": None}
    from aris_ctl.synthesis.result import channel_norms

    try:
        n = channel_norms(plant, K, mixed=mixed)
    except Exception:  # noqa: BLE001
        return {"h2_norm": None, "hinf_norm": None, "closed_loop_stable": None}
    return {k: n[k] for k in ("h2_norm", "hinf_norm", "closed_loop_stable")}


def design_plants() -> dict:
    """The MIM and ARIS design plants: the generalized plant ``synthesize mixed CONFIG``
    designs on (the design model with the implementation lag and roll-off of the config)."""
    from aris_ctl import build_model, load_config
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.synthesis.problem import design_plant

    root = Path(__file__).resolve().parents[1]
    out = {}
    for name in ("mim", "aris"):
        config = load_config(root / "configs" / f"{name}.yaml")
        spec = parse_design(getattr(config, "design", None))
        out[name.upper()] = design_plant("mixed", config, build_model(config), spec)
    return out


THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def at_one_thread(module: str, name: str, run_here) -> list[dict]:
    """``run_here()`` if this process has one BLAS thread, else ``python -m module`` in a
    subprocess with one thread; the rows of ``bench/results/<name>.json`` either way."""
    import subprocess
    import sys

    if all(os.environ.get(v) == "1" for v in THREAD_VARS):
        return run_here()
    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, **SUBPROCESS_ENV, **{v: "1" for v in THREAD_VARS}}
    subprocess.run([sys.executable, "-m", module], cwd=root, env=env, check=True)
    return json.loads((RESULTS / f"{name}.json").read_text())["rows"]
