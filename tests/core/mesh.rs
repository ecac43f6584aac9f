//! Structured rectangles and Gmsh import: counts, geometry, sets and every error.

use std::path::{Path, PathBuf};

use pqcontact::fem::mesh::{
    read_gmsh, rectangle, CellKind, Grading, Mesh, MeshError, XSide, YSide,
};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A copy of fixture `from` with each `(old, new)` replaced once, written to the
/// test scratch folder as `name`.
fn variant(from: &str, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(data(from)).unwrap();
    for (old, new) in edits {
        assert_eq!(text.matches(old).count(), 1, "{old:?} in {from}");
        text = text.replacen(old, new, 1);
    }
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The message of the error from reading `path`, checked to name the file.
fn gmsh_error(path: &Path) -> String {
    let message = read_gmsh(path).unwrap_err().to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    assert!(!message.contains('\n'), "{message}");
    message
}

fn total_area(mesh: &Mesh) -> f64 {
    (0..mesh.cells.len()).map(|c| mesh.signed_area(c)).sum()
}

/// Every directed edge `[a, b]` of a counter-clockwise cell.
fn cell_edges(mesh: &Mesh) -> Vec<[usize; 2]> {
    let edges = mesh
        .cells
        .iter()
        .flat_map(|(_, c)| (0..c.len()).map(move |k| [c[k], c[(k + 1) % c.len()]]));
    edges.collect()
}

fn corner_grading() -> Grading {
    Grading {
        ratio_x: 1.3,
        ratio_y: 1.2,
        fine_x: XSide::Left,
        fine_y: YSide::Top,
    }
}

#[test]
fn rectangle_counts_area_orientation() {
    let mesh = rectangle([1.0, -2.0], [3.0, 2.0], 4, 3, corner_grading()).unwrap();
    assert_eq!(mesh.nodes.len(), 5 * 4);
    assert_eq!(mesh.cells.len(), 4 * 3);
    assert!((total_area(&mesh) - 6.0).abs() < 1e-12);
    for (c, (kind, nodes)) in mesh.cells.iter().enumerate() {
        assert_eq!(*kind, CellKind::Quad4);
        assert_eq!(nodes.len(), 4);
        assert!(mesh.signed_area(c) > 0.0, "cell {c}");
    }
    let [x0, y0] = mesh.nodes[0];
    let [x1, y1] = mesh.nodes[19];
    assert_eq!((x0, y0, x1, y1), (1.0, -2.0, 4.0, 0.0));
}

#[test]
fn rectangle_sets_hold_the_sides_counter_clockwise() {
    let (nx, ny) = (4, 3);
    let mesh = rectangle([1.0, -2.0], [3.0, 2.0], nx, ny, corner_grading()).unwrap();
    let on = |name: &str, n: usize| {
        let [x, y] = mesh.nodes[n];
        match name {
            "bottom" => y == -2.0,
            "top" => y == 0.0,
            "left" => x == 1.0,
            _ => x == 4.0,
        }
    };
    let directed = cell_edges(&mesh);
    for (name, count, tangent) in [
        ("bottom", nx, [1.0, 0.0]),
        ("right", ny, [0.0, 1.0]),
        ("top", nx, [-1.0, 0.0]),
        ("left", ny, [0.0, -1.0]),
    ] {
        let set = &mesh.node_sets[name];
        let expected: Vec<usize> = (0..mesh.nodes.len()).filter(|&n| on(name, n)).collect();
        assert_eq!(set, &expected, "{name}");
        assert_eq!(set.len(), count + 1);
        let edges = &mesh.edge_sets[name];
        assert_eq!(edges.len(), count, "{name}");
        for (k, &[a, b]) in edges.iter().enumerate() {
            assert!(directed.contains(&[a, b]), "{name} edge {k}");
            assert!(on(name, a) && on(name, b));
            let d = [
                mesh.nodes[b][0] - mesh.nodes[a][0],
                mesh.nodes[b][1] - mesh.nodes[a][1],
            ];
            assert!(
                d[0] * tangent[0] + d[1] * tangent[1] > 0.0,
                "{name} edge {k}"
            );
            if k > 0 {
                assert_eq!(edges[k - 1][1], a, "{name} is a chain");
            }
        }
    }
    // Corners are in both adjacent sets.
    let corner = |a: &str, b: &str| {
        let s = &mesh.node_sets[b];
        mesh.node_sets[a].iter().filter(|n| s.contains(n)).count()
    };
    for (a, b) in [
        ("bottom", "right"),
        ("right", "top"),
        ("top", "left"),
        ("left", "bottom"),
    ] {
        assert_eq!(corner(a, b), 1, "{a} and {b}");
    }
    assert_eq!(mesh.node_sets.len(), 4);
    assert_eq!(mesh.edge_sets.len(), 4);
}

/// Widths of the elements along one axis, from the nodes of the first row or column.
fn widths(coords: &[f64]) -> Vec<f64> {
    coords.windows(2).map(|w| w[1] - w[0]).collect()
}

#[test]
fn rectangle_grading_ratio_is_realised() {
    let (nx, ny) = (10, 8);
    for (fine_x, fine_y) in [(XSide::Left, YSide::Top), (XSide::Right, YSide::Bottom)] {
        let grading = Grading {
            fine_x,
            fine_y,
            ..corner_grading()
        };
        let mesh = rectangle([0.5, 1.0], [2.0, 1.0], nx, ny, grading).unwrap();
        let xs: Vec<f64> = (0..=nx).map(|i| mesh.nodes[i][0]).collect();
        let ys: Vec<f64> = (0..=ny).map(|j| mesh.nodes[j * (nx + 1)][1]).collect();
        let (mut hx, mut hy) = (widths(&xs), widths(&ys));
        // Order the sizes from the fine side outwards.
        if fine_x == XSide::Right {
            hx.reverse();
        }
        if fine_y == YSide::Top {
            hy.reverse();
        }
        for (h, ratio) in [(&hx, 1.3), (&hy, 1.2)] {
            for w in h.windows(2) {
                assert!((w[1] / w[0] - ratio).abs() < 1e-12, "{fine_x:?} {fine_y:?}");
            }
        }
        assert!((hx.iter().sum::<f64>() - 2.0).abs() < 1e-12);
        assert!((total_area(&mesh) - 2.0).abs() < 1e-12);
        assert_eq!(*xs.last().unwrap(), 2.5);
        assert_eq!(*ys.last().unwrap(), 2.0);
    }
}

#[test]
fn rectangle_10x10_uniform_coordinates() {
    let mesh = rectangle([0.0, 0.0], [10.0, 10.0], 10, 10, Grading::uniform()).unwrap();
    assert_eq!(mesh.nodes.len(), 121);
    for j in 0..=10 {
        for i in 0..=10 {
            assert_eq!(mesh.nodes[j * 11 + i], [i as f64, j as f64]);
        }
    }
    assert_eq!(mesh.cells[0].1, vec![0, 1, 12, 11]);
    assert_eq!(mesh.cells[99].1, vec![108, 109, 120, 119]);
    for c in 0..100 {
        assert_eq!(mesh.signed_area(c), 1.0);
    }
}

#[test]
fn rectangle_rejects_bad_arguments() {
    let bad = |origin, size, nx, ny, grading| {
        rectangle(origin, size, nx, ny, grading)
            .unwrap_err()
            .to_string()
    };
    let uniform = Grading::uniform();
    let m = bad([0.0; 2], [1.0; 2], 0, 3, uniform);
    assert_eq!(m, "rectangle: nx = 0: need at least one element");
    let m = bad([0.0; 2], [1.0; 2], 3, 0, uniform);
    assert_eq!(m, "rectangle: ny = 0: need at least one element");
    let m = bad([0.0; 2], [1.0, -2.0], 3, 3, uniform);
    assert_eq!(m, "rectangle: size y = -2: must be finite and positive");
    let m = bad([f64::NAN, 0.0], [1.0; 2], 3, 3, uniform);
    assert_eq!(m, "rectangle: origin x = NaN: must be finite");
    let grading = Grading {
        ratio_x: 0.5,
        ..uniform
    };
    let m = bad([0.0; 2], [1.0; 2], 3, 3, grading);
    assert!(
        m.starts_with("rectangle: ratio_x = 0.5: must be finite and >= 1"),
        "{m}"
    );
    let grading = Grading {
        ratio_y: f64::INFINITY,
        ..uniform
    };
    let m = bad([0.0; 2], [1.0; 2], 3, 3, grading);
    assert!(m.starts_with("rectangle: ratio_y = inf: "), "{m}");
}

#[test]
fn gmsh_square_of_two_triangles() {
    let mesh = read_gmsh(&data("square_tri.msh")).unwrap();
    assert_eq!(
        mesh.nodes,
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    );
    assert_eq!(
        mesh.cells,
        vec![
            (CellKind::Tri3, vec![0, 1, 2]),
            (CellKind::Tri3, vec![0, 2, 3])
        ]
    );
    assert_eq!(total_area(&mesh), 1.0);
    assert_eq!(mesh.node_sets.len(), 2);
    assert_eq!(mesh.node_sets["contact"], vec![2, 3]);
    assert_eq!(mesh.node_sets["body"], vec![0, 1, 2, 3]);
    assert_eq!(mesh.edge_sets.len(), 1);
    assert_eq!(mesh.edge_sets["contact"], vec![[2, 3]]);
}

#[test]
fn gmsh_quads_with_sparse_tags_points_and_unnamed_group() {
    let mesh = read_gmsh(&data("rect_quad.msh")).unwrap();
    // Tags 10, 20, ..., 60 in increasing order.
    let nodes = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [0.0, 1.0],
        [1.0, 0.0],
        [1.0, 1.0],
    ];
    assert_eq!(mesh.nodes, nodes);
    assert_eq!(
        mesh.cells,
        vec![
            (CellKind::Quad4, vec![0, 4, 5, 3]),
            (CellKind::Quad4, vec![4, 1, 2, 5])
        ]
    );
    assert_eq!(total_area(&mesh), 2.0);
    let names: Vec<&String> = mesh.node_sets.keys().collect();
    assert_eq!(names, ["fixed", "pin", "surface 9"]);
    assert_eq!(mesh.node_sets["pin"], vec![1]);
    assert_eq!(mesh.node_sets["fixed"], vec![0, 3]);
    assert_eq!(mesh.node_sets["surface 9"], vec![0, 1, 2, 3, 4, 5]);
    // The file has the line 10 -> 40; the cell runs 40 -> 10.
    assert_eq!(mesh.edge_sets.len(), 1);
    assert_eq!(mesh.edge_sets["fixed"], vec![[3, 0]]);
}

