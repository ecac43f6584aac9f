//! VTK XML output: the files parse back as well-formed XML with every number
//! exact, bad input is a one-line error naming the field, and meshio reads them
//! (when it is installed).

use pqcontact::io::vtk::{write_vtu, CellKind, Collection, Field, Grid, VtkError};
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("vtk_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temporary directory");
    d
}

/// An XML element: name, attributes in order, children and the text directly inside.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
    text: String,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn child(&self, name: &str) -> &Element {
        let mut found = self.children.iter().filter(|c| c.name == name);
        let c = found
            .next()
            .unwrap_or_else(|| panic!("<{}> has no <{name}>", self.name));
        assert!(found.next().is_none(), "<{}> has two <{name}>", self.name);
        c
    }

    /// The `DataArray` child named `name`.
    fn array(&self, name: &str) -> &Element {
        let mut found = self
            .children
            .iter()
            .filter(|c| c.name == "DataArray" && c.attr("Name") == Some(name));
        let a = found
            .next()
            .unwrap_or_else(|| panic!("<{}> has no array {name:?}", self.name));
        assert!(found.next().is_none(), "two arrays {name:?}");
        assert_eq!(a.attr("format"), Some("ascii"));
        a
    }

    fn reals(&self) -> Vec<f64> {
        assert_eq!(self.attr("type"), Some("Float64"));
        self.words().map(|w| w.parse().expect("a real")).collect()
    }

    fn ints(&self) -> Vec<i64> {
        self.words()
            .map(|w| w.parse().expect("an integer"))
            .collect()
    }

    fn words(&self) -> impl Iterator<Item = &str> {
        self.text.split_ascii_whitespace()
    }
}

/// A strict parser for the XML subset a VTK writer needs: an optional `<?xml ...?>`
/// declaration, then one root element; attributes in double quotes; the five
/// predefined entities; no comments, CDATA or DTD. Panics on anything else.
struct Parser<'s> {
    s: &'s str,
    pos: usize,
}

impl Parser<'_> {
    fn document(s: &str) -> Element {
        let mut p = Parser { s, pos: 0 };
        if p.rest().starts_with("<?xml") {
            let end = p.rest().find("?>").expect("end of declaration");
            p.pos += end + 2;
        }
        p.skip_space();
        let root = p.element();
        p.skip_space();
        assert_eq!(p.pos, s.len(), "content after the root element");
        root
    }

    fn rest(&self) -> &str {
        &self.s[self.pos..]
    }

    fn skip_space(&mut self) {
        let trimmed = self.rest().trim_start_matches([' ', '\t', '\r', '\n']);
        self.pos = self.s.len() - trimmed.len();
    }

    fn eat(&mut self, token: &str) {
        assert!(
            self.rest().starts_with(token),
            "expected {token:?} at byte {}: {:?}",
            self.pos,
            &self.rest()[..self.rest().len().min(40)]
        );
        self.pos += token.len();
    }

    fn name(&mut self) -> String {
        let len = self
            .rest()
            .find(|c: char| !(c.is_ascii_alphanumeric() || "_-.:".contains(c)))
            .unwrap_or(self.rest().len());
        assert!(len > 0, "expected a name at byte {}", self.pos);
        let first = self.rest().as_bytes()[0];
        assert!(
            first.is_ascii_alphabetic() || first == b'_',
            "bad name start"
        );
        let name = self.rest()[..len].to_string();
        self.pos += len;
        name
    }

    fn element(&mut self) -> Element {
        self.eat("<");
        let name = self.name();
        let mut attrs: Vec<(String, String)> = Vec::new();
        loop {
            let before = self.pos;
            self.skip_space();
            if self.rest().starts_with("/>") {
                self.pos += 2;
                return Element {
                    name,
                    attrs,
                    children: Vec::new(),
                    text: String::new(),
                };
            }
            if self.rest().starts_with('>') {
                self.pos += 1;
                break;
            }
            assert!(self.pos > before, "no space before an attribute");
            let key = self.name();
            self.eat("=\"");
            let end = self.rest().find('"').expect("closing quote");
            let raw = &self.rest()[..end];
            assert!(!raw.contains('<'), "'<' in attribute {key}");
            let value = unescape(raw);
            self.pos += end + 1;
            assert!(
                attrs.iter().all(|(k, _)| *k != key),
                "attribute {key} twice"
            );
            attrs.push((key, value));
        }
        let mut children = Vec::new();
        let mut text = String::new();
        loop {
            let end = self.rest().find('<').expect("unclosed element");
            text.push_str(&unescape(&self.rest()[..end]));
            self.pos += end;
            if self.rest().starts_with("</") {
                self.pos += 2;
                let close = self.name();
                assert_eq!(close, name, "mismatched closing tag");
                self.skip_space();
                self.eat(">");
                return Element {
                    name,
                    attrs,
                    children,
                    text,
                };
            }
            assert!(
                !self.rest().starts_with("<!") && !self.rest().starts_with("<?"),
                "unsupported markup"
            );
            children.push(self.element());
        }
    }
}

