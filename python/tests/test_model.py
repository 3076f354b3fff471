"""Model: loading, the parameters readable, the round trip through TOML and pickle."""

import pickle

import numpy as np
import pytest

import pardyn
from conftest import PRESETS, REPO


def test_presets_are_listed():
    assert pardyn.presets() == PRESETS


def test_rcid_parameters_are_the_papers():
    m = pardyn.Model.preset("rcid")
    assert m.kind == "6-PUS"
    # The moving bodies: the platform and six sliders and links, as the model file lists them.
    spec = m.spec
    moving = spec["platform"]["mass"] + 6 * (spec["actuator"]["mass"] + spec["link"]["mass"])
    assert m.moving_mass == pytest.approx(moving, rel=1e-15)
    assert m.gravity.shape == (3,) and m.gravity[2] == pytest.approx(-9.81)
    assert m.strokes.shape == (6, 2)
    assert np.all(m.strokes[:, 0] < m.strokes[:, 1])
    assert m.base_points.shape == (6, 3) and m.platform_points.shape == (6, 3)
    # ℓ is the mean distance of the platform joints from P.
    assert m.characteristic_length == pytest.approx(np.linalg.norm(m.platform_points, axis=1).mean(), rel=1e-12)


@pytest.mark.parametrize("name", PRESETS)
def test_toml_and_pickle_round_trips(name):
    m = pardyn.Model.preset(name)
    again = pardyn.Model.from_toml(m.to_toml())
    assert again == m
    assert pickle.loads(pickle.dumps(m)) == m
    assert pardyn.Model.load(f"preset:{name}") == m


def test_model_file_is_read(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(pardyn.Model.preset("gough-stewart").to_toml())
    assert pardyn.Model.from_file(str(path)) == pardyn.Model.load(str(path))
    assert pardyn.Model.from_file(str(path)).kind == "6-UPS"


def test_units_follow_the_type():
    servo = pardyn.Model.preset("servo-hexapod")
    assert (servo.kind, servo.coordinate_unit, servo.force_unit) == ("6-RUS", "rad", "N·m")
    gs = pardyn.Model.preset("gough-stewart")
    assert (gs.coordinate_unit, gs.force_unit) == ("m", "N")


def test_with_gravity_changes_only_gravity():
    m = pardyn.Model.preset("rcid")
    g = m.with_gravity([0.0, 0.0, -1.62])
    z = np.zeros(6)
    # At rest at home every actuator carries a sixth of the weight: τ scales with g.
    tau = pardyn.inverse_dynamics(m, m.home_pose, z, z)
    tau_moon = pardyn.inverse_dynamics(g, g.home_pose, z, z)
    np.testing.assert_allclose(tau_moon, tau * 1.62 / 9.81, rtol=1e-13)


def test_with_design_scales_the_base():
    m = pardyn.Model.preset("gough-stewart")
    d = m.with_design(base_radius=1.2)
    np.testing.assert_allclose(d.base_points[:, :2], 1.2 * m.base_points[:, :2], rtol=1e-15)
    np.testing.assert_array_equal(d.platform_points, m.platform_points)
    with pytest.raises(pardyn.InputError, match="no design parameter `base_radus`"):
        m.with_design(base_radus=1.2)


def test_bad_model_files_raise_model_error(tmp_path):
    with pytest.raises(pardyn.ModelError) as e:
        pardyn.Model.from_toml("[geometry]\nlink_length = -1\n")
    assert isinstance(e.value, ValueError)
    with pytest.raises(pardyn.ModelError, match="no preset `nope`"):
        pardyn.Model.preset("nope")
    with pytest.raises(OSError):
        pardyn.Model.from_file(str(tmp_path / "missing.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("this is not toml")
    with pytest.raises(pardyn.ModelError, match="bad.toml"):
        pardyn.Model.from_file(str(bad))


def test_leg_spin_and_joint_axes():
    # [[legs]] files spin by default; the rcid preset and the [geometry] RCID are the paper's.
    assert pardyn.Model.preset("gough-stewart").leg_spin == "exact"
    assert pardyn.Model.preset("rcid").leg_spin == "none"
    assert pardyn.Model.from_toml("[geometry]\n").leg_spin == "none"
    m = pardyn.Model.preset("hexaglide")
    axes = m.joint_axes
    assert axes.shape == (6, 3)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, rtol=0, atol=1e-15)
    # The default first axis is normalize(z_B x x0), x0 each leg's direction at home: horizontal
    # and normal to the leg.
    assert np.abs(axes[:, 2]).max() < 1e-15
    x = m.home_pose + np.array([0.03, -0.02, 0.01, 0.05, -0.04, 0.03])  # joints bent: at home p = 0, no spin
    spin = pardyn.Model.from_toml(m.to_toml().replace('leg_spin = "exact"', 'leg_spin = "none"'))
    xd = np.array([0.2, -0.1, 0.1, 0.5, -0.4, 0.3])
    a = pardyn.inverse_dynamics(m, x, xd, np.zeros(6))
    b = pardyn.inverse_dynamics(spin, x, xd, np.zeros(6))
    assert np.abs(a - b).max() > 1e-9 * np.abs(a).max()
