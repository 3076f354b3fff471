"""Errors: each library error is its own exception, a ValueError where the input caused it,
naming the leg and, in a batch, the lowest failing row."""

import re

import numpy as np
import pytest

import pardyn
from conftest import random_states


def leg_in_message(e):
    return int(re.search(r"leg (\d)", str(e)).group(1))


def test_outside_stroke_names_its_leg_and_row():
    m = pardyn.Model.preset("rcid")
    x = np.tile(m.home_pose, (1000, 1))
    x[700, 2] += 0.1
    x[300, 2] -= 0.1
    with pytest.raises(pardyn.OutsideStrokeError) as e:
        pardyn.inverse_kinematics(m, x)
    assert isinstance(e.value, ValueError) and isinstance(e.value, pardyn.PoseError)
    assert e.value.row == 300
    assert str(e.value).startswith("row 300: ")
    assert e.value.leg == leg_in_message(e.value)
    # The leg is the one whose coordinate is out of the stroke.
    with pytest.raises(pardyn.OutsideStrokeError) as one:
        pardyn.inverse_kinematics(m, x[300])
    assert one.value.row is None
    assert 1 <= one.value.leg <= 6 and one.value.leg == leg_in_message(one.value)


def test_unreachable_names_the_leg_that_misses():
    m = pardyn.Model.preset("servo-hexapod")
    x = m.home_pose + np.array([0.0, 0.0, 0.2, 0, 0, 0])
    with pytest.raises(pardyn.UnreachableError) as e:
        pardyn.inverse_dynamics(m, x, np.zeros(6), np.zeros(6))
    assert e.value.leg == leg_in_message(e.value)
    assert "misses" in str(e.value)


def test_the_leg_named_is_the_leg_at_fault():
    """Move the platform sideways until a leg leaves its stroke; the error must name the leg
    found independently from the geometry."""
    m = pardyn.Model.preset("rcid")
    for lift in np.linspace(0.0, 0.05, 11):
        x = m.home_pose + np.array([0.0, 0.03, lift, 0, 0, 0])
        try:
            pardyn.inverse_kinematics(m, x)
        except pardyn.OutsideStrokeError as e:
            # For a 6-PUS with vertical rails, q_i = s_iz − sqrt(L² − horizontal distance²):
            # the leg below its stroke is the one with the largest horizontal distance.
            s = m.platform_points + x[:3]  # home orientation is the identity's
            d = np.linalg.norm(s[:, :2] - m.base_points[:, :2], axis=1)
            assert e.leg == int(np.argmax(d)) + 1
            return
    pytest.fail("no pose of the sweep left the stroke")


def test_non_finite_and_singular_inputs():
    m = pardyn.Model.preset("gough-stewart")
    z = np.zeros(6)
    with pytest.raises(pardyn.NonFiniteError, match="not finite"):
        pardyn.inverse_dynamics(m, m.home_pose, z, np.full(6, np.nan))
    x = m.home_pose.copy()
    x[4] = np.pi / 2
    with pytest.raises(pardyn.EulerSingularityError) as e:
        pardyn.inverse_kinematics(m, x)
    assert isinstance(e.value, pardyn.SingularityError) and e.value.leg is None


def test_bad_arguments_are_input_errors():
    m = pardyn.Model.preset("rcid")
    z = np.zeros(6)
    with pytest.raises(pardyn.InputError, match=r"`x` must have shape \(6,\) or \(N, 6\)"):
        pardyn.inverse_kinematics(m, np.zeros(5))
    with pytest.raises(pardyn.InputError, match="`x_dot` must have the shape of `x`"):
        pardyn.inverse_dynamics(m, np.zeros((3, 6)), np.zeros((2, 6)), np.zeros((3, 6)))
    with pytest.raises(pardyn.InputError, match="not an array of numbers"):
        pardyn.inverse_dynamics(m, ["a"] * 6, z, z)
    with pytest.raises(ValueError):
        pardyn.inverse_dynamics(m, m.home_pose, z, z, wrench=np.zeros((4, 6)))
    with pytest.raises(TypeError):
        pardyn.inverse_dynamics("not a model", m.home_pose, z, z)


def test_batch_errors_name_the_lowest_row_whatever_the_threads():
    m = pardyn.Model.preset("hexaglide")
    x, xd, xdd = random_states(m, 5000, seed=11)
    bad = [4999, 2600, 1234]
    for r in bad:
        x[r, 2] += 1.0
    with pytest.raises(pardyn.PoseError) as e:
        pardyn.inverse_dynamics(m, x, xd, xdd)
    assert e.value.row == 1234
