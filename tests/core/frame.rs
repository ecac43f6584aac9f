//! Plane frame element: rigid-body modes, definiteness, nodally exact cantilever
//! statics, and beam natural frequencies against the Euler-Bernoulli solutions.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use pqcontact::fem::beam::{beam_mass, beam_stiffness, BeamSection};
use pqcontact::fem::element::{LocalMatrix, MassKind};

/// Steel-like rectangular section 50 x 20 mm (SI units).
const STEEL: BeamSection = BeamSection {
    youngs_modulus: 2.1e11,
    area: 1.0e-3,
    inertia: 0.05 * 0.02 * 0.02 * 0.02 / 12.0,
    density: 7850.0,
};

/// H-structure beams of docs/verification.md section 2 (in, lb, s).
const H_BEAM: BeamSection = BeamSection {
    youngs_modulus: 1.03e7,
    area: 0.015,
    inertia: 1.125e-6,
    density: 7.34e-4,
};

fn to_mat(m: &LocalMatrix) -> Mat<f64> {
    Mat::from_fn(m.n, m.n, |i, j| m.get(i, j))
}

fn max_abs(m: &LocalMatrix) -> f64 {
    m.values.iter().fold(0.0, |a, v| a.max(v.abs()))
}

/// `n` equal elements from the origin along the unit vector at `angle`, total `length`.
fn line_nodes(n: usize, length: f64, angle: f64) -> Vec<[f64; 2]> {
    let (s, c) = angle.sin_cos();
    (0..=n)
        .map(|k| {
            let x = length * k as f64 / n as f64;
            [x * c, x * s]
        })
        .collect()
}

/// Global dense K and M of a chain of frame elements joining consecutive nodes.
fn assemble(section: &BeamSection, nodes: &[[f64; 2]], kind: MassKind) -> (Mat<f64>, Mat<f64>) {
    let n = 3 * nodes.len();
    let (mut k, mut m) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
    for (e, pair) in nodes.windows(2).enumerate() {
        let ke = beam_stiffness(section, pair[0], pair[1]);
        let me = beam_mass(section, pair[0], pair[1], kind);
        for i in 0..6 {
            for j in 0..6 {
                k[(3 * e + i, 3 * e + j)] += ke.get(i, j);
                m[(3 * e + i, 3 * e + j)] += me.get(i, j);
            }
        }
    }
    (k, m)
}

/// The rows and columns `free` of `a`.
fn restrict(a: &Mat<f64>, free: &[usize]) -> Mat<f64> {
    Mat::from_fn(free.len(), free.len(), |i, j| a[(free[i], free[j])])
}

/// All dofs except those of the listed nodes.
fn free_dofs(n_nodes: usize, clamped: &[usize]) -> Vec<usize> {
    (0..3 * n_nodes)
        .filter(|d| !clamped.contains(&(d / 3)))
        .collect()
}

