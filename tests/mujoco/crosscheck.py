"""Cross-check of pardyn against MuJoCo on the model pardyn exports (run by .ci/run), with the
legs' spin (MuJoCo's universal joints against leg_spin = "exact") and the drives' rotor inertia
(the exported armature) where the models have them.

For the built-in RCID, a second, different RCID-family model, every preset (6-PUS hexaglide,
6-UPS Gough-Stewart, 6-RUS servo hexapod) and the Gough-Stewart with viscous friction and force
offsets: export the MJCF with `pardyn export-mjcf`,
draw 24 states over part of the workspace with velocities and accelerations, get the actuator forces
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
import re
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
# The raw bound on MuJoCo's soft-constraint difference: 5e-3 (RCID-family models measure 1.9e-3
# to 2.2e-3). The servo hexapod's light platform on heavy cranks magnifies the regularization:
# 8.1e-3 measured, linear in MuJoCo's 1 - d like the others (8.1e-2 at 1 - d = 1e-3), so its raw
# bound is 1e-2; the extrapolated check below holds every model to the same bound.
TOLERANCE = 5e-3

OTHER_MODEL = Path(__file__).resolve().parent.parent / "data" / "other_model.toml"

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


def set_state(m, d, x, xd, q, dq):
    """MuJoCo state for pardyn's (x, xdot) with actuator coordinates q and rates dq, any leg type.

    The actuated joint `q{i}` has its home value as `ref`, so its coordinate is q_i. The universal
    joint of `link{i}` is solved from the leg direction: its centre c moves with the actuated joint
    upstream of it (6-PUS slide, 6-RUS crank) or is fixed (6-UPS, whose slide is downstream).
    """
    r = rotation(*x[3:])
    omega = euler_rate_jacobian(x[3], x[4]) @ xd[3:]
    # The platform's three slides (P's position in {B}) and ball joint (the rotation from the
    # body's home orientation; its rate is omega in the body frame), in that order.
    free = m.joint("platform_x")
    qa, va = free.qposadr[0], free.dofadr[0]
    quat, home_inverse, relative = np.zeros(4), np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(quat, r.flatten())
    mujoco.mju_negQuat(home_inverse, m.body("platform").quat)
    mujoco.mju_mulQuat(relative, home_inverse, quat)
    d.qpos[qa : qa + 3] = x[:3]
    d.qpos[qa + 3 : qa + 7] = relative
    d.qvel[va : va + 3] = xd[:3]
    d.qvel[va + 3 : va + 6] = r.T @ omega
    for i in range(6):
        act = m.joint(f"q{i + 1}")
        d.qpos[act.qposadr[0]] = q[i]
        d.qvel[act.dofadr[0]] = dq[i]
        if is_ball(m, i):
            u = m.joint(f"u{i + 1}")
            d.qpos[u.qposadr[0] : u.qposadr[0] + 4] = [1.0, 0.0, 0.0, 0.0]
            d.qvel[u.dofadr[0] : u.dofadr[0] + 3] = 0.0
            continue
        for h in "ab":
            u = m.joint(f"u{i + 1}{h}")
            d.qpos[u.qposadr[0]] = 0.0
            d.qvel[u.dofadr[0]] = 0.0
    mujoco.mj_kinematics(m, d)
    for i in range(6):
        act = m.joint(f"q{i + 1}")
        link = m.body(f"link{i + 1}")
        c = d.xpos[link.id].copy()
        frame = d.xmat[link.id].reshape(3, 3).copy()  # the parent's orientation (U angles zero)
        # Velocity of the U-joint centre and angular velocity of its parent frame.
        axis, anchor = d.xaxis[act.id].copy(), d.xanchor[act.id].copy()
        if m.jnt_bodyid[act.id] == m.body_parentid[link.id]:
            if m.jnt_type[act.id] == mujoco.mjtJoint.mjJNT_SLIDE:
                c_dot, w_parent = axis * dq[i], np.zeros(3)
            else:
                w_parent = axis * dq[i]
                c_dot = np.cross(w_parent, c - anchor)
        else:
            c_dot, w_parent = np.zeros(3), np.zeros(3)
        s = d.site(f"s{i + 1}").xpos.copy()
        s_dot = xd[:3] + np.cross(omega, s - x[:3])
        a, a_dot = s - c, s_dot - c_dot
        length = np.linalg.norm(a)
        dw = a / length
        dw_dot = (a_dot - dw * (dw @ a_dot)) / length
        dvec = frame.T @ dw
        ddot = frame.T @ (dw_dot - np.cross(w_parent, dw))
        if is_ball(m, i):
            # A ball joint (a 6-RUS link with ball joints at both ends): the shortest turn from the
            # link's home direction to dvec, and an angular velocity without spin about the link
            # (pardyn's ball-jointed link, whose free spin is zero), relative to the parent, in the
            # link's frame.
            u = m.joint(f"u{i + 1}")
            home = m.site(f"e{i + 1}").pos / np.linalg.norm(m.site(f"e{i + 1}").pos)
            axis = np.cross(home, dvec)
            angle = math.atan2(np.linalg.norm(axis), home @ dvec)
            quat = np.zeros(4)
            mujoco.mju_axisAngle2Quat(quat, axis / max(np.linalg.norm(axis), 1e-300), angle)
            turn = np.zeros(9)
            mujoco.mju_quat2Mat(turn, quat)
            # The link turns with dw x dw_dot in {B}; relative to the parent, in the parent's frame.
            w_rel = frame.T @ (np.cross(dw, dw_dot) - w_parent)
            d.qpos[u.qposadr[0] : u.qposadr[0] + 4] = quat
            d.qvel[u.dofadr[0] : u.dofadr[0] + 3] = turn.reshape(3, 3).T @ w_rel
            continue
        ja, jb = m.joint(f"u{i + 1}a"), m.joint(f"u{i + 1}b")
        e1, e2 = m.jnt_axis[ja.id], m.jnt_axis[jb.id]
        e3 = np.cross(e1, e2)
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


def is_ball(m, i):
    """Whether leg i's link hangs on a ball joint `u{i+1}` (a 6-RUS link with ball joints at both
    ends) rather than the universal joint's two hinges."""
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"u{i + 1}") >= 0


