//! Plane meshes of 3-node triangles and 4-node quadrangles for continuum models:
//! a structured, optionally graded rectangle, or a Gmsh MSH 4.1 file (ASCII or
//! binary). Cells are counter-clockwise with positive area. Named node sets are
//! sorted and deduplicated; named edge sets hold node pairs oriented like the cell
//! that owns the edge (counter-clockwise round the body, so the outward normal is
//! the edge tangent turned clockwise).

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// Shape of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellKind {
    /// Linear triangle, nodes counter-clockwise.
    Tri3,
    /// Bilinear quadrangle, nodes counter-clockwise.
    Quad4,
}

/// A plane mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Node coordinates `[x, y]`.
    pub nodes: Vec<[f64; 2]>,
    /// Cells, each with its node indices in counter-clockwise order.
    pub cells: Vec<(CellKind, Vec<usize>)>,
    /// Named sets of node indices, sorted and deduplicated.
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Named sets of boundary edges `[from, to]`.
    pub edge_sets: BTreeMap<String, Vec<[usize; 2]>>,
}

impl Mesh {
    /// Signed area of cell `cell` (shoelace formula): positive when counter-clockwise.
    pub fn signed_area(&self, cell: usize) -> f64 {
        let points: Vec<[f64; 2]> = self.cells[cell].1.iter().map(|&n| self.nodes[n]).collect();
        shoelace(&points)
    }
}

/// Side of the rectangle where the elements along x are smallest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XSide {
    Left,
    Right,
}

/// Side of the rectangle where the elements along y are smallest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YSide {
    Bottom,
    Top,
}

/// Geometric grading of a [`rectangle`]: along each axis the element size is
/// smallest on the chosen side and grows by the ratio from one element to the
/// next away from it, `h_k = h_0 r^k`, with `h_0 = L (r - 1) / (r^n - 1)` so the
/// sizes add up to the side length `L`. A ratio of 1 is uniform. Grading both axes
/// refines towards a corner (for instance `fine_x: Left, fine_y: Top` for a punch
/// touching the top-left corner); grading one axis refines towards an edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grading {
    /// Size ratio of consecutive elements along x, away from `fine_x` (finite, >= 1).
    pub ratio_x: f64,
    /// Size ratio of consecutive elements along y, away from `fine_y` (finite, >= 1).
    pub ratio_y: f64,
    /// Side with the smallest elements along x.
    pub fine_x: XSide,
    /// Side with the smallest elements along y.
    pub fine_y: YSide,
}

impl Grading {
    /// Equal elements along both axes.
    pub fn uniform() -> Self {
        Self {
            ratio_x: 1.0,
            ratio_y: 1.0,
            fine_x: XSide::Left,
            fine_y: YSide::Bottom,
        }
    }
}

/// Why a mesh could not be built or read. Every message is one line.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// A [`rectangle`] argument is out of range.
    #[error("rectangle: {field} = {value}: {reason}")]
    Argument {
        field: &'static str,
        value: String,
        reason: String,
    },
    /// The mesh file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The file is not a Gmsh MSH 4.1 file, is malformed, or holds what a plane
    /// mesh cannot.
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
    /// A cell is clockwise, degenerate or (for a quadrangle) not convex.
    #[error(
        "{}: cell {cell} (Gmsh element {tag}): signed area {area}: {reason}",
        path.display()
    )]
    Cell {
        path: PathBuf,
        cell: usize,
        tag: u64,
        area: f64,
        reason: String,
    },
}