fn unescape(raw: &str) -> String {
    let mut out = String::new();
    let mut rest = raw;
    while let Some(amp) = rest.find('&') {
        out.push_str(&rest[..amp]);
        rest = &rest[amp..];
        let semi = rest.find(';').expect("unterminated entity");
        out.push(match &rest[..=semi] {
            "&amp;" => '&',
            "&lt;" => '<',
            "&gt;" => '>',
            "&quot;" => '"',
            "&apos;" => '\'',
            e => panic!("unknown entity {e}"),
        });
        rest = &rest[semi + 1..];
    }
    out.push_str(rest);
    out
}

/// Reals that are hard to round-trip: subnormals, extremes, signed zero, long fractions.
const HARD: [f64; 10] = [
    0.1,
    1.0 / 3.0,
    -0.0,
    5e-324,
    f64::MAX,
    f64::MIN_POSITIVE,
    -std::f64::consts::PI,
    1e21,
    123_456_789.125,
    -2.225_073_858_507_201e-308,
];

fn hard(k: usize) -> f64 {
    HARD[k % HARD.len()] * if (k / HARD.len()) % 2 == 1 { -0.5 } else { 1.0 }
}

/// A mixed mesh: 2 quads, 1 triangle, 1 line and 1 vertex on 7 points, with
/// every kind of field on the points and on the cells.
struct Sample {
    points: Vec<[f64; 2]>,
    cells: Vec<(CellKind, Vec<usize>)>,
    temperature: Vec<f64>,
    odd_name: Vec<f64>,
    displacement: Vec<[f64; 2]>,
    stress: Vec<[f64; 3]>,
    node_id: Vec<i32>,
    pressure: Vec<f64>,
    velocity: Vec<[f64; 2]>,
    strain: Vec<[f64; 3]>,
    material: Vec<i32>,
}

/// A field name that needs escaping in XML.
const ODD_NAME: &str = "a<b> & \"c\" 'd'";

