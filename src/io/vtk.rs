//! VTK XML output for ParaView and meshio: one `UnstructuredGrid` (`.vtu`) per
//! snapshot and a `Collection` (`.pvd`) listing the snapshots with their times.
//!
//! Files are ASCII, version 0.1. Reals are written in Rust's shortest round-trip
//! `{:e}` form, so reading them back gives the same `f64`; non-finite reals are
//! refused, because VTK's ASCII reader cannot parse them. The mesh is planar and
//! written with z = 0. Layouts:
//! - `Vector2` becomes 3 components (x, y, 0), which ParaView takes as a vector
//!   (glyphs, Warp By Vector); meshio reads an (n, 3) array.
//! - `Tensor2` (xx, yy, xy) becomes a 6-component symmetric tensor in VTK's order
//!   XX, YY, ZZ, XY, YZ, XZ with ZZ = YZ = XZ = 0; meshio reads an (n, 6) array.
//! - `Scalar` (Float64) and `Int` (Int32) have no `NumberOfComponents`, so meshio
//!   reads shape (n,).
//!
//! Everything is checked before the file is created: a bad grid or field leaves
//! no file behind.

use std::fmt::{Display, Write as _};
use std::path::{Path, PathBuf};

/// A cell type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellKind {
    Vertex,
    Line,
    Triangle,
    Quad,
    /// A polygon of three or more nodes in order (a rigid body's outline).
    Polygon,
}

impl CellKind {
    /// The VTK cell type number (`VTK_VERTEX`, `VTK_LINE`, `VTK_TRIANGLE`, `VTK_QUAD`,
    /// `VTK_POLYGON`).
    pub(crate) const fn vtk_type(self) -> u8 {
        match self {
            Self::Vertex => 1,
            Self::Line => 3,
            Self::Triangle => 5,
            Self::Quad => 9,
            Self::Polygon => 7,
        }
    }

    /// Number of nodes (a polygon's least number).
    pub const fn nodes(self) -> usize {
        match self {
            Self::Vertex => 1,
            Self::Line => 2,
            Self::Triangle => 3,
            Self::Quad => 4,
            Self::Polygon => 3,
        }
    }
}

/// A planar mesh, borrowed from the caller: node coordinates, and cells as
/// (kind, indices into `points`) with nodes in VTK order (counterclockwise for
/// triangles and quads).
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a> {
    pub points: &'a [[f64; 2]],
    pub cells: &'a [(CellKind, Vec<usize>)],
}

/// Values on the points or on the cells, one item per point (or cell).
#[derive(Debug, Clone, Copy)]
pub enum Field<'a> {
    Scalar(&'a [f64]),
    Vector2(&'a [[f64; 2]]),
    /// (xx, yy, xy) of a symmetric tensor.
    Tensor2(&'a [[f64; 3]]),
    Int(&'a [i32]),
}

impl Field<'_> {
    fn len(&self) -> usize {
        match self {
            Self::Scalar(v) => v.len(),
            Self::Vector2(v) => v.len(),
            Self::Tensor2(v) => v.len(),
            Self::Int(v) => v.len(),
        }
    }
}

/// Why a VTK file was not written. Every message is one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// The file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A field has not one item per point (or cell).
    #[error("{}: {location} data {field:?} has {found} values, expected {expected} (one per {location})", path.display())]
    Length {
        path: PathBuf,
        location: &'static str,
        field: String,
        found: usize,
        expected: usize,
    },
    /// A real is NaN or infinite.
    #[error("{}: {array} item {index} is {value}, not a finite number", path.display())]
    NonFinite {
        path: PathBuf,
        array: String,
        index: usize,
        value: f64,
    },
    /// A cell has the wrong number of nodes or a node out of range.
    #[error("{}: cell {cell}: {reason}", path.display())]
    Cell {
        path: PathBuf,
        cell: usize,
        reason: String,
    },
    /// A field name is empty, has a control character or is given twice.
    #[error("{}: {location} data name {field:?}: {reason}", path.display())]
    Name {
        path: PathBuf,
        location: &'static str,
        field: String,
        reason: &'static str,
    },
}

/// Writes `grid` with its point and cell fields to `path` as an ASCII `.vtu`.
pub fn write_vtu(
    path: &Path,
    grid: &Grid,
    point_data: &[(&str, Field)],
    cell_data: &[(&str, Field)],
) -> Result<(), VtkError> {
    let (n_points, n_cells) = (grid.points.len(), grid.cells.len());
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         <UnstructuredGrid>\n",
    );
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">"
    );
    out.push_str("<Points>\n");
    out.push_str(
        "<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    push_reals(
        &mut out,
        path,
        "points",
        grid.points.iter().map(|&[x, y]| [x, y, 0.0]),
    )?;
    out.push_str("</DataArray>\n</Points>\n<Cells>\n");
    out.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (cell, (kind, nodes)) in grid.cells.iter().enumerate() {
        let bad = |reason: String| VtkError::Cell {
            path: path.into(),
            cell,
            reason,
        };
        let fits = match kind {
            CellKind::Polygon => nodes.len() >= kind.nodes(),
            _ => nodes.len() == kind.nodes(),
        };
        if !fits {
            return Err(bad(format!(
                "{kind:?} needs {} nodes, got {}",
                kind.nodes(),
                nodes.len()
            )));
        }
        if let Some(node) = nodes.iter().find(|&&n| n >= n_points) {
            return Err(bad(format!("node {node} out of range ({n_points} points)")));
        }
        push_row(&mut out, nodes);
    }
    out.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    let mut end = 0;
    for (_, nodes) in grid.cells {
        end += nodes.len();
        push_row(&mut out, [end]);
    }
    out.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (kind, _) in grid.cells {
        push_row(&mut out, [kind.vtk_type()]);
    }
    out.push_str("</DataArray>\n</Cells>\n");
    push_data(&mut out, path, "point", n_points, point_data)?;
    push_data(&mut out, path, "cell", n_cells, cell_data)?;
    out.push_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    std::fs::write(path, out).map_err(|source| VtkError::Io {
        path: path.into(),
        source,
    })
}

