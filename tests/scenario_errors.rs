//! Bad scenario files are refused with an error that names the file and the key.

use std::path::Path;
use talus2d::scenario::Scenario;

const GOOD: &str = r#"
dim = 2
duration = 0.01
dt = 1e-4
output_interval = 0.005
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = { kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }

[[grains]]
material = "sand"
fill = { kind = "list", grains = [{ position = [0.0, 0.001], radius = 0.0003 }] }
"#;

/// The error of building `text`, with `from` replaced by `to`.
fn error_of(from: &str, to: &str) -> String {
    assert!(
        GOOD.contains(from),
        "the test edits a line that exists: {from}"
    );
    let text = GOOD.replacen(from, to, 1);
    let file = Path::new("bad.toml");
    match Scenario::parse(&text, file).and_then(|s| s.build().map(|_| ())) {
        Ok(()) => panic!("accepted a bad scenario: {to}"),
        Err(e) => e.to_string(),
    }
}

fn assert_names(error: &str, key: &str) {
    assert!(error.starts_with("bad.toml: "), "no file in: {error}");
    assert!(error.contains(key), "`{key}` not named in: {error}");
}

#[test]
fn the_good_scenario_builds() {
    let app = Scenario::parse(GOOD, Path::new("good.toml"))
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(app.grain_count(), 1);
}

#[test]
fn unknown_key_is_named() {
    assert_names(&error_of("dt = 1e-4", "dtt = 1e-4"), "dtt");
}

#[test]
fn missing_key_is_named() {
    assert_names(&error_of("duration = 0.01\n", ""), "duration");
}

#[test]
fn wrong_type_is_named() {
    assert_names(&error_of("dt = 1e-4", "dt = \"fast\""), "dt");
}

#[test]
fn zero_radius_is_refused() {
    assert_names(
        &error_of("radius = 0.0003", "radius = 0.0"),
        "grains[0].fill.grains[0].radius",
    );
}

#[test]
fn non_positive_time_step_is_refused() {
    assert_names(&error_of("dt = 1e-4", "dt = -1e-4"), "dt");
    assert_names(&error_of("dt = 1e-4", "dt = 0.0"), "dt");
}

#[test]
fn negative_friction_is_refused() {
    assert_names(
        &error_of("default_friction = 0.4", "default_friction = -0.1"),
        "default_friction",
    );
}

#[test]
fn nan_is_refused() {
    assert_names(
        &error_of("density = 2650.0", "density = nan"),
        "material[0].density",
    );
    assert_names(
        &error_of("position = [0.0, 0.001]", "position = [nan, 0.001]"),
        "position",
    );
}

#[test]
fn unknown_material_is_named() {
    assert_names(
        &error_of("material = \"sand\"\nfill", "material = \"snad\"\nfill"),
        "grains[0].material",
    );
}

#[test]
fn grain_overlapping_a_wall_is_refused() {
    assert_names(
        &error_of("position = [0.0, 0.001]", "position = [0.0, 0.0001]"),
        "grains[0]",
    );
}

#[test]
fn wrong_dimension_is_refused() {
    assert_names(&error_of("dim = 2", "dim = 3"), "dim");
}

#[test]
fn capillary_section_is_read_and_checked() {
    let wet = GOOD.replace(
        "material = \"sand\"\nfill",
        "material = \"sand\"\nwet = true\nfill",
    ) + "\n[capillary]\nsurface_tension = 0.05\nvolume = { absolute = 1e-12 }\n";
    let scenario = Scenario::parse(&wet, Path::new("wet.toml")).unwrap();
    let app = scenario.build().unwrap();
    assert_eq!(app.resources.params.capillary.surface_tension, 0.05);
    assert_eq!(app.world.query::<&talus2d::Wet>().iter().count(), 1);
    let bad = wet.replace("surface_tension = 0.05", "surface_tension = -1.0");
    let error = Scenario::parse(&bad, Path::new("bad.toml")).and_then(|s| s.build().map(|_| ()));
    assert_names(&error.unwrap_err().to_string(), "capillary.surface_tension");
    let typo = wet.replace("surface_tension = 0.05", "surface_tensoin = 0.05");
    let error = Scenario::parse(&typo, Path::new("bad.toml")).map(|_| ());
    assert_names(&error.unwrap_err().to_string(), "surface_tensoin");
}

#[test]
fn expect_table_is_read_and_checked() {
    let expect = "\n[expect]\nheight_m = { value = 0.0006, tol = 1e-4 }\nangles_agree_deg = 3.0\n";
    let scenario = Scenario::parse(&(GOOD.to_owned() + expect), Path::new("e.toml")).unwrap();
    assert_eq!(
        scenario.expectations().unwrap(),
        [
            ("height_m", 0.0006, 1e-4),
            (talus2d::scenario::ANGLES_AGREE, 0.0, 3.0)
        ]
    );
    let typo = GOOD.to_owned() + &expect.replace("height_m", "hieght_m");
    let error = Scenario::parse(&typo, Path::new("bad.toml")).map(|_| ());
    assert_names(&error.unwrap_err().to_string(), "expect.hieght_m (line 21)");
    let untyped = GOOD.to_owned() + &expect.replace("tol = 1e-4", "tolerance = 1e-4");
    let error = Scenario::parse(&untyped, Path::new("bad.toml")).map(|_| ());
    assert_names(&error.unwrap_err().to_string(), "tolerance");
    let negative = GOOD.to_owned() + &expect.replace("tol = 1e-4", "tol = -1e-4");
    let error =
        Scenario::parse(&negative, Path::new("bad.toml")).and_then(|s| s.build().map(|_| ()));
    assert_names(&error.unwrap_err().to_string(), "expect.height_m.tol");
}

#[test]
fn negative_rolling_resistance_is_refused() {
    let default = "default_friction = 0.4\ndefault_rolling_resistance = -0.1";
    assert_names(
        &error_of("default_friction = 0.4", default),
        "default_rolling_resistance",
    );
    let pair = "[[friction]]\nbetween = [\"sand\", \"sand\"]\nmu = 0.4\nmu_r = -0.5\n\n[[wall]]";
    assert_names(&error_of("[[wall]]", pair), "friction[0].mu_r");
    let nan = "[[friction]]\nbetween = [\"sand\", \"sand\"]\nmu = 0.4\nmu_r = nan\n\n[[wall]]";
    assert_names(&error_of("[[wall]]", nan), "friction[0].mu_r");
}