impl Sample {
    fn new() -> Self {
        let mut k = 0;
        let mut next = || {
            k += 1;
            hard(k * 7)
        };
        let points = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [0.1, 1.0 / 3.0 + 1.0],
        ];
        let cells = vec![
            (CellKind::Quad, vec![0, 1, 4, 3]),
            (CellKind::Quad, vec![1, 2, 5, 4]),
            (CellKind::Triangle, vec![3, 4, 6]),
            (CellKind::Line, vec![5, 6]),
            (CellKind::Vertex, vec![6]),
        ];
        Self {
            temperature: (0..7).map(hard).collect(),
            odd_name: (0..7).map(|k| k as f64 * 0.1).collect(),
            displacement: (0..7).map(|_| [next(), next()]).collect(),
            stress: (0..7).map(|_| [next(), next(), next()]).collect(),
            node_id: vec![i32::MIN, -1, 0, 1, 42, 1 << 30, i32::MAX],
            pressure: (10..15).map(hard).collect(),
            velocity: (0..5).map(|_| [next(), next()]).collect(),
            strain: (0..5).map(|_| [next(), next(), next()]).collect(),
            material: vec![3, 3, 7, -2, 0],
            points,
            cells,
        }
    }

    fn grid(&self) -> Grid<'_> {
        Grid {
            points: &self.points,
            cells: &self.cells,
        }
    }

    fn point_data(&self) -> Vec<(&str, Field<'_>)> {
        vec![
            ("temperature", Field::Scalar(&self.temperature)),
            (ODD_NAME, Field::Scalar(&self.odd_name)),
            ("displacement", Field::Vector2(&self.displacement)),
            ("stress", Field::Tensor2(&self.stress)),
            ("node id", Field::Int(&self.node_id)),
        ]
    }

    fn cell_data(&self) -> Vec<(&str, Field<'_>)> {
        vec![
            ("pressure", Field::Scalar(&self.pressure)),
            ("velocity", Field::Vector2(&self.velocity)),
            ("strain", Field::Tensor2(&self.strain)),
            ("material", Field::Int(&self.material)),
        ]
    }

    fn write(&self, path: &Path) {
        write_vtu(path, &self.grid(), &self.point_data(), &self.cell_data())
            .expect("sample writes");
    }
}

fn pad3(v: &[[f64; 2]]) -> Vec<f64> {
    v.iter().flat_map(|&[x, y]| [x, y, 0.0]).collect()
}

fn sym6(v: &[[f64; 3]]) -> Vec<f64> {
    v.iter()
        .flat_map(|&[xx, yy, xy]| [xx, yy, 0.0, xy, 0.0, 0.0])
        .collect()
}

fn flat(v: &[f64]) -> Vec<f64> {
    v.to_vec()
}

/// Bit-for-bit equality (so -0.0 differs from 0.0).
fn assert_bits(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.to_bits(), w.to_bits(), "{what}[{k}]: {g:e} vs {w:e}");
    }
}

fn check_array(section: &Element, name: &str, ty: &str, components: Option<&str>, want: &[f64]) {
    let a = section.array(name);
    assert_eq!(a.attr("type"), Some(ty), "{name}: type");
    assert_eq!(
        a.attr("NumberOfComponents"),
        components,
        "{name}: components"
    );
    assert_bits(name, &a.reals(), want);
}

