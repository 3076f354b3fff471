"""Conditioning, capabilities, the workspace and design metrics: the command line's numbers bit
for bit, and what the numbers mean checked through the dynamics."""

import numpy as np
import pytest

import pardyn
from conftest import without_drive, PRESETS, columns, random_states, run_cli

POSE = ["x", "y", "z", "psi", "theta", "phi"]
# The worst-direction force saturates its actuator exactly, up to the rounding of J_C⁻ᵀ.
SATURATION_RELATIVE = 1e-12


@pytest.mark.parametrize("name", PRESETS)
def test_capability_matches_the_cli_bit_for_bit(binary, name):
    m = pardyn.Model.preset(name)
    x, _, _ = random_states(m, 30, seed=12)
    limits = ["--force-limit", "50", "--speed-limit", "0.2", "--resolution", "1e-6"]
    header, out = run_cli(binary, ["capability", "--model", f"preset:{name}", *limits], x, POSE)
    c = pardyn.capability(m, x, force_limit=50.0, speed_limit=0.2, resolution=1e-6)
    k = pardyn.conditioning(m, x)
    np.testing.assert_array_equal(k["condition"], columns(header, out, ["condition"])[:, 0])
    np.testing.assert_array_equal(k["line_condition"], columns(header, out, ["line_condition"])[:, 0])
    np.testing.assert_array_equal(k["leg_measure"].min(axis=1), columns(header, out, ["leg_measure"])[:, 0])
    for name_ in ["force", "moment", "speed", "angular_speed"]:
        np.testing.assert_array_equal(c[name_], columns(header, out, [name_])[:, 0])
        np.testing.assert_array_equal(c[name_ + "_direction"], columns(header, out, [name_ + s for s in ["_ux", "_uy", "_uz"]]))
        np.testing.assert_array_equal(c[name_ + "_leg"], columns(header, out, [name_ + "_leg"])[:, 0])
    for name_ in ["position_error", "orientation_error"]:
        np.testing.assert_array_equal(c[name_], columns(header, out, [name_])[:, 0])


@pytest.mark.parametrize("name", PRESETS)
def test_the_worst_force_saturates_its_actuator(name):
    """Resisting the worst-direction force of the rating takes exactly the rating at the leg
    named, and no more anywhere: checked through the inverse dynamics' wrench share."""
    m = pardyn.Model.preset(name)
    x, _, _ = random_states(m, 10, seed=13)
    limit = 40.0
    c = pardyn.capability(m, x, force_limit=limit)
    z = np.zeros(6)
    for k in range(10):
        w = np.concatenate([c["force"][k] * c["force_direction"][k], np.zeros(3)])
        share = pardyn.inverse_dynamics(m, x[k], z, z, wrench=w, breakdown=True)["wrench"]
        assert np.abs(share).max() == pytest.approx(limit, rel=SATURATION_RELATIVE)
        assert np.argmax(np.abs(share)) + 1 == c["force_leg"][k]
        # Any other direction allows at least as much force.
        rng = np.random.default_rng(k)
        for u in rng.normal(size=(20, 3)):
            u /= np.linalg.norm(u)
            other = pardyn.inverse_dynamics(m, x[k], z, z, wrench=np.concatenate([u, z[:3]]), breakdown=True)["wrench"]
            assert limit / np.abs(other).max() >= c["force"][k] * (1 - SATURATION_RELATIVE)


@pytest.mark.parametrize("name", PRESETS)
def test_holding_the_weight_matches_the_cli_and_saturates_with_the_payload(binary, name):
    """With hold_weight the numbers are the command line's, and holding the payload at rest (its
    weight m g on the platform at P) takes exactly the rating at `payload_leg`, the robot's own
    weight included."""
    m = pardyn.Model.preset(name)
    x, _, _ = random_states(m, 8, seed=14)
    z = np.zeros(6)
    weight = max(np.abs(pardyn.inverse_dynamics(m, x[k], z, z)).max() for k in range(8))
    limit = float(3.0 * weight)
    args = ["capability", "--model", f"preset:{name}", "--hold-weight", "--force-limit", repr(limit)]
    header, out = run_cli(binary, args, x, POSE)
    c = pardyn.capability(m, x, force_limit=limit, hold_weight=True)
    for name_ in ["force", "moment", "payload", "payload_leg"]:
        np.testing.assert_array_equal(c[name_], columns(header, out, [name_])[:, 0])
    g = np.array([0.0, 0.0, -9.81])
    for k in range(8):
        w = np.concatenate([c["payload"][k] * g, np.zeros(3)])
        tau = pardyn.inverse_dynamics(m, x[k], z, z, wrench=w)
        assert np.abs(tau).max() == pytest.approx(limit, rel=SATURATION_RELATIVE)
        assert np.argmax(np.abs(tau)) + 1 == c["payload_leg"][k]
    # Without a force rating (no flag, no [limits], no [drive]) there is no weight to hold.
    rcid = pardyn.Model.preset("rcid")
    with pytest.raises(pardyn.InputError, match="force_limit"):
        pardyn.capability(rcid, rcid.home_pose, speed_limit=1.0, hold_weight=True)


def test_single_pose_gives_scalars():
    m = pardyn.Model.preset("rcid")
    c = pardyn.capability(m, m.home_pose, force_limit=[10, 10, 10, 10, 10, 10])
    assert np.ndim(c["force"]) == 0 and c["force_direction"].shape == (3,)
    assert 1 <= int(c["force_leg"]) <= 6
    assert "speed" not in c and "position_error" not in c
    with pytest.raises(pardyn.InputError, match="one number or six"):
        pardyn.capability(m, m.home_pose, force_limit=[1, 2])
    with pytest.raises(pardyn.InputError, match="positive"):
        pardyn.capability(m, m.home_pose, force_limit=-1.0)


