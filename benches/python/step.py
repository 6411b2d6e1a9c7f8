"""Controller.step(q, t) from Python on the paper's configuration: p50 / p99 per call.

The states are those of the default scenario's closed-loop run (all 30,001 steps, visited in
order at their own times, as benches/control_step.rs does), each call timed with
perf_counter_ns (its own overhead, measured below, is included in the figures), plus the mean
of untimed calls. Build the module with --release first (docs/python.md#benchmark):

    target/py-venv/bin/maturin develop --release -m crates/py/Cargo.toml
    target/py-venv/bin/python benches/python/step.py
"""

import sys
import time

import numpy as np

import cbf_stack as cs


def main(rounds: int = 5) -> None:
    trace, _ = cs.run_scenario()
    states = np.ascontiguousarray(np.column_stack([trace[f"q{j}"] for j in range(7)]))
    times = trace["t"]
    rows = [states[k] for k in range(len(times))]  # contiguous views, no copy per call
    c = cs.Controller.from_scenario()
    clock = time.perf_counter_ns
    overhead = min(-(clock() - clock()) for _ in range(10000))
    per_call = []
    out = np.empty(7)
    for _ in range(rounds):
        for q, t in zip(rows, times):
            start = clock()
            c.step(q, t)
            per_call.append(clock() - start)
    per_call = np.array(per_call) / 1e3
    start = time.perf_counter()
    for q, t in zip(rows, times):
        c.step(q, t)
    mean_new = (time.perf_counter() - start) / len(rows) * 1e6
    start = time.perf_counter()
    for q, t in zip(rows, times):
        c.step(q, t, out=out)
    mean_out = (time.perf_counter() - start) / len(rows) * 1e6
    print("cbf_stack: Controller.from_scenario().step(q, t), "
          f"{len(per_call)} calls over the paper run's states")
    print(f"  per call: p50 {np.percentile(per_call, 50):.2f} us, "
          f"p99 {np.percentile(per_call, 99):.2f} us "
          f"(includes the timer, {overhead / 1e3:.3f} us)")
    print(f"  mean of untimed calls: {mean_new:.2f} us (new u array), {mean_out:.2f} us (out=)")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:]))
