"""Kinematics: the same numbers as the command line, identities that hold whatever the code, and
the Jacobians against finite differences of the inverse kinematics."""

import numpy as np
import pytest

import pardyn
from conftest import PRESETS, columns, random_states, run_cli

POSE = ["x", "y", "z", "psi", "theta", "phi"]
Q = [f"l{i}" for i in range(1, 7)]
# Forward kinematics converges to 1e-12 in q (its default tolerance); on these well-conditioned
# poses (κ < 100) the pose error is at most κ times that, in m and rad.
FK_POSE_TOLERANCE = 1e-10
# Central differences of IK with step h have truncation error ~ h² |q'''| and rounding error
# ~ eps/h; h = 1e-6 balances them at about 1e-9 relative to the Jacobian's entries (≤ ~10).
FD_STEP = 1e-6
FD_TOLERANCE = 1e-7


@pytest.mark.parametrize("name", PRESETS)
def test_inverse_kinematics_matches_the_cli_bit_for_bit(binary, name):
    m = pardyn.Model.preset(name)
    x, _, _ = random_states(m, 50, seed=1)
    header, out = run_cli(binary, ["inverse-kinematics", "--model", f"preset:{name}"], x, POSE)
    np.testing.assert_array_equal(pardyn.inverse_kinematics(m, x), columns(header, out, Q))


@pytest.mark.parametrize("name", PRESETS)
def test_forward_kinematics_inverts_inverse_kinematics(binary, name):
    m = pardyn.Model.preset(name)
    x, _, _ = random_states(m, 50, seed=2)
    q = pardyn.inverse_kinematics(m, x)
    np.testing.assert_allclose(pardyn.forward_kinematics(m, q), x, rtol=0, atol=FK_POSE_TOLERANCE)
    header, out = run_cli(binary, ["forward-kinematics", "--model", f"preset:{name}"], q, Q)
    # Both start Newton from home: the same iterates, the same numbers.
    np.testing.assert_array_equal(columns(header, out, POSE), pardyn.forward_kinematics(m, q))


def test_forward_kinematics_follows_the_guess():
    m = pardyn.Model.preset("gough-stewart")
    x, _, _ = random_states(m, 3, seed=3)
    q = pardyn.inverse_kinematics(m, x)
    np.testing.assert_allclose(pardyn.forward_kinematics(m, q, guess=x + 1e-3), x, atol=FK_POSE_TOLERANCE)
    with pytest.raises(pardyn.InputError, match="`guess`"):
        pardyn.forward_kinematics(m, q, guess=np.zeros((2, 6)))


@pytest.mark.parametrize("name", PRESETS)
def test_jacobians_are_the_derivatives_of_the_inverse_kinematics(name):
    m = pardyn.Model.preset(name)
    x, _, _ = random_states(m, 5, seed=4)
    j_c, j_e = pardyn.jacobians(m, x)
    assert j_c.shape == j_e.shape == (5, 6, 6)
    for k in range(5):
        fd = np.empty((6, 6))
        for c in range(6):
            h = np.zeros(6)
            h[c] = FD_STEP
            fd[:, c] = (pardyn.inverse_kinematics(m, x[k] + h) - pardyn.inverse_kinematics(m, x[k] - h)) / (2 * FD_STEP)
        np.testing.assert_allclose(j_e[k], fd, rtol=0, atol=FD_TOLERANCE * max(1.0, np.abs(fd).max()))
    one_c, one_e = pardyn.jacobians(m, x[0])
    np.testing.assert_array_equal(one_e, j_e[0])
    np.testing.assert_array_equal(one_c, j_c[0])


def test_every_assembly_mode_of_a_preset_reproduces_q():
    """The presets' assembly modes: home's comes first, and each mode the kinematics accepts
    gives the input q back by inverse kinematics."""
    m = pardyn.Model.preset("gough-stewart")
    q = pardyn.inverse_kinematics(m, m.home_pose)
    modes = pardyn.assembly_modes(m, q)
    n = len(modes["condition"])
    assert n >= 2 and modes["x"].shape == (n, 6) and modes["branch_ok"].dtype == bool
    np.testing.assert_allclose(modes["x"][0], m.home_pose, atol=FK_POSE_TOLERANCE)
    checked = 0
    for x, ok in zip(modes["x"], modes["branch_ok"]):
        try:
            back = pardyn.inverse_kinematics(m, x)
        except pardyn.PoseError:
            continue  # a mode may lie near a singularity that the ordinary commands refuse
        assert ok
        np.testing.assert_allclose(back, q, rtol=0, atol=1e-11)
        checked += 1
    assert checked >= 2, f"only {checked} of {n} modes could be checked"
    assert np.all(modes["residual"] <= 1e-12)

def test_assembly_modes_match_the_cli_bit_for_bit(binary):
    m = pardyn.Model.preset("hexaglide")
    q = pardyn.inverse_kinematics(m, m.home_pose + [0.01, -0.02, 0.01, 0.02, 0.0, -0.03])
    modes = pardyn.assembly_modes(m, q)
    header, out = run_cli(binary, ["forward-kinematics", "--all", "--model", "preset:hexaglide"], [q], Q)
    np.testing.assert_array_equal(columns(header, out, POSE), modes["x"])
    np.testing.assert_array_equal(columns(header, out, ["branch_ok"])[:, 0], modes["branch_ok"])
    np.testing.assert_array_equal(columns(header, out, ["condition"])[:, 0], modes["condition"])
    np.testing.assert_array_equal(columns(header, out, ["residual"])[:, 0], modes["residual"])
    assert modes["branch_ok"][0]
