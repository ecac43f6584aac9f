//! The readers of user files on arbitrary bytes and on mutated valid files (bit
//! flips, inserted and deleted bytes, truncations): the scene (TOML), Gmsh MSH,
//! Siconos LCP and FC2D text, and JSON LCP readers return a value or an error,
//! never panic, and finish (the cases are at most a few kilobytes, and every
//! count in them is bounded by the file length or a size limit).

use pqcontact::lcp::{fc2d, json, siconos};
use pqcontact::scene::Scene;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

/// `base` with one to three edits (a flipped bit, an inserted byte or a deleted
/// byte at a random place), then cut to a random length in one case of four.
fn mutated(base: &'static [u8]) -> impl Strategy<Value = Vec<u8>> {
    (
        prop::collection::vec((any::<usize>(), 0u8..3, any::<u8>()), 1..4),
        any::<usize>(),
        0u8..4,
    )
        .prop_map(move |(edits, cut, truncate)| {
            let mut bytes = base.to_vec();
            for (pos, kind, byte) in edits {
                let i = pos % (bytes.len() + 1);
                match kind {
                    0 if i < bytes.len() => bytes[i] ^= 1 << (byte % 8),
                    1 => bytes.insert(i, byte),
                    _ if i < bytes.len() => {
                        bytes.remove(i);
                    }
                    _ => {}
                }
            }
            if truncate == 0 {
                bytes.truncate(cut % (bytes.len() + 1));
            }
            bytes
        })
}

/// Arbitrary bytes, or text made of the tokens the formats are made of.
fn arbitrary() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..512),
        "[0-9 \n\t.eE+-:$a-z\"=\\[\\]{},]{0,400}".prop_map(String::into_bytes),
    ]
}

/// A file holding `bytes`, named `name` in this test process's folder.
fn file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pqcontact-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn scene(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    if let Err(e) = Scene::from_toml(&text, "fuzz.toml", "fuzz") {
        assert!(!e.to_string().contains('\n'), "one line: {e}");
    }
}

fn mesh(path: &Path) {
    if let Err(e) = pqcontact::fem::mesh::read_gmsh(path) {
        assert!(!e.to_string().chars().any(char::is_control), "{e}");
    }
}

fn lcp_files(name: &str, bytes: &[u8]) {
    let path = file(name, bytes);
    let errors = [
        siconos::read_lcp(&path).err(),
        fc2d::read_fc2d(&path).err(),
        fc2d::read_gfc2d(&path).err(),
        json::read_lcp(&path).err(),
    ];
    for e in errors.into_iter().flatten() {
        assert!(!e.to_string().chars().any(char::is_control), "{e}");
    }
}

const BAR: &[u8] = include_bytes!("../../scenes/bar_impact.toml");
const PUNCH: &[u8] = include_bytes!("../../scenes/punch_frictionless.toml");
const TRI: &[u8] = include_bytes!("../data/square_tri.msh");
const BINARY: &[u8] = include_bytes!("../data/block_bin.msh");
const LCP: &[u8] = include_bytes!("../../references/siconos/lcp/lcp_CPS_2.dat");
const SPARSE_BLOCK: &[u8] = include_bytes!("../../references/siconos/lcp/lcp_trivial_block.dat");
const FC2D: &[u8] =
    include_bytes!("../../references/siconos/fc2d/FC2D_SliderCrankLagrangian00001.dat");
const JSON: &[u8] =
    br#"{"n": 2, "M": [[2.0, 1.0], [1.0, 2.0]], "q": [-1.0, 1e-3], "z": [0.5, 0.0]}"#;

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn scene_reader_on_arbitrary_text(bytes in arbitrary()) {
        scene(&bytes);
    }

    #[test]
    fn scene_reader_on_mutated_scenes(bar in mutated(BAR), punch in mutated(PUNCH)) {
        scene(&bar);
        scene(&punch);
    }

    #[test]
    fn mesh_reader_on_arbitrary_bytes(bytes in arbitrary()) {
        mesh(&file("arbitrary.msh", &bytes));
    }

    #[test]
    fn mesh_reader_on_mutated_meshes(ascii in mutated(TRI), binary in mutated(BINARY)) {
        mesh(&file("ascii.msh", &ascii));
        mesh(&file("binary.msh", &binary));
    }

    #[test]
    fn lcp_readers_on_arbitrary_bytes(bytes in arbitrary()) {
        lcp_files("arbitrary.dat", &bytes);
    }

    #[test]
    fn lcp_readers_on_mutated_files(
        dense in mutated(LCP),
        block in mutated(SPARSE_BLOCK),
        friction in mutated(FC2D),
        json in mutated(JSON),
    ) {
        lcp_files("dense.dat", &dense);
        lcp_files("block.dat", &block);
        lcp_files("fc2d.dat", &friction);
        lcp_files("lcp.json", &json);
    }
}
