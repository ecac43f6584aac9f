//! The library API at the crate root: a run in memory ([`pqcontact::run`]) holds
//! what `run_to_dir` writes, value for value.

use crate::repo_path;
use pqcontact::{Column, Scene};
use std::sync::atomic::AtomicUsize;

/// Every shipped scene: the in-memory history equals `history.csv` bit for bit
/// (the CSV holds shortest round-trip floats, so parsing it back is exact), and the
/// summaries agree on everything but the wall times.
#[test]
fn in_memory_run_equals_the_written_files() {
    for name in [
        "bar_impact",
        "bar_impact_dissimilar",
        "two_blocks",
        "h_structure_3hz",
    ] {
        let mut scene = Scene::load(&repo_path(&format!("scenes/{name}.toml"))).unwrap();
        scene.write_plot = false;
        scene.vtk_every = None;
        scene.write_history = true;
        let out = std::env::temp_dir().join(format!("pqcontact-api-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let written = pqcontact::run_to_dir(&scene, &out, |_, _| {}, &AtomicUsize::new(0)).unwrap();
        assert!(written.error.is_none(), "{name}: {:?}", written.error);
        let memory = pqcontact::run(&scene);
        assert!(memory.error.is_none(), "{name}: {:?}", memory.error);

        let mut csv = csv::Reader::from_path(out.join("history.csv")).unwrap();
        let header: Vec<String> = csv.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header, memory.history.names(), "{name}: columns");
        let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), memory.history.len(), "{name}: rows");
        for (j, (column_name, column)) in memory.history.iter().enumerate() {
            for (i, row) in rows.iter().enumerate() {
                let text = &row[j];
                match column {
                    Column::Numbers(v) => assert_eq!(
                        text.parse::<f64>().unwrap().to_bits(),
                        v[i].to_bits(),
                        "{name}: {column_name} at row {i}: {text} against {}",
                        v[i]
                    ),
                    Column::States(v) => {
                        assert_eq!(text, v[i].as_str(), "{name}: {column_name} at row {i}")
                    }
                }
            }
        }
        let strip = |mut v: serde_json::Value| {
            let o = v.as_object_mut().unwrap();
            o.remove("wall_time_s");
            o.remove("wall_time_parts");
            v
        };
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let memory_summary = serde_json::to_value(&memory.summary).unwrap();
        assert_eq!(strip(file), strip(memory_summary), "{name}: summary");
        std::fs::remove_dir_all(&out).unwrap();
    }
}

/// A model built without a dimension is refused with a message, not numbered.
#[test]
fn a_builder_without_a_dimension_is_an_error() {
    let mut b = pqcontact::ModelBuilder::default();
    b.add_node("a", [0.0, 0.0]);
    let e = b.build().unwrap_err().to_string();
    assert!(e.contains("dim = 0"), "{e}");
    // with a dimension the same builder gets past numbering (to the next check)
    let mut b = pqcontact::ModelBuilder::new(1);
    b.add_node("a", [0.0, 0.0]);
    if let Err(e) = b.build() {
        assert!(!e.to_string().contains("dim ="), "{e}");
    }
}
