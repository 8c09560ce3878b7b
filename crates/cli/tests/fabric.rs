//! The fabric figure prints the anisotropies the run measured: those of `summary.json` for the
//! final snapshot, those of `talus measure` for every snapshot. No renderer is needed.

mod common;

use std::path::Path;

use common::{HEAP_2D, run_data, setup};
use serde_json::Value;
use talus_cli::engine::Scenario;
use talus_cli::{figures, store};

/// 60 spheres dropped into a cylinder 2 mm across, a column several grains deep, measured
/// every 0.05 s.
const HEAP_3D: &str = r#"
dim = 3
seed = 5
duration = 0.1
dt = 2e-4
output_interval = 0.05
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }

[[wall]]
material = "sand"
shape = { kind = "cylinder", center = [0.0, 0.0, 0.005], radius = 0.001, height = 0.01 }

[[grains]]
material = "sand"
fill = { kind = "random", min = [-0.0007, -0.0007, 0.0003], max = [0.0007, 0.0007, 0.008], count = 60, radius = [0.00015, 0.0003] }
"#;

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// Equal, NaN (JSON's `null`) equal to NaN.
fn equal(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// Asserts that `values` are the anisotropies of `observables` (as `summary.json` and
/// `talus measure` write them), bit for bit, and that the figure printed them.
fn assert_prints(name: &str, values: &figures::FabricValues, observables: &Value) {
    let of = |key: &str| number(&observables[key]);
    for (key, value) in [
        ("anisotropy", values.anisotropy),
        ("anisotropy_strong", values.anisotropy_strong),
        ("anisotropy_weak", values.anisotropy_weak),
        (
            "anisotropy_bridges",
            values.anisotropy_bridges.unwrap_or(f64::NAN),
        ),
    ] {
        assert!(
            equal(value, of(key)),
            "{name}: {key}: {value} in the figure, {} measured",
            of(key)
        );
    }
    let bridges = Some(of("anisotropy_bridges")).filter(|a| !a.is_nan());
    assert_eq!(values.anisotropy_bridges.is_some(), bridges.is_some());
    let measured = figures::anisotropy_lines(
        of("anisotropy"),
        of("anisotropy_strong"),
        of("anisotropy_weak"),
        bridges,
    );
    assert_eq!(values.lines, measured, "{name}");
}

#[test]
fn the_fabric_figure_prints_the_anisotropies_the_run_measured() {
    let wet = HEAP_2D.replace(
        "material = \"sand\"\nfill",
        "material = \"sand\"\nwet = true\nfill",
    );
    assert_ne!(wet, HEAP_2D);
    for (name, scenario, wet) in [
        ("fabric-2d-dry", HEAP_2D, false),
        ("fabric-2d-wet", wet.as_str(), true),
        ("fabric-3d", HEAP_3D, false),
    ] {
        let (out, file) = setup(name, scenario);
        run_data(&file, &out);
        let (path, values) = figures::fabric_of_run(&out).expect("the fabric figure");
        assert_eq!(path, out.join(figures::FABRIC));
        assert_eq!(
            image::image_dimensions(&path).unwrap(),
            figures::FABRIC_SIZE
        );
        assert!(values.contacts > 0, "{name}: no contact to draw");
        assert_eq!(values.anisotropy_bridges.is_some(), wet, "{name}");
        assert!(values.lines.iter().all(|l| !l.contains("none")), "{name}");

        let summary: Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(values.time, number(&summary["final"]["time_s"]));
        assert_prints(name, &values, &summary["final"]["observables"]);

        // Every snapshot, as `talus measure` measures it again.
        let run = Scenario::of_run(&out).unwrap();
        let snapshots = store::list(&out).unwrap();
        assert!(snapshots.len() > 2, "{name}");
        let figure = out.join("fabric-again.png");
        for (_, snapshot) in &snapshots {
            let snapshot = store::read(snapshot).unwrap();
            let values = figures::fabric(&run, &snapshot, &figure).unwrap();
            assert_prints(name, &values, &run.observe(&snapshot).unwrap().json);
        }
    }
}

#[test]
fn the_fabric_figure_names_a_missing_run_folder() {
    let missing = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fabric-missing");
    let _ = std::fs::remove_dir_all(&missing);
    let error = format!("{:#}", figures::fabric_of_run(&missing).unwrap_err());
    assert!(error.contains("fabric-missing"), "{error}");
}
