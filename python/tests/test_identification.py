"""The regressor against the inverse dynamics, parameters round trip, and identify against the
command line on the same log."""

import subprocess

import numpy as np
import pytest

import pardyn
from conftest import PRESETS, REPO, random_states

# τ = Y π is the same physics as the inverse dynamics, summed in another order.
REGRESSOR_RELATIVE = 1e-11


def with_friction(name):
    text = pardyn.Model.preset(name).to_toml()
    return pardyn.Model.from_toml(text + "\n[friction]\nviscous = 3.0\ncoulomb = 0.7\noffset = 0.2\n")


@pytest.mark.parametrize("name", PRESETS)
def test_regressor_times_parameters_is_the_inverse_dynamics(name):
    for m in [pardyn.Model.preset(name), with_friction(name)]:
        x, xd, xdd = random_states(m, 20, seed=14)
        y = pardyn.regressor(m, x, xd, xdd)
        pi = pardyn.parameters(m)
        assert y.shape == (20, 6, len(pi)) and len(pardyn.parameter_names(m)) == len(pi)
        tau = pardyn.inverse_dynamics(m, x, xd, xdd)
        np.testing.assert_allclose(y @ pi, tau, rtol=0, atol=REGRESSOR_RELATIVE * np.abs(tau).max())
        # For other parameters the same Y gives the other model's forces (each body's parameters
        # scaled by its own factor, so that every body stays physical).
        factor = {"platform": 1.3, "friction": 1.5}
        scale = [factor.get(n.split(".")[0], 0.8) for n in pardyn.parameter_names(m)]
        other = pardyn.with_parameters(m, pi * scale)
        tau_other = pardyn.inverse_dynamics(other, x, xd, xdd)
        np.testing.assert_allclose(y @ pardyn.parameters(other), tau_other, rtol=0,
                                   atol=REGRESSOR_RELATIVE * np.abs(tau_other).max())


def test_excite_matches_the_cli_bit_for_bit(binary, tmp_path):
    out = tmp_path / "excite.csv"
    subprocess.run([str(binary), "excite", "--model", "preset:gough-stewart", "--period", "4", "--periods", "1",
                    "--candidates", "4", "--seed", "7", "--rate", "250", "-o", str(out)], check=True, capture_output=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    e = pardyn.excite(pardyn.Model.preset("gough-stewart"), period=4.0, periods=1, candidates=4, seed=7, rate=250.0)
    pose = ["x", "y", "z", "psi", "theta", "phi"]
    np.testing.assert_array_equal(e["t"], data["t"])
    for key, names in [("x", pose), ("x_dot", ["d" + n for n in pose]), ("x_ddot", ["dd" + n for n in pose])]:
        np.testing.assert_array_equal(e[key], np.column_stack([data[n] for n in names]), key)
    assert e["t"][-1] == 4.0 and e["condition"] >= 1 and 1 <= e["feasible"] <= 4
    # One period of a Fourier series: it ends where it starts.
    np.testing.assert_allclose(e["x"][-1], e["x"][0], atol=1e-12)
    with pytest.raises(pardyn.InputError, match="`rate`"):
        pardyn.excite(pardyn.Model.preset("rcid"), rate=0.0)


def test_identify_matches_the_cli_on_the_same_log(binary, tmp_path):
    nominal = pardyn.Model.preset("hexaglide")
    (tmp_path / "nominal.toml").write_text(nominal.to_toml())
    subprocess.run([str(binary), "excite", "--model", str(tmp_path / "nominal.toml"), "--period", "4",
                    "--periods", "1", "--candidates", "4", "--seed", "3", "-o", str(tmp_path / "excite.csv")],
                   check=True, capture_output=True)
    data = np.genfromtxt(tmp_path / "excite.csv", delimiter=",", names=True)
    pose = ["x", "y", "z", "psi", "theta", "phi"]
    col = lambda names: np.column_stack([data[n] for n in names])  # noqa: E731
    truth = pardyn.with_parameters(nominal, pardyn.parameters(nominal) * 1.2)
    run = pardyn.simulate(truth, data["t"], col(pose), col(["d" + n for n in pose]), col(["dd" + n for n in pose]))
    assert run["stop"] is None
    log = tmp_path / "log.csv"
    header = ["t"] + [f"l{i}" for i in range(1, 7)] + [f"tau{i}" for i in range(1, 7)]
    rows = np.column_stack([run["t"], run["q"], run["tau"]])
    with open(log, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    subprocess.run([str(binary), "identify", "--model", str(tmp_path / "nominal.toml"), "--input", str(log),
                    "--output", str(tmp_path / "identified.toml")], check=True, capture_output=True)
    cli = pardyn.Model.from_file(str(tmp_path / "identified.toml"))
    result = pardyn.identify(nominal, run["t"], run["q"], run["tau"])
    np.testing.assert_array_equal(pardyn.parameters(result["model"]), pardyn.parameters(cli))
    assert result["residual_rms"].shape == (6,)
    # The model's own forces are predicted closely (noise-free log, identified from it).
    assert np.all(result["residual_rms"] < 1e-2 * np.abs(run["tau"]).max())
    determined = [b for b in result["base"] if b["determined"]]
    assert determined and all(b["std"] >= 0 for b in result["base"])