/// A structured mesh of `nx` by `ny` quadrangles on the rectangle from `origin`
/// with side lengths `size`, graded by `grading`.
///
/// Node `(i, j)`, `i` along x from 0 to `nx` and `j` along y from 0 to `ny`, has
/// index `j (nx + 1) + i`; cell `(i, j)` has index `j nx + i` and nodes
/// `(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)`. Node and edge sets "bottom",
/// "right", "top" and "left" hold the sides (corners in both adjacent sets); their
/// edges are listed in counter-clockwise order round the rectangle.
pub fn rectangle(
    origin: [f64; 2],
    size: [f64; 2],
    nx: usize,
    ny: usize,
    grading: Grading,
) -> Result<Mesh, MeshError> {
    let bad = |field, value: String, reason: &str| MeshError::Argument {
        field,
        value,
        reason: reason.to_string(),
    };
    for (field, n) in [("nx", nx), ("ny", ny)] {
        if n == 0 {
            return Err(bad(field, "0".into(), "need at least one element"));
        }
    }
    for (field, v) in [("origin x", origin[0]), ("origin y", origin[1])] {
        if !v.is_finite() {
            return Err(bad(field, v.to_string(), "must be finite"));
        }
    }
    for (field, v) in [("size x", size[0]), ("size y", size[1])] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(field, v.to_string(), "must be finite and positive"));
        }
    }
    for (field, r) in [("ratio_x", grading.ratio_x), ("ratio_y", grading.ratio_y)] {
        if !(r.is_finite() && r >= 1.0) {
            return Err(bad(
                field,
                r.to_string(),
                "must be finite and >= 1 (to refine towards the other side, choose that side)",
            ));
        }
    }
    let xs = graded(
        origin[0],
        size[0],
        nx,
        grading.ratio_x,
        grading.fine_x == XSide::Left,
    );
    let ys = graded(
        origin[1],
        size[1],
        ny,
        grading.ratio_y,
        grading.fine_y == YSide::Bottom,
    );
    let node = |i: usize, j: usize| j * (nx + 1) + i;
    let nodes = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| [x, y]))
        .collect();
    let cells = (0..ny)
        .flat_map(|j| {
            (0..nx).map(move |i| {
                let quad = vec![
                    node(i, j),
                    node(i + 1, j),
                    node(i + 1, j + 1),
                    node(i, j + 1),
                ];
                (CellKind::Quad4, quad)
            })
        })
        .collect();
    let sides: [(&str, Vec<usize>); 4] = [
        ("bottom", (0..=nx).map(|i| node(i, 0)).collect()),
        ("right", (0..=ny).map(|j| node(nx, j)).collect()),
        ("top", (0..=nx).rev().map(|i| node(i, ny)).collect()),
        ("left", (0..=ny).rev().map(|j| node(0, j)).collect()),
    ];
    let mut mesh = Mesh {
        nodes,
        cells,
        ..Mesh::default()
    };
    for (name, chain) in sides {
        let edges = chain.windows(2).map(|w| [w[0], w[1]]).collect();
        let mut sorted = chain;
        sorted.sort_unstable();
        mesh.node_sets.insert(name.to_string(), sorted);
        mesh.edge_sets.insert(name.to_string(), edges);
    }
    Ok(mesh)
}

/// The `n + 1` node coordinates from `start` to `start + length` with element
/// sizes growing by `ratio`, smallest at the start when `fine_at_start`.
fn graded(start: f64, length: f64, n: usize, ratio: f64, fine_at_start: bool) -> Vec<f64> {
    // Fraction of the length covered by the `k` finest elements, (r^k - 1) / (r^n - 1)
    // for r > 1, without cancellation when r is close to 1.
    let ln_r = (ratio - 1.0).ln_1p();
    let covered = |k: usize| (k as f64 * ln_r).exp_m1() / (n as f64 * ln_r).exp_m1();
    (0..=n)
        .map(|k| match (fine_at_start, ratio == 1.0) {
            (_, true) => start + length * k as f64 / n as f64,
            (true, false) => start + length * covered(k),
            (false, false) => start + length * (1.0 - covered(n - k)),
        })
        .collect()
}