def platform_acceleration(m, d, x, xd, r):
    """pardyn's xddot from MuJoCo's qacc of the platform's joints (v-dot in {B}, omega-dot in the body)."""
    va = m.joint("platform_x").dofadr[0]
    v_dot = d.qacc[va : va + 3].copy()
    w_dot = r @ d.qacc[va + 3 : va + 6]
    j_a = euler_rate_jacobian(x[3], x[4])
    j_a_dot = euler_rate_jacobian_dot(x[3], x[4], xd[3], xd[4])
    e_ddot = np.linalg.solve(j_a, w_dot - j_a_dot @ xd[3:])
    return np.concatenate([v_dot, e_ddot])


def worst_relative(values, expected):
    """max over states of the translational and rotational parts' max-norm difference, each
    relative to its own size (platform accelerations, or six actuator forces)."""
    worst = 0.0
    for a, e in zip(values, expected):
        for part in (slice(0, 3), slice(3, 6)):
            scale = max(np.abs(e[part]).max(), 1e-300)
            worst = max(worst, np.abs(a[part] - e[part]).max() / scale)
    return worst


def to_pinocchio(m, d, model, neutral):
    """Pinocchio's q and v of MuJoCo's state on the same MJCF (joints matched by name, starting from
    Pinocchio's `neutral` configuration; Pinocchio's q is MuJoCo's qpos, `ref` included, with
    quaternions reordered as x, y, z, w)."""
    q, v = neutral.copy(), np.zeros(model.nv)
    for j, name in zip(model.joints[1:], model.names[1:]):
        first = name.removeprefix("Composite_")
        adr, vadr = m.joint(first).qposadr[0], m.joint(first).dofadr[0]
        qpos = d.qpos[adr : adr + j.nq].copy()
        if first == "platform_x":  # three slides then a ball: MuJoCo's w, x, y, z
            w, x, y, z = d.qpos[adr + 3 : adr + 7]
            qpos[3:] = [x, y, z, w]
        elif j.nq == 4:  # a ball joint (a 6-RUS link's lower end)
            w, x, y, z = qpos
            qpos = np.array([x, y, z, w])
        q[j.idx_q : j.idx_q + j.nq] = qpos
        v[j.idx_v : j.idx_v + j.nv] = d.qvel[vadr : vadr + j.nv]
    return q, v


