"""Inverse dynamics of a trajectory from Python, plotted with matplotlib.

    python python/examples/inverse_dynamics_plot.py [examples/trajectory.csv] [-o forces.png]

Reads a trajectory CSV (t, x..phi, dx..dphi, ddx..ddphi, as `pardyn inverse-dynamics` takes),
computes the actuator forces of every row in one call, and plots them with the share of each
body group of actuator 1.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pardyn  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("trajectory", nargs="?", default=str(REPO / "examples" / "trajectory.csv"))
    p.add_argument("--model", default="preset:rcid")
    p.add_argument("-o", "--output", default="forces.png")
    a = p.parse_args()
    model = pardyn.Model.load(a.model)
    data = np.genfromtxt(a.trajectory, delimiter=",", names=True)
    pose = ["x", "y", "z", "psi", "theta", "phi"]
    cols = lambda names: np.column_stack([data[n] for n in names])  # noqa: E731
    x, x_dot, x_ddot = cols(pose), cols(["d" + n for n in pose]), cols(["dd" + n for n in pose])
    forces = pardyn.inverse_dynamics(model, x, x_dot, x_ddot, breakdown=True)

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i in range(6):
        top.plot(data["t"], forces["tau"][:, i], label=f"τ{i + 1}")
    top.set_ylabel(f"actuator force ({model.force_unit})")
    top.legend(ncol=6, fontsize="small")
    top.set_title(f"inverse dynamics of {pathlib.Path(a.trajectory).name} ({model.kind})")
    for name, share in forces.items():
        if name != "tau":
            bottom.plot(data["t"], share[:, 0], label=name)
    bottom.set_xlabel("t (s)")
    bottom.set_ylabel(f"τ1 by body group ({model.force_unit})")
    bottom.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(a.output, dpi=100)
    print(f"{len(data)} rows: peak |τ| {np.abs(forces['tau']).max():.3f} {model.force_unit}; plot in {a.output}")


if __name__ == "__main__":
    main()
