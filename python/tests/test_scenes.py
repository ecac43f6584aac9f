"""Every shipped scene gives, through the bindings, exactly the CLI's results:
history.csv's values bit for bit (the CLI prints each float in Rust's shortest
round-trip form, so float(text) recovers the f64 it computed) and summary.json
(but the wall times)."""

import csv
import json
import subprocess
import threading

import numpy as np
import pytest

import pqcontact
from conftest import SCENES


def read_history_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {name: [r[i] for r in body] for i, name in enumerate(header)}


def without_wall_times(summary):
    s = dict(summary)
    s.pop("wall_time_s")
    s.pop("wall_time_parts", None)
    return s


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_run_matches_the_cli_bit_for_bit(path, cli, tmp_path):
    out = tmp_path / "cli"
    # the CLI in its own process while the bindings run here (the GIL is released)
    proc = subprocess.Popen(
        [str(cli), "run", str(path), "--out", str(out), "--quiet"],
        stderr=subprocess.PIPE,
        text=True,
    )
    reader = threading.Thread(target=lambda: setattr(proc, "err", proc.stderr.read()))
    reader.start()
    run = pqcontact.run(pqcontact.load_scene(path))
    proc.wait()
    reader.join()
    assert proc.returncode == 0, proc.err

    header, columns = read_history_csv(out / "history.csv")
    assert list(run.history) == header
    assert header == pqcontact.load_scene(path).history_columns
    for name in header:
        ours = run.history[name]
        if name.endswith(".state"):
            assert ours.dtype.kind == "U", name
            assert ours.tolist() == columns[name], name
        else:
            theirs = np.array([float(x) for x in columns[name]])
            assert ours.dtype == np.float64, name
            # bit for bit: compare the IEEE patterns, not the values (-0.0, NaN)
            assert np.array_equal(ours.view(np.uint64), theirs.view(np.uint64)), name

    with open(out / "summary.json") as f:
        cli_summary = json.load(f)
    assert without_wall_times(run.summary) == without_wall_times(cli_summary)
    assert run.summary["status"] == "complete"
    assert run.dir is None


def test_run_writes_files_only_when_asked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = pqcontact.load_scene(pqcontact_scene("bar_impact"))
    run = pqcontact.run(scene)
    assert list(tmp_path.iterdir()) == []
    written = pqcontact.run(scene, out=tmp_path / "out")
    assert written.dir == tmp_path / "out"
    assert {"history.csv", "summary.json"} <= {p.name for p in written.dir.iterdir()}
    for name in run.history:
        assert np.array_equal(run.history[name], written.history[name]), name


def pqcontact_scene(stem):
    return next(p for p in SCENES if p.stem == stem)


def test_bar_impact_release_time_and_exact_solution():
    """The README's example: the bar impact releases one step after the exact 2L/c."""
    run = pqcontact.run(pqcontact.load_scene(pqcontact_scene("bar_impact")))
    [[closed, released]] = run.summary["contacts"][0]["closed_intervals"]
    bar = dict(length=10.0, youngs_modulus=100.0, density=0.01)
    exact = pqcontact.BarImpactExact(
        dict(bar, velocity=0.1), dict(bar, velocity=0.0), area=1.0, t_end=0.4
    )
    [(t_close, t_open)] = exact.contact_intervals()
    assert (closed, t_close) == (0.0, 0.0)
    assert t_open == pytest.approx(0.2, rel=1e-12)  # 2L/c, c = sqrt(E/rho) = 100
    # mass redistribution releases one step (dt = 0.005) after the exact time
    assert released == pytest.approx(t_open + 0.005, abs=1e-12)
    assert exact.rigid_velocities() == pytest.approx((0.0, 0.1), abs=1e-12)
    f = exact.contact_force(np.array([0.1, 0.3]))
    # while closed: sigma = -Z v0 / 2 with Z = rho c = 1, A = 1; zero once released
    assert f == pytest.approx([-0.05, 0.0], abs=1e-12)


def test_modes_match_the_cli(cli):
    path = pqcontact_scene("bar_impact")
    out = subprocess.run(
        [str(cli), "modes", str(path), "--count", "5", "--json"],
        capture_output=True, text=True, check=True,
    )
    cli_freqs = [m["frequency_hz"] for m in json.loads(out.stdout)]
    scene = pqcontact.load_scene(path)
    m = pqcontact.modes(scene, 5)
    assert m["frequencies_hz"].tolist() == cli_freqs
    assert m["shapes"].shape == (scene.dofs, 5)
    # two free bars: two rigid-body modes, then the identical bars' first elastic
    # pair at c / (2L) = 5 Hz (to the FE discretisation error of 40 elements)
    assert m["frequencies_hz"][:2] == pytest.approx([0.0, 0.0], abs=1e-6)
    assert m["frequencies_hz"][2] == pytest.approx(5.0, rel=1e-3)


def test_a_scene_pickles_as_its_text():
    import pickle

    scene = pqcontact.load_scene(pqcontact_scene("two_blocks"))
    again = pickle.loads(pickle.dumps(scene))
    assert again.toml == scene.toml and again.name == scene.name
    a, b = pqcontact.run(scene), pqcontact.run(again)
    for name in a.history:
        assert np.array_equal(a.history[name], b.history[name]), name
