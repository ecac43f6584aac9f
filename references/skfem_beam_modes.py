#!/usr/bin/env python3
"""Independent reference: natural frequencies of the clamped-clamped frame of
references/scenes/beam_clamped.toml in scikit-fem; writes golden/beam_clamped_skfem.json.

Model: pqcontact's plane frame (src/fem/beam.rs) along x splits into bending (Euler-
Bernoulli, transverse v and rotation theta) and axial (u) problems. Bending: MeshLine of
the frame's nodes with ElementLineHermite, stiffness E I v'' w'', consistent mass
rho A v w (the cubic Hermite mass m/420 [...] of src/fem/beam.rs); axial: ElementLineP1,
E A u' w', rho A u w. Both ends clamped (all dofs). Frequencies from scipy.linalg.eigh
on the dense free blocks; the union of both spectra is sorted and each mode labelled
"bending" or "axial".

Checks asserted: skfem's matrices give the same frequencies as the closed-form src/fem/beam.rs
element matrices assembled here (1e-12 relative); the six lowest modes are all bending;
the lowest bending frequencies approach the continuum clamped-clamped values
(beta_n L from cos(b) cosh(b) = 1) from above, within the Hermite element's O(h^4)
error: 2e-4 for mode 1 (measured 8.4e-5), 5e-2 for mode 6 (measured 2.3e-2); the
lowest axial frequency approaches
n c / (2 L) from above (consistent mass) within 1e-2 (measured 6.4e-3).
"""

from importlib.metadata import version
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.optimize
import skfem
from skfem import Basis, BilinearForm, ElementLineHermite, ElementLineP1, MeshLine, asm
from skfem.helpers import dd

import golden_io
import pqscene

HERE = Path(__file__).resolve().parent
N_MODES = 6


def eig_hz(K, M, free, count):
    w2 = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True,
                           subset_by_index=[0, count - 1])
    assert np.all(w2 > 0)
    return np.sqrt(w2) / (2.0 * np.pi)


