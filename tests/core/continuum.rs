//! Plane elements (Q4, T3): patch tests, rigid-body modes, mass, a Q4 cantilever
//! against the Timoshenko beam, the first frequency of a strip, and geometry errors.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use pqcontact::fem::continuum::{
    quad4_mass, quad4_stiffness, quad4_stress, signed_area, tri3_mass, tri3_stiffness, tri3_stress,
    ElementError, PlaneKind, PlaneMaterial,
};
use pqcontact::fem::element::{LocalMatrix, MassKind};

/// Steel-like material (SI units), 10 mm thick.
fn steel(kind: PlaneKind) -> PlaneMaterial {
    PlaneMaterial {
        youngs_modulus: 2.1e11,
        poisson: 0.3,
        density: 7850.0,
        thickness: 0.01,
        kind,
    }
}

const KINDS: [PlaneKind; 2] = [PlaneKind::PlaneStrain, PlaneKind::PlaneStress];

/// A distorted convex quadrilateral and a triangle, counter-clockwise.
const QUAD: [[f64; 2]; 4] = [[0.0, 0.0], [2.0, 0.3], [1.7, 1.5], [-0.2, 1.1]];
const TRI: [[f64; 2]; 3] = [[0.0, 0.0], [2.0, 0.3], [0.5, 1.4]];

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |a, v| a.max(v.abs()))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A plane mesh: nodes, Q4 and T3 connectivities (counter-clockwise).
struct Mesh {
    nodes: Vec<[f64; 2]>,
    quads: Vec<[usize; 4]>,
    tris: Vec<[usize; 3]>,
}

impl Mesh {
    /// `nx x ny` Q4 grid on `[0, lx] x [y0, y0 + ly]`, node `(i, j)` numbered
    /// `j (nx + 1) + i`.
    fn grid(nx: usize, ny: usize, lx: f64, ly: f64, y0: f64) -> Self {
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let nodes = (0..=ny)
            .flat_map(|j| {
                (0..=nx).map(move |i| [lx * i as f64 / nx as f64, y0 + ly * j as f64 / ny as f64])
            })
            .collect();
        let quads = (0..ny)
            .flat_map(|j| {
                (0..nx).map(move |i| [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)])
            })
            .collect();
        Self {
            nodes,
            quads,
            tris: Vec::new(),
        }
    }

    /// Moves every interior node by `amount` in a fixed pseudo-random direction.
    fn distorted(mut self, nx: usize, ny: usize, amount: f64) -> Self {
        for j in 1..ny {
            for i in 1..nx {
                let k = j * (nx + 1) + i;
                let (s, c) = (2.4 * k as f64 + 1.0).sin_cos();
                self.nodes[k][0] += amount * c;
                self.nodes[k][1] += amount * s;
            }
        }
        self
    }

    /// Each quadrilateral split into two triangles, on alternating diagonals.
    fn triangulated(mut self) -> Self {
        self.tris = self
            .quads
            .iter()
            .enumerate()
            .flat_map(|(e, &[a, b, c, d])| {
                if e % 2 == 0 {
                    [[a, b, c], [a, c, d]]
                } else {
                    [[a, b, d], [b, c, d]]
                }
            })
            .collect();
        self.quads.clear();
        self
    }

    fn quad_xy(&self, q: &[usize; 4]) -> [[f64; 2]; 4] {
        q.map(|n| self.nodes[n])
    }

    fn tri_xy(&self, t: &[usize; 3]) -> [[f64; 2]; 3] {
        t.map(|n| self.nodes[n])
    }

    /// Global dense stiffness and mass.
    fn assemble(&self, mat: &PlaneMaterial, kind: MassKind) -> (Mat<f64>, Mat<f64>) {
        let n = 2 * self.nodes.len();
        let (mut k, mut m) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
        let mut scatter = |conn: &[usize], ke: LocalMatrix, me: LocalMatrix| {
            for (a, &na) in conn.iter().enumerate() {
                for (b, &nb) in conn.iter().enumerate() {
                    for i in 0..2 {
                        for j in 0..2 {
                            let (r, c) = (2 * a + i, 2 * b + j);
                            k[(2 * na + i, 2 * nb + j)] += ke.get(r, c);
                            m[(2 * na + i, 2 * nb + j)] += me.get(r, c);
                        }
                    }
                }
            }
        };
        for q in &self.quads {
            let xy = self.quad_xy(q);
            scatter(
                q,
                quad4_stiffness(mat, &xy).unwrap(),
                quad4_mass(mat, &xy, kind).unwrap(),
            );
        }
        for t in &self.tris {
            let xy = self.tri_xy(t);
            scatter(
                t,
                tri3_stiffness(mat, &xy).unwrap(),
                tri3_mass(mat, &xy, kind).unwrap(),
            );
        }
        (k, m)
    }

    /// Element stresses, Q4 at the centre then T3.
    fn stresses(&self, mat: &PlaneMaterial, u: &[f64]) -> Vec<[f64; 3]> {
        let nodal = |n: usize| [u[2 * n], u[2 * n + 1]];
        let quads = self.quads.iter().map(|q| {
            let ue: Vec<f64> = q.iter().flat_map(|&n| nodal(n)).collect();
            quad4_stress(mat, &self.quad_xy(q), &ue.try_into().unwrap()).unwrap()
        });
        let tris = self.tris.iter().map(|t| {
            let ue: Vec<f64> = t.iter().flat_map(|&n| nodal(n)).collect();
            tri3_stress(mat, &self.tri_xy(t), &ue.try_into().unwrap()).unwrap()
        });
        quads.chain(tris).collect()
    }
}

