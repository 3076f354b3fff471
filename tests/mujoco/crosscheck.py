"""Cross-check of pardyn against MuJoCo on the model pardyn exports (run by .ci/run).

For the built-in RCID and a second, different model: export the MJCF with `pardyn export-mjcf`,
draw 24 states over the workspace with velocities and accelerations, get the actuator forces
from `pardyn inverse-dynamics` and the platform accelerations back from `pardyn
forward-dynamics`, put MuJoCo in the same states (legs assembled, joint rates consistent) with
the same forces, and compare MuJoCo's `mj_forward` platform accelerations with pardyn's; the
same for the forces that hold the platform at rest. MuJoCo's connect constraints are soft, so
the agreement is limited by their regularization: the script prints it and fails above
TOLERANCE.

usage: python crosscheck.py PARDYN_BINARY WORKDIR
"""

import csv
import io
import math
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np

# Relative agreement of accelerations required (max-norm of the difference over the max-norm of
# pardyn's acceleration, translations in m/s^2 and rotations in rad/s^2 taken separately).
# MuJoCo clamps constraint impedance at 0.9999, so its connect constraints keep a regularization
# of about 1e-4 of the constraint forces: at rest under pardyn's exact static forces MuJoCo's
# platform accelerates at 1.4e-4 g, whatever solimp/solver tolerance is asked for. On moving
# states that error, relative to the platform's own acceleration, reaches 2.2e-3 (observed, both
# models; unchanged with I_Lxx -> 0, so the universal joint's spin is not the cause). The bar is
# 5e-3: above the softness floor, far below any modelling error (a wrong term is O(1)).
TOLERANCE = 5e-3

OTHER_MODEL = """
[geometry]
base_radius = 0.085
platform_radius = 0.045
base_half_angle = 0.20943951023931956
platform_half_angle = 0.13962634015954636
link_length = 0.10
stroke = [0.005, 0.080]
[platform]
mass = 1.1
inertia = [6.0e-4, 9.0e-4, 1.2e-3]
[actuator]
mass = 0.25
[link]
mass = 0.08
com_offset = 0.031
inertia = [2.0e-6, 6.0e-5, 6.0e-5]
[environment]
gravity = [1.5, -0.8, -9.6]
"""

POSE = ["x", "y", "z", "psi", "theta", "phi"]
RATE = ["d" + c for c in POSE]
ACCEL = ["dd" + c for c in POSE]


def pardyn(binary, args, stdin):
    out = subprocess.run([binary, *args], input=stdin, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"pardyn {' '.join(args)} failed: {out.stderr}")
    return out.stdout


def rows(text):
    return list(csv.DictReader(io.StringIO(text)))


def rotation(psi, theta, phi):
    """Eq. 4 of the paper: R = Rz(psi) Ry(theta) Rx(phi)."""
    cz, sz = math.cos(psi), math.sin(psi)
    cy, sy = math.cos(theta), math.sin(theta)
    cx, sx = math.cos(phi), math.sin(phi)
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return rz @ ry @ rx


def euler_rate_jacobian(psi, theta):
    """Eq. 9: omega = J_A [dpsi, dtheta, dphi]."""
    return np.array(
        [
            [0.0, -math.sin(psi), math.cos(theta) * math.cos(psi)],
            [0.0, math.cos(psi), math.cos(theta) * math.sin(psi)],
            [1.0, 0.0, -math.sin(theta)],
        ]
    )


def euler_rate_jacobian_dot(psi, theta, dpsi, dtheta):
    return np.array(
        [
            [0.0, -math.cos(psi) * dpsi, -math.sin(theta) * math.cos(psi) * dtheta - math.cos(theta) * math.sin(psi) * dpsi],
            [0.0, -math.sin(psi) * dpsi, -math.sin(theta) * math.sin(psi) * dtheta + math.cos(theta) * math.cos(psi) * dpsi],
            [0.0, 0.0, -math.cos(theta) * dtheta],
        ]
    )


