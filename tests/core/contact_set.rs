//! The contact set (docs/method.md sections 1, 2 and 4): offsets of a mixed set of
//! frictional and frictionless contacts in B and in lambda, the assembled B, A, G,
//! delta_hat and covering vector, and the unpacking of an LCP solution. Every value
//! here is exact in floating point (sums and products of 0, 1, 0.5, 0.1, 0.2 with
//! no rounding), so equality is asserted.

use crate::scene;
use pqcontact::contact::step_lcp::Slot;
use pqcontact::contact::ContactState;
use pqcontact::fem::model::Model;
use pqcontact::lcp::{CoveringVector, Lemke};

/// Point masses "a" at (0, 0.1) and "b" at (1, 0.2) above the floor y = 0: "a" with
/// Coulomb friction mu = 0.5, "b" frictionless.
fn two_contacts() -> Model {
    scene(
        r#"
        dimension = 2
        [time]
        dt = 0.01
        t_end = 0.01
        [[nodes]]
        name = "a"
        x = 0.0
        y = 0.1
        [[nodes]]
        name = "b"
        x = 1.0
        y = 0.2
        [[point_masses]]
        node = "a"
        mass = 1.0
        [[point_masses]]
        node = "b"
        mass = 1.0
        [[rigid_surfaces]]
        name = "floor"
        points = [[-100.0, 0.0], [100.0, 0.0]]
        [[rigid_contacts]]
        name = "rough"
        surface = "floor"
        nodes = ["a"]
        friction = 0.5
        [[rigid_contacts]]
        name = "smooth"
        surface = "floor"
        nodes = ["b"]
        friction = 0.0
        "#,
    )
    .model
}

/// The frictional contact takes rows 0..2 (tangent, normal) and multipliers 0..3,
/// the frictionless one row 2 and multiplier 3; a subset is laid out on its own.
#[test]
fn offsets_follow_each_contacts_law() {
    let model = two_contacts();
    let set = &model.contacts;
    assert_eq!((set.len(), set.n_rows(), set.n_multipliers()), (2, 3, 4));
    assert_eq!(
        set.slots(),
        [
            Slot {
                contact: 0,
                rows: 0..2,
                multipliers: 0..3
            },
            Slot {
                contact: 1,
                rows: 2..3,
                multipliers: 3..4
            }
        ]
    );
    assert_eq!((set.slot(0).tangent(), set.slot(0).normal()), (Some(0), 1));
    assert_eq!((set.slot(1).tangent(), set.slot(1).normal()), (None, 2));
    let alone: Vec<Slot> = set.layout([1]).collect();
    assert_eq!(
        alone,
        [Slot {
            contact: 1,
            rows: 0..1,
            multipliers: 0..1
        }]
    );
    assert_eq!(set.select_rows(&[10, 11, 12], &[1]), [12]);
    assert_eq!(set.select_rows(&[10, 11, 12], &[0]), [10, 11]);
}

/// B at u = 0: the floor's tau = (1, 0) and n = (0, 1) on each node's dofs; the gaps
/// 0.1 and 0.2 are delta_hat's normal entries for the fixed floor, the tangent entry
/// -tau . dd = 0.
#[test]
fn rows_frames_and_delta_hat_of_the_set() {
    let model = two_contacts();
    let set = &model.contacts;
    let u = vec![0.0; model.n_dofs()];
    let (rows, frames) = set.rows_at(&model.nodes, &model.dofs, &u, 0.0);
    let dof = |node: &str, c: usize| {
        let n = model.node_index(node).unwrap();
        model.dofs.dof(n, c).unwrap()
    };
    assert_eq!(
        rows,
        [
            vec![(dof("a", 0), 1.0)],
            vec![(dof("a", 1), 1.0)],
            vec![(dof("b", 1), 1.0)]
        ]
    );
    assert_eq!(frames.iter().map(|f| f.gap).collect::<Vec<_>>(), [0.1, 0.2]);
    assert_eq!(set.delta_hat(&frames, 0.0, 0.01), [0.0, 0.1, 0.2]);
}

/// A and G are block diagonal with the Coulomb blocks [[1, mu], [-1, mu], [0, 1]]
/// and [[1, 0], [-1, 0], [0, 1]] and the frictionless [1]; the covering vector is
/// (1 + mu, 1 + mu, 1, 1), and stays all ones without a frictional contact.
#[test]
fn law_matrices_and_covering_vector() {
    let model = two_contacts();
    let set = &model.contacts;
    let (a, g) = set.all_law_matrices();
    let dense = |m: faer::MatRef<'_, f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
            .collect()
    };
    assert_eq!(
        dense(a.as_ref()),
        [
            [1.0, 0.5, 0.0],
            [-1.0, 0.5, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0]
        ]
    );
    assert_eq!(
        dense(g.as_ref()),
        [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0]
        ]
    );
    let (a1, g1) = set.law_matrices(&[1]);
    assert_eq!(
        (dense(a1.as_ref()), dense(g1.as_ref())),
        (vec![vec![1.0]], vec![vec![1.0]])
    );
    assert_eq!(
        set.with_all_covering(Lemke::default()).covering,
        CoveringVector::Custom(vec![1.5, 1.5, 1.0, 1.0])
    );
    assert_eq!(
        set.with_covering(Lemke::default(), &[1]).covering,
        CoveringVector::Ones
    );
}

/// An LCP solution unpacks into records: p_tau and p_n from the rows, the slip
/// lambda_1 - lambda_2, slip where it exceeds the tolerance and open where
/// lambda_3 does; the records give back p row by row.
#[test]
fn records_unpack_the_lcp_solution() {
    let model = two_contacts();
    let set = &model.contacts;
    let p = [0.3, -2.0, 0.0];
    let lambda = [0.0, 0.2, 0.0, 0.5];
    let records = set.records(&[0, 1], &p, &lambda, 1e-12);
    let summary: Vec<_> = records
        .iter()
        .map(|r| (r.tangential_force, r.normal_force, r.slip, r.state))
        .collect();
    assert_eq!(
        summary,
        [
            (0.3, -2.0, -0.2, ContactState::Slip),
            (0.0, 0.0, 0.0, ContactState::Open)
        ]
    );
    let mut forces = vec![f64::NAN];
    set.row_forces_into(&records, &mut forces);
    assert_eq!(forces, p);
    assert_eq!(set.carrying(&p), [true, false]);
    let closed = set.records(&[1], &[-1.0], &[0.0], 1e-12);
    assert_eq!(
        (closed[0].normal_force, closed[0].state),
        (-1.0, ContactState::Closed)
    );
}