/// The rows `rows` and columns `cols` of `a`.
fn sub(a: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
}

/// Solves `K u = f` with the dofs `fixed` prescribed to `u_fixed` (in order) and the
/// others loaded by `f`; returns the full displacement vector.
fn solve(k: &Mat<f64>, f: &[f64], fixed: &[usize], u_fixed: &[f64]) -> Vec<f64> {
    let n = k.nrows();
    let free: Vec<usize> = (0..n).filter(|d| !fixed.contains(d)).collect();
    let up = Mat::from_fn(fixed.len(), 1, |i, _| u_fixed[i]);
    let rhs = Mat::from_fn(free.len(), 1, |i, _| f[free[i]]) - sub(k, &free, fixed) * &up;
    let uf = sub(k, &free, &free).llt(Side::Lower).unwrap().solve(&rhs);
    let mut u = vec![0.0; n];
    for (i, &d) in free.iter().enumerate() {
        u[d] = uf[(i, 0)];
    }
    for (&d, &v) in fixed.iter().zip(u_fixed) {
        u[d] = v;
    }
    u
}

/// Linear field `u = a + G x` of the patch tests (translation, stretch, shear and
/// rotation all present).
const A: [f64; 2] = [1.0e-3, -2.0e-3];
const G: [[f64; 2]; 2] = [[2.0e-3, -1.0e-3], [3.0e-3, -1.5e-3]];

fn linear_field(p: [f64; 2]) -> [f64; 2] {
    [0, 1].map(|i| A[i] + G[i][0] * p[0] + G[i][1] * p[1])
}

/// Patch test on an `n x n` patch of the unit square with its interior nodes moved by
/// a quarter of the mesh size: the boundary takes the linear field, the interior is
/// unloaded. Returns the largest relative errors of the
/// interior displacements and of the element stresses against `D eps`.
fn patch_errors(n: usize, triangles: bool, mat: &PlaneMaterial) -> (f64, f64) {
    let mut mesh = Mesh::grid(n, n, 1.0, 1.0, 0.0).distorted(n, n, 0.25 / n as f64);
    if triangles {
        mesh = mesh.triangulated();
    }
    let (k, _) = mesh.assemble(mat, MassKind::Lumped);
    let on_boundary = |p: usize| {
        let (i, j) = (p % (n + 1), p / (n + 1));
        i == 0 || j == 0 || i == n || j == n
    };
    let fixed: Vec<usize> = (0..2 * mesh.nodes.len())
        .filter(|d| on_boundary(d / 2))
        .collect();
    let exact: Vec<f64> = mesh.nodes.iter().flat_map(|&p| linear_field(p)).collect();
    let u_fixed: Vec<f64> = fixed.iter().map(|&d| exact[d]).collect();
    let u = solve(&k, &vec![0.0; exact.len()], &fixed, &u_fixed);
    let u_error = u
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);

    let d = mat.elasticity();
    let eps = [G[0][0], G[1][1], G[0][1] + G[1][0]];
    let sigma: Vec<f64> = d
        .iter()
        .map(|row| (0..3).map(|q| row[q] * eps[q]).sum())
        .collect();
    let s_error = mesh
        .stresses(mat, &u)
        .iter()
        .flat_map(|s| (0..3).map(|q| (s[q] - sigma[q]).abs()))
        .fold(0.0, f64::max);
    (u_error / max_abs(&exact), s_error / max_abs(&sigma))
}

