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


# Hostile inputs of a new user (the CLI refuses each of them the same way).


def test_a_result_that_overflows_is_a_non_finite_error_naming_the_input():
    """Finite but huge rates overflow the velocity products: refused, not six NaNs."""
    m = pardyn.Model.preset("gough-stewart")
    huge = np.full(6, 1e200)
    z = np.zeros(6)
    calls = [
        lambda: pardyn.inverse_dynamics(m, m.home_pose, huge, z),
        lambda: pardyn.inverse_dynamics(m, np.tile(m.home_pose, (3, 1)), np.tile(huge, (3, 1)), np.zeros((3, 6))),
        lambda: pardyn.inverse_dynamics(m, m.home_pose, huge, z, breakdown=True),
        lambda: pardyn.forward_dynamics(m, m.home_pose, huge, z),
        lambda: pardyn.regressor(m, m.home_pose, huge, z),
    ]
    for call in calls:
        with pytest.raises(pardyn.NonFiniteError, match=r"overflow f64 \(the largest is `velocity\[0\]` = 1e200\)"):
            call()
    # The largest input named is the one that is: a vertical acceleration of 1e307 at rest
    # (786 kg × 1e307 overflows).
    xdd = np.zeros(6)
    xdd[2] = 1e307
    with pytest.raises(pardyn.NonFiniteError, match=r"`acceleration\[2\]` = 1e307"):
        pardyn.inverse_dynamics(m, m.home_pose, z, xdd)


def test_with_gravity_refuses_a_non_finite_vector():
    m = pardyn.Model.preset("rcid")
    for g in ([0, 0, np.nan], [np.inf, 0, 0]):
        with pytest.raises(pardyn.ModelError, match="environment.gravity.*must be finite"):
            m.with_gravity(g)
    tilted = m.with_gravity([0.0, 1.0, -9.76])
    assert list(tilted.gravity) == [0.0, 1.0, -9.76]


def test_out_is_checked_for_its_shape_and_may_be_an_input():
    m = pardyn.Model.preset("rcid")
    x, xd, xdd = random_states(m, 4, seed=3)
    expected = pardyn.inverse_dynamics(m, x, xd, xdd)
    # Same number of values, wrong shape: refused, and nothing written.
    flat = np.zeros(24)
    with pytest.raises(pardyn.InputError, match=r"`out` must have shape \[4, 6\]; it has shape \[24\]"):
        pardyn.inverse_dynamics(m, x, xd, xdd, out=flat)
    assert not flat.any()
    with pytest.raises(pardyn.InputError, match=r"`out` must have shape \[6\]"):
        pardyn.forward_dynamics(m, x[0], xd[0], expected[0], out=np.zeros((1, 6)))
    with pytest.raises(pardyn.InputError, match="float64 numpy array.*list"):
        pardyn.inverse_dynamics(m, x, xd, xdd, out=[0.0] * 24)
    # An input as out: written with the result, as numpy's out= does.
    acc = xdd.copy()
    returned = pardyn.inverse_dynamics(m, x, xd, acc, out=acc)
    assert returned is acc
    np.testing.assert_array_equal(acc, expected)
    one = x[1].copy()
    pardyn.inverse_dynamics(m, one, xd[1], xdd[1], out=one)
    np.testing.assert_array_equal(one, expected[1])


def test_complex_input_is_refused():
    m = pardyn.Model.preset("rcid")
    with pytest.raises(pardyn.InputError, match="`x` is complex"):
        pardyn.inverse_kinematics(m, m.home_pose + 0j)
    with pytest.raises(pardyn.InputError, match="`x_dot` is complex"):
        pardyn.inverse_dynamics(m, m.home_pose, np.zeros(6) + 1e-3j, np.zeros(6))


def test_counts_are_input_errors_naming_the_argument():
    m = pardyn.Model.preset("rcid")
    q = pardyn.inverse_kinematics(m, m.home_pose)
    for bad in (-1, 0, 2.5, True, 10**30):
        with pytest.raises(pardyn.InputError, match="`max_iterations` must be an integer of at least 1"):
            pardyn.forward_kinematics(m, q, max_iterations=bad)
    np.testing.assert_allclose(pardyn.forward_kinematics(m, q, max_iterations=50), m.home_pose, atol=1e-12)
    with pytest.raises(pardyn.InputError, match="`harmonics` must be an integer"):
        pardyn.excite(m, harmonics=-5)
    with pytest.raises(pardyn.InputError, match="`seed` must be an integer of at least 0"):
        pardyn.excite(m, seed=-1)


def test_sizes_are_bounded_as_on_the_command_line():
    m = pardyn.Model.preset("rcid")
    with pytest.raises(pardyn.InputError, match="1000 harmonics .* allow_large=True"):
        pardyn.excite(m, harmonics=1000)
    with pytest.raises(pardyn.InputError, match="candidates"):
        pardyn.excite(m, candidates=10**6)
    with pytest.raises(pardyn.InputError, match="samples"):
        pardyn.excite(m, rate=1e9)
    for cells in (float("inf"), -1, 0, float("nan"), 1e10):
        with pytest.raises(pardyn.InputError, match="`cells`"):
            pardyn.design_metrics(m, cells=cells)


def test_a_model_file_that_cannot_be_read_is_an_os_error_of_its_kind(tmp_path):
    missing = tmp_path / "robot.toml"
    with pytest.raises(FileNotFoundError) as e:
        pardyn.Model.from_file(str(missing))
    assert isinstance(e.value, pardyn.ModelFileNotFoundError) and isinstance(e.value, pardyn.PardynError)
    assert e.value.filename == str(missing) and e.value.errno == 2
    with pytest.raises(pardyn.ModelFileNotFoundError):
        pardyn.Model.load(str(missing))
    with pytest.raises(pardyn.ModelFileError) as d:
        pardyn.Model.from_file(str(tmp_path))  # a directory
    assert isinstance(d.value, OSError)
    # Every exception class of pardyn.errors is a PardynError and a builtin one.
    for name in dir(pardyn.errors):
        cls = getattr(pardyn.errors, name)
        if isinstance(cls, type) and issubclass(cls, Exception) and cls is not pardyn.PardynError:
            assert issubclass(cls, pardyn.PardynError), name
            assert any(b.__module__ == "builtins" and b is not Exception for b in cls.__mro__[1:]), name
