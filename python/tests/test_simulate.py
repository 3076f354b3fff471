"""simulate and simulate_forces: the command line's runs bit for bit, equilibrium held, stops
reported."""

import csv

import numpy as np
import pytest

import pardyn
from conftest import REPO, columns

POSE = ["x", "y", "z", "psi", "theta", "phi"]
TAU = [f"tau{i}" for i in range(1, 7)]
# Held at rest under its own gravity forces, the platform drifts only by the integrator's
# rounding over the run: a few ulps of the pose per step, 2000 steps.
EQUILIBRIUM_DRIFT = 1e-12


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def test_closed_loop_matches_the_cli_bit_for_bit(binary, tmp_path):
    import subprocess

    traj = REPO / "examples" / "trajectory.csv"
    subprocess.run([str(binary), "simulate", "--trajectory", str(traj), "--output-dir", str(tmp_path), "-q"],
                   check=True, capture_output=True)
    header, cli = read_csv(tmp_path / "simulation.csv")
    h, data = read_csv(traj)
    m = pardyn.Model.preset("rcid")
    t, x = data[:, 0], columns(h, data, POSE)
    xd, xdd = columns(h, data, ["d" + n for n in POSE]), columns(h, data, ["dd" + n for n in POSE])
    run = pardyn.simulate(m, t, x, xd, xdd)
    assert run["stop"] is None and run["controller"] == "computed-torque"
    np.testing.assert_array_equal(run["t"], cli[:, 0])
    np.testing.assert_array_equal(run["x"], columns(header, cli, POSE))
    np.testing.assert_array_equal(run["x_ref"], columns(header, cli, ["ref_" + n for n in POSE]))
    np.testing.assert_array_equal(run["tau"], columns(header, cli, TAU))
    np.testing.assert_array_equal(run["q"], columns(header, cli, [f"l{i}" for i in range(1, 7)]))
    np.testing.assert_array_equal(run["q_dot"], columns(header, cli, [f"dl{i}" for i in range(1, 7)]))


def test_every_controller_and_its_gains_match_the_cli(binary, tmp_path):
    """The library builds the controllers for both: the same gains give the same run, and a gain
    the controller does not take is refused by both."""
    import subprocess

    traj = REPO / "examples" / "trajectory.csv"
    h, data = read_csv(traj)
    m = pardyn.Model.preset("rcid")
    t, x = data[:, 0], columns(h, data, POSE)
    xd, xdd = columns(h, data, ["d" + n for n in POSE]), columns(h, data, ["dd" + n for n in POSE])
    cases = [
        ("impedance", {"stiffness": 1000.0, "damping": 80.0, "mass": 3.0}),
        ("actuator-pd", {"kp": 2500.0, "kd": 50.0}),
        ("feedforward", {}),
    ]
    for controller, gains in cases:
        out = tmp_path / controller
        flags = [a for k, v in gains.items() for a in (f"--{k}", repr(v))]
        # 0.3 s: open loop, the RCID leaves its stroke at 0.67 s (it is unstable about home).
        subprocess.run([str(binary), "simulate", "--trajectory", str(traj), "--controller", controller, *flags,
                        "--duration", "0.3", "--output-dir", str(out), "-q"], check=True, capture_output=True)
        header, cli = read_csv(out / "simulation.csv")
        run = pardyn.simulate(m, t, x, xd, xdd, controller=controller, duration=0.3, **gains)
        assert run["stop"] is None and len(run["t"]) == 301
        assert run["controller"] == controller
        np.testing.assert_array_equal(run["x"], columns(header, cli, POSE))
        np.testing.assert_array_equal(run["tau"], columns(header, cli, TAU))
    with pytest.raises(pardyn.InputError, match="`stiffness`: the computed-torque controller has no such gain"):
        pardyn.simulate(m, t, x, xd, xdd, stiffness=10.0)
    with pytest.raises(pardyn.InputError, match="`mass`: must be a finite positive number, got 0"):
        pardyn.simulate(m, t, x, xd, xdd, controller="impedance", mass=0.0)
    cli = subprocess.run([str(binary), "simulate", "--trajectory", str(traj), "--controller", "impedance",
                          "--mass", "0", "--output-dir", str(tmp_path / "bad"), "-q"], capture_output=True, text=True)
    assert cli.returncode == 1 and "--mass must be a finite positive number, got 0" in cli.stderr


def test_force_replay_matches_the_cli_and_holds_equilibrium(binary, tmp_path):
    import subprocess

    m = pardyn.Model.preset("gough-stewart")
    z = np.zeros(6)
    hold = pardyn.inverse_dynamics(m, m.home_pose, z, z)
    t = np.array([0.0, 1.0, 2.0])
    tau = np.tile(hold, (3, 1))
    run = pardyn.simulate_forces(m, t, tau)
    assert run["stop"] is None and len(run["t"]) == 2001
    # Gravity balanced exactly: the platform stays at home at rest.
    np.testing.assert_allclose(run["x"], np.tile(m.home_pose, (2001, 1)), rtol=0, atol=EQUILIBRIUM_DRIFT)
    # A step in the forces, replayed by the program from the same table.
    tau[1:] += [5.0, -5.0, 5.0, -5.0, 5.0, -5.0]
    table = tmp_path / "forces.csv"
    with open(table, "w") as f:
        f.write("t," + ",".join(TAU) + "\n")
        for ti, row in zip(t, tau):
            f.write(",".join(repr(float(v)) for v in [ti, *row]) + "\n")
    subprocess.run([str(binary), "simulate", "--model", "preset:gough-stewart", "--forces", str(table),
                    "--duration", "0.5", "--output-dir", str(tmp_path / "out"), "-q"], check=True, capture_output=True)
    header, cli = read_csv(tmp_path / "out" / "simulation.csv")
    run = pardyn.simulate_forces(m, t, tau, duration=0.5)
    np.testing.assert_array_equal(run["x"], columns(header, cli, POSE))
    np.testing.assert_array_equal(run["tau"], columns(header, cli, TAU))


def test_a_stop_is_reported_with_the_records_before_it():
    m = pardyn.Model.preset("rcid")
    t = np.array([0.0, 1.0])
    x = np.tile(m.home_pose, (2, 1))
    run = pardyn.simulate(m, t, x, force_limit=1.0)
    assert "saturated" in run["stop"]
    assert len(run["t"]) == 1
    # Pushing the platform up with 10 N per actuator runs it into the stroke's end.
    up = pardyn.simulate_forces(m, t, np.full((2, 6), 10.0))
    assert "stroke" in up["stop"] and "leg" in up["stop"]
    assert 0 < len(up["t"]) < 1001 and np.all(np.diff(up["x"][:, 2]) > 0)


def test_controllers_and_settings_are_checked():
    m = pardyn.Model.preset("rcid")
    t = np.array([0.0, 0.1])
    x = np.tile(m.home_pose, (2, 1))
    with pytest.raises(pardyn.InputError, match="no controller `pid`"):
        pardyn.simulate(m, t, x, controller="pid")
    with pytest.raises(pardyn.InputError, match="`rate` must be positive"):
        pardyn.simulate(m, t, x, rate=0.0)
    with pytest.raises(pardyn.InputError, match="times must increase"):
        pardyn.simulate(m, np.array([0.0, 0.0]), x)
    with pytest.raises(pardyn.InputError, match="give both"):
        pardyn.simulate(m, t, x, x_dot=np.zeros((2, 6)))
    pd = pardyn.simulate(m, t, x, controller="actuator-pd", integrator="dopri5")
    assert pd["stop"] is None and pd["controller"] == "actuator-pd"
