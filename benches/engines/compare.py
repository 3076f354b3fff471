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

With --pinocchio DRIVER (benches/engines/pinocchio_count.cpp, built against the `pin` wheel;
`import pinocchio` must work), Pinocchio is counted too on the same MJCF and states: its exact
constrained forward dynamics (constraintDynamics) under pardyn's forces, checked against pardyn's
accelerations (to rounding where the model's legs spin as the export's universal joints make
them, `leg_spin = "exact"`; the rcid preset is the paper's legs without spin, and differs by the
spin it leaves out), an RK4 step of it, and an inverse dynamics composed from its algorithms
(Pinocchio has none for a closed chain), checked to give back the forces its forward dynamics was
given.

usage: python compare.py PARDYN PROFILE_DRIVER MUJOCO_DRIVER WORKDIR [--write BENCHMARKS.md]
                         [--min-ratio R] [--pinocchio DRIVER]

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
# Pinocchio's constraintDynamics against pardyn's forward dynamics, on legs that spin as the
# export's joints make them: both exact, so rounding times the constrained inertia's conditioning
# (python/tests/test_pinocchio.py's bar; measured there 4e-13 to 9e-13).
PINOCCHIO_RELATIVE = 1e-9
# The same on the paper's legs without spin (the rcid preset): the spin pardyn leaves out by
# definition, measured 8.2e-8 to 4.4e-5 on the other types in test_pinocchio.py.
PINOCCHIO_NO_SPIN_RELATIVE = 1e-3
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


def pinocchio_states(driver, xml, m, states, taus, path, bound):
    """Writes Pinocchio's states file for the driver (q, v, a, u of each state; a from its own
    constraintDynamics at pardyn's forces) and checks it against pardyn: its platform accelerations
    within `bound` of pardyn's, its composed inverse dynamics giving the forces back. `states` are
    (x, xd, l, dl, xdd_pardyn) of each state. Returns the two agreements."""
    import pinocchio as pin

    model, constraints = pin.buildModelAndLegacyConstraintsFromMJCF(str(xml))
    if model.nv != m.nv or len(constraints) != 6:
        sys.exit(f"FAILED: Pinocchio reads {xml} with nv = {model.nv} and {len(constraints)} constraints")
    d = mujoco.MjData(m)
    actuated = [m.joint(f"q{i + 1}").dofadr[0] for i in range(6)]
    rows = []
    for (x, xd, l, dl, _), tau in zip(states, taus):
        cc.set_state(m, d, x, xd, l, dl)
        q, v = cc.to_pinocchio(m, d, model, pin.neutral(model))
        u = np.zeros(model.nv)
        u[actuated] = tau
        rows.append((q, v, u))

    def write(accelerations):
        with path.open("w") as out:
            out.write(f"{len(rows)} {model.nq} {model.nv}\n{' '.join(map(str, actuated))}\n")
            for (q, v, u), a in zip(rows, accelerations):
                out.write(" ".join(repr(float(t)) for t in np.concatenate([q, v, a, u])) + "\n")

    def printed(call):
        out = subprocess.run([driver, str(xml), str(path), call, "print"], capture_output=True, text=True, check=True)
        return np.array([[float(t) for t in line.split()] for line in out.stdout.splitlines()])

    write([np.zeros(model.nv)] * len(rows))
    acc = printed("forward")
    platform = []
    for (x, xd, l, dl, _), a in zip(states, acc):
        r, _ = cc.set_state(m, d, x, xd, l, dl)
        d.qacc[:] = a
        platform.append(cc.platform_acceleration(m, d, x, xd, r))
    forward = cc.worst_relative(platform, [s[4] for s in states])
    if forward > bound:
        sys.exit(f"FAILED: {xml.stem}: Pinocchio's accelerations differ from pardyn's by {forward:.2e} > {bound:.0e}")
    write(acc)
    inverse = cc.worst_relative(printed("inverse"), [np.asarray(t) for t in taus])
    if inverse > PINOCCHIO_RELATIVE:
        sys.exit(f"FAILED: {xml.stem}: Pinocchio's composed inverse dynamics gives forces {inverse:.2e} away")
    return forward, inverse


def main():
    args = sys.argv[1:]
    write, min_ratio, pin_driver = None, None, None
    if "--pinocchio" in args:
        i = args.index("--pinocchio")
        pin_driver = args[i + 1]
        del args[i : i + 2]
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
        pd_rows, mj_rows, worst, pin_states = [], [], 0.0, []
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
            pin_states.append((x, xd, l, dl, acc_pd))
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
        pin_file, agreement = workdir / f"{name}-pinocchio.txt", None
        if pin_driver:
            bound = PINOCCHIO_NO_SPIN_RELATIVE if name == "rcid" else PINOCCHIO_RELATIVE
            agreement = pinocchio_states(pin_driver, xml, m, pin_states,
                                         [[float(r[c]) for c in taus] for r in inv], pin_file, bound)
        for call in CALLS:
            ours = per_call([profile, call, "N", model.split(":")[1], str(pd_file)])
            theirs = per_call([mj_driver, str(xml), str(mj_file), call, "N"])
            pin_count = per_call([pin_driver, str(xml), str(pin_file), call, "N"]) if pin_driver else None
            rows.append((name, call, ours, theirs, worst, pin_count, agreement))
            line = f"{name:14} {call:8} pardyn {ours:>8,}  MuJoCo {theirs:>9,}  {theirs / ours:5.1f}x"
            if pin_count:
                line += f"  Pinocchio {pin_count:>9,}  {pin_count / ours:5.1f}x"
            print(line, flush=True)
    names = {"inverse": "inverse dynamics", "forward": "forward dynamics", "rk4": "RK4 step 1 ms"}
    if pin_driver:
        lines = ["| preset | call | pardyn | MuJoCo | MuJoCo / pardyn | Pinocchio | Pinocchio / pardyn "
                 "| MuJoCo agrees to | Pinocchio agrees to |",
                 "|---|---|---|---|---|---|---|---|---|"]
    else:
        lines = ["| preset | call | pardyn | MuJoCo | MuJoCo / pardyn | accelerations agree to |",
                 "|---|---|---|---|---|---|"]
    for name, call, ours, theirs, worst, pin_count, agreement in rows:
        line = f"| {name} | {names[call]} | {ours:,} | {theirs:,} | {theirs / ours:.1f}× |"
        if pin_driver:
            # The inverse's agreement is its forces against those given; the others' the accelerations'.
            agree = agreement[1] if call == "inverse" else agreement[0]
            line += f" {pin_count:,} | {pin_count / ours:.1f}× | {worst:.1e} | {agree:.1e} |"
        else:
            line += f" {worst:.1e} |"
        lines.append(line)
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
    worst_ratio = min(r[3] / r[2] for r in rows)
    if min_ratio is not None and worst_ratio < min_ratio:
        sys.exit(f"FAILED: MuJoCo needs only {worst_ratio:.2f}x pardyn's instructions somewhere, below {min_ratio}x")
    print(f"MuJoCo / pardyn: at least {worst_ratio:.1f}x on every preset and call")


if __name__ == "__main__":
    main()
