"""Instructions per call, pardyn against MuJoCo on the same states, counted by valgrind's callgrind.

For every preset: export the MJCF (`pardyn export-mjcf`), draw 64 states of part of its task
workspace (those of tests/mujoco/crosscheck.py), get the actuator forces from `pardyn
inverse-dynamics` and the platform accelerations from `pardyn forward-dynamics`, put MuJoCo in
the same states (legs assembled, joint rates consistent, the same forces), check that MuJoCo's
platform accelerations agree with pardyn's (within MuJoCo's soft-constraint regularization,
crosscheck.py's bounds), and count both engines' instructions per call of inverse dynamics,
forward dynamics and one 1 ms RK4 step: the difference between 1,200 and 200 calls over the
states, divided by 1,000, so that loading and setup cancel out. pardyn is counted with
examples/profile_fast_path.rs, MuJoCo with benches/engines/mujoco_count.c.

usage: python compare.py PARDYN PROFILE_DRIVER MUJOCO_DRIVER WORKDIR [--write BENCHMARKS.md]
                         [--min-ratio R]

With --write the table replaces the text between the markers
`<!-- engines:begin -->` and `<!-- engines:end -->` of the file. With --min-ratio it exits 1 when
MuJoCo needs less than R times pardyn's instructions on any preset and call (`.ci/run`: 10).
"""

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "mujoco"))
import crosscheck as cc  # noqa: E402

# (preset, radius m, angle deg, the bound on the accelerations' relative difference): the
# cross-check's sampling and bounds (its note explains them: MuJoCo's soft constraints).
PRESETS = [
    ("rcid", 0.010, 10, cc.TOLERANCE),
    ("hexaglide", 0.05, 10, cc.TOLERANCE),
    ("gough-stewart", 0.10, 6, cc.TOLERANCE),
    ("servo-hexapod", 0.005, 5, 1e-2),
]
STATES = 64
CALLS = ("inverse", "forward", "rk4")
SMALL, LARGE = 200, 1200


def count(command):
    """The instructions of a whole run under callgrind."""
    out = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *command],
        capture_output=True, text=True, check=True,
    )
    for line in out.stderr.splitlines():
        if "Collected" in line:
            return int(line.split()[-1])
    sys.exit(f"no count from valgrind for {command}: {out.stderr[-500:]}")


def per_call(command):
    """Instructions per call of `command`, whose argument "N" is the number of calls."""
    # Both counts of the same width ("0200", "1200"): the two runs' stacks are then laid out alike,
    # and the setup's copies, whose cost depends on the alignment of their buffers, cancel.
    runs = [count([f"{n:04d}" if a == "N" else a for a in command]) for n in (SMALL, LARGE)]
    return (runs[1] - runs[0]) // (LARGE - SMALL)


