//! Element (local) matrices: bars, springs, dashpots. Global assembly is in
//! [`crate::fem::assembly`]; elements know nothing of dof numbers.
//!
//! Local dof order for a two-node element in `dim` dimensions:
//! `[u1_x, (u1_y), u2_x, (u2_y)]`.

use serde::Deserialize;

/// Dense square local matrix, row-major, of size `n x n`.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalMatrix {
    pub n: usize,
    pub values: Vec<f64>,
}

impl LocalMatrix {
    pub fn zeros(n: usize) -> Self {
        Self {
            n,
            values: vec![0.0; n * n],
        }
    }

    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[i * self.n + j]
    }

    /// The matrix times `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            n: self.n,
            values: self.values.iter().map(|v| v * factor).collect(),
        }
    }

    fn add(&mut self, i: usize, j: usize, v: f64) {
        self.values[i * self.n + j] += v;
    }
}

impl<const N: usize> From<nalgebra::SMatrix<f64, N, N>> for LocalMatrix {
    fn from(m: nalgebra::SMatrix<f64, N, N>) -> Self {
        Self {
            n: N,
            values: (0..N * N).map(|ij| m[(ij / N, ij % N)]).collect(),
        }
    }
}

/// How element mass is distributed to the nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassKind {
    /// Row-sum lumped: half the element mass at each node.
    #[default]
    Lumped,
    /// Consistent: (m/6) [[2, 1], [1, 2]] per direction.
    Consistent,
}

/// Stiffness of an axial link of stiffness `k` along the unit vector `e`
/// (a bar with k = EA/L, a spring, or a dashpot with k = c):
/// `k [[e e^T, -e e^T], [-e e^T, e e^T]]`.
pub(crate) fn axial_link(k: f64, e: &[f64]) -> LocalMatrix {
    let dim = e.len();
    let mut out = LocalMatrix::zeros(2 * dim);
    for a in 0..2 {
        for b in 0..2 {
            let sign = if a == b { 1.0 } else { -1.0 };
            for i in 0..dim {
                for j in 0..dim {
                    out.add(a * dim + i, b * dim + j, sign * k * e[i] * e[j]);
                }
            }
        }
    }
    out
}

/// Mass matrix of a two-node bar of total mass `m` (= rho A L) in `dim` directions.
///
/// With `massless_node = Some(i)` the mass is redistributed away from local node `i`
/// (the contact node) onto the other one, keeping the element's total mass: the
/// mass-redistribution remedy for contact chatter (Khenous, Laborde, Renard 2008;
/// docs/method.md section 5.6). Node `i`'s rows and columns are then zero.
pub fn bar_mass(m: f64, dim: usize, kind: MassKind, massless_node: Option<usize>) -> LocalMatrix {
    let mut out = LocalMatrix::zeros(2 * dim);
    let nodal = match (massless_node, kind) {
        (Some(0), _) => [[0.0, 0.0], [0.0, m]],
        (Some(_), _) => [[m, 0.0], [0.0, 0.0]],
        (None, MassKind::Lumped) => [[m / 2.0, 0.0], [0.0, m / 2.0]],
        (None, MassKind::Consistent) => [[m / 3.0, m / 6.0], [m / 6.0, m / 3.0]],
    };
    for (a, row) in nodal.iter().enumerate() {
        for (b, &v) in row.iter().enumerate() {
            for i in 0..dim {
                out.add(a * dim + i, b * dim + i, v);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axial_link_has_rigid_body_null_space() {
        let e = [0.6, 0.8];
        let k = axial_link(5.0, &e);
        // translation in x, and motion perpendicular to the link, store no energy
        for mode in [[1.0, 0.0, 1.0, 0.0], [0.8, -0.6, -0.8, 0.6]] {
            for i in 0..4 {
                let f: f64 = (0..4).map(|j| k.get(i, j) * mode[j]).sum();
                assert!(f.abs() < 1e-14, "row {i}: {f}");
            }
        }
        // stretching along e by 1 takes force 5
        let stretch = [0.0, 0.0, 0.6, 0.8];
        let f: f64 = (0..4).map(|j| k.get(2, j) * stretch[j]).sum::<f64>() * 0.6
            + (0..4).map(|j| k.get(3, j) * stretch[j]).sum::<f64>() * 0.8;
        assert!((f - 5.0).abs() < 1e-14);
    }

    #[test]
    fn bar_mass_keeps_total_mass() {
        for kind in [MassKind::Lumped, MassKind::Consistent] {
            for massless in [None, Some(0), Some(1)] {
                let m = bar_mass(3.0, 1, kind, massless);
                let total: f64 = m.values.iter().sum();
                assert!((total - 3.0).abs() < 1e-15);
                if let Some(i) = massless {
                    assert_eq!(m.get(i, i), 0.0);
                }
            }
        }
    }
}
