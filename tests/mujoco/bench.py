"""Side-by-side timing of MuJoCo and pardyn on the same RCID model (not part of the tests).

Times MuJoCo's mj_forward and mj_step (RK4, 1 ms) on the model exported by `pardyn export-mjcf`,
in a moving, assembled state, and pardyn's forward dynamics and RK4 step (`pardyn bench`), in one
run, and prints the ratios. MuJoCo is called from Python: each call also pays the binding's
overhead, measured here with mj_kinematics-free calls of an empty model and subtracted.

usage: python bench.py PARDYN_BINARY WORKDIR
"""

import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import crosscheck as c  # noqa: E402


def per_call(f, seconds=1.0):
    n = 1000
    while True:
        t = time.perf_counter()
        for _ in range(n):
            f()
        dt = time.perf_counter() - t
        if dt > seconds / 5:
            break
        n *= 2
    best = min(_time(f, n) for _ in range(5))
    return best / n


def _time(f, n):
    t = time.perf_counter()
    for _ in range(n):
        f()
    return time.perf_counter() - t


def main():
    binary, workdir = sys.argv[1], Path(sys.argv[2])
    workdir.mkdir(parents=True, exist_ok=True)
    xml = workdir / "rcid.xml"
    c.pardyn(binary, ["export-mjcf", "--output", str(xml)], "")
    m = mujoco.MjModel.from_xml_path(str(xml))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(1)
    x, xd, xdd = c.states(m.body("platform").pos[2], 1, rng)[0]
    inv = c.rows(c.pardyn(binary, ["inverse-dynamics"], c.table(c.POSE + c.RATE + c.ACCEL, [np.concatenate([x, xd, xdd])])))[0]
    l = np.array([float(inv[f"l{i}"]) for i in range(1, 7)])
    dl = np.array([float(inv[f"dl{i}"]) for i in range(1, 7)])
    c.set_state(m, d, x, xd, l, dl)
    d.ctrl[:] = [float(inv[f"tau{i}"]) for i in range(1, 7)]
    m.opt.timestep = 1e-3
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    empty = mujoco.MjModel.from_xml_string("<mujoco/>")
    de = mujoco.MjData(empty)
    overhead = per_call(lambda: mujoco.mj_forward(empty, de))
    forward = per_call(lambda: mujoco.mj_forward(m, d)) - overhead
    saved = (d.qpos.copy(), d.qvel.copy())

    def step():
        mujoco.mj_step(m, d)

    step_t = per_call(step) - overhead
    d.qpos[:], d.qvel[:] = saved
    out = subprocess.run([binary, "bench", "--seconds", "1"], capture_output=True, text=True, check=True).stdout
    ours = {}
    for line in out.splitlines():
        if line.startswith("| forward dynamics, fast path"):
            ours["forward"] = float(line.split("|")[2]) * 1e-9
        if line.startswith("| RK4 step"):
            ours["rk4"] = float(line.split("|")[2]) * 1e-9
    print(f"MuJoCo {mujoco.__version__} (Python binding overhead {overhead * 1e6:.2f} us per call, subtracted)")
    print(f"| call | MuJoCo | pardyn | ratio |\n|---|---:|---:|---:|")
    print(f"| forward dynamics (mj_forward / forward_dynamics_fast) | {forward * 1e6:.2f} us | {ours['forward'] * 1e6:.2f} us | {forward / ours['forward']:.1f}x |")
    print(f"| RK4 step (mj_step RK4 / rk4_step) | {step_t * 1e6:.2f} us | {ours['rk4'] * 1e6:.2f} us | {step_t / ours['rk4']:.1f}x |")


if __name__ == "__main__":
    main()
