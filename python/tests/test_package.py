"""The installed package: its public names, its type stubs, and the example script."""

import ast
import pathlib
import subprocess
import sys

import pardyn
from pardyn import _pardyn
from conftest import REPO


def test_every_extension_function_is_exported_and_typed():
    package = pathlib.Path(pardyn.__file__).parent
    assert (package / "py.typed").exists()
    stub = ast.parse((package / "_pardyn.pyi").read_text())
    typed = {n.name for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public = {n for n in dir(_pardyn) if not n.startswith("_")}
    assert public - typed == set(), "names without a stub"
    timers = {"rust_batch_seconds", "rust_single_seconds"}
    assert public - timers - set(pardyn.__all__) == set(), "names not exported"
    for name in public:
        assert getattr(_pardyn, name).__doc__, f"{name} has no docstring"


def test_the_example_plots_the_inverse_dynamics(tmp_path):
    out = tmp_path / "forces.png"
    run = subprocess.run([sys.executable, str(REPO / "python" / "examples" / "inverse_dynamics_plot.py"),
                          "-o", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "201 rows" in run.stdout
    assert out.stat().st_size > 10_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_assembly_modes_example_draws_every_mode(tmp_path):
    out = tmp_path / "modes.png"
    run = subprocess.run([sys.executable, str(REPO / "python" / "examples" / "assembly_modes.py"), "-o", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    m = pardyn.Model.preset("gough-stewart")
    q = pardyn.inverse_kinematics(m, m.home_pose + [0.05, -0.03, 0.02, 0.05, 0.03, 0.1])
    assert run.stdout.startswith(f"{len(pardyn.assembly_modes(m, q)['condition'])} real assembly modes")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