#[test]
fn patch_tests_recover_linear_fields() {
    // Measured worst: 1.9e-16 (displacements), 2.6e-15 (stresses, T3); 1e-12 leaves room
    // for the rounding of other platforms and meshes, far below any consistency error.
    for kind in KINDS {
        let mat = steel(kind);
        for (n, triangles) in [(2, false), (3, false), (3, true)] {
            let (eu, es) = patch_errors(n, triangles, &mat);
            println!("{kind:?}, {n}x{n}, triangles {triangles}: u {eu:.1e}, sigma {es:.1e}");
            assert!(
                eu < 1e-12 && es < 1e-12,
                "{kind:?} {n} {triangles}: {eu} {es}"
            );
        }
    }
}

#[test]
fn stiffness_has_three_rigid_modes_and_no_spurious_ones() {
    // Measured: |lambda_1..3| <= 1.5e-16 of the largest; the smallest deformation mode
    // is 0.19 (Q4) and 0.31 (T3) of the largest in plane strain, 0.22 and 0.39 in plane
    // stress. One-point Q4 quadrature would add two zero (hourglass) modes.
    for kind in KINDS {
        let mat = steel(kind);
        for k in [
            quad4_stiffness(&mat, &QUAD).unwrap(),
            tri3_stiffness(&mat, &TRI).unwrap(),
        ] {
            let nodes = k.n / 2;
            let xy = if nodes == 4 { &QUAD[..] } else { &TRI[..] };
            // translations and a rotation about (0.3, -0.7) give no force
            let rigid: [Vec<f64>; 3] = [
                (0..k.n)
                    .map(|d| if d % 2 == 0 { 1.0 } else { 0.0 })
                    .collect(),
                (0..k.n)
                    .map(|d| if d % 2 == 1 { 1.0 } else { 0.0 })
                    .collect(),
                xy.iter()
                    .flat_map(|p| [-(p[1] + 0.7), p[0] - 0.3])
                    .collect(),
            ];
            let scale = max_abs(&k.values);
            for mode in &rigid {
                for i in 0..k.n {
                    let f: f64 = (0..k.n).map(|j| k.get(i, j) * mode[j]).sum();
                    assert!(
                        f.abs() <= 1e-12 * scale * max_abs(mode),
                        "{kind:?} row {i}: {f}"
                    );
                }
            }
            let eig = Mat::from_fn(k.n, k.n, |i, j| k.get(i, j))
                .self_adjoint_eigenvalues(Side::Lower)
                .unwrap();
            let top = eig[k.n - 1];
            println!(
                "{kind:?}, {nodes} nodes: lambda / lambda_max = {:.3?}",
                eig.iter().map(|l| l / top).collect::<Vec<_>>()
            );
            for &l in &eig[..3] {
                assert!(l.abs() <= 1e-12 * top, "{eig:?}");
            }
            for &l in &eig[3..] {
                assert!(l > 0.1 * top, "{eig:?}");
            }
        }
    }
}

