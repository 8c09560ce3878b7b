//! Tiny scenarios and fresh run folders, shared by the CLI tests.
#![allow(dead_code)] // each test file uses its own part

use std::path::{Path, PathBuf};

/// A box of 30 grains on a floor, lifted at once: 6 outputs over 0.05 s.
pub const PILE_2D: &str = r#"
dim = 2
duration = 0.05
dt = 2e-4
output_interval = 0.01
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }

[[wall]]
material = "sand"
shape = { kind = "cylinder", center = [0.0, 0.005], radius = 0.0015, height = 0.01 }
lift = { velocity = [0.0, 0.05], start = 0.0 }

[[grains]]
material = "sand"
fill = { kind = "lattice", min = [-0.0012, 0.0003], max = [0.0012, 0.003], radius = 0.00025, spacing = 0.0005 }
"#;

/// A few spheres in a cylinder on a floor: 3 outputs over 0.02 s.
pub const PILE_3D: &str = r#"
dim = 3
duration = 0.02
dt = 2e-4
output_interval = 0.01
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }

[[wall]]
material = "sand"
shape = { kind = "cylinder", center = [0.0, 0.0, 0.005], radius = 0.0015, height = 0.01 }

[[grains]]
material = "sand"
fill = { kind = "lattice", min = [-0.001, -0.001, 0.0003], max = [0.001, 0.001, 0.002], radius = 0.00025, spacing = 0.0006 }
"#;

/// 80 grains dropped in a heap on a floor, measured every 0.05 s.
pub const HEAP_2D: &str = r#"
dim = 2
seed = 3
duration = 0.15
dt = 2e-4
output_interval = 0.05
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }

[[grains]]
material = "sand"
fill = { kind = "random", min = [-0.002, 0.0], max = [0.002, 0.006], count = 80, radius = [0.00015, 0.0003] }
"#;

/// A fresh run folder and its scenario file.
pub fn setup(name: &str, scenario: &str) -> (PathBuf, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario).unwrap();
    (dir.join("run"), file)
}

/// Runs the scenario file `scenario` into `out` without a renderer: the data, no images, a
/// snapshot at every output interval.
pub fn run_data(scenario: &Path, out: &Path) {
    let text = std::fs::read_to_string(scenario).unwrap();
    let none = Err(talus_render::RenderError::NoAdapter(
        "none in this test".into(),
    ));
    let options = talus_cli::RunOptions {
        snapshots: talus_cli::store::Cadence::Every(1),
        ..talus_cli::RunOptions::default()
    };
    talus_cli::run_scenario_with(scenario, &text, out, &options, none, talus_cli::Start::New)
        .expect("the run");
}