/// A `.pvd` time series: (time, file) entries, file names relative to the
/// directory of the `.pvd`, listed in the order pushed.
#[derive(Debug, Clone)]
pub struct Collection {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl Collection {
    /// An empty collection to be written to `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            entries: Vec::new(),
        }
    }

    /// Adds the dataset `file` at `time`.
    pub fn push(&mut self, time: f64, file: &str) {
        self.entries.push((time, file.into()));
    }

    /// Writes the `.pvd` file.
    pub fn write(&self) -> Result<(), VtkError> {
        let mut out = String::from(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
             <Collection>\n",
        );
        for (index, (time, file)) in self.entries.iter().enumerate() {
            if !time.is_finite() {
                return Err(VtkError::NonFinite {
                    path: self.path.clone(),
                    array: "timestep".into(),
                    index,
                    value: *time,
                });
            }
            let _ = writeln!(
                out,
                "<DataSet timestep=\"{time:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
                escape(file)
            );
        }
        out.push_str("</Collection>\n</VTKFile>\n");
        std::fs::write(&self.path, out).map_err(|source| VtkError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

/// Appends a `PointData` or `CellData` section (`location` "point" or "cell")
/// whose fields must each have `expected` items.
fn push_data(
    out: &mut String,
    path: &Path,
    location: &'static str,
    expected: usize,
    data: &[(&str, Field)],
) -> Result<(), VtkError> {
    let tag = if location == "point" {
        "PointData"
    } else {
        "CellData"
    };
    let _ = writeln!(out, "<{tag}>");
    for (k, &(name, field)) in data.iter().enumerate() {
        let bad_name = |reason| VtkError::Name {
            path: path.into(),
            location,
            field: name.into(),
            reason,
        };
        if name.is_empty() {
            return Err(bad_name("empty"));
        }
        if name.chars().any(char::is_control) {
            return Err(bad_name("has a control character"));
        }
        if data[..k].iter().any(|&(other, _)| other == name) {
            return Err(bad_name("given twice"));
        }
        if field.len() != expected {
            return Err(VtkError::Length {
                path: path.into(),
                location,
                field: name.into(),
                found: field.len(),
                expected,
            });
        }
        let (ty, components) = match field {
            Field::Scalar(_) => ("Float64", ""),
            Field::Vector2(_) => ("Float64", " NumberOfComponents=\"3\""),
            Field::Tensor2(_) => ("Float64", " NumberOfComponents=\"6\""),
            Field::Int(_) => ("Int32", ""),
        };
        let _ = writeln!(
            out,
            "<DataArray type=\"{ty}\" Name=\"{}\"{components} format=\"ascii\">",
            escape(name)
        );
        let array = format!("{location} data {name:?}");
        match field {
            Field::Scalar(v) => push_reals(out, path, &array, v.iter().map(|&x| [x]))?,
            Field::Vector2(v) => {
                push_reals(out, path, &array, v.iter().map(|&[x, y]| [x, y, 0.0]))?;
            }
            Field::Tensor2(v) => push_reals(
                out,
                path,
                &array,
                v.iter().map(|&[xx, yy, xy]| [xx, yy, 0.0, xy, 0.0, 0.0]),
            )?,
            Field::Int(v) => v.iter().for_each(|i| push_row(out, [i])),
        }
        out.push_str("</DataArray>\n");
    }
    let _ = writeln!(out, "</{tag}>");
    Ok(())
}

/// Appends one line per row of reals; `array` names the data in errors.
fn push_reals<const N: usize>(
    out: &mut String,
    path: &Path,
    array: &str,
    rows: impl Iterator<Item = [f64; N]>,
) -> Result<(), VtkError> {
    for (index, row) in rows.enumerate() {
        if let Some(&value) = row.iter().find(|x| !x.is_finite()) {
            return Err(VtkError::NonFinite {
                path: path.into(),
                array: array.into(),
                index,
                value,
            });
        }
        for (k, x) in row.iter().enumerate() {
            let _ = write!(out, "{}{x:e}", if k == 0 { "" } else { " " });
        }
        out.push('\n');
    }
    Ok(())
}

/// Appends `row` space-separated, then a newline.
fn push_row<T: Display>(out: &mut String, row: impl IntoIterator<Item = T>) {
    for (k, x) in row.into_iter().enumerate() {
        let _ = write!(out, "{}{x}", if k == 0 { "" } else { " " });
    }
    out.push('\n');
}

/// `s` escaped for an XML attribute value in double quotes.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}