def main():
    args = sys.argv[1:]
    write, min_ratio = None, None
    if "--write" in args:
        i = args.index("--write")
        write = Path(args[i + 1])
        del args[i : i + 2]
    if "--min-ratio" in args:
        i = args.index("--min-ratio")
        min_ratio = float(args[i + 1])
        del args[i : i + 2]
    binary, profile, mj_driver, workdir = args[0], args[1], args[2], Path(args[3])
    workdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for name, radius, angle, bound in PRESETS:
        model = f"preset:{name}"
        xml = workdir / f"{name}.xml"
        cc.pardyn(binary, ["export-mjcf", "--model", model, "--output", str(xml)], "")
        m = mujoco.MjModel.from_xml_path(str(xml))
        m.actuator_ctrllimited[:] = 0
        d = mujoco.MjData(m)
        rng = np.random.default_rng(2008)
        sample = cc.states(m.body("platform").pos.copy(), STATES, rng, radius, angle)
        inv = cc.rows(cc.pardyn(binary, ["inverse-dynamics", "--model", model],
                                cc.table(cc.POSE + cc.RATE + cc.ACCEL, [np.concatenate(s) for s in sample])))
        taus = [f"tau{i}" for i in range(1, 7)]
        fwd = cc.rows(cc.pardyn(binary, ["forward-dynamics", "--model", model],
                                cc.table(cc.POSE + cc.RATE + taus, [[float(r[c]) for c in cc.POSE + cc.RATE + taus] for r in inv])))
        pd_rows, mj_rows, worst = [], [], 0.0
        for r, f in zip(inv, fwd):
            x = np.array([float(r[c]) for c in cc.POSE])
            xd = np.array([float(r[c]) for c in cc.RATE])
            xdd = np.array([float(r[c]) for c in cc.ACCEL])
            l = np.array([float(r[f"l{i}"]) for i in range(1, 7)])
            dl = np.array([float(r[f"dl{i}"]) for i in range(1, 7)])
            tau = np.array([float(r[c]) for c in taus])
            rot, _ = cc.set_state(m, d, x, xd, l, dl)
            d.ctrl[:] = tau
            mujoco.mj_forward(m, d)
            acc_mj = cc.platform_acceleration(m, d, x, xd, rot)
            acc_pd = np.array([float(f[c]) for c in cc.ACCEL])
            worst = max(worst, cc.error(acc_mj, acc_pd, "dynamic", m))
            pd_rows.append(np.concatenate([x, xd, xdd, tau]))
            # MuJoCo's inverse dynamics at its own accelerations of these forces: the same motion.
            mj_rows.append(np.concatenate([d.qpos, d.qvel, d.qacc, d.ctrl]))
        if worst > bound:
            sys.exit(f"FAILED: {name}: MuJoCo's accelerations differ from pardyn's by {worst:.2e} > {bound:.0e}")
        pd_file, mj_file = workdir / f"{name}-pardyn.csv", workdir / f"{name}-mujoco.txt"
        pd_file.write_text(cc.table(cc.POSE + cc.RATE + cc.ACCEL + taus, pd_rows))
        with mj_file.open("w") as out:
            out.write(f"{len(mj_rows)} {m.nq} {m.nv} {m.nu}\n")
            for row in mj_rows:
                out.write(" ".join(repr(float(v)) for v in row) + "\n")
        for call in CALLS:
            ours = per_call([profile, call, "N", model.split(":")[1], str(pd_file)])
            theirs = per_call([mj_driver, str(xml), str(mj_file), call, "N"])
            rows.append((name, call, ours, theirs, worst))
            print(f"{name:14} {call:8} pardyn {ours:>8,}  MuJoCo {theirs:>9,}  {theirs / ours:5.1f}x", flush=True)
    names = {"inverse": "inverse dynamics", "forward": "forward dynamics", "rk4": "RK4 step 1 ms"}
    lines = ["| preset | call | pardyn | MuJoCo | MuJoCo / pardyn | accelerations agree to |",
             "|---|---|---|---|---|---|"]
    for name, call, ours, theirs, worst in rows:
        lines.append(f"| {name} | {names[call]} | {ours:,} | {theirs:,} | {theirs / ours:.1f}× | {worst:.1e} |")
    table = "\n".join(lines)
    print(table)
    if write:
        text = write.read_text()
        begin, end = "<!-- engines:begin -->", "<!-- engines:end -->"
        if begin not in text or end not in text:
            sys.exit(f"{write}: no {begin} … {end} markers")
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        write.write_text(f"{head}{begin}\n{table}\n{end}{tail}")
    worst_ratio = min(t / o for _, _, o, t, _ in rows)
    if min_ratio is not None and worst_ratio < min_ratio:
        sys.exit(f"FAILED: MuJoCo needs only {worst_ratio:.2f}x pardyn's instructions somewhere, below {min_ratio}x")
    print(f"MuJoCo / pardyn: at least {worst_ratio:.1f}x on every preset and call")


if __name__ == "__main__":
    main()