#[test]
fn mass_is_symmetric_keeps_rho_t_a_and_matches_the_closed_forms() {
    let mat = steel(PlaneKind::PlaneStress);
    let rho_t = mat.density * mat.thickness;
    for kind in [MassKind::Lumped, MassKind::Consistent] {
        for (m, k, area) in [
            (
                quad4_mass(&mat, &QUAD, kind).unwrap(),
                quad4_stiffness(&mat, &QUAD).unwrap(),
                signed_area(&QUAD),
            ),
            (
                tri3_mass(&mat, &TRI, kind).unwrap(),
                tri3_stiffness(&mat, &TRI).unwrap(),
                signed_area(&TRI),
            ),
        ] {
            let (ms, ks) = (max_abs(&m.values), max_abs(&k.values));
            for i in 0..m.n {
                for j in 0..m.n {
                    assert!((m.get(i, j) - m.get(j, i)).abs() <= 1e-14 * ms);
                    assert!((k.get(i, j) - k.get(j, i)).abs() <= 1e-14 * ks);
                    // diagonal if lumped; never coupling x and y
                    if (kind == MassKind::Lumped && i != j) || i % 2 != j % 2 {
                        assert_eq!(m.get(i, j), 0.0);
                    }
                }
                assert!(m.get(i, i) > 0.0);
            }
            // a rigid translation carries rho t A in each direction
            for d in 0..2 {
                let mass: f64 = (d..m.n)
                    .step_by(2)
                    .map(|i| (d..m.n).step_by(2).map(|j| m.get(i, j)).sum::<f64>())
                    .sum();
                assert!(rel(mass, rho_t * area) < 1e-14, "{kind:?} {d}: {mass}");
            }
            let dense = Mat::from_fn(m.n, m.n, |i, j| m.get(i, j));
            assert!(
                dense.llt(Side::Lower).is_ok(),
                "{kind:?} not positive definite"
            );
        }
    }
    // closed forms: T3 consistent rho t A/12 [2 1 1; 1 2 1; 1 1 2], lumped rho t A/3;
    // Q4 rectangle consistent rho t A/36 [4 2 1 2; 2 4 2 1; 1 2 4 2; 2 1 2 4], lumped
    // rho t A/4
    let rect = [[0.0, 0.0], [2.0, 0.0], [2.0, 0.5], [0.0, 0.5]];
    let tri_m = rho_t * signed_area(&TRI);
    let rect_m = rho_t * 1.0;
    let t3c = tri3_mass(&mat, &TRI, MassKind::Consistent).unwrap();
    let t3l = tri3_mass(&mat, &TRI, MassKind::Lumped).unwrap();
    let q4c = quad4_mass(&mat, &rect, MassKind::Consistent).unwrap();
    let q4l = quad4_mass(&mat, &rect, MassKind::Lumped).unwrap();
    let ring = [4.0, 2.0, 1.0, 2.0];
    for d in 0..2 {
        for a in 0..4 {
            for b in 0..4 {
                let (i, j) = (2 * a + d, 2 * b + d);
                let c = ring[(b + 4 - a) % 4] / 36.0;
                assert!(rel(q4c.get(i, j), rect_m * c) < 1e-14);
                if a == b {
                    assert!(rel(q4l.get(i, j), rect_m / 4.0) < 1e-14);
                }
                if a < 3 && b < 3 {
                    let c = if a == b { 2.0 / 12.0 } else { 1.0 / 12.0 };
                    assert!(rel(t3c.get(i, j), tri_m * c) < 1e-14);
                    if a == b {
                        assert!(rel(t3l.get(i, j), tri_m / 3.0) < 1e-14);
                    }
                }
            }
        }
    }
}

#[test]
fn elasticity_matches_lame_form() {
    // plane strain D = [[l + 2 mu, l, 0], [l, l + 2 mu, 0], [0, 0, mu]]; plane stress the
    // same with l* = 2 l mu / (l + 2 mu)
    for nu in [-0.5, 0.0, 0.3, 0.49] {
        for kind in KINDS {
            let mat = PlaneMaterial {
                poisson: nu,
                ..steel(kind)
            };
            assert_eq!(mat.validate(), Ok(()));
            let e = mat.youngs_modulus;
            let mu = e / (2.0 * (1.0 + nu));
            let lame = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
            let l = match kind {
                PlaneKind::PlaneStrain => lame,
                PlaneKind::PlaneStress => 2.0 * lame * mu / (lame + 2.0 * mu),
            };
            let expected = [
                [l + 2.0 * mu, l, 0.0],
                [l, l + 2.0 * mu, 0.0],
                [0.0, 0.0, mu],
            ];
            let d = mat.elasticity();
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (d[i][j] - expected[i][j]).abs() <= 1e-14 * e,
                        "{kind:?} {nu}"
                    );
                }
            }
        }
    }
}

/// Beam material of the brief: plane stress, `nu = 0.25`, unit thickness.
const BEAM: PlaneMaterial = PlaneMaterial {
    youngs_modulus: 1.0e3,
    poisson: 0.25,
    density: 1.0,
    thickness: 1.0,
    kind: PlaneKind::PlaneStress,
};

/// Beam length and depth.
const L: f64 = 10.0;
const H: f64 = 1.0;