#[test]
fn mixed_mesh_round_trips_exactly() {
    let s = Sample::new();
    let path = temp_dir("mixed").join("mixed.vtu");
    s.write(&path);
    let text = std::fs::read_to_string(&path).unwrap();
    let root = Parser::document(&text);
    assert_eq!(root.name, "VTKFile");
    assert_eq!(root.attr("type"), Some("UnstructuredGrid"));
    assert_eq!(root.attr("version"), Some("0.1"));
    let piece = root.child("UnstructuredGrid").child("Piece");
    assert_eq!(piece.attr("NumberOfPoints"), Some("7"));
    assert_eq!(piece.attr("NumberOfCells"), Some("5"));
    let names: Vec<&str> = piece.children.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Points", "Cells", "PointData", "CellData"]);

    check_array(
        piece.child("Points"),
        "Points",
        "Float64",
        Some("3"),
        &pad3(&s.points),
    );

    let cells = piece.child("Cells");
    let conn = cells.array("connectivity");
    assert_eq!(conn.attr("type"), Some("Int64"));
    assert_eq!(
        conn.ints(),
        [0, 1, 4, 3, 1, 2, 5, 4, 3, 4, 6, 5, 6, 6],
        "connectivity"
    );
    let offsets = cells.array("offsets");
    assert_eq!(offsets.attr("type"), Some("Int64"));
    assert_eq!(offsets.ints(), [4, 8, 11, 13, 14], "offsets");
    let types = cells.array("types");
    assert_eq!(types.attr("type"), Some("UInt8"));
    assert_eq!(types.ints(), [9, 9, 5, 3, 1], "types");

    let pd = piece.child("PointData");
    assert_eq!(pd.children.len(), 5);
    check_array(pd, "temperature", "Float64", None, &flat(&s.temperature));
    check_array(pd, ODD_NAME, "Float64", None, &flat(&s.odd_name));
    check_array(
        pd,
        "displacement",
        "Float64",
        Some("3"),
        &pad3(&s.displacement),
    );
    check_array(pd, "stress", "Float64", Some("6"), &sym6(&s.stress));
    let ids = pd.array("node id");
    assert_eq!(ids.attr("type"), Some("Int32"));
    assert_eq!(ids.attr("NumberOfComponents"), None);
    let want: Vec<i64> = s.node_id.iter().map(|&i| i.into()).collect();
    assert_eq!(ids.ints(), want);

    let cd = piece.child("CellData");
    assert_eq!(cd.children.len(), 4);
    check_array(cd, "pressure", "Float64", None, &flat(&s.pressure));
    check_array(cd, "velocity", "Float64", Some("3"), &pad3(&s.velocity));
    check_array(cd, "strain", "Float64", Some("6"), &sym6(&s.strain));
    let mat = cd.array("material");
    assert_eq!(mat.attr("type"), Some("Int32"));
    assert_eq!(mat.ints(), [3, 3, 7, -2, 0]);
}

#[test]
fn empty_grid_is_well_formed() {
    let path = temp_dir("empty").join("empty.vtu");
    let grid = Grid {
        points: &[],
        cells: &[],
    };
    write_vtu(&path, &grid, &[], &[]).unwrap();
    let root = Parser::document(&std::fs::read_to_string(&path).unwrap());
    let piece = root.child("UnstructuredGrid").child("Piece");
    assert_eq!(piece.attr("NumberOfPoints"), Some("0"));
    assert_eq!(
        piece.child("Cells").array("offsets").ints(),
        Vec::<i64>::new()
    );
}

