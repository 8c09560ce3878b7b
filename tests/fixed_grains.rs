//! Fixed grains (`fixed = true` on a grain set) are never moved and never weighed, and hold
//! the grains on them as a wall does: a frictionless grain in the hollow of two fixed grains
//! that touch rests there for a second, each contact carrying `m g dt / (2 cos 30°)`; the
//! two fixed grains' own contact is not solved (nothing can move).
mod common;

in_both_dims! {
    use std::path::Path;

    const R: f64 = 3e-4;

    /// A point of the vertical plane of x and up.
    fn v(x: f64, up: f64) -> String {
        if DIM == 2 { format!("[{x}, {up}]") } else { format!("[{x}, 0.0, {up}]") }
    }

    #[test]
    fn a_grain_rests_in_the_hollow_of_two_fixed_grains() {
        let top = R * 3f64.sqrt();
        let text = format!(
            r#"
dim = {dim}
duration = 1.0
dt = 1e-4
output_interval = 0.5
gravity = {g}
default_friction = 0.0

[solver]
tol = 1e-12

[[material]]
name = "sand"
density = 2650.0

[[grains]]
material = "sand"
fixed = true
fill = {{ kind = "list", grains = [{{ position = {a}, radius = {R} }}, {{ position = {b}, radius = {R} }}] }}

[[grains]]
material = "sand"
fill = {{ kind = "list", grains = [{{ position = {c}, radius = {R} }}] }}
"#,
            dim = DIM,
            g = v(0.0, -G),
            a = v(-R, 0.0),
            b = v(R, 0.0),
            c = v(0.0, top + 1e-12),
        );
        let mut app = talus::scenario::Scenario::parse(&text, Path::new("fixed.toml"))
            .unwrap()
            .build()
            .unwrap();
        let start: Vec<(u32, Vector)> = positions(&app);
        let dt = app.resources.params.dt;
        for _ in 0..10_000 {
            app.step();
        }
        let now = positions(&app);
        assert_eq!(now[..2], start[..2], "the fixed grains moved");
        assert!(now[2].1.distance(start[2].1) < 1e-3 * R, "the grain left the hollow: {:?}", now[2]);
        let mass = app
            .world
            .query::<(&talus::BodyId, &talus::Grain)>()
            .iter()
            .find(|(id, _)| id.0 == now[2].0)
            .map(|(_, g)| g.mass)
            .unwrap();
        let expected = mass * G * dt / (2.0 * (std::f64::consts::PI / 6.0).cos());
        let loads: Vec<f64> = app.resources.contacts.iter().map(|c| c.impulse.r_n).collect();
        assert_eq!(loads.len(), 2, "the fixed pair has a contact: {loads:?}");
        for r_n in loads {
            assert!((r_n - expected).abs() < 1e-6 * expected, "{r_n}, expected {expected}");
        }
    }

    /// The grains' ids and positions, in id order.
    fn positions(app: &talus::App) -> Vec<(u32, Vector)> {
        let mut found: Vec<(u32, Vector)> = app
            .world
            .query::<(&talus::BodyId, &talus::Grain, &talus::Position)>()
            .iter()
            .map(|(id, _, x)| (id.0, x.0))
            .collect();
        found.sort_by_key(|g| g.0);
        found
    }
}
