//! Fixed grains (`fixed = true` on a grain set) are never moved and never weighed, and hold
//! the grains on them as a wall does: a frictionless grain in the hollow of two fixed grains
//! that touch rests there for a second, each contact carrying `m g dt / (2 cos 30°)`; the
//! two fixed grains' own contact is not solved (nothing can move). Kinematic grains (`motion`
//! on a grain set) follow their programme exactly, push the grains in their way, and resume
//! from a checkpoint bit for bit.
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
        let text = scenario_head(1.0, 0.5, -G * UP, 0.0) + &format!(
            r#"
[[grains]]
material = "sand"
fixed = true
fill = {{ kind = "list", grains = [{{ position = {a}, radius = {R} }}, {{ position = {b}, radius = {R} }}] }}

[[grains]]
material = "sand"
fill = {{ kind = "list", grains = [{{ position = {c}, radius = {R} }}] }}
"#,
            a = v(-R, 0.0),
            b = v(R, 0.0),
            c = v(0.0, top + 1e-12),
        );
        let mut app = talus::scenario::Scenario::parse(&text, Path::new("fixed.toml"))
            .unwrap()
            .build()
            .unwrap();
        let start: Vec<(u32, Vector)> = grain_positions(&app);
        let dt = app.resources.params.dt;
        for _ in 0..10_000 {
            app.step();
        }
        let now = grain_positions(&app);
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

    /// A kinematic grain moving at `V` for 0.05 s, then at rest, towards a free grain 0.1 mm
    /// ahead of it (no gravity, no friction).
    fn pusher() -> String {
        scenario_head(0.1, 0.05, Vector::ZERO, 0.0) + &format!(
            r#"
[[grains]]
material = "sand"
motion = [{{ start = 0.0, end = 0.05, velocity = {v}, angular_velocity = {w} }}]
fill = {{ kind = "list", grains = [{{ position = {a}, radius = {R} }}] }}

[[grains]]
material = "sand"
fill = {{ kind = "list", grains = [{{ position = {b}, radius = {R} }}] }}
"#,
            v = v(V, 0.0),
            w = if DIM == 2 { "3.0".to_string() } else { v(0.0, 3.0) },
            a = v(0.0, 0.0),
            b = v(2.0 * R + 1e-4, 0.0),
        )
    }

    /// The kinematic grain's speed (m/s).
    const V: f64 = 0.01;

    #[test]
    fn a_kinematic_grain_follows_its_motion_and_pushes_a_free_grain() {
        let build = || {
            talus::scenario::Scenario::parse(&pusher(), Path::new("pusher.toml"))
                .unwrap()
                .build()
                .unwrap()
        };
        let mut app = build();
        for _ in 0..500 {
            app.step();
        }
        let spins: Vec<f64> = app
            .world
            .query::<(&talus::Fixed, &talus::AngularVelocity)>()
            .iter()
            .map(|(_, w)| talus::math::ang_norm2(w.0).sqrt())
            .collect();
        assert_eq!(spins, [3.0], "the kinematic grain's spin");
        // halfway, from a checkpoint: the rest of the run is the same to the bit
        let checkpoint = talus::checkpoint::Checkpoint::capture(&app, Default::default());
        let mut resumed = build();
        checkpoint.restore(&mut resumed);
        for _ in 0..500 {
            app.step();
            resumed.step();
        }
        assert_eq!(state_bits(&resumed), state_bits(&app), "resumed from the checkpoint");
        let now = grain_positions(&app);
        let moved = V * 0.05;
        assert!((now[0].1.x - moved).abs() < 1e-12, "the kinematic grain at {:?}", now[0]);
        let pushed = app
            .world
            .query::<(&talus::Grain, &talus::Velocity)>()
            .without::<&talus::Fixed>()
            .iter()
            .map(|(_, v)| v.0)
            .next()
            .unwrap();
        // pushed from about 0.01 s on, it left at the pusher's speed when the pusher stopped
        assert!((pushed - V * Vector::X).length() < 1e-9, "the free grain's velocity {pushed}");
        assert!(now[1].1.x > 2.0 * R + moved, "the free grain at {:?}", now[1]);
    }

    #[test]
    fn glue_below_fixes_the_bottom_layer_alone() {
        let up = |h: f64| if DIM == 2 { format!("[{}, {h}]", 4.0 * R) } else { format!("[{}, {}, {h}]", 4.0 * R, 4.0 * R) };
        let low = if DIM == 2 { format!("[{}, 0.0]", -4.0 * R) } else { format!("[{}, {}, 0.0]", -4.0 * R, -4.0 * R) };
        // tilted by 30 degrees: the upper layers slide off the glued one
        let gravity = G * (0.5 * Vector::X - 0.75f64.sqrt() * UP);
        let text = scenario_head(0.1, 0.05, gravity, 0.0) + &format!(
            r#"
[[wall]]
material = "sand"
shape = {{ kind = "plane", point = {o}, normal = {n} }}

[[grains]]
material = "sand"
glue_below = {glue}
fill = {{ kind = "lattice", min = {low}, max = {high}, radius = {R}, spacing = {s} }}
"#,
            o = v(0.0, 0.0),
            n = v(0.0, 1.0),
            glue = 1.5 * R,
            high = up(6.0 * R),
            s = 2.0 * R + 1e-6,
        );
        let mut app = talus::scenario::Scenario::parse(&text, Path::new("glued.toml"))
            .unwrap()
            .build()
            .unwrap();
        let start = grain_positions(&app);
        let fixed: Vec<u32> = app
            .world
            .query::<(&talus::BodyId, &talus::Fixed)>()
            .iter()
            .map(|(id, _)| id.0)
            .collect();
        let bottom: Vec<u32> = start
            .iter()
            .filter(|g| talus::math::height(g.1) < 1.5 * R)
            .map(|g| g.0)
            .collect();
        assert!(!bottom.is_empty() && bottom.len() < start.len(), "{} of {}", bottom.len(), start.len());
        let mut fixed_sorted = fixed.clone();
        fixed_sorted.sort_unstable();
        assert_eq!(fixed_sorted, bottom, "the fixed grains are the bottom layer");
        for _ in 0..1000 {
            app.step();
        }
        for (before, now) in start.iter().zip(grain_positions(&app)) {
            let moved = before.1.distance(now.1);
            if bottom.contains(&before.0) {
                assert_eq!(moved, 0.0, "a glued grain moved");
            } else {
                assert!(moved > 0.1 * R, "grain {} moved {moved} m", before.0);
            }
        }
    }
}