#[test]
fn gmsh_generated_block_ascii_and_binary() {
    let mesh = read_gmsh(&data("block.msh")).unwrap();
    assert_eq!(mesh.nodes.len(), 35);
    assert_eq!(mesh.cells.len(), 25);
    assert!(mesh.cells.iter().all(|(k, _)| *k == CellKind::Quad4));
    assert!((total_area(&mesh) - 2.0).abs() < 1e-12);
    assert!((0..25).all(|c| mesh.signed_area(c) > 0.0));
    assert_eq!(mesh.node_sets["body"], (0..35).collect::<Vec<_>>());
    let directed = cell_edges(&mesh);
    for (name, y, tangent) in [("contact", 1.0, -1.0), ("base", 0.0, 1.0)] {
        let set = &mesh.node_sets[name];
        let expected: Vec<usize> = (0..35).filter(|&n| mesh.nodes[n][1] == y).collect();
        assert_eq!(set, &expected, "{name}");
        let edges = &mesh.edge_sets[name];
        assert_eq!(edges.len(), set.len() - 1);
        let mut length = 0.0;
        for &[a, b] in edges {
            assert!(directed.contains(&[a, b]));
            let dx = mesh.nodes[b][0] - mesh.nodes[a][0];
            assert!(dx * tangent > 0.0, "{name} runs counter-clockwise");
            length += dx.abs();
        }
        assert!((length - 2.0).abs() < 1e-12);
    }
    // Refined towards the top-left corner: the contact edge there is the shortest.
    let edge_length = |&[a, b]: &[usize; 2]| (mesh.nodes[b][0] - mesh.nodes[a][0]).abs();
    let contact = &mesh.edge_sets["contact"];
    let shortest = contact
        .iter()
        .min_by(|p, q| edge_length(p).total_cmp(&edge_length(q)));
    let [a, b] = *shortest.unwrap();
    assert!(mesh.nodes[a][0].min(mesh.nodes[b][0]) == 0.0);

    let binary = read_gmsh(&data("block_bin.msh")).unwrap();
    assert_eq!(binary.cells, mesh.cells);
    assert_eq!(binary.node_sets, mesh.node_sets);
    assert_eq!(binary.edge_sets, mesh.edge_sets);
    for (p, q) in binary.nodes.iter().zip(&mesh.nodes) {
        assert!((p[0] - q[0]).abs() < 1e-15 && (p[1] - q[1]).abs() < 1e-15);
    }
}

