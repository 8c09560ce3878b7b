//! A grain set spinning on the floor by its scenario file (`angular_velocity`) rolls off: a
//! disc of angular velocity `w` laid on a floor with friction slips until it rolls, at the
//! speed `w r J / (J + m r^2) = w r / 3` (J = m r^2 / 2), which friction cannot change.

use std::path::Path;
use talus2d::scenario::Scenario;

#[test]
fn a_spinning_disc_laid_on_the_floor_rolls_off_at_a_third_of_its_rim_speed() {
    let (w, r) = (-10.0, 3e-4);
    let text = format!(
        r#"
dim = 2
duration = 0.01
dt = 1e-4
output_interval = 0.005
gravity = [0.0, -9.81]
mass_model = "disc"
default_friction = 0.4

[solver]
tol = 1e-12

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = {{ kind = "plane", point = [0.0, 0.0], normal = [0.0, 1.0] }}

[[grains]]
material = "sand"
fill = {{ kind = "list", grains = [{{ position = [0.0, {r}], radius = {r}, angular_velocity = {w} }}] }}
"#
    );
    let mut app = Scenario::parse(&text, Path::new("spin.toml"))
        .unwrap()
        .build()
        .unwrap();
    for _ in 0..100 {
        app.step();
    }
    let mut grains = app.world.query::<(
        &talus2d::Grain,
        &talus2d::Velocity,
        &talus2d::AngularVelocity,
    )>();
    let (_, v, spin) = grains.iter().next().unwrap();
    let expected = -w * r / 3.0;
    assert!(
        (v.0.x - expected).abs() < 1e-6 * expected,
        "v = {}, expected {expected}",
        v.0.x
    );
    assert!(
        (spin.0 * r + v.0.x).abs() < 1e-6 * expected,
        "not rolling: w r = {}",
        spin.0 * r
    );
}
