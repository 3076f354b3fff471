"""Dynamics: the command line's numbers bit for bit, forward ∘ inverse = identity, the breakdown
adding up, and the closed form at rest."""

import numpy as np
import pytest

import pardyn
from conftest import PRESETS, columns, random_states, run_cli

POSE = ["x", "y", "z", "psi", "theta", "phi"]
RATE = ["d" + n for n in POSE]
ACC = ["dd" + n for n in POSE]
TAU = [f"tau{i}" for i in range(1, 7)]
# Forward dynamics solves with the inertia that inverse dynamics applies: the round trip loses
# a few ulps times the inertia's condition (≲ 10⁴ on these poses) relative to the largest term.
ROUND_TRIP_RELATIVE = 1e-9
# The breakdown's shares are computed separately and summed; they add up to τ to rounding.
SHARES_RELATIVE = 1e-12


@pytest.mark.parametrize("name", PRESETS)
def test_inverse_dynamics_matches_the_cli_bit_for_bit(binary, name):
    m = pardyn.Model.preset(name)
    x, xd, xdd = random_states(m, 600, seed=5)
    header, out = run_cli(binary, ["inverse-dynamics", "--model", f"preset:{name}"],
                          np.hstack([x, xd, xdd]), POSE + RATE + ACC)
    # 600 rows: the batch runs in parallel, and gives what the program gives row by row.
    np.testing.assert_array_equal(pardyn.inverse_dynamics(m, x, xd, xdd), columns(header, out, TAU))


@pytest.mark.parametrize("name", PRESETS)
def test_breakdown_matches_the_cli_and_adds_up(binary, name):
    m = pardyn.Model.preset(name)
    x, xd, xdd = random_states(m, 40, seed=6)
    b = pardyn.inverse_dynamics(m, x, xd, xdd, breakdown=True)
    header, out = run_cli(binary, ["inverse-dynamics", "--breakdown", "--model", f"preset:{name}"],
                          np.hstack([x, xd, xdd]), POSE + RATE + ACC)
    shares = [k for k in b if k != "tau"]
    # The drives' rotors where the preset's [drive] has rotor inertia (the hexaglide's linear
    # motors have none, the RCID no drive).
    rotors = ["rotors"] if name in ("gough-stewart", "servo-hexapod") else []
    assert shares == ["platform", *m.groups, "gravity", "wrench", *rotors]
    for k in shares:
        np.testing.assert_array_equal(b[k], columns(header, out, [f"tau_{k}{i}" for i in range(1, 7)]))
    total = sum(b[k] for k in shares)
    np.testing.assert_allclose(total, b["tau"], rtol=0, atol=SHARES_RELATIVE * np.abs(b["tau"]).max())
    np.testing.assert_allclose(b["tau"], pardyn.inverse_dynamics(m, x, xd, xdd), rtol=0,
                               atol=SHARES_RELATIVE * np.abs(b["tau"]).max())


@pytest.mark.parametrize("name", PRESETS)
def test_forward_dynamics_inverts_inverse_dynamics(binary, name):
    m = pardyn.Model.preset(name)
    x, xd, xdd = random_states(m, 100, seed=7)
    w = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    tau = pardyn.inverse_dynamics(m, x, xd, xdd, wrench=w)
    back = pardyn.forward_dynamics(m, x, xd, tau, wrench=w)
    np.testing.assert_allclose(back, xdd, rtol=0, atol=ROUND_TRIP_RELATIVE * np.abs(xdd).max())
    header, out = run_cli(binary, ["forward-dynamics", "--model", f"preset:{name}"],
                          np.hstack([x, xd, tau]), POSE + RATE + TAU)
    np.testing.assert_array_equal(pardyn.forward_dynamics(m, x, xd, tau), columns(header, out, ACC))


def test_rcid_at_rest_carries_a_sixth_of_the_weight_each():
    m = pardyn.Model.preset("rcid")
    z = np.zeros(6)
    tau = pardyn.inverse_dynamics(m, m.home_pose, z, z)
    # Symmetric at home: each vertical actuator holds m g / 6.
    np.testing.assert_allclose(tau, np.full(6, m.moving_mass * 9.81 / 6), rtol=1e-12)


def test_wrench_share_balances_the_wrench():
    """τ_w = −J_C⁻ᵀ w: the actuators' forces mapped back by J_Cᵀ cancel the wrench."""
    m = pardyn.Model.preset("gough-stewart")
    x, xd, xdd = random_states(m, 1, seed=8)
    w = np.array([10.0, -5.0, 20.0, 1.0, -2.0, 0.5])
    b = pardyn.inverse_dynamics(m, x[0], xd[0], xdd[0], wrench=w, breakdown=True)
    j_c, _ = pardyn.jacobians(m, x[0])
    np.testing.assert_allclose(j_c.T @ b["wrench"], -w, rtol=1e-12, atol=1e-12)