#[test]
fn gmsh_missing_file() {
    let path = data("no_such_file.msh");
    let message = gmsh_error(&path);
    assert!(message.contains("No such file"), "{message}");
    assert!(matches!(read_gmsh(&path), Err(MeshError::Io { .. })));
}

#[test]
fn gmsh_not_a_gmsh_file() {
    let message = gmsh_error(&data("block.geo"));
    assert!(message.ends_with(": not a Gmsh MSH file (it does not start with $MeshFormat)"));
}

#[test]
fn gmsh_version_2_2_and_4_0_are_refused_with_a_conversion_hint() {
    let path = data("version22.msh");
    let message = gmsh_error(&path);
    let expected = format!(
        "line 2 (in $MeshFormat): MSH version 2.2; only version 4.1 is read: convert with \
         `gmsh {} -save -format msh41 -o new.msh`",
        path.display()
    );
    assert!(message.ends_with(&expected), "{message}");
    let path = variant("square_tri.msh", "v40.msh", &[("4.1 0 8", "4 0 8")]);
    assert!(gmsh_error(&path).contains("MSH version 4; only version 4.1"));
}

#[test]
fn gmsh_clockwise_cell() {
    let message = gmsh_error(&data("clockwise.msh"));
    assert!(
        message.ends_with(
            ": cell 1 (Gmsh element 2): signed area -0.5: clockwise or degenerate \
             (must be counter-clockwise with positive area)"
        ),
        "{message}"
    );
    let degenerate = variant(
        "clockwise.msh",
        "flat.msh",
        &[("1 1 0\n0 1 0", "2 0 0\n0 1 0")],
    );
    assert!(gmsh_error(&degenerate)
        .contains("cell 0 (Gmsh element 1): signed area 0: clockwise or degenerate"));
}