/// Shoelace signed area of a polygon.
fn shoelace(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|k| {
            let (p, q) = (points[k], points[(k + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        / 2.0
}

/// Why the counter-clockwise polygon `points` is unusable as a cell, if it is:
/// signed area at most `1e-12 h^2` (`h` the longest edge), or a corner where the
/// boundary does not turn left by more than that (a non-convex quadrangle, whose
/// Jacobian changes sign).
fn cell_defect(points: &[[f64; 2]]) -> Option<String> {
    let n = points.len();
    let h2 = (0..n)
        .map(|k| {
            let (p, q) = (points[k], points[(k + 1) % n]);
            (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)
        })
        .fold(0.0, f64::max);
    let tol = 1e-12 * h2;
    if shoelace(points) <= tol {
        return Some(
            "clockwise or degenerate (must be counter-clockwise with positive area)".into(),
        );
    }
    (0..n).find_map(|k| {
        let (a, b, c) = (points[(k + n - 1) % n], points[k], points[(k + 1) % n]);
        let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        (turn <= tol)
            .then(|| format!("not convex at its node {k} (the Jacobian is not positive there)"))
    })
}

/// Reads a Gmsh MSH 4.1 file, ASCII or binary (either byte order). Other versions
/// (2.2, 4.0) are refused with the gmsh command that converts them.
///
/// - Nodes are numbered 0, 1, ... in increasing order of their Gmsh tags; every
///   node in `$Nodes` is kept, used by a cell or not. The plane is z = 0: a node
///   with `|z|` above `1e-12` times the largest coordinate magnitude in the file is
///   an error, since reading a tilted or 3-D mesh as plane would silently change
///   its geometry.
/// - Cells are the 3-node triangles and 4-node quadrangles in file order; each
///   must be counter-clockwise, non-degenerate and (quadrangles) convex. Point and
///   2-node line elements only feed the sets; any other element type is an error.
/// - Each physical group becomes a node set of all the nodes of its entities (the
///   nodes of their elements and those classified on them), named by
///   `$PhysicalNames` or, unnamed, "point 3", "curve 5", "surface 1". A 1-D group
///   also becomes an edge set of its line elements, each oriented like the cell
///   that owns it. Groups of one name but different dimensions share their sets.
///
/// The file must be a regular file within [`crate::io::limits::Limits::mesh_bytes`];
/// every number must be finite.
pub fn read_gmsh(path: &Path) -> Result<Mesh, MeshError> {
    let limit = crate::io::limits::Limits::current().mesh_bytes;
    let bytes =
        crate::io::limits::read_file(path, "mesh", limit).map_err(|source| MeshError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    let raw = Reader::new(path, &bytes).read()?;
    raw.into_mesh(path)
}

/// An element as read: Gmsh tag, type, entity `(dim, tag)` and node tags.
struct RawElement {
    tag: u64,
    kind: i32,
    entity: (i32, i32),
    nodes: Vec<u64>,
}

/// The content of an MSH file that a plane mesh needs.
#[derive(Default)]
struct RawMsh {
    names: HashMap<(i32, i32), String>,
    /// Physical tags of each entity `(dim, tag)`.
    physicals: HashMap<(i32, i32), Vec<i32>>,
    /// Node tag, coordinates and entity.
    nodes: Vec<(u64, [f64; 3], (i32, i32))>,
    elements: Vec<RawElement>,
}

/// Name of a Gmsh element type, for messages.
fn element_name(kind: i32) -> String {
    let name = match kind {
        1 => "2-node line",
        2 => "3-node triangle",
        3 => "4-node quadrangle",
        4 => "4-node tetrahedron",
        5 => "8-node hexahedron",
        6 => "6-node prism",
        7 => "5-node pyramid",
        8 => "3-node line",
        9 => "6-node triangle",
        10 => "9-node quadrangle",
        11 => "10-node tetrahedron",
        15 => "1-node point",
        16 => "8-node quadrangle",
        20 => "9-node triangle",
        21 => "10-node triangle",
        26 => "4-node line",
        _ => return format!("type {kind}"),
    };
    format!("type {kind} ({name})")
}

impl RawMsh {
    fn into_mesh(self, path: &Path) -> Result<Mesh, MeshError> {
        let fail = |message: String| MeshError::Format {
            path: path.to_path_buf(),
            message,
        };
        let mut order: Vec<usize> = (0..self.nodes.len()).collect();
        order.sort_unstable_by_key(|&k| self.nodes[k].0);
        let mut index = HashMap::with_capacity(order.len());
        for (i, &k) in order.iter().enumerate() {
            if index.insert(self.nodes[k].0, i).is_some() {
                return Err(fail(format!("node tag {} appears twice", self.nodes[k].0)));
            }
        }
        let extent = self
            .nodes
            .iter()
            .flat_map(|n| n.1)
            .fold(0.0, |m: f64, v| m.max(v.abs()));
        if let Some((tag, xyz, _)) = self.nodes.iter().find(|n| n.1[2].abs() > 1e-12 * extent) {
            return Err(fail(format!(
                "node tag {tag} has z = {}: a plane mesh must lie in z = 0",
                xyz[2]
            )));
        }
        let nodes: Vec<[f64; 2]> = order
            .iter()
            .map(|&k| [self.nodes[k].1[0], self.nodes[k].1[1]])
            .collect();

        let mut elements = Vec::with_capacity(self.elements.len());
        for e in &self.elements {
            let ids = e
                .nodes
                .iter()
                .map(|t| {
                    index.get(t).copied().ok_or_else(|| {
                        fail(format!(
                            "element {} references node tag {t}, which is not in $Nodes",
                            e.tag
                        ))
                    })
                })
                .collect::<Result<Vec<usize>, _>>()?;
            elements.push(ids);
        }

        let mut mesh = Mesh {
            nodes,
            ..Mesh::default()
        };
        for (e, ids) in self.elements.iter().zip(&elements) {
            let kind = match e.kind {
                2 => CellKind::Tri3,
                3 => CellKind::Quad4,
                _ => continue,
            };
            let points: Vec<[f64; 2]> = ids.iter().map(|&n| mesh.nodes[n]).collect();
            if let Some(reason) = cell_defect(&points) {
                return Err(MeshError::Cell {
                    path: path.to_path_buf(),
                    cell: mesh.cells.len(),
                    tag: e.tag,
                    area: shoelace(&points),
                    reason,
                });
            }
            mesh.cells.push((kind, ids.clone()));
        }
        if mesh.cells.is_empty() {
            return Err(fail(
                "no triangles or quadrangles (mesh the surfaces: gmsh -2)".into(),
            ));
        }

        let directed: HashSet<(usize, usize)> = mesh
            .cells
            .iter()
            .flat_map(|(_, c)| (0..c.len()).map(|k| (c[k], c[(k + 1) % c.len()])))
            .collect();
        let group_name = |dim: i32, tag: i32| {
            self.names.get(&(dim, tag)).cloned().unwrap_or_else(|| {
                let word = ["point", "curve", "surface", "volume"];
                format!("{} {tag}", word.get(dim as usize).unwrap_or(&"entity"))
            })
        };
        let mut node_sets: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
        for (&(dim, _), name) in &self.names {
            node_sets.entry(name.clone()).or_default();
            if dim == 1 {
                mesh.edge_sets.entry(name.clone()).or_default();
            }
        }
        let entity_groups: HashMap<(i32, i32), Vec<String>> = self
            .physicals
            .iter()
            .map(|(&e, tags)| (e, tags.iter().map(|&p| group_name(e.0, p)).collect()))
            .collect();
        let groups = |entity| entity_groups.get(entity).into_iter().flatten();
        for (tag, _, entity) in &self.nodes {
            for name in groups(entity) {
                node_sets
                    .entry(name.clone())
                    .or_default()
                    .insert(index[tag]);
            }
        }
        for (e, ids) in self.elements.iter().zip(&elements) {
            for name in groups(&e.entity) {
                node_sets.entry(name.clone()).or_default().extend(ids);
                if e.kind == 1 && e.entity.0 == 1 {
                    let (a, b) = (ids[0], ids[1]);
                    let flip = !directed.contains(&(a, b)) && directed.contains(&(b, a));
                    let edge = if flip { [b, a] } else { [a, b] };
                    mesh.edge_sets.entry(name.clone()).or_default().push(edge);
                }
            }
        }
        mesh.node_sets = node_sets
            .into_iter()
            .map(|(name, set)| (name, set.into_iter().collect()))
            .collect();
        Ok(mesh)
    }
}

/// A word of the file as quoted in a message: control characters escaped, at most
/// 40 characters (a binary file can hold a "word" of megabytes).
fn shown(word: &[u8]) -> String {
    let text = String::from_utf8_lossy(word);
    let text = crate::error::printable(&text);
    let mut out: String = text.chars().take(40).collect();
    if out.len() < text.len() {
        out.push_str("...");
    }
    out
}

/// Byte order of a binary MSH file.
#[derive(Clone, Copy)]
enum Endian {
    Little,
    Big,
}

/// Reads MSH 4.1 values: whitespace-separated text, or in binary files native
/// `int` (4 bytes), `size_t` (4 or 8 bytes, from the header) and `double` (8
/// bytes). Section names and `$PhysicalNames` are text in both.
struct Reader<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    pos: usize,
    binary: Option<Endian>,
    size_t: usize,
    section: String,
}

impl<'a> Reader<'a> {
    fn new(path: &'a Path, bytes: &'a [u8]) -> Self {
        Self {
            path,
            bytes,
            pos: 0,
            binary: None,
            size_t: 8,
            section: "$MeshFormat".into(),
        }
    }

    /// A format error at the current position.
    fn error(&self, message: impl std::fmt::Display) -> MeshError {
        let place = match self.binary {
            None => {
                let end = self.pos.min(self.bytes.len());
                let line = 1 + self.bytes[..end].iter().filter(|&&b| b == b'\n').count();
                format!("line {line}")
            }
            Some(_) => format!("byte {}", self.pos),
        };
        let message = format!("{place} (in {}): {message}", shown(self.section.as_bytes()));
        MeshError::Format {
            path: self.path.to_path_buf(),
            message: crate::error::printable(&message).into_owned(),
        }
    }

    fn skip_space(&mut self) {
        while self
            .bytes
            .get(self.pos)
            .is_some_and(u8::is_ascii_whitespace)
        {
            self.pos += 1;
        }
    }

    /// The next whitespace-delimited word, or `None` at the end of the file.
    fn word(&mut self) -> Option<&'a [u8]> {
        self.skip_space();
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|b| !b.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.bytes[start..self.pos])
    }

    /// The next word parsed as text, whatever the file type.
    fn text<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, MeshError> {
        self.skip_space();
        let start = self.pos;
        let word = self
            .word()
            .ok_or_else(|| self.error(format!("file ends where {what} was expected")))?;
        let text = String::from_utf8_lossy(word);
        text.parse().map_err(|_| {
            self.pos = start;
            self.error(format!("expected {what}, found '{}'", shown(word)))
        })
    }

    /// Consumes the end of the line after a section or header word, where binary
    /// data starts.
    fn end_line(&mut self) -> Result<(), MeshError> {
        match &self.bytes[self.pos..] {
            [b'\r', b'\n', ..] => self.pos += 2,
            [b'\n', ..] => self.pos += 1,
            _ => return Err(self.error("expected the end of the line")),
        }
        Ok(())
    }

    /// `N` raw bytes in file order.
    fn raw<const N: usize>(&mut self, what: &str) -> Result<[u8; N], MeshError> {
        let chunk = self
            .bytes
            .get(self.pos..self.pos + N)
            .ok_or_else(|| self.error(format!("file ends where {what} was expected")))?;
        let mut out = [0; N];
        out.copy_from_slice(chunk);
        self.pos += N;
        Ok(out)
    }

    fn int(&mut self, what: &str) -> Result<i32, MeshError> {
        match self.binary {
            None => self.text(what),
            Some(Endian::Little) => Ok(i32::from_le_bytes(self.raw(what)?)),
            Some(Endian::Big) => Ok(i32::from_be_bytes(self.raw(what)?)),
        }
    }

    fn size(&mut self, what: &str) -> Result<u64, MeshError> {
        match (self.binary, self.size_t) {
            (None, _) => self.text(what),
            (Some(Endian::Little), 4) => Ok(u32::from_le_bytes(self.raw(what)?).into()),
            (Some(Endian::Big), 4) => Ok(u32::from_be_bytes(self.raw(what)?).into()),
            (Some(Endian::Little), _) => Ok(u64::from_le_bytes(self.raw(what)?)),
            (Some(Endian::Big), _) => Ok(u64::from_be_bytes(self.raw(what)?)),
        }
    }

    /// A `size_t` count, bounded by the file length so that a corrupt count fails
    /// cleanly instead of exhausting memory.
    fn count(&mut self, what: &str) -> Result<usize, MeshError> {
        let n = self.size(what)?;
        usize::try_from(n)
            .ok()
            .filter(|&n| n <= self.bytes.len())
            .ok_or_else(|| self.error(format!("{what} = {n} is larger than the file")))
    }

    /// A finite real.
    fn real(&mut self, what: &str) -> Result<f64, MeshError> {
        let start = self.pos;
        let v = match self.binary {
            None => self.text(what)?,
            Some(Endian::Little) => f64::from_le_bytes(self.raw(what)?),
            Some(Endian::Big) => f64::from_be_bytes(self.raw(what)?),
        };
        if !v.is_finite() {
            self.pos = start;
            return Err(self.error(format!("{what} is {v}: must be finite")));
        }
        Ok(v)
    }

    fn expect(&mut self, word: &str) -> Result<(), MeshError> {
        self.skip_space();
        let start = self.pos;
        match self.word() {
            Some(w) if w == word.as_bytes() => Ok(()),
            found => {
                let found =
                    found.map_or("the end of the file".into(), |w| format!("'{}'", shown(w)));
                self.pos = start;
                Err(self.error(format!("expected {word}, found {found}")))
            }
        }
    }

    fn read(mut self) -> Result<RawMsh, MeshError> {
        if self.word() != Some(b"$MeshFormat".as_slice()) {
            let path = self.path.to_path_buf();
            let message = "not a Gmsh MSH file (it does not start with $MeshFormat)".into();
            return Err(MeshError::Format { path, message });
        }
        self.header()?;
        let mut msh = RawMsh::default();
        while let Some(word) = self.word() {
            let name = String::from_utf8_lossy(word).into_owned();
            if !name.starts_with('$') {
                return Err(self.error(format!("expected a section name, found '{}'", shown(word))));
            }
            self.section = name.clone();
            if self.binary.is_some() {
                self.end_line()?;
            }
            match name.as_str() {
                "$PhysicalNames" => self.physical_names(&mut msh)?,
                "$Entities" => self.entities(&mut msh)?,
                "$Nodes" => self.nodes(&mut msh)?,
                "$Elements" => self.elements(&mut msh)?,
                _ => {
                    let end = format!("\n$End{}", &name[1..]);
                    let found = self.bytes[self.pos..]
                        .windows(end.len())
                        .position(|w| w == end.as_bytes());
                    match found {
                        Some(offset) => self.pos += offset,
                        None => {
                            return Err(self.error(format!("no {}", shown(&end.as_bytes()[1..]))))
                        }
                    }
                }
            }
            self.expect(&format!("$End{}", &name[1..]))?;
        }
        Ok(msh)
    }

    /// `version file-type data-size`, then in binary files the integer 1 that
    /// gives the byte order.
    fn header(&mut self) -> Result<(), MeshError> {
        let version: String = self.text("the MSH version")?;
        if version != "4.1" {
            return Err(self.error(format!(
                "MSH version {}; only version 4.1 is read: convert with \
                 `gmsh {} -save -format msh41 -o new.msh`",
                shown(version.as_bytes()),
                self.path.display()
            )));
        }
        let file_type: i32 = self.text("the file type (0 ASCII, 1 binary)")?;
        let size_t: usize = self.text("the data size")?;
        if file_type == 1 {
            if size_t != 4 && size_t != 8 {
                return Err(self.error(format!("data size {size_t}: expected 4 or 8")));
            }
            self.size_t = size_t;
            self.end_line()?;
            let one = self.raw::<4>("the byte-order integer 1")?;
            self.binary = match (i32::from_le_bytes(one), i32::from_be_bytes(one)) {
                (1, _) => Some(Endian::Little),
                (_, 1) => Some(Endian::Big),
                _ => return Err(self.error("binary byte-order integer is not 1")),
            };
        } else if file_type != 0 {
            return Err(self.error(format!("file type {file_type}: expected 0 or 1")));
        }
        self.expect("$EndMeshFormat")
    }

    /// `count`, then lines `dim tag "name"`, text in both file types.
    fn physical_names(&mut self, msh: &mut RawMsh) -> Result<(), MeshError> {
        let count: usize = self.text("the number of physical names")?;
        for _ in 0..count {
            let dim: i32 = self.text("a physical dimension")?;
            let tag: i32 = self.text("a physical tag")?;
            self.skip_space();
            let rest = &self.bytes[self.pos..];
            let quoted = (rest.first() == Some(&b'"'))
                .then(|| rest[1..].iter().position(|&b| b == b'"'))
                .flatten()
                .ok_or_else(|| self.error("expected a physical name in double quotes"))?;
            let name = String::from_utf8_lossy(&rest[1..1 + quoted]).into_owned();
            self.pos += quoted + 2;
            msh.names.insert((dim, tag), name);
        }
        Ok(())
    }

    /// Points, curves, surfaces and volumes with their physical tags.
    fn entities(&mut self, msh: &mut RawMsh) -> Result<(), MeshError> {
        let mut counts = [0; 4];
        for count in &mut counts {
            *count = self.count("a number of entities")?;
        }
        for (dim, &count) in counts.iter().enumerate() {
            for _ in 0..count {
                let tag = self.int("an entity tag")?;
                let bounds = if dim == 0 { 3 } else { 6 };
                for _ in 0..bounds {
                    self.real("an entity coordinate")?;
                }
                let n = self.count("a number of physical tags")?;
                let tags = (0..n)
                    .map(|_| self.int("a physical tag"))
                    .collect::<Result<Vec<i32>, _>>()?;
                if dim > 0 {
                    for _ in 0..self.count("a number of bounding entities")? {
                        self.int("a bounding entity tag")?;
                    }
                }
                msh.physicals.insert((dim as i32, tag), tags);
            }
        }
        Ok(())
    }

    /// Blocks `dim tag parametric count`, then the node tags, then the coordinates
    /// (`x y z`, followed by `dim` parametric coordinates if `parametric` is 1).
    fn nodes(&mut self, msh: &mut RawMsh) -> Result<(), MeshError> {
        let blocks = self.count("the number of node blocks")?;
        for _ in 0..3 {
            self.size("the node count or tag range")?;
        }
        for _ in 0..blocks {
            let dim = self.int("an entity dimension")?;
            let entity = self.int("an entity tag")?;
            let parametric = self.int("the parametric flag")?;
            let count = self.count("the number of nodes in a block")?;
            let tags = (0..count)
                .map(|_| self.size("a node tag"))
                .collect::<Result<Vec<u64>, _>>()?;
            let extra = if parametric == 1 { dim.max(0) } else { 0 };
            for tag in tags {
                let mut xyz = [0.0; 3];
                for v in &mut xyz {
                    *v = self.real("a node coordinate")?;
                }
                for _ in 0..extra {
                    self.real("a parametric coordinate")?;
                }
                msh.nodes.push((tag, xyz, (dim, entity)));
            }
        }
        Ok(())
    }

    /// Blocks `dim tag type count`, then per element its tag and node tags.
    fn elements(&mut self, msh: &mut RawMsh) -> Result<(), MeshError> {
        let blocks = self.count("the number of element blocks")?;
        for _ in 0..3 {
            self.size("the element count or tag range")?;
        }
        for _ in 0..blocks {
            let dim = self.int("an entity dimension")?;
            let entity = self.int("an entity tag")?;
            let kind = self.int("an element type")?;
            let nodes = match kind {
                15 => 1,
                1 => 2,
                2 => 3,
                3 => 4,
                _ => {
                    return Err(self.error(format!(
                        "element {} is not supported: a plane mesh has 3-node triangles and \
                         4-node quadrangles (first order: gmsh -order 1), lines and points",
                        element_name(kind)
                    )))
                }
            };
            for _ in 0..self.count("the number of elements in a block")? {
                let tag = self.size("an element tag")?;
                let nodes = (0..nodes)
                    .map(|_| self.size("a node tag"))
                    .collect::<Result<Vec<u64>, _>>()?;
                msh.elements.push(RawElement {
                    tag,
                    kind,
                    entity: (dim, entity),
                    nodes,
                });
            }
        }
        Ok(())
    }
}
