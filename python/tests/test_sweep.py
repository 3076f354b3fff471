"""The design sweep on a Dask LocalCluster with worker processes (the models travel pickled):
the same numbers as `pardyn sweep`, and invalid designs reported, not raised."""

import csv
import subprocess

import numpy as np
import pytest

import pardyn
import pardyn.sweep

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_sweep_on_a_cluster_matches_the_cli(binary, tmp_path, client):
    subprocess.run([str(binary), "sweep", "--model", "preset:gough-stewart",
                    "--vary", "base_radius=0.9:1.1:3", "--vary", "platform_radius=0.95:1.05:2",
                    "--cells", "5000", "--force-limit", "2000", "--output-dir", str(tmp_path)],
                   check=True, capture_output=True)
    cli = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    m = pardyn.Model.preset("gough-stewart")
    df = pardyn.sweep.design_sweep(m, {"base_radius": np.linspace(0.9, 1.1, 3), "platform_radius": [0.95, 1.05]},
                                   client=client, cells=5000, force_limit=2000.0)
    assert list(df.columns) == list(cli[0].keys())
    assert len(df) == len(cli) == 6
    for (_, row), ref in zip(df.iterrows(), cli):
        assert row["base_radius"] == float(ref["base_radius"]) and row["platform_radius"] == float(ref["platform_radius"])
        assert row["valid"] == int(ref["valid"]) == 1 and row["reason"] == ref["reason"] == ""
        for k in ["volume", "volume_bound", "condition_home", "condition_worst", "force_min"]:
            assert row[k] == float(ref[k]), k
    # Without a client the designs run here, with the same numbers.
    local = pardyn.sweep.design_sweep(m, {"base_radius": [0.9], "platform_radius": [0.95]}, cells=5000,
                                      force_limit=2000.0)
    assert local["volume"][0] == df["volume"][0]


def test_invalid_designs_are_rows_with_a_reason(client):
    m = pardyn.Model.preset("rcid")
    df = pardyn.sweep.design_sweep(m, {"link_length": [1.0, 0.0]}, client=client.scheduler.address, cells=2000)
    assert list(df["valid"]) == [1, 0]
    assert "link" in df["reason"][1]
    assert df["reason"][0] == ""