def set_state(m, d, x, xd, l, dl):
    """MuJoCo state for pardyn's (x, xdot) with actuator positions l and rates dl."""
    r = rotation(*x[3:])
    omega = euler_rate_jacobian(x[3], x[4]) @ xd[3:]
    free = m.joint("platform")
    qa, va = free.qposadr[0], free.dofadr[0]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r.flatten())
    d.qpos[qa : qa + 3] = x[:3]
    d.qpos[qa + 3 : qa + 7] = quat
    d.qvel[va : va + 3] = xd[:3]
    d.qvel[va + 3 : va + 6] = r.T @ omega  # free-joint angular velocity is in the body frame
    for i in range(6):
        slide = m.joint(f"slide{i + 1}")
        l0 = m.body(f"actuator{i + 1}").pos[2]
        d.qpos[slide.qposadr[0]] = l[i] - l0
        d.qvel[slide.dofadr[0]] = dl[i]
    mujoco.mj_kinematics(m, d)
    for i in range(6):
        ja, jb = m.joint(f"u{i + 1}a"), m.joint(f"u{i + 1}b")
        e1, e2 = m.jnt_axis[ja.id], m.jnt_axis[jb.id]
        e3 = np.cross(e1, e2)
        big_l = np.linalg.norm(m.eq(f"sph{i + 1}").data[0:3])
        s = d.site(f"s{i + 1}").xpos.copy()
        u = d.body(f"actuator{i + 1}").xpos.copy()
        p_rel = s - x[:3]
        s_dot = xd[:3] + np.cross(omega, p_rel)
        a = s - u
        a_dot = s_dot - np.array([0.0, 0.0, dl[i]])
        dvec, ddot = a / big_l, a_dot / big_l
        beta = math.asin(np.clip(dvec @ e1, -1, 1))
        n, mm = -(dvec @ e2), dvec @ e3
        alpha = math.atan2(n, mm)
        beta_dot = (ddot @ e1) / math.cos(beta)
        n_dot, m_dot = -(ddot @ e2), ddot @ e3
        alpha_dot = (mm * n_dot - n * m_dot) / (mm * mm + n * n)
        d.qpos[ja.qposadr[0]], d.qpos[jb.qposadr[0]] = alpha, beta
        d.qvel[ja.dofadr[0]], d.qvel[jb.dofadr[0]] = alpha_dot, beta_dot
    mujoco.mj_kinematics(m, d)
    residual = max(np.linalg.norm(d.site(f"s{i + 1}").xpos - d.site(f"e{i + 1}").xpos) for i in range(6))
    return r, residual


def platform_acceleration(m, d, x, xd, r):
    """pardyn's xddot from MuJoCo's qacc of the free joint (v-dot in {B}, omega-dot in the body)."""
    va = m.joint("platform").dofadr[0]
    v_dot = d.qacc[va : va + 3].copy()
    w_dot = r @ d.qacc[va + 3 : va + 6]
    j_a = euler_rate_jacobian(x[3], x[4])
    j_a_dot = euler_rate_jacobian_dot(x[3], x[4], xd[3], xd[4])
    e_ddot = np.linalg.solve(j_a, w_dot - j_a_dot @ xd[3:])
    return np.concatenate([v_dot, e_ddot])


def states(home_z, count, rng):
    out = []
    while len(out) < count:
        p = rng.uniform(-1, 1, 3)
        if np.linalg.norm(p) > 1:
            continue
        pose = np.concatenate([p * 0.010 + [0, 0, home_z], rng.uniform(-1, 1, 3) * math.radians(10)])
        rate = np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.uniform(-2.0, 2.0, 3)])
        acc = np.concatenate([rng.uniform(-3, 3, 3), rng.uniform(-30, 30, 3)])
        out.append((pose, rate, acc))
    return out


def table(header, data):
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for row in data:
        w.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


def check(binary, workdir, name, model_file):
    margs = ["--model", str(model_file)] if model_file else []
    xml = workdir / f"{name}.xml"
    pardyn(binary, ["export-mjcf", *margs, "--output", str(xml)], "")
    m = mujoco.MjModel.from_xml_path(str(xml))
    d = mujoco.MjData(m)
    home_z = m.body("platform").pos[2]
    rng = np.random.default_rng(2008)
    worst = {"dynamic": 0.0, "static": 0.0, "residual": 0.0}
    for kind, sample in [("dynamic", states(home_z, 24, rng)), ("static", states(home_z, 8, rng))]:
        if kind == "static":
            sample = [(x, np.zeros(6), np.zeros(6)) for x, _, _ in sample]
        inv = rows(pardyn(binary, ["inverse-dynamics", *margs], table(POSE + RATE + ACCEL, [np.concatenate(s) for s in sample])))
        fwd_in = table(POSE + RATE + [f"tau{i}" for i in range(1, 7)],
                       [[float(r[c]) for c in POSE + RATE + [f"tau{i}" for i in range(1, 7)]] for r in inv])
        fwd = rows(pardyn(binary, ["forward-dynamics", *margs], fwd_in))
        for r, f in zip(inv, fwd):
            x = np.array([float(r[c]) for c in POSE])
            xd = np.array([float(r[c]) for c in RATE])
            l = np.array([float(r[f"l{i}"]) for i in range(1, 7)])
            dl = np.array([float(r[f"dl{i}"]) for i in range(1, 7)])
            tau = np.array([float(r[f"tau{i}"]) for i in range(1, 7)])
            acc_pd = np.array([float(f[c]) for c in ACCEL])
            rot, residual = set_state(m, d, x, xd, l, dl)
            worst["residual"] = max(worst["residual"], residual)
            d.ctrl[:] = tau
            mujoco.mj_forward(m, d)
            acc_mj = platform_acceleration(m, d, x, xd, rot)
            if kind == "dynamic":
                err = max(
                    np.abs(acc_mj[:3] - acc_pd[:3]).max() / np.abs(acc_pd[:3]).max(),
                    np.abs(acc_mj[3:] - acc_pd[3:]).max() / np.abs(acc_pd[3:]).max(),
                )
            else:
                # At rest the exact acceleration is zero: measure against gravity.
                g = np.linalg.norm(m.opt.gravity)
                err = max(np.abs(acc_mj[:3]).max() / g, np.abs(acc_mj[3:]).max() * 0.04 / g)
            worst[kind] = max(worst[kind], err)
    print(
        f"{name}: platform accelerations, MuJoCo vs pardyn: max relative difference {worst['dynamic']:.2e} "
        f"over 24 moving states; at rest under pardyn's static forces |a|/g <= {worst['static']:.2e} over 8 poses; "
        f"assembly residual {worst['residual']:.1e} m"
    )
    return max(worst["dynamic"], worst["static"])