def test_friction_adds_its_share():
    text = pardyn.Model.preset("hexaglide").to_toml() + "\n[friction]\nviscous = 2.0\ncoulomb = 0.5\n"
    m = pardyn.Model.from_toml(text)
    assert m.has_friction
    x, xd, xdd = random_states(m, 10, seed=9)
    b = pardyn.inverse_dynamics(m, x, xd, xdd, breakdown=True)
    q_dot = np.einsum("nij,nj->ni", pardyn.jacobians(m, x)[1], xd)
    scale = m.spec["friction"]["velocity_scale"]
    np.testing.assert_allclose(b["friction"], 2.0 * q_dot + 0.5 * np.tanh(q_dot / scale), rtol=1e-12, atol=1e-12)


def test_shapes_dtypes_and_inputs():
    m = pardyn.Model.preset("rcid")
    x, xd, xdd = random_states(m, 7, seed=10)
    many = pardyn.inverse_dynamics(m, x, xd, xdd)
    assert many.shape == (7, 6) and many.dtype == np.float64
    one = pardyn.inverse_dynamics(m, x[3], xd[3], xdd[3])
    assert one.shape == (6,)
    np.testing.assert_array_equal(one, many[3])
    # Lists, Fortran-ordered and strided arrays are read as they are.
    np.testing.assert_array_equal(pardyn.inverse_dynamics(m, list(x[3]), list(xd[3]), list(xdd[3])), one)
    np.testing.assert_array_equal(pardyn.inverse_dynamics(m, np.asfortranarray(x), xd, xdd), many)
    wide = np.hstack([x, xd])
    np.testing.assert_array_equal(pardyn.inverse_dynamics(m, wide[:, :6], wide[:, 6:], xdd), many)
    assert pardyn.inverse_dynamics(m, np.zeros((0, 6)), np.zeros((0, 6)), np.zeros((0, 6))).shape == (0, 6)


def test_out_receives_the_result_in_place():
    m = pardyn.Model.preset("servo-hexapod")
    x, xd, xdd = random_states(m, 600, seed=15)
    want = pardyn.inverse_dynamics(m, x, xd, xdd)
    one = np.full(6, -1.0)
    got = pardyn.inverse_dynamics(m, x[5], xd[5], xdd[5], out=one)
    assert got is one
    np.testing.assert_array_equal(one, want[5])
    many = np.empty((600, 6))
    assert pardyn.inverse_dynamics(m, x, xd, xdd, out=many) is many
    np.testing.assert_array_equal(many, want)
    acc = np.empty(6)
    pardyn.forward_dynamics(m, x[5], xd[5], want[5], out=acc)
    np.testing.assert_array_equal(acc, pardyn.forward_dynamics(m, x[5], xd[5], want[5]))
    for bad in [np.empty(5), np.empty(6, dtype=np.float32), np.empty((6, 2))[:, 0]]:
        with pytest.raises(pardyn.InputError, match="`out`"):
            pardyn.inverse_dynamics(m, x[5], xd[5], xdd[5], out=bad)
    frozen = np.empty(6)
    frozen.flags.writeable = False
    with pytest.raises(pardyn.InputError, match="writable"):
        pardyn.inverse_dynamics(m, x[5], xd[5], xdd[5], out=frozen)
    with pytest.raises(pardyn.InputError, match="without `breakdown`"):
        pardyn.inverse_dynamics(m, x, xd, xdd, breakdown=True, out=many)


def test_batches_release_the_gil():
    """While a large batch runs in another thread, this thread keeps running Python code."""
    import threading
    import time

    m = pardyn.Model.preset("gough-stewart")
    x, xd, xdd = random_states(m, 1000, seed=17)
    x, xd, xdd = (np.tile(a, (400, 1)) for a in (x, xd, xdd))  # 400 000 states: about 0.5 s
    span = []

    def batch():
        t0 = time.perf_counter()
        pardyn.inverse_dynamics(m, x, xd, xdd)
        span.extend([t0, time.perf_counter()])

    worker = threading.Thread(target=batch)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    t0, t1 = span
    # Python hands the GIL over every 5 ms: away from both ends of the call by more than that,
    # this loop can run only if the call released the GIL.
    margin = 0.02
    assert t1 - t0 > 4 * margin, "the batch is too short to tell"
    inside = sum(t0 + margin < t < t1 - margin for t in ticks)
    assert inside > 1000, inside