def states(home, count, rng, radius, angle):
    """Poses in a ball of `radius` about home and rotations up to `angle` (deg) per Euler angle,
    rates and accelerations scaled to them (for the RCID: 10 mm, 10 deg, 0.2 m/s, 3 m/s^2)."""
    out = []
    while len(out) < count:
        p = rng.uniform(-1, 1, 3)
        if np.linalg.norm(p) > 1:
            continue
        pose = np.concatenate([p * radius + home, rng.uniform(-1, 1, 3) * math.radians(angle)])
        w = angle / 10
        rate = np.concatenate([rng.uniform(-20, 20, 3) * radius, rng.uniform(-2.0, 2.0, 3) * w])
        acc = np.concatenate([rng.uniform(-300, 300, 3) * radius, rng.uniform(-30, 30, 3) * w])
        out.append((pose, rate, acc))
    return out


def table(header, data):
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for row in data:
        w.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


# MuJoCo's regularization is set by the constraint impedance d: the acceleration error is nearly
# linear in 1 - d (measured: 1.94e-3, 1.94e-2, 1.93e-1 on the RCID for 1 - d = 1e-4, 1e-3, 1e-2).
# Three solves, at the exported 1 - d = 1e-4 and at 3e-4 and 1e-3, extrapolated by their quadratic
# to d = 1, remove it and leave what really differs between the two models, and rounding:
# - models with leg_spin = "exact" (the [[legs]] presets): MuJoCo's universal joints spin the legs
#   as pardyn's do; measured 3.0e-12 (Gough-Stewart), 7.7e-9 (hexaglide), 9.5e-7 (servo hexapod,
#   whose light platform on heavy cranks leaves a third-order remainder); bound 5e-6, as for the
#   second model with spinless links (I_Lxx = 1e-13: 1.6e-9 measured);
# - models with leg_spin = "none" (the [geometry] RCID and the second model): the legs' spin, which
#   the paper's eq. 64 leaves out and MuJoCo's universal joints have: 4.6e-5 (RCID), 5.9e-5
#   (second model); bound 5e-4. The second model with leg_spin = "exact" is checked to the 5e-6.
IMPEDANCE = ("0.9999 0.9999 0.001", 1e-4)
IMPEDANCE_COARSE = [("0.9997 0.9997 0.001", 3e-4), ("0.999 0.999 0.001", 1e-3)]
EXTRAPOLATED_TOLERANCE = 5e-4
EXACT_TOLERANCE = 5e-6


def error(acc_mj, acc_pd, kind, m):
    if kind == "dynamic":
        return max(
            np.abs(acc_mj[:3] - acc_pd[:3]).max() / np.abs(acc_pd[:3]).max(),
            np.abs(acc_mj[3:] - acc_pd[3:]).max() / np.abs(acc_pd[3:]).max(),
        )
    # At rest the exact acceleration is zero: measure against gravity (angular terms times the
    # platform's characteristic length).
    g = np.linalg.norm(m.opt.gravity)
    ell = np.mean([np.linalg.norm(m.site(f"s{i}").pos) for i in range(1, 7)])
    return max(np.abs(acc_mj[:3]).max() / g, np.abs(acc_mj[3:]).max() * ell / g)


