"""Sweeps: variants from a base dict and a grid, run on threads and on a Dask
LocalCluster with 2 workers, with identical results."""

import tomllib

import numpy as np
import pytest

import pqcontact
from conftest import ROOT

BASE = tomllib.loads((ROOT / "scenes" / "bar_impact.toml").read_text())


def release(run):
    """A picklable reduce: each contact's closed intervals, and the final velocities."""
    return (
        run.summary["contacts"][0]["closed_intervals"],
        [b["velocity"] for b in run.summary["bodies"]],
        run.history["interface.gap"],
    )


def test_variants_form_the_grid_and_reject_typos():
    vs = pqcontact.variants(BASE, {"time.dt": [0.005, 0.0025], "bars[1].elements": [20, 40]})
    assert [p for p, _ in vs] == [
        {"time.dt": 0.005, "bars[1].elements": 20},
        {"time.dt": 0.005, "bars[1].elements": 40},
        {"time.dt": 0.0025, "bars[1].elements": 20},
        {"time.dt": 0.0025, "bars[1].elements": 40},
    ]
    assert vs[3][1]["time"]["dt"] == 0.0025 and vs[3][1]["bars"][1]["elements"] == 40
    assert BASE["time"]["dt"] == 0.005  # the base is not modified
    with pytest.raises(ValueError, match="tiem.dt"):
        pqcontact.variants(BASE, {"tiem.dt": [0.1]})
    with pytest.raises(ValueError, match=r"bars\[5\]"):
        pqcontact.variants(BASE, {"bars[5].elements": [10]})


GRID = {"time.dt": [0.005, 0.0025, 0.01], "time.beta": [0.25, 0.01]}


def test_a_local_sweep_equals_single_runs_and_keeps_failures():
    points = pqcontact.sweep(BASE, GRID, release, workers=2)
    assert len(points) == 6
    for p in points:
        scene = pqcontact.variants(BASE, [p.params])[0][1]
        if p.params["time.beta"] == 0.01:
            # beta < gamma/2: unstable, the failure is kept as data
            assert p.error_type == "NumericalError" and "diverged" in p.error, p
            with pytest.raises(pqcontact.NumericalError, match="diverged"):
                pqcontact.run(scene)
            continue
        assert p.error is None
        intervals, velocities, gap = p.value
        alone = release(pqcontact.run(scene))
        assert intervals == alone[0] and velocities == alone[1]
        assert np.array_equal(gap, alone[2])


def test_a_dask_local_cluster_gives_the_local_results():
    distributed = pytest.importorskip(
        "dask.distributed", reason="dask.distributed is not installed: the Dask sweep did not run"
    )
    import sys

    import cloudpickle

    # the workers cannot import this test module: ship `release` by value
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    local = pqcontact.sweep(BASE, GRID, release, workers=2)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        remote = pqcontact.sweep(BASE, GRID, release, client=client)
        workers = set(client.run(lambda: 1))
    assert len(workers) == 2
    assert [p.params for p in remote] == [p.params for p in local]
    for a, b in zip(local, remote):
        assert (a.error, a.error_type) == (b.error, b.error_type)
        if a.value is not None:
            assert a.value[0] == b.value[0] and a.value[1] == b.value[1]
            assert np.array_equal(a.value[2], b.value[2])
