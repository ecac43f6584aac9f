"""The identical-bar impact's refinement at the paper's Courant number (2) against
the exact solution (reports/bars.md, "Refinement at the paper's Courant number"),
run as a sweep on a Dask cluster.

    python python/examples/convergence_dask.py                  # a LocalCluster, 2 workers
    python python/examples/convergence_dask.py tcp://host:8786  # an existing scheduler

Each level is one task: the worker runs the scene and sends back only the release
time and the bars' final velocities (the sweep's ``reduce``).
"""

import sys
import time
import tomllib
from pathlib import Path

import numpy as np

import pqcontact

SCENE = Path(__file__).resolve().parents[2] / "scenes" / "bar_impact.toml"
LEVELS = [40, 80, 160, 320, 640]
C = 100.0  # sqrt(E / rho) = sqrt(100 / 0.01)
L = 10.0


def observe(run):
    """What a worker sends back: the release time and the bars' final velocities."""
    [contact] = run.summary["contacts"]
    return {
        "intervals": len(contact["closed_intervals"]),
        "t_open": contact["closed_intervals"][0][1],
        "velocities": [b["velocity"] for b in run.summary["bodies"]],
        "wall_s": run.summary["wall_time_s"],
    }


def main(address=None):
    from dask.distributed import Client, LocalCluster

    base = tomllib.loads(SCENE.read_text())
    v0 = base["bars"][0]["velocity"]
    # h = L / n and dt = 2 h / c: both bars refined together
    grid = [
        {"bars[0].elements": n, "bars[1].elements": n, "time.dt": 2 * (L / n) / C}
        for n in LEVELS
    ]
    if address is None:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
        client = Client(cluster)
    else:
        cluster, client = None, Client(address)
    started = time.perf_counter()
    points = pqcontact.sweep(base, grid, observe, client=client)
    elapsed = time.perf_counter() - started
    client.close()
    if cluster is not None:
        cluster.close()

    bar = dict(length=L, youngs_modulus=100.0, density=0.01)
    exact = pqcontact.BarImpactExact(
        dict(bar, velocity=v0), dict(bar, velocity=0.0), area=1.0, t_end=base["time"]["t_end"]
    )
    [(_, t_release)] = exact.contact_intervals()
    v_exact = np.array(exact.rigid_velocities())
    print("| elements | dt | intervals | t_open | release error | velocity error / v0 | wall s |")
    print("|---|---|---|---|---|---|---|")
    errors = []
    for p in points:
        if p.error:
            print(f"| {p.params['bars[0].elements']} | failed: {p.error_type}: {p.error} |")
            continue
        o = p.value
        release = abs(o["t_open"] - t_release)
        velocity = np.max(np.abs(np.array(o["velocities"]) - v_exact)) / v0
        errors.append((L / p.params["bars[0].elements"], release, velocity))
        print(
            f"| {p.params['bars[0].elements']} | {p.params['time.dt']:.3e} | {o['intervals']} "
            f"| {o['t_open']:.6f} | {release:.3e} | {velocity:.3e} | {o['wall_s']:.4f} |"
        )
    h, rel, vel = (np.array(x) for x in zip(*errors))
    order = lambda e: np.polyfit(np.log(h), np.log(e), 1)[0]  # noqa: E731
    print(f"fitted orders in h: release time {order(rel):.2f}, velocity {order(vel):.2f}")
    print(f"{len(points)} tasks in {elapsed:.2f} s on the cluster")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
