"""Design sweeps on a Dask cluster: the metrics of every design of a grid of geometric
parameters, one task per design, gathered into a pandas DataFrame.

    >>> from dask.distributed import Client
    >>> import pardyn, pardyn.sweep
    >>> client = Client("tcp://scheduler:8786")          # or a LocalCluster's client
    >>> df = pardyn.sweep.design_sweep(pardyn.Model.preset("gough-stewart"),
    ...                                {"base_radius": [0.8, 1.0, 1.2], "link_length": [0.9, 1.1]},
    ...                                client=client, force_limit=2000.0)

The parameters are those of ``pardyn sweep`` and ``Model.with_design``: ``base_radius``,
``platform_radius``, ``link_length`` (factors, 1 = as built), ``base_half_angle``,
``platform_half_angle``, ``rail_inclination`` (rad, 0 = as built). Each design's metrics are
those of ``pardyn.design_metrics``; the rows come in the order of ``pardyn sweep`` (the last
parameter varies fastest) with the same columns.
"""

import itertools
import math

from . import _pardyn
from .errors import PardynError

METRICS = ["volume", "volume_bound", "condition_home", "condition_worst", "force_min"]


def designs(parameters):
    """Every design of the grid: a list of dicts, the last parameter varying fastest."""
    names = list(parameters)
    values = [list(parameters[n]) for n in names]
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


def evaluate(model, design, cells=20000.0, max_condition=1e3, force_limit=None):
    """One design's row: its parameters, ``valid``, the metrics (NaN-free: a design that is not a
    usable model has ``valid`` = 0, empty metrics and the ``reason``)."""
    row = dict(design)
    try:
        m = model.with_design(**design)
        metrics = _pardyn.design_metrics(m, cells=cells, max_condition=max_condition, force_limit=force_limit)
    except PardynError as e:
        row.update({"valid": 0, **{k: None for k in METRICS}, "reason": str(e)})
        return row
    row.update({"valid": 1, **{k: metrics.get(k) for k in METRICS}, "reason": ""})
    return row


def _client(client):
    """The Dask client and whether it was made here (to be closed): the one given, a new one
    connected to an address, the current one, or None."""
    if client is None:
        try:
            from distributed import get_client

            return get_client(), False
        except (ImportError, ValueError):
            return None, False
    if isinstance(client, str):
        from distributed import Client

        return Client(client), True
    return client, False


def design_sweep(model, parameters, *, client=None, cells=20000.0, max_condition=1e3, force_limit=None):
    """The metrics of every design of the grid ``parameters`` (a dict of name → values) of
    ``model``, as a pandas DataFrame with a row per design: the parameters, ``valid``, the
    metrics (``volume`` and ``volume_bound`` m³, ``condition_home``, ``condition_worst`` and, with
    a ``force_limit`` (N or N·m, one value or six), ``force_min``) and ``reason``.

    ``client`` is a ``distributed.Client``, a scheduler address (``"tcp://host:8786"``), or
    None for the current client; without any, the designs run here one after another (each one's
    workspace still in parallel on every core). Each design is one task; the model travels to the
    workers as its model file.
    """
    import pandas as pd

    if not parameters:
        raise ValueError("give at least one design parameter")
    grid = designs(parameters)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for d in grid for v in d.values()):
        raise ValueError("design parameters must be finite numbers")
    client, made_here = _client(client)
    kwargs = dict(cells=cells, max_condition=max_condition, force_limit=force_limit)
    if client is None:
        rows = [evaluate(model, d, **kwargs) for d in grid]
    else:
        try:
            # The model travels with each task (pickled as its model file, a few kB).
            futures = client.map(evaluate, [model] * len(grid), grid, pure=False, **kwargs)
            rows = client.gather(futures)
        finally:
            if made_here:
                client.close()
    columns = list(parameters) + ["valid"] + METRICS[:4] + (["force_min"] if force_limit is not None else []) + ["reason"]
    return pd.DataFrame(rows, columns=columns)
