//! The contacts of a model as one set (docs/method.md sections 1, 2 and 4): the
//! contacts, each with its [`Law`], the surfaces they refer to, and where each
//! contact's rows sit in B (tangent first with friction, then normal) and its
//! multipliers in lambda ([`Slot`]). It builds the frames, the assembled B, A, G and
//! delta_hat of the step's LCP, the candidate dofs of the condensation, Lemke's
//! covering vector and the laws' shapes of [`crate::contact::step_lcp::ContactLcp`],
//! and unpacks an LCP solution into per-contact [`ContactRecord`]s (and records back
//! into the forces per row), for all its contacts or for a subset (an active or
//! closed set), each an LCP of those contacts alone in the set's order.
//!
//! The model holds it as `Model::contacts`, and every method reads its contacts
//! through it: the Newmark step (`crate::time`: the operators, the step's LCP, the
//! initial resting forces), central differences, Moreau-Jean and the static contact
//! solve. It needs only the dofs and the nodes' positions (`crate::fem::dofs`), not
//! the model.

use crate::contact::closest::Placed;
use crate::contact::step_lcp::{lay_out, Slot};
use crate::contact::{Contact, ContactState, Counterpart, Frame, Law, SparseRow, Surfaces};
use crate::fem::dofs::{DofMap, Node};
use crate::lcp::{CoveringVector, Lemke};
use faer::Mat;
use std::ops::Deref;

/// One contact after a step: its part of the set's LCP solution ([`ContactSet::records`])
/// and its gap in the updated configuration.
#[derive(Debug, Clone, Copy)]
pub struct ContactRecord {
    /// p_n, negative in compression (docs/method.md section 1).
    pub normal_force: f64,
    /// p_tau (zero for frictionless contacts).
    pub tangential_force: f64,
    /// Gap n . (x2 - x1) from the updated displacements; negative is penetration.
    pub gap: f64,
    /// Slip increment lambda_1 - lambda_2 over the step.
    pub slip: f64,
    pub state: ContactState,
}

/// A model's contacts with their surfaces and their offsets in B and in lambda.
#[derive(Debug, Clone, Default)]
pub struct ContactSet {
    contacts: Vec<Contact>,
    surfaces: Surfaces,
    /// Per contact, its rows of B and its multipliers in the LCP of every contact.
    slots: Vec<Slot>,
}

impl Deref for ContactSet {
    type Target = [Contact];

    fn deref(&self) -> &[Contact] {
        &self.contacts
    }
}

impl<'a> IntoIterator for &'a ContactSet {
    type Item = &'a Contact;
    type IntoIter = std::slice::Iter<'a, Contact>;

    fn into_iter(self) -> Self::IntoIter {
        self.contacts.iter()
    }
}

impl ContactSet {
    /// The set of `contacts` on `surfaces` (each counterpart's surface index must
    /// be in `surfaces`).
    pub fn new(contacts: Vec<Contact>, surfaces: Surfaces) -> Self {
        let mut set = Self {
            contacts,
            surfaces,
            slots: Vec::new(),
        };
        set.slots = set.layout(0..set.contacts.len()).collect();
        set
    }

    pub fn surfaces(&self) -> &Surfaces {
        &self.surfaces
    }

    /// Contact `k`'s law.
    pub fn law(&self, k: usize) -> Law {
        self.contacts[k].law
    }

    /// Contact `k`'s rows and multipliers in the LCP of every contact.
    pub fn slot(&self, k: usize) -> &Slot {
        &self.slots[k]
    }

    /// Every contact's [`Slot`] in order.
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// Rows of B of every contact.
    pub fn n_rows(&self) -> usize {
        self.slots.last().map_or(0, |s| s.rows.end)
    }

    /// Multipliers of the LCP of every contact.
    pub fn n_multipliers(&self) -> usize {
        self.slots.last().map_or(0, |s| s.multipliers.end)
    }

