//! Nodes and the numbering of their dofs: the layer below the model and its
//! contacts, which both address displacements through it (docs/method.md
//! sections 1 and 3).

/// A node: a name (for probes and messages) and its reference position.
#[derive(Debug, Clone)]
pub struct Node {
    pub name: String,
    pub position: [f64; 2],
}

/// One dof of a node, before numbering: `component` 0..dim is a translation (x, then
/// y), `dim` the rotation of a frame or rigid-body node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NodeDof {
    pub node: usize,
    pub component: usize,
}

/// Node -> dof numbering. Each node has `per_node` dof slots: the translations
/// `0..dim` (x, then y) and, in frame models, the rotation `dim`. Free dofs come first
/// (`0..n_free`), prescribed ones after (`n_free..n_dofs`); fixed dofs have no number.
#[derive(Debug, Clone)]
pub struct DofMap {
    dim: usize,
    per_node: usize,
    numbers: Vec<Option<usize>>,
    pub n_free: usize,
    pub n_dofs: usize,
}

impl DofMap {
    /// The numbering `numbers` (slot `node * per_node + component`, `None` where
    /// fixed) of `dim` translations per node, free dofs `0..n_free` first.
    pub(crate) fn new(
        dim: usize,
        per_node: usize,
        numbers: Vec<Option<usize>>,
        n_free: usize,
        n_dofs: usize,
    ) -> Self {
        Self {
            dim,
            per_node,
            numbers,
            n_free,
            n_dofs,
        }
    }

    /// Number of the dof of `node` in slot `component`, `None` if fixed.
    pub fn dof(&self, node: usize, component: usize) -> Option<usize> {
        self.numbers[node * self.per_node + component]
    }

    /// Numbers of the translational dofs of `node`.
    pub(crate) fn node_dofs(&self, node: usize) -> &[Option<usize>] {
        let first = node * self.per_node;
        &self.numbers[first..first + self.dim]
    }

    /// Numbers of all dof slots of `node` (translations, then rotation if any).
    pub(crate) fn all_node_dofs(&self, node: usize) -> &[Option<usize>] {
        &self.numbers[node * self.per_node..(node + 1) * self.per_node]
    }

    /// Translational dofs per node (the rotation, if any, is the slot after them).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Dof slots per node.
    pub fn per_node(&self) -> usize {
        self.per_node
    }
}

/// Name of a dof slot for messages and column headers.
pub fn component_name(component: usize) -> &'static str {
    ["x", "y", "rz"][component]
}
