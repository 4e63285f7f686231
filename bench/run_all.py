"""``make bench``: every benchmark in turn; each prints its table and writes
bench/results/<name>.json. Bounded: every external call has a timeout (see each module) and
the whole run is designed to finish in well under 15 minutes on the 2-core machine."""

from __future__ import annotations

import os
import time
import traceback
import warnings

from . import (
    bench_batch,
    bench_compleib,
    bench_demo,
    bench_freqresp,
    bench_h2,
    bench_hinf,
    bench_mixed,
    bench_model,
    bench_mu,
    bench_refusals,
    bench_simulate,
    bench_youla,
)
from .common import machine, machine_speed, speed_text, write_result

BENCHMARKS = [("model_build", bench_model), ("freqresp", bench_freqresp), ("h2", bench_h2),
              ("hinf", bench_hinf), ("mixed", bench_mixed), ("compleib", bench_compleib),
              ("demo", bench_demo), ("simulate", bench_simulate), ("mu", bench_mu),
              ("refusals", bench_refusals), ("batch", bench_batch), ("youla", bench_youla)]


def main() -> int:
    warnings.simplefilter("ignore")
    t0 = time.perf_counter()
    times, failed = {}, []
    m = machine()
    print(f"machine: {m['cores']} cores, {m['cpu']}, python {m['python']}, {m['versions']}")
    speed = {"start": machine_speed()}
    print(f"machine speed at the start: {speed_text(speed['start'])}", flush=True)
    for name, module in BENCHMARKS:
        t = time.perf_counter()
        print(f"\n=== {name} ===", flush=True)
        try:
            if module is bench_batch:  # 1000/200 points take ~25 min: a shorter default here
                module.run(int(os.environ.get("BENCH_MC_SAMPLES", "200")),
                           int(os.environ.get("BENCH_SWEEP_POINTS", "40")))
            elif module is bench_youla:  # Scherer + large plants; COMPleib is bench_compleib's
                module.run(compleib_set=False)
            else:
                module.run()
        except Exception:  # noqa: BLE001 - one broken benchmark must not hide the others
            traceback.print_exc()
            failed.append(name)
        times[name] = time.perf_counter() - t
        print(f"[{name}: {times[name]:.1f} s]", flush=True)
    total = time.perf_counter() - t0
    speed["end"] = machine_speed()
    print(f"machine speed at the end: {speed_text(speed['end'])}")
    write_result("run_all", [{"benchmark": k, "seconds": v} for k, v in times.items()],
                 {"total_s": total, "failed": failed, "machine_speed": speed})
    print(f"\nbench total: {total:.1f} s ({total / 60:.1f} min); failed: {failed or 'none'}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