def test_design_metrics_match_the_cli_sweep(binary, tmp_path):
    import csv
    import subprocess

    subprocess.run([str(binary), "sweep", "--model", "preset:gough-stewart", "--vary", "base_radius=0.9:1.1:2",
                    "--cells", "5000", "--force-limit", "2000", "--output-dir", str(tmp_path)],
                   check=True, capture_output=True)
    rows = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    m = pardyn.Model.preset("gough-stewart")
    for row in rows:
        d = pardyn.design_metrics(m.with_design(base_radius=float(row["base_radius"])), cells=5000, force_limit=2000.0)
        for k in ["volume", "volume_bound", "condition_home", "condition_worst", "force_min"]:
            assert d[k] == float(row[k]), k


def test_workspace_volume_converges_and_holds_only_usable_points():
    m = pardyn.Model.preset("hexaglide")
    coarse = pardyn.workspace(m, cells=4000)
    fine = pardyn.workspace(m, cells=32000)
    # The boundary cells bound the error of each volume; the two estimates agree within them.
    assert abs(fine["volume"] - coarse["volume"]) <= coarse["volume_bound"] + fine["volume_bound"]
    assert fine["volume_bound"] < coarse["volume_bound"]
    pts = fine["points"]
    assert pts.shape == (len(fine["condition"]), 3)
    assert np.all(fine["condition"] <= 1e3)
    poses = np.hstack([pts, np.tile(m.home_pose[3:], (len(pts), 1))])
    # Every usable cell's pose is reachable within the strokes, and its κ is the conditioning's.
    np.testing.assert_array_equal(pardyn.conditioning(m, poses)["condition"], fine["condition"])
    assert fine["volume"] == pytest.approx(len(pts) * fine["step"] ** 3, rel=1e-12)
    tilted = pardyn.workspace(m, cells=4000, tilt=0.1)
    assert tilted["volume"] < coarse["volume"]


def test_workspace_maps_the_capabilities_of_every_point():
    m = without_drive(pardyn.Model.preset("gough-stewart"))
    w = pardyn.workspace(m, cells=3000, force_limit=2000.0, speed_limit=0.3)
    pts = w["points"]
    poses = np.hstack([pts, np.tile(m.home_pose[3:], (len(pts), 1))])
    c = pardyn.capability(m, poses, force_limit=2000.0, speed_limit=0.3)
    for k in ["force", "moment", "speed", "angular_speed"]:
        np.testing.assert_array_equal(w[k], c[k], k)
    assert np.all(w["force"] > 0)
    assert "speed" not in pardyn.workspace(m, cells=3000, force_limit=2000.0)
    held = pardyn.workspace(m, cells=3000, force_limit=2000.0, hold_weight=True)
    c = pardyn.capability(m, poses, force_limit=2000.0, hold_weight=True)
    for k in ["force", "moment", "payload"]:
        np.testing.assert_array_equal(held[k], c[k], k)
    assert np.all(held["force"] < w["force"]) and "payload" not in w


def test_the_model_files_limits_are_the_ratings_not_given():
    """A model file's [limits] stand in for the ratings not passed, and a rating passed replaces
    the file's: the same numbers as passing them all."""
    text = without_drive(pardyn.Model.preset("gough-stewart")).to_toml()
    m = pardyn.Model.from_toml(text + "\n[limits]\nforce = 500.0\nspeed = 0.2\nresolution = 1e-6\n")
    plain = pardyn.Model.from_toml(text)
    x, _, _ = random_states(plain, 5, seed=15)
    from_file = pardyn.capability(m, x)
    given = pardyn.capability(plain, x, force_limit=500.0, speed_limit=0.2, resolution=1e-6)
    assert from_file.keys() == given.keys()
    for key in given:
        np.testing.assert_array_equal(from_file[key], given[key])
    replaced = pardyn.capability(m, x, force_limit=700.0)
    np.testing.assert_array_equal(replaced["force"], pardyn.capability(plain, x, force_limit=700.0)["force"])
    assert "payload" in pardyn.capability(m, x, hold_weight=True)
    with pytest.raises(pardyn.InputError, match="limits"):
        pardyn.capability(plain, x, speed_limit=1.0, hold_weight=True)
    d = pardyn.design_metrics(m, cells=2000.0)
    assert d["force_min"] == pardyn.design_metrics(plain, cells=2000.0, force_limit=500.0)["force_min"]
    w = pardyn.workspace(m, cells=2000.0)
    np.testing.assert_array_equal(w["force"], pardyn.workspace(plain, cells=2000.0, force_limit=500.0, speed_limit=0.2)["force"])


def test_a_drive_gives_the_ratings_the_model_file_does_not():
    """With a [drive] and no [limits], the force rating is what the peak current gives through
    the transmission, k_t I_peak r eta, and the speed rating the rated motor speed over r."""
    m = pardyn.Model.preset("gough-stewart")
    x, _, _ = random_states(m, 5, seed=21)
    ratio = 2 * np.pi / 0.010
    force, speed = 0.8 * 40.0 * ratio * 0.9, 471.24 / ratio
    by_drive = pardyn.capability(m, x)
    given = pardyn.capability(without_drive(m), x, force_limit=force, speed_limit=speed)
    for key in ["force", "moment", "speed", "angular_speed"]:
        np.testing.assert_allclose(by_drive[key], given[key], rtol=1e-14, atol=0)