/// Dofs of the nodes at `x = 0` of an `nx x ny` grid (the clamp).
fn clamped_dofs(nx: usize, ny: usize) -> Vec<usize> {
    (0..=ny)
        .flat_map(|j| [2 * j * (nx + 1), 2 * j * (nx + 1) + 1])
        .collect()
}

/// Neutral-axis tip deflection of the `nx x ny` Q4 cantilever `[0, L] x [-H/2, H/2]`,
/// clamped at `x = 0` (u = v = 0 at every node), under a unit end shear with the
/// parabolic distribution `tau = 3/(2H) (1 - 4 y^2 / H^2)` (consistent nodal loads by
/// 2-point Gauss, exact for the cubic integrand).
fn cantilever_tip(nx: usize, ny: usize) -> f64 {
    let mesh = Mesh::grid(nx, ny, L, H, -0.5 * H);
    let (k, _) = mesh.assemble(&BEAM, MassKind::Lumped);
    let end = |j: usize| j * (nx + 1) + nx;
    let mut f = vec![0.0; k.nrows()];
    let g = 1.0 / 3f64.sqrt();
    for j in 0..ny {
        let (ya, yb) = (mesh.nodes[end(j)][1], mesh.nodes[end(j + 1)][1]);
        for s in [-g, g] {
            let y = 0.5 * (ya + yb) + 0.5 * (yb - ya) * s;
            let w = 0.5 * (yb - ya) * 1.5 / H * (1.0 - 4.0 * y * y / (H * H));
            f[2 * end(j) + 1] += w * 0.5 * (1.0 - s);
            f[2 * end(j + 1) + 1] += w * 0.5 * (1.0 + s);
        }
    }
    let fixed = clamped_dofs(nx, ny);
    let u = solve(&k, &f, &fixed, &vec![0.0; fixed.len()]);
    let v = |j: usize| u[2 * end(j) + 1];
    if ny.is_multiple_of(2) {
        v(ny / 2)
    } else {
        0.5 * (v(ny / 2) + v(ny / 2 + 1))
    }
}

#[test]
fn q4_cantilever_locks_but_converges_to_timoshenko_beam() {
    // Timoshenko beam: P L^3 / (3 E I) + P L / (kappa G A), kappa = 5/6:
    // 4 + 0.03 = 4.03 (E = 1e3, P = 1).
    let e = BEAM.youngs_modulus;
    let g = e / (2.0 * (1.0 + BEAM.poisson));
    let exact = L.powi(3) / (3.0 * e * H.powi(3) / 12.0) + L / (5.0 / 6.0 * g * H);
    // Measured errors (%): 4x1 -71.99, 8x2 -39.35, 16x4 -14.13, 32x8 -4.08, 64x16 -1.16
    // (and 128x32 -0.39, not run: 8.5k dense dofs). Q4 locks in bending (parasitic shear
    // on elements of aspect 2.5), so it is too stiff and converges at about O(h^2)
    // (ratios 1.8, 2.8, 3.5, 3.5). Richardson on 32x8-64x16-128x32 puts the fully
    // clamped 2D solution 0.1-0.2% under the Timoshenko value: the error keeps
    // decreasing, with the sign seen here.
    let meshes = [(4, 1), (8, 2), (16, 4), (32, 8), (64, 16)];
    let errors: Vec<f64> = meshes
        .iter()
        .map(|&(nx, ny)| (cantilever_tip(nx, ny) - exact) / exact)
        .collect();
    for ((nx, ny), err) in meshes.iter().zip(&errors) {
        println!("Q4 cantilever {nx}x{ny}: tip error {:+.2}%", 100.0 * err);
    }
    for pair in errors.windows(2) {
        assert!(pair[0] < pair[1] && pair[1] < 0.0, "{errors:?}");
    }
    for pair in errors[2..].windows(2) {
        assert!(pair[0] / pair[1] > 3.0, "{errors:?}");
    }
    assert!(
        errors[3].abs() < 0.045 && errors[4].abs() < 0.0125,
        "{errors:?}"
    );
}

