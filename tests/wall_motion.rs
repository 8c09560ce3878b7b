//! A wall's motion as its scenario file gives it: pieces of velocity and angular velocity in
//! time order (at rest between them), `remove_at` for a release at a given time; bad
//! programmes are refused with the key named.

use std::path::Path;
use talus2d::scenario::Scenario;

/// A grain at rest on a floor far from the wall `wall` (its keys after `material`).
fn scenario(wall: &str) -> String {
    format!(
        r#"
dim = 2
duration = 0.05
dt = 1e-4
output_interval = 0.01
gravity = [0.0, -9.81]
default_friction = 0.4

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = {{ kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }}

[[wall]]
material = "sand"
shape = {{ kind = "segment", a = [0.01, 0.01], b = [0.02, 0.01] }}
{wall}

[[grains]]
material = "sand"
fill = {{ kind = "list", grains = [{{ position = [-0.01, 0.0003], radius = 0.0003 }}] }}
"#
    )
}

fn build(text: &str) -> Result<talus2d::App, String> {
    Scenario::parse(text, Path::new("motion.toml"))
        .and_then(|s| s.build())
        .map_err(|e| e.to_string())
}

/// The moving wall's position and orientation (its rotation angle, rad) after `steps` steps,
/// or `None` once it is removed.
fn wall_after(app: &mut talus2d::App, steps: usize) -> Option<(talus2d::Vector, f64)> {
    for _ in 0..steps {
        app.step();
    }
    let mut walls = app.world.query::<(
        &talus2d::Wall,
        &talus2d::Position,
        &talus2d::Orientation,
        &talus2d::Motion,
    )>();
    walls.iter().next().map(|(_, x, q, _)| (x.0, q.0))
}

#[test]
fn a_wall_follows_its_programme_and_rests_between_its_pieces() {
    let programme = r#"motion = [
    { start = 0.0, end = 0.01, velocity = [0.01, 0.0] },
    { start = 0.02, end = 0.03, velocity = [0.0, 0.02], angular_velocity = 3.0 },
]"#;
    let mut app = build(&scenario(programme)).unwrap();
    // 0.01 s sliding at 1 cm/s, 0.01 s at rest, 0.01 s rising at 2 cm/s and turning at 3 rad/s
    let (x, angle) = wall_after(&mut app, 400).expect("the wall is kept");
    assert!(
        (x - talus2d::Vector::new(1e-4, 2e-4)).length() < 1e-12,
        "{x}"
    );
    assert!((angle - 0.03).abs() < 1e-12, "{angle}");
    // and after its last piece it rests
    let (later, turned) = wall_after(&mut app, 100).unwrap();
    assert_eq!((later, turned), (x, angle));
}

#[test]
fn a_wall_is_removed_at_its_time_and_at_once_with_zero() {
    let mut app = build(&scenario("remove_at = 0.0055")).unwrap();
    assert!(wall_after(&mut app, 55).is_some(), "kept before 0.0055 s");
    assert!(wall_after(&mut app, 1).is_none(), "removed at 0.0055 s");
    let mut app = build(&scenario("remove_at = 0.0")).unwrap();
    assert!(wall_after(&mut app, 1).is_none(), "released at once");
}

#[test]
fn a_bad_programme_is_refused_with_its_key() {
    for (wall, key) in [
        (
            "lift = { velocity = [0.0, 0.01] }\nmotion = [{ velocity = [0.0, 0.01] }]",
            "wall[1].motion",
        ),
        (
            "motion = [{ start = 0.0, end = 0.02 }, { start = 0.01, velocity = [1.0, 0.0] }]",
            "wall[1].motion[1].start",
        ),
        (
            "motion = [{ start = 0.02, end = 0.01 }]",
            "wall[1].motion[0].end",
        ),
        ("motion = [{ start = -1.0 }]", "wall[1].motion[0].start"),
        (
            "motion = [{ velocity = [1e9, 0.0] }]",
            "wall[1].motion[0].velocity",
        ),
        ("motion = [{ spin = 1.0 }]", "spin"),
        ("remove_at = -0.1", "wall[1].remove_at"),
    ] {
        let error = build(&scenario(wall))
            .err()
            .unwrap_or_else(|| panic!("accepted: {wall}"));
        assert!(error.starts_with("motion.toml"), "{error}");
        assert!(error.contains(key), "`{key}` not named in: {error}");
    }
}