def closed_form(x, E, A, I, rho):
    """src/fem/beam.rs element matrices along x, assembled: bending on (v, theta) per node,
    axial on u per node."""
    n = len(x)
    Kb, Mb = np.zeros((2 * n, 2 * n)), np.zeros((2 * n, 2 * n))
    Ka, Ma = np.zeros((n, n)), np.zeros((n, n))
    for e, L in enumerate(np.diff(x)):
        ei, m = E * I, rho * A * L
        kb = ei / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                   [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
        mb = m / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                 [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
        s = slice(2 * e, 2 * e + 4)
        Kb[s, s] += kb
        Mb[s, s] += mb
        s = slice(e, e + 2)
        Ka[s, s] += E * A / L * np.array([[1, -1], [-1, 1]])
        Ma[s, s] += m / 6 * np.array([[2, 1], [1, 2]])
    return Kb, Mb, Ka, Ma


def main():
    scene = pqscene.load(HERE / "scenes" / "beam_clamped.toml")
    (fr,) = scene["frames"]
    assert fr["start"][1] == fr["end"][1] == 0.0 and fr.get("mass") == "consistent"
    assert {s["node"] for s in scene["supports"]} == {"beam.start", "beam.end"}
    assert all("components" not in s for s in scene["supports"])
    mat = pqscene.material(scene, fr["material"])
    E, rho, A, I = mat["youngs_modulus"], mat["density"], fr["area"], fr["inertia"]
    x = np.array([p[0] for p in pqscene.segment_points(fr["start"], fr["end"], fr["elements"])])
    length = fr["end"][0] - fr["start"][0]
    mesh = MeshLine(x)
    assert np.array_equal(mesh.p[0], x)

    hb = Basis(mesh, ElementLineHermite())
    Kb = asm(BilinearForm(lambda u, v, w: E * I * dd(u)[0, 0] * dd(v)[0, 0]), hb).toarray()
    Mb = asm(BilinearForm(lambda u, v, w: rho * A * u * v), hb).toarray()
    ends = [0, len(x) - 1]
    fixed_b = hb.nodal_dofs[:, ends].ravel()
    free_b = np.setdiff1d(np.arange(hb.N), fixed_b)
    ab = Basis(mesh, ElementLineP1())
    Ka = asm(BilinearForm(lambda u, v, w: E * A * u.grad[0] * v.grad[0]), ab).toarray()
    Ma = asm(BilinearForm(lambda u, v, w: rho * A * u * v), ab).toarray()
    free_a = np.setdiff1d(np.arange(ab.N), ab.nodal_dofs[0, ends])

    n_int = len(x) - 2
    fb = eig_hz(Kb, Mb, free_b, min(N_MODES + 2, len(free_b)))
    fa = eig_hz(Ka, Ma, free_a, min(N_MODES, n_int))
    modes = sorted([(f, "bending") for f in fb] + [(f, "axial") for f in fa])[:N_MODES]
    assert all(kind == "bending" for _, kind in modes), modes
    assert fa[0] > fb[N_MODES - 1]

    # closed-form src/fem/beam.rs matrices: node-major (v, theta) as skfem's nodal dofs
    Kbc, Mbc, Kac, Mac = closed_form(x, E, A, I, rho)
    order = hb.nodal_dofs.T.ravel()  # closed-form dof k -> skfem dof
    assert len(order) == hb.N
    fbc = eig_hz(Kbc, Mbc, np.setdiff1d(np.arange(hb.N), [0, 1, hb.N - 2, hb.N - 1]), len(fb))
    fac = eig_hz(Kac, Mac, np.arange(1, len(x) - 1), len(fa))
    err_b = float(np.abs(fb - fbc).max() / fbc.max())
    err_a = float(np.abs(fa - fac).max() / fac.max())
    assert err_b <= 1e-12 and err_a <= 1e-12, (err_b, err_a)
    assert np.abs(Kb[np.ix_(order, order)] - Kbc).max() <= 1e-10 * np.abs(Kbc).max()
    assert np.abs(Mb[np.ix_(order, order)] - Mbc).max() <= 1e-10 * np.abs(Mbc).max()

    # continuum clamped-clamped: cos(b) cosh(b) = 1, b_n near (n + 1/2) pi
    roots = [scipy.optimize.brentq(lambda b: np.cos(b) * np.cosh(b) - 1.0,
                                   (n + 0.5) * np.pi - 0.5, (n + 0.5) * np.pi + 0.5)
             for n in range(1, N_MODES + 1)]
    exact_b = np.array(roots) ** 2 / (2 * np.pi * length**2) * np.sqrt(E * I / (rho * A))
    rel_b = (fb[:N_MODES] - exact_b) / exact_b
    assert 0 <= rel_b[0] <= 2e-4 and 0 <= rel_b[-1] <= 5e-2, rel_b
    exact_a = np.arange(1, len(fa) + 1) * np.sqrt(E / rho) / (2 * length)
    rel_a0 = float((fa[0] - exact_a[0]) / exact_a[0])
    assert 0 <= rel_a0 <= 1e-2, rel_a0

    params = {
        "scene": scene["file"],
        "scene_values": {k: v for k, v in scene.items() if k != "file"},
        "discretisation": "MeshLine of the frame's nodes; bending ElementLineHermite "
                          "(E I v'' w'', rho A v w), axial ElementLineP1 (E A u' w', "
                          "rho A u w); default quadrature (exact)",
        "supports": "both ends clamped (u, v, theta)",
        "eigensolver": "scipy.linalg.eigh on the dense free blocks",
        "length": length,
        "n_modes": N_MODES,
    }
    out = golden_io.header("scikit-fem", version("scikit-fem"), params)
    out["checks"] = {
        "closed_form_frame_matrices_max_relative_difference": max(err_b, err_a),
        "bending_vs_continuum_relative": golden_io.floats(rel_b),
        "axial_1_vs_continuum_relative": rel_a0,
    }
    out["frequencies_hz"] = [float(f) for f, _ in modes]
    out["kinds"] = [k for _, k in modes]
    out["bending_frequencies_hz"] = golden_io.floats(fb[:N_MODES])
    out["axial_frequencies_hz"] = golden_io.floats(fa)
    out["continuum_bending_hz"] = golden_io.floats(exact_b)
    path = golden_io.write("beam_clamped_skfem", out)
    print(f"wrote {path}: skfem {skfem.__version__}; bending {fb[:N_MODES].tolist()}; "
          f"lowest axial {fa[0]:.6g}; vs continuum {rel_b.tolist()}; closed-form "
          f"{max(err_b, err_a):.1e}")


if __name__ == "__main__":
    main()
