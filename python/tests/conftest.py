"""Shared fixtures: the command-line program (the reference the bindings must match bit for bit
where the same library code runs), the presets, and random states inside each preset's
workspace."""

import csv
import io
import os
import pathlib
import subprocess

import numpy as np
import pytest

import pardyn

REPO = pathlib.Path(__file__).resolve().parents[2]
PRESETS = ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"]


@pytest.fixture(scope="session")
def binary():
    """The pardyn program: $PARDYN_BIN, else the release binary that cargo builds, in
    $CARGO_TARGET_DIR (relative to the repository, as cargo reads it) or the repository's target/."""
    path = os.environ.get("PARDYN_BIN")
    if path:
        return pathlib.Path(path)
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "pardyn"], cwd=REPO, check=True)
    return target_dir() / "release" / "pardyn"


def target_dir():
    """Cargo's target folder for this repository: $CARGO_TARGET_DIR (a relative one is relative to
    the folder cargo runs in, the repository here), else target/."""
    configured = os.environ.get("CARGO_TARGET_DIR")
    return REPO / configured if configured else REPO / "target"


def run_cli(binary, args, rows=None, header=None):
    """Runs `pardyn ARGS` with the CSV of `header` and `rows` on standard input; returns the
    output CSV as (header, float array)."""
    text = None
    if rows is not None:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([repr(float(v)) for v in r])
        text = buf.getvalue()
    out = subprocess.run([str(binary), *args], input=text, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    lines = list(csv.reader(io.StringIO(out.stdout)))
    return lines[0], np.array([[float(v) for v in r] for r in lines[1:]])


def columns(header, data, names):
    """The columns `names` of a CLI output."""
    return data[:, [header.index(n) for n in names]]


def random_states(model, n, seed):
    """n poses, rates and accelerations around home that the model can take: positions within
    a fifth of the task workspace's radius and angles within a fifth of its angle, or without a
    task workspace within a tenth of the characteristic length and 0.05 rad of home; rates and
    accelerations of a few times those sizes per second."""
    rng = np.random.default_rng(seed)
    ws = model.workspace
    r, a = (0.2 * ws[0], 0.2 * ws[1]) if ws else (0.1 * model.characteristic_length, 0.05)
    scale = np.array([r, r, r, a, a, a])
    x = model.home_pose + scale * rng.uniform(-1, 1, (n, 6))
    x_dot = 3 * scale * rng.uniform(-1, 1, (n, 6))
    x_ddot = 10 * scale * rng.uniform(-1, 1, (n, 6))
    pardyn.inverse_kinematics(model, x)  # every pose must be reachable: raises otherwise
    return x, x_dot, x_ddot


def without_drive(model):
    """The model with its [drive] section left out (so that no rating comes from its motors)."""
    out, skip = [], False
    for line in model.to_toml().splitlines():
        if line.startswith("["):
            skip = line.strip() == "[drive]"
        if not skip:
            out.append(line)
    return pardyn.Model.from_toml("\n".join(out) + "\n")


@pytest.fixture(params=PRESETS)
def model(request):
    return pardyn.Model.preset(request.param)
