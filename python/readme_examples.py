"""Runs every Python example of the README as a new user would, in the venv it is started from:
the ```python blocks of the README and the scripts of python/examples/ that it names.

    python python/readme_examples.py plot    # in a fresh venv after `pip install "./python[plot]"`
    python python/readme_examples.py dask    # after `pip install "./python[dask]"` too

`plot` runs the blocks that need no cluster and the example scripts; `dask` runs the design-sweep
block with the scheduler address replaced by a local cluster, as the block's comment offers.
Exits 1 at the first example that fails (or when the README has none of that kind).
"""

import pathlib
import re
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[1]
SCHEDULER = 'Client("tcp://scheduler.example.org:8786")'
# Scripts that need a peer to talk to: tests/plant.rs runs the protocol client against a real
# `pardyn plant` process, and tests/mujoco/loop.py (.ci/run, in the venv with MuJoCo) the MuJoCo
# plant against `pardyn control`.
NEEDS_PEER = {"python/examples/protocol_client.py", "python/examples/mujoco_plant.py"}


def blocks(readme):
    return re.findall(r"```python\n(.*?)```", readme, flags=re.S)


def run(code, name, folder):
    print(f"== {name}", flush=True)
    subprocess.run([sys.executable, "-c", code], cwd=folder, check=True)


def main():
    kind = sys.argv[1] if len(sys.argv) > 1 else "plot"
    readme = (REPO / "README.md").read_text()
    ran = 0
    with tempfile.TemporaryDirectory() as folder:
        for k, code in enumerate(blocks(readme)):
            needs_cluster = SCHEDULER in code
            if kind == "plot" and not needs_cluster:
                run(code, f"README python block {k + 1}", folder)
                ran += 1
            elif kind == "dask" and needs_cluster:
                local = code.replace(SCHEDULER, "Client(LocalCluster(n_workers=2, threads_per_worker=1))")
                local = local.replace("from dask.distributed import Client", "from dask.distributed import Client, LocalCluster")
                # A local cluster spawns processes: the main module must be importable.
                run("if __name__ == '__main__':\n" + "\n".join("    " + l for l in local.splitlines()), f"README python block {k + 1} (local cluster)", folder)
                ran += 1
        if kind == "plot":
            for script in sorted(set(re.findall(r"python/examples/[\w]+\.py", readme)) - NEEDS_PEER):
                print(f"== {script}", flush=True)
                subprocess.run([sys.executable, str(REPO / script)], cwd=folder, check=True)
                ran += 1
    if ran == 0:
        sys.exit(f"no README example of kind {kind!r}")
    print(f"{ran} README examples ran ({kind})")


if __name__ == "__main__":
    main()