/// First angular frequency of the Timoshenko cantilever of the strip (shear
/// coefficient 5/6, rotary inertia included): the root in `omega` of the clamped-free
/// determinant, by RK4 shooting of `EI psi'' + kGA (w' - psi) + rho I omega^2 psi = 0`,
/// `kGA (w'' - psi') + rho A omega^2 w = 0` from `w = psi = 0` to `psi' = w' - psi = 0`,
/// bisected in `[0.9, 1] omega_EB`.
fn timoshenko_first_frequency(omega_eb: f64) -> f64 {
    let (e, rho) = (BEAM.youngs_modulus, BEAM.density);
    let (area, inertia) = (H, H.powi(3) / 12.0);
    let kga = 5.0 / 6.0 * e / (2.0 * (1.0 + BEAM.poisson)) * area;
    let end_residuals = |omega: f64| {
        let w2 = omega * omega;
        let rhs = |y: [f64; 4]| {
            let [w, dw, psi, dpsi] = y;
            [
                dw,
                dpsi - rho * area * w2 * w / kga,
                dpsi,
                -(kga * (dw - psi) + rho * inertia * w2 * psi) / (e * inertia),
            ]
        };
        let shoot = |mut y: [f64; 4]| {
            let steps = 2000;
            let dx = L / steps as f64;
            let axpy = |y: [f64; 4], a: f64, k: [f64; 4]| [0, 1, 2, 3].map(|i| y[i] + a * k[i]);
            for _ in 0..steps {
                let k1 = rhs(y);
                let k2 = rhs(axpy(y, 0.5 * dx, k1));
                let k3 = rhs(axpy(y, 0.5 * dx, k2));
                let k4 = rhs(axpy(y, dx, k3));
                y = [0, 1, 2, 3].map(|i| y[i] + dx / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            }
            [y[3], y[1] - y[2]]
        };
        let (a, b) = (shoot([0.0, 1.0, 0.0, 0.0]), shoot([0.0, 0.0, 0.0, 1.0]));
        a[0] * b[1] - a[1] * b[0]
    };
    let (mut lo, mut hi) = (0.9 * omega_eb, omega_eb);
    let f_lo = end_residuals(lo);
    assert!(f_lo * end_residuals(hi) < 0.0, "no root bracketed");
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if end_residuals(mid) * f_lo > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// First angular frequency of the `nx x ny` Q4 strip `L x H` clamped at `x = 0`, by
/// inverse iteration `x <- K^-1 M x` with the Rayleigh quotient (the second mode is
/// about 6x higher, so 20 iterations converge to rounding).
fn strip_first_frequency(nx: usize, ny: usize, kind: MassKind) -> f64 {
    let mesh = Mesh::grid(nx, ny, L, H, -0.5 * H);
    let (k, m) = mesh.assemble(&BEAM, kind);
    let fixed = clamped_dofs(nx, ny);
    let free: Vec<usize> = (0..k.nrows()).filter(|d| !fixed.contains(d)).collect();
    let (kf, mf) = (sub(&k, &free, &free), sub(&m, &free, &free));
    let llt = kf.llt(Side::Lower).unwrap();
    // start from a uniform transverse motion
    let mut x = Mat::from_fn(free.len(), 1, |i, _| (free[i] % 2) as f64);
    let mut omega2 = 0.0;
    for _ in 0..20 {
        let y = llt.solve(&mf * &x);
        // Rayleigh quotient x^T K x / x^T M x with K y = M x
        omega2 = (x.transpose() * &mf * &x)[(0, 0)] / (x.transpose() * &mf * &y)[(0, 0)];
        let norm = y.norm_l2();
        x = y / norm;
    }
    omega2.sqrt()
}

#[test]
fn strip_first_frequency_converges_to_timoshenko_beam() {
    // Euler-Bernoulli omega_1 = 1.875104^2 sqrt(EI / (rho A L^4)) = 0.320967 (L/H = 10);
    // the Timoshenko beam (shear and rotary inertia) is 0.3185145, 0.764% lower (halving
    // the RK4 step changes it by < 1e-12). The strip is so far from Euler-Bernoulli that
    // the Q4 error against it changes sign (about +0.8% at 40x4,
    // -0.3% at 80x8), hence the
    // Timoshenko reference. Measured errors against it (%), square elements, 20x2,
    // 40x4, 80x8: lumped +5.70 +1.55 +0.46, consistent +5.90 +1.60 +0.48. Q4 locking
    // makes the strip too stiff, converging at about O(h^2) (ratios 3.7, 3.4); the mass
    // kind hardly matters at these sizes.
    let omega_eb = 1.875104f64.powi(2)
        * (BEAM.youngs_modulus * H.powi(3) / 12.0 / (BEAM.density * H * L.powi(4))).sqrt();
    let exact = timoshenko_first_frequency(omega_eb);
    println!("strip: omega_EB {omega_eb:.6}, Timoshenko {exact:.6}");
    assert!((exact / omega_eb - 1.0 + 0.00764).abs() < 1e-5);
    for kind in [MassKind::Lumped, MassKind::Consistent] {
        let errors: Vec<f64> = [(20, 2), (40, 4), (80, 8)]
            .iter()
            .map(|&(nx, ny)| {
                let err = (strip_first_frequency(nx, ny, kind) - exact) / exact;
                println!("strip {kind:?} {nx}x{ny}: {:+.2}%", 100.0 * err);
                err
            })
            .collect();
        for pair in errors.windows(2) {
            assert!(
                pair[1] > 0.0 && pair[0] / pair[1] > 3.0,
                "{kind:?} {errors:?}"
            );
        }
        assert!(errors[2] < 0.006, "{kind:?} {errors:?}");
    }
}

#[test]
fn bad_geometry_and_material_are_rejected() {
    let mat = steel(PlaneKind::PlaneStress);
    let clockwise = [QUAD[0], QUAD[3], QUAD[2], QUAD[1]];
    let bad_quads = [
        ("clockwise", clockwise),
        (
            "degenerate",
            [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]],
        ),
        (
            "non-convex",
            [[0.0, 0.0], [2.0, 0.0], [0.5, 0.5], [0.0, 2.0]],
        ),
        (
            "self-intersecting",
            [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]],
        ),
        ("NaN", [[0.0, 0.0], [1.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]),
    ];
    for (what, xy) in bad_quads {
        let err = quad4_stiffness(&mat, &xy).unwrap_err();
        let ElementError::NonPositiveJacobian { det } = err;
        assert!(det <= 0.0 || det.is_nan(), "{what}: {det}");
        assert!(quad4_mass(&mat, &xy, MassKind::Lumped).is_err(), "{what}");
        assert!(quad4_stress(&mat, &xy, &[0.0; 8]).is_err(), "{what}");
        let text = err.to_string();
        assert!(text.starts_with("non-positive Jacobian") && !text.contains('\n'));
        println!("{what}: {text}");
    }
    // a clockwise triangle reports det = 2 A < 0
    let cw = [TRI[0], TRI[2], TRI[1]];
    let area = signed_area(&TRI);
    assert_eq!(signed_area(&cw), -area);
    for result in [
        tri3_stiffness(&mat, &cw).map(|_| ()),
        tri3_mass(&mat, &cw, MassKind::Consistent).map(|_| ()),
        tri3_stress(&mat, &cw, &[0.0; 6]).map(|_| ()),
    ] {
        let Err(ElementError::NonPositiveJacobian { det }) = result else {
            panic!("clockwise triangle accepted");
        };
        assert!(rel(det, -2.0 * area) < 1e-15);
    }
    let flat = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]];
    assert!(tri3_stiffness(&mat, &flat).is_err());

    // material ranges
    let field = |m: PlaneMaterial| m.validate().map_err(|(f, _)| f);
    let strain = steel(PlaneKind::PlaneStrain);
    assert_eq!(field(strain), Ok(()));
    let (f, reason) = PlaneMaterial {
        poisson: 0.5,
        ..strain
    }
    .validate()
    .unwrap_err();
    println!("nu = 0.5 plane strain: {f}: {reason}");
    assert_eq!(f, "poisson");
    assert_eq!(
        field(PlaneMaterial {
            poisson: 0.5,
            ..mat
        }),
        Ok(())
    );
    for bad in [
        PlaneMaterial {
            poisson: 0.6,
            ..mat
        },
        PlaneMaterial {
            poisson: -1.0,
            ..strain
        },
        PlaneMaterial {
            poisson: f64::NAN,
            ..strain
        },
    ] {
        assert_eq!(field(bad), Err("poisson"));
    }
    assert_eq!(
        field(PlaneMaterial {
            youngs_modulus: 0.0,
            ..mat
        }),
        Err("youngs_modulus")
    );
    assert_eq!(
        field(PlaneMaterial {
            density: f64::NAN,
            ..mat
        }),
        Err("density")
    );
    assert_eq!(
        field(PlaneMaterial {
            thickness: f64::INFINITY,
            ..mat
        }),
        Err("thickness")
    );
}

