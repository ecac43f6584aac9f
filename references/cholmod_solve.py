#!/usr/bin/env python3
"""Factors the punch's K0bar_ff with CHOLMOD and times its forward and back
substitution; prints the measurement as JSON.

    cholmod_solve.py SCENE --n N [--ordering default|best|amd|metis|nesdis] [--repeats R]

Called by `cargo run --release -p pqcontact-verification -- ordering --cholmod`, which
prints it beside pqcontact's own factor of the same matrix (AMD and nested
dissection). The matrix is the peer benchmark's (peer_model.py, scikit-fem assembly):
K0bar = M / (beta dt^2) + K on the free dofs of the scene refined to N x N elements.
CHOLMOD runs single-threaded (the caller sets OMP_NUM_THREADS=1 and the like) with
its own choice of a supernodal or simplicial factor and the ordering asked for:
"default" (CHOLMOD's: AMD, and METIS where AMD fills much), or "best" (it analyses
AMD, METIS and its own nested dissection and keeps the least fill: what a user who
pays a longer analysis for the fastest solve would pick).

Output: the free dofs, the entries of L (column by column, from the simplicial copy
of the factor), the ordering asked for, the
analysis + factorisation time, the median solve of at least R solves and of 50 ms of
them (the same rule as pqcontact's), and |x|_2 for x = K0bar^-1 (1, ..., 1): the
2-norm does not depend on the numbering of the dofs, so the caller compares it with
its own solution to show that both solved the same matrix.
"""

import argparse
import json
import platform
import sys
import time
from importlib.metadata import version

import numpy as np

import peer_model
import pqscene


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--n", type=int, required=True, help="elements per side of the block")
    ap.add_argument("--ordering", default="default",
                    choices=["default", "best", "amd", "metis", "nesdis"])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    if args.n < 1 or args.repeats < 1:
        sys.exit(f"cholmod_solve.py: --n {args.n} and --repeats {args.repeats} must be positive")
    from sksparse.cholmod import analyze

    scene = pqscene.load(args.scene)
    if "blocks" not in scene:
        sys.exit(f"{scene['file']}: not a punch scene (no [[blocks]])")
    # the penalty stiffness enters only the contact terms, not K0bar
    model = peer_model.punch(scene, args.n, 1e5, peer_model.skfem_q4)
    start = time.perf_counter()
    symbolic = analyze(model.k0, ordering_method=args.ordering)
    factor = symbolic.cholesky(model.k0)
    factor_s = time.perf_counter() - start
    rhs = np.ones(model.n)
    times = []
    while len(times) < args.repeats or sum(times) < 0.05:
        start = time.perf_counter()
        x = factor(rhs)
        times.append(time.perf_counter() - start)
    times.sort()
    out = {
        "free_dofs": model.n,
        "ordering": args.ordering,
        "column_nnz": int(factor.L().nnz),
        "factor_s": factor_s,
        "solve_s": times[len(times) // 2],
        "solves": len(times),
        "solution_norm": float(np.linalg.norm(x)),
        "versions": {"python": platform.python_version(),
                     "scikit-sparse": version("scikit-sparse")},
    }
    json.dump(out, sys.stdout)
    print()


if __name__ == "__main__":
    main()