# The 0.5 s open-loop runs: both integrate RK4 at 0.25 ms from the same state under the same
# forces (pardyn's feedforward of the built-in circle, held for each 0.25 ms step). The platform
# travels 7.65 mm; the runs end 0.01 um (RCID) and 0.12 um (other model) apart, 1e-6 and 1.5e-5 of
# the distance (the plant's open-loop instability amplifies the constraint softness). The bound on
# the position difference relative to the distance travelled is 1e-3.
RUN_TOLERANCE = 1e-3


def run_both(binary, workdir, name, model_file):
    margs = ["--model", str(model_file)] if model_file else []
    m = mujoco.MjModel.from_xml_path(str(workdir / f"{name}.xml"))
    d = mujoco.MjData(m)
    out_dir = workdir / f"{name}-run"
    pardyn(binary, ["simulate", *margs, "--quiet", "--builtin", "circle", "--controller", "feedforward",
                    "--duration", "0.5", "--rate", "4000", "--step", "0.00025", "--output-dir", str(out_dir)], "")
    sim = rows((out_dir / "simulation.csv").read_text())
    first = sim[0]
    x0 = np.array([float(first[c]) for c in POSE])
    l0 = np.array([float(first[f"l{i}"]) for i in range(1, 7)])
    set_state(m, d, x0, np.zeros(6), l0, np.zeros(6))
    m.opt.timestep = 0.00025
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    free = m.joint("platform").qposadr[0]
    worst = 0.0
    travelled = 0.0
    for k in range(1, 2001):
        d.ctrl[:] = [float(sim[k - 1][f"tau{i}"]) for i in range(1, 7)]
        mujoco.mj_step(m, d)
        if k % 400 == 0:
            r = sim[k]
            p_pd = np.array([float(r[c]) for c in POSE[:3]])
            p_mj = d.qpos[free : free + 3]
            travelled = max(travelled, np.linalg.norm(p_pd - x0[:3]))
            worst = max(worst, np.linalg.norm(p_mj - p_pd))
    rel = worst / travelled
    print(f"{name}: 0.5 s open-loop run under the same forces: platform {travelled * 1e3:.3f} mm from its start, "
          f"MuJoCo and pardyn {worst * 1e6:.2f} um apart ({rel:.1e} of the distance)")
    return rel


def main():
    binary, workdir = sys.argv[1], Path(sys.argv[2])
    workdir.mkdir(parents=True, exist_ok=True)
    other = workdir / "other.toml"
    other.write_text(OTHER_MODEL)
    worst = max(check(binary, workdir, "rcid", None), check(binary, workdir, "other", other))
    if worst > TOLERANCE:
        sys.exit(f"FAILED: MuJoCo and pardyn differ by {worst:.2e} > {TOLERANCE:.0e}")
    run = max(run_both(binary, workdir, "rcid", None), run_both(binary, workdir, "other", other))
    if run > RUN_TOLERANCE:
        sys.exit(f"FAILED: the 0.5 s runs differ by {run:.2e} of the distance travelled > {RUN_TOLERANCE}")
    print(f"1 passed, 0 failed: MuJoCo agrees with pardyn to {worst:.2e} (bound {TOLERANCE:.0e})")


if __name__ == "__main__":
    main()
