"""Every assembly mode of a hexapod at one set of actuator coordinates, drawn in 3D.

    python python/examples/assembly_modes.py [--model preset:gough-stewart] [-o modes.png]

`pardyn.assembly_modes` solves the forward kinematics completely (every real solution of the
6-6 platform the legs make with q fixed); each panel draws one solution: the base joints, the
platform's joint hexagon (and a 6-UPS's legs), with its conditioning index and, for the types
with elbows, whether every leg's elbow is the model's (then inverse kinematics gives q back).
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pardyn  # noqa: E402


def rotation(psi, theta, phi):
    """R = Rz(psi) Ry(theta) Rx(phi), pardyn's Euler angles."""
    cz, sz, cy, sy, cx, sx = np.cos(psi), np.sin(psi), np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return rz @ ry @ rx


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default="preset:gough-stewart")
    p.add_argument("--offset", default="0.05,-0.03,0.02,0.05,0.03,0.1",
                   help="the pose whose q is solved, as an offset from home (m, rad)")
    p.add_argument("-o", "--output", default="modes.png")
    a = p.parse_args()
    model = pardyn.Model.load(a.model)
    x = model.home_pose + np.array([float(v) for v in a.offset.split(",")])
    q = pardyn.inverse_kinematics(model, x)
    modes = pardyn.assembly_modes(model, q)
    n = len(modes["condition"])
    cols = min(n, 4)
    rows = -(-n // cols)
    fig = plt.figure(figsize=(3.4 * cols, 3.7 * rows + 0.6))
    base = model.base_points
    # The legs are drawn for a 6-UPS (base joint to platform joint); the sliders' and cranks' ends
    # of the other types move with q, so only their base points are shown.
    legs = model.kind == "6-UPS"
    for k in range(n):
        xm = modes["x"][k]
        s = xm[:3] + model.platform_points @ rotation(*xm[3:]).T
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        ring = np.vstack([s, s[:1]])
        ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="tab:blue")
        ax.scatter(base[:, 0], base[:, 1], base[:, 2], color="k", s=8)
        for i in range(6 if legs else 0):
            ax.plot([base[i, 0], s[i, 0]], [base[i, 1], s[i, 1]], [base[i, 2], s[i, 2]], color="tab:gray", lw=1)
        title = f"mode {k + 1}: κ = {modes['condition'][k]:.3g}"
        if not legs:
            title += "\nthe model's elbows" if modes["branch_ok"][k] else "\nother elbows"
        ax.set_title(title, fontsize=8)
        ax.set_box_aspect((1, 1, 1))
        span = np.abs(np.vstack([base, s])).max()
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_zlim(-span, span)
        ax.tick_params(labelsize=6)
    fig.suptitle(f"{n} real assembly modes of the {model.kind} at one set of actuator coordinates", fontsize=11)
    fig.tight_layout()
    fig.savefig(a.output, dpi=90)
    print(f"{n} real assembly modes; home's first (κ = {modes['condition'][0]:.3g}); plot in {a.output}")


if __name__ == "__main__":
    main()