def check(binary, workdir, name, model_file, radius, angle):
    margs = ["--model", str(model_file)] if model_file else []
    xml = workdir / f"{name}.xml"
    pardyn(binary, ["export-mjcf", *margs, "--output", str(xml)], "")
    text = xml.read_text()
    assert f'solimp="{IMPEDANCE[0]}"' in text
    paths = [xml]
    for k, (solimp, _) in enumerate(IMPEDANCE_COARSE):
        coarse = workdir / f"{name}-coarse{k}.xml"
        coarse.write_text(text.replace(f'solimp="{IMPEDANCE[0]}"', f'solimp="{solimp}"'))
        paths.append(coarse)
    models = [mujoco.MjModel.from_xml_path(str(p)) for p in paths]
    for mm in models:
        # The export bounds each control by the actuator's force rating; the sampled states ask
        # for more than a rated actuator gives (up to 30 m/s^2 on the Gough-Stewart): the check is
        # of the dynamics, so the controls go unclamped.
        mm.actuator_ctrllimited[:] = 0
    datas = [mujoco.MjData(m) for m in models]
    m = models[0]
    home = m.body("platform").pos.copy()
    rng = np.random.default_rng(2008)
    worst = {"dynamic": 0.0, "static": 0.0, "residual": 0.0, "extrapolated": 0.0}
    sets = [("dynamic", states(home, 24, rng, radius, angle)), ("static", states(home, 8, rng, radius, angle))]
    for kind, sample in sets:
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
            acc = []
            for mm, d in zip(models, datas):
                rot, residual = set_state(mm, d, x, xd, l, dl)
                worst["residual"] = max(worst["residual"], residual)
                d.ctrl[:] = tau
                mujoco.mj_forward(mm, d)
                acc.append(platform_acceleration(mm, d, x, xd, rot))
            # The quadratic through the three solves, at 1 - d = 0 (Lagrange's form).
            h = [IMPEDANCE[1]] + [e for _, e in IMPEDANCE_COARSE]
            extrapolated = sum(
                a * math.prod(h[j] / (h[j] - h[k]) for j in range(3) if j != k) for k, a in enumerate(acc)
            )
            worst[kind] = max(worst[kind], error(acc[0], acc_pd, kind, m))
            worst["extrapolated"] = max(worst["extrapolated"], error(extrapolated, acc_pd, kind, m))
    tid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXT, "pardyn_type")
    adr = m.text_adr[tid]
    kind = bytes(m.text_data[adr : adr + m.text_size[tid] - 1]).decode()
    print(
        f"{name} ({kind}): platform accelerations, MuJoCo vs pardyn: max relative difference {worst['dynamic']:.2e} "
        f"over 24 moving states; at rest under pardyn's static forces |a|/g <= {worst['static']:.2e} over 8 poses; "
        f"extrapolated to a hard constraint {worst['extrapolated']:.2e}; assembly residual {worst['residual']:.1e} m"
    )
    return max(worst["dynamic"], worst["static"]), worst["extrapolated"]


# The 0.5 s open-loop runs: both integrate RK4 at 0.25 ms from the same state under the same
# forces (pardyn's feedforward of the built-in circle, held for each 0.25 ms step). The platform
# travels 3.8 mm (RCID) to 46 mm (Gough-Stewart); the runs end 8.7e-8 (Gough-Stewart) to 3.1e-5
# (other model, hexaglide) of that distance apart (the plant's open-loop instability amplifies the
# constraint softness). The bound on the position difference relative to the distance travelled
# is 1e-3.
RUN_TOLERANCE = 1e-3


def run_both(binary, workdir, name, model_file):
    margs = ["--model", str(model_file)] if model_file else []
    m = mujoco.MjModel.from_xml_path(str(workdir / f"{name}.xml"))
    m.actuator_ctrllimited[:] = 0  # pardyn's simulate does not clamp either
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
    free = m.joint("platform_x").qposadr[0]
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


def other_elbows(toml, legs):
    """The model file `toml` with the 6-RUS legs `legs` (1-based) on the other elbow."""
    head, *blocks = toml.split("[[legs]]")
    out = [head]
    for i, block in enumerate(blocks, start=1):
        if i in legs:
            block = re.sub(r"elbow = 1(\.0)?", "elbow = -1", block)
            block = re.sub(r"stroke = \[[^]]*\]", "stroke = [-2.0, 2.0]", block)
            block = re.sub(r"crank_zero = \[([^]]*)\]",
                           lambda m: "crank_zero = [" + ", ".join(repr(-float(v)) for v in m.group(1).split(",")) + "]",
                           block)
        out.append(block)
    return "[[legs]]".join(out)