#[test]
fn collection_lists_files_with_times() {
    let dir = temp_dir("pvd");
    let path = dir.join("run.pvd");
    let mut c = Collection::new(&path);
    let entries = [
        (0.0, "step_0000.vtu"),
        (1.0 / 3.0, "step_0001.vtu"),
        (2.5e-7, "sub dir/a&b <1>.vtu"),
    ];
    for (t, f) in entries {
        c.push(t, f);
    }
    c.write().unwrap();
    let root = Parser::document(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(root.name, "VTKFile");
    assert_eq!(root.attr("type"), Some("Collection"));
    let sets = &root.child("Collection").children;
    assert_eq!(sets.len(), entries.len());
    for (ds, (t, f)) in sets.iter().zip(entries) {
        assert_eq!(ds.name, "DataSet");
        let time: f64 = ds.attr("timestep").unwrap().parse().unwrap();
        assert_eq!(time.to_bits(), t.to_bits());
        assert_eq!(ds.attr("file"), Some(f));
        assert_eq!(ds.attr("part"), Some("0"));
    }

    let mut bad = Collection::new(dir.join("bad.pvd"));
    bad.push(0.0, "a.vtu");
    bad.push(f64::NAN, "b.vtu");
    let e = bad.write().unwrap_err();
    assert!(matches!(e, VtkError::NonFinite { index: 1, .. }), "{e:?}");
    assert!(e.to_string().contains("bad.pvd"), "{e}");
    assert!(!dir.join("bad.pvd").exists());
}

/// Writes the sample's grid with these fields, expecting a one-line error that
/// names the file and leaves no file behind.
fn refused(
    name: &str,
    s: &Sample,
    point_data: &[(&str, Field)],
    cell_data: &[(&str, Field)],
) -> VtkError {
    let path = temp_dir(name).join("bad.vtu");
    let e = write_vtu(&path, &s.grid(), point_data, cell_data).expect_err("bad input is refused");
    assert!(!path.exists(), "no file is left on error");
    let msg = e.to_string();
    assert!(msg.starts_with(path.to_str().unwrap()), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
    e
}

#[test]
fn length_mismatch_names_the_field() {
    let s = Sample::new();
    let short = [1.0; 6];
    let mut pd = s.point_data();
    pd.push(("too short", Field::Scalar(&short)));
    let e = refused("short_point", &s, &pd, &s.cell_data());
    assert!(
        matches!(&e, VtkError::Length { location: "point", field, found: 6, expected: 7, .. } if field == "too short"),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("point data \"too short\" has 6 values, expected 7"),
        "{e}"
    );

    let long = [[0.0; 3]; 6];
    let mut cd = s.cell_data();
    cd[2] = ("strain", Field::Tensor2(&long));
    let e = refused("long_cell", &s, &s.point_data(), &cd);
    assert!(
        matches!(&e, VtkError::Length { location: "cell", field, found: 6, expected: 5, .. } if field == "strain"),
        "{e:?}"
    );

    let ints = [0; 7];
    let e = refused("int_cell", &s, &[], &[("ids", Field::Int(&ints))]);
    assert!(
        e.to_string()
            .contains("cell data \"ids\" has 7 values, expected 5"),
        "{e}"
    );
    let vectors = [[0.0; 2]; 8];
    let e = refused("vector_point", &s, &[("v", Field::Vector2(&vectors))], &[]);
    assert!(
        e.to_string()
            .contains("point data \"v\" has 8 values, expected 7"),
        "{e}"
    );
}

#[test]
fn non_finite_and_bad_names_are_refused() {
    let s = Sample::new();
    let mut d = s.displacement.clone();
    d[4][1] = f64::INFINITY;
    let mut pd = s.point_data();
    pd[2] = ("displacement", Field::Vector2(&d));
    let e = refused("inf", &s, &pd, &[]);
    assert!(matches!(&e, VtkError::NonFinite { index: 4, .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains("point data \"displacement\" item 4 is inf"),
        "{e}"
    );

    let mut cd = s.cell_data();
    cd.push(cd[0]);
    let e = refused("twice", &s, &[], &cd);
    assert!(
        e.to_string()
            .contains("cell data name \"pressure\": given twice"),
        "{e}"
    );
    let e = refused(
        "empty_name",
        &s,
        &[("", Field::Scalar(&s.temperature))],
        &[],
    );
    assert!(
        matches!(
            e,
            VtkError::Name {
                reason: "empty",
                ..
            }
        ),
        "{e:?}"
    );
    let e = refused(
        "control",
        &s,
        &[("a\nb", Field::Scalar(&s.temperature))],
        &[],
    );
    assert!(
        matches!(
            e,
            VtkError::Name {
                reason: "has a control character",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn bad_cells_and_points_are_refused() {
    let dir = temp_dir("cells");
    let path = dir.join("bad.vtu");
    let points = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let cases = [
        (
            vec![
                (CellKind::Line, vec![0, 1]),
                (CellKind::Quad, vec![0, 1, 2]),
            ],
            "cell 1: Quad needs 4 nodes, got 3",
        ),
        (
            vec![(CellKind::Triangle, vec![0, 1, 3])],
            "cell 0: node 3 out of range (3 points)",
        ),
        (
            vec![(CellKind::Vertex, vec![])],
            "cell 0: Vertex needs 1 nodes, got 0",
        ),
    ];
    for (cells, msg) in cases {
        let grid = Grid {
            points: &points,
            cells: &cells,
        };
        let e = write_vtu(&path, &grid, &[], &[]).unwrap_err();
        assert!(matches!(e, VtkError::Cell { .. }), "{e:?}");
        assert!(e.to_string().contains(msg), "{e}");
    }
    let nan_points = [[0.0, f64::NAN]];
    let grid = Grid {
        points: &nan_points,
        cells: &[],
    };
    let e = write_vtu(&path, &grid, &[], &[]).unwrap_err();
    assert!(e.to_string().contains("points item 0 is NaN"), "{e}");
    assert!(!path.exists());
}

#[test]
fn io_error_names_the_file() {
    let path = temp_dir("io").join("missing dir").join("x.vtu");
    let s = Sample::new();
    let e = write_vtu(&path, &s.grid(), &[], &[]).unwrap_err();
    assert!(matches!(e, VtkError::Io { .. }), "{e:?}");
    assert!(e.to_string().starts_with(path.to_str().unwrap()), "{e}");
    let e = Collection::new(&path).write().unwrap_err();
    assert!(matches!(e, VtkError::Io { .. }), "{e:?}");
}

fn json_reals(v: &[f64], width: usize) -> serde_json::Value {
    v.chunks(width)
        .map(|c| {
            if width == 1 {
                serde_json::json!(c[0])
            } else {
                serde_json::json!(c)
            }
        })
        .collect()
}

/// meshio's view of the sample: one cell block per run of equal types, cell data split likewise.
fn meshio_expected(s: &Sample) -> serde_json::Value {
    use serde_json::json;
    let split = |v: serde_json::Value| {
        let v = v.as_array().unwrap().clone();
        json!([v[0..2], v[2..3], v[3..4], v[4..5]])
    };
    json!({
        "points": json_reals(&pad3(&s.points), 3),
        "cells": [
            ["quad", [[0, 1, 4, 3], [1, 2, 5, 4]]],
            ["triangle", [[3, 4, 6]]],
            ["line", [[5, 6]]],
            ["vertex", [[6]]],
        ],
        "point_data": {
            "temperature": json_reals(&s.temperature, 1),
            ODD_NAME: json_reals(&s.odd_name, 1),
            "displacement": json_reals(&pad3(&s.displacement), 3),
            "stress": json_reals(&sym6(&s.stress), 6),
            "node id": s.node_id,
        },
        "cell_data": {
            "pressure": split(json_reals(&s.pressure, 1)),
            "velocity": split(json_reals(&pad3(&s.velocity), 3)),
            "strain": split(json_reals(&sym6(&s.strain), 6)),
            "material": split(json!(s.material)),
        },
    })
}

/// A Python with meshio: `$PQCONTACT_PYTHON`, the scikit-fem venv that
/// references/regenerate.sh makes (scikit-fem depends on meshio), or `python3`.
fn python_with_meshio() -> Option<String> {
    let venv = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/references/.venv-skfem/bin/python"
    );
    std::env::var("PQCONTACT_PYTHON")
        .into_iter()
        .chain([venv.to_string(), "python3".to_string()])
        .find(|py| {
            Command::new(py)
                .args(["-c", "import meshio"])
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

#[test]
fn meshio_reads_the_files() {
    let Some(python) = python_with_meshio() else {
        eprintln!("skipped: no Python with meshio (run references/regenerate.sh)");
        return;
    };
    let dir = temp_dir("meshio");
    let s = Sample::new();
    let mut series = Collection::new(dir.join("series.pvd"));
    for (k, t) in [0.0, 0.5].into_iter().enumerate() {
        let file = format!("step_{k}.vtu");
        s.write(&dir.join(&file));
        series.push(t, &file);
    }
    series.write().unwrap();
    let expected = dir.join("expected.json");
    std::fs::write(&expected, meshio_expected(&s).to_string()).unwrap();
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/references/check_vtk_meshio.py"
    );
    let o = Command::new(&python)
        .arg(script)
        .arg("--expect")
        .arg(&expected)
        .arg(dir.join("step_1.vtu"))
        .arg(dir.join("series.pvd"))
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    eprint!("{stdout}");
    assert_eq!(stdout.lines().count(), 2, "{stdout}");
    assert!(stdout.contains("(matches expected)"), "{stdout}");
}