#[test]
fn gmsh_non_convex_quad() {
    let path = variant(
        "rect_quad.msh",
        "dart.msh",
        &[("60\n1 1 0", "60\n0.2 0.2 0")],
    );
    let message = gmsh_error(&path);
    assert!(
        message.ends_with(
            ": cell 0 (Gmsh element 300): signed area 0.2: not convex at its node 2 \
             (the Jacobian is not positive there)"
        ),
        "{message}"
    );
}

#[test]
fn gmsh_unknown_node_tag() {
    let path = variant(
        "square_tri.msh",
        "unknown_node.msh",
        &[("3 1 3 4", "3 1 3 9")],
    );
    let message = gmsh_error(&path);
    assert!(
        message.ends_with(": element 3 references node tag 9, which is not in $Nodes"),
        "{message}"
    );
}

#[test]
fn gmsh_higher_order_element() {
    let path = variant("square_tri.msh", "tri6.msh", &[("2 1 2 2\n", "2 1 9 2\n")]);
    let message = gmsh_error(&path);
    assert!(
        message
            .contains("line 40 (in $Elements): element type 9 (6-node triangle) is not supported"),
        "{message}"
    );
}

#[test]
fn gmsh_node_off_the_plane() {
    let path = variant(
        "square_tri.msh",
        "tilted.msh",
        &[("3\n1 1 0\n", "3\n1 1 0.001\n")],
    );
    let message = gmsh_error(&path);
    assert!(
        message.ends_with(": node tag 3 has z = 0.001: a plane mesh must lie in z = 0"),
        "{message}"
    );
    // Rounding noise in z is accepted.
    let path = variant(
        "square_tri.msh",
        "noise.msh",
        &[("3\n1 1 0\n", "3\n1 1 1e-14\n")],
    );
    assert_eq!(read_gmsh(&path).unwrap().nodes[2], [1.0, 1.0]);
}

#[test]
fn gmsh_truncated_and_garbled_files() {
    let text = std::fs::read_to_string(data("square_tri.msh")).unwrap();
    let cut = text.find("2 1 2 3").unwrap();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("truncated.msh");
    std::fs::write(&path, &text[..cut]).unwrap();
    let message = gmsh_error(&path);
    assert!(
        message.contains("(in $Elements): file ends where an element tag was expected"),
        "{message}"
    );

    let path = variant(
        "square_tri.msh",
        "garbled.msh",
        &[("1 0 0\n0 3 0 1", "1 x 0\n0 3 0 1")],
    );
    let message = gmsh_error(&path);
    assert!(
        message.contains("line 28 (in $Nodes): expected a node coordinate, found 'x'"),
        "{message}"
    );

    let bytes = std::fs::read(data("block_bin.msh")).unwrap();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("truncated_bin.msh");
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let message = gmsh_error(&path);
    assert!(message.contains(": byte "), "{message}");
    assert!(message.contains("file ends where"), "{message}");
}

#[test]
fn gmsh_duplicate_node_tag_and_no_cells() {
    let path = variant(
        "square_tri.msh",
        "duplicate.msh",
        &[("4\n0 1 0\n", "3\n0 1 0\n")],
    );
    let message = gmsh_error(&path);
    assert!(message.ends_with(": node tag 3 appears twice"), "{message}");
    let path = variant(
        "square_tri.msh",
        "lines_only.msh",
        &[
            ("2 3 1 3\n", "1 1 1 1\n"),
            ("2 1 2 2\n2 1 2 3\n3 1 3 4\n", ""),
        ],
    );
    let message = gmsh_error(&path);
    assert!(
        message.ends_with(": no triangles or quadrangles (mesh the surfaces: gmsh -2)"),
        "{message}"
    );
}
