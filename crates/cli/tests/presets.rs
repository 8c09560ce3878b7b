//! The quick presets meet their committed `[expect]` tables, each run in full: the quick 2D
//! dry pile forms a pile whose left and right angles agree within 3 degrees, with the packing
//! and coordination of `model.md` section 8, and the others stay where they were committed.
//! One test per preset, so that they run side by side. The five take about 21 minutes here, too
//! long for the default suite: `cargo test --release -p talus-cli --test presets -- --ignored`.

use std::path::Path;

use talus_cli::check::{CheckRow, check, default_scenarios, table};

fn meets_its_expectations(name: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios");
    let file = dir.join(format!("{name}.toml"));
    assert!(
        default_scenarios(&dir).unwrap().contains(&file),
        "{name} has no [expect] table"
    );
    let runs = Path::new(env!("CARGO_TARGET_TMPDIR")).join("presets");
    let rows = check(&[file], &runs, 1).unwrap();
    println!("{}", table(&rows));
    assert!(rows.iter().all(CheckRow::passed), "{}", table(&rows));
}

#[test]
#[ignore = "minutes long: run on purpose with --ignored"]
fn quick_2d_dry() {
    meets_its_expectations("quick-2d-dry");
}

#[test]
#[ignore = "minutes long: run on purpose with --ignored"]
fn quick_2d_wet() {
    meets_its_expectations("quick-2d-wet");
}

#[test]
#[ignore = "minutes long: run on purpose with --ignored"]
fn quick_3d_dry() {
    meets_its_expectations("quick-3d-dry");
}

#[test]
#[ignore = "minutes long: run on purpose with --ignored"]
fn quick_3d_wet() {
    meets_its_expectations("quick-3d-wet");
}

#[test]
#[ignore = "minutes long: run on purpose with --ignored"]
fn quick_3d_column() {
    meets_its_expectations("quick-3d-column");
}
