//! A `rough_floor` on a box wall: one layer of fixed grains of the wall's material resting on
//! its top face; a frictionless grain of the same radius dropped on it comes to rest in a
//! hollow of the layer at its exact height (`R + sqrt(3) R` above the face in 2D, between
//! two grains; `R + sqrt(2) R` in 3D, between four).
mod common;

in_both_dims! {
    use std::path::Path;

    const R: f64 = 3e-4;

    /// A point with `x` on every horizontal axis and `up`.
    fn v(x: f64, up: f64) -> String {
        if DIM == 2 { format!("[{x}, {up}]") } else { format!("[{x}, {x}, {up}]") }
    }

    #[test]
    fn a_grain_rests_in_a_hollow_of_the_rough_floor() {
        let text = scenario_head(0.3, 0.1, -G * UP, 0.0) + &format!(
            r#"
[[material]]
name = "floor"
density = 2650.0

[[wall]]
material = "floor"
shape = {{ kind = "box", center = {c}, half_extents = {h} }}
rough_floor = {{ radius = [{R}, {R}] }}

[[grains]]
material = "sand"
fill = {{ kind = "list", grains = [{{ position = {drop}, radius = {R} }}] }}
"#,
            c = v(0.0, -R),
            h = v(5.0 * R, R),
            drop = v(-R, 3.0 * R),
        );
        let mut app = talus::scenario::Scenario::parse(&text, Path::new("rough.toml"))
            .unwrap()
            .build()
            .unwrap();
        let layer: Vec<(Vector, u16)> = app
            .world
            .query::<(&talus::Grain, &talus::Position, &talus::Fixed)>()
            .iter()
            .map(|(g, x, _)| (x.0, g.material))
            .collect();
        // five a side, touching, of the wall's material, on the face
        assert_eq!(layer.len(), 5usize.pow(DIM as u32 - 1));
        assert!(layer.iter().all(|(x, m)| (talus::math::height(*x) - R).abs() < 1e-15 && *m == 1));
        for _ in 0..3000 {
            app.step();
        }
        let free = app
            .world
            .query::<(&talus::Grain, &talus::Position)>()
            .without::<&talus::Fixed>()
            .iter()
            .map(|(_, x)| x.0)
            .next()
            .unwrap();
        let hollow = if DIM == 2 { 3f64.sqrt() } else { 2f64.sqrt() };
        let expected = R + hollow * R;
        let h = talus::math::height(free);
        assert!((h - expected).abs() < 1e-6 * R, "at height {h}, expected {expected}");
    }
}
