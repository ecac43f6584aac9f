"""lcp_solve on numpy arrays: known solutions, the CLI's `lcp solve` on the same
problem, and the LCPs a run exports read back."""

import json
import subprocess

import numpy as np
import pytest

import pqcontact
from conftest import ROOT


def test_a_known_solution_with_every_solver():
    # M symmetric positive definite: a unique solution, z = (1/3, 1/3, 0) (w_3 = 1/3)
    M = np.array([[2.0, 1.0, 0.0], [1.0, 2.0, 1.0], [0.0, 1.0, 2.0]])
    q = np.array([-1.0, -1.0, 0.0])
    z_exact = np.array([1 / 3, 1 / 3, 0.0])
    for solver in pqcontact.LCP_SOLVERS:
        if solver == "lemke-howson":
            continue  # for bimatrix games only
        s = pqcontact.lcp_solve(M, q, solver=solver)
        assert s["status"] == "solved", (solver, s)
        assert s["solver"] == solver
        # the iterative and interior-point solvers stop at their tolerance (1e-8 and below)
        assert s["z"] == pytest.approx(z_exact, abs=1e-7), solver
        assert s["w"] == pytest.approx(M @ s["z"] + q, abs=1e-7), solver
        assert s["residual"] <= 1e-8


def test_the_cli_solves_the_same_problem_to_the_same_bits(cli, tmp_path):
    rng = np.random.default_rng(7)
    A = rng.standard_normal((6, 6))
    M = A @ A.T + 0.5 * np.eye(6)
    q = rng.standard_normal(6)
    path = tmp_path / "p.json"
    # json writes floats in shortest round-trip form: the file holds M and q exactly
    path.write_text(json.dumps({"n": 6, "M": M.tolist(), "q": q.tolist()}))
    for solver in ["lemke", "robust", "enumeration"]:
        out = subprocess.run(
            [str(cli), "lcp", "solve", str(path), "--solver", solver, "--json"],
            capture_output=True, text=True, check=True,
        )
        report = json.loads(out.stdout)
        ours = pqcontact.lcp_solve(M, q, solver=solver)
        assert ours["status"] == report["status"] == "solved"
        assert ours["z"].tolist() == report["z"], solver
        assert ours["w"].tolist() == report["w"], solver
        assert ours["residual"] == report["residual"], solver


def test_a_failure_is_a_status_and_bad_shapes_an_error():
    # q < 0 with M = -I has no solution: Lemke ends on a ray
    s = pqcontact.lcp_solve(-np.eye(2), np.array([-1.0, -1.0]), solver="lemke")
    assert s["status"] == "ray_termination"
    with pytest.raises(ValueError, match="M is 2x3 but q has 2 entries"):
        pqcontact.lcp_solve(np.zeros((2, 3)), np.zeros(2))
    with pytest.raises(ValueError, match="nope"):
        pqcontact.lcp_solve(np.eye(2), np.zeros(2), solver="nope")


def test_a_runs_exported_lcps_read_back_and_solve(tmp_path):
    scene = pqcontact.load_scene(ROOT / "scenes" / "bar_impact.toml")
    run = pqcontact.run(scene, export_lcp=tmp_path / "lcp")
    files = sorted((tmp_path / "lcp").glob("step_*.json"))
    assert files, "no LCP exported"
    assert not (tmp_path / "out").exists()
    for path in files[:5]:
        M, q = pqcontact.read_lcp(path)
        Md, qd = pqcontact.read_lcp(path.with_suffix(".dat"))
        assert M.shape == (q.size, q.size)
        assert np.array_equal(M, Md) and np.array_equal(q, qd)
        s = pqcontact.lcp_solve(M, q, solver="lemke")
        assert s["status"] == "solved"
        assert s["residual"] <= 1e-10
    assert run.summary["lcp"]["solves"] >= len(files)
