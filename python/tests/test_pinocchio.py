"""Pinocchio reads pardyn's exported MJCF with its loop constraints, and its exact constrained
forward dynamics (constraintDynamics, a KKT solve) agrees with pardyn's forward dynamics on every
preset: a second exact engine beside MuJoCo's soft one.

MuJoCo (with tests/mujoco/crosscheck.py's set_state) puts the legs' universal joints in the
assembled configuration of each state; the state then goes joint by joint to Pinocchio's
coordinates (Pinocchio's q is MuJoCo's qpos, `ref` included; quaternions reordered as x, y, z, w).

A universal joint makes a leg body spin about its own axis as its angles change; pardyn's leg
model (the paper's eq. 64) has no such spin, so the comparison gives the leg bodies no inertia
about their axis (which pardyn's dynamics never uses, checked below). With the presets' axial
inertias the exported mechanism differs from pardyn's model by that spin energy: from 8e-8
(Gough–Stewart) and 4e-7 (RCID) to 5e-5 (servo hexapod) of the platform's acceleration,
measured with this test.
"""

import importlib.util
import subprocess

import numpy as np
import pytest

import pardyn
from conftest import PRESETS, REPO, random_states

pin = pytest.importorskip("pinocchio")
mujoco = pytest.importorskip("mujoco")

# Pinocchio's constraintDynamics solves the KKT system of the acceleration-level constraints in
# floating point (its proximal iterations stop at 1e-12); pardyn solves the same dynamics in
# closed form. The two agree to rounding times the conditioning of the constrained inertia.
PINOCCHIO_RELATIVE = 1e-9
# An assembled state: the platform and leg joints close every loop to rounding.
ASSEMBLY_RESIDUAL = 1e-12

spec = importlib.util.spec_from_file_location("crosscheck", REPO / "tests" / "mujoco" / "crosscheck.py")
crosscheck = importlib.util.module_from_spec(spec)
spec.loader.exec_module(crosscheck)


def without_spin_inertia(model):
    """The model with its leg bodies' inertia about their own axis set to zero (I_xx of `link`,
    `cylinder`, `piston`), which pardyn's leg model (eq. 64: ω = a × ȧ / L², no spin about the
    leg) never excites, and every other number unchanged."""
    lines, section = [], None
    for line in model.to_toml().splitlines():
        if line.startswith("["):
            section = line.strip("[] ").split("]")[0]
        if section in ("link", "cylinder", "piston") and line.startswith("inertia = ["):
            values = line.split("[", 1)[1].split("]", 1)[0].split(",")
            line = "inertia = [0.0, " + ",".join(values[1:]) + "]"
        lines.append(line)
    return pardyn.Model.from_toml("\n".join(lines) + "\n")


def to_pinocchio(mj, d, model):
    """Pinocchio's q and v of MuJoCo's state (joints matched by name)."""
    q, v = pin.neutral(model), np.zeros(model.nv)
    for j, name in zip(model.joints[1:], model.names[1:]):
        first = name.removeprefix("Composite_")
        adr, vadr = mj.joint(first).qposadr[0], mj.joint(first).dofadr[0]
        qpos = d.qpos[adr : adr + j.nq].copy()
        if first == "platform_x":  # three slides then a ball: MuJoCo's w, x, y, z
            w, x, y, z = d.qpos[adr + 3 : adr + 7]
            qpos[3:] = [x, y, z, w]
        q[j.idx_q : j.idx_q + j.nq] = qpos
        v[j.idx_v : j.idx_v + j.nv] = d.qvel[vadr : vadr + j.nv]
    return q, v


@pytest.mark.parametrize("name", PRESETS)
def test_constraint_dynamics_agrees_with_pardyn(binary, tmp_path, name):
    m = without_spin_inertia(pardyn.Model.preset(name))
    (tmp_path / "model.toml").write_text(m.to_toml())
    xml = tmp_path / f"{name}.xml"
    subprocess.run([str(binary), "export-mjcf", "--model", str(tmp_path / "model.toml"), "-o", str(xml)], check=True)
    model, constraints = pin.buildModelAndLegacyConstraintsFromMJCF(str(xml))
    # MuJoCo only assembles the legs (kinematics): it needs positive inertias, so it reads the
    # preset's own export, whose joints are the same.
    xml = tmp_path / f"{name}-mujoco.xml"
    subprocess.run([str(binary), "export-mjcf", "--model", f"preset:{name}", "-o", str(xml)], check=True)
    mj = mujoco.MjModel.from_xml_path(str(xml))
    d = mujoco.MjData(mj)
    assert model.nv == mj.nv and len(constraints) == 6
    data = model.createData()
    cdatas = pin.StdVec_RigidConstraintData()
    for c in constraints:
        cdatas.append(c.createData())
    pin.initConstraintDynamics(model, data, constraints, cdatas)
    x, xd, xdd = random_states(m, 12, seed=16)
    tau = pardyn.inverse_dynamics(m, x, xd, xdd)
    # pardyn's dynamics does not see the axial inertia: the preset gives the same forces.
    np.testing.assert_array_equal(pardyn.inverse_dynamics(pardyn.Model.preset(name), x, xd, xdd), tau)
    q_act = pardyn.inverse_kinematics(m, x)
    q_act_dot = np.einsum("nij,nj->ni", pardyn.jacobians(m, x)[1], xd)
    worst = 0.0
    for k in range(len(x)):
        r, residual = crosscheck.set_state(mj, d, x[k], xd[k], q_act[k], q_act_dot[k])
        assert residual < ASSEMBLY_RESIDUAL
        q, v = to_pinocchio(mj, d, model)
        u = np.zeros(model.nv)
        for i in range(6):
            u[mj.joint(f"q{i + 1}").dofadr[0]] = tau[k, i]
        a = pin.constraintDynamics(model, data, q, v, u, constraints, cdatas)
        d.qacc[:] = a
        acc = crosscheck.platform_acceleration(mj, d, x[k], xd[k], r)
        # pardyn's forward dynamics of the same forces gives back the accelerations asked for.
        expected = pardyn.forward_dynamics(m, x[k], xd[k], tau[k])
        for part in (slice(0, 3), slice(3, 6)):
            scale = max(np.abs(expected[part]).max(), 1e-300)
            worst = max(worst, np.abs(acc[part] - expected[part]).max() / scale)
        np.testing.assert_allclose(expected, xdd[k], rtol=0, atol=1e-9 * np.abs(xdd[k]).max())
    print(f"{name}: Pinocchio constraintDynamics vs pardyn forward dynamics: {worst:.2e} relative")
    assert worst < PINOCCHIO_RELATIVE, worst