    /// The contacts `which` (indices into the set, in order) with their rows and
    /// multipliers in the LCP of those contacts alone: the walk of the offsets
    /// shared with [`crate::contact::step_lcp::ContactLcp::solve`].
    pub fn layout<'a, I>(&'a self, which: I) -> impl Iterator<Item = Slot> + 'a
    where
        I: IntoIterator<Item = usize>,
        I::IntoIter: 'a,
    {
        lay_out(which.into_iter().map(|k| {
            let law = self.contacts[k].law;
            (k, law.n_rows(), law.multipliers())
        }))
    }

    /// Every translational dof of every node a contact involves (body 1's surface
    /// nodes included): the candidates of the condensation (docs/method.md
    /// section 4), since frames and pairings may turn from step to step.
    /// A rigid body's point adds its body's rotation dof.
    pub(crate) fn candidate_dofs(&self, dofs: &DofMap) -> Vec<usize> {
        let translations = self
            .contacts
            .iter()
            .flat_map(|c| c.nodes(&self.surfaces.deformable))
            .flat_map(|nd| dofs.node_dofs(nd).iter().flatten().copied());
        let rotations = (self.contacts.iter()).flat_map(|c| {
            let master = match c.counterpart {
                Counterpart::Body { node, .. } => Some(node),
                _ => None,
            };
            (c.point
                .is_rigid()
                .then_some(c.node)
                .into_iter()
                .chain(master))
            .filter_map(move |node| dofs.dof(node, dofs.dim()))
        });
        translations.chain(rotations).collect()
    }

    /// Contact `c`'s frame in the configuration `u` at time `t`, as [`Self::frames`]
    /// gives it, every rigid surface placed for this one frame: the frames of many
    /// contacts at one t pair against surfaces placed once ([`Self::frames`]).
    pub fn frame(&self, c: &Contact, nodes: &[Node], dofs: &DofMap, u: &[f64], t: f64) -> Frame {
        let mut placed = Vec::new();
        self.surfaces.place_into(t, &mut placed);
        c.frame_in(&self.surfaces, &placed, nodes, dofs, u)
    }

    /// The frame of every contact in the configuration `u` (over `dofs`, the nodes
    /// at their reference positions `nodes`) at time `t`.
    pub fn frames(&self, nodes: &[Node], dofs: &DofMap, u: &[f64], t: f64) -> Vec<Frame> {
        let mut frames = Vec::with_capacity(self.len());
        self.frames_into(nodes, dofs, u, t, &mut frames, &mut Vec::new());
        frames
    }

    /// [`Self::frames`] written into `frames` (its previous entries dropped), each
    /// rigid surface placed once at t for all its contacts, into `placed`
    /// ([`Surfaces::place_into`]): no allocation but of body 1's shape functions
    /// ([`Frame::master`], none for a rigid surface).
    pub(crate) fn frames_into(
        &self,
        nodes: &[Node],
        dofs: &DofMap,
        u: &[f64],
        t: f64,
        frames: &mut Vec<Frame>,
        placed: &mut Vec<Placed>,
    ) {
        self.surfaces.place_into(t, placed);
        frames.clear();
        frames.extend(
            (self.contacts.iter()).map(|c| c.frame_in(&self.surfaces, placed, nodes, dofs, u)),
        );
    }

    /// B: every contact's rows in its frame (docs/method.md section 1), in LCP order.
    pub fn rows(&self, dofs: &DofMap, frames: &[Frame]) -> Vec<SparseRow> {
        let mut rows = Vec::with_capacity(2 * frames.len());
        for (c, f) in self.contacts.iter().zip(frames) {
            let b = c.rows(dofs, f);
            rows.extend(b.tangent);
            rows.push(b.normal);
        }
        rows
    }

    /// B and the frames in the configuration `u` at time `t` ([`Self::frames`],
    /// [`Self::rows`]).
    pub fn rows_at(
        &self,
        nodes: &[Node],
        dofs: &DofMap,
        u: &[f64],
        t: f64,
    ) -> (Vec<SparseRow>, Vec<Frame>) {
        let frames = self.frames(nodes, dofs, u, t);
        (self.rows(dofs, &frames), frames)
    }

    /// delta_hat over every row of B for the step (t0, t1) from the `frames` at t0
    /// (docs/method.md section 5, [`Contact::delta_hat`]).
    pub fn delta_hat(&self, frames: &[Frame], t0: f64, t1: f64) -> Vec<f64> {
        let mut delta_hat = Vec::with_capacity(self.n_rows());
        self.delta_hat_into(frames, t0, t1, &mut Vec::new(), &mut delta_hat);
        delta_hat
    }

    /// [`Self::delta_hat`] written into `delta_hat` (its previous entries dropped),
    /// each rigid surface's increment d(t1) - d(t0) evaluated once for all its
    /// contacts, into `motions` ([`Surfaces::motions_into`]).
    pub(crate) fn delta_hat_into(
        &self,
        frames: &[Frame],
        t0: f64,
        t1: f64,
        motions: &mut Vec<[f64; 2]>,
        delta_hat: &mut Vec<f64>,
    ) {
        self.surfaces.motions_into(t0, t1, motions);
        delta_hat.clear();
        for (c, f) in self.contacts.iter().zip(frames) {
            delta_hat.extend(c.delta_hat(f, c.motion_in(motions)));
        }
    }

    /// The entries of `per_row` (one per row of B: rows, forces, strains) of the
    /// contacts `which`, in order: the rows of their LCP.
    pub fn select_rows<T: Clone>(&self, per_row: &[T], which: &[usize]) -> Vec<T> {
        (which.iter())
            .flat_map(|&k| per_row[self.slots[k].rows.clone()].iter().cloned())
            .collect()
    }

    /// A and G of the LCP of the contacts `which`, block diagonal
    /// (n_lambda x n_rows, docs/method.md section 2).
    pub fn law_matrices(&self, which: &[usize]) -> (Mat<f64>, Mat<f64>) {
        let slots: Vec<Slot> = self.layout(which.iter().copied()).collect();
        let (nl, nr) = slots
            .last()
            .map_or((0, 0), |s| (s.multipliers.end, s.rows.end));
        let (mut a, mut g) = (Mat::zeros(nl, nr), Mat::zeros(nl, nr));
        for s in &slots {
            let (a_k, g_k) = self.law(s.contact).blocks();
            for (out, block) in [(&mut a, a_k), (&mut g, g_k)] {
                for (i, row) in block.iter().enumerate() {
                    for (j, &v) in row.iter().enumerate() {
                        out[(s.multipliers.start + i, s.rows.start + j)] = v;
                    }
                }
            }
        }
        (a, g)
    }

    /// A and G of the LCP of every contact.
    pub fn all_law_matrices(&self) -> (Mat<f64>, Mat<f64>) {
        self.law_matrices(&(0..self.len()).collect::<Vec<_>>())
    }

    /// `lemke` with the friction covering vector of the LCP of the contacts `which`
    /// ([`Law::covering`]) in place of all ones, if any of them has friction; any
    /// other covering vector is kept.
    pub fn with_covering(&self, mut lemke: Lemke, which: &[usize]) -> Lemke {
        if lemke.covering == CoveringVector::Ones
            && which.iter().any(|&k| self.law(k).is_frictional())
        {
            let d = which.iter().flat_map(|&k| self.law(k).covering()).collect();
            lemke.covering = CoveringVector::Custom(d);
        }
        lemke
    }

    /// [`Self::with_covering`] for the LCP of every contact.
    pub fn with_all_covering(&self, lemke: Lemke) -> Lemke {
        self.with_covering(lemke, &(0..self.len()).collect::<Vec<_>>())
    }

    /// Every contact's law, for [`crate::contact::step_lcp::ContactLcp`].
    pub fn laws(&self) -> Vec<Law> {
        self.contacts.iter().map(|c| c.law).collect()
    }

    /// Which contacts carry force in `p` (one entry per row of B): any nonzero row.
    pub fn carrying(&self, p: &[f64]) -> Vec<bool> {
        let mut carrying = Vec::with_capacity(self.len());
        self.carrying_into(p, &mut carrying);
        carrying
    }

    /// [`Self::carrying`] written into `carrying` (its previous entries dropped).
    pub(crate) fn carrying_into(&self, p: &[f64], carrying: &mut Vec<bool>) {
        carrying.clear();
        carrying.extend((self.slots.iter()).map(|s| p[s.rows.clone()].iter().any(|&x| x != 0.0)));
    }

    /// The records of the contacts `which` from the solution of their LCP: the forces
    /// p per row, the multipliers lambda, the state from lambda within `gap_tol`
    /// ([`Law::state`]); the gap is left 0 for the caller's updated configuration.
    pub fn records(
        &self,
        which: &[usize],
        p: &[f64],
        lambda: &[f64],
        gap_tol: f64,
    ) -> Vec<ContactRecord> {
        self.records_of(self.layout(which.iter().copied()), p, lambda, gap_tol)
    }

    /// [`Self::records`] of every contact from the solution of the LCP of every
    /// contact (docs/method.md section 2, meaning of the unknowns).
    pub(crate) fn all_records(
        &self,
        p: &[f64],
        lambda: &[f64],
        gap_tol: f64,
    ) -> Vec<ContactRecord> {
        self.records_of(self.slots.iter().cloned(), p, lambda, gap_tol)
    }

    /// The records of the contacts at `slots` in an LCP solution (p, lambda).
    fn records_of(
        &self,
        slots: impl Iterator<Item = Slot>,
        p: &[f64],
        lambda: &[f64],
        gap_tol: f64,
    ) -> Vec<ContactRecord> {
        slots
            .map(|s| {
                let law = self.law(s.contact);
                let lambda = &lambda[s.multipliers.clone()];
                ContactRecord {
                    normal_force: p[s.normal()],
                    tangential_force: s.tangent().map_or(0.0, |r| p[r]),
                    gap: 0.0,
                    slip: law.slip(lambda),
                    state: law.state(lambda, gap_tol),
                }
            })
            .collect()
    }

    /// The records of every contact at rest in `frames` under the row forces `p`
    /// (a step-0 report): open beyond `gap_tol`, else stuck with friction and closed
    /// without.
    pub(crate) fn resting_records(
        &self,
        frames: &[Frame],
        p: &[f64],
        gap_tol: f64,
    ) -> Vec<ContactRecord> {
        (self.slots.iter().zip(frames))
            .map(|(s, f)| ContactRecord {
                normal_force: p[s.normal()],
                tangential_force: s.tangent().map_or(0.0, |r| p[r]),
                gap: f.gap,
                slip: 0.0,
                state: if f.gap > gap_tol {
                    ContactState::Open
                } else if self.law(s.contact).is_frictional() {
                    ContactState::Stick
                } else {
                    ContactState::Closed
                },
            })
            .collect()
    }

    /// The force p of each row of B, in order (tangent, then normal, per contact),
    /// from every contact's `records`, into `forces` (its previous entries dropped).
    pub fn row_forces_into(&self, records: &[ContactRecord], forces: &mut Vec<f64>) {
        forces.clear();
        for (c, r) in self.contacts.iter().zip(records) {
            if c.is_frictional() {
                forces.push(r.tangential_force);
            }
            forces.push(r.normal_force);
        }
    }
}