def main():
    binary, workdir = sys.argv[1], Path(sys.argv[2])
    workdir.mkdir(parents=True, exist_ok=True)
    other = OTHER_MODEL
    spinless = workdir / "other-spinless.toml"
    spinless.write_text(other.read_text().replace("inertia = [2.0e-6, 6.0e-5, 6.0e-5]", "inertia = [1e-13, 6.0e-5, 6.0e-5]"))
    exact = workdir / "other-exact.toml"
    exact.write_text(other.read_text() + '\n[mechanism]\nleg_spin = "exact"\n')
    # (name, --model, radius (m), angle (deg)) of the sampled states (part of each task
    # workspace), the raw bound and the extrapolated bound.
    models = [
        ("rcid", None, 0.010, 10, TOLERANCE, EXTRAPOLATED_TOLERANCE),
        ("other", other, 0.010, 10, TOLERANCE, EXTRAPOLATED_TOLERANCE),
        ("other-spinless", spinless, 0.010, 10, TOLERANCE, EXACT_TOLERANCE),
        ("other-exact", exact, 0.010, 10, TOLERANCE, EXACT_TOLERANCE),
        ("hexaglide", "preset:hexaglide", 0.05, 10, TOLERANCE, EXACT_TOLERANCE),
        ("gough-stewart", "preset:gough-stewart", 0.10, 6, TOLERANCE, EXACT_TOLERANCE),
        ("servo-hexapod", "preset:servo-hexapod", 0.005, 5, 1e-2, EXACT_TOLERANCE),
    ]
    # Actuator friction as MuJoCo can say it exactly: viscous (the joint's damping) and a
    # constant offset (the actuator's affine bias); pardyn's tanh Coulomb term is not MuJoCo's
    # frictionloss, so it is left out here.
    friction = workdir / "gough-stewart-friction.toml"
    friction.write_text(pardyn(binary, ["model", "--model", "preset:gough-stewart"], "")
                        + "\n[friction]\nviscous = [300.0, 280.0, 320.0, 300.0, 250.0, 310.0]\n"
                        + "offset = [5.0, -4.0, 3.0, 0.0, 2.0, -1.0]\n")
    models.append(("gough-stewart-friction", friction, 0.10, 6, TOLERANCE, EXACT_TOLERANCE))
    # The other elbow: the servo hexapod with legs 2, 4 and 6 bent the other way (their crank zero
    # turned by pi, so that the other root lies near q = 0, inside a stroke of +-2 rad).
    mixed = workdir / "servo-hexapod-mixed-elbows.toml"
    mixed.write_text(other_elbows(pardyn(binary, ["model", "--model", "preset:servo-hexapod"], ""), [2, 4, 6]))
    # Its raw difference, MuJoCo's soft-constraint regularization, measures 9.7e-3 (the preset's
    # 8.1e-3): a raw bound of 2e-2; the extrapolated one is the exact check (3.9e-7 measured).
    models.append(("servo-hexapod-mixed-elbows", mixed, 0.005, 5, 2e-2, EXACT_TOLERANCE))
    worst, extrapolated = 0.0, 0.0
    for name, model, radius, angle, bound, bound_extrapolated in models:
        raw, ext = check(binary, workdir, name, model, radius, angle)
        if raw > bound:
            sys.exit(f"FAILED: {name}: MuJoCo and pardyn differ by {raw:.2e} > {bound:.0e}")
        if ext > bound_extrapolated:
            sys.exit(f"FAILED: {name}: extrapolated to a hard constraint, MuJoCo and pardyn differ by {ext:.2e} > {bound_extrapolated:.0e}")
        worst, extrapolated = max(worst, raw), max(extrapolated, ext)
    run = max(run_both(binary, workdir, name, model) for name, model, *_ in models)
    if run > RUN_TOLERANCE:
        sys.exit(f"FAILED: the 0.5 s runs differ by {run:.2e} of the distance travelled > {RUN_TOLERANCE}")
    print(f"1 passed, 0 failed: MuJoCo agrees with pardyn to {worst:.2e} on {len(models)} models, "
          f"{extrapolated:.2e} extrapolated to a hard constraint")


if __name__ == "__main__":
    main()