/// `m` against the row-major `expected`, to `tol` of the largest entry.
fn assert_matrix(m: &LocalMatrix, expected: &[f64], tol: f64, what: &str) {
    assert_eq!(m.values.len(), expected.len(), "{what}: size");
    let scale = max_abs(expected);
    for (ij, (got, want)) in m.values.iter().zip(expected).enumerate() {
        assert!(
            (got - want).abs() <= tol * scale,
            "{what}: entry ({}, {}) = {got}, hand computation {want}",
            ij / m.n,
            ij % m.n
        );
    }
}

/// T3 on the right triangle (0, 0), (1, 0), (0, 1), plane stress: with
/// c = E / (1 - nu^2), g = (1 - nu) / 2 and the constant B rows
/// eps_xx = [-1, 0, 1, 0, 0, 0], eps_yy = [0, -1, 0, 0, 0, 1],
/// gamma_xy = [-1, -1, 0, 1, 1, 0], K = t A c (b1 b1^T + nu (b1 b2^T + b2 b1^T) +
/// b2 b2^T + g b3 b3^T) worked out entry by entry. Tolerance 1e-14 relative: a few
/// roundings of O(1) products.
#[test]
fn tri3_stiffness_matches_the_hand_computation_on_a_right_triangle() {
    let mat = steel(PlaneKind::PlaneStress);
    let (nu, g) = (mat.poisson, 0.5 * (1.0 - mat.poisson));
    let f = mat.thickness * 0.5 * mat.youngs_modulus / (1.0 - nu * nu);
    #[rustfmt::skip]
    let hand = [
        1.0 + g, nu + g,  -1.0, -g,   -g,  -nu,
        nu + g,  1.0 + g, -nu,  -g,   -g,  -1.0,
        -1.0,    -nu,     1.0,  0.0,  0.0, nu,
        -g,      -g,      0.0,  g,    g,   0.0,
        -g,      -g,      0.0,  g,    g,   0.0,
        -nu,     -1.0,    nu,   0.0,  0.0, 1.0,
    ]
    .map(|v| f * v);
    let k = tri3_stiffness(&mat, &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
    assert_matrix(&k, &hand, 1e-14, "T3 stiffness");
}

/// Q4 on a square of any size, plane stress: the closed form of Sigmund's 99-line
/// topology optimisation code (Struct. Multidisc. Optim. 21, 2001), nodes
/// counter-clockwise from the lower left, K = E t / (1 - nu^2) [k_p] with
/// k = [1/2 - nu/6, 1/8 + nu/8, -1/4 - nu/12, -1/8 + 3 nu/8, -1/4 + nu/12,
/// -1/8 - nu/8, nu/6, 1/8 - 3 nu/8]. 2x2 Gauss is exact on the rectangle; the
/// tolerance 1e-14 relative covers the roundings of the Gauss sums.
#[test]
fn quad4_stiffness_matches_the_closed_form_on_a_square() {
    let mat = steel(PlaneKind::PlaneStress);
    let nu = mat.poisson;
    let k = [
        0.5 - nu / 6.0,
        0.125 + nu / 8.0,
        -0.25 - nu / 12.0,
        -0.125 + 3.0 * nu / 8.0,
        -0.25 + nu / 12.0,
        -0.125 - nu / 8.0,
        nu / 6.0,
        0.125 - 3.0 * nu / 8.0,
    ];
    #[rustfmt::skip]
    let pattern = [
        0, 1, 2, 3, 4, 5, 6, 7,
        1, 0, 7, 6, 5, 4, 3, 2,
        2, 7, 0, 5, 6, 3, 4, 1,
        3, 6, 5, 0, 7, 2, 1, 4,
        4, 5, 6, 7, 0, 1, 2, 3,
        5, 4, 3, 2, 1, 0, 7, 6,
        6, 3, 4, 1, 2, 7, 0, 5,
        7, 2, 1, 4, 3, 6, 5, 0,
    ];
    let c = mat.youngs_modulus * mat.thickness / (1.0 - nu * nu);
    let hand = pattern.map(|p| c * k[p]);
    let h = 0.37;
    let square = [[0.0, 0.0], [h, 0.0], [h, h], [0.0, h]];
    let got = quad4_stiffness(&mat, &square).unwrap();
    assert_matrix(&got, &hand, 1e-14, "Q4 stiffness");
}