/// Relative errors as a list of percentages.
fn percent(errors: &[f64]) -> String {
    let items: Vec<String> = errors
        .iter()
        .map(|e| format!("{:+.5}%", 100.0 * e))
        .collect();
    items.join(", ")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn rigid_body_motions_give_zero_force() {
    let (p1, p2) = ([0.3, -1.2], [2.1, 0.7]);
    let k = beam_stiffness(&STEEL, p1, p2);
    // rotation about an arbitrary point q: u = theta x (p - q), theta = 1
    let q = [-0.4, 0.9];
    let rot = |p: [f64; 2]| [-(p[1] - q[1]), p[0] - q[0], 1.0];
    let (r1, r2) = (rot(p1), rot(p2));
    let modes = [
        [1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 1.0, 0.0],
        [r1[0], r1[1], r1[2], r2[0], r2[1], r2[2]],
    ];
    for mode in modes {
        let scale = max_abs(&k) * mode.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for i in 0..6 {
            let f: f64 = (0..6).map(|j| k.get(i, j) * mode[j]).sum();
            assert!(f.abs() <= 1e-12 * scale, "mode {mode:?}, row {i}: {f}");
        }
    }
}

#[test]
fn stiffness_is_symmetric_semidefinite_with_three_zero_eigenvalues() {
    for (p1, p2) in [([0.0, 0.0], [1.5, 0.0]), ([0.3, -1.2], [2.1, 0.7])] {
        let k = beam_stiffness(&STEEL, p1, p2);
        let scale = max_abs(&k);
        for i in 0..6 {
            for j in 0..6 {
                assert!((k.get(i, j) - k.get(j, i)).abs() <= 1e-14 * scale);
            }
        }
        let eig = to_mat(&k).self_adjoint_eigenvalues(Side::Lower).unwrap();
        // ascending: three rigid-body zeros (measured <= 2e-16 of the largest), then
        // three deformation modes, the smallest 3.3e-5 of the largest (bending against
        // axial, about I / (A L^2))
        for &lambda in &eig[..3] {
            assert!(lambda.abs() <= 1e-12 * eig[5], "{eig:?}");
        }
        for &lambda in &eig[3..] {
            assert!(lambda > 1e-6 * eig[5], "{eig:?}");
        }
    }
}

#[test]
fn mass_is_symmetric_positive_definite_and_keeps_total_mass() {
    let (p1, p2): ([f64; 2], [f64; 2]) = ([0.3, -1.2], [2.1, 0.7]);
    let length = (p2[0] - p1[0]).hypot(p2[1] - p1[1]);
    let total = STEEL.density * STEEL.area * length;
    for kind in [MassKind::Lumped, MassKind::Consistent] {
        let m = beam_mass(&STEEL, p1, p2, kind);
        let scale = max_abs(&m);
        for i in 0..6 {
            for j in 0..6 {
                assert!((m.get(i, j) - m.get(j, i)).abs() <= 1e-14 * scale);
                if kind == MassKind::Lumped && i != j {
                    assert_eq!(m.get(i, j), 0.0);
                }
            }
            if kind == MassKind::Lumped {
                assert!(m.get(i, i) > 0.0);
            }
        }
        assert!(
            to_mat(&m).llt(Side::Lower).is_ok(),
            "{kind:?} not positive definite"
        );
        // rigid translation in x and in y carries the element mass
        for d in 0..2 {
            let mass: f64 = [d, d + 3]
                .iter()
                .flat_map(|&i| [d, d + 3].map(|j| m.get(i, j)))
                .sum();
            assert!(rel(mass, total) < 1e-14, "{kind:?} direction {d}: {mass}");
        }
    }
}

#[test]
fn lumped_mass_is_hrz_and_rotation_free() {
    let (p1, p2): ([f64; 2], [f64; 2]) = ([0.3, -1.2], [2.1, 0.7]);
    let length = (p2[0] - p1[0]).hypot(p2[1] - p1[1]);
    let m = STEEL.density * STEEL.area * length;
    let lumped = beam_mass(&STEEL, p1, p2, MassKind::Lumped);
    let along_x = beam_mass(&STEEL, [0.0, 0.0], [length, 0.0], MassKind::Lumped);
    for i in 0..6 {
        let expected = if i % 3 == 2 {
            m * length * length / 78.0
        } else {
            m / 2.0
        };
        assert!(rel(lumped.get(i, i), expected) < 1e-14);
        assert!(rel(lumped.get(i, i), along_x.get(i, i)) < 1e-14);
    }
}

/// Tip displacement (3 dofs) of the chain on `nodes`, clamped at the first node, under
/// the tip force and moment `load` (global axes).
fn cantilever_tip(nodes: &[[f64; 2]], load: [f64; 3]) -> [f64; 3] {
    let (k, _mass) = assemble(&STEEL, nodes, MassKind::Lumped);
    let free = free_dofs(nodes.len(), &[0]);
    let kf = restrict(&k, &free);
    let nf = free.len();
    let mut f = Mat::<f64>::zeros(nf, 1);
    for d in 0..3 {
        f[(nf - 3 + d, 0)] = load[d];
    }
    let u = kf.llt(Side::Lower).unwrap().solve(&f);
    [u[(nf - 3, 0)], u[(nf - 2, 0)], u[(nf - 1, 0)]]
}

#[test]
fn cantilever_statics_are_nodally_exact() {
    // Cubic Hermite bending and linear axial fields hold the exact solutions, so only
    // rounding is left. Measured worst: 1.5e-11 (deflection), 1.4e-11 (rotation),
    // 3.4e-11 (spurious bending under axial load) at 30 degrees, 10 elements: rounding
    // of the axial entries, about EA h^2 / EI = 1.2e3 times larger than the bending
    // ones in the rotated matrices, leaks into bending.
    let (length, p) = (2.0, 1.0e3);
    let ei = STEEL.youngs_modulus * STEEL.inertia;
    let ea = STEEL.youngs_modulus * STEEL.area;
    for angle in [0.0, 30f64.to_radians()] {
        for n in [1, 4, 10] {
            let nodes = line_nodes(n, length, angle);
            let (s, c) = angle.sin_cos();
            // transverse tip load: deflection along (-s, c), rotation, no stretch
            let u = cantilever_tip(&nodes, [-s * p, c * p, 0.0]);
            let (axial, transverse) = (c * u[0] + s * u[1], -s * u[0] + c * u[1]);
            let delta = p * length.powi(3) / (3.0 * ei);
            assert!(rel(transverse, delta) < 1e-10, "{angle} {n}: {transverse}");
            assert!(rel(u[2], p * length.powi(2) / (2.0 * ei)) < 1e-10);
            assert!(axial.abs() < 1e-10 * delta);
            // axial tip load: PL/EA along the axis, nothing else
            let u = cantilever_tip(&nodes, [c * p, s * p, 0.0]);
            let (axial, transverse) = (c * u[0] + s * u[1], -s * u[0] + c * u[1]);
            let stretch = p * length / ea;
            assert!(rel(axial, stretch) < 1e-10, "{angle} {n}: {axial}");
            assert!(transverse.abs() < 1e-10 * stretch && u[2].abs() < 1e-10 * stretch / length);
        }
    }
}

/// Natural angular frequencies of K x = omega^2 M x, ascending, each with the share
/// of its nodal translations that lies along the beam axis `(c, s)`.
fn modes(k: &Mat<f64>, m: &Mat<f64>, free: &[usize], c: f64, s: f64) -> Vec<(f64, f64)> {
    let (kf, mf) = (restrict(k, free), restrict(m, free));
    let llt = mf.llt(Side::Lower).unwrap();
    let l = llt.L();
    // A = L^-1 K L^-T, symmetric
    let mut x = kf.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    let a = Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let eig = a.self_adjoint_eigen(Side::Lower).unwrap();
    // mode shapes phi = L^-T y
    let mut phi = eig.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(phi.as_mut());
    (0..free.len())
        .map(|col| {
            let (mut along, mut across) = (0.0, 0.0);
            let value = |dof: usize| {
                free.iter()
                    .position(|&f| f == dof)
                    .map_or(0.0, |r| phi[(r, col)])
            };
            for node in 0..k.nrows() / 3 {
                let (ux, uy) = (value(3 * node), value(3 * node + 1));
                along += (c * ux + s * uy).powi(2);
                across += (-s * ux + c * uy).powi(2);
            }
            (eig.S()[col].sqrt(), along / (along + across))
        })
        .collect()
}

/// The first five bending frequencies (rad/s) of a beam of `n` elements at `angle`,
/// clamped at node 0 and, if `clamped_clamped`, at the last node, and the number of
/// axial modes below the fifth. Axial modes (more than half of their squared nodal
/// translations along the axis) are skipped.
fn bending_frequencies(
    section: &BeamSection,
    length: f64,
    n: usize,
    angle: f64,
    clamped_clamped: bool,
    kind: MassKind,
) -> (Vec<f64>, usize) {
    let nodes = line_nodes(n, length, angle);
    let (k, m) = assemble(section, &nodes, kind);
    let clamped: &[usize] = if clamped_clamped { &[0, n] } else { &[0] };
    let (s, c) = angle.sin_cos();
    let all = modes(&k, &m, &free_dofs(n + 1, clamped), c, s);
    // a straight beam's axial and bending modes decouple: each mode is one or the other
    assert!(all.iter().all(|(_, a)| *a < 1e-9 || *a > 1.0 - 1e-9));
    let mut bending = Vec::new();
    let mut axial = 0;
    for &(omega, along) in &all {
        if bending.len() == 5 {
            break;
        }
        if along < 0.5 {
            bending.push(omega);
        } else {
            axial += 1;
        }
    }
    (bending, axial)
}

const CLAMPED_CLAMPED: [f64; 5] = [4.730041, 7.853205, 10.995608, 14.137165, 17.278760];
const CANTILEVER: [f64; 5] = [1.875104, 4.694091, 7.854757, 10.995541, 14.137168];

/// omega_i = (beta_i L)^2 sqrt(EI / (rho A L^4)) of the first five bending modes.
fn analytic(section: &BeamSection, length: f64, clamped_clamped: bool) -> [f64; 5] {
    let beta_l = if clamped_clamped {
        CLAMPED_CLAMPED
    } else {
        CANTILEVER
    };
    let scale = (section.youngs_modulus * section.inertia
        / (section.density * section.area * length.powi(4)))
    .sqrt();
    beta_l.map(|bl| bl * bl * scale)
}

/// Relative errors of the first five bending frequencies of a 0.5 m steel beam at 30
/// degrees (L/r = 87: the first axial mode lies between bending modes 4 and 5, so
/// the mode filter is needed and checked).
fn frequency_errors(n: usize, clamped_clamped: bool, kind: MassKind) -> Vec<f64> {
    let length = 0.5;
    let angle = 30f64.to_radians();
    let (omega, axial) = bending_frequencies(&STEEL, length, n, angle, clamped_clamped, kind);
    assert_eq!(axial, 1, "one axial mode below the fifth bending mode");
    let exact = analytic(&STEEL, length, clamped_clamped);
    omega.iter().zip(exact).map(|(w, x)| (w - x) / x).collect()
}

#[test]
fn consistent_mass_bending_frequencies_within_0_1_percent() {
    // Measured (%), modes 1-5:
    //   clamped-clamped 20 el: +0.0002 +0.0016 +0.0063 +0.0171 +0.0380
    //                   40 el: +0.0000 +0.0001 +0.0004 +0.0011 +0.0024
    //   cantilever      20 el: +0.0000 +0.0002 +0.0017 +0.0062 +0.0170
    //                   40 el: +0.0000 +0.0000 +0.0001 +0.0004 +0.0011
    for clamped_clamped in [true, false] {
        let e20 = frequency_errors(20, clamped_clamped, MassKind::Consistent);
        let e40 = frequency_errors(40, clamped_clamped, MassKind::Consistent);
        println!(
            "consistent, clamped-clamped {clamped_clamped}: 20 el {}; 40 el {}",
            percent(&e20),
            percent(&e40)
        );
        for (i, (a, b)) in e20.iter().zip(&e40).enumerate() {
            // Rayleigh-Ritz: upper bounds, less the 1e-7 rounding of the tabulated beta L
            assert!(*a > -1e-6 && *b > -1e-6, "mode {i}: {a} {b}");
            assert!(*a < 1e-3 && *b < 1e-3, "mode {i}: {a} {b}");
        }
        // O(h^4) convergence (ratio 16), seen where the error is far above the rounding
        assert!(e20[4] / e40[4] > 12.0, "{} {}", e20[4], e40[4]);
    }
}

#[test]
fn lumped_mass_bending_frequencies_are_low_and_converge_at_second_order() {
    // Measured (%), modes 1-5 (HRZ rotary inertia m L^2 / 78):
    //   clamped-clamped 20 el: -0.040 -0.149 -0.322 -0.565 -0.880
    //                   40 el: -0.010 -0.037 -0.080 -0.138 -0.213
    //   cantilever      20 el: -0.129 -0.499 -0.892 -1.354 -1.872
    //                   40 el: -0.032 -0.125 -0.225 -0.342 -0.475
    // So lumped mass misses 0.1% at 20 elements in every mode but clamped-clamped mode 1.
    for clamped_clamped in [true, false] {
        let e20 = frequency_errors(20, clamped_clamped, MassKind::Lumped);
        let e40 = frequency_errors(40, clamped_clamped, MassKind::Lumped);
        println!(
            "lumped, clamped-clamped {clamped_clamped}: 20 el {}; 40 el {}",
            percent(&e20),
            percent(&e40)
        );
        for (i, (a, b)) in e20.iter().zip(&e40).enumerate() {
            assert!(*a < 0.0 && *b < 0.0, "mode {i}: {a} {b}");
            assert!(a.abs() < 0.02 && b.abs() < 0.005, "mode {i}: {a} {b}");
            // O(h^2): ratio 4, within 10%
            assert!((a / b - 4.0).abs() < 0.4, "mode {i}: {a} {b}");
        }
    }
}

#[test]
fn h_structure_beam_frequencies() {
    // docs/verification.md section 2, read as a clamped-clamped beam of L = 3.95 in:
    // measured f1 = 234.13 Hz, f2 = 645.40 Hz (Table 2's beam pair: 240.2, 629.7 Hz).
    let length = 3.95;
    let (omega, axial) = bending_frequencies(&H_BEAM, length, 20, 0.0, true, MassKind::Consistent);
    assert_eq!(axial, 0);
    let exact = analytic(&H_BEAM, length, true);
    let hz = |w: f64| w / std::f64::consts::TAU;
    println!(
        "H beam, L = {length} in: f1 = {:.2} Hz (exact {:.2}), f2 = {:.2} Hz (exact {:.2})",
        hz(omega[0]),
        hz(exact[0]),
        hz(omega[1]),
        hz(exact[1])
    );
    for i in 0..2 {
        assert!(rel(omega[i], exact[i]) < 1e-3);
    }
    assert!((hz(omega[0]) - 234.1).abs() < 0.1 && (hz(omega[1]) - 645.4).abs() < 0.1);
}

/// The global stiffness of a frame element at 30 degrees against its closed form
/// (with a = EA/L, b = 12 EI/L^3, d = 6 EI/L^2, e = 4 EI/L, f = 2 EI/L and the
/// direction cosines c, s): the textbook expansion of T^T k T entry by entry.
/// Tolerance 1e-13 relative: EA/L and 12 EI/L^3 differ by 1e4 here, so the
/// rounding of the large terms is what is left in the small ones.
#[test]
fn stiffness_matches_the_closed_form_of_an_inclined_element() {
    let (l, angle) = (1.7, 30f64.to_radians());
    let (c, s) = (angle.cos(), angle.sin());
    let k = beam_stiffness(&STEEL, [0.3, -0.2], [0.3 + l * c, -0.2 + l * s]);
    let (e, i) = (STEEL.youngs_modulus, STEEL.inertia);
    let a = e * STEEL.area / l;
    let (b, d, ee, f) = (
        12.0 * e * i / l.powi(3),
        6.0 * e * i / l.powi(2),
        4.0 * e * i / l,
        2.0 * e * i / l,
    );
    let (xx, xy, yy) = (
        a * c * c + b * s * s,
        (a - b) * c * s,
        a * s * s + b * c * c,
    );
    #[rustfmt::skip]
    let hand = [
        xx,     xy,     -d * s, -xx,    -xy,    -d * s,
        xy,     yy,     d * c,  -xy,    -yy,    d * c,
        -d * s, d * c,  ee,     d * s,  -d * c, f,
        -xx,    -xy,    d * s,  xx,     xy,     d * s,
        -xy,    -yy,    -d * c, xy,     yy,     -d * c,
        -d * s, d * c,  f,      d * s,  -d * c, ee,
    ];
    let scale = hand.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (ij, (got, want)) in k.values.iter().zip(&hand).enumerate() {
        assert!(
            (got - want).abs() <= 1e-13 * scale,
            "entry ({}, {}) = {got}, closed form {want}",
            ij / 6,
            ij % 6
        );
    }
}
