"""Pinocchio reads pardyn's exported MJCF with its loop constraints, and its exact constrained
forward dynamics (constraintDynamics, a KKT solve) agrees with pardyn's forward dynamics on every
preset: a second exact engine beside MuJoCo's soft one.

MuJoCo (with tests/mujoco/crosscheck.py's set_state) puts the legs' universal joints in the
assembled configuration of each state; the state then goes joint by joint to Pinocchio's
coordinates (Pinocchio's q is MuJoCo's qpos, `ref` included; quaternions reordered as x, y, z, w).

The export carries every body's true inertia, the legs' axial moments included, and its universal
joints make the leg bodies spin about their axes as pardyn's `leg_spin = "exact"` does (the
default of `[[legs]]` files; the rcid preset, the paper's model, is made exact here). A 6-RUS link
with ball joints at both ends hangs on a ball joint, its spin free. The paper's no-spin legs
(`leg_spin = "none"`, eq. 64) differ from Pinocchio by the spin the joints impose, by far more
than the bar (measured with this test).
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


# The no-spin model must be farther from Pinocchio than this, so that the agreement of the exact
# one (4e-13 to 9e-13 measured) shows the spin: without it, 8.2e-8 (Gough-Stewart, whose cockpit
# outweighs its legs' axial moments) to 4.4e-5 (servo hexapod with universal lower joints).
SPIN_EFFECT_MIN = 10 * PINOCCHIO_RELATIVE


def with_spin(model, spin):
    """The model with `[mechanism] leg_spin = spin`, every other number unchanged."""
    text = model.to_toml()
    text = "\n".join(l for l in text.splitlines() if not l.startswith("leg_spin ="))
    return pardyn.Model.from_toml(text.replace("[mechanism]\n", f'[mechanism]\nleg_spin = "{spin}"\n', 1) + "\n")


def universal_lower_joints(model):
    """A 6-RUS model with universal joints at the crank ends (its links then spin)."""
    text = "\n".join(l for l in model.to_toml().splitlines() if not l.startswith("rus_lower_joint ="))
    return pardyn.Model.from_toml(text.replace("[mechanism]\n", '[mechanism]\nrus_lower_joint = "universal"\n', 1) + "\n")


def constrained_accelerations(binary, tmp_path, m, tag, x, xd, tau):
    """Pinocchio's platform accelerations under actuator forces `tau` at the states (x, xd), on
    the MJCF export of `m`."""
    (tmp_path / f"{tag}.toml").write_text(m.to_toml())
    xml = tmp_path / f"{tag}.xml"
    subprocess.run([str(binary), "export-mjcf", "--model", str(tmp_path / f"{tag}.toml"), "-o", str(xml)], check=True)
    model, constraints = pin.buildModelAndLegacyConstraintsFromMJCF(str(xml))
    mj = mujoco.MjModel.from_xml_path(str(xml))
    d = mujoco.MjData(mj)
    assert model.nv == mj.nv and len(constraints) == 6
    data = model.createData()
    cdatas = pin.StdVec_RigidConstraintData()
    for c in constraints:
        cdatas.append(c.createData())
    pin.initConstraintDynamics(model, data, constraints, cdatas)
    q_act = pardyn.inverse_kinematics(m, x)
    q_act_dot = np.einsum("nij,nj->ni", pardyn.jacobians(m, x)[1], xd)
    out = []
    for k in range(len(x)):
        r, residual = crosscheck.set_state(mj, d, x[k], xd[k], q_act[k], q_act_dot[k])
        assert residual < ASSEMBLY_RESIDUAL
        q, v = crosscheck.to_pinocchio(mj, d, model, pin.neutral(model))
        u = np.zeros(model.nv)
        for i in range(6):
            u[mj.joint(f"q{i + 1}").dofadr[0]] = tau[k, i]
        a = pin.constraintDynamics(model, data, q, v, u, constraints, cdatas)
        d.qacc[:] = a
        out.append(crosscheck.platform_acceleration(mj, d, x[k], xd[k], r))
    return np.array(out)


CASES = [(name, False) for name in PRESETS] + [("servo-hexapod", True)]


@pytest.mark.parametrize("name,universal", CASES, ids=[n + ("-universal" if u else "") for n, u in CASES])
def test_constraint_dynamics_agrees_with_pardyn(binary, tmp_path, name, universal):
    m = with_spin(pardyn.Model.preset(name), "exact")
    if universal:
        m = universal_lower_joints(m)
    x, xd, xdd = random_states(m, 12, seed=16)
    tau = pardyn.inverse_dynamics(m, x, xd, xdd)
    acc = constrained_accelerations(binary, tmp_path, m, "exact", x, xd, tau)
    # pardyn's forward dynamics of the same forces gives back the accelerations asked for.
    expected = np.array([pardyn.forward_dynamics(m, x[k], xd[k], tau[k]) for k in range(len(x))])
    np.testing.assert_allclose(expected, xdd, rtol=0, atol=1e-9 * np.abs(xdd).max())
    worst = crosscheck.worst_relative(acc, expected)
    # The paper's legs without spin, under their own forces for the same motion.
    none = with_spin(m, "none")
    tau_none = pardyn.inverse_dynamics(none, x, xd, xdd)
    acc_none = constrained_accelerations(binary, tmp_path, m, "none", x, xd, tau_none)
    effect = crosscheck.worst_relative(acc_none, xdd)
    print(f"{name}{' (universal lower joints)' if universal else ''}: Pinocchio constraintDynamics vs pardyn forward "
          f"dynamics: {worst:.2e} relative with leg_spin = exact, {effect:.2e} without spin")
    assert worst < PINOCCHIO_RELATIVE, worst
    balls = pardyn.Model.preset(name).kind == "6-RUS" and not universal
    if balls:
        # Ball joints at both ends: the spin is free, and both models are the same dynamics.
        assert effect < PINOCCHIO_RELATIVE, effect
    else:
        assert effect > SPIN_EFFECT_MIN, effect
