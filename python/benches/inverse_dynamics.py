"""Speed of the Python bindings against the Rust calls they wrap, on this machine, back to back.

    python python/benches/inverse_dynamics.py [--rows 100000] [--preset rcid]

Prints, for the inverse dynamics (fast path):
- a batch of N states from numpy arrays ((N, 6) in, (N, 6) out, in parallel without the GIL)
  against the library's `inverse_dynamics_batch` on the same states already in Rust memory;
- one call from Python with (6,) arrays against one Rust call.
The Rust figures are timed inside the extension (same compiled code, no Python in the loop).
Each figure is the median of several rounds; the machine's load moves all of them alike, so
the ratios are the figures to compare.
"""

import argparse
import statistics
import time
import timeit

import numpy as np

import pardyn
from pardyn import _pardyn


def states(model, n, seed=0):
    rng = np.random.default_rng(seed)
    ws = model.workspace
    r, a = (0.5 * ws[0], 0.5 * ws[1]) if ws else (0.1 * model.characteristic_length, 0.05)
    scale = np.array([r, r, r, a, a, a])
    x = model.home_pose + scale * rng.uniform(-1, 1, (n, 6))
    return x, 3 * scale * rng.uniform(-1, 1, (n, 6)), 10 * scale * rng.uniform(-1, 1, (n, 6))


def median_seconds(f, rounds):
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rows", type=int, default=100_000)
    p.add_argument("--preset", default="rcid")
    p.add_argument("--rounds", type=int, default=15)
    p.add_argument("--calls", type=int, default=200_000)
    a = p.parse_args()
    m = pardyn.Model.preset(a.preset)
    x, xd, xdd = states(m, a.rows)
    pardyn.inverse_dynamics(m, x, xd, xdd)  # warm the thread pool

    # Batches, interleaved round by round so that both see the same load.
    py_times, rust_times = [], []
    for _ in range(a.rounds):
        py_times.append(median_seconds(lambda: pardyn.inverse_dynamics(m, x, xd, xdd), 1))
        rust_times.append(_pardyn.rust_batch_seconds(m, x, xd, xdd, 1))
    py_batch, rust_batch = statistics.median(py_times), statistics.median(rust_times)

    # Single calls.
    one = [(x[k], xd[k], xdd[k]) for k in range(64)]
    tau = np.empty(6)

    def python_calls():
        f = pardyn.inverse_dynamics
        for k in range(a.calls):
            s = one[k & 63]
            f(m, s[0], s[1], s[2])

    def python_calls_out():
        f = pardyn.inverse_dynamics
        for k in range(a.calls):
            s = one[k & 63]
            f(m, s[0], s[1], s[2], out=tau)

    def empty_loop():
        for k in range(a.calls):
            s = one[k & 63]
            s[0], s[1], s[2]

    py_single, py_out, rust_single, loop = [], [], [], []
    for _ in range(5):
        py_single.append(median_seconds(python_calls, 1) / a.calls)
        py_out.append(median_seconds(python_calls_out, 1) / a.calls)
        loop.append(median_seconds(empty_loop, 1) / a.calls)
        rust_single.append(_pardyn.rust_single_seconds(m, x[:64], xd[:64], xdd[:64], a.calls))
    py_one, rust_one = statistics.median(py_single), statistics.median(rust_single)
    py_one_out, loop_one = statistics.median(py_out), statistics.median(loop)
    reference = min(timeit.repeat("np.zeros(6)", globals={"np": np}, number=100_000, repeat=5)) / 100_000

    print(f"pardyn {pardyn.__version__} Python bindings, {m.kind} ({a.preset}), inverse dynamics (fast path)")
    print(f"batch of {a.rows} states (median of {a.rounds} rounds):")
    print(f"  Python (numpy in and out): {py_batch * 1e3:8.2f} ms  {a.rows / py_batch / 1e6:6.3f} M states/s")
    print(f"  Rust inverse_dynamics_batch: {rust_batch * 1e3:6.2f} ms  {a.rows / rust_batch / 1e6:6.3f} M states/s")
    print(f"  Python throughput / Rust throughput: {rust_batch / py_batch * 100:.1f} %")
    print(f"single call (median of 5 rounds of {a.calls} calls; the loop itself, {loop_one * 1e9:.0f} ns, left out):")
    print(f"  Rust inverse_dynamics_fast:      {rust_one * 1e9:7.0f} ns")
    print(f"  Python, new array out:           {(py_one - loop_one) * 1e9:7.0f} ns   "
          f"overhead {(py_one - loop_one - rust_one) * 1e9:5.0f} ns")
    print(f"  Python, out= a given array:      {(py_one_out - loop_one) * 1e9:7.0f} ns   "
          f"overhead {(py_one_out - loop_one - rust_one) * 1e9:5.0f} ns")
    print(f"  (this machine's load: numpy.zeros(6) takes {reference * 1e9:.0f} ns)")


if __name__ == "__main__":
    main()
